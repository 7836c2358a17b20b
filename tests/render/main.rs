//! Render tests: real frames on whatever Vulkan adapter exists (lavapipe in CI), read back and
//! checked against what the algorithms and Bevy's PBR must produce. One binary, many modules,
//! so Bevy links once. Run with `--all-features`: the reference tests need `tools`.

// Without `tools`, the scene and readback helpers only the reference tests use sit idle.
#![cfg_attr(not(feature = "tools"), allow(dead_code))]

mod algorithms;
mod hard_cases;
mod harness;
mod pbr_slot;
mod plugin;
#[cfg(feature = "tools")]
mod reference;
mod scenes;
mod ssao;
mod ssao_model;
mod switching;
mod timings;
