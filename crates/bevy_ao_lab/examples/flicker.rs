//! The image over time on a still camera, the ruler issue #48 asks for: every `AoQuality` level,
//! Bevy's SSAO levels and no AO, each on the same camera (Bevy's recommended AO setup: TAA,
//! `Msaa::Off`, ambient light only, so the lit image follows the AO), and for each the flicker
//! (`bevy_ao_lab::metrics::temporal::flicker`) of the AO texture and of the lit luminance over
//! consecutive frames once TAA has settled: on every pixel that shows a surface, and on the
//! *stable* ones, whose lit value without AO changes by under [`STABLE_LEVELS`] (TAA's jitter
//! alone moves the pixels along edges, which no AO setting causes).
//!
//! `cargo run -p bevy_ao_lab --example flicker -- [--scene showcase|crease|hard-cases|hollow-props]
//! [--size WxH] [--frames N] [--no-taa] [--csv FILE]`
//!
//! Lit flicker is in levels of 255 of sRGB-encoded luminance, as a player's display shows it;
//! `> 4 levels` is the share of pixel-frames that change by more than 4 levels.

use bevy::anti_alias::taa::TemporalAntiAliasing;
use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;
use bevy_ao::{AmbientOcclusion, AoQuality};
use bevy_ao_lab::harness::fixtures::bench_scene;
use bevy_ao_lab::harness::{Frame, Harness, HarnessOptions, luminance};
use bevy_ao_lab::metrics::AoImage;
use bevy_ao_lab::metrics::temporal::flicker;
use bevy_ao_lab::scenes::BenchScene;

/// Frames rendered after a switch before measuring: TAA blends about a tenth a frame, and the
/// AO's own history is 16 frames long.
const SETTLE_FRAMES: u32 = 60;
/// A surface pixel is stable when, without AO, its lit value changes by less than this many
/// levels RMS from frame to frame (TAA's jitter alone moves the pixels along edges).
const STABLE_LEVELS: f64 = 0.5;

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
        camera.remove::<(AmbientOcclusion, ScreenSpaceAmbientOcclusion)>();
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

/// One row's measurements.
struct Measured {
    /// On the stable pixels; `None` without AO (no AO texture to read).
    ao_flicker: Option<f64>,
    /// On every surface pixel.
    lit_flicker: f64,
    /// On the stable pixels.
    lit_flicker_stable: f64,
    /// Share of surface pixel-frames changing by more than 4 levels.
    share_over_4_levels: f64,
}

struct Options {
    scene: BenchScene,
    size: UVec2,
    frames: usize,
    taa: bool,
    csv: Option<String>,
}

fn parse() -> Result<Options, String> {
    let mut options = Options {
        scene: BenchScene::Showcase,
        size: UVec2::new(320, 180),
        frames: 16,
        taa: true,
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
            "--frames" => {
                let frames = value("--frames")?;
                options.frames = frames.parse().map_err(|e| format!("--frames: {e}"))?;
                if options.frames < 2 {
                    return Err("--frames must be at least 2".into());
                }
            }
            "--no-taa" => options.taa = false,
            "--csv" => options.csv = Some(value("--csv")?),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(options)
}

/// sRGB-encoded luminance in levels of 255.
fn display_levels(frame: &Frame) -> Vec<f32> {
    frame
        .lit
        .iter()
        .map(|c| Srgba::gamma_function_inverse(luminance(*c).clamp(0.0, 1.0)) * 255.0)
        .collect()
}

/// The frames of `row` after the camera settled.
fn capture(harness: &mut Harness, options: &Options, row: Row) -> Result<Vec<Frame>, String> {
    row.apply(&mut harness.camera_mut());
    for _ in 0..SETTLE_FRAMES {
        harness.update();
    }
    let mut frames = Vec::new();
    for _ in 0..options.frames * 4 {
        if let Some(frame) = harness.next_readback() {
            frames.push(frame);
        }
        if frames.len() == options.frames {
            break;
        }
    }
    match frames.len() == options.frames {
        true => Ok(frames),
        false => Err(format!(
            "{}: only {} frames read back",
            row.name(),
            frames.len()
        )),
    }
}

/// The frames' values as images.
fn images(frames: &[Frame], values: impl Fn(&Frame) -> Vec<f32>) -> Result<Vec<AoImage>, String> {
    frames
        .iter()
        .map(|f| AoImage::new(f.width, f.height, values(f)).map_err(|e| e.to_string()))
        .collect()
}

/// Each pixel's RMS change between consecutive images.
fn pixel_flicker(images: &[AoImage]) -> Vec<f64> {
    let mut squared = vec![0.0f64; images[0].data.len()];
    for pair in images.windows(2) {
        for (sum, (a, b)) in squared
            .iter_mut()
            .zip(pair[0].data.iter().zip(&pair[1].data))
        {
            *sum += f64::from(b - a).powi(2);
        }
    }
    let pairs = (images.len() - 1) as f64;
    squared.into_iter().map(|s| (s / pairs).sqrt()).collect()
}

/// A row's flicker on every surface pixel and on the stable ones.
fn measure(
    frames: &[Frame],
    row: Row,
    surfaces: &[bool],
    stable: &[bool],
) -> Result<Measured, String> {
    let error = |e: bevy_ao_lab::metrics::MetricsError| e.to_string();
    let lit = images(frames, display_levels)?;
    let over: usize = lit
        .windows(2)
        .map(|pair| {
            (pair[0].data.iter().zip(&pair[1].data).zip(surfaces))
                .filter(|((a, b), s)| **s && (*a - *b).abs() > 4.0)
                .count()
        })
        .sum();
    let pairs = (lit.len() - 1) * surfaces.iter().filter(|s| **s).count().max(1);
    let ao_flicker = match row {
        Row::Off => None,
        _ => Some(flicker(&images(frames, |f| f.ao.clone())?, stable).map_err(error)?),
    };
    Ok(Measured {
        ao_flicker,
        lit_flicker: flicker(&lit, surfaces).map_err(error)?,
        lit_flicker_stable: flicker(&lit, stable).map_err(error)?,
        share_over_4_levels: over as f64 / pairs as f64,
    })
}

fn main() -> Result<(), String> {
    let options = parse()?;
    let taa = options.taa;
    let mut harness = Harness::try_with_options(
        options.size.x,
        options.size.y,
        HarnessOptions::as_shipped(),
        move |world, camera| {
            bench_scene(options.scene)(world, camera);
            if taa {
                world
                    .entity_mut(camera)
                    .insert(TemporalAntiAliasing::default());
            }
        },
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
    rows.push(Row::Off);
    // The surfaces from a camera with AO (one without copies no depth out), then the pixels
    // where the image without AO is stable: TAA's jitter alone changes pixels along edges.
    let probe = capture(&mut harness, &options, Row::Ours(AoQuality::Balanced))?;
    let surfaces: Vec<bool> = probe[0].depth.iter().map(|d| *d > 0.0).collect();
    let off = capture(&mut harness, &options, Row::Off)?;
    let stable: Vec<bool> = pixel_flicker(&images(&off, display_levels)?)
        .iter()
        .zip(&surfaces)
        .map(|(f, s)| *s && *f < STABLE_LEVELS)
        .collect();
    let count = |mask: &[bool]| mask.iter().filter(|m| **m).count();
    println!(
        "{:?} at {}x{}, {} frames after {SETTLE_FRAMES}, TAA {}; {} surface pixels, {} stable \
         (without AO each changes by under {STABLE_LEVELS} levels RMS)",
        options.scene,
        options.size.x,
        options.size.y,
        options.frames,
        if taa { "on" } else { "off" },
        count(&surfaces),
        count(&stable),
    );
    println!("| row | AO flicker, stable | lit flicker (levels), surfaces | stable | > 4 levels |");
    println!("|---|---:|---:|---:|---:|");
    let mut csv = String::from(
        "row,ao_flicker_stable,lit_flicker_levels,lit_flicker_levels_stable,share_over_4_levels\n",
    );
    for row in rows {
        let frames = capture(&mut harness, &options, row)?;
        let measured = measure(&frames, row, &surfaces, &stable)?;
        let ao_flicker = measured
            .ao_flicker
            .map_or("-".into(), |f| format!("{f:.4}"));
        println!(
            "| {} | {ao_flicker} | {:.3} | {:.3} | {:.2} % |",
            row.name(),
            measured.lit_flicker,
            measured.lit_flicker_stable,
            100.0 * measured.share_over_4_levels,
        );
        csv += &format!(
            "{},{},{:.6},{:.6},{:.6}\n",
            row.name(),
            measured
                .ao_flicker
                .map_or(String::new(), |f| format!("{f:.6}")),
            measured.lit_flicker,
            measured.lit_flicker_stable,
            measured.share_over_4_levels,
        );
    }
    if let Some(path) = &options.csv {
        std::fs::write(path, csv).map_err(|e| format!("{path}: {e}"))?;
    }
    Ok(())
}
