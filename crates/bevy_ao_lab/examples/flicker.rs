//! The image over time on a still camera with TAA (`bevy_ao_lab::harness::still_taa`): every
//! `AoQuality` level, Bevy's SSAO levels and no AO, each on the same camera (TAA, `Msaa::Off`,
//! ambient light only, so the lit image follows the AO), scored for flicker and grain of the AO
//! texture and of the lit image, and for the skill of its last frame and of its frames' mean.
//!
//! `cargo run -p bevy_ao_lab --example flicker -- [--scene showcase|crease|hard-cases|hollow-props]
//! [--size WxH] [--rays N] [--only NAME,NAME] [--csv FILE]`
//!
//! `--only` keeps the rows whose name contains one of the given words (no AO always runs);
//! `--rays` is each of the grain reference's two seeds' rays per pixel (1024). Bevy's rows are
//! scored against the reference at Bevy's reach, ours at the report's radius.

use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;
use bevy_ao::{AmbientOcclusion, AoQuality};
use bevy_ao_lab::harness::fixtures::bench_scene;
use bevy_ao_lab::harness::still_taa::{
    MEASURED_FRAMES, SETTLE_FRAMES, STABLE_LEVELS, StillTaaRuler,
};
use bevy_ao_lab::harness::{Harness, HarnessOptions};
use bevy_ao_lab::report::{BEVY_SSAO_RADIUS, REPORT_RADIUS};
use bevy_ao_lab::scenes::BenchScene;

/// What the camera runs in one row.
#[derive(Clone, Copy, Debug)]
enum Row {
    Off,
    Ours(AoQuality),
    Bevy(ScreenSpaceAmbientOcclusionQualityLevel),
}

impl Row {
    fn name(self) -> String {
        match self {
            Row::Off => "no AO".into(),
            Row::Ours(level) => format!("bevy_ao {}", level.name()),
            Row::Bevy(level) => format!("Bevy SSAO {level:?}"),
        }
    }

    fn apply(self, camera: &mut EntityWorldMut) {
        match self {
            Row::Off => {}
            Row::Ours(level) => {
                camera.insert(AmbientOcclusion::from(level));
            }
            Row::Bevy(quality_level) => {
                camera.insert(ScreenSpaceAmbientOcclusion {
                    quality_level,
                    ..default()
                });
            }
        }
    }
}

struct Options {
    scene: BenchScene,
    size: UVec2,
    rays: u32,
    only: Vec<String>,
    csv: Option<String>,
}

fn parse() -> Result<Options, String> {
    let mut options = Options {
        scene: BenchScene::Showcase,
        size: UVec2::new(320, 180),
        rays: 1024,
        only: Vec::new(),
        csv: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--scene" => {
                options.scene = match value("--scene")?.as_str() {
                    "showcase" => BenchScene::Showcase,
                    "crease" => BenchScene::Crease,
                    "hard-cases" => BenchScene::HardCases,
                    "hollow-props" => BenchScene::HollowProps,
                    other => return Err(format!("unknown scene {other}")),
                }
            }
            "--size" => {
                let text = value("--size")?;
                let (w, h) = text.split_once('x').ok_or("--size is WxH")?;
                let parse = |s: &str| s.parse::<u32>().map_err(|e| format!("--size: {e}"));
                options.size = UVec2::new(parse(w)?, parse(h)?);
                if options.size.min_element() < 8 {
                    return Err("--size must be at least 8x8".into());
                }
            }
            "--rays" => {
                let rays = value("--rays")?;
                options.rays = rays.parse().map_err(|e| format!("--rays: {e}"))?;
                if options.rays == 0 {
                    return Err("--rays must be at least 1".into());
                }
            }
            "--only" => {
                options.only = value("--only")?.split(',').map(str::to_string).collect();
            }
            "--csv" => options.csv = Some(value("--csv")?),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(options)
}

fn main() -> Result<(), String> {
    let options = parse()?;
    let mut harness = Harness::try_with_options(
        options.size.x,
        options.size.y,
        HarnessOptions::as_shipped(),
        bench_scene(options.scene),
    )?;
    let mut rows: Vec<Row> = AoQuality::ALL.map(Row::Ours).into();
    rows.extend(
        [
            ScreenSpaceAmbientOcclusionQualityLevel::Low,
            ScreenSpaceAmbientOcclusionQualityLevel::Medium,
            ScreenSpaceAmbientOcclusionQualityLevel::High,
            ScreenSpaceAmbientOcclusionQualityLevel::Ultra,
        ]
        .map(Row::Bevy),
    );
    rows.retain(|row| {
        options.only.is_empty() || options.only.iter().any(|word| row.name().contains(word))
    });
    rows.push(Row::Off);
    let ruler = StillTaaRuler::new(
        &mut harness,
        options.rays,
        &[REPORT_RADIUS, BEVY_SSAO_RADIUS],
    )?;
    let (surfaces, stable) = ruler.pixel_counts();
    let noise = ruler.reference_noise();
    println!(
        "{:?} at {}x{}, {MEASURED_FRAMES} frames after {SETTLE_FRAMES}, TAA on; {surfaces} \
         surface pixels, {stable} stable (without AO each changes by under {STABLE_LEVELS} \
         levels RMS); the grain reference's own noise ({} rays per pixel in all), {:.4} in AO \
         and {:.3} levels lit, is taken out of each row's",
        options.scene,
        options.size.x,
        options.size.y,
        2 * options.rays,
        noise.0,
        noise.1,
    );
    println!(
        "| row | AO flicker | lit flicker (levels) | > 4 levels | AO grain | lit grain (levels) \
         | skill, last frame | skill, frames' mean |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    let mut csv = String::from(
        "row,ao_flicker,lit_flicker_levels,share_over_4_levels,ao_grain,lit_grain_levels,\
         skill_last_frame,skill_frames_mean\n",
    );
    for row in rows {
        let radius = match row {
            Row::Bevy(_) => BEVY_SSAO_RADIUS,
            _ => REPORT_RADIUS,
        };
        let score = ruler
            .measure(&mut harness, radius, !matches!(row, Row::Off), &|camera| {
                row.apply(camera)
            })
            .map_err(|e| format!("{}: {e}", row.name()))?;
        let skill = |m: Option<bevy_ao_lab::metrics::SurfaceMetrics>| m.map(|m| m.skill);
        let shown = |value: Option<f64>, digits: usize| {
            value.map_or("-".into(), |f| format!("{f:.digits$}"))
        };
        println!(
            "| {} | {} | {:.3} | {:.2} % | {} | {:.3} | {} | {} |",
            row.name(),
            shown(score.ao_flicker, 4),
            score.lit_flicker,
            100.0 * score.lit_over_4_levels,
            shown(score.ao_grain, 4),
            score.lit_grain,
            shown(skill(score.last_frame), 3),
            shown(skill(score.converged), 3),
        );
        let listed = |value: Option<f64>| value.map_or(String::new(), |f| format!("{f:.6}"));
        csv += &format!(
            "{},{},{:.6},{:.6},{},{:.6},{},{}\n",
            row.name(),
            listed(score.ao_flicker),
            score.lit_flicker,
            score.lit_over_4_levels,
            listed(score.ao_grain),
            score.lit_grain,
            listed(skill(score.last_frame)),
            listed(skill(score.converged)),
        );
    }
    ruler.finish(&mut harness);
    if let Some(path) = &options.csv {
        std::fs::write(path, csv).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}
