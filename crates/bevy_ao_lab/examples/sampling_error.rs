//! The sampling error of HBAO's slices at a game's resolution, the A/B of adaptive slices
//! (`HbaoSampling::Adaptive`) against uniform ones where the report cannot see it: the report
//! scores at 320x180, whose half-resolution grid is 5x3 tiles of 32 texels, too few for the
//! tiles' counts to differ (every tile marched the uniform count there). Here each
//! configuration's final AO on the showcase is compared with the same pipeline converged (the
//! same steps, thickness, resolution and blur with 32 directions, 16 slices), so only the
//! slices' noise differs: RMSE over the surface pixels and over the occluded ones (converged
//! AO below 0.9). Writes `sampling_error.csv` and `sampling_error.md` to OUTPUT_DIR.
//!
//! `cargo run -p bevy_ao_lab --example sampling_error [-- OUTPUT_DIR [WIDTHxHEIGHT]]`

use std::fmt::Write as _;
use std::path::PathBuf;

use bevy_ao::diagnostics::AoConfiguration;
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoPreset, AoResolution, AoThickness, HbaoSampling, HbaoSettings,
};
use bevy_ao_lab::harness::{self, fixtures as scenes};

/// Directions of the converged pass: 16 slices, eight times the presets' two.
const CONVERGED_DIRECTIONS: u32 = 32;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "out".into()));
    let (width, height) = match args.next() {
        Some(size) => {
            let (w, h) = size.split_once('x').ok_or("size: expected WIDTHxHEIGHT")?;
            (w.parse()?, h.parse()?)
        }
        None => (1920, 1080),
    };
    std::fs::create_dir_all(&out)?;
    let mut harness = harness::Harness::try_new(
        width,
        height,
        scenes::bench_scene(scenes::BenchScene::Showcase),
    )?;
    let mut csv = String::from(
        "configuration,directions,sampling,rmse_surface,rmse_occluded,bias_occluded,pixels,occluded_pixels\n",
    );
    let mut table = format!(
        "Showcase at {width}x{height}, lavapipe: each row's final AO against the same pipeline \
         with {CONVERGED_DIRECTIONS} directions (its sampling error only).\n\n\
         | configuration | RMSE, surface | RMSE, occluded | bias, occluded |\n|---|---:|---:|---:|\n"
    );
    let half = AmbientOcclusion::hbao(HbaoSettings::default()).with_resolution(AoResolution::Half);
    let bases = [
        half.with_preset(AoPreset::Low),
        half.with_preset(AoPreset::Medium),
        half.with_preset(AoPreset::Medium)
            .with_thickness(AoThickness::back_faces()),
    ];
    for base in bases {
        let AoAlgorithm::Hbao(hbao) = base.algorithm else {
            unreachable!("HBAO bases")
        };
        let with = |directions, sampling| AmbientOcclusion {
            algorithm: AoAlgorithm::Hbao(HbaoSettings {
                directions,
                sampling,
                ..hbao
            }),
            ..base
        };
        harness
            .camera_mut()
            .insert(with(CONVERGED_DIRECTIONS, HbaoSampling::Uniform));
        let converged = harness.render(6);
        let surface: Vec<usize> = (0..converged.ao.len())
            .filter(|&i| converged.depth[i] > 0.0)
            .collect();
        let occluded: Vec<usize> = surface
            .iter()
            .copied()
            .filter(|&i| converged.ao[i] < 0.9)
            .collect();
        for (directions, sampling) in [
            (hbao.directions, HbaoSampling::Uniform),
            (hbao.directions, HbaoSampling::Adaptive),
            (2 * hbao.directions, HbaoSampling::Uniform),
        ] {
            let settings = with(directions, sampling);
            harness.camera_mut().insert(settings);
            // Adaptive slices read the frame before: several frames, the last one scored.
            let frame = harness.render(8);
            let rmse = |pixels: &[usize]| {
                let sum: f64 = pixels
                    .iter()
                    .map(|&i| f64::from(frame.ao[i] - converged.ao[i]).powi(2))
                    .sum();
                (sum / pixels.len().max(1) as f64).sqrt()
            };
            let bias = occluded
                .iter()
                .map(|&i| f64::from(frame.ao[i] - converged.ao[i]))
                .sum::<f64>()
                / occluded.len().max(1) as f64;
            let label = AoConfiguration::of(&settings).to_string();
            let (surface_rmse, occluded_rmse) = (rmse(&surface), rmse(&occluded));
            writeln!(
                csv,
                "{label},{directions},{},{surface_rmse:.5},{occluded_rmse:.5},{bias:.5},{},{}",
                sampling.name(),
                surface.len(),
                occluded.len()
            )?;
            writeln!(
                table,
                "| `{label}` | {surface_rmse:.4} | {occluded_rmse:.4} | {bias:+.4} |"
            )?;
            println!("{label}: RMSE {surface_rmse:.4} surface, {occluded_rmse:.4} occluded");
        }
    }
    std::fs::write(out.join("sampling_error.csv"), csv)?;
    std::fs::write(out.join("sampling_error.md"), table)?;
    println!("wrote {}", out.join("sampling_error.md").display());
    Ok(())
}
