//! The budget's decision rule, free of ECS: fed one observation per frame, it says which rung
//! of the ladder a camera runs and which one it wants compiled next. Tested on scripted timings.

/// Samples of the current rung (past the timings' warm-up) before its median counts: a median
/// of 15 samples of +-20 % noise is within 4 % (one sigma) of the truth.
pub(crate) const MIN_SAMPLES: usize = 15;
/// The median is over the newest this many samples: a lasting rise shows within about half of
/// them (a quarter of a second at 60 frames per second), a spike of a few frames never.
pub(crate) const MEDIAN_OF: usize = 31;
/// Step down when the measured median exceeds the budget by this factor.
pub(crate) const DOWN_ABOVE: f64 = 1.05;
/// Step up only to a rung predicted to take at most this share of the budget (a rung the
/// camera has not run yet: [`TRY_BELOW`]).
pub(crate) const UP_BELOW: f64 = 0.9;
/// Step up to a rung the camera never ran where it is predicted to take at most this share of
/// the budget. Its prediction is the report's ratio, from another device, so only running it
/// can tell; the margin left covers the noise of the current rung's median (a sigma of about
/// 3 % at +-20 % noise), which the prediction is scaled from.
pub(crate) const TRY_BELOW: f64 = 0.95;
/// Seconds after a change before the next step up.
pub(crate) const HOLD_SECONDS: f64 = 1.0;
/// A rung's own measurement predicts it for this many seconds or [`LEARNED_FRAMES`] frames,
/// whichever is longer; older, the report's ratios do.
pub(crate) const LEARNED_SECONDS: f64 = 10.0;
/// On a slow device measuring one rung takes tens of frames, many seconds: in frames, a rung's
/// measurement outlives the measurement of the rung it stepped down to, so the controller does
/// not climb back to a rung it just measured over budget.
pub(crate) const LEARNED_FRAMES: u64 = 240;

/// One frame's view of a camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Observation {
    /// Seconds since any fixed start.
    pub now: f64,
    /// The camera's physical viewport pixels.
    pub pixels: u64,
    /// The budget in ms.
    pub budget_ms: f64,
    /// The current rung's median GPU time in ms at `pixels` and the samples behind it, `None`
    /// until it has one.
    pub measured: Option<(f64, usize)>,
}

/// What the controller holds for a camera.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Controller {
    /// Relative cost of each rung, cheapest first (any unit: only ratios are used).
    costs: Vec<f64>,
    /// The rung the camera runs.
    rung: usize,
    /// The rung wanted next, running once its pipelines are ready.
    pending: Option<usize>,
    /// When the camera last changed rung (or first observed).
    last_change: Option<f64>,
    /// The viewport's pixels at the last observation.
    pixels: Option<u64>,
    /// Each rung's last measured ms per pixel, and when (seconds, frame) it was measured.
    learned: Vec<Option<(f64, f64, u64)>>,
    /// Observations so far.
    frames: u64,
}

impl Controller {
    /// A controller over rungs of these relative costs, starting at the cheapest.
    pub(crate) fn new(costs: &[f64]) -> Self {
        Self::starting_at(costs, 0)
    }

    /// A controller over rungs of these relative costs, starting at `rung`.
    pub(crate) fn starting_at(costs: &[f64], rung: usize) -> Self {
        Self {
            costs: costs.to_vec(),
            rung: rung.min(costs.len().saturating_sub(1)),
            pending: None,
            last_change: None,
            pixels: None,
            learned: vec![None; costs.len()],
            frames: 0,
        }
    }

    /// The rung the camera runs.
    pub(crate) fn rung(&self) -> usize {
        self.rung
    }

    /// The rung waiting for its pipelines, if any.
    pub(crate) fn pending(&self) -> Option<usize> {
        self.pending
    }

    /// The predicted ms of `rung` at `pixels`: its own recent measurement, else the current
    /// measurement (or the newest learned one) times the report's cost ratio.
    pub(crate) fn predicted_ms(&self, rung: usize, pixels: u64, now: f64) -> Option<f64> {
        let pixels = pixels as f64;
        let fresh = |r: usize| {
            self.learned[r]
                .filter(|(_, at, frame)| {
                    now - at <= LEARNED_SECONDS || self.frames - frame <= LEARNED_FRAMES
                })
                .map(|(per_pixel, _, _)| per_pixel)
        };
        if let Some(per_pixel) = fresh(rung) {
            return Some(per_pixel * pixels);
        }
        let (from, per_pixel) = (0..self.costs.len())
            .filter_map(|r| self.learned[r].map(|(p, at, _)| (r, p, at)))
            .max_by(|a, b| a.2.total_cmp(&b.2))
            .map(|(r, p, _)| (r, p))?;
        Some(per_pixel * pixels * self.costs[rung] / self.costs[from])
    }

    /// Takes one frame's observation; `ready(rung)` says whether a rung's pipelines are
    /// compiled. Returns the rung to run this frame.
    pub(crate) fn step(&mut self, seen: Observation, ready: impl Fn(usize) -> bool) -> usize {
        self.frames += 1;
        let resized = self.pixels.is_some_and(|p| p != seen.pixels);
        self.pixels = Some(seen.pixels);
        let since_change = seen.now - *self.last_change.get_or_insert(seen.now);
        let measured = seen
            .measured
            .filter(|(ms, count)| *count >= MIN_SAMPLES && ms.is_finite() && *ms >= 0.0);
        if let Some((ms, _)) = measured {
            self.learned[self.rung] = Some((ms / seen.pixels.max(1) as f64, seen.now, self.frames));
        }
        let budget = seen.budget_ms;
        let fits = |r: usize, share: f64| {
            self.predicted_ms(r, seen.pixels, seen.now)
                .is_some_and(|ms| ms <= share * budget)
        };
        // The most accurate rung of `range` predicted to take at most `share(rung)` of the budget.
        let best_fitting = |range: std::ops::Range<usize>, share: &dyn Fn(usize) -> f64| {
            range.rev().find(|&r| fits(r, share(r)))
        };
        // A rung this camera never ran needs a smaller margin ([`TRY_BELOW`]): else a ratio a
        // tenth too high would keep it out for good. Once measured, it needs the full one.
        let up_share = |r: usize| match self.learned[r] {
            None => TRY_BELOW,
            Some(_) => UP_BELOW,
        };
        let target = match measured {
            // A new viewport: re-plan from the per-pixel costs at once.
            _ if resized => best_fitting(0..self.costs.len(), &|_| UP_BELOW).unwrap_or(0),
            Some((ms, _)) if ms > DOWN_ABOVE * budget => {
                best_fitting(0..self.rung, &|_| 1.0).unwrap_or(0)
            }
            Some(_) if since_change >= HOLD_SECONDS => {
                best_fitting(self.rung + 1..self.costs.len(), &up_share).unwrap_or(self.rung)
            }
            _ => self.pending.unwrap_or(self.rung),
        };
        self.pending = (target != self.rung).then_some(target);
        if let Some(next) = self.pending.filter(|&r| ready(r)) {
            self.rung = next;
            self.pending = None;
            self.last_change = Some(seen.now);
        }
        self.rung
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::TimingStats;

    /// The ladder's relative costs in the tests: those of an earlier committed report's rungs
    /// (the last a full-resolution rung, seven times the one below).
    const COSTS: [f64; 4] = [149.6, 178.4, 231.8, 1648.9];
    const FPS: f64 = 60.0;
    const PIXELS: u64 = 1920 * 1080;

    /// A camera measured as `AoTimings` does: a series per rung and viewport, its first 6
    /// samples after a change dropped, the median of the newest [`MEDIAN_OF`].
    struct Scripted {
        controller: Controller,
        frame: u64,
        samples: Vec<f64>,
        skip: usize,
        pixels: u64,
        changes: Vec<(f64, usize)>,
        fps: f64,
    }

    impl Scripted {
        fn new() -> Self {
            Self {
                fps: FPS,
                controller: Controller::new(&COSTS),
                frame: 0,
                samples: Vec::new(),
                skip: 6,
                pixels: 0,
                changes: Vec::new(),
            }
        }

        fn now(&self) -> f64 {
            self.frame as f64 / self.fps
        }

        /// Runs one frame; the GPU time of the rung that ran is `ms(rung, now)`.
        fn frame(
            &mut self,
            budget_ms: f64,
            pixels: u64,
            ms: impl Fn(usize, f64) -> f64,
            ready: impl Fn(usize, f64) -> bool,
        ) -> usize {
            let now = self.now();
            if pixels != self.pixels {
                (self.pixels, self.samples, self.skip) = (pixels, Vec::new(), 6);
            }
            let newest = self.samples.iter().rev().take(MEDIAN_OF).copied();
            let measured = TimingStats::of(newest).map(|s| (s.median_ms, s.count));
            let before = self.controller.rung();
            let rung = self.controller.step(
                Observation {
                    now,
                    pixels,
                    budget_ms,
                    measured,
                },
                |r| ready(r, now),
            );
            if rung != before {
                (self.samples, self.skip) = (Vec::new(), 6);
                self.changes.push((now, rung));
            }
            let sample = ms(rung, now);
            if self.skip > 0 {
                self.skip -= 1;
            } else {
                self.samples.push(sample);
            }
            self.frame += 1;
            rung
        }

        /// Changes after `from` seconds.
        fn changes_after(&self, from: f64) -> Vec<(f64, usize)> {
            self.changes
                .iter()
                .copied()
                .filter(|c| c.0 > from)
                .collect()
        }
    }

    /// True times in ms at 1080p: the report's ratios, scaled so rung 1 takes 1.2 ms.
    fn true_ms(rung: usize) -> f64 {
        COSTS[rung] / COSTS[1] * 1.2
    }

    /// Deterministic noise in [1 - amplitude, 1 + amplitude] per frame.
    fn noise(frame: u64, amplitude: f64) -> f64 {
        let hash = crate::kernel::pcg_hash(frame as u32) as f64 / u32::MAX as f64;
        1.0 + amplitude * (2.0 * hash - 1.0)
    }

    const ALWAYS: fn(usize, f64) -> bool = |_, _| true;

    /// Bug this catches: a controller that does not climb (stays on its start), that takes a
    /// rung over budget (rung 2 takes 1.56 ms against 1.4), or that climbs without the hold.
    #[test]
    fn steady_timings_settle_on_the_most_accurate_rung_that_fits() {
        let mut camera = Scripted::new();
        for _ in 0..(10.0 * FPS) as usize {
            camera.frame(1.4, PIXELS, |r, _| true_ms(r), ALWAYS);
        }
        assert_eq!(camera.controller.rung(), 1);
        let settled = camera.changes.last().unwrap().0;
        assert!(
            settled <= 1.5,
            "settled at {settled} s: {:?}",
            camera.changes
        );
        // A rung holds a second before stepping up, the first one too.
        assert!(camera.changes[0].0 >= 1.0, "{:?}", camera.changes);
        // A budget past rung 2's time with margin takes rung 2, past every rung the dearest.
        for (budget, rung) in [(1.8, 2), (13.0, 3), (0.5, 0)] {
            let mut camera = Scripted::new();
            for _ in 0..(10.0 * FPS) as usize {
                camera.frame(budget, PIXELS, |r, _| true_ms(r), ALWAYS);
            }
            assert_eq!(camera.controller.rung(), rung, "budget {budget} ms");
        }
    }

    /// Bug this catches: on a slow device (half a frame a second, so measuring a rung takes
    /// 40 s) a rung's measurement forgotten before the rung below it is measured: the controller
    /// climbs back, on the report's ratio, to the rung it just measured over budget, again and
    /// again. Here the top rung really takes three times what the ratio says (a heavy scene
    /// for its back faces); the budget fits the ratio's prediction, not the truth.
    #[test]
    fn a_slow_device_does_not_climb_back_to_a_rung_measured_over_budget() {
        let truth = |r: usize| match r {
            3 => 3.0 * true_ms(3),
            r => true_ms(r),
        };
        let budget = 1.2 * true_ms(3);
        let mut camera = Scripted {
            fps: 0.5,
            ..Scripted::new()
        };
        for _ in 0..230 {
            camera.frame(budget, PIXELS, |r, _| truth(r), ALWAYS);
        }
        let rungs: Vec<usize> = camera.changes.iter().map(|c| c.1).collect();
        assert_eq!(rungs, [3, 2], "{:?}", camera.changes);
    }

    /// Bug this catches: a rung locked out by the report's ratio. Here the top rung's ratio
    /// predicts 93 % of the budget, above the up-step's margin, while it really takes 80 %: the
    /// camera must try it and keep it. Where it really takes 120 %, it must step down and not
    /// try again on the same prediction.
    #[test]
    fn a_rung_never_run_is_tried_where_the_ratio_nearly_fits_and_kept_only_if_it_does() {
        let budget = true_ms(3) / 0.93;
        for (share, kept) in [(0.8, true), (1.2, false)] {
            let truth = |r: usize| match r {
                3 => share * budget,
                r => true_ms(r),
            };
            let mut camera = Scripted::new();
            for _ in 0..(30.0 * FPS) as usize {
                camera.frame(budget, PIXELS, |r, _| truth(r), ALWAYS);
            }
            let rungs: Vec<usize> = camera.changes.iter().map(|c| c.1).collect();
            let expected: &[usize] = if kept { &[3] } else { &[3, 2] };
            assert_eq!(
                rungs, expected,
                "top rung at {share} of the budget: {:?}",
                camera.changes
            );
        }
    }

    /// Bug this catches: decisions on single samples (noise of +-20 % crosses the thresholds
    /// every few frames) or no hold after a change: the rung would flap. Budgets 1.1, 1.45 and
    /// 1.9 ms lie well inside one rung's band; at 1.25 ms rung 1 (1.2 ms) is within the
    /// noise of the up-step margin, where either rung is right but changes must stay a second
    /// apart.
    #[test]
    fn noisy_timings_settle_and_then_change_at_most_once_a_second() {
        for budget in [1.1, 1.25, 1.45, 1.9] {
            let mut camera = Scripted::new();
            for _ in 0..(30.0 * FPS) as usize {
                let frame = camera.frame;
                camera.frame(
                    budget,
                    PIXELS,
                    |r, _| true_ms(r) * noise(frame, 0.2),
                    ALWAYS,
                );
            }
            // Right: it fits, and the next one does not fit with the up-step's margin.
            let rung = camera.controller.rung();
            assert!(true_ms(rung) <= budget, "budget {budget}: rung {rung}");
            assert!(
                rung == 3 || true_ms(rung + 1) > UP_BELOW * budget,
                "budget {budget}: rung {rung}"
            );
            let late = camera.changes_after(3.0);
            if budget != 1.25 {
                assert!(late.is_empty(), "budget {budget}: changes {late:?}");
            }
            for pair in late.windows(2) {
                assert!(pair[1].0 - pair[0].0 >= 1.0, "{:?}", camera.changes);
            }
            assert!(late.len() <= 1, "budget {budget}: changes {late:?}");
        }
    }

    /// Bug this catches: a step down on one spiked frame, or none when the cost stays high.
    #[test]
    fn a_spike_is_ignored_and_a_lasting_rise_steps_down_promptly() {
        let mut camera = Scripted::new();
        let spike =
            |r: usize, t: f64| true_ms(r) * if (5.0..5.02).contains(&t) { 8.0 } else { 1.0 };
        for _ in 0..(10.0 * FPS) as usize {
            camera.frame(1.4, PIXELS, spike, ALWAYS);
        }
        assert_eq!(camera.controller.rung(), 1);
        assert!(camera.changes_after(2.0).is_empty(), "{:?}", camera.changes);
        // From 10 s every rung costs 1.5 times as much: rung 1 (1.8 ms) no longer fits.
        let heavier = |r: usize, t: f64| true_ms(r) * if t >= 10.0 { 1.5 } else { 1.0 };
        let mut camera = Scripted::new();
        for _ in 0..(14.0 * FPS) as usize {
            camera.frame(1.4, PIXELS, heavier, ALWAYS);
        }
        assert_eq!(camera.controller.rung(), 0);
        let down = camera.changes_after(10.0);
        assert_eq!(down.len(), 1, "{:?}", camera.changes);
        assert!(down[0].0 <= 10.0 + 0.3, "stepped down at {} s", down[0].0);
    }

    /// Bug this catches: a resolution change that keeps the old rung (now over budget) until
    /// the hold ends, or one that forgets what was learned per pixel.
    #[test]
    fn a_resolution_change_replans_at_once() {
        let mut camera = Scripted::new();
        // Times scale with pixels: at 1080p rung 2 fits 1.8 ms; at 1440p (1.78x) only rung 0.
        let ms = |pixels: u64| move |r: usize, _| true_ms(r) * pixels as f64 / PIXELS as f64;
        for _ in 0..(5.0 * FPS) as usize {
            camera.frame(1.8, PIXELS, ms(PIXELS), ALWAYS);
        }
        assert_eq!(camera.controller.rung(), 2);
        let larger = 2560 * 1440;
        let resized_at = camera.now();
        for _ in 0..(5.0 * FPS) as usize {
            camera.frame(1.8, larger, ms(larger), ALWAYS);
        }
        assert_eq!(camera.controller.rung(), 0);
        let after = camera.changes_after(resized_at - 1e-9);
        assert_eq!(after.len(), 1, "{:?}", camera.changes);
        assert!(
            after[0].0 - resized_at < 0.02,
            "re-planned at {} s",
            after[0].0
        );
    }

    /// Bug this catches: switching before the next rung's pipelines exist (the frame would
    /// have no AO) or forgetting the wish while they compile.
    #[test]
    fn a_slowly_compiling_rung_waits_while_the_current_one_runs() {
        let mut camera = Scripted::new();
        let compiled_at = 4.0;
        let ready = move |r: usize, t: f64| r == 0 || t >= compiled_at;
        let mut ran = Vec::new();
        for _ in 0..(8.0 * FPS) as usize {
            ran.push((
                camera.now(),
                camera.frame(1.4, PIXELS, |r, _| true_ms(r), ready),
            ));
            if camera.now() < compiled_at && camera.now() > 1.5 {
                assert_eq!(camera.controller.pending(), Some(1));
            }
        }
        assert!(ran.iter().all(|&(t, r)| r == 0 || t >= compiled_at));
        assert_eq!(camera.controller.rung(), 1);
        assert_eq!(camera.changes.len(), 1, "{:?}", camera.changes);
        assert!(camera.changes[0].0 - compiled_at < 0.02);
    }
}
