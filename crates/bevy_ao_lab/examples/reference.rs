//! Ray-traces the reference AO of the showcase scene and compares each algorithm with it: writes
//! `out/reference/reference_ao.png` (16-bit), per algorithm `<name>_ao.png` and a false-colour
//! `<name>_error.png` (red: brighter than the truth, blue: darker), and prints the metrics and
//! the tracer's speed.
//!
//! `cargo run -p bevy_ao_lab --example reference [-- OUTPUT_DIR [RAYS_PER_PIXEL]]`

use std::path::PathBuf;
use std::time::Instant;

use bevy_ao::{AmbientOcclusion, AoBlur, HbaoSettings, SsaoPlusSettings, SsaoSettings};
use bevy_ao_lab::ground_truth::{
    ReferenceCamera, ReferenceScene, ReferenceSettings, render_reference,
};
use bevy_ao_lab::harness::{self, fixtures as scenes};
use bevy_ao_lab::metrics::{AoImage, compare, write_error_map};

const SIZE: u32 = 256;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "out/reference".into()));
    let rays_per_pixel = args.next().map(|n| n.parse()).transpose()?.unwrap_or(256);
    std::fs::create_dir_all(&out)?;

    let mut harness = harness::Harness::try_new(
        SIZE,
        SIZE,
        scenes::bench_scene(scenes::BenchScene::Showcase),
    )?;
    harness.render(2);
    let camera = harness.camera;
    let world = harness.app.world_mut();
    let scene = ReferenceScene::from_world(world)?;
    let reference_camera = ReferenceCamera::from_world(world, camera)?;
    let settings = ReferenceSettings {
        radius: 0.5,
        rays_per_pixel,
        seed: 1,
    };
    let start = Instant::now();
    let reference = render_reference(&scene, &reference_camera, &settings);
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "reference: {SIZE}x{SIZE}, {rays_per_pixel} rays/pixel, {} triangles, {} rays in {seconds:.2} s \
         = {:.2} Mrays/s on {} threads",
        scene.triangle_count(),
        reference.rays,
        reference.rays as f64 / seconds / 1e6,
        rayon::current_num_threads(),
    );
    let truth = AoImage::new(SIZE, SIZE, reference.ao.clone())?;
    truth.write_png16(out.join("reference_ao.png"))?;

    // Every algorithm at the reference's radius, so the comparison is like for like.
    let algorithms = [
        AmbientOcclusion::ssao(SsaoSettings::default()),
        AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
        AmbientOcclusion::hbao(HbaoSettings {
            radius: settings.radius,
            ..HbaoSettings::default()
        }),
    ];
    for settings in algorithms {
        for blur in [AoBlur::None, settings.blur] {
            harness.camera_mut().insert(settings.with_blur(blur));
            let frame = harness.render(4);
            let image = AoImage::new(SIZE, SIZE, frame.ao)?;
            let name = format!("{}_{}", settings.algorithm.name(), blur.name());
            image.write_png16(out.join(format!("{name}_ao.png")))?;
            write_error_map(&image, &truth, 0.5, out.join(format!("{name}_error.png")))?;
            let m = compare(&image, &truth)?;
            println!(
                "{name:>16}: rmse {:.3}  bias {:+.3}  ssim {:.3}  psnr {:.1} dB  within 0.05 {:.0} %",
                m.rmse,
                m.bias,
                m.ssim,
                m.psnr,
                m.within_0_05 * 100.0
            );
        }
    }
    println!(
        "silhouette pixels (reference and rasteriser disagree): {}",
        reference.surface_mismatches(&harness.render(1).depth, 1e-3)
    );
    Ok(())
}
