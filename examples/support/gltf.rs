//! A user's glTF scene in the examples: spawn it, and know when it has loaded.

use std::path::Path;

use bevy::asset::LoadState;
use bevy::gltf::GltfAssetLabel;
use bevy::prelude::*;

/// Starts loading the first scene of a glTF file and spawns it at the origin.
pub fn spawn(world: &mut World, path: &Path) -> Result<Handle<WorldAsset>, String> {
    let path = path
        .canonicalize()
        .map_err(|e| format!("glTF file {}: {e}", path.display()))?;
    let handle: Handle<WorldAsset> = world
        .resource::<AssetServer>()
        .load(GltfAssetLabel::Scene(0).from_asset(path.to_string_lossy().into_owned()));
    world.spawn(WorldAssetRoot(handle.clone()));
    Ok(handle)
}

/// `Ok(true)` once the scene and everything it references has loaded, an error if loading
/// failed.
#[allow(dead_code)] // the showcase asks the asset server directly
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
