//! The `report.md` section of the still camera with TAA (`harness::still_taa`): per scene, every
//! configuration's flicker and grain beside its skill and time, against Bevy's SSAO High.

use std::fmt::Write as _;

use bevy::pbr::ScreenSpaceAmbientOcclusionQualityLevel;
use bevy::prelude::*;

use super::rows::{ReportRow, fmt, scenes};
use super::{COMPARISON_RESOLUTION, REPORT_RADIUS, SweepConfig};
use crate::harness::still_taa::{MEASURED_FRAMES, SETTLE_FRAMES, STABLE_LEVELS};

/// What the section's columns mean.
const DEFINITIONS: &str = "A still camera with TAA (`TemporalAntiAliasing`, `Msaa::Off`, the \
camera Bevy recommends for AO) and ambient light only, so that the lit image follows the AO: \
each configuration settles for SETTLE frames (TAA's history reset), then MEASURED consecutive \
frames are measured (`taa` = `on` in `results.csv`).\n\n\
- `flicker`: RMS change between consecutive frames, on the pixels whose lit value without AO \
changes by under STABLE levels RMS (TAA's jitter alone moves the edges): of the AO texture \
(`flicker_ao`), and of the lit image in levels of 255 of sRGB-encoded luminance \
(`flicker_lit`); `> 4 levels`: the share of surface pixel-frames changing by more than 4 levels.\n\
- `grain`: RMS of the high-pass part (each pixel less its scored 3x3 mean) of the frames' mean \
less the reference, on the scored pixels: of the AO texture (`grain_ao`), and of the lit image \
against the image without AO times the reference's AO (`grain_lit`, levels). The reference is \
two seeds' mean at the row's `radius` (Bevy's SSAO has a row at its reach and one at ours, \
as without TAA); its own noise is taken out in quadrature. Both count \
detail the configuration misses (a crease narrower than its grid) as well as noise.\n\
- `skill`: of the last frame's AO texture; `converged`: of the frames' mean (what TAA's \
history can reach at best, where its clamp keeps it).\n";

/// Appends the section for every scene with TAA rows; `timed` holds the rows without TAA, whose
/// times at [`COMPARISON_RESOLUTION`] the table shows.
pub(super) fn section(md: &mut String, taa_rows: &[ReportRow], timed: &[ReportRow]) {
    if taa_rows.is_empty() {
        return;
    }
    md.push_str("\n## The image over time: a still camera with TAA\n\n");
    md.push_str(
        &DEFINITIONS
            .replace("SETTLE", &SETTLE_FRAMES.to_string())
            .replace("MEASURED", &MEASURED_FRAMES.to_string())
            .replace("STABLE", &STABLE_LEVELS.to_string()),
    );
    let size = COMPARISON_RESOLUTION;
    for scene in scenes(taa_rows) {
        let scene = scene.as_str();
        // Ours by their settings (a preset tag may differ), every other by itself.
        let same = |a: &SweepConfig, b: &SweepConfig| match (a.ours(), b.ours()) {
            (Some(a), Some(b)) => a == b,
            (None, None) => a == b,
            _ => false,
        };
        let ms_at = |config: &SweepConfig| {
            timed
                .iter()
                .find(|r| {
                    r.scene == scene
                        && same(&r.row.config, config)
                        && UVec2::new(r.row.width, r.row.height) == size
                })
                .and_then(|r| r.row.total_median_ms())
        };
        let bevy_high = SweepConfig::BevySsao(ScreenSpaceAmbientOcclusionQualityLevel::High);
        let bevy_ms = ms_at(&bevy_high);
        let rows: Vec<&ReportRow> = taa_rows.iter().filter(|r| r.scene == scene).collect();
        let _ = writeln!(
            md,
            "\n### Scene `{scene}`\n\n| configuration | radius | ms {}x{} with TAA | x Bevy High | skill \
             | converged | flicker_ao | flicker_lit | > 4 levels | grain_ao | grain_lit |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
            size.x, size.y
        );
        for r in &rows {
            let taa = r.taa.expect("a TAA row has its score");
            // Timed as it runs there, with the history it keeps under TAA.
            let ms = ms_at(&r.row.config.under_taa());
            let _ = writeln!(
                md,
                "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.row.config.label(),
                fmt(r.radius.map(f64::from), 2),
                fmt(ms, 1),
                fmt(ms.zip(bevy_ms).map(|(a, b)| a / b), 2),
                fmt(r.skill(), 3),
                fmt(taa.converged.map(|m| m.skill), 3),
                fmt(taa.ao_flicker, 4),
                fmt(Some(taa.lit_flicker), 3),
                fmt(Some(100.0 * taa.lit_over_4_levels), 2) + " %",
                fmt(taa.ao_grain, 4),
                fmt(Some(taa.lit_grain), 3),
            );
        }
        // Scored against the same reference as ours: at the report's radius.
        let Some(bevy) = rows.iter().find_map(|r| {
            (r.row.config == bevy_high && r.radius == Some(REPORT_RADIUS))
                .then_some(r.taa)
                .flatten()
        }) else {
            continue;
        };
        let ours: Vec<&&ReportRow> = rows
            .iter()
            .filter(|r| matches!(r.row.config, SweepConfig::Ao { .. } | SweepConfig::Default))
            .collect();
        let calmer = ours
            .iter()
            .filter(|r| r.taa.is_some_and(|t| t.lit_flicker <= bevy.lit_flicker))
            .count();
        let finer = ours
            .iter()
            .filter(|r| r.taa.is_some_and(|t| t.lit_grain <= bevy.lit_grain))
            .count();
        let _ = writeln!(
            md,
            "\nAgainst Bevy's SSAO High at the report's radius, the same reference as ours (lit \
             flicker {:.3}, lit grain {:.3}): {calmer} of {} of our configurations flicker as \
             little or less, {finer} have as little grain or less.",
            bevy.lit_flicker,
            bevy.lit_grain,
            ours.len()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::still_taa::StillTaaScore;
    use crate::report::output::tests::timed_row;
    use bevy_ao::{AmbientOcclusion, AoQuality};

    /// `timed_row` of the output's tests, with a still TAA camera's lit flicker and grain.
    fn row(config: SweepConfig, size: UVec2, ms: f64, taa: Option<(f64, f64)>) -> ReportRow {
        ReportRow {
            taa: taa.map(|(lit_flicker, lit_grain)| StillTaaScore {
                ao_flicker: Some(lit_flicker / 100.0),
                lit_flicker,
                lit_over_4_levels: 0.0,
                ao_grain: Some(lit_grain / 100.0),
                lit_grain,
                last_frame: None,
                converged: None,
            }),
            ..timed_row(config, size, ms, None)
        }
    }

    /// Bugs guarded: a TAA row timed without the history it keeps under TAA (the default's
    /// plain row, 10 ms, instead of the same settings with their history, 12 ms), Bevy's own
    /// row counted among ours, the count taken on grain where flicker is meant, or against
    /// Bevy's row at its own reach (another reference) instead of the one at ours.
    #[test]
    fn taa_rows_are_timed_with_their_history_and_counted_against_bevy_high() {
        let small = UVec2::new(320, 180);
        let high = SweepConfig::BevySsao(ScreenSpaceAmbientOcclusionQualityLevel::High);
        let fast = SweepConfig::Ao {
            settings: AoQuality::Fast.settings(),
            preset: bevy_ao::AoPreset::Low,
        };
        let with_history = SweepConfig::Ao {
            settings: AmbientOcclusion::default().on_camera(true),
            preset: bevy_ao::AoPreset::Low,
        };
        let timed = [
            row(SweepConfig::Default, COMPARISON_RESOLUTION, 10.0, None),
            row(with_history, COMPARISON_RESOLUTION, 12.0, None),
            row(high.clone(), COMPARISON_RESOLUTION, 40.0, None),
        ];
        let at_radius = |row: ReportRow, radius: f32| ReportRow {
            radius: Some(radius),
            ..row
        };
        let taa_rows = [
            at_radius(row(SweepConfig::Default, small, 1.0, Some((0.1, 2.5))), 0.5),
            at_radius(row(fast, small, 1.0, Some((0.5, 1.0))), 0.5),
            at_radius(row(high.clone(), small, 1.0, Some((0.05, 0.5))), 0.73),
            at_radius(row(high, small, 1.0, Some((0.3, 2.0))), REPORT_RADIUS),
        ];
        let mut md = String::new();
        section(&mut md, &taa_rows, &timed);
        assert!(
            md.contains("| `hbao-cosine-half/default/bilateral` | 0.50 | 12.0 | 0.30 |"),
            "{md}"
        );
        assert!(
            md.contains(
                "1 of 2 of our configurations flicker as little or less, 1 have as little grain"
            ),
            "{md}"
        );
    }
}
