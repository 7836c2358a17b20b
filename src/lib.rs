//! Screen-space ambient occlusion for Bevy 0.19.
//!
//! Add [`AmbientOcclusionPlugin`] to the app and an [`AmbientOcclusion`] component to a 3D
//! camera. The AO is computed by this crate's compute passes after Bevy's depth prepass and
//! applied by Bevy's PBR lighting to indirect light (ambient light, environment maps,
//! irradiance volumes), never to direct lights.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_ao::{AmbientOcclusion, AmbientOcclusionPlugin};
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, AmbientOcclusionPlugin))
//!     .add_systems(Startup, |mut commands: Commands| {
//!         commands.spawn((Camera3d::default(), AmbientOcclusion::default()));
//!     })
//!     .run();
//! ```
//!
//! Any MSAA setting works (the passes read sample 0 of the multisampled prepasses). Change the
//! component at run time to switch algorithm or parameters; remove it to return to Bevy's plain
//! output. Out-of-range parameters are
//! clamped with one warning per change (see [`AmbientOcclusion::sanitized`]).

#![warn(missing_docs)]

pub mod diagnostics;
#[cfg(feature = "ground-truth")]
pub mod ground_truth;
#[cfg(feature = "harness")]
pub mod harness;
pub mod kernel;
#[cfg(feature = "metrics")]
pub use ao_metrics as metrics;
mod render;
#[cfg(feature = "report")]
pub mod report;
#[cfg(feature = "scenes")]
pub mod scenes;
mod settings;

pub use diagnostics::{AoDiagnosticsPlugin, AoFloorPass, AoPass, AoTimings};
pub use render::{AoRenderStats, ao_texture_bytes, ao_texture_format};

pub use settings::ranges;
pub use settings::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoDebugView, AoOutputImage, AoPreset, AoResolution,
    AoShaderChecks, AoThickness, HbaoEstimator, HbaoSettings, MAX_BLUR_RADIUS, MAX_DIRECTIONS,
    MAX_INTENSITY, MAX_KERNEL_SIZE, MAX_RADIUS, MAX_STEPS, MIN_RADIUS, NON_FINITE_SENTINEL,
    NormalSource, SsaoPlusSettings, SsaoSettings,
};

use bevy::core_pipeline::prepass::NormalPrepass;
use bevy::pbr::ScreenSpaceAmbientOcclusion;
use bevy::prelude::*;

/// Adds screen-space ambient occlusion to every 3D camera that has an [`AmbientOcclusion`].
#[derive(Default)]
pub struct AmbientOcclusionPlugin;

impl Plugin for AmbientOcclusionPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<AmbientOcclusion>()
            .register_type::<AoDebugView>()
            .register_type::<AoOutputImage>()
            .register_type::<AoFloorPass>()
            .add_systems(
                PostUpdate,
                (
                    warn_about_invalid_settings,
                    warn_about_camera_setup,
                    manage_normal_prepass,
                ),
            );
        render::build(app);
    }

    fn finish(&self, app: &mut App) {
        render::finish(app);
    }
}

/// On a camera: the plugin added its `NormalPrepass` (and takes it away when no longer read).
#[derive(Component)]
struct NormalPrepassAddedByAo;

/// Gives a camera a normal prepass while its algorithm reads one, and removes a normal prepass
/// the plugin added once nothing reads it, so no camera pays for normals it does not use.
fn manage_normal_prepass(
    mut commands: Commands,
    changed: Query<
        (
            Entity,
            &AmbientOcclusion,
            Has<NormalPrepass>,
            Has<NormalPrepassAddedByAo>,
        ),
        Changed<AmbientOcclusion>,
    >,
    mut removed: RemovedComponents<AmbientOcclusion>,
    added_by_us: Query<(), (With<NormalPrepassAddedByAo>, Without<AmbientOcclusion>)>,
) {
    for (camera, settings, has_normals, added) in &changed {
        let needs_normals = settings.algorithm.reads_prepass_normals();
        if needs_normals && !has_normals {
            commands
                .entity(camera)
                .insert((NormalPrepass, NormalPrepassAddedByAo));
        } else if !needs_normals && added {
            commands
                .entity(camera)
                .remove::<(NormalPrepass, NormalPrepassAddedByAo)>();
        }
    }
    // A camera whose component was removed and re-added within the frame was handled above.
    for camera in removed.read() {
        if added_by_us.contains(camera) {
            commands
                .entity(camera)
                .remove::<(NormalPrepass, NormalPrepassAddedByAo)>();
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
