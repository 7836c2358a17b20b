//! Main world to render world: which cameras run AO, with which (sanitized) settings.

use bevy::core_pipeline::prepass::NormalPrepass;
use bevy::ecs::query::QueryItem;
use bevy::prelude::*;
use bevy::render::camera::TemporalJitter;
use bevy::render::extract_component::ExtractComponent;
use bevy::render::sync_component::SyncComponent;

use super::plan::PassPlan;
use super::{ViewAoTextures, pbr_slot, prepare};
use crate::diagnostics::AoFloorPass;
use crate::{AmbientOcclusion, AoAlgorithm, AoBlur, AoThickness};

/// Render-world copy of a camera's AO settings, every parameter already in range.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct ExtractedAo {
    /// The sanitized algorithm and parameters.
    pub algorithm: AoAlgorithm,
    /// The sanitized blur.
    pub blur: AoBlur,
    /// The sanitized thickness (`Infinite` unless the algorithm reads it).
    pub thickness: AoThickness,
    /// The compute passes these settings run.
    pub(crate) plan: PassPlan,
    /// The camera has `TemporalJitter` (TAA): the noise changes every frame.
    pub temporal_noise: bool,
    /// MSAA samples per pixel of the camera (1 without MSAA): the prepass textures the passes
    /// read are multisampled above 1.
    pub samples: u32,
    /// Whether the main-world camera has a normal prepass (the PBR slot must not add one).
    pub camera_has_normal_prepass: bool,
}

impl SyncComponent for AmbientOcclusion {
    type Target = (
        ExtractedAo,
        ViewAoTextures,
        prepare::ViewAoPipelines,
        prepare::ViewAoConstants,
        prepare::ViewAoBindGroups,
        pbr_slot::BorrowedSlot,
        super::ViewAoHistory,
    );
}

impl ExtractComponent for AmbientOcclusion {
    type QueryData = (
        &'static AmbientOcclusion,
        &'static Camera,
        &'static Msaa,
        Has<NormalPrepass>,
        Has<AoFloorPass>,
        Has<TemporalJitter>,
    );
    type QueryFilter = With<Camera3d>;
    type Out = (ExtractedAo, bevy::pbr::ScreenSpaceAmbientOcclusion);

    fn extract_component(
        (settings, camera, msaa, camera_has_normal_prepass, floor_only, temporal_noise): QueryItem<
            '_,
            '_,
            Self::QueryData,
        >,
    ) -> Option<Self::Out> {
        if !camera.is_active {
            return None;
        }
        let extracted = ExtractedAo {
            camera_has_normal_prepass,
            samples: msaa.samples(),
            temporal_noise,
            ..ExtractedAo::of_settings(settings, floor_only)
        };
        Some((extracted, pbr_slot::slot_request()))
    }
}

impl ExtractedAo {
    /// The sanitized settings and their plan, for a camera without MSAA, TAA or a normal
    /// prepass of its own (the caller sets those).
    pub(crate) fn of_settings(settings: &AmbientOcclusion, floor_only: bool) -> Self {
        let (sanitized, _) = settings.sanitized();
        Self {
            algorithm: sanitized.algorithm,
            blur: sanitized.blur,
            thickness: sanitized.thickness,
            plan: PassPlan::new(&sanitized, floor_only),
            temporal_noise: false,
            samples: 1,
            camera_has_normal_prepass: false,
        }
    }
}
