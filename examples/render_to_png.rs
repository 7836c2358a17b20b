//! Renders a small scene headlessly with SSAO and writes `out/lit.png` (the lit image) and
//! `out/ao.png` (the AO texture as 16-bit grey). Runs on any Vulkan adapter, including
//! lavapipe (Mesa's CPU driver) on a machine without a GPU.
//!
//! `cargo run --example render_to_png [-- OUTPUT_DIR]`

#[allow(dead_code)]
#[path = "../tests/render/harness.rs"]
mod harness;
#[allow(dead_code)]
#[path = "../tests/render/scenes.rs"]
mod scenes;

use std::path::PathBuf;

use bevy_ao::AmbientOcclusion;

const WIDTH: u32 = 640;
const HEIGHT: u32 = 360;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "out".into()));
    std::fs::create_dir_all(&out)?;
    let mut harness = harness::Harness::new(WIDTH, HEIGHT, |world, camera| {
        scenes::demo_scene(world, camera);
        world.entity_mut(camera).insert(AmbientOcclusion::default());
    });
    let frame = harness.render(4);

    let lit: Vec<u8> = frame
        .lit
        .iter()
        .flat_map(|c| c.map(linear_to_srgb8))
        .collect();
    image::save_buffer(
        out.join("lit.png"),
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
    image::ImageBuffer::<image::Luma<u16>, _>::from_raw(WIDTH, HEIGHT, ao)
        .ok_or("AO buffer has the wrong size")?
        .save(out.join("ao.png"))?;
    let mean = frame.ao.iter().sum::<f32>() / frame.ao.len() as f32;
    println!(
        "wrote {} and {} (mean AO {mean:.3})",
        out.join("lit.png").display(),
        out.join("ao.png").display()
    );
    Ok(())
}

fn linear_to_srgb8(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}
