//! `results.csv` and `results.json`: one table of columns, each a name and how to read it from a
//! row, written by the `csv` crate and by `serde_json`, so both files hold the same rows and no
//! value (a glTF file name with a comma, say) can break either.

use std::path::Path;

use serde::Serialize;
use serde_json::{Map, Value};

use super::rows::{CameraMotion, DeviceInfo, ReportRow, ScreenLimitRow};
use crate::harness::still_taa::MEASURED_FRAMES;
use bevy_ao::diagnostics::{AoPass, TimingStats};

/// One value of a row, numbers already rounded to their column's digits.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Cell {
    Text(String),
    Integer(Option<u64>),
    Number(Option<f64>),
}

impl Cell {
    fn number(value: Option<f64>, digits: usize) -> Self {
        // Rounded through its text so that the CSV and the JSON hold the same value.
        Self::Number(value.filter(|v| v.is_finite()).map(|v| {
            format!("{v:.digits$}")
                .parse()
                .expect("a formatted f64 parses")
        }))
    }

    fn csv(&self) -> String {
        match self {
            Self::Text(text) => text.clone(),
            Self::Integer(value) => value.map_or(String::new(), |v| v.to_string()),
            Self::Number(value) => value.map_or(String::new(), |v| v.to_string()),
        }
    }

    fn json(&self) -> Value {
        match self {
            Self::Text(text) => Value::String(text.clone()),
            Self::Integer(value) => value.map_or(Value::Null, Value::from),
            Self::Number(value) => value.map_or(Value::Null, Value::from),
        }
    }
}

/// A column: its name and its value in a row.
pub(super) struct Column {
    pub name: String,
    pub value: Box<dyn Fn(&ReportRow) -> Cell>,
}

fn column(name: impl Into<String>, value: impl Fn(&ReportRow) -> Cell + 'static) -> Column {
    Column {
        name: name.into(),
        value: Box::new(value),
    }
}

/// Passes with their own columns, in column order: every pass that does AO work.
fn pass_columns() -> impl Iterator<Item = AoPass> {
    AoPass::ALL.into_iter().filter(|pass| pass.is_ao_work())
}

fn pass_stats(r: &ReportRow, pass: AoPass) -> Option<TimingStats> {
    r.row
        .passes
        .iter()
        .find(|(p, _)| *p == pass)
        .and_then(|(_, s)| *s)
}

/// Whole-image error columns, named as in `Metrics::named`.
pub(super) const ERROR_COLUMNS: [&str; 6] = [
    "rmse",
    "bias",
    "ssim",
    "psnr",
    "max_abs_error",
    "within_0_05",
];

/// Surface error columns, named as in `SurfaceMetrics::named`.
pub(super) const SURFACE_COLUMNS: [&str; 5] = [
    "rmse_surface",
    "rmse_occluded",
    "bias_occluded",
    "false_occlusion",
    "skill",
];

/// A whole-image metric of a row by name.
pub(super) fn metric(r: &ReportRow, name: &str) -> Option<f64> {
    let named = r.metrics.as_ref()?.named();
    named.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

/// A surface metric of a row by name.
pub(super) fn surface_metric(r: &ReportRow, name: &str) -> Option<f64> {
    let named = r.surface?.named();
    named.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

/// Every column of the results, in order.
pub(super) fn columns() -> Vec<Column> {
    let text = |f: fn(&ReportRow) -> String| move |r: &ReportRow| Cell::Text(f(r));
    let mut columns = vec![
        column("scene", text(|r| r.scene.clone())),
        column("algorithm", text(|r| r.row.config.algorithm().into())),
        column("variant", text(|r| r.row.config.variant().into())),
        column("preset", text(|r| r.row.config.preset())),
        column("blur", text(|r| r.row.config.blur().into())),
        column("resolution", text(|r| r.row.config.resolution().into())),
        column("radius", |r| Cell::number(r.radius.map(f64::from), 4)),
        // A row without a history is one frame of a still camera.
        column(
            "camera",
            text(|r| r.history.map_or("still", |h| h.camera.name()).into()),
        ),
        column(
            "taa",
            text(|r| if r.taa.is_some() { "on" } else { "off" }.into()),
        ),
        // A TAA row is measured over frames after it settled.
        column("frames", |r| {
            Cell::Integer(match (r.history, r.taa) {
                (_, Some(_)) => Some(MEASURED_FRAMES as u64),
                (None, None) => Some(1),
                (Some(h), None) if h.camera == CameraMotion::Still => Some(h.frames.into()),
                (Some(_), None) => None,
            })
        }),
        column("path_frames", |r| {
            Cell::Integer(
                r.history
                    .filter(|h| h.camera == CameraMotion::Path)
                    .map(|h| h.frames.into()),
            )
        }),
        // A budget row: its budget and the rung it settled on.
        column("budget_ms", |r| {
            Cell::number(r.row.budget.map(|b| b.budget_ms), 3)
        }),
        column(
            "rung",
            text(|r| r.row.budget.map_or(String::new(), |b| b.rung.name().into())),
        ),
        column("width", |r| Cell::Integer(Some(r.row.width.into()))),
        column("height", |r| Cell::Integer(Some(r.row.height.into()))),
        column("pixels", |r| {
            Cell::Integer(Some(u64::from(r.row.width) * u64::from(r.row.height)))
        }),
    ];
    for pass in pass_columns() {
        columns.push(column(format!("{}_median_ms", pass.name()), move |r| {
            Cell::number(pass_stats(r, pass).map(|s| s.median_ms), 4)
        }));
        columns.push(column(format!("{}_p95_ms", pass.name()), move |r| {
            Cell::number(pass_stats(r, pass).map(|s| s.p95_ms), 4)
        }));
    }
    columns.extend([
        column("total_median_ms", |r| {
            Cell::number(r.row.total_median_ms(), 4)
        }),
        column("total_p95_ms", |r| Cell::number(r.row.total_p95_ms(), 4)),
        column("ns_per_pixel", |r| Cell::number(r.row.ns_per_pixel(), 2)),
        column("samples", |r| {
            let counts = r.row.passes.iter().filter_map(|(_, s)| s.map(|s| s.count));
            Cell::Integer(counts.min().map(|c| c as u64))
        }),
        column("frame_ms", |r| Cell::number(Some(r.row.frame_ms), 2)),
        column("bytes_per_pixel", |r| {
            Cell::number(r.row.bytes_per_pixel, 3)
        }),
        column(
            "ao_format",
            text(|r| r.row.ao_format.map_or(String::new(), |f| format!("{f:?}"))),
        ),
    ]);
    for name in ERROR_COLUMNS {
        columns.push(column(name, move |r| Cell::number(metric(r, name), 5)));
    }
    for name in SURFACE_COLUMNS {
        columns.push(column(name, move |r| {
            Cell::number(surface_metric(r, name), 5)
        }));
    }
    columns.extend([
        column("rmse_vs_screen_limit", |r| {
            Cell::number(r.rmse_vs_screen_limit, 5)
        }),
        column("skill_converged", |r| {
            let converged = r.taa.and_then(|t| t.converged);
            Cell::number(converged.map(|m| m.skill), 5)
        }),
        column("flicker_ao", |r| {
            Cell::number(r.taa.and_then(|t| t.ao_flicker), 5)
        }),
        column("flicker_lit", |r| {
            Cell::number(r.taa.map(|t| t.lit_flicker), 4)
        }),
        column("flicker_lit_over_4", |r| {
            Cell::number(r.taa.map(|t| t.lit_over_4_levels), 5)
        }),
        column("grain_ao", |r| {
            Cell::number(r.taa.and_then(|t| t.ao_grain), 5)
        }),
        column("grain_lit", |r| Cell::number(r.taa.map(|t| t.lit_grain), 4)),
        column("skill_min", |r| {
            Cell::number(r.history.and_then(|h| h.skill_min), 5)
        }),
        column("disoccluded_error", |r| {
            Cell::number(r.history.and_then(|h| h.disoccluded_error), 5)
        }),
        column("disoccluded_error_se", |r| {
            Cell::number(r.history.and_then(|h| h.disoccluded_error_se), 5)
        }),
        column("disoccluded_pixels", |r| {
            Cell::Integer(r.history.and_then(|h| h.disoccluded_pixels))
        }),
        column(
            "error_map",
            text(|r| r.error_map.clone().unwrap_or_default()),
        ),
    ]);
    columns
}

/// `results.csv`.
pub(super) fn write_csv(path: &Path, rows: &[ReportRow]) -> Result<(), String> {
    let error = |e: csv::Error| format!("{}: {e}", path.display());
    let mut writer = csv::Writer::from_path(path).map_err(error)?;
    let columns = columns();
    writer
        .write_record(columns.iter().map(|c| c.name.as_str()))
        .map_err(error)?;
    for r in rows {
        writer
            .write_record(columns.iter().map(|c| (c.value)(r).csv()))
            .map_err(error)?;
    }
    writer
        .flush()
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// The device of `results.json`.
#[derive(Serialize)]
struct JsonDevice<'a> {
    name: &'a str,
    driver: &'a str,
    backend: &'a str,
    kind: &'a str,
}

/// A screen limit of `results.json`: the scene, radius, thickness and its surface metrics.
#[derive(Serialize)]
struct JsonScreenLimit<'a> {
    scene: &'a str,
    radius: f32,
    thickness: f32,
    #[serde(flatten)]
    metrics: Map<String, Value>,
}

/// `results.json`: the device, the notes, the rows of `results.csv` (same columns, same values,
/// empty cells as `null`) and the screen limits.
#[derive(Serialize)]
struct JsonReport<'a> {
    device: JsonDevice<'a>,
    notes: &'a [String],
    rows: Vec<Map<String, Value>>,
    screen_limits: Vec<JsonScreenLimit<'a>>,
}

/// `results.json`.
pub(super) fn to_json(
    device: &DeviceInfo,
    rows: &[ReportRow],
    screen_limits: &[ScreenLimitRow],
    notes: &[String],
) -> String {
    let columns = columns();
    let report = JsonReport {
        device: JsonDevice {
            name: &device.name,
            driver: &device.driver,
            backend: &device.backend,
            kind: device.kind(),
        },
        notes,
        rows: rows
            .iter()
            .map(|r| {
                columns
                    .iter()
                    .map(|c| (c.name.clone(), (c.value)(r).json()))
                    .collect()
            })
            .collect(),
        screen_limits: screen_limits
            .iter()
            .map(|l| JsonScreenLimit {
                scene: &l.scene,
                radius: l.radius,
                thickness: l.thickness,
                metrics: l
                    .surface
                    .named()
                    .iter()
                    .map(|(name, v)| (name.to_string(), Cell::number(Some(*v), 5).json()))
                    .collect(),
            })
            .collect(),
    };
    serde_json::to_string_pretty(&report).expect("the report serialises") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{SweepConfig, SweepRow};

    fn device() -> DeviceInfo {
        DeviceInfo {
            name: "x".into(),
            driver: "d".into(),
            backend: "Vulkan".into(),
            is_cpu: true,
        }
    }

    fn floor_row(scene: &str) -> ReportRow {
        ReportRow::unscored(
            scene,
            &SweepRow {
                config: SweepConfig::Floor,
                width: 4,
                height: 2,
                passes: vec![(AoPass::Floor, TimingStats::of([1.0, 3.0]))],
                frame_ms: 5.0,
                ao: None,
                bytes_per_pixel: Some(2.0),
                ao_format: Some(bevy::render::render_resource::TextureFormat::R16Float),
                budget: None,
            },
        )
    }

    /// Bug caught: a JSON built by splitting CSV lines on commas, which a scene (glTF file)
    /// name with a comma or a quote shifts by a column.
    #[test]
    fn json_holds_exactly_the_rows_of_the_csv() {
        let dir = std::env::temp_dir().join(format!("bevy_ao_table_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rows = [floor_row("plain"), floor_row("my, \"odd\" scene.glb")];
        let csv_path = dir.join("results.csv");
        write_csv(&csv_path, &rows).unwrap();
        let json: Value = serde_json::from_str(&to_json(&device(), &rows, &[], &[])).unwrap();
        let mut reader = csv::Reader::from_path(&csv_path).unwrap();
        let header = reader.headers().unwrap().clone();
        let csv_rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        let json_rows = json["rows"].as_array().unwrap();
        assert_eq!(csv_rows.len(), 2);
        assert_eq!(json_rows.len(), 2);
        for (csv_row, json_row) in csv_rows.iter().zip(json_rows) {
            let json_row = json_row.as_object().unwrap();
            assert_eq!(json_row.len(), header.len());
            for (name, text) in header.iter().zip(csv_row) {
                let value = &json_row[name];
                match value {
                    Value::Null => assert_eq!(text, "", "{name}"),
                    Value::String(s) => assert_eq!(s, text, "{name}"),
                    Value::Number(n) => {
                        assert_eq!(n.as_f64().unwrap(), text.parse::<f64>().unwrap(), "{name}")
                    }
                    other => panic!("{name}: {other:?}"),
                }
            }
        }
        assert_eq!(&csv_rows[1][0], "my, \"odd\" scene.glb");
        assert_eq!(json_rows[0]["floor_median_ms"], 2.0);
        assert_eq!(json_rows[0]["floor_p95_ms"], 3.0);
        assert_eq!(json_rows[0]["pixels"], 8);
        assert_eq!(json_rows[0]["rmse"], Value::Null);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
