//! What the render world knows of a camera's AO: its settings, sanitized, with their pass plan
//! (every render-world module reads it; only `extract.rs` writes it).

use bevy::prelude::*;

use super::plan::PassPlan;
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
    /// MSAA samples per pixel of the camera (1 without MSAA): the prepass textures the passes
    /// read are multisampled above 1.
    pub samples: u32,
    /// Whether the main-world camera has a normal prepass (the PBR slot must not add one).
    pub camera_has_normal_prepass: bool,
    /// Whether the camera has TAA (a jitter and motion vectors): [`crate::AoTemporal::WithTaa`]
    /// keeps a history there.
    pub camera_has_taa: bool,
}

impl ExtractedAo {
    /// The sanitized settings as they run on a camera with TAA (`camera_has_taa`) or without,
    /// and their plan, for a camera without MSAA or a normal prepass of its own (the caller
    /// sets those).
    pub(crate) fn of_settings(
        settings: &AmbientOcclusion,
        floor_only: bool,
        camera_has_taa: bool,
    ) -> Self {
        let (sanitized, _) = settings.on_camera(camera_has_taa).sanitized();
        Self {
            algorithm: sanitized.algorithm,
            blur: sanitized.blur,
            thickness: sanitized.thickness,
            plan: PassPlan::new(&sanitized, floor_only),
            samples: 1,
            camera_has_normal_prepass: false,
            camera_has_taa,
        }
    }
}
