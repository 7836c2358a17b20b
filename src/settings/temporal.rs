//! Whether a camera's AO keeps a history across frames.

use bevy::core_pipeline::prepass::MotionVectorPrepass;
use bevy::ecs::query::QueryData;
use bevy::prelude::*;
use bevy::render::camera::TemporalJitter;

use super::ranges::{self, clamp_count};

/// What [`AoTemporal::WithTaa`] reads of a camera: a jitter (TAA's, or any temporal
/// upscaler's) and the motion vectors a history reprojects with. Without the motion vectors a
/// history could not run, so it keeps none there.
#[derive(QueryData)]
pub struct TaaCamera {
    jitter: Has<TemporalJitter>,
    motion_vectors: Has<MotionVectorPrepass>,
}

impl TaaCameraItem<'_, '_> {
    /// Whether `WithTaa` keeps a history on this camera.
    pub(crate) fn keeps_history(&self) -> bool {
        self.jitter && self.motion_vectors
    }
}

/// Temporal accumulation of a camera's AO: each frame's AO is blended into a history
/// reprojected from the last frame with Bevy's motion vectors, so a still or slowly moving
/// camera converges over frames to the mean of many frames' samples.
///
/// While on, each frame's AO pass (HBAO's slices and steps; SSAO's and SSAO+'s kernel rotation)
/// takes the next stratum of a sequence of `max_frames`, so `max_frames` frames of a cheap pass
/// add up to one pass with `max_frames` times the samples: HBAO's rotations are stratified into
/// `16 * max_frames` evenly spaced angles per 4x4 tile and its step offsets into `max_frames`
/// distances per step. Frames add up slices, not steps (a horizon is the largest of its
/// samples, which no mean of frames with fewer steps reaches): give a history's pass many
/// steps and one slice, as [`AoQuality::Temporal`](crate::AoQuality::Temporal) does.
///
/// The history is rejected, and the pixel starts over from the current frame, where its last
/// position lies off screen, where the surface found there is not on the current surface's
/// plane (a disocclusion, or an object that moved), on the first frame of a camera and after a
/// camera cut (a change of projection, of the viewport or of the AO settings, or a jump of the
/// camera, see [`AoTemporal::CUT_DISTANCE`] and [`AoTemporal::CUT_ANGLE`]). The history is also
/// clamped to the current frame's 3x3 neighbourhood, widened by [`AoTemporal::CLAMP_MARGIN`].
///
/// Surfaces that move (their motion vectors disagree with the camera's own motion by more than
/// a pixel) follow their motion vectors and keep a history whose view depth is within 5 % of
/// theirs; static surfaces must lie on the plane of the history's surface (within
/// [`AoTemporal::PLANE_TOLERANCE`]). On a camera with TAA, TAA's own history then blends AO
/// that is already averaged; measured on the lit image, the two lag no more together than
/// apart (`docs/temporal.md`).
///
/// The history comes before the bilateral blur ([`AoBlur::Bilateral`](crate::AoBlur)), which
/// narrows where it is long: a pixel that just started over (a cut, a disocclusion, a resize)
/// shows a whole blurred frame at once, a converged one keeps the detail its many frames
/// resolve. The box blur comes before the history.
///
/// Costs: the motion-vector prepass (Bevy's `MotionVectorPrepass`, added to the camera while
/// the history is on and removed after, 4 bytes per pixel; a TAA camera has one already), one
/// pass at the AO's resolution, and two history textures of 4 bytes per AO texel (1 byte per
/// pixel each at half resolution).
///
/// The default, [`AoTemporal::WithTaa`], keeps a history on cameras with TAA only: TAA's 3x3
/// clamp cannot average noise that a blur spread wider than 3 pixels, so a pattern that changed
/// every frame would boil, and a fixed one still moves under TAA's jitter; a history holds it
/// still, and the camera renders the motion vectors it needs for TAA anyway; it costs the
/// temporal pass (`docs/benchmarks.md`). [`AoTemporal::Off`] keeps the fixed pattern alone.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoTemporal {
    /// Every frame's AO stands alone (no history, no motion vectors), with a noise pattern that
    /// does not move.
    Off,
    /// [`AoTemporal::Accumulate`] on a camera with `TemporalJitter` and a motion-vector prepass
    /// (what TAA brings, and leaves behind when removed: take either off too to drop the
    /// history), [`AoTemporal::Off`] on any other: the default.
    WithTaa {
        /// As [`AoTemporal::Accumulate`]'s.
        max_frames: u32,
    },
    /// Blend each frame into the reprojected history: frame k after a reset is weighted
    /// `1 / k` (the history is then the exact mean of the frames so far), and from
    /// `max_frames` on `1 / max_frames`. Frames of a cosine HBAO pass not blurred before the
    /// history (no blur, or the bilateral blur, which follows it) are weighted by their slices'
    /// share of the hemisphere, `w / (k - 1 + w)` (mean weight 1), as the pass
    /// weighs its own slices, so a history of one-slice frames is the mean a pass of many
    /// slices computes.
    Accumulate {
        /// The most frames the history averages, and the length of the sample sequence; in
        /// [`ranges::HISTORY_FRAMES`].
        max_frames: u32,
    },
}

impl Default for AoTemporal {
    /// [`AoTemporal::WithTaa`] of [`AoTemporal::DEFAULT_MAX_FRAMES`].
    fn default() -> Self {
        Self::WithTaa {
            max_frames: Self::DEFAULT_MAX_FRAMES,
        }
    }
}

impl AoTemporal {
    /// The default history length: 16 frames.
    pub const DEFAULT_MAX_FRAMES: u32 = 16;
    /// A camera that moves further than this between two frames (metres) cuts its history.
    pub const CUT_DISTANCE: f32 = 2.0;
    /// A camera that turns further than this between two frames (radians, 30 degrees) cuts its
    /// history.
    pub const CUT_ANGLE: f32 = std::f32::consts::FRAC_PI_6;
    /// How far outside the current frame's 3x3 neighbourhood of AO values the history may lie.
    pub const CLAMP_MARGIN: f32 = 0.05;
    /// The largest distance, as a fraction of the view depth, between the surface a pixel's
    /// history saw and the current surface's plane for the history to be kept.
    pub const PLANE_TOLERANCE: f32 = 0.01;

    /// Accumulation with [`Self::DEFAULT_MAX_FRAMES`].
    pub fn accumulate() -> Self {
        Self::Accumulate {
            max_frames: Self::DEFAULT_MAX_FRAMES,
        }
    }

    /// A history on cameras with TAA only, of [`Self::DEFAULT_MAX_FRAMES`].
    pub fn with_taa() -> Self {
        Self::default()
    }

    /// The history length on a camera that keeps one, `None` when off.
    pub fn max_frames(&self) -> Option<u32> {
        match *self {
            Self::Off => None,
            Self::Accumulate { max_frames } | Self::WithTaa { max_frames } => Some(max_frames),
        }
    }

    /// What runs on a camera with TAA (`taa`) or without: `WithTaa` becomes `Accumulate` or
    /// `Off`.
    pub fn on_camera(&self, taa: bool) -> Self {
        match *self {
            Self::WithTaa { max_frames } if taa => Self::Accumulate { max_frames },
            Self::WithTaa { .. } => Self::Off,
            other => other,
        }
    }

    /// A short, stable name for logs and reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Off => "off",
            Self::WithTaa { .. } => "with_taa",
            Self::Accumulate { .. } => "accumulate",
        }
    }

    /// A copy with `max_frames` in [`ranges::HISTORY_FRAMES`], with a message when clamped.
    pub(super) fn sanitized(&self, messages: &mut Vec<String>) -> Self {
        match *self {
            Self::Off => Self::Off,
            Self::Accumulate { max_frames } => Self::Accumulate {
                max_frames: clamp_count(
                    max_frames,
                    ranges::HISTORY_FRAMES,
                    "temporal max_frames",
                    messages,
                ),
            },
            Self::WithTaa { max_frames } => Self::WithTaa {
                max_frames: clamp_count(
                    max_frames,
                    ranges::HISTORY_FRAMES,
                    "temporal max_frames",
                    messages,
                ),
            },
        }
    }
}
