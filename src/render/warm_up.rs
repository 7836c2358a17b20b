//! Compiles the pipelines of the rung a camera's budget wants next, beside the running ones,
//! and tells the main world when they are all ready (`AoWarmUps`): the switch then costs no
//! frame without AO.

use bevy::prelude::*;
use bevy::render::render_resource::{PipelineCache, SpecializedComputePipelines};
use bevy::render::sync_world::MainEntity;
use bevy::render::view::ExtractedView;

use super::ExtractedAo;
use super::prepare::{AoPipelineKey, AoPipelines};
use crate::budget::{AoWarmUp, AoWarmUps};

/// Specializes every pass of each camera's [`AoWarmUp`] settings (the camera's MSAA, TAA and
/// projection as they are) and records the settings as ready once all are compiled.
pub(crate) fn warm_up_ao_pipelines(
    pipeline_cache: Res<PipelineCache>,
    pipelines: Res<AoPipelines>,
    mut compute: ResMut<SpecializedComputePipelines<AoPipelines>>,
    warm_ups: Res<AoWarmUps>,
    views: Query<(&MainEntity, &ExtractedAo, &ExtractedView, &AoWarmUp)>,
) {
    for (camera, running, view, AoWarmUp(wanted)) in &views {
        let candidate = ExtractedAo {
            samples: running.samples,
            camera_has_normal_prepass: running.camera_has_normal_prepass,
            ..ExtractedAo::of_settings(wanted, false, running.camera_has_taa)
        };
        let compiled = candidate.plan.passes().iter().all(|planned| {
            let key = AoPipelineKey::new(planned, &candidate, &view.clip_from_view);
            let id = compute.specialize(&pipeline_cache, &pipelines, key);
            pipeline_cache.get_compute_pipeline(id).is_some()
        });
        if compiled && let Ok(mut ready) = warm_ups.0.lock() {
            ready.insert(camera.id(), *wanted);
        }
    }
}
