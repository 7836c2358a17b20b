//! PNG charts with plotters, text in an embedded font (no system font libraries).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use super::rows::{DeviceInfo, pareto_front};

const SIZE: (u32, u32) = (960, 640);

fn register_embedded_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is a valid TTF compiled into epaint_default_fonts; failure would be a bug there.
        let _ = register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// One colour per series (an algorithm with its variant and resolution; Bevy's SSAO per
/// quality level), stable across charts. Labels look like `hbao-cosine-half/low/none r0.50`
/// (error charts) or `showcase:bevy_ssao/low` (scaling chart).
fn colour(label: &str) -> RGBColor {
    let label = label.rsplit(':').next().unwrap_or(label);
    let mut parts = label.split(['/', ' ']);
    let series = parts.next().unwrap_or("");
    let preset = parts.next().unwrap_or("");
    match series {
        "ssao" => RGBColor(31, 119, 180),
        "ssao_plus" => RGBColor(44, 160, 44),
        "ssao-pyramid" => RGBColor(105, 170, 220),
        "ssao_plus-pyramid" => RGBColor(120, 210, 110),
        "hbao" | "hbao-gl_ssao" => RGBColor(214, 39, 40),
        "hbao-horizon" => RGBColor(148, 103, 189),
        "hbao-cosine" => RGBColor(23, 190, 207),
        "hbao-cosine-half" => RGBColor(0, 95, 105),
        "hbao-cosine-half-temporal" => RGBColor(0, 160, 90),
        "hbao-cosine-pyramid" => RGBColor(188, 189, 34),
        "hbao-cosine-constant" => RGBColor(140, 86, 75),
        "hbao-cosine-constant-half" => RGBColor(90, 50, 40),
        "hbao-cosine-back_faces" => RGBColor(227, 119, 194),
        "hbao-cosine-back_faces-half" => RGBColor(150, 40, 120),
        "hbao-cosine-back_faces-half-temporal" => RGBColor(230, 60, 150),
        "default" => RGBColor(200, 0, 60),
        "floor" => RGBColor(127, 127, 127),
        "floor-motion_vectors" => RGBColor(90, 90, 90),
        "bevy_ssao" => match preset {
            "low" => RGBColor(255, 187, 120),
            "medium" => RGBColor(255, 152, 60),
            "ultra" => RGBColor(160, 80, 0),
            _ => RGBColor(255, 127, 14),
        },
        _ => RGBColor(0, 0, 0),
    }
}

/// Renders into an RGB buffer and encodes it as PNG.
fn save(
    path: &Path,
    draw: impl FnOnce(&DrawingArea<BitMapBackend, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), String> {
    register_embedded_font();
    let mut buffer = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    image::RgbImage::from_raw(SIZE.0, SIZE.1, buffer)
        .ok_or("chart buffer size")?
        .save(path)
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    (lo / pad, hi * pad)
}

/// GPU time against pixel count, log-log, one line per series.
pub(super) fn time_against_resolution(
    path: &Path,
    device: &DeviceInfo,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<(), String> {
    let points = || series.iter().flat_map(|(_, p)| p.iter().copied());
    let (x0, x1) = range(points().map(|p| p.0), 1.2);
    let (y0, y1) = range(points().map(|p| p.1).filter(|t| *t > 0.0), 1.5);
    save(path, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("AO GPU time against resolution ({})", device.name),
                ("sans-serif", 22),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .x_desc("pixels")
            .y_desc("GPU ms (median)")
            .x_label_formatter(&|x| format!("{:.1}M", x / 1e6))
            .draw()
            .map_err(|e| e.to_string())?;
        for (label, points) in series {
            let style = colour(label).stroke_width(2);
            chart
                .draw_series(LineSeries::new(points.iter().copied(), style))
                .map_err(|e| e.to_string())?
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&p| Circle::new(p, 3, colour(label).filled())),
                )
                .map_err(|e| e.to_string())?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())
    })
}

/// Largest `1 - skill` drawn: twice no AO's error.
const OFF_CHART_ERROR: f64 = 2.0;

/// Error (1 - skill: the MSE as a share of no AO's) against GPU time, one point per setting,
/// the Pareto front drawn as a line.
pub(super) fn error_against_time(
    path: &Path,
    device: &DeviceInfo,
    scene: &str,
    points: &[(String, f64, f64)],
) -> Result<(), String> {
    let (x0, x1) = range(points.iter().map(|p| p.1).filter(|t| *t > 0.0), 1.3);
    // Settings worse than twice no AO's error would squash the rest: counted in the caption
    // (none can be on the front: "no AO" itself is faster, with error 1).
    let off_chart = points.iter().filter(|p| p.2 > OFF_CHART_ERROR).count();
    let points: Vec<(String, f64, f64)> = points
        .iter()
        .filter(|p| p.2 <= OFF_CHART_ERROR)
        .cloned()
        .collect();
    let xy: Vec<(f64, f64)> = points.iter().map(|p| (p.1, p.2)).collect();
    let front = pareto_front(&xy);
    let y1 = xy.iter().map(|p| p.1).fold(0.0, f64::max) * 1.15 + 1e-3;
    let points = &points[..];
    save(path, |root| {
        // The front's labels would overlap along its line: the chart numbers its points and a
        // key beside it names them.
        let title = if off_chart > 0 {
            format!(
                "{scene}: error against GPU time ({}); {off_chart} with 1 - skill > {OFF_CHART_ERROR} off the chart",
                device.name
            )
        } else {
            format!("{scene}: error against GPU time ({})", device.name)
        };
        // The title spans the chart and its key.
        let root = root
            .titled(&title, ("sans-serif", 17))
            .map_err(|e| e.to_string())?;
        let (root, key) = root.split_horizontally(SIZE.0 - KEY_WIDTH);
        draw_front_key(&key, points, &front)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d((x0..x1).log_scale(), 0.0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .x_labels(8)
            .x_desc("GPU ms (median, all AO passes)")
            .y_desc("1 - skill (MSE / MSE of no AO, surfaces only)")
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(
                front.iter().map(|&i| xy[i]),
                BLACK.mix(0.6).stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
        let mut legend_done: Vec<&str> = Vec::new();
        for (label, t, e) in points {
            let algorithm = label.split(['/', ' ']).next().unwrap_or("");
            let colour = colour(label);
            let blurred = !label.contains("/none");
            let series = chart
                .draw_series(std::iter::once(if blurred {
                    Circle::new((*t, *e), 5, colour.filled())
                } else {
                    Circle::new((*t, *e), 5, colour.stroke_width(2))
                }))
                .map_err(|e| e.to_string())?;
            if !legend_done.contains(&algorithm) {
                legend_done.push(algorithm);
                series
                    .label(algorithm.to_string())
                    .legend(move |(x, y)| Circle::new((x + 9, y), 5, colour.filled()));
            }
        }
        for (n, &i) in front.iter().enumerate() {
            let (_, t, e) = &points[i];
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((*t, *e))
                        + Text::new(
                            format!("{}", n + 1),
                            (6, -16),
                            ("sans-serif", 14).into_font(),
                        ),
                ))
                .map_err(|e| e.to_string())?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())
    })
}

/// Width of the key that names the front's numbered points, right of the error chart.
const KEY_WIDTH: u32 = 300;

/// Lists the front's points, cheapest first, by the numbers the chart gives them.
fn draw_front_key(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    points: &[(String, f64, f64)],
    front: &[usize],
) -> Result<(), String> {
    let title = ("sans-serif", 15).into_font();
    let line = ("sans-serif", 12).into_font();
    area.draw(&Text::new("Pareto front", (8, 24), title))
        .map_err(|e| e.to_string())?;
    area.draw(&Text::new(
        "n  ms  1 - skill  configuration",
        (8, 44),
        line.clone(),
    ))
    .map_err(|e| e.to_string())?;
    for (n, &i) in front.iter().enumerate() {
        let (label, t, e) = &points[i];
        let text = format!("{}  {t:.1}  {e:.3}  {label}", n + 1);
        let y = 62 + 16 * n as i32;
        area.draw(&Text::new(text, (8, y), line.clone()))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::SweepConfig;
    use bevy::pbr::ScreenSpaceAmbientOcclusionQualityLevel as Quality;
    use bevy_ao::AoPreset;

    /// Bug caught: the half-resolution series fell through to the colour of Bevy's SSAO at the
    /// same preset (`hbao-cosine-half/low` drawn as Bevy Low), so the chart mixed them up.
    #[test]
    fn every_series_of_a_full_report_has_its_own_colour() {
        let configs = SweepConfig::all(
            &AoPreset::ALL,
            &[Quality::Low, Quality::Medium, Quality::High, Quality::Ultra],
        );
        let mut seen: Vec<(String, RGBColor)> = Vec::new();
        for config in &configs {
            let series = match config {
                SweepConfig::BevySsao(_) => format!("bevy_ssao/{}", config.preset()),
                // Charted through their rungs' rows, never as a series of their own.
                SweepConfig::Budget { .. } => continue,
                _ => config.series_name(),
            };
            let in_error_chart = colour(&format!("{} r0.50", config.label()));
            let in_scaling_chart = colour(&format!("showcase:{series}"));
            assert_eq!(in_error_chart, in_scaling_chart, "{series}");
            for (other, c) in &seen {
                assert!(
                    *other == series || *c != in_error_chart,
                    "{series} looks like {other}"
                );
            }
            seen.push((series, in_error_chart));
        }
        assert!(seen.iter().all(|(_, c)| *c != RGBColor(0, 0, 0)));
    }
}
