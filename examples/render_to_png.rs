//! Renders a small scene headlessly with each algorithm and writes, per algorithm,
//! `out/<algorithm>_lit.png` (the lit image) and `out/<algorithm>_ao.png` (the AO texture as
//! 16-bit grey). Runs on any Vulkan adapter, including lavapipe (Mesa's CPU driver) on a machine
//! without a GPU.
//!
//! `cargo run --example render_to_png [-- OUTPUT_DIR]`

#[allow(dead_code)]
#[path = "../tests/render/harness.rs"]
mod harness;
#[allow(dead_code)]
#[path = "../tests/render/scenes.rs"]
mod scenes;

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_ao::{AmbientOcclusion, HbaoSettings, SsaoPlusSettings, SsaoSettings};

const WIDTH: u32 = 640;
const HEIGHT: u32 = 360;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "out".into()));
    std::fs::create_dir_all(&out)?;
    let mut harness = harness::Harness::new(WIDTH, HEIGHT, demo_scene);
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
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// A small demo scene: the crease wall, stairs, columns, a sphere resting on the floor and thin
/// chair-leg-like posts, lit by a sun and ambient light.
fn demo_scene(world: &mut World, camera: Entity) {
    scenes::spawn_floor(world, 40.0);
    scenes::spawn_box(world, Vec3::new(0.0, 0.5, -2.5), Vec3::new(20.0, 1.0, 1.0));
    for step in 0..3 {
        let h = 0.2 * (step + 1) as f32;
        scenes::spawn_box(
            world,
            Vec3::new(-2.0, h / 2.0, -1.6 + 0.4 * step as f32),
            Vec3::new(1.2, h, 0.4),
        );
    }
    let sphere = world
        .resource_mut::<Assets<Mesh>>()
        .add(Sphere::new(0.5).mesh().uv(48, 24));
    let column = world
        .resource_mut::<Assets<Mesh>>()
        .add(Cylinder::new(0.2, 2.0).mesh().resolution(32));
    let material = scenes::grey(world);
    world.spawn((
        Mesh3d(sphere),
        MeshMaterial3d(material.clone()),
        Transform::from_xyz(0.3, 0.5, -0.6),
    ));
    for x in [1.6, 2.4, 3.2] {
        world.spawn((
            Mesh3d(column.clone()),
            MeshMaterial3d(material.clone()),
            Transform::from_xyz(x, 1.0, -1.4),
        ));
    }
    for (x, z) in [(-0.9, 0.5), (-0.5, 0.5), (-0.9, 0.9), (-0.5, 0.9)] {
        scenes::spawn_box(world, Vec3::new(x, 0.25, z), Vec3::new(0.04, 0.5, 0.04));
    }
    scenes::spawn_box(world, Vec3::new(-0.7, 0.52, 0.7), Vec3::new(0.5, 0.04, 0.5));
    scenes::spawn_sun(world, 2000.0, Vec3::new(0.4, -1.0, -0.5));
    world.entity_mut(camera).insert((
        Transform::from_xyz(0.5, 2.2, 3.5).looking_at(Vec3::new(0.0, 0.3, -1.0), Vec3::Y),
        AmbientLight {
            brightness: 1500.0,
            ..default()
        },
    ));
}
