//! Screen-space ambient occlusion for Bevy 0.19.
//!
//! Add [`AmbientOcclusionPlugin`] to the app and an [`AmbientOcclusion`] component to a 3D
//! camera. The AO is computed by this crate's compute passes after Bevy's depth prepass and
//! applied by Bevy's PBR lighting to indirect light (ambient light, environment maps,
//! irradiance volumes), never to direct lights.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_ao::prelude::*;
//!
//! fn main() {
//!     App::new()
//!         .add_plugins((DefaultPlugins, AmbientOcclusionPlugin))
//!         .add_systems(Startup, setup)
//!         .run();
//! }
//!
//! fn setup(mut commands: Commands) {
//!     commands.spawn((
//!         Camera3d::default(),
//!         // AoQuality::Balanced; `AmbientOcclusion::from(AoQuality::High)` for another level.
//!         AmbientOcclusion::default(),
//!         // AO darkens indirect light only: the scene needs some.
//!         AmbientLight {
//!             brightness: 500.0,
//!             ..default()
//!         },
//!     ));
//! }
//! ```
//!
//! On a device that cannot run it (WebGL2, or WebGPU's default limits) a camera renders
//! exactly as without AO, with one warning; [`AoSupport`] says which the device is.
//!
//! Any MSAA setting works (the passes read sample 0 of the multisampled prepasses). Change the
//! component at run time to switch algorithm or parameters; remove it to return to Bevy's plain
//! output. Out-of-range parameters are clamped with one warning per change (see
//! [`AmbientOcclusion::sanitized`]). [`AoDiagnosticsPlugin`] collects every pass's GPU time into
//! [`AoTimings`]; with it, [`AoBudget`] on a camera picks the most accurate [`AoQuality`] that
//! fits a GPU time budget. Read-outs for tests and tools (the AO as an image, memory use, shader checks)
//! are in [`inspect`].

#![warn(missing_docs)]

mod budget;
pub mod diagnostics;
pub mod kernel;
mod pass;
mod render;
mod settings;
mod support;

pub use budget::{AO_LADDER, AoBudget, AoBudgetState, AoBudgetStatus};
pub use diagnostics::{AoDiagnosticsPlugin, AoPass, AoTimings};

pub use settings::ranges;
pub use settings::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoDebugView, AoPreset, AoQuality, AoResolution,
    AoTemporal, AoThickness, HbaoEstimator, HbaoSettings, MAX_BLUR_RADIUS, MAX_DIRECTIONS,
    MAX_INTENSITY, MAX_KERNEL_SIZE, MAX_RADIUS, MAX_STEPS, MIN_RADIUS, NormalSource,
    SsaoPlusSettings, SsaoSettings,
};
pub use support::AoSupport;

/// What a game uses: `use bevy_ao::prelude::*;`.
pub mod prelude {
    pub use crate::{
        AmbientOcclusion, AmbientOcclusionPlugin, AoAlgorithm, AoBlur, AoBudget, AoBudgetState,
        AoBudgetStatus, AoDebugView, AoDiagnosticsPlugin, AoPreset, AoQuality, AoResolution,
        AoSupport, AoTemporal, AoThickness, AoTimings, HbaoEstimator, HbaoSettings, NormalSource,
        SsaoPlusSettings, SsaoSettings,
    };
}

/// Read-outs and checks for tests and tools, which a game does not need: the camera's AO
/// copied into an image, the AO textures' memory, NaN checks compiled into the shaders, and
/// the floor pass that times the passes' fixed cost. With the feature `inspect`, blocking
/// read-backs of the plugin's own textures (the lab crate's harness uses them).
pub mod inspect {
    pub use crate::pass::AoFloorPass;
    #[cfg(feature = "inspect")]
    pub use crate::render::HistoryTexel;
    pub use crate::render::plan::{DEPTH_MIP_OFFSET, DEPTH_PYRAMID_LEVELS, PYRAMID_DISTANCE};
    #[cfg(feature = "inspect")]
    pub use crate::render::readback::{
        BackFaceLayers, DepthPyramidLevel, read_ao_pass_output, read_back_face_layers,
        read_depth_pyramid, read_history, read_output_image,
    };
    pub use crate::render::{AoRenderStats, ao_texture_bytes, ao_texture_format};
    pub use crate::settings::{AoOutputImage, AoShaderChecks, NON_FINITE_SENTINEL};
}

use bevy::core_pipeline::prepass::{MotionVectorPrepass, NormalPrepass};
use bevy::pbr::ScreenSpaceAmbientOcclusion;
use bevy::prelude::*;

/// Adds screen-space ambient occlusion to every 3D camera that has an [`AmbientOcclusion`].
#[derive(Default)]
pub struct AmbientOcclusionPlugin;

impl Plugin for AmbientOcclusionPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<AmbientOcclusion>()
            .register_type::<AoDebugView>()
            .register_type::<inspect::AoOutputImage>()
            .register_type::<inspect::AoFloorPass>()
            .register_type::<AoTemporal>()
            .register_type::<AoSupport>()
            .add_systems(
                PostUpdate,
                (
                    warn_about_invalid_settings,
                    warn_about_camera_setup,
                    support::warn_about_unsupported_device,
                    // A device that runs no AO gets no prepass for it either.
                    (manage_normal_prepass, manage_motion_vector_prepass)
                        .run_if(support::ao_supported),
                ),
            );
        budget::build(app);
        render::build(app);
    }

    fn finish(&self, app: &mut App) {
        render::finish(app);
    }
}

/// On a camera: the plugin added its `NormalPrepass` (and takes it away when no longer read).
#[derive(Component, Default)]
struct NormalPrepassAddedByAo;

/// On a camera: the plugin added its `MotionVectorPrepass` (and takes it away when no longer
/// read).
#[derive(Component, Default)]
struct MotionVectorPrepassAddedByAo;

/// Gives a camera a normal prepass while its algorithm reads one, and removes a normal prepass
/// the plugin added once nothing reads it, so no camera pays for normals it does not use.
fn manage_normal_prepass(
    commands: Commands,
    changed: Query<
        (
            Entity,
            &AmbientOcclusion,
            Has<NormalPrepass>,
            Has<NormalPrepassAddedByAo>,
        ),
        Changed<AmbientOcclusion>,
    >,
    removed: RemovedComponents<AmbientOcclusion>,
    added_by_us: Query<(), (With<NormalPrepassAddedByAo>, Without<AmbientOcclusion>)>,
) {
    manage_prepass::<NormalPrepass, NormalPrepassAddedByAo>(
        commands,
        changed,
        removed,
        added_by_us,
        |settings| settings.algorithm.reads_prepass_normals(),
    );
}

/// Gives a camera a motion-vector prepass while its history reprojects with one, and removes
/// one the plugin added once nothing reads it.
fn manage_motion_vector_prepass(
    commands: Commands,
    changed: Query<
        (
            Entity,
            &AmbientOcclusion,
            Has<MotionVectorPrepass>,
            Has<MotionVectorPrepassAddedByAo>,
        ),
        Changed<AmbientOcclusion>,
    >,
    removed: RemovedComponents<AmbientOcclusion>,
    added_by_us: Query<
        (),
        (
            With<MotionVectorPrepassAddedByAo>,
            Without<AmbientOcclusion>,
        ),
    >,
) {
    manage_prepass::<MotionVectorPrepass, MotionVectorPrepassAddedByAo>(
        commands,
        changed,
        removed,
        added_by_us,
        AmbientOcclusion::reads_motion_vectors,
    );
}

/// Adds the prepass component `P` (with the marker `M`) to a camera whose settings `need` it,
/// and removes a `P` the plugin added once the settings no longer need it or the camera's AO is
/// removed. A `P` the user added stays.
fn manage_prepass<P: Component + Default, M: Component + Default>(
    mut commands: Commands,
    changed: Query<(Entity, &AmbientOcclusion, Has<P>, Has<M>), Changed<AmbientOcclusion>>,
    mut removed: RemovedComponents<AmbientOcclusion>,
    added_by_us: Query<(), (With<M>, Without<AmbientOcclusion>)>,
    need: impl Fn(&AmbientOcclusion) -> bool,
) {
    for (camera, settings, has_prepass, added) in &changed {
        let needed = need(settings);
        if needed && !has_prepass {
            commands.entity(camera).insert((P::default(), M::default()));
        } else if !needed && added {
            commands.entity(camera).remove::<(P, M)>();
        }
    }
    // A camera whose component was removed and re-added within the frame was handled above.
    for camera in removed.read() {
        if added_by_us.contains(camera) {
            commands.entity(camera).remove::<(P, M)>();
        }
    }
}

/// Logs one warning per change that brings a parameter out of range (it is clamped).
fn warn_about_invalid_settings(
    cameras: Query<(Entity, &AmbientOcclusion), Changed<AmbientOcclusion>>,
) {
    for (entity, settings) in &cameras {
        let (_, messages) = settings.sanitized();
        if !messages.is_empty() {
            warn!(
                "bevy_ao: camera {entity}: {} settings clamped: {}",
                settings.algorithm.name(),
                messages.join("; ")
            );
        }
    }
}

/// Logs one warning when a camera also has Bevy's own SSAO.
fn warn_about_camera_setup(
    cameras: Query<
        Entity,
        (
            With<AmbientOcclusion>,
            With<ScreenSpaceAmbientOcclusion>,
            Or<(Added<AmbientOcclusion>, Added<ScreenSpaceAmbientOcclusion>)>,
        ),
    >,
) {
    for entity in &cameras {
        warn!(
            "bevy_ao: camera {entity} also has Bevy's ScreenSpaceAmbientOcclusion; bevy_ao's AO \
             replaces it on this camera"
        );
    }
}
