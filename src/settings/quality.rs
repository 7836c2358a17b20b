//! Quality levels a game names in one word, each a configuration the committed report measured
//! on its Pareto front of error against time.

use bevy::prelude::*;

use super::{
    AmbientOcclusion, AoBlur, AoPreset, AoResolution, AoTemporal, AoThickness, HbaoSettings,
};

/// A ready-made [`AmbientOcclusion`], from the cheapest to the most accurate: each is HBAO's
/// cosine estimator (GTAO's slice integral) at a radius of 0.5 m, chosen from the speed-against-
/// error fronts of the committed reports; Fast, Balanced and High are on the 1920x1080 front of
/// `report/cpu-llvmpipe-llvm-15-0-6-256-bits/default/`, whose numbers these are (its `default`
/// row is [`AoQuality::Balanced`] itself), Ultra's from `resolved_gap/`. Cost is the
/// ratio to Bevy's own SSAO at its High level in the same run at 1920x1080 (lavapipe, a CPU
/// driver: ratios, not times, carry over to a GPU, and they move between runs); skill is the
/// share of no AO's squared error removed against a ray-traced reference on the showcase scene
/// (1 is perfect, 0 no better than no AO; Bevy's SSAO High: 0.33).
///
/// [`AoQuality::Temporal`] keeps a history over frames on every camera (see
/// `docs/temporal.md`): it is not the default, since a history ghosts behind moving
/// occluders, starts over at every cut and needs motion vectors.
/// On a camera with TAA every level keeps its own history ([`AoTemporal::WithTaa`], the
/// default), which holds its blurred AO still under TAA's jitter (`docs/benchmarks.md`: every
/// level then flickers several times less than Bevy's SSAO High there), at the cost of the
/// temporal pass; set [`AoTemporal::Off`] to keep none.
/// Adjust any field of the result: `AmbientOcclusion::from(AoQuality::High)` is a plain value.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoQuality {
    /// One slice (2 directions) of 4 steps per side at half resolution with the depth-aware
    /// bilateral blur: 0.25x Bevy's SSAO High, skill 0.750.
    Fast,
    /// The default: the low preset (4 directions x 4 steps) at half resolution with the
    /// depth-aware bilateral blur: 0.29x Bevy's SSAO High (0.46x in the `full` report), skill
    /// 0.768.
    #[default]
    Balanced,
    /// The medium preset (4 directions x 8 steps) at half resolution with the bilateral blur:
    /// 0.38x Bevy's SSAO High, skill 0.794 (0.938 on the hard cases, against Balanced's 0.795:
    /// near and thin occluders need the steps).
    High,
    /// The medium preset (4 directions x 8 steps) at half resolution with the back-face thickness
    /// ([`AoThickness::back_faces`]) and the bilateral blur: 0.58x Bevy's SSAO High (1.66x High
    /// in the same run), skill 0.852 (0.959 on the hard cases, 0.859 on hollow props, against
    /// High's 0.794, 0.938 and 0.834): the second depth layer sees behind thin objects, which no
    /// one-layer setting can; what lies more than the radius behind a visible plank stays
    /// unknown. Adds a pass that draws the camera's meshes' back faces on the AO's
    /// half-resolution grid, so its cost grows with the scene's triangles (numbers from
    /// `report/cpu-llvmpipe-llvm-15-0-6-256-bits/resolved_gap/`, Bevy High 379 ms there).
    /// The full-resolution high preset (2.7x Bevy High, skill 0.809, an earlier Ultra) scores
    /// below it at over three times its time.
    Ultra,
    /// One slice (2 directions) of [`AoQuality::TEMPORAL_STEPS`] steps per side at half
    /// resolution with a history over 16 frames ([`AoTemporal::accumulate`]), whose frames add
    /// up to a pass of 16 slices, and the bilateral blur after the history, which narrows as
    /// the history grows: a pixel that starts over (a cut, a disocclusion) shows a whole blurred
    /// frame, a converged one keeps what its frames resolve. A moving occluder's old shadow
    /// lingers up to [`AoTemporal::CLAMP_MARGIN`] dark and fades over about 16 frames. Adds
    /// Bevy's motion-vector prepass (a TAA camera has one already). Its cost and skill are in
    /// the report's TAA section (`docs/benchmarks.md`).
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

    /// Steps per side of [`AoQuality::Temporal`]'s one slice: a history completes slices (a
    /// frame's visibility is a mean over its slices, which frames add up to), not steps (a
    /// horizon is the largest of its samples' elevations, which no mean of frames with fewer
    /// steps reaches), so the pass a history is built for spends its samples on steps.
    pub const TEMPORAL_STEPS: u32 = 8;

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
        let hbao = AmbientOcclusion::hbao(HbaoSettings::default());
        match self {
            Self::Fast => AmbientOcclusion::hbao(HbaoSettings {
                directions: 2,
                steps: 4,
                ..HbaoSettings::default()
            })
            .with_resolution(AoResolution::Half),
            Self::Balanced => hbao
                .with_preset(AoPreset::Low)
                .with_resolution(AoResolution::Half),
            Self::Temporal => AmbientOcclusion::hbao(HbaoSettings {
                directions: 2,
                steps: Self::TEMPORAL_STEPS,
                ..HbaoSettings::default()
            })
            .with_resolution(AoResolution::Half)
            .with_blur(AoBlur::bilateral())
            .with_temporal(AoTemporal::accumulate()),
            Self::High => hbao
                .with_preset(AoPreset::Medium)
                .with_resolution(AoResolution::Half),
            Self::Ultra => hbao
                .with_preset(AoPreset::Medium)
                .with_resolution(AoResolution::Half)
                .with_thickness(AoThickness::back_faces()),
        }
    }
}

impl From<AoQuality> for AmbientOcclusion {
    fn from(quality: AoQuality) -> Self {
        quality.settings()
    }
}
