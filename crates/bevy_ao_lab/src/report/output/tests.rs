//! Tests of `output.rs`.

use super::super::SweepRow;
use super::super::rows::HistoryScore;
use super::*;
use crate::metrics::SurfaceMetrics;
use bevy_ao::diagnostics::{AoPass, TimingStats};

/// A row of scene `s` timed at `size` in `ms` (one HBAO pass), scored with `skill` at the
/// report's radius where one is given.
pub(in crate::report) fn timed_row(
    config: SweepConfig,
    size: UVec2,
    ms: f64,
    skill: Option<f64>,
) -> ReportRow {
    ReportRow {
        radius: skill.map(|_| 0.5),
        surface: skill.map(|skill| SurfaceMetrics {
            pixels: 1,
            rmse_surface: 0.1,
            rmse_occluded: 0.1,
            bias_occluded: 0.0,
            occluded_share: 0.5,
            false_occlusion: 0.0,
            skill,
        }),
        ..ReportRow::unscored(
            "s",
            &SweepRow {
                config,
                width: size.x,
                height: size.y,
                passes: vec![(AoPass::Hbao, TimingStats::of([ms]))],
                frame_ms: ms,
                ao: None,
                bytes_per_pixel: Some(4.0),
                ao_format: None,
                budget: None,
            },
        )
    }
}

/// Bug guarded: a comparison that pairs a configuration's skill with another one's time, or
/// divides by the wrong peer. Three configurations, each scored at 320x180 and timed at
/// 1920x1080; the 1080p times are 10, 40 and 2 ms, so ours is 0.25x Bevy's High and 5x
/// the floor, and the 320x180 times (100, 1, 1 ms) must not leak in.
#[test]
fn the_comparison_pairs_each_skill_with_its_own_time_at_1080p() {
    use bevy_ao::{AmbientOcclusion, HbaoSettings};
    let ours = SweepConfig::Ao {
        settings: AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(bevy_ao::AoResolution::Full),
        preset: AoPreset::High,
    };
    let bevy = SweepConfig::BevySsao(ScreenSpaceAmbientOcclusionQualityLevel::High);
    let row = |config: &SweepConfig, size: UVec2, ms: f64, skill: Option<f64>| {
        timed_row(config.clone(), size, ms, skill)
    };
    let (small, large) = (UVec2::new(320, 180), super::super::COMPARISON_RESOLUTION);
    let rows = [
        row(&ours, small, 100.0, Some(0.8)),
        row(&bevy, small, 1.0, Some(0.3)),
        row(&SweepConfig::Floor, small, 1.0, Some(0.0)),
        row(&ours, large, 10.0, None),
        row(&bevy, large, 40.0, None),
        row(&SweepConfig::Floor, large, 2.0, None),
    ];
    let compared = compared_at(&rows, "s", large);
    let times: Vec<(f64, Option<f64>)> =
        compared.iter().map(|c| (c.ms, c.scored.skill())).collect();
    assert_eq!(
        times,
        [(2.0, Some(0.0)), (10.0, Some(0.8)), (40.0, Some(0.3))]
    );
    let mut md = String::new();
    comparison_section(&mut md, &rows, "s", large);
    let line = md
        .lines()
        .find(|l| l.starts_with("| hbao-cosine/high"))
        .unwrap();
    assert_eq!(
        line,
        "| hbao-cosine/high/bilateral | full | 0.5000 | 10.000 | 0.250 | 5.000 | 0.800 | 4.00 |"
    );
    assert!(compared_at(&rows, "s", UVec2::new(640, 360)).is_empty());
}

/// Bug guarded: a budget held against a row that does not fit it (over budget, or a row
/// with a history, which the ladder cannot run), a budget row standing in the comparison
/// with a borrowed skill, or a goal read from the wrong side of a tolerance. Bevy's High
/// takes 100 ms at 1080p; ours 20, 40 and 90 ms (skill 0.70, 0.80, 0.85), a history row
/// 30 ms (0.95).
#[test]
fn budgets_meet_the_best_single_frame_row_that_fits() {
    use super::super::{BudgetOutcome, score_budgets};
    use bevy_ao::{AmbientOcclusion, AoQuality, AoTemporal};
    let (small, large) = (UVec2::new(320, 180), super::super::COMPARISON_RESOLUTION);
    let rung = |quality: AoQuality| SweepConfig::Ao {
        settings: quality.settings(),
        preset: AoPreset::Medium,
    };
    let history = SweepConfig::Ao {
        settings: AmbientOcclusion::default().with_temporal(AoTemporal::accumulate()),
        preset: AoPreset::Low,
    };
    let mut rows = vec![];
    for (config, ms, skill) in [
        (rung(AoQuality::Fast), 20.0, 0.70),
        (rung(AoQuality::Balanced), 40.0, 0.80),
        (rung(AoQuality::High), 90.0, 0.85),
        (history.clone(), 30.0, 0.95),
    ] {
        rows.push(timed_row(config.clone(), small, 1.0, Some(skill)));
        rows.push(timed_row(config, large, ms, None));
    }
    rows[6].history = Some(HistoryScore::still(16));
    // Budgets of 50 ms (on Balanced: met), 95 ms (on Balanced: 0.05 below High, missed on
    // skill) and 25 ms (on Fast at 28 ms: 12 % over, missed on time).
    for (times, rung, ms) in [
        (0.5, AoQuality::Balanced, 41.0),
        (0.95, AoQuality::Balanced, 41.0),
        (0.25, AoQuality::Fast, 28.0),
    ] {
        let mut row = timed_row(
            SweepConfig::Budget {
                times_bevy_high: times,
            },
            large,
            ms,
            None,
        );
        row.row.budget = Some(BudgetOutcome {
            budget_ms: 100.0 * f64::from(times),
            rung,
            settled_after_frames: Some(40),
            changes_after_settling: 0,
        });
        rows.push(row);
    }
    score_budgets(&mut rows);
    let skills: Vec<Option<f64>> = rows[8..].iter().map(ReportRow::skill).collect();
    assert_eq!(skills, [Some(0.80), Some(0.80), Some(0.70)]);
    // The budget rows stay out of the comparison (their rungs stand for them).
    assert_eq!(compared_at(&rows, "s", large).len(), 4);
    let mut md = String::new();
    budget_section(&mut md, &rows, "s", large);
    let lines: Vec<&str> = md.lines().filter(|l| l.starts_with("| 0.")).collect();
    assert_eq!(
        lines,
        [
            "| 0.5x | 50.0 | 41.0 | 0.82 | balanced | 40 | 0 | 0.800 | `hbao-cosine-half/2x8/bilateral` | 40.0 | 0.800 | met |",
            "| 0.95x | 95.0 | 41.0 | 0.43 | balanced | 40 | 0 | 0.800 | `hbao-cosine-half/medium/bilateral` | 90.0 | 0.850 | **missed** (skill) |",
            "| 0.25x | 25.0 | 28.0 | 1.12 | fast | 40 | 0 | 0.700 | `hbao-cosine-half/2x4/bilateral` | 20.0 | 0.700 | **missed** (time) |",
        ]
    );
}

/// Bug guarded: a back-face row held against another configuration's one-layer skill (a
/// different blur, preset or resolution, or, with a history, another frame count) or against
/// the worse of the two. The high preset at full resolution has both one-layer rows; half
/// resolution has `Infinite` only, and with a history is scored 1 and 16 frames in.
#[test]
fn back_faces_meet_the_better_one_layer_row_at_equal_settings() {
    use bevy_ao::{AmbientOcclusion, AoResolution, HbaoSettings};
    let config = |thickness: AoThickness, resolution: AoResolution, blur: AoBlur| SweepConfig::Ao {
        settings: AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_preset(AoPreset::High)
            .with_resolution(resolution)
            .with_thickness(thickness)
            .with_blur(blur),
        preset: AoPreset::High,
    };
    let (small, large) = (UVec2::new(320, 180), super::super::COMPARISON_RESOLUTION);
    let (full, half) = (AoResolution::Full, AoResolution::Half);
    let back_faces = AoThickness::back_faces();
    let constant = AoThickness::Constant(super::super::SCREEN_LIMIT_THICKNESS);
    let infinite = AoThickness::Infinite;
    let scored = |config, skill| timed_row(config, small, 1.0, Some(skill));
    let rows = [
        scored(config(back_faces, full, AoBlur::None), 0.830),
        scored(config(infinite, full, AoBlur::None), 0.884),
        scored(config(constant, full, AoBlur::None), 0.893),
        // Another blur's one-layer row must not be the one compared.
        scored(config(infinite, full, AoBlur::bilateral()), 0.5),
        scored(config(back_faces, half, AoBlur::None), 0.900),
        scored(config(infinite, half, AoBlur::None), 0.905),
        timed_row(config(back_faces, full, AoBlur::None), large, 30.0, None),
        timed_row(config(infinite, full, AoBlur::None), large, 10.0, None),
    ];
    let with_history = |thickness, frames, skill| {
        let settings = config(thickness, half, AoBlur::None);
        let settings = match settings {
            SweepConfig::Ao { settings, preset } => SweepConfig::Ao {
                settings: settings.with_temporal(bevy_ao::AoTemporal::accumulate()),
                preset,
            },
            other => other,
        };
        ReportRow {
            history: Some(HistoryScore::still(frames)),
            ..scored(settings, skill)
        }
    };
    let rows = [
        rows.as_slice(),
        &[
            with_history(infinite, 1, 0.70),
            with_history(infinite, 16, 0.95),
            with_history(back_faces, 1, 0.72),
            with_history(back_faces, 16, 0.945),
        ],
    ]
    .concat();
    let mut md = String::new();
    back_faces_section(&mut md, &rows, "s", large);
    let lines: Vec<&str> = md.lines().filter(|l| l.starts_with("| hbao")).collect();
    assert_eq!(
        lines,
        [
            "| hbao-cosine-back_faces/high/none | full | 0.830 | 0.884 | 0.893 | -0.063 | \
             **missed** | 30.0 | 10.0 |",
            "| hbao-cosine-back_faces-half/high/none | half | 0.900 | 0.905 |  | -0.005 | met |  \
             |  |",
            "| hbao-cosine-back_faces-half-temporal/high/none still 1 | half | 0.720 | 0.700 |  | \
             0.020 | met |  |  |",
            "| hbao-cosine-back_faces-half-temporal/high/none still 16 | half | 0.945 | 0.950 |  \
             | -0.005 | met |  |  |",
        ]
    );
}
