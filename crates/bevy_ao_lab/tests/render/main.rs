//! Render tests: real frames on whatever Vulkan adapter exists (lavapipe in CI), read back and
//! checked against what the algorithms and Bevy's PBR must produce. One binary, many modules,
//! so Bevy links once. Part of the lab crate (harness, scenes, reference, metrics):
//! `cargo test --workspace --all-features`.

use bevy_ao_lab::harness;
use bevy_ao_lab::harness::fixtures as scenes;
use bevy_ao_lab::harness::gltf as gltf_support;

mod algorithms;
mod budget;
mod cameras;
mod devices;
mod estimators;
mod flicker;
mod gltf;
mod hard_cases;
mod hbao_model;
mod pbr_slot;
mod plugin;
mod reference;
mod ssao;
mod ssao_model;
mod switching;
mod taa;
mod temporal;
mod thickness;
mod timings;
mod viewports;
