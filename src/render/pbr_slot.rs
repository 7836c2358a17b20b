//! The one module that knows Bevy's internals: how our AO texture reaches Bevy's PBR lighting.
//!
//! Bevy 0.19 has no public API for a third-party AO texture. Its PBR shaders read AO from one
//! binding (view binding 17, `screen_space_ambient_occlusion_texture`) that exists only when the
//! render-world view carries Bevy's `ScreenSpaceAmbientOcclusion` component (which sets the
//! `SCREEN_SPACE_AMBIENT_OCCLUSION` mesh-pipeline key) and whose texture comes from the pub field
//! `ScreenSpaceAmbientOcclusionResources::screen_space_ambient_occlusion_texture`. PBR applies it
//! to indirect diffuse and specular light only, exactly what an AO plugin wants. So we borrow
//! that slot:
//!
//! 1. extraction puts Bevy's component on the *render-world* view only (the main world never
//!    sees it, so Bevy's own SSAO settings stay the user's);
//! 2. Bevy's `prepare_ssao_textures` then allocates its resources; before
//!    `prepare_mesh_view_bind_groups` we replace the pub texture with ours;
//! 3. after bind-group preparation we remove Bevy's pipeline id and bind groups from the view, so
//!    Bevy's `ssao` pass skips it and never overwrites our AO.
//!
//! Costs, accepted for now: Bevy still allocates its own SSAO textures for the view (about
//! 11 bytes per pixel) and compiles its SSAO pipeline once; its private
//! `prepare_ssao_bind_groups` may bind our texture as a storage texture of its chosen format
//! (so ours uses the same format, see [`ao_texture_format`]) and unwraps the view's prepass
//! normals (so [`AmbientOcclusion`](crate::AmbientOcclusion) requires `NormalPrepass`).
//! The `pbr_slot` render tests fail loudly if a Bevy upgrade changes any of this.

use bevy::pbr::{
    ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel,
    ScreenSpaceAmbientOcclusionResources, SsaoBindGroups, SsaoPipelineId,
};
use bevy::prelude::*;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::renderer::{RenderAdapter, RenderDevice};

use super::ViewAoTexture;

/// Bevy's SSAO plugin needs this many storage textures per stage; without them it does not load
/// and the PBR slot does not exist.
const BEVY_SSAO_STORAGE_TEXTURES: u32 = 5;

/// Render-world components Bevy attaches to a view whose PBR slot we borrow; removed together
/// when the camera stops using AO.
pub(crate) type BorrowedSlot = (
    ScreenSpaceAmbientOcclusion,
    ScreenSpaceAmbientOcclusionResources,
    SsaoPipelineId,
    SsaoBindGroups,
);

/// The render-world component that makes Bevy set up the PBR AO slot for a view. Bevy's
/// cheapest quality: its pass never runs, but it compiles the pipeline once.
pub(crate) fn slot_request() -> ScreenSpaceAmbientOcclusion {
    ScreenSpaceAmbientOcclusion {
        quality_level: ScreenSpaceAmbientOcclusionQualityLevel::Low,
        ..default()
    }
}

/// Whether Bevy's SSAO plugin loaded on this device, which the slot depends on.
pub(crate) fn slot_available(device: &RenderDevice) -> bool {
    device.limits().max_storage_textures_per_shader_stage >= BEVY_SSAO_STORAGE_TEXTURES
}

/// The format Bevy's SSAO picks for its AO texture on this adapter, which ours must match
/// because Bevy's bind-group preparation may bind our texture in its place.
pub(crate) fn ao_texture_format(adapter: &RenderAdapter) -> TextureFormat {
    if adapter
        .get_texture_format_features(TextureFormat::R16Float)
        .allowed_usages
        .contains(TextureUsages::STORAGE_BINDING)
    {
        TextureFormat::R16Float
    } else {
        TextureFormat::R32Float
    }
}

/// Points Bevy's PBR AO binding at our texture (runs before `prepare_mesh_view_bind_groups`).
pub(crate) fn lend_ao_texture_to_pbr(
    mut views: Query<(&ViewAoTexture, &mut ScreenSpaceAmbientOcclusionResources)>,
) {
    for (ours, mut bevy_resources) in &mut views {
        bevy_resources.screen_space_ambient_occlusion_texture = ours.output.clone();
    }
}

/// Keeps Bevy's own SSAO pass off our views (runs after bind groups are prepared).
pub(crate) fn disable_bevy_ssao_pass(
    mut commands: Commands,
    views: Query<Entity, (With<ViewAoTexture>, With<SsaoBindGroups>)>,
) {
    for entity in &views {
        commands
            .entity(entity)
            .remove::<(SsaoPipelineId, SsaoBindGroups)>();
    }
}

/// Adds the slot systems to the render app at the points Bevy's PBR expects.
pub(crate) fn add_systems(render_app: &mut SubApp) {
    use bevy::render::{Render, RenderSystems};
    render_app.add_systems(
        Render,
        (
            lend_ao_texture_to_pbr
                .in_set(RenderSystems::PrepareBindGroups)
                .before(bevy::pbr::prepare_mesh_view_bind_groups),
            disable_bevy_ssao_pass
                .after(RenderSystems::PrepareBindGroups)
                .before(RenderSystems::Render),
        ),
    );
}
