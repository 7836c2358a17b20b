//! Quality levels a game names in one word, each a configuration the committed report measured
//! on its front of error against time (`docs/benchmarks.md`).

use bevy::prelude::*;

use super::{AmbientOcclusion, AoPreset, AoTemporal, AoThickness, HbaoSettings};

/// A ready-made [`AmbientOcclusion`], from the cheapest to the most accurate. Each is HBAO's
/// cosine estimator (GTAO's slice integral) at a radius of 0.5 m and half resolution with the
/// depth-aware bilateral blur, chosen from the speed-against-error fronts of the committed
/// reports; their cost (against Bevy's SSAO at its High level), skill (the share of no AO's
/// error removed against a ray-traced reference) and flicker under TAA are in the README's
/// table and `docs/benchmarks.md`.
///
/// On a camera with TAA every level keeps its own history ([`AoTemporal::WithTaa`], the
/// default), which holds its blurred AO still under TAA's jitter, at the cost of the temporal
/// pass; set [`AoTemporal::Off`] to keep none. [`AoQuality::Temporal`] keeps one on every
/// camera.
/// Adjust any field of the result: `AmbientOcclusion::from(AoQuality::High)` is a plain value,
/// and [`AmbientOcclusion::quality`] reads a camera's level back.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoQuality {
    /// One slice (2 directions) of 4 steps per side: the cheapest, for thin budgets; misses
    /// near occluders between its steps.
    Fast,
    /// The default: one slice (2 directions) of [`AoQuality::BALANCED_STEPS`] steps per side,
    /// a little over Fast's time for twice its steps, so near and thin occluders are found; the 4x4
    /// tile's 16 rotations give each pixel 16 slices after the blur.
    #[default]
    Balanced,
    /// The medium preset (two slices, 4 directions x 8 steps): twice Balanced's samples, a
    /// smoother AO with less left to the blur.
    High,
    /// High with the back-face thickness ([`AoThickness::back_faces`]): a second depth layer
    /// sees behind thin objects, which no one-layer setting can; what lies more than the radius
    /// behind a visible plank stays unknown. Adds a pass that draws the camera's meshes' back
    /// faces on the AO's half-resolution grid, so its cost grows with the scene's triangles.
    Ultra,
    /// Balanced with a history over 16 frames on every camera ([`AoTemporal::accumulate`]),
    /// whose frames add up to a pass of 16 slices; the bilateral blur after the history narrows
    /// as the history grows, so a pixel that starts over (a cut, a disocclusion) shows a whole
    /// blurred frame and a converged one keeps what its frames resolve. A moving occluder's old
    /// shadow lingers up to [`AoTemporal::CLAMP_MARGIN`] dark and fades over about 16 frames.
    /// Adds Bevy's motion-vector prepass (a TAA camera has one already).
    Temporal,
}

impl AoQuality {
    /// Every level: the four that stand alone in each frame, cheapest first, then the one
    /// with a history.
    pub const ALL: [Self; 5] = [
        Self::Fast,
        Self::Balanced,
        Self::High,
        Self::Ultra,
        Self::Temporal,
    ];

    /// Steps per side of [`AoQuality::Balanced`]'s (and [`AoQuality::Temporal`]'s) one slice:
    /// a blur and a history complete slices (visibility is a mean over slices, which texels
    /// and frames add up to), not steps (a horizon is the largest of its samples' elevations,
    /// which no mean of passes with fewer steps reaches), so the level spends its samples on
    /// steps.
    pub const BALANCED_STEPS: u32 = HbaoSettings::DEFAULT_STEPS;

    /// Steps per side of [`AoQuality::Temporal`]'s one slice, the same as Balanced's.
    pub const TEMPORAL_STEPS: u32 = Self::BALANCED_STEPS;

    /// A short, stable name for logs, menus and reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fast => "fast",
            Self::Balanced => "balanced",
            Self::Temporal => "temporal",
            Self::High => "high",
            Self::Ultra => "ultra",
        }
    }

    /// The settings of this level.
    pub fn settings(self) -> AmbientOcclusion {
        let balanced = AmbientOcclusion::hbao(HbaoSettings::default());
        let two_slices = || balanced.with_preset(AoPreset::Medium);
        match self {
            Self::Fast => AmbientOcclusion::hbao(HbaoSettings {
                steps: 4,
                ..HbaoSettings::default()
            }),
            Self::Balanced => balanced,
            Self::Temporal => balanced.with_temporal(AoTemporal::accumulate()),
            Self::High => two_slices(),
            Self::Ultra => two_slices().with_thickness(AoThickness::back_faces()),
        }
    }
}

impl From<AoQuality> for AmbientOcclusion {
    fn from(quality: AoQuality) -> Self {
        quality.settings()
    }
}
