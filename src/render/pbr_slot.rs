//! The one module that knows Bevy's internals: how our AO texture reaches Bevy's PBR lighting.
//!
//! Bevy 0.19 has no public API for a third-party AO texture. Its PBR shaders (forward and
//! deferred) read AO from view binding 17 when the view's mesh-pipeline key has
//! `SCREEN_SPACE_AMBIENT_OCCLUSION`, which `check_views_need_specialization` sets for render-world
//! views carrying Bevy's `ScreenSpaceAmbientOcclusion`; `prepare_mesh_view_bind_groups` then
//! binds `ScreenSpaceAmbientOcclusionResources::screen_space_ambient_occlusion_texture` (a pub
//! field of a type only Bevy can construct). PBR applies it to indirect diffuse and specular
//! light only, exactly what an AO plugin wants. So we borrow that slot, without running any of
//! Bevy's SSAO on the view:
//!
//! 1. right after extraction we put Bevy's component on the *render-world* view (the main world
//!    never sees it), so the view's pipeline key asks for AO; its required `NormalPrepass` is
//!    taken off again before the key is computed unless the camera itself has one; right after
//!    the key is computed we take the component off again, so Bevy's SSAO preparation
//!    (textures, bind groups, pass) never sees the view; Bevy's private
//!    `prepare_ssao_bind_groups` would otherwise demand prepass normals that our depth-only
//!    algorithms do not need. This runs only where the slot exists ([`slot_available`]): on
//!    other devices a view keyed for AO would meet a bind group without it;
//! 2. a *donor*, a render-world entity that is not a view (a 16x16 `ExtractedCamera` with no
//!    target) and carries Bevy's component, makes Bevy build a resources value for us each frame
//!    (16x16 textures, a few kilobytes);
//! 3. after bind-group preparation we move the donor's resources onto the view with our AO
//!    texture in the pub field, and run `prepare_mesh_view_bind_groups` once more, so PBR's view
//!    bind group binds our texture; then the borrowed resources are dropped again.
//!
//! Bevy's own SSAO, on cameras that use it instead of ours, is left alone (`bevy_ssao_copy.rs`
//! reads its final AO texture, a pub field, for the lab's comparisons).
//!
//! Costs: one extra run of `prepare_mesh_view_bind_groups` per frame while any camera uses AO,
//! and Bevy's SSAO pipeline compiled once for the donors. The `pbr_slot` render tests fail
//! loudly if a Bevy upgrade changes any of this.
//!
//! One more piece of Bevy's internals lives here: Bevy 0.19.1 gives a view with a
//! `MotionVectorPrepass` a background-motion-vectors pipeline and bind group and never takes
//! them off when the prepass goes, so the next prepass draws that pipeline into a pass without
//! a motion-vector target (a validation error that stops the app). The plugin adds and removes
//! the prepass with the history ([`AoTemporal`](crate::AoTemporal)), so it removes them
//! ([`drop_stale_background_motion_vectors`]).

use bevy::camera::{CameraOutputMode, MsaaWriteback};
use bevy::core_pipeline::prepass::background_motion_vectors::{
    BackgroundMotionVectorsBindGroup, BackgroundMotionVectorsPipelineId,
};
use bevy::core_pipeline::prepass::{MotionVectorPrepass, NormalPrepass};
use bevy::ecs::schedule::ScheduleLabel;
use bevy::ecs::schedule::common_conditions::any_with_component;
use bevy::pbr::{
    ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel,
    ScreenSpaceAmbientOcclusionResources, SsaoPipelineId,
};
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::renderer::RenderDevice;
use bevy::render::texture::CachedTexture;
use bevy::render::{Render, RenderSystems};

use super::{ExtractedAo, ViewAoTextures};
use crate::AoSupport;

/// Bevy's SSAO plugin needs this many storage textures per stage; without them it does not load
/// and the PBR slot does not exist.
const BEVY_SSAO_STORAGE_TEXTURES: u32 = 5;
/// Side of the donor's fake viewport: Bevy gives its depth texture 5 mips, which needs 16 px.
const DONOR_SIZE: u32 = 16;

/// Render-world components that make up a view's borrowed slot; removed together when the
/// camera stops using AO.
pub(crate) type BorrowedSlot = (
    ScreenSpaceAmbientOcclusion,
    ScreenSpaceAmbientOcclusionResources,
    SlotDonor,
);

/// On a view: the donor entity that makes Bevy build the resources this view borrows.
#[derive(Component)]
pub struct SlotDonor(Entity);

/// On a donor: the view it donates to.
#[derive(Component)]
struct DonorFor(Entity);

/// The render-world component that makes Bevy set the PBR AO pipeline key for a view.
fn slot_request() -> ScreenSpaceAmbientOcclusion {
    ScreenSpaceAmbientOcclusion {
        quality_level: ScreenSpaceAmbientOcclusionQualityLevel::Low,
        ..default()
    }
}

/// Whether Bevy's SSAO plugin loaded on this device: it alone builds the resources value the
/// slot's binding reads (a type only Bevy can construct), so without it there is no slot.
pub(crate) fn slot_available(device: &RenderDevice) -> AoSupport {
    let storage_textures = device.limits().max_storage_textures_per_shader_stage;
    if storage_textures >= BEVY_SSAO_STORAGE_TEXTURES {
        return AoSupport::Supported;
    }
    AoSupport::Unsupported {
        reason: format!(
            "the device allows {storage_textures} storage textures per shader stage (WebGPU's \
             default limit is 4), and Bevy's SSAO plugin, which builds the PBR lighting's AO \
             input that bevy_ao feeds, needs {BEVY_SSAO_STORAGE_TEXTURES} and did not load"
        ),
    }
}

/// Step 1: ask Bevy for the PBR AO pipeline key on every AO view by giving it Bevy's component
/// (render world only, every frame: step 2 takes it off again), and undo the `NormalPrepass`
/// that component requires before pipeline keys and prepass textures are derived from it.
fn request_slot(mut commands: Commands, views: Query<(Entity, &ExtractedAo)>) {
    for (view, extracted) in &views {
        let mut view = commands.entity(view);
        view.insert(slot_request());
        if !extracted.camera_has_normal_prepass {
            view.remove::<NormalPrepass>();
        }
    }
}

/// Steps 1 and 2: once the pipeline key is set, hide Bevy's component from the rest of Bevy's
/// SSAO, give every AO view a donor and despawn donors no view points at.
fn hide_views_and_manage_donors(
    mut commands: Commands,
    views: Query<
        (Entity, Option<&SlotDonor>),
        (With<ExtractedAo>, With<ScreenSpaceAmbientOcclusion>),
    >,
    slot_owners: Query<&SlotDonor, With<ExtractedAo>>,
    donors: Query<(Entity, &DonorFor)>,
) {
    for (view, donor) in &views {
        let mut view_commands = commands.entity(view);
        view_commands.remove::<(ScreenSpaceAmbientOcclusion, SsaoPipelineId)>();
        if donor.is_none() {
            let donor = commands
                .spawn((donor_camera(view), slot_request(), DonorFor(view)))
                .id();
            commands.entity(view).insert(SlotDonor(donor));
        }
    }
    // A donor lives exactly as long as its view points at it: a view whose AO was removed and
    // re-added within one frame gets a new donor, and the old one must go too.
    for (donor, donor_for) in &donors {
        if !slot_owners
            .get(donor_for.0)
            .is_ok_and(|owner| owner.0 == donor)
        {
            commands.entity(donor).despawn();
        }
    }
}

/// The schedule Bevy's camera driver runs for donors: empty, so a donor costs no pass work.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
struct DonorSchedule;

/// A camera record Bevy's SSAO texture preparation accepts, but that renders nothing: no
/// target, an empty schedule, and an order of its own (Bevy warns about equal orders).
fn donor_camera(view: Entity) -> ExtractedCamera {
    ExtractedCamera {
        target: None,
        physical_viewport_size: Some(UVec2::splat(DONOR_SIZE)),
        physical_target_size: Some(UVec2::splat(DONOR_SIZE)),
        viewport: None,
        schedule: DonorSchedule.intern(),
        order: isize::MIN + view.index_u32() as isize,
        output_mode: CameraOutputMode::Skip,
        msaa_writeback: MsaaWriteback::Off,
        clear_color: ClearColorConfig::None,
        sorted_camera_index_for_target: 0,
        exposure: 1.0,
        hdr: false,
        compositing_space: None,
    }
}

/// Step 3a: move each donor's fresh resources onto its view, pointing at our AO texture.
fn lend_resources_to_views(world: &mut World) {
    let loans: Vec<(Entity, Entity, CachedTexture)> = world
        .query::<(Entity, &SlotDonor, &ViewAoTextures)>()
        .iter(world)
        .map(|(view, donor, texture)| (view, donor.0, texture.output.clone()))
        .collect();
    for (view, donor, texture) in loans {
        let Ok(mut donor) = world.get_entity_mut(donor) else {
            continue;
        };
        let Some(mut resources) = donor.take::<ScreenSpaceAmbientOcclusionResources>() else {
            continue;
        };
        resources.screen_space_ambient_occlusion_texture = texture;
        world.entity_mut(view).insert(resources);
    }
}

/// Step 3c: drop the borrowed resources so Bevy's SSAO systems never see them on a view.
fn return_resources(
    mut commands: Commands,
    views: Query<Entity, (With<SlotDonor>, With<ScreenSpaceAmbientOcclusionResources>)>,
) {
    for view in &views {
        commands
            .entity(view)
            .remove::<ScreenSpaceAmbientOcclusionResources>();
    }
}

/// Adds the slot systems to the render app at the points Bevy's PBR expects.
/// Takes Bevy's background-motion-vectors pipeline and bind group off views that no longer have
/// a motion-vector prepass (Bevy inserts them while one exists and never removes them).
fn drop_stale_background_motion_vectors(
    mut commands: Commands,
    stale: Query<
        Entity,
        (
            Or<(
                With<BackgroundMotionVectorsPipelineId>,
                With<BackgroundMotionVectorsBindGroup>,
            )>,
            Without<MotionVectorPrepass>,
        ),
    >,
) {
    for view in &stale {
        commands.entity(view).remove::<(
            BackgroundMotionVectorsPipelineId,
            BackgroundMotionVectorsBindGroup,
        )>();
    }
}

pub(crate) fn add_systems(render_app: &mut SubApp) {
    render_app.init_schedule(DonorSchedule);
    render_app.add_systems(
        Render,
        (
            // Before anything derives pipeline keys or textures from the prepass markers.
            request_slot
                .after(RenderSystems::ExtractCommands)
                .before(RenderSystems::PrepareAssets),
            hide_views_and_manage_donors
                .in_set(RenderSystems::PrepareAssets)
                .after(bevy::pbr::check_views_need_specialization),
            (
                lend_resources_to_views,
                // Step 3b: rebuild PBR's view bind groups now that our views carry the slot.
                bevy::pbr::prepare_mesh_view_bind_groups,
                return_resources,
            )
                .chain()
                .after(RenderSystems::PrepareBindGroups)
                .before(RenderSystems::Render)
                .run_if(any_with_component::<SlotDonor>),
            drop_stale_background_motion_vectors.in_set(RenderSystems::PrepareBindGroups),
        ),
    );
}
