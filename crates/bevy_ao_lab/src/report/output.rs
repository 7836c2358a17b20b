//! The report's files: `results.csv`, `results.json`, `report.md` and the charts.

use std::fmt::Write as _;
use std::path::Path;

use bevy::pbr::ScreenSpaceAmbientOcclusionQualityLevel;
use bevy::prelude::*;

use super::rows::{
    DeviceInfo, ReportRow, ScreenLimitRow, fit_exponent, fmt, pareto_front, scenes, seed_range,
};
use super::table;
use super::{BUDGET_SKILL_TOLERANCE, BUDGET_TIME_TOLERANCE, FLOOR_SAMPLE_FACTOR, SweepConfig};
use crate::metrics::{OCCLUDED_BELOW, OPEN_FROM};
use bevy_ao::AoBlur;
use bevy_ao::AoPreset;
use bevy_ao::AoThickness;

/// One line per error column, for `report.md`.
const COLUMN_DEFINITIONS: &str = "Error columns (at the error resolution, against the ray-traced reference at the row's `radius`):\n\n\
- `rmse`, `bias`, `ssim`, `psnr`, `max_abs_error`, `within_0_05`: the whole image, sky included (kept for comparison with earlier reports).\n\
- Every other column is measured on the *scored* pixels only: sky and pixels where the reference and the rasteriser see different surfaces (silhouettes) are masked out.\n\
- `rmse_surface`: RMSE over the scored pixels.\n\
- `rmse_occluded`, `bias_occluded`: RMSE and mean signed error (negative = too dark) where the reference is below OCCLUDED.\n\
- `false_occlusion`: mean darkening (1 - AO) where the reference is at least OPEN: occlusion drawn on open surfaces.\n\
- `skill`: 1 - MSE / MSE of no AO (AO = 1) at the same radius on the same pixels: 1 is perfect, 0 is no better than no AO.\n\
- `rmse_vs_screen_limit`: RMSE against the screen-space limit at the same radius: the estimator's own error, which an estimator reading one depth layer can drive to zero.\n";

/// The (time, 1 - skill) point of each row of a scene that has both: lower is better on both
/// axes, and every row's error is relative to no AO at its own radius.
fn error_points<'a>(rows: &'a [ReportRow], scene: &str) -> Vec<(&'a ReportRow, f64, f64)> {
    rows.iter()
        .filter(|r| r.scene == scene && r.row.budget.is_none())
        .filter_map(|r| Some((r, r.row.total_median_ms()?, 1.0 - r.skill()?)))
        .collect()
}

/// One scored configuration of a scene at the comparison resolution: its error row (at the
/// error resolution) and its time there.
struct Compared<'a> {
    scored: &'a ReportRow,
    ms: f64,
    bytes_per_pixel: Option<f64>,
}

/// Every scored row of a scene with the time of the same configuration at `size`, fastest
/// first; empty when the scene was not timed at `size`.
fn compared_at<'a>(rows: &'a [ReportRow], scene: &str, size: UVec2) -> Vec<Compared<'a>> {
    let timed = |config: &SweepConfig| {
        rows.iter().find(|r| {
            r.scene == scene
                && r.row.config == *config
                && UVec2::new(r.row.width, r.row.height) == size
        })
    };
    // A budget row borrows its rung's skill: the rung's own row stands for it.
    let mut compared: Vec<Compared> = rows
        .iter()
        .filter(|r| r.scene == scene && r.skill().is_some() && r.row.budget.is_none())
        .filter_map(|scored| {
            let at_size = timed(&scored.row.config)?;
            Some(Compared {
                scored,
                ms: at_size.row.total_median_ms()?,
                bytes_per_pixel: at_size.row.bytes_per_pixel,
            })
        })
        .collect();
    compared.sort_by(|a, b| a.ms.total_cmp(&b.ms));
    compared
}

/// The `report.md` section comparing every configuration at `size`: times (also as multiples of
/// Bevy's SSAO High and of the floor), skill and memory, the Pareto front, and its chart.
fn comparison_section(md: &mut String, rows: &[ReportRow], scene: &str, size: UVec2) {
    let compared = compared_at(rows, scene, size);
    if compared.is_empty() {
        return;
    }
    let time_of = |wanted: &dyn Fn(&SweepConfig) -> bool| {
        compared
            .iter()
            .find(|c| wanted(&c.scored.row.config))
            .map(|c| c.ms)
    };
    let bevy_high =
        time_of(&|c| *c == SweepConfig::BevySsao(ScreenSpaceAmbientOcclusionQualityLevel::High));
    let floor = time_of(&|c| *c == SweepConfig::Floor);
    let ratio = |ms: f64, of: Option<f64>| fmt(of.map(|of| ms / of), 3);
    let _ = writeln!(
        md,
        "\n## Scene `{scene}` at {}x{}\n\nSkill from the error resolution's image, time at {}x{} \
         (sum of the AO passes' medians), fastest first. `x bevy high` and `x floor`: the time as \
         a multiple of Bevy's SSAO High and of the floor pass in the same run. `B/px`: bytes of \
         this crate's AO textures per pixel.\n\n\
         | configuration | resolution | radius | ms | x bevy high | x floor | skill | B/px |\n\
         |---|---|---:|---:|---:|---:|---:|---:|",
        size.x, size.y, size.x, size.y
    );
    for c in &compared {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3} | {} | {} | {} | {} |",
            c.scored.configuration_label(),
            c.scored.row.config.resolution(),
            fmt(c.scored.radius.map(f64::from), 4),
            c.ms,
            ratio(c.ms, bevy_high),
            ratio(c.ms, floor),
            fmt(c.scored.skill(), 3),
            fmt(c.bytes_per_pixel, 2),
        );
    }
    let xy: Vec<(f64, f64)> = compared
        .iter()
        .map(|c| (c.ms, 1.0 - c.scored.skill().unwrap_or(f64::NAN)))
        .collect();
    let names: Vec<String> = pareto_front(&xy)
        .iter()
        .map(|&i| {
            let c = &compared[i];
            format!(
                "`{}` ({:.3} ms, skill {:.3})",
                c.scored.label(),
                c.ms,
                1.0 - xy[i].1
            )
        })
        .collect();
    if !names.is_empty() {
        let _ = writeln!(
            md,
            "\nPareto front at {}x{}, fastest first: {}.",
            size.x,
            size.y,
            names.join(", ")
        );
    }
    let _ = writeln!(
        md,
        "\n![Error against time at {w}x{h}, {scene}](error_vs_time_{scene}_{w}x{h}.png)",
        w = size.x,
        h = size.y
    );
}

/// Back faces may lose to one layer by at most this much skill (issue #33's goal).
pub const BACK_FACES_TOLERANCE: f64 = 0.01;

/// One back-face row of a scene beside the same settings with one layer: skills at the error
/// resolution and times at the comparison resolution.
struct BackFacesVersusOneLayer<'a> {
    back_faces: &'a ReportRow,
    infinite: Option<f64>,
    constant: Option<f64>,
    ms: [Option<f64>; 2],
}

/// Every scored back-face row of `scene` with the skill of its settings under `Infinite` and
/// under the screen-space limit's `Constant` thickness, where the run scored them.
fn back_faces_versus_one_layer<'a>(
    rows: &'a [ReportRow],
    scene: &str,
    size: UVec2,
) -> Vec<BackFacesVersusOneLayer<'a>> {
    // A row with a history is scored once per camera and frame count: the same ones pair.
    let scoring = |r: &ReportRow| r.history.map(|h| (h.camera, h.frames));
    let in_scene = |config: &SweepConfig, scored: Option<&ReportRow>| {
        rows.iter().find(|r| {
            r.scene == scene
                && r.row.config == *config
                && match scored {
                    Some(back_faces) => r.skill().is_some() && scoring(r) == scoring(back_faces),
                    None => UVec2::new(r.row.width, r.row.height) == size,
                }
        })
    };
    let with = |config: &SweepConfig, thickness: AoThickness| match config {
        SweepConfig::Ao { settings, preset } => SweepConfig::Ao {
            settings: settings.with_thickness(thickness),
            preset: *preset,
        },
        other => other.clone(),
    };
    rows.iter()
        .filter(|r| r.scene == scene && r.skill().is_some())
        .filter(|r| r.row.config.ours().is_some_and(|s| s.renders_back_faces()))
        .map(|r| {
            let infinite = with(&r.row.config, AoThickness::Infinite);
            let constant = with(
                &r.row.config,
                AoThickness::Constant(super::SCREEN_LIMIT_THICKNESS),
            );
            let time = |c: &SweepConfig| in_scene(c, None).and_then(|t| t.row.total_median_ms());
            BackFacesVersusOneLayer {
                back_faces: r,
                infinite: in_scene(&infinite, Some(r)).and_then(ReportRow::skill),
                constant: in_scene(&constant, Some(r)).and_then(ReportRow::skill),
                ms: [time(&r.row.config), time(&infinite)],
            }
        })
        .collect()
}

/// The `report.md` section that holds each back-face row against the better of the two
/// one-layer thicknesses at equal counts ([`BACK_FACES_TOLERANCE`]).
fn back_faces_section(md: &mut String, rows: &[ReportRow], scene: &str, size: UVec2) {
    let paired = back_faces_versus_one_layer(rows, scene, size);
    if paired.is_empty() {
        return;
    }
    let _ = writeln!(
        md,
        "\n## Back faces against one layer, scene `{scene}`\n\nEach back-face row beside the \
         same settings with `Infinite` and with `Constant({thickness})` thickness: `margin` is \
         its skill less the better of the two, and the goal is a margin of at least \
         -{BACK_FACES_TOLERANCE}. Times at {w}x{h}.\n\n\
         | configuration | resolution | skill | skill infinite | skill constant | margin | goal | \
         ms | ms infinite |\n|---|---|---:|---:|---:|---:|---|---:|---:|",
        thickness = super::SCREEN_LIMIT_THICKNESS,
        w = size.x,
        h = size.y
    );
    for p in &paired {
        let skill = p.back_faces.skill();
        let best = p.infinite.into_iter().chain(p.constant).reduce(f64::max);
        let margin = skill.zip(best).map(|(s, b)| s - b);
        let goal = match margin {
            Some(m) if m >= -BACK_FACES_TOLERANCE => "met",
            Some(_) => "**missed**",
            None => "-",
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {goal} | {} | {} |",
            p.back_faces.configuration_label(),
            p.back_faces.row.config.resolution(),
            fmt(skill, 3),
            fmt(p.infinite, 3),
            fmt(p.constant, 3),
            fmt(margin, 3),
            fmt(p.ms[0], 1),
            fmt(p.ms[1], 1),
        );
    }
}

/// The most skilful single-frame configuration of `compared` whose time fits `budget_ms`.
fn best_fitting<'a, 'b>(compared: &'b [Compared<'a>], budget_ms: f64) -> Option<&'b Compared<'a>> {
    compared
        .iter()
        .filter(|c| c.ms <= budget_ms && c.scored.history.is_none())
        .max_by(|a, b| {
            a.scored
                .skill()
                .unwrap_or(0.0)
                .total_cmp(&b.scored.skill().unwrap_or(0.0))
        })
}

/// The `report.md` section of a scene's budget rows: each budget's median time and settled rung
/// beside the most skilful single-frame configuration whose time at `size` fits it.
fn budget_section(md: &mut String, rows: &[ReportRow], scene: &str, size: UVec2) {
    let budgets: Vec<&ReportRow> = rows
        .iter()
        .filter(|r| r.scene == scene && r.row.budget.is_some())
        .filter(|r| UVec2::new(r.row.width, r.row.height) == size)
        .collect();
    if budgets.is_empty() {
        return;
    }
    let compared = compared_at(rows, scene, size);
    let _ = writeln!(
        md,
        "\n## Time budgets, scene `{scene}` at {w}x{h}\n\n`AoBudget` at multiples of Bevy's SSAO \
         High's time in this run: `ms` is the median of each pass of the rung it settled on \
         over the frames after it settled, `skill` that rung's own row's. `best fitting`: the \
         most skilful single-frame row of this run whose time fits the budget (the ladder has \
         no history rows). The goal: `ms` at most {:.0} % over the budget and `skill` within \
         {BUDGET_SKILL_TOLERANCE} of the best fitting.\n\n\
         | budget | budget ms | ms | x budget | rung | settled after frames | changes after | \
         skill | best fitting | its ms | its skill | goal |\n\
         |---|---:|---:|---:|---|---:|---:|---:|---|---:|---:|---|",
        BUDGET_TIME_TOLERANCE * 100.0,
        w = size.x,
        h = size.y
    );
    for r in budgets {
        let Some(outcome) = r.row.budget else {
            continue;
        };
        let ms = r.row.total_median_ms();
        let best = best_fitting(&compared, outcome.budget_ms);
        let best_skill = best.and_then(|b| b.scored.skill());
        let within_time =
            ms.is_some_and(|ms| ms <= (1.0 + BUDGET_TIME_TOLERANCE) * outcome.budget_ms);
        let within_skill = match (r.skill(), best_skill) {
            (Some(skill), Some(best)) => skill >= best - BUDGET_SKILL_TOLERANCE,
            // Nothing fits: any rung is as good as the run knows.
            (Some(_), None) => true,
            (None, _) => false,
        };
        let goal = match (within_time, within_skill) {
            (true, true) => "met",
            (false, true) => "**missed** (time)",
            (true, false) => "**missed** (skill)",
            (false, false) => "**missed** (time, skill)",
        };
        let _ = writeln!(
            md,
            "| {} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {goal} |",
            r.row.config.preset(),
            outcome.budget_ms,
            fmt(ms, 1),
            fmt(ms.map(|ms| ms / outcome.budget_ms), 2),
            outcome.rung.name(),
            outcome
                .settled_after_frames
                .map_or("never".to_string(), |f| f.to_string()),
            outcome.changes_after_settling,
            fmt(r.skill(), 3),
            best.map_or("-".to_string(), |b| format!(
                "`{}`",
                b.scored.configuration_label()
            )),
            fmt(best.map(|b| b.ms), 1),
            fmt(best_skill, 3),
        );
    }
}

/// The (label, time at `size`, 1 - skill) points of [`compared_at`], for its chart.
fn comparison_points(rows: &[ReportRow], scene: &str, size: UVec2) -> Vec<(String, f64, f64)> {
    compared_at(rows, scene, size)
        .iter()
        .filter_map(|c| Some((c.scored.label(), c.ms, 1.0 - c.scored.skill()?)))
        .collect()
}

/// Per algorithm line of the scaling chart and exponent table: the label, and (pixels, ms) at
/// each resolution of the first scene with more than one resolution. Our algorithms at the
/// high preset without blur, Bevy's SSAO at each level, and the floor.
pub(super) fn scaling_series(rows: &[ReportRow]) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in rows {
        let config = &r.row.config;
        let chosen = match config {
            SweepConfig::BevySsao(_) | SweepConfig::Floor => true,
            SweepConfig::FloorMotionVectors | SweepConfig::Budget { .. } => false,
            SweepConfig::Ao { settings, preset } => {
                *preset == AoPreset::High && settings.blur == AoBlur::None
            }
            // What a game gets: its own line.
            SweepConfig::Default => true,
        };
        let Some(ms) = r.row.total_median_ms().filter(|_| chosen) else {
            continue;
        };
        let label = match config {
            SweepConfig::BevySsao(_) => format!("bevy_ssao/{}", config.preset()),
            SweepConfig::Default => "default".into(),
            _ => config.series_name(),
        };
        let label = format!("{}:{label}", r.scene);
        let pixels = f64::from(r.row.width) * f64::from(r.row.height);
        match series.iter_mut().find(|(l, _)| *l == label) {
            // A step scored at two radii is one measurement: one point.
            Some((_, points)) if points.iter().any(|p| p.0 == pixels) => {}
            Some((_, points)) => points.push((pixels, ms)),
            None => series.push((label, vec![(pixels, ms)])),
        }
    }
    series.retain(|(_, points)| points.len() > 1);
    for (_, points) in &mut series {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    series
}

/// Writes `results.csv`, `results.json`, `report.md`, `time_vs_resolution.png` and one
/// `error_vs_time_<scene>.png` per scene into `dir`.
pub fn write_report(
    dir: &Path,
    device: &DeviceInfo,
    rows: &[ReportRow],
    screen_limits: &[ScreenLimitRow],
    notes: &[String],
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let write = |name: &str, text: String| {
        std::fs::write(dir.join(name), text).map_err(|e| format!("{name}: {e}"))
    };
    table::write_csv(&dir.join("results.csv"), rows)?;
    write(
        "results.json",
        table::to_json(device, rows, screen_limits, notes),
    )?;
    // The still TAA camera's rows have a section of their own; every other one sees a camera
    // without TAA.
    let (taa_rows, rows): (Vec<ReportRow>, Vec<ReportRow>) =
        rows.iter().cloned().partition(|r| r.taa.is_some());
    let rows = rows.as_slice();
    let mut md = to_markdown(device, rows, screen_limits, notes);
    super::taa_section::section(&mut md, &taa_rows, rows);
    write("report.md", md)?;
    let series = scaling_series(rows);
    if !series.is_empty() {
        super::charts::time_against_resolution(
            &dir.join("time_vs_resolution.png"),
            device,
            &series,
        )?;
    }
    for scene in scenes(rows) {
        let points = error_points(rows, &scene);
        if points.is_empty() {
            continue;
        }
        let labelled: Vec<(String, f64, f64)> =
            points.iter().map(|(r, t, e)| (r.label(), *t, *e)).collect();
        super::charts::error_against_time(
            &dir.join(format!("error_vs_time_{scene}.png")),
            device,
            &scene,
            &labelled,
        )?;
        let size = super::COMPARISON_RESOLUTION;
        let compared = comparison_points(rows, &scene, size);
        if !compared.is_empty() {
            super::charts::error_against_time(
                &dir.join(format!("error_vs_time_{scene}_{}x{}.png", size.x, size.y)),
                device,
                &format!("{scene} at {}x{}", size.x, size.y),
                &compared,
            )?;
        }
    }
    Ok(())
}

fn to_markdown(
    device: &DeviceInfo,
    rows: &[ReportRow],
    screen_limits: &[ScreenLimitRow],
    notes: &[String],
) -> String {
    let mut md = String::from("# bevy_ao: speed against error\n\n");
    let _ = writeln!(
        md,
        "Device: **{}** ({}, {}; {} timings{}).\n",
        device.name,
        device.driver,
        device.backend,
        device.kind().to_uppercase(),
        if device.is_cpu {
            ": a CPU Vulkan driver, so absolute times are CPU times; compare ratios only"
        } else {
            ""
        }
    );
    for note in notes {
        let _ = writeln!(md, "- {note}");
    }
    let _ = writeln!(
        md,
        "\nTimes are GPU times in ms (median over the samples after warm-up, the `samples` \
         column: the floor takes {FLOOR_SAMPLE_FACTOR} times as many; total = sum of the AO \
         passes' medians).\n"
    );
    md += &COLUMN_DEFINITIONS
        .replace("OCCLUDED", &OCCLUDED_BELOW.to_string())
        .replace("OPEN", &OPEN_FROM.to_string());
    if !screen_limits.is_empty() {
        md += "\n## The screen-space limit\n\nThe same cosine-weighted rays as the reference, \
               marched against the rasterised depth buffer with a constant thickness behind every \
               visible surface: the best any estimator reading one depth layer can do. Its error \
               against the reference is what one depth layer cannot know.\n\n\
               | scene | radius | thickness | skill | rmse_surface | rmse_occluded | bias_occluded | false_occlusion |\n\
               |---|---:|---:|---:|---:|---:|---:|---:|\n";
        for limit in screen_limits {
            let m = &limit.surface;
            let _ = writeln!(
                md,
                "| {} | {:.4} | {:.2} | {} | {} | {} | {} | {} |",
                limit.scene,
                limit.radius,
                limit.thickness,
                fmt(Some(m.skill), 3),
                fmt(Some(m.rmse_surface), 4),
                fmt(Some(m.rmse_occluded), 4),
                fmt(Some(m.bias_occluded), 4),
                fmt(Some(m.false_occlusion), 4),
            );
        }
    }

    for scene in scenes(rows) {
        let _ = writeln!(md, "\n## Scene `{scene}`\n");
        md += "| algorithm | variant | preset | blur | resolution | radius | size | total ms | p95 ms | ns/px | frame ms | B/px | skill | rmse_surface | rmse_occluded | bias_occluded | false_occlusion | rmse_vs_screen_limit | rmse (image) |\n";
        md += "|---|---|---|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        for r in rows.iter().filter(|r| r.scene == scene) {
            let row = &r.row;
            let surface = |name| fmt(table::surface_metric(r, name), 4);
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {}x{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row.config.algorithm(),
                row.config.variant(),
                row.config.preset(),
                row.config.blur(),
                row.config.resolution(),
                fmt(r.radius.map(f64::from), 4),
                row.width,
                row.height,
                fmt(row.total_median_ms(), 3),
                fmt(row.total_p95_ms(), 3),
                fmt(row.ns_per_pixel(), 1),
                fmt(Some(row.frame_ms), 1),
                fmt(row.bytes_per_pixel, 2),
                fmt(r.skill(), 3),
                surface("rmse_surface"),
                surface("rmse_occluded"),
                surface("bias_occluded"),
                surface("false_occlusion"),
                fmt(r.rmse_vs_screen_limit, 4),
                fmt(table::metric(r, "rmse"), 4),
            );
        }
        let points = error_points(rows, &scene);
        let xy: Vec<(f64, f64)> = points.iter().map(|(_, t, e)| (*t, *e)).collect();
        let front = pareto_front(&xy);
        if !front.is_empty() {
            md += "\nPareto front of skill against time (no other setting is both faster and more \
                   skilful), fastest first: ";
            let names: Vec<String> = front
                .iter()
                .map(|&i| {
                    format!(
                        "`{}` ({:.3} ms, skill {:.3})",
                        points[i].0.label(),
                        points[i].1,
                        1.0 - points[i].2
                    )
                })
                .collect();
            md += &names.join(", ");
            md += ".\n";
        }
    }
    for scene in scenes(rows) {
        comparison_section(&mut md, rows, &scene, super::COMPARISON_RESOLUTION);
    }
    for scene in scenes(rows) {
        back_faces_section(&mut md, rows, &scene, super::COMPARISON_RESOLUTION);
    }
    for scene in scenes(rows) {
        budget_section(&mut md, rows, &scene, super::COMPARISON_RESOLUTION);
    }
    let series = scaling_series(rows);
    if !series.is_empty() {
        md += "\n## Scaling with resolution\n\nFitted exponent of GPU time against pixel count \
               (1.0 = linear), per line of `time_vs_resolution.png`, over every resolution and \
               over the seed's (360x800 and up):\n\n| series | exponent | from 360x800 | \
               smallest | largest |\n|---|---:|---:|---:|---:|\n";
        for (label, points) in &series {
            let (first, last) = (points[0], points[points.len() - 1]);
            let _ = writeln!(
                md,
                "| {label} | {} | {} | {:.3} ms @ {:.0} px | {:.3} ms @ {:.0} px |",
                fmt(fit_exponent(points), 3),
                fmt(fit_exponent(&seed_range(points)), 3),
                first.1,
                first.0,
                last.1,
                last.0
            );
        }
        md += "\n![GPU time against resolution](time_vs_resolution.png)\n";
    }
    for scene in scenes(rows) {
        if !error_points(rows, &scene).is_empty() {
            let _ = writeln!(
                md,
                "\n![Error against time, {scene}](error_vs_time_{scene}.png)"
            );
        }
    }
    md
}

#[cfg(test)]
pub(super) mod tests;
