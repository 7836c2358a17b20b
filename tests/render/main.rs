//! Render tests: real frames on whatever Vulkan adapter exists (lavapipe in CI), read back and
//! checked against what the algorithms and Bevy's PBR must produce. One binary, many modules,
//! so Bevy links once. Needs the `tools` feature (scenes, reference, metrics): `cargo test --all-features`.

mod algorithms;
mod estimators;
mod gltf;
#[path = "../../examples/support/gltf.rs"]
mod gltf_support;
mod hard_cases;
mod harness;
mod hbao_model;
mod pbr_slot;
mod plugin;
mod reference;
mod scenes;
mod ssao;
mod ssao_model;
mod switching;
mod timings;
