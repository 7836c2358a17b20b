//! The lab of [`bevy_ao`]: what its tests, report and showcase share, none of which a game needs.
//!
//! - [`harness`]: a headless app with one AO camera that renders, reads back and times frames.
//! - [`scenes`]: procedural scenes of known geometry (the crease, the hard cases, the showcase,
//!   the hollow props) and their camera poses.
//! - [`ground_truth`]: the ray-traced reference AO and the screen-space limit, on the CPU.
//! - [`report`]: the resolution sweep and the speed-against-error report.
//! - [`metrics`]: the `ao-metrics` crate (image metrics without a game engine), re-exported.
//!
//! It reaches the plugin through its public surface and [`bevy_ao::inspect`] (with the
//! plugin's feature `inspect`: read-backs of its own textures).

#![warn(missing_docs)]

pub mod ground_truth;
pub mod harness;
pub use ao_metrics as metrics;
pub mod report;
pub mod scenes;
