//! The scores of a finished sweep: every captured AO image against the ray-traced reference
//! and the screen-space limit at each of its radii, the motion vectors' cost and the budget
//! rows' rungs.

use bevy::prelude::*;

use std::path::PathBuf;

use crate::ground_truth::{
    ReferenceCamera, ReferenceScene, ReferenceSettings, ScreenLimitSettings, render_reference,
    screen_space_limit,
};
use crate::metrics::{AoImage, compare, compare_surface, write_masked_error_map};
use bevy_ao::diagnostics::AoPass;

use super::{
    MISMATCH_TOLERANCE, REPORT_RADIUS, ReportRow, SCREEN_LIMIT_THICKNESS, ScreenLimitRow,
    SweepConfig, SweepResults,
};

/// How [`evaluate`] scores a sweep.
#[derive(Clone, Debug)]
pub struct EvaluateOptions {
    /// Cosine-weighted rays per reference pixel (and per screen-limit pixel).
    pub rays_per_pixel: u32,
    /// The screen-space limit's thickness behind visible surfaces, in metres.
    pub thickness: f32,
    /// Where per-row error maps (PNG) go, if anywhere: `<dir>/maps/<scene>_<label>_r<radius>.png`.
    pub maps_dir: Option<PathBuf>,
}

impl EvaluateOptions {
    /// `rays_per_pixel` rays, [`SCREEN_LIMIT_THICKNESS`], no maps.
    pub fn new(rays_per_pixel: u32) -> Self {
        Self {
            rays_per_pixel,
            thickness: SCREEN_LIMIT_THICKNESS,
            maps_dir: None,
        }
    }
}

/// What [`evaluate`] found: one report row per (sweep row, scored radius), and the
/// screen-space limit of the scene at each radius.
#[derive(Clone, Debug, Default)]
pub struct Evaluation {
    /// The rows.
    pub rows: Vec<ReportRow>,
    /// The screen-space limit against the full reference, per radius.
    pub screen_limits: Vec<ScreenLimitRow>,
}

/// The references of one radius: the ray-traced truth, the screen-space limit, and the pixels
/// scored against them.
struct References {
    radius: f32,
    truth: AoImage,
    screen_limit: AoImage,
    scored: Vec<bool>,
}

impl References {
    /// Traces the reference at `radius`, masks sky and surface mismatches, and marches the
    /// screen-space limit against the rasterised `depth`.
    fn new(
        scene: &ReferenceScene,
        camera: &ReferenceCamera,
        depth: &[f32],
        radius: f32,
        options: &EvaluateOptions,
    ) -> Result<Self, String> {
        let reference = render_reference(
            scene,
            camera,
            &ReferenceSettings {
                radius,
                rays_per_pixel: options.rays_per_pixel,
                seed: 1,
            },
        );
        let limit = screen_space_limit(
            &reference,
            camera,
            depth,
            &ScreenLimitSettings {
                radius,
                thickness: options.thickness,
                rays_per_pixel: options.rays_per_pixel,
                ..default()
            },
        );
        let image = |data| AoImage::new(reference.width, reference.height, data);
        Ok(Self {
            radius,
            truth: image(reference.ao.clone()).map_err(|e| e.to_string())?,
            screen_limit: image(limit).map_err(|e| e.to_string())?,
            scored: reference.scored_mask(depth, MISMATCH_TOLERANCE),
        })
    }
}

/// Scores every captured AO image of a sweep against the ray-traced reference of each of its
/// radii ([`SweepConfig::scored_radii`]) on the pixels both the reference and the rasteriser
/// see as the same surface, and against the screen-space limit at that radius.
pub fn evaluate(
    results: &SweepResults,
    scene: &ReferenceScene,
    options: &EvaluateOptions,
) -> Result<Evaluation, String> {
    let mut evaluation = Evaluation::default();
    let mut references: Vec<References> = Vec::new();
    if let Some(dir) = &options.maps_dir {
        std::fs::create_dir_all(dir.join("maps")).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    for row in &results.rows {
        let (Some(ao), Some(camera), Some(depth)) =
            (&row.ao, &results.reference_camera, &results.depth)
        else {
            evaluation
                .rows
                .push(ReportRow::unscored(&results.scene, row));
            continue;
        };
        if row.config.scored_radii().is_empty() {
            evaluation
                .rows
                .push(ReportRow::unscored(&results.scene, row));
            continue;
        }
        let image = AoImage::new(row.width, row.height, ao.clone()).map_err(|e| e.to_string())?;
        for radius in row.config.scored_radii() {
            if !references.iter().any(|r| r.radius == radius) {
                let refs = References::new(scene, camera, depth, radius, options)?;
                evaluation.screen_limits.push(ScreenLimitRow {
                    scene: results.scene.clone(),
                    radius,
                    thickness: options.thickness,
                    surface: compare_surface(&refs.screen_limit, &refs.truth, &refs.scored)
                        .map_err(|e| e.to_string())?,
                });
                references.push(refs);
            }
            let refs = references.iter().find(|r| r.radius == radius).unwrap();
            let mask = &refs.scored;
            let surface = compare_surface(&image, &refs.truth, mask).map_err(|e| e.to_string())?;
            let against_limit =
                compare_surface(&image, &refs.screen_limit, mask).map_err(|e| e.to_string())?;
            let error_map = match &options.maps_dir {
                Some(dir) => {
                    let name = format!(
                        "maps/{}_{}_r{radius:.2}.png",
                        file_safe(&results.scene),
                        file_safe(&row.config.label())
                    );
                    write_masked_error_map(&image, &refs.truth, Some(mask), 0.5, dir.join(&name))
                        .map_err(|e| format!("{name}: {e}"))?;
                    Some(name)
                }
                None => None,
            };
            evaluation.rows.push(ReportRow {
                scene: results.scene.clone(),
                row: row.clone(),
                radius: Some(radius),
                metrics: Some(compare(&image, &refs.truth).map_err(|e| e.to_string())?),
                surface: Some(surface),
                rmse_vs_screen_limit: Some(against_limit.rmse_surface),
                error_map,
                history: None,
                taa: None,
            });
        }
    }
    add_motion_vector_cost(&mut evaluation.rows);
    score_budgets(&mut evaluation.rows);
    Ok(evaluation)
}

/// Gives every budget row the scores of its settled rung: those of the first scored row of the
/// same scene that runs the rung's settings (the same image the budget's camera would show
/// there). A rung the run did not score leaves the row unscored.
pub fn score_budgets(rows: &mut [ReportRow]) {
    let scores: Vec<Option<ReportRow>> = rows
        .iter()
        .map(|r| {
            let rung = r.row.budget?.rung.settings();
            rows.iter()
                .find(|s| {
                    s.scene == r.scene
                        && s.skill().is_some()
                        && s.radius == Some(REPORT_RADIUS)
                        && s.history.is_none()
                        && s.row.config.ours() == Some(rung)
                })
                .cloned()
        })
        .collect();
    for (row, scored) in rows.iter_mut().zip(scores) {
        if let Some(scored) = scored {
            row.radius = scored.radius;
            row.metrics = scored.metrics;
            row.surface = scored.surface;
            row.rmse_vs_screen_limit = scored.rmse_vs_screen_limit;
            row.error_map = scored.error_map;
        }
    }
}

/// Adds to every row of a configuration with a history the cost of Bevy's motion-vector
/// prepass at its scene and resolution, as an [`AoPass::MotionVectors`] pass: the median frame
/// time of [`SweepConfig::FloorMotionVectors`] less the [`SweepConfig::Floor`]'s (at least 0),
/// where both were measured.
pub fn add_motion_vector_cost(rows: &mut [ReportRow]) {
    let frame_ms = |rows: &[ReportRow], scene: &str, size: (u32, u32), config: &SweepConfig| {
        rows.iter()
            .find(|r| {
                r.scene == scene && (r.row.width, r.row.height) == size && r.row.config == *config
            })
            .map(|r| {
                (
                    r.row.frame_ms,
                    r.row
                        .passes
                        .first()
                        .and_then(|p| p.1)
                        .map_or(0, |s| s.count),
                )
            })
    };
    let costs: Vec<Option<bevy_ao::diagnostics::TimingStats>> = rows
        .iter()
        .map(|r| {
            r.row.config.temporal_settings()?;
            let size = (r.row.width, r.row.height);
            let (floor, count) = frame_ms(rows, &r.scene, size, &SweepConfig::Floor)?;
            let (with, _) = frame_ms(rows, &r.scene, size, &SweepConfig::FloorMotionVectors)?;
            let ms = (with - floor).max(0.0);
            Some(bevy_ao::diagnostics::TimingStats {
                median_ms: ms,
                p95_ms: ms,
                count,
            })
        })
        .collect();
    for (row, cost) in rows.iter_mut().zip(costs) {
        if let Some(cost) = cost {
            row.row.passes.push((AoPass::MotionVectors, Some(cost)));
        }
    }
}

/// Letters, digits, `-` and `_` only (a scene name may come from a user's file name).
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::SweepRow;
    use bevy_ao::{AmbientOcclusion, AoPreset, AoTemporal, HbaoSettings};

    /// The motion vectors cost what the floor's frame gains with them, added to the rows with a
    /// history only, at the scene and size where both floors ran.
    #[test]
    fn motion_vector_cost_is_the_floors_frame_time_difference() {
        use bevy_ao::diagnostics::TimingStats;
        let row = |config: &SweepConfig, width: u32, frame_ms: f64| {
            ReportRow::unscored(
                "s",
                &SweepRow {
                    config: config.clone(),
                    width,
                    height: 8,
                    passes: vec![(AoPass::Floor, TimingStats::of([1.0, 1.0]))],
                    frame_ms,
                    ao: None,
                    bytes_per_pixel: None,
                    ao_format: None,
                    budget: None,
                },
            )
        };
        let plain = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(bevy_ao::AoResolution::Full);
        let temporal = SweepConfig::Ao {
            settings: plain.with_temporal(AoTemporal::accumulate()),
            preset: AoPreset::High,
        };
        let plain = SweepConfig::Ao {
            settings: plain,
            preset: AoPreset::High,
        };
        let mut rows = vec![
            row(&SweepConfig::Floor, 8, 10.0),
            row(&SweepConfig::FloorMotionVectors, 8, 13.5),
            row(&temporal, 8, 50.0),
            row(&plain, 8, 40.0),
            // At 16 pixels wide no floor ran: no cost is known.
            row(&temporal, 16, 50.0),
        ];
        add_motion_vector_cost(&mut rows);
        let expected = TimingStats {
            median_ms: 3.5,
            p95_ms: 3.5,
            count: 2,
        };
        assert_eq!(
            rows[2].row.passes.last(),
            Some(&(AoPass::MotionVectors, Some(expected)))
        );
        assert_eq!(rows[2].row.total_median_ms(), Some(4.5));
        assert_eq!(rows[3].row.passes.len(), 1, "no history, no motion vectors");
        assert_eq!(
            rows[4].row.passes.len(),
            1,
            "no floors measured at that size"
        );
    }
}
