//! The report's files: `results.csv`, `results.json`, `report.md` and the charts.

use std::fmt::Write as _;
use std::path::Path;

use bevy::prelude::*;
use bevy::render::renderer::RenderAdapterInfo;

use super::SweepRow;
use crate::diagnostics::AoPass;
use crate::metrics::Metrics;

/// The adapter the timings come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DeviceInfo {
    /// Adapter name (e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`).
    pub name: String,
    /// Driver name and version.
    pub driver: String,
    /// Graphics backend.
    pub backend: String,
    /// Whether it is a CPU driver (lavapipe): its times are CPU times.
    pub is_cpu: bool,
}

impl DeviceInfo {
    /// The app's render adapter.
    pub fn from_world(world: &World) -> Option<Self> {
        let info = world.get_resource::<RenderAdapterInfo>()?;
        Some(Self {
            name: info.name.clone(),
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_string(),
            backend: format!("{:?}", info.backend),
            is_cpu: info.device_type == wgpu_types::DeviceType::Cpu,
        })
    }

    /// `cpu` or `gpu`: results of the two kinds are never mixed in one table or folder.
    pub fn kind(&self) -> &'static str {
        if self.is_cpu { "cpu" } else { "gpu" }
    }

    /// A folder name for this device's results: the kind, then the adapter name in lower-case
    /// words (`cpu-llvmpipe-llvm-15-0-6-256-bits`).
    pub fn folder_name(&self) -> String {
        let words: String = self
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    ' '
                }
            })
            .collect();
        let words: Vec<&str> = words.split_whitespace().collect();
        format!("{}-{}", self.kind(), words.join("-"))
    }
}

/// One report row: a sweep step of a scene, with its error against the reference when the step
/// was at the error resolution.
#[derive(Clone, Debug)]
pub struct ReportRow {
    /// Scene name.
    pub scene: String,
    /// The measured step.
    pub row: SweepRow,
    /// Metrics against the reference of the configuration's radius.
    pub metrics: Option<Metrics>,
}

/// Passes with their own report columns, in column order: every pass that does AO work.
fn pass_columns() -> impl Iterator<Item = AoPass> {
    AoPass::ALL.into_iter().filter(|pass| pass.is_ao_work())
}

/// Error columns, named as in [`Metrics::named`].
const ERROR_COLUMNS: [&str; 6] = [
    "rmse",
    "bias",
    "ssim",
    "psnr",
    "max_abs_error",
    "within_0_05",
];

fn fmt(value: Option<f64>, digits: usize) -> String {
    match value {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        _ => String::new(),
    }
}

fn metric(metrics: &Option<Metrics>, name: &str) -> Option<f64> {
    metrics
        .as_ref()?
        .named()
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, v)| *v)
}

fn csv_header() -> String {
    let mut header = "scene,algorithm,preset,blur,width,height,pixels".to_string();
    for pass in pass_columns() {
        let _ = write!(header, ",{0}_median_ms,{0}_p95_ms", pass.name());
    }
    header += ",total_median_ms,total_p95_ms,ns_per_pixel,samples,frame_ms";
    for name in ERROR_COLUMNS {
        let _ = write!(header, ",{name}");
    }
    header
}

fn csv_line(r: &ReportRow) -> String {
    let row = &r.row;
    let mut line = format!(
        "{},{},{},{},{},{},{}",
        r.scene,
        row.config.algorithm(),
        row.config.preset(),
        row.config.blur(),
        row.width,
        row.height,
        u64::from(row.width) * u64::from(row.height)
    );
    for pass in pass_columns() {
        let stats = row
            .passes
            .iter()
            .find(|(p, _)| *p == pass)
            .and_then(|(_, s)| *s);
        let _ = write!(
            line,
            ",{},{}",
            fmt(stats.map(|s| s.median_ms), 4),
            fmt(stats.map(|s| s.p95_ms), 4)
        );
    }
    let samples = row
        .passes
        .iter()
        .filter_map(|(_, s)| s.map(|s| s.count))
        .min();
    let _ = write!(
        line,
        ",{},{},{},{},{}",
        fmt(row.total_median_ms(), 4),
        fmt(row.total_p95_ms(), 4),
        fmt(row.ns_per_pixel(), 2),
        samples.map_or(String::new(), |s| s.to_string()),
        fmt(Some(row.frame_ms), 2)
    );
    for name in ERROR_COLUMNS {
        let _ = write!(line, ",{}", fmt(metric(&r.metrics, name), 5));
    }
    line
}

/// Least-squares slope of log(time) against log(pixels): 1 means time grows linearly with the
/// pixel count. `None` with fewer than two distinct sizes.
pub fn fit_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(p, t)| *p > 0.0 && *t > 0.0)
        .map(|(p, t)| (p.ln(), t.ln()))
        .collect();
    let n = logs.len() as f64;
    let (mx, my) = (
        logs.iter().map(|l| l.0).sum::<f64>() / n,
        logs.iter().map(|l| l.1).sum::<f64>() / n,
    );
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    (logs.len() >= 2 && sxx > 1e-12).then(|| sxy / sxx)
}

/// Indices of the points (time, error) no other point beats in both (lower is better), sorted
/// by time.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].0.is_finite() && points[i].1.is_finite())
        .collect();
    order.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
    });
    let mut front = Vec::new();
    let mut best_error = f64::INFINITY;
    for i in order {
        if points[i].1 < best_error {
            best_error = points[i].1;
            front.push(i);
        }
    }
    front
}

/// The (time, RMSE) point of each row of a scene that has both.
fn error_points<'a>(rows: &'a [ReportRow], scene: &str) -> Vec<(&'a ReportRow, f64, f64)> {
    rows.iter()
        .filter(|r| r.scene == scene)
        .filter_map(|r| Some((r, r.row.total_median_ms()?, metric(&r.metrics, "rmse")?)))
        .collect()
}

/// Per algorithm line of the scaling chart and exponent table: the label, and (pixels, ms) at
/// each resolution of the first scene with more than one resolution. Our algorithms at the
/// high preset without blur, Bevy's SSAO at each level, and the floor.
pub(super) fn scaling_series(rows: &[ReportRow]) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for r in rows {
        let config = &r.row.config;
        let chosen = match config.algorithm() {
            "bevy_ssao" | "floor" => true,
            _ => config.preset() == "high" && config.blur() == "none",
        };
        let Some(ms) = r.row.total_median_ms().filter(|_| chosen) else {
            continue;
        };
        let label = match config.algorithm() {
            "bevy_ssao" => format!("bevy_ssao/{}", config.preset()),
            other => other.to_string(),
        };
        let label = format!("{}:{label}", r.scene);
        let pixels = f64::from(r.row.width) * f64::from(r.row.height);
        match series.iter_mut().find(|(l, _)| *l == label) {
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
    notes: &[String],
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let write = |name: &str, text: String| {
        std::fs::write(dir.join(name), text).map_err(|e| format!("{name}: {e}"))
    };
    let mut csv = csv_header() + "\n";
    for r in rows {
        csv += &csv_line(r);
        csv += "\n";
    }
    write("results.csv", csv)?;
    write("results.json", to_json(device, rows, notes))?;
    write("report.md", to_markdown(device, rows, notes))?;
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
        let labelled: Vec<(String, f64, f64)> = points
            .iter()
            .map(|(r, t, e)| (r.row.config.label(), *t, *e))
            .collect();
        super::charts::error_against_time(
            &dir.join(format!("error_vs_time_{scene}.png")),
            device,
            &scene,
            &labelled,
        )?;
    }
    Ok(())
}

fn scenes(rows: &[ReportRow]) -> Vec<String> {
    let mut scenes: Vec<String> = Vec::new();
    for r in rows {
        if !scenes.contains(&r.scene) {
            scenes.push(r.scene.clone());
        }
    }
    scenes
}

fn json_string(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn to_json(device: &DeviceInfo, rows: &[ReportRow], notes: &[String]) -> String {
    let mut json = format!(
        "{{\n  \"device\": {{\"name\": {}, \"driver\": {}, \"backend\": {}, \"kind\": {}}},\n  \"notes\": [{}],\n  \"rows\": [\n",
        json_string(&device.name),
        json_string(&device.driver),
        json_string(&device.backend),
        json_string(device.kind()),
        notes
            .iter()
            .map(|n| json_string(n))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let header: Vec<String> = csv_header().split(',').map(str::to_string).collect();
    let lines: Vec<String> = rows
        .iter()
        .map(|r| {
            let fields: Vec<String> = csv_line(r)
                .split(',')
                .zip(&header)
                .enumerate()
                .map(|(i, (value, name))| {
                    let value = if i < 4 {
                        json_string(value)
                    } else if value.is_empty() {
                        "null".into()
                    } else {
                        value.to_string()
                    };
                    format!("{}: {value}", json_string(name))
                })
                .collect();
            format!("    {{{}}}", fields.join(", "))
        })
        .collect();
    json += &lines.join(",\n");
    json += "\n  ]\n}\n";
    json
}

fn to_markdown(device: &DeviceInfo, rows: &[ReportRow], notes: &[String]) -> String {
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
    md += "\nTimes are GPU times in ms (median over the samples after warm-up; total = sum of \
           the AO passes' medians). Errors are against the ray-traced reference at the error \
           resolution, with the reference's radius equal to the configuration's.\n";

    for scene in scenes(rows) {
        let _ = writeln!(md, "\n## Scene `{scene}`\n");
        md += "| algorithm | preset | blur | size | total ms | p95 ms | ns/px | frame ms | RMSE | bias | SSIM | PSNR dB |\n";
        md += "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
        for r in rows.iter().filter(|r| r.scene == scene) {
            let row = &r.row;
            let _ = writeln!(
                md,
                "| {} | {} | {} | {}x{} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row.config.algorithm(),
                row.config.preset(),
                row.config.blur(),
                row.width,
                row.height,
                fmt(row.total_median_ms(), 3),
                fmt(row.total_p95_ms(), 3),
                fmt(row.ns_per_pixel(), 1),
                fmt(Some(row.frame_ms), 1),
                fmt(metric(&r.metrics, "rmse"), 4),
                fmt(metric(&r.metrics, "bias"), 4),
                fmt(metric(&r.metrics, "ssim"), 3),
                fmt(metric(&r.metrics, "psnr"), 1),
            );
        }
        let points = error_points(rows, &scene);
        let xy: Vec<(f64, f64)> = points.iter().map(|(_, t, e)| (*t, *e)).collect();
        let front = pareto_front(&xy);
        if !front.is_empty() {
            md += "\nPareto front (no other setting is both faster and more accurate), fastest first: ";
            let names: Vec<String> = front
                .iter()
                .map(|&i| {
                    format!(
                        "`{}` ({:.3} ms, RMSE {:.4})",
                        points[i].0.row.config.label(),
                        points[i].1,
                        points[i].2
                    )
                })
                .collect();
            md += &names.join(", ");
            md += ".\n";
        }
    }
    let series = scaling_series(rows);
    if !series.is_empty() {
        md += "\n## Scaling with resolution\n\nFitted exponent of GPU time against pixel count \
               (1.0 = linear), per line of `time_vs_resolution.png`:\n\n| series | exponent | \
               smallest | largest |\n|---|---:|---:|---:|\n";
        for (label, points) in &series {
            let (first, last) = (points[0], points[points.len() - 1]);
            let _ = writeln!(
                md,
                "| {label} | {} | {:.3} ms @ {:.0} px | {:.3} ms @ {:.0} px |",
                fmt(fit_exponent(points), 3),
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
mod tests {
    use super::*;

    #[test]
    fn exponent_of_power_laws() {
        let linear: Vec<_> = [1e4, 1e5, 1e6].iter().map(|&p| (p, 2e-5 * p)).collect();
        assert!((fit_exponent(&linear).unwrap() - 1.0).abs() < 1e-9);
        let sqrt: Vec<_> = [1e4, 1e6].iter().map(|&p: &f64| (p, p.sqrt())).collect();
        assert!((fit_exponent(&sqrt).unwrap() - 0.5).abs() < 1e-9);
        assert_eq!(fit_exponent(&[(1e4, 1.0)]), None);
        assert_eq!(fit_exponent(&[(1e4, 1.0), (1e4, 2.0)]), None);
    }

    #[test]
    fn pareto_front_keeps_the_undominated() {
        let points = [
            (1.0, 0.5),
            (2.0, 0.3),
            (3.0, 0.4),
            (0.5, 0.9),
            (4.0, 0.1),
            (2.0, 0.2),
        ];
        assert_eq!(pareto_front(&points), [3, 0, 5, 4]);
        assert!(pareto_front(&[(f64::NAN, 1.0)]).is_empty());
    }

    #[test]
    fn csv_header_and_line_have_the_same_columns() {
        use crate::report::{SweepConfig, SweepRow};
        let row = ReportRow {
            scene: "s".into(),
            row: SweepRow {
                config: SweepConfig::Floor,
                width: 4,
                height: 2,
                passes: vec![(
                    AoPass::Floor,
                    crate::diagnostics::TimingStats::of([1.0, 3.0]),
                )],
                frame_ms: 5.0,
                ao: None,
            },
            metrics: None,
        };
        let line = csv_line(&row);
        assert_eq!(line.split(',').count(), csv_header().split(',').count());
        assert!(
            line.starts_with("s,floor,-,none,4,2,8,2.0000,3.0000,"),
            "{line}"
        );
        let json = to_json(
            &DeviceInfo {
                name: "x".into(),
                driver: "d".into(),
                backend: "Vulkan".into(),
                is_cpu: true,
            },
            &[row],
            &[],
        );
        assert!(json.contains("\"floor_median_ms\": 2.0000") && json.contains("\"rmse\": null"));
    }
}
