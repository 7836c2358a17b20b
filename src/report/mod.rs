//! The resolution sweep and the speed-against-error report (feature `report`).
//!
//! [`SweepPlugin`] drives a camera of its own through a [`SweepPlan`]: for every configuration
//! (each algorithm at each preset, blur on and off, Bevy's SSAO at its quality levels, and the
//! [`AoFloorPass`](crate::AoFloorPass)) and every resolution it renders until
//! [`AoTimings`](crate::AoTimings) holds enough samples past warm-up, and it keeps the AO image
//! at the plan's error resolution. [`evaluate`] compares those images with the ray-traced
//! reference, and [`write_report`] writes `results.csv`, `results.json`, `report.md` and the
//! charts. The `report` example runs it headless; the showcase runs it from its menu.

mod charts;
mod output;
mod sweep;

pub use output::{DeviceInfo, ReportRow, fit_exponent, pareto_front, write_report};
pub use sweep::{
    Sweep, SweepPlugin, SweepProgress, SweepResults, SweepRow, decode_ao_readback, target_image,
};

use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;

use crate::diagnostics::AoPass;
use crate::ground_truth::{ReferenceScene, ReferenceSettings, render_reference};
use crate::metrics::{AoImage, compare};
use crate::{AmbientOcclusion, AoBlur, AoPreset, HbaoSettings, SsaoPlusSettings, SsaoSettings};

/// Bevy's SSAO effect radius in metres, fixed in its shader (`0.5 * 1.457`); its rows are
/// compared with a reference of this radius.
pub const BEVY_SSAO_RADIUS: f32 = 0.5 * 1.457;

/// The occlusion radius of every configuration of ours in a report (the seed's SSAO radius), so
/// that all of them, and the floor's "no AO", are compared with one reference.
pub const REPORT_RADIUS: f32 = 0.5;

/// The seed's resolutions (width x height), smallest first.
pub const SEED_RESOLUTIONS: [UVec2; 6] = [
    UVec2::new(360, 800),
    UVec2::new(800, 600),
    UVec2::new(1440, 810),
    UVec2::new(1920, 1080),
    UVec2::new(2560, 1440),
    UVec2::new(3840, 2160),
];

/// The small resolution of quick runs and of the error comparison.
pub const QUICK_RESOLUTION: UVec2 = UVec2::new(320, 180);

/// One row of the sweep: what the camera runs.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepConfig {
    /// One of this crate's algorithms.
    Ao {
        /// The settings (already at a preset, with a blur).
        settings: AmbientOcclusion,
        /// The preset the settings were made from.
        preset: AoPreset,
    },
    /// Bevy's built-in SSAO at a quality level.
    BevySsao(ScreenSpaceAmbientOcclusionQualityLevel),
    /// The floor pass: read depth, write AO.
    Floor,
}

impl SweepConfig {
    /// Algorithm column: `ssao`, `ssao_plus`, `hbao`, `bevy_ssao` or `floor`.
    pub fn algorithm(&self) -> &'static str {
        match self {
            SweepConfig::Ao { settings, .. } => settings.algorithm.name(),
            SweepConfig::BevySsao(_) => "bevy_ssao",
            SweepConfig::Floor => "floor",
        }
    }

    /// Preset column: `low`, `medium`, `high` (Bevy: also `ultra`), `-` for the floor.
    pub fn preset(&self) -> String {
        match self {
            SweepConfig::Ao { preset, .. } => format!("{preset:?}").to_lowercase(),
            SweepConfig::BevySsao(quality) => match quality {
                ScreenSpaceAmbientOcclusionQualityLevel::Custom {
                    slice_count,
                    samples_per_slice_side,
                } => format!("{slice_count}x{samples_per_slice_side}"),
                other => format!("{other:?}").to_lowercase(),
            },
            SweepConfig::Floor => "-".into(),
        }
    }

    /// Blur column: the blur's name; Bevy's SSAO always runs its own spatial denoiser.
    pub fn blur(&self) -> &'static str {
        match self {
            SweepConfig::Ao { settings, .. } => settings.blur.name(),
            SweepConfig::BevySsao(_) => "denoise",
            SweepConfig::Floor => "none",
        }
    }

    /// A one-line label: `algorithm/preset/blur`.
    pub fn label(&self) -> String {
        format!("{}/{}/{}", self.algorithm(), self.preset(), self.blur())
    }

    /// The AO passes (the work a game pays for) this configuration records.
    pub fn passes(&self) -> Vec<AoPass> {
        match self {
            SweepConfig::Ao { settings, .. } => {
                crate::diagnostics::camera_passes(settings, false, false, false)
            }
            SweepConfig::BevySsao(_) => vec![AoPass::BevySsao],
            SweepConfig::Floor => vec![AoPass::Floor],
        }
    }

    /// The occlusion radius the configuration's AO corresponds to (the reference's ray length).
    pub fn radius(&self) -> f32 {
        match self {
            SweepConfig::Ao { settings, .. } => match settings.sanitized().0.algorithm {
                crate::AoAlgorithm::Ssao(s) => s.radius,
                crate::AoAlgorithm::SsaoPlus(s) => s.radius,
                crate::AoAlgorithm::Hbao(s) => s.radius,
            },
            SweepConfig::BevySsao(_) => BEVY_SSAO_RADIUS,
            SweepConfig::Floor => REPORT_RADIUS,
        }
    }

    /// Puts this configuration on a camera, replacing any other AO it had.
    pub fn apply(&self, camera: &mut EntityWorldMut) {
        camera.remove::<(
            AmbientOcclusion,
            crate::AoFloorPass,
            ScreenSpaceAmbientOcclusion,
            bevy::core_pipeline::prepass::NormalPrepass,
        )>();
        match self {
            SweepConfig::Ao { settings, .. } => {
                camera.insert(*settings);
            }
            SweepConfig::BevySsao(quality) => {
                camera.insert(ScreenSpaceAmbientOcclusion {
                    quality_level: *quality,
                    ..default()
                });
            }
            SweepConfig::Floor => {
                camera.insert((
                    AmbientOcclusion::ssao(SsaoSettings::default()),
                    crate::AoFloorPass,
                ));
            }
        }
    }

    /// Every configuration of a report: each algorithm at each of `presets` and
    /// [`REPORT_RADIUS`] with blur off and with its default blur, Bevy's SSAO at each of `bevy_levels`, and the floor.
    pub fn all(
        presets: &[AoPreset],
        bevy_levels: &[ScreenSpaceAmbientOcclusionQualityLevel],
    ) -> Vec<SweepConfig> {
        let mut configs = Vec::new();
        for make in [
            |p| AmbientOcclusion::ssao(SsaoSettings::default()).with_preset(p),
            |p| AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()).with_preset(p),
            // At the SSAO radius, not the seed's 2 m: one reference radius for all of ours.
            |p| {
                AmbientOcclusion::hbao(HbaoSettings {
                    radius: REPORT_RADIUS,
                    ..default()
                })
                .with_preset(p)
            },
        ] as [fn(AoPreset) -> AmbientOcclusion; 3]
        {
            for &preset in presets {
                let settings = make(preset);
                for blur in [AoBlur::None, settings.blur] {
                    configs.push(SweepConfig::Ao {
                        settings: settings.with_blur(blur),
                        preset,
                    });
                }
            }
        }
        configs.extend(bevy_levels.iter().map(|q| SweepConfig::BevySsao(*q)));
        configs.push(SweepConfig::Floor);
        configs
    }
}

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
    /// Timing samples per step, after warm-up.
    pub samples: usize,
    /// Resolutions above this many pixels are timed only for the high preset (and Bevy's SSAO
    /// and the floor): the scaling lines need them, and a 4K frame takes seconds on a CPU driver.
    pub all_presets_up_to_pixels: u64,
}

impl SweepPlan {
    /// A few minutes on 2 cores with lavapipe: high presets, 320x180 and 640x360.
    pub fn quick(scene: impl Into<String>, camera_pose: Transform) -> Self {
        Self {
            scene: scene.into(),
            camera_pose,
            configs: SweepConfig::all(
                &[AoPreset::High],
                &[
                    ScreenSpaceAmbientOcclusionQualityLevel::Low,
                    ScreenSpaceAmbientOcclusionQualityLevel::High,
                ],
            ),
            resolutions: vec![UVec2::new(640, 360)],
            error_resolution: QUICK_RESOLUTION,
            samples: 5,
            all_presets_up_to_pixels: u64::MAX,
        }
    }

    /// Every preset and Bevy quality level at the seed's six resolutions (low and medium presets
    /// up to 1440x810).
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
            all_presets_up_to_pixels: 1440 * 810,
        }
    }

    /// The same plan with only the error resolution (a scene measured for error, not scaling).
    pub fn error_only(mut self) -> Self {
        self.resolutions.clear();
        self
    }

    /// Every (configuration, resolution) step; the error resolution comes first.
    pub fn steps(&self) -> Vec<(usize, UVec2)> {
        let mut resolutions = vec![self.error_resolution];
        resolutions.extend(
            self.resolutions
                .iter()
                .filter(|r| **r != self.error_resolution),
        );
        let limit = self.all_presets_up_to_pixels;
        resolutions
            .iter()
            .flat_map(|&r| (0..self.configs.len()).map(move |c| (c, r)))
            .filter(|&(c, r)| {
                let pixels = u64::from(r.x) * u64::from(r.y);
                pixels <= limit
                    || !matches!(&self.configs[c], SweepConfig::Ao { preset, .. } if *preset != AoPreset::High)
            })
            .collect()
    }
}

/// Compares every captured AO image of a sweep with the ray-traced reference of its radius
/// (one reference per distinct radius, `rays_per_pixel` cosine-weighted rays per pixel).
pub fn evaluate(
    results: &SweepResults,
    scene: &ReferenceScene,
    rays_per_pixel: u32,
) -> Result<Vec<ReportRow>, String> {
    let mut references: Vec<(f32, AoImage)> = Vec::new();
    let mut rows = Vec::new();
    for row in &results.rows {
        let metrics = match (&row.ao, &results.reference_camera) {
            (Some(ao), Some(camera)) => {
                let radius = row.config.radius();
                if !references.iter().any(|(r, _)| *r == radius) {
                    let settings = ReferenceSettings {
                        radius,
                        rays_per_pixel,
                        seed: 1,
                    };
                    let reference = render_reference(scene, camera, &settings);
                    let image = AoImage::new(reference.width, reference.height, reference.ao)
                        .map_err(|e| e.to_string())?;
                    references.push((radius, image));
                }
                let truth = &references.iter().find(|(r, _)| *r == radius).unwrap().1;
                let image =
                    AoImage::new(row.width, row.height, ao.clone()).map_err(|e| e.to_string())?;
                Some(compare(&image, truth).map_err(|e| e.to_string())?)
            }
            _ => None,
        };
        rows.push(ReportRow {
            scene: results.scene.clone(),
            row: row.clone(),
            metrics,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_plan_times_large_resolutions_at_the_high_preset_only() {
        let plan = SweepPlan::full("s", Transform::IDENTITY);
        let steps = plan.steps();
        assert_eq!(steps[0].1, plan.error_resolution);
        let at_4k: Vec<&SweepConfig> = steps
            .iter()
            .filter(|(_, r)| *r == UVec2::new(3840, 2160))
            .map(|(c, _)| &plan.configs[*c])
            .collect();
        // 3 algorithms x 2 blurs at High, 4 Bevy levels, the floor.
        assert_eq!(at_4k.len(), 6 + 4 + 1);
        let at_810 = steps
            .iter()
            .filter(|(_, r)| *r == UVec2::new(1440, 810))
            .count();
        assert_eq!(at_810, plan.configs.len());
        assert_eq!(plan.configs.len(), 3 * 3 * 2 + 4 + 1);
    }

    #[test]
    fn labels_name_algorithm_preset_and_blur() {
        let configs = SweepConfig::all(
            &[AoPreset::Low],
            &[ScreenSpaceAmbientOcclusionQualityLevel::Ultra],
        );
        let labels: Vec<String> = configs.iter().map(SweepConfig::label).collect();
        assert_eq!(
            labels,
            [
                "ssao/low/none",
                "ssao/low/box",
                "ssao_plus/low/none",
                "ssao_plus/low/box",
                "hbao/low/none",
                "hbao/low/bilateral",
                "bevy_ssao/ultra/denoise",
                "floor/-/none"
            ]
        );
        assert!(configs.iter().all(|c| c.radius() == REPORT_RADIUS
            || *c == SweepConfig::BevySsao(ScreenSpaceAmbientOcclusionQualityLevel::Ultra)));
    }
}
