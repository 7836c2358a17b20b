//! What the report's writers and charts share: the rows (one per measured configuration and
//! radius, with their scores), the device they were measured on, the screen-space limit's
//! rows, and the fits over them (the Pareto front, the scaling exponent).

use bevy::prelude::*;
use bevy::render::renderer::RenderAdapterInfo;

use super::SweepRow;
use crate::harness::still_taa::StillTaaScore;
use crate::metrics::{Metrics, SurfaceMetrics};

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

/// One report row: a sweep step of a scene, with its error against the reference at one radius
/// when the step was at the error resolution.
#[derive(Clone, Debug)]
pub struct ReportRow {
    /// Scene name.
    pub scene: String,
    /// The measured step.
    pub row: SweepRow,
    /// The reference radius the errors are measured at.
    pub radius: Option<f32>,
    /// Whole-image metrics against the reference (sky included).
    pub metrics: Option<Metrics>,
    /// Errors on the scored pixels (sky and surface mismatches masked).
    pub surface: Option<SurfaceMetrics>,
    /// RMSE against the screen-space limit at the same radius, on the scored pixels: the
    /// estimator's own error, the part a better estimator could remove.
    pub rmse_vs_screen_limit: Option<f64>,
    /// The error map's path relative to the report's folder.
    pub error_map: Option<String>,
    /// For a configuration with a history, how its camera moved and what it scored there
    /// (`None`: a still camera scored on one frame, as every other row).
    pub history: Option<HistoryScore>,
    /// For a row of the still camera with TAA, its image over time (then its surface metrics
    /// are those of the last frame's AO texture; `None`: a camera without TAA).
    pub taa: Option<StillTaaScore>,
}

/// How the camera of a temporal row moved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraMotion {
    /// A still camera, scored a given number of frames after its history started.
    Still,
    /// A scripted orbit, every frame scored against its own reference.
    Path,
}

impl CameraMotion {
    /// `still` or `path`, the `camera` column.
    pub fn name(self) -> &'static str {
        match self {
            Self::Still => "still",
            Self::Path => "path",
        }
    }
}

/// What a temporal row measured beyond its error metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HistoryScore {
    /// How the camera moved.
    pub camera: CameraMotion,
    /// Still: the frames since the history started (the history's length when scored).
    /// Path: the frames along the path, each scored.
    pub frames: u32,
    /// Path: the lowest per-frame skill (the row's skill is the per-frame mean).
    pub skill_min: Option<f64>,
    /// Path: the mean |AO - reference| on the pixels whose history started over in their
    /// frame (for a row without a history: on the same pixels of the history's run).
    pub disoccluded_error: Option<f64>,
    /// Path: those pixels, summed over the path's frames.
    pub disoccluded_pixels: Option<u64>,
    /// Path: the standard error of `disoccluded_error` (its noise over those pixels).
    pub disoccluded_error_se: Option<f64>,
}

impl HistoryScore {
    /// A still camera's score `frames` frames after its history started (the path's fields
    /// empty).
    pub fn still(frames: u32) -> Self {
        Self {
            camera: CameraMotion::Still,
            frames,
            skill_min: None,
            disoccluded_error: None,
            disoccluded_pixels: None,
            disoccluded_error_se: None,
        }
    }
}

impl ReportRow {
    /// A row with timings only.
    pub fn unscored(scene: &str, row: &SweepRow) -> Self {
        Self {
            scene: scene.to_string(),
            row: row.clone(),
            radius: None,
            metrics: None,
            surface: None,
            rmse_vs_screen_limit: None,
            error_map: None,
            history: None,
            taa: None,
        }
    }

    /// The skill score, if scored.
    pub fn skill(&self) -> Option<f64> {
        self.surface.map(|s| s.skill).filter(|s| s.is_finite())
    }

    /// `algorithm/preset/blur` with the scored radius when there is one (`.../r0.73`), and a
    /// temporal row's camera (`still 16`, `path`).
    pub fn label(&self) -> String {
        let label = match self.radius {
            Some(radius) => format!("{} r{radius:.2}", self.row.config.label()),
            None => self.row.config.label(),
        };
        let label = match self.history {
            Some(h) if h.camera == CameraMotion::Still => format!("{label} still {}", h.frames),
            Some(h) => format!("{label} {}", h.camera.name()),
            None => label,
        };
        match self.taa {
            Some(_) => format!("{label} taa"),
            None => label,
        }
    }

    /// The configuration's label with a temporal row's camera, without the radius.
    pub fn configuration_label(&self) -> String {
        match self.history {
            Some(h) if h.camera == CameraMotion::Still => {
                format!("{} still {}", self.row.config.label(), h.frames)
            }
            Some(h) => format!("{} {}", self.row.config.label(), h.camera.name()),
            None => self.row.config.label(),
        }
    }
}

/// The screen-space limit of a scene at one radius, scored against the full reference: what one
/// depth layer with a constant thickness cannot know.
#[derive(Clone, Debug)]
pub struct ScreenLimitRow {
    /// Scene name.
    pub scene: String,
    /// Ray length (the AO radius).
    pub radius: f32,
    /// Thickness behind visible surfaces.
    pub thickness: f32,
    /// The limit's errors against the reference.
    pub surface: SurfaceMetrics,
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

/// The points of a scaling series at the seed's resolutions, 360x800 (288 000 pixels) and
/// larger: the range issue #12's exponent goal is stated over, without the smaller sizes where
/// a pass's fixed cost flattens the curve.
pub(super) fn seed_range(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let smallest = super::SEED_RESOLUTIONS
        .iter()
        .map(|r| f64::from(r.x) * f64::from(r.y))
        .fold(f64::INFINITY, f64::min);
    points.iter().copied().filter(|p| p.0 >= smallest).collect()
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

/// A value with `digits` decimals for `report.md`, empty when absent or not finite.
pub(super) fn fmt(value: Option<f64>, digits: usize) -> String {
    match value {
        Some(v) if v.is_finite() => format!("{v:.digits$}"),
        _ => String::new(),
    }
}

/// The scenes of `rows`, in the order they first appear.
pub(super) fn scenes(rows: &[ReportRow]) -> Vec<String> {
    let mut scenes: Vec<String> = Vec::new();
    for r in rows {
        if !scenes.contains(&r.scene) {
            scenes.push(r.scene.clone());
        }
    }
    scenes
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

    /// Bug guarded: the seed-range exponent fitting 320x180 or 640x360 too (this series is
    /// flat below 360x800 and linear from it), or dropping 360x800 itself (then two points).
    #[test]
    fn seed_range_exponent_starts_at_360x800() {
        let points = [
            (320.0 * 180.0, 5.0),
            (640.0 * 360.0, 5.0),
            (360.0 * 800.0, 1e-5 * 288_000.0),
            (800.0 * 600.0, 1e-5 * 480_000.0),
            (1920.0 * 1080.0, 1e-5 * 2_073_600.0),
        ];
        let seed = seed_range(&points);
        assert_eq!(seed.len(), 3);
        assert!((fit_exponent(&seed).unwrap() - 1.0).abs() < 1e-9);
        assert!(fit_exponent(&points).unwrap() < 0.9);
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
}
