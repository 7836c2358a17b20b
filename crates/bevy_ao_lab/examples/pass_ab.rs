//! A paired A/B timing of the AO: the report's configurations named on the command line take
//! turns on one camera (the showcase scene) for a number of rounds, and each is printed with
//! the median time of its main pass (SSAO, SSAO+, HBAO or Bevy's SSAO) and of all its passes,
//! and their median ratios, round by round, to the first (Bevy's motion-vector prepass, which
//! a history needs, is not among them: the report adds it). On a noisy device (lavapipe's
//! ratios move by a quarter or more between report runs) turns within one run are what a
//! shader change can be judged by; the report remains the source of every committed number.
//!
//! ```text
//! cargo run -p bevy_ao_lab --example pass_ab -- [--resolution WxH] [--rounds N] LABEL...
//! ```
//!
//! Without a label it lists the report's labels. Each turn renders 3 frames to settle the
//! timestamps on the new configuration, then keeps the fastest of 4 (a CPU driver's slow
//! frames are other threads' work, not the pass's).

use std::process::ExitCode;

use bevy::pbr::ScreenSpaceAmbientOcclusionQualityLevel;
use bevy::prelude::*;
use bevy_ao::diagnostics::TimingStats;
use bevy_ao::{AoPass, AoPreset};
use bevy_ao_lab::harness::{Harness, fixtures};
use bevy_ao_lab::report::SweepConfig;
use bevy_ao_lab::scenes::BenchScene;

const USAGE: &str = "usage: pass_ab [--resolution WxH] [--rounds N] LABEL...";
/// Frames after a switch before the pass's timestamps are its own.
const SETTLE_FRAMES: u32 = 3;
/// Frames timed per turn; the fastest is kept.
const TIMED_FRAMES: u32 = 4;

struct Args {
    size: UVec2,
    rounds: usize,
    labels: Vec<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        size: UVec2::new(1920, 1080),
        rounds: 4,
        labels: Vec::new(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        let mut value = || it.next().ok_or(format!("{arg}: missing value\n{USAGE}"));
        match arg.as_str() {
            "--resolution" => {
                let text = value()?;
                let (w, h) = text
                    .split_once('x')
                    .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
                    .filter(|&(w, h): &(u32, u32)| w > 0 && h > 0)
                    .ok_or(format!("--resolution {text}: expected WxH"))?;
                args.size = UVec2::new(w, h);
            }
            "--rounds" => {
                let text = value()?;
                args.rounds = text
                    .parse()
                    .ok()
                    .filter(|&n: &usize| n > 0)
                    .ok_or(format!("--rounds {text}: expected a positive count"))?;
            }
            "--help" | "-h" => return Err(USAGE.into()),
            label => args.labels.push(label.into()),
        }
    }
    Ok(args)
}

/// The pass a configuration's time is read from, among `passes` (the configuration's): its
/// algorithm's AO pass, or Bevy's SSAO for the peer.
fn main_pass(passes: &[AoPass]) -> Option<AoPass> {
    passes.iter().copied().find(|pass| {
        matches!(
            pass,
            AoPass::Ssao | AoPass::SsaoPlus | AoPass::Hbao | AoPass::BevySsao
        )
    })
}

/// The median the report uses.
fn median(values: impl IntoIterator<Item = f64>) -> f64 {
    TimingStats::of(values).map_or(f64::NAN, |s| s.median_ms)
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(args) => args,
        Err(message) => {
            eprintln!("{message}");
            return ExitCode::FAILURE;
        }
    };
    let all = SweepConfig::all(
        &[AoPreset::Low, AoPreset::Medium, AoPreset::High],
        &[ScreenSpaceAmbientOcclusionQualityLevel::High],
    );
    if args.labels.is_empty() {
        for config in &all {
            println!("{}", config.label());
        }
        return ExitCode::SUCCESS;
    }
    let mut configs = Vec::new();
    for label in &args.labels {
        let Some(config) = all.iter().find(|c| c.label() == *label) else {
            eprintln!("{label}: not a report label (run without labels for the list)");
            return ExitCode::FAILURE;
        };
        let passes = config.passes();
        let Some(pass) = main_pass(&passes) else {
            eprintln!("{label}: no AO pass to time");
            return ExitCode::FAILURE;
        };
        configs.push((config.clone(), pass, passes));
    }
    let scene = fixtures::bench_scene(BenchScene::Showcase);
    let mut harness = match Harness::try_new(args.size.x, args.size.y, scene) {
        Ok(harness) => harness,
        Err(error) => {
            eprintln!("no renderer: {error}");
            return ExitCode::FAILURE;
        }
    };
    // Per configuration, per round: (main pass, all passes) in ms.
    let mut times: Vec<Vec<(f64, f64)>> = vec![Vec::new(); configs.len()];
    // Round 0 compiles every pipeline and is not kept.
    for round in 0..=args.rounds {
        for ((config, pass, passes), times) in configs.iter().zip(&mut times) {
            config.apply(&mut harness.camera_mut());
            harness.render(SETTLE_FRAMES);
            let fastest = (0..TIMED_FRAMES)
                .filter_map(|_| {
                    harness.render(1);
                    let main = harness.gpu_time(*pass)?;
                    let all: f64 = passes.iter().filter_map(|p| harness.gpu_time(*p)).sum();
                    Some((main, all))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let Some(fastest) = fastest else {
                eprintln!("{}: no GPU time (timestamp queries?)", config.label());
                return ExitCode::FAILURE;
            };
            if round > 0 {
                times.push(fastest);
            }
        }
    }
    println!(
        "showcase at {}x{}, {} rounds; per turn the frame with the fastest main pass of {TIMED_FRAMES}",
        args.size.x, args.size.y, args.rounds
    );
    let first = &times[0];
    for (label, own) in args.labels.iter().zip(&times) {
        let ratio = |pick: fn(&(f64, f64)) -> f64| {
            median(own.iter().zip(first).map(|(t, f)| pick(t) / pick(f)))
        };
        let rounds: Vec<String> = own
            .iter()
            .zip(first)
            .map(|(t, f)| format!("{:.2}", t.0 / f.0))
            .collect();
        println!(
            "{label}: main pass {:.1} ms (x first {:.2}; rounds {}), all passes {:.1} ms (x first {:.2})",
            median(own.iter().map(|t| t.0)),
            ratio(|t| t.0),
            rounds.join(" "),
            median(own.iter().map(|t| t.1)),
            ratio(|t| t.1),
        );
    }
    ExitCode::SUCCESS
}
