//! The time budget on real GPU times: lavapipe's timestamps, the controller and the pipeline
//! warm-up together. The budgets are set from the rungs' times measured first in the same test,
//! so the checks hold on any device.

use bevy::prelude::*;

use bevy_ao::diagnostics::camera_passes;
use bevy_ao::{AO_LADDER, AmbientOcclusion, AoBudget, AoBudgetState, AoBudgetStatus, AoQuality};

use crate::harness::Harness;
use crate::scenes;

/// Large enough that the rungs' times differ by their work, not by fixed costs.
const SIZE: (u32, u32) = (640, 360);

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// The camera's AO time this frame: the sum of the newest GPU time of each AO pass `settings`
/// run (what the budget counts), `None` until each pass has one.
fn frame_ao_ms(harness: &Harness, settings: &AmbientOcclusion) -> Option<f64> {
    camera_passes(settings, false, false, false)
        .into_iter()
        .map(|pass| harness.gpu_time(pass))
        .sum()
}

/// The median AO time of `frames` frames of `settings`, after frames enough for its pipelines
/// and the timestamps' lag.
fn measure(harness: &mut Harness, settings: AmbientOcclusion, frames: usize) -> f64 {
    harness.camera_mut().insert(settings);
    harness.render(8);
    let samples: Vec<f64> = (0..frames)
        .filter_map(|_| {
            harness.update();
            frame_ao_ms(harness, &settings)
        })
        .collect();
    assert!(samples.len() >= frames / 2, "{settings:?}: {samples:?}");
    median(samples)
}

fn status(harness: &mut Harness) -> AoBudgetStatus {
    *harness
        .camera_mut()
        .get::<AoBudgetStatus>()
        .expect("a budgeted camera has a status")
}

/// Runs frames until the budget settles with a status that `accept` takes (at most `frames`),
/// and returns how many it took and the status then.
fn settle_where(
    harness: &mut Harness,
    frames: usize,
    what: &str,
    accept: impl Fn(&AoBudgetStatus) -> bool,
) -> (usize, AoBudgetStatus) {
    for frame in 0..frames {
        harness.update();
        let now = status(harness);
        if accept(&now) && now.state == AoBudgetState::Settled {
            return (frame, now);
        }
    }
    panic!(
        "{what}: not settled after {frames} frames: {:?}",
        status(harness)
    );
}

/// Runs frames until the budget settles on `rung` (at most `frames`), and returns how many it
/// took.
fn settle_on(harness: &mut Harness, rung: AoQuality, frames: usize, what: &str) -> usize {
    settle_where(harness, frames, &format!("{what} ({rung:?})"), |s| {
        s.rung == rung
    })
    .0
}

/// The rung's place on [`AO_LADDER`], cheapest first.
fn ladder_index(rung: AoQuality) -> usize {
    AO_LADDER
        .iter()
        .position(|(r, _)| *r == rung)
        .expect("the budget only sets rungs of the ladder")
}

/// The median AO time over 60 frames, as the budget runs it (the camera's rung's own
/// settings), while every frame's rung is one `accept` takes.
fn held_median(harness: &mut Harness, accept: impl Fn(AoQuality) -> bool) -> f64 {
    let samples: Vec<f64> = (0..60)
        .filter_map(|_| {
            harness.update();
            let rung = status(harness).rung;
            assert!(accept(rung), "the rung left the settled range: {rung:?}");
            frame_ao_ms(harness, &rung.settings())
        })
        .collect();
    median(samples)
}

/// Bugs this catches: a controller that never leaves its first rung on real timings, that takes
/// a rung over budget, that does not climb when the budget rises past the top rung (or whose
/// warm-up never reports the next rung's pipelines ready), and that does not come back down.
#[test]
fn a_budget_between_two_rungs_holds_one_that_fits_and_a_larger_one_climbs() {
    let mut harness = Harness::new(SIZE.0, SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    // Every rung is measured in turns, twice, the mean of each kept: one CI run read Ultra
    // below its time alone, so not load alone. Ultra runs once first (its back-face phase's
    // meshes queued).
    measure(&mut harness, AoQuality::Ultra.settings(), 4);
    let mut rung_ms = [0.0; AO_LADDER.len()];
    for _ in 0..2 {
        for ((rung, _), ms) in AO_LADDER.iter().zip(&mut rung_ms) {
            *ms += measure(&mut harness, rung.settings(), 8) / 2.0;
        }
    }
    // The rung above the first and the top one: since the bitmask maps one segment per
    // sample, Ultra read only 1.22x High on CI, too close for a budget between them, while
    // Ultra over Balanced is 1.8x alone. The budget between them must sit clear of both by
    // more than the down-step's 5 % and a 15-sample median's 4 % noise: a ratio of 1.25 puts
    // it 11.8 % from each. High, between them, may fit it or not.
    let (step, top) = (1, AO_LADDER.len() - 1);
    let [(lower, lower_cost), (upper, upper_cost)] = [AO_LADDER[step], AO_LADDER[top]];
    let [lower_ms, upper_ms] = [rung_ms[step], rung_ms[top]];
    eprintln!("budget: rungs measured {rung_ms:.2?} ms; between {lower:?} and {upper:?}");
    assert!(
        upper_ms > 1.25 * lower_ms,
        "{upper:?} ({upper_ms:.2} ms) should cost a quarter again as much as {lower:?} \
         ({lower_ms:.2} ms) here"
    );
    // Between the two, clear of both.
    let between = (lower_ms * upper_ms).sqrt();
    harness.camera_mut().insert(AoBudget::ms(between as f32));
    // The camera leaves the first rung and holds one below the top (High, when it fits, may
    // follow Balanced).
    let between_rungs = |r| (step..top).contains(&ladder_index(r));
    let (frames, now) = settle_where(&mut harness, 200, "budget between two rungs", |s| {
        between_rungs(s.rung)
    });
    let median = held_median(&mut harness, between_rungs);
    eprintln!(
        "budget: {lower:?} {lower_ms:.2} ms, {upper:?} {upper_ms:.2} ms; a budget of \
         {between:.2} ms settled on {:?} in {frames} frames, median {median:.2} ms",
        now.rung
    );
    assert!(
        median <= 1.1 * between,
        "median {median:.2} ms over a budget of {between:.2} ms (settled in {frames} frames)"
    );
    // Past the top rung's measured time, and past what the lower's predicts for it (the ladder's
    // ratio), both with the up-step's 10 % margin.
    let predicted_upper = lower_ms * upper_cost / lower_cost;
    let past = 1.25 * upper_ms.max(predicted_upper);
    harness.camera_mut().insert(AoBudget::ms(past as f32));
    let frames = settle_on(&mut harness, upper, 200, "budget past the top rung");
    let median = held_median(&mut harness, |r| r == upper);
    eprintln!(
        "budget: {past:.2} ms settled on {upper:?} in {frames} frames, median {median:.2} ms"
    );
    assert!(
        median <= 1.1 * past,
        "median {median:.2} ms over {past:.2} ms"
    );
    // And back: the budget between the two again steps down from the top rung, to one whose
    // time measured while it ran fits the budget (one CI run read High 26 % above its time
    // alone, and the controller rightly went on to Balanced), or keeps the top rung only where
    // its time measured now fits (a CI run that shared the cores with another test measured
    // Ultra at 40.7 ms first and 30.7 ms here, under the budget of 32.3 ms).
    harness.camera_mut().insert(AoBudget::ms(between as f32));
    let (frames, now) = settle_where(&mut harness, 100, "budget lowered again", |s| {
        ladder_index(s.rung) < top || s.measured_ms.is_some_and(|ms| f64::from(ms) <= between)
    });
    eprintln!("budget: back to {between:.2} ms, settled on {now:?} in {frames} frames");
    let measured = now.measured_ms.expect("a settled rung has a measured time");
    assert!(
        f64::from(measured) <= 1.1 * between,
        "back down on {:?} at {measured:.2} ms over {between:.2} ms",
        now.rung
    );
}
