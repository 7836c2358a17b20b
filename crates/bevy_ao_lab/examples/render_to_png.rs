//! Renders a small scene headlessly with each algorithm and writes, per algorithm,
//! `out/<algorithm>_lit.png` (the lit image) and `out/<algorithm>_ao.png` (the AO texture as
//! 16-bit grey). Runs on any Vulkan adapter, including lavapipe (Mesa's CPU driver) on a machine
//! without a GPU.
//!
//! `cargo run -p bevy_ao_lab --example render_to_png [-- OUTPUT_DIR]`

use std::path::PathBuf;

use bevy_ao::{AmbientOcclusion, HbaoSettings, SsaoPlusSettings, SsaoSettings};
use bevy_ao_lab::harness::{self, fixtures as scenes};

const WIDTH: u32 = 640;
const HEIGHT: u32 = 360;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "out".into()));
    std::fs::create_dir_all(&out)?;
    let mut harness = harness::Harness::try_new(
        WIDTH,
        HEIGHT,
        scenes::bench_scene(scenes::BenchScene::Showcase),
    )?;
    let algorithms = [
        AmbientOcclusion::ssao(SsaoSettings::default()),
        AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
        AmbientOcclusion::hbao(HbaoSettings::default()),
    ];
    for settings in algorithms {
        harness.camera_mut().insert(settings);
        let frame = harness.render(4);
        let name = settings.algorithm.name();
        let lit: Vec<u8> = frame
            .lit
            .iter()
            .flat_map(|c| c.map(linear_to_srgb8))
            .collect();
        let lit_path = out.join(format!("{name}_lit.png"));
        image::save_buffer(
            &lit_path,
            &lit,
            WIDTH,
            HEIGHT,
            image::ExtendedColorType::Rgb8,
        )?;
        let ao: Vec<u16> = frame
            .ao
            .iter()
            .map(|v| (v.clamp(0.0, 1.0) * 65535.0).round() as u16)
            .collect();
        let ao_path = out.join(format!("{name}_ao.png"));
        image::ImageBuffer::<image::Luma<u16>, _>::from_raw(WIDTH, HEIGHT, ao)
            .ok_or("AO buffer has the wrong size")?
            .save(&ao_path)?;
        let mean = frame.ao.iter().sum::<f32>() / frame.ao.len() as f32;
        println!(
            "{name}: wrote {} and {} (mean AO {mean:.3})",
            lit_path.display(),
            ao_path.display()
        );
    }
    Ok(())
}

fn linear_to_srgb8(c: f32) -> u8 {
    (bevy::color::Srgba::gamma_function_inverse(c.clamp(0.0, 1.0)) * 255.0).round() as u8
}
