//! A user's glTF scene in the examples and the report: spawn it, and know when it has loaded.

use std::path::Path;

use bevy::asset::{LoadState, UnapprovedPathMode};
use bevy::gltf::GltfAssetLabel;
use bevy::prelude::*;

/// The asset settings the examples use: a path outside `assets/` is refused unless a load asks
/// for it explicitly, as [`spawn`] does for the file the user names. (The headless harness sets
/// the same mode.)
pub fn asset_plugin() -> AssetPlugin {
    AssetPlugin {
        unapproved_path_mode: UnapprovedPathMode::Deny,
        ..default()
    }
}

/// Starts loading the first scene of a glTF file and spawns it at the origin.
pub fn spawn(world: &mut World, path: &Path) -> Result<Handle<WorldAsset>, String> {
    let path = path
        .canonicalize()
        .map_err(|e| format!("glTF file {}: {e}", path.display()))?;
    let handle: Handle<WorldAsset> = world
        .resource::<AssetServer>()
        .load_builder()
        .override_unapproved()
        .load(GltfAssetLabel::Scene(0).from_asset(path.to_string_lossy().into_owned()));
    if world
        .resource::<AssetServer>()
        .get_load_state(&handle)
        .is_none()
    {
        return Err(format!(
            "the asset server refused {} (set AssetPlugin::unapproved_path_mode to Deny)",
            path.display()
        ));
    }
    world.spawn(WorldAssetRoot(handle.clone()));
    Ok(handle)
}

/// `Ok(true)` once the scene and everything it references has loaded, an error if loading
/// failed.
pub fn loaded(world: &World, handle: &Handle<WorldAsset>) -> Result<bool, String> {
    load_status(world.resource::<AssetServer>(), handle)
}

/// Like [`loaded`], from the asset server.
pub fn load_status(server: &AssetServer, handle: &Handle<WorldAsset>) -> Result<bool, String> {
    if let LoadState::Failed(error) = server.load_state(handle) {
        return Err(format!("glTF scene failed to load: {error}"));
    }
    Ok(server.is_loaded_with_dependencies(handle))
}
