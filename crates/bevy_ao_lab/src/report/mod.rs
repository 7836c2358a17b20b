//! The resolution sweep and the speed-against-error report.
//!
//! [`SweepPlugin`] drives a camera of its own through a [`SweepPlan`]: for every configuration
//! (each algorithm at each preset, blur on and off, Bevy's SSAO at its quality levels, and the
//! [`AoFloorPass`](bevy_ao::inspect::AoFloorPass)) and every resolution it renders until
//! [`AoTimings`](bevy_ao::AoTimings) holds enough samples past warm-up, and it keeps the AO image
//! at the plan's error resolution. [`evaluate`] compares those images with the ray-traced
//! reference, and [`write_report`] writes `results.csv`, `results.json`, `report.md` and the
//! charts. The `report` example runs it headless; the showcase runs it from its menu.

mod charts;
mod config;
mod evaluate;
mod output;
mod plan;
#[cfg(test)]
mod readme_table;
mod rows;
mod sweep;
mod taa_section;
mod table;

pub use config::SweepConfig;
pub use evaluate::{EvaluateOptions, Evaluation, add_motion_vector_cost, evaluate, score_budgets};
pub use output::write_report;
pub use plan::SweepPlan;
pub use rows::{
    CameraMotion, DeviceInfo, HistoryScore, ReportRow, ScreenLimitRow, fit_exponent, pareto_front,
};
pub use sweep::{
    BudgetOutcome, Sweep, SweepPlugin, SweepProgress, SweepResults, SweepRow, decode_ao_readback,
    merge_rounds, target_image, unpadded_rows,
};

use bevy::prelude::*;

/// Bevy's SSAO effect radius in metres, fixed in its shader (`0.5 * 1.457`): XeGTAO's
/// ground-truth radius 0.5 m times its `RADIUS_MULTIPLIER`, so its effective reach. Bevy's rows
/// are scored at this radius and at [`REPORT_RADIUS`], the radius that multiplier was tuned
/// against.
pub const BEVY_SSAO_RADIUS: f32 = 0.5 * 1.457;

/// The screen-space limit's constant thickness behind every visible surface, in metres.
pub const SCREEN_LIMIT_THICKNESS: f32 = 0.25;

/// Relative depth difference above which the reference and the rasteriser are taken to see
/// different surfaces (silhouette pixels, masked out of every surface metric).
pub const MISMATCH_TOLERANCE: f32 = 0.02;

/// The occlusion radius of every configuration of ours in a report (the seed's SSAO radius), so
/// that all of them, and the floor's "no AO", are compared with one reference.
pub const REPORT_RADIUS: f32 = 0.5;

/// The seed's resolutions (width x height), smallest first.
pub const SEED_RESOLUTIONS: [UVec2; 6] = [
    UVec2::new(360, 800),
    UVec2::new(800, 600),
    UVec2::new(1440, 810),
    UVec2::new(1920, 1080),
    UVec2::new(2560, 1440),
    UVec2::new(3840, 2160),
];

/// The resolution at which the report compares every configuration's time (1080p).
pub const COMPARISON_RESOLUTION: UVec2 = UVec2::new(1920, 1080);

/// The small resolution of quick runs and of the error comparison.
pub const QUICK_RESOLUTION: UVec2 = UVec2::new(320, 180);

/// The floor is the ruler of the "times the floor" goals and costs a few milliseconds a frame:
/// its median over 5 samples moved from 10 to 18.5 ms between runs at 1920x1080 on lavapipe,
/// so it takes this many times the samples of the other configurations.
pub const FLOOR_SAMPLE_FACTOR: usize = 8;

/// Steps per side of the report's cheapest HBAO configuration (one slice at half resolution,
/// `hbao-cosine-half/2x4`): as many as the low preset's, on half its slices.
pub const CHEAPEST_HBAO_STEPS: u32 = 4;

/// Steps per side of the report's `4x12` rows (half resolution, each thickness and blur): the
/// medium preset's 4 directions with the high preset's steps, the back-face row nearest issue
/// #33's 1080p goal.
pub const MORE_HBAO_STEPS: u32 = 12;

/// The report's budgets, as multiples of Bevy's SSAO High's time in the same run (issue #30):
/// each lands, the goal says, within 10 % of its budget and within [`BUDGET_SKILL_TOLERANCE`]
/// of the most skilful configuration of the run whose time fits it.
pub const BUDGET_MULTIPLES: [f32; 3] = [0.25, 0.5, 1.0];

/// How much skill a budget row may give away against the best configuration that fits it.
pub const BUDGET_SKILL_TOLERANCE: f64 = 0.02;

/// How far over its budget a budget row's median time may land, as a share of the budget.
pub const BUDGET_TIME_TOLERANCE: f64 = 0.1;

/// Frames a budget row is timed over once its budget settled (each pass's median over them).
pub const BUDGET_FRAMES: usize = 30;

/// Interleaved rounds of the full plan at [`COMPARISON_RESOLUTION`] ([`SweepPlan::rounds`]).
pub const FULL_PLAN_ROUNDS: usize = 3;
