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

/// Runs frames until the budget settles on a rung that `accept` takes (at most `frames`), and
/// returns how many it took and the status then.
fn settle_where(
    harness: &mut Harness,
    frames: usize,
    what: &str,
    accept: impl Fn(AoQuality) -> bool,
) -> (usize, AoBudgetStatus) {
    for frame in 0..frames {
        harness.update();
        let now = status(harness);
        if accept(now.rung) && now.state == AoBudgetState::Settled {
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
    settle_where(harness, frames, &format!("{what} ({rung:?})"), |r| {
        r == rung
    })
    .0
}

/// The rung's median AO time over 60 frames, as the budget runs it (the camera's own settings).
fn held_median(harness: &mut Harness, rung: AoQuality) -> f64 {
    let settings = rung.settings();
    let samples: Vec<f64> = (0..60)
        .filter_map(|_| {
            harness.update();
            assert_eq!(
                status(harness).rung,
                rung,
                "the rung changed after settling"
            );
            frame_ao_ms(harness, &settings)
        })
        .collect();
    median(samples)
}

/// Bugs this catches: a controller that never leaves its first rung on real timings, that takes
/// a rung over budget, that does not climb when the budget rises past the next rung (or whose
/// warm-up never reports the next rung's pipelines ready), and that does not come back down.
#[test]
fn a_budget_between_two_rungs_holds_the_lower_and_a_larger_one_climbs() {
    let mut harness = Harness::new(SIZE.0, SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let [_, _, (high, high_cost), (ultra, ultra_cost)] = AO_LADDER;
    // One CI run read Ultra at 1.4x High (2.1x alone), below its own time alone, so not load
    // alone: Ultra runs once before it is measured (its back-face phase's meshes queued), and
    // the two are measured in turns, twice each, the mean of each kept.
    measure(&mut harness, ultra.settings(), 4);
    let (mut high_ms, mut ultra_ms) = (0.0, 0.0);
    for _ in 0..2 {
        high_ms += measure(&mut harness, high.settings(), 10) / 2.0;
        ultra_ms += measure(&mut harness, ultra.settings(), 8) / 2.0;
    }
    // Ultra is High's counts with back faces: their pass and the second layer's reads (1.4x
    // High here since the layer is on the half-resolution grid). The budget between them must
    // sit clear of both by more than the down-step's 5 % and a 15-sample median's 4 % noise:
    // a ratio of 1.25 puts it 11.8 % from each.
    assert!(
        ultra_ms > 1.25 * high_ms,
        "Ultra ({ultra_ms:.2} ms) should cost a quarter again as much as High ({high_ms:.2} ms) \
         here"
    );
    // Between High and Ultra, clear of both.
    let between = (high_ms * ultra_ms).sqrt();
    harness.camera_mut().insert(AoBudget::ms(between as f32));
    let frames = settle_on(&mut harness, high, 200, "budget between High and Ultra");
    let median = held_median(&mut harness, high);
    eprintln!(
        "budget: High {high_ms:.2} ms, Ultra {ultra_ms:.2} ms; a budget of {between:.2} ms \
         settled on High in {frames} frames, median {median:.2} ms"
    );
    assert!(
        median <= 1.1 * between,
        "median {median:.2} ms over a budget of {between:.2} ms (settled in {frames} frames)"
    );
    // Past Ultra's measured time, and past what High's time predicts for it (the ladder's
    // ratio), both with the up-step's 10 % margin.
    let predicted_ultra = high_ms * ultra_cost / high_cost;
    let past = 1.25 * ultra_ms.max(predicted_ultra);
    harness.camera_mut().insert(AoBudget::ms(past as f32));
    let frames = settle_on(&mut harness, ultra, 200, "budget past Ultra");
    let median = held_median(&mut harness, ultra);
    eprintln!("budget: {past:.2} ms settled on Ultra in {frames} frames, median {median:.2} ms");
    assert!(
        median <= 1.1 * past,
        "median {median:.2} ms over {past:.2} ms"
    );
    // And back: the budget between the two again steps down from Ultra, to High or, where
    // High's own time measured while it ran reads above 90 % of the budget (one CI run read
    // it 26 % above its time alone), to a cheaper rung; either fits the budget.
    harness.camera_mut().insert(AoBudget::ms(between as f32));
    let (frames, now) = settle_where(&mut harness, 100, "budget lowered again", |r| r != ultra);
    eprintln!("budget: back to {between:.2} ms, settled on {now:?} in {frames} frames");
    let measured = now.measured_ms.expect("a settled rung has a measured time");
    assert!(
        f64::from(measured) <= 1.1 * between,
        "back down on {:?} at {measured:.2} ms over {between:.2} ms",
        now.rung
    );
}
