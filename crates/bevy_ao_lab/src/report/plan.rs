//! What a sweep renders ([`SweepPlan`]): configurations x resolutions of one scene, in which
//! order, in how many rounds, with how many samples.

use bevy::pbr::ScreenSpaceAmbientOcclusionQualityLevel;
use bevy::prelude::*;

use bevy_ao::{AoAlgorithm, AoPreset, AoQuality, HbaoEstimator};

use super::{
    COMPARISON_RESOLUTION, FLOOR_SAMPLE_FACTOR, FULL_PLAN_ROUNDS, QUICK_RESOLUTION,
    SEED_RESOLUTIONS, SweepConfig,
};

/// What a sweep renders: configurations x resolutions of one scene from one viewpoint.
#[derive(Clone, Debug)]
pub struct SweepPlan {
    /// The scene's name (a report column).
    pub scene: String,
    /// The camera's pose (Bevy's default perspective projection).
    pub camera_pose: Transform,
    /// What the camera runs, in order.
    pub configs: Vec<SweepConfig>,
    /// Resolutions timed for every configuration.
    pub resolutions: Vec<UVec2>,
    /// The resolution at which AO images are kept for the error comparison (also timed).
    pub error_resolution: UVec2,
    /// Timing samples per step, after warm-up ([`FLOOR_SAMPLE_FACTOR`] times as many for the
    /// floor).
    pub samples: usize,
    /// Resolutions above this many pixels are timed only for the high preset of SSAO, SSAO+
    /// and HBAO's cosine estimator (and Bevy's SSAO and the floor): the scaling lines need
    /// them, and a 4K frame takes seconds on a CPU driver.
    pub all_presets_up_to_pixels: u64,
    /// The resolution whose steps run in [`rounds`](Self::rounds) interleaved rounds.
    pub round_resolution: UVec2,
    /// Rounds at [`round_resolution`](Self::round_resolution): every configuration once per
    /// round, their rows merged into one (the median of the rounds' medians), so a slow minute
    /// of a shared machine shifts every configuration a little instead of the few it lands on
    /// (the same pass moved by 20 % between neighbouring steps of one run on lavapipe). 1 (or
    /// 0) runs each step once.
    pub rounds: usize,
}

impl SweepPlan {
    /// Timing samples for a configuration: [`samples`](Self::samples), times
    /// [`FLOOR_SAMPLE_FACTOR`] for the floor.
    pub fn samples_for(&self, config: &SweepConfig) -> usize {
        match config {
            SweepConfig::Floor | SweepConfig::FloorMotionVectors => {
                self.samples * FLOOR_SAMPLE_FACTOR
            }
            _ => self.samples,
        }
    }

    /// A few minutes on 2 cores with lavapipe: every [`AoQuality`] level (the choice a game
    /// makes for its scene), the high presets, Bevy's Low and High and the floor, at 320x180
    /// and 640x360.
    pub fn quick(scene: impl Into<String>, camera_pose: Transform) -> Self {
        let mut configs = SweepConfig::all(
            &[AoPreset::High],
            &[
                ScreenSpaceAmbientOcclusionQualityLevel::Low,
                ScreenSpaceAmbientOcclusionQualityLevel::High,
            ],
        );
        // The levels first, where a user's table starts; a history brings the motion vectors'
        // floor.
        let levels: Vec<SweepConfig> = AoQuality::ALL
            .map(|level| SweepConfig::of_settings(level.settings()))
            .into_iter()
            .filter(|level| !configs.contains(level))
            .collect();
        configs.splice(0..0, levels);
        SweepConfig::add_motion_vector_floor(&mut configs);
        Self {
            scene: scene.into(),
            camera_pose,
            configs,
            resolutions: vec![UVec2::new(640, 360)],
            error_resolution: QUICK_RESOLUTION,
            samples: 5,
            all_presets_up_to_pixels: u64::MAX,
            round_resolution: COMPARISON_RESOLUTION,
            rounds: 1,
        }
    }

    /// Every preset and Bevy quality level at the seed's six resolutions (low and medium presets
    /// up to 1920x1080, where the report compares every configuration).
    pub fn full(scene: impl Into<String>, camera_pose: Transform) -> Self {
        Self {
            scene: scene.into(),
            camera_pose,
            configs: SweepConfig::all(
                &[AoPreset::Low, AoPreset::Medium, AoPreset::High],
                &[
                    ScreenSpaceAmbientOcclusionQualityLevel::Low,
                    ScreenSpaceAmbientOcclusionQualityLevel::Medium,
                    ScreenSpaceAmbientOcclusionQualityLevel::High,
                    ScreenSpaceAmbientOcclusionQualityLevel::Ultra,
                ],
            ),
            resolutions: SEED_RESOLUTIONS.to_vec(),
            error_resolution: QUICK_RESOLUTION,
            // A 4K frame takes seconds on lavapipe; 5 samples keep the full run under an hour.
            samples: 5,
            all_presets_up_to_pixels: COMPARISON_RESOLUTION.x as u64
                * COMPARISON_RESOLUTION.y as u64,
            // The goals' ratios are read at 1080p: three rounds, the fewest a median has.
            round_resolution: COMPARISON_RESOLUTION,
            rounds: FULL_PLAN_ROUNDS,
        }
    }

    /// The same plan with only the configurations whose label ([`SweepConfig::label`])
    /// contains one of `parts`, and the floor and Bevy's SSAO, which every table compares
    /// against: a partial rerun. A budget kept keeps the rows of its ladder's rungs, which
    /// score it.
    pub fn only(mut self, parts: &[String]) -> Self {
        let named = |config: &SweepConfig| parts.iter().any(|part| config.label().contains(part));
        let budgets = self
            .configs
            .iter()
            .any(|c| matches!(c, SweepConfig::Budget { .. }) && named(c));
        let rung = |config: &SweepConfig| {
            config
                .ours()
                .is_some_and(|s| bevy_ao::AO_LADDER.iter().any(|(q, _)| q.settings() == s))
        };
        self.configs.retain(|config| match config {
            SweepConfig::Default | SweepConfig::Ao { .. } => {
                named(config) || (budgets && rung(config))
            }
            SweepConfig::Budget { .. } => named(config),
            SweepConfig::BevySsao(_) | SweepConfig::Floor => true,
            // The motion vectors' cost, while a configuration with a history stays.
            SweepConfig::FloorMotionVectors => parts.iter().any(|part| {
                SweepConfig::all(&AoPreset::ALL, &[])
                    .iter()
                    .any(|c| c.temporal_settings().is_some() && c.label().contains(part))
            }),
        });
        self
    }

    /// The same plan with only the error resolution (a scene measured for error, not scaling).
    pub fn error_only(mut self) -> Self {
        self.resolutions.clear();
        self
    }

    /// The same plan timed at `resolutions` only (the error resolution stays): a partial rerun
    /// that reads one column, such as the goals' 1920x1080, in a third of the time of six.
    pub fn timed_at(mut self, resolutions: &[UVec2]) -> Self {
        self.resolutions = resolutions.to_vec();
        self
    }

    /// Every (configuration, resolution) step; the error resolution comes first, and the
    /// round resolution's configurations come [`rounds`](Self::rounds) times over, round after
    /// round. A finished sweep has one row per distinct step ([`merge_rounds`]). The budgets
    /// run last, once each, at the round resolution only, after every round of Bevy's SSAO
    /// High there (their budgets are multiples of its time); without it, or without the round
    /// resolution among the timed ones, there are none.
    pub fn steps(&self) -> Vec<(usize, UVec2)> {
        let mut resolutions = vec![self.error_resolution];
        resolutions.extend(
            self.resolutions
                .iter()
                .filter(|r| **r != self.error_resolution),
        );
        let limit = self.all_presets_up_to_pixels;
        let configs = self.configs.len();
        let is_budget = |c: usize| matches!(self.configs[c], SweepConfig::Budget { .. });
        let rounds = |r: UVec2| match r == self.round_resolution {
            true => self.rounds.max(1),
            false => 1,
        };
        let mut steps = resolutions
            .iter()
            .flat_map(|&r| (0..rounds(r) * configs).map(move |i| (i % configs, r)))
            .filter(|&(c, _)| !is_budget(c))
            .filter(|&(c, r)| {
                let pixels = u64::from(r.x) * u64::from(r.y);
                // Above the limit: the high preset only, and of HBAO's estimators only the
                // default one (gl_ssao and horizon are compared for accuracy, not scaling).
                let config = &self.configs[c];
                pixels <= limit
                    || match config {
                        SweepConfig::Ao { settings, preset } => {
                            *preset == AoPreset::High
                                && !settings.reads_thickness()
                                && !matches!(
                                    settings.algorithm,
                                    AoAlgorithm::Hbao(h) if h.estimator != HbaoEstimator::Cosine
                                )
                        }
                        // Only the configurations with a history need it, none timed above.
                        SweepConfig::FloorMotionVectors => false,
                        _ => true,
                    }
            })
            .collect::<Vec<_>>();
        let bevy_high = self.configs.contains(&SweepConfig::BevySsao(
            ScreenSpaceAmbientOcclusionQualityLevel::High,
        ));
        if bevy_high && self.resolutions.contains(&self.round_resolution) {
            steps.extend(
                (0..configs)
                    .filter(|&c| is_budget(c))
                    .map(|c| (c, self.round_resolution)),
            );
        }
        steps
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{BUDGET_MULTIPLES, REPORT_RADIUS};

    #[test]
    fn full_plan_times_large_resolutions_at_the_high_preset_only() {
        let plan = SweepPlan::full("s", Transform::IDENTITY);
        let steps = plan.steps();
        assert_eq!(steps[0].1, plan.error_resolution);
        assert_eq!(plan.samples_for(&SweepConfig::Floor), 8 * plan.samples);
        let at_4k: Vec<&SweepConfig> = steps
            .iter()
            .filter(|(_, r)| *r == UVec2::new(3840, 2160))
            .map(|(c, _)| &plan.configs[*c])
            .collect();
        // SSAO, SSAO+ and cosine HBAO at full and half resolution and with the depth pyramid x
        // 2 blurs at High, SSAO and SSAO+ with the pyramid, the default, 4 Bevy levels, the floor.
        assert_eq!(at_4k.len(), 10 + 2 + 1 + 4 + 1);
        let budgets = BUDGET_MULTIPLES.len();
        let per_round = plan.configs.len() - budgets;
        for (size, rounds, budget_steps) in [
            (UVec2::new(1440, 810), 1, 0),
            (COMPARISON_RESOLUTION, 3, budgets),
        ] {
            let at_size: Vec<usize> = steps
                .iter()
                .filter(|(_, r)| *r == size)
                .map(|(c, _)| *c)
                .collect();
            assert_eq!(
                at_size.len(),
                rounds * per_round + budget_steps,
                "at {size}"
            );
            // Round after round: every configuration once before any twice.
            let first_round: Vec<usize> = (0..per_round).collect();
            for round in at_size[..rounds * per_round].chunks(per_round) {
                assert_eq!(round, first_round, "at {size}");
            }
        }
        // The budgets come last, once each, at 1080p: after every round of Bevy's High there.
        let budget_steps: Vec<(usize, UVec2)> = (per_round..plan.configs.len())
            .map(|c| (c, COMPARISON_RESOLUTION))
            .collect();
        assert_eq!(steps[steps.len() - budgets..], budget_steps);
        let multiples: Vec<SweepConfig> = BUDGET_MULTIPLES
            .map(|times_bevy_high| SweepConfig::Budget { times_bevy_high })
            .to_vec();
        assert_eq!(plan.configs[per_round..], multiples);
        // Without 1080p among the timed resolutions there is no budget to set.
        let is_budget = |c: &SweepConfig| matches!(c, SweepConfig::Budget { .. });
        for other in [
            plan.clone().error_only(),
            plan.clone().timed_at(&[UVec2::new(640, 360)]),
        ] {
            assert!(
                !other
                    .steps()
                    .iter()
                    .any(|(c, _)| is_budget(&other.configs[*c]))
            );
        }
        // SSAO, SSAO+, cosine HBAO, the two finite-thickness cosine HBAOs, half-resolution
        // cosine HBAO with each of the three thicknesses at 3 presets, gl_ssao, horizon and
        // depth-pyramid HBAO at High (x 2 blurs), SSAO and SSAO+ with the pyramid at High,
        // half-resolution 4x12 with each thickness (x 2 blurs), the cheapest HBAO and it and
        // half-resolution Low with a history (x 2 blurs), one slice of 8 and one of 12 steps
        // unblurred (one layer and back faces, each with and without a history), the one
        // slice of 8 blurred (with and without), the default, High and Ultra with the history
        // they keep under TAA (Fast's, the default's and Temporal's are above), 4 Bevy levels,
        // the two floors. And three budgets.
        assert_eq!(
            plan.configs.len(),
            8 * 3 * 2 + 3 * 2 + 2 + 3 * 2 + 2 + 4 + 2 * 4 + 2 + 1 + 2 + 4 + 2 + 3
        );
        // The default's row says what it is, and a partial rerun can name it alone.
        assert_eq!(
            SweepConfig::Default.label(),
            "hbao-cosine-half/default/bilateral"
        );
        assert_eq!(
            SweepConfig::Default.ours(),
            Some(bevy_ao::AmbientOcclusion::default())
        );
        let default = plan.clone().only(&["default".into()]);
        assert_eq!(default.configs.len(), 1 + 4 + 1);
        // A partial rerun keeps what it names, the floor and Bevy's levels.
        let only = plan
            .clone()
            .only(&["cosine-back_faces".into(), "hbao-cosine/high".into()]);
        let labels: Vec<String> = only.configs.iter().map(SweepConfig::label).collect();
        // Back faces at 3 presets, full and half resolution, 2 blurs, at 4x12 at half (2 blurs),
        // the one-slice passes of 8 and 12 steps with and without a history (which brings the
        // motion vectors' floor), and Ultra with its history under TAA.
        assert_eq!(labels.len(), 12 + 2 + 2 + 2 * 2 + 1 + 4 + 2, "{labels:?}");
        assert!(labels.contains(&"hbao-cosine-back_faces/high/bilateral".to_string()));
        assert!(labels.contains(&"hbao-cosine-back_faces-half/low/none".to_string()));
        assert!(labels.contains(&"hbao-cosine/high/none".to_string()));
        // Naming a configuration with a history keeps the motion vectors' floor too.
        let temporal = plan.only(&["temporal/2x4".into()]);
        let labels: Vec<String> = temporal.configs.iter().map(SweepConfig::label).collect();
        assert_eq!(labels.len(), 2 + 4 + 2, "{labels:?}");
        assert!(labels.contains(&"floor-motion_vectors/-/none".to_string()));
    }

    /// Bug guarded: `report --quick --gltf` on a user's scene that cannot tell the user which
    /// level to pick, because it never ran some level as a game names it.
    #[test]
    fn the_quick_plan_runs_every_quality_level() {
        let plan = SweepPlan::quick("s", Transform::IDENTITY);
        for level in AoQuality::ALL {
            let runs = |c: &&SweepConfig| c.ours() == Some(level.settings());
            assert_eq!(plan.configs.iter().filter(runs).count(), 1, "{level:?}");
        }
        assert!(plan.configs.contains(&SweepConfig::Default));
        // Temporal's history is timed with the motion vectors it needs.
        assert!(plan.configs.contains(&SweepConfig::FloorMotionVectors));
    }

    /// Bug guarded: a budget row that no row of the run can score (a rung whose settings the
    /// sweep never runs, or runs at another radius), or a partial rerun of the budgets that
    /// drops its rungs' rows.
    #[test]
    fn every_rung_of_the_budget_ladder_is_a_row_of_the_full_plan() {
        let plan = SweepPlan::full("s", Transform::IDENTITY);
        for (rung, _) in bevy_ao::AO_LADDER {
            let settings = rung.settings();
            assert!(
                plan.configs.iter().any(|c| c.ours() == Some(settings)),
                "{rung:?} has no row"
            );
            let config = SweepConfig::Ao {
                settings,
                preset: AoPreset::Low,
            };
            assert_eq!(config.radius(), REPORT_RADIUS, "{rung:?}");
        }
        let budgets = plan.only(&["budget".into()]);
        let labels: Vec<String> = budgets.configs.iter().map(SweepConfig::label).collect();
        // Three budgets, the four rungs, Bevy's four levels and the floor.
        assert_eq!(labels.len(), 3 + 4 + 4 + 1, "{labels:?}");
        assert!(labels.contains(&"budget/0.25x/-".to_string()));
        assert!(labels.contains(&"hbao-cosine-back_faces-half/medium/bilateral".to_string()));
    }
}
