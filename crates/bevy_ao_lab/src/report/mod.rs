//! The resolution sweep and the speed-against-error report (feature `report`).
//!
//! [`SweepPlugin`] drives a camera of its own through a [`SweepPlan`]: for every configuration
//! (each algorithm at each preset, blur on and off, Bevy's SSAO at its quality levels, and the
//! [`AoFloorPass`](bevy_ao::inspect::AoFloorPass)) and every resolution it renders until
//! [`AoTimings`](bevy_ao::AoTimings) holds enough samples past warm-up, and it keeps the AO image
//! at the plan's error resolution. [`evaluate`] compares those images with the ray-traced
//! reference, and [`write_report`] writes `results.csv`, `results.json`, `report.md` and the
//! charts. The `report` example runs it headless; the showcase runs it from its menu.

mod charts;
mod output;
mod rows;
mod sweep;
mod table;

pub use output::write_report;
pub use rows::{
    CameraMotion, DeviceInfo, HistoryScore, ReportRow, ScreenLimitRow, fit_exponent, pareto_front,
};
pub use sweep::{
    BudgetOutcome, Sweep, SweepPlugin, SweepProgress, SweepResults, SweepRow, decode_ao_readback,
    merge_rounds, target_image, unpadded_rows,
};

use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;

use std::path::PathBuf;

use crate::ground_truth::{
    ReferenceCamera, ReferenceScene, ReferenceSettings, ScreenLimitSettings, render_reference,
    screen_space_limit,
};
use crate::metrics::{AoImage, compare, compare_surface, write_masked_error_map};
use bevy::render::render_resource::TextureFormat;
use bevy_ao::diagnostics::AoPass;
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoPreset, AoQuality, AoResolution, AoTemporal,
    AoThickness, HbaoEstimator, HbaoSettings, SsaoPlusSettings, SsaoSettings,
};

/// Bevy's SSAO effect radius in metres, fixed in its shader (`0.5 * 1.457`): XeGTAO's
/// ground-truth radius 0.5 m times its `RADIUS_MULTIPLIER`, so its effective reach. Bevy's rows
/// are scored at this radius and at [`REPORT_RADIUS`], the radius that multiplier was tuned
/// against.
pub const BEVY_SSAO_RADIUS: f32 = 0.5 * 1.457;

/// The screen-space limit's constant thickness behind every visible surface, in metres.
pub const SCREEN_LIMIT_THICKNESS: f32 = 0.25;

/// Relative depth difference above which the reference and the rasteriser are taken to see
/// different surfaces (silhouette pixels, masked out of every surface metric).
pub const MISMATCH_TOLERANCE: f32 = 0.02;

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

/// The resolution at which the report compares every configuration's time (1080p).
pub const COMPARISON_RESOLUTION: UVec2 = UVec2::new(1920, 1080);

/// The small resolution of quick runs and of the error comparison.
pub const QUICK_RESOLUTION: UVec2 = UVec2::new(320, 180);

/// One row of the sweep: what the camera runs.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepConfig {
    /// `AmbientOcclusion::default()` itself, what a game gets (preset column `default`).
    Default,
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
    /// The floor pass on a camera that also renders Bevy's motion-vector prepass: its frame
    /// time less the floor's is what the prepass costs a camera with a history (Bevy gives the
    /// prepass no span of its own).
    FloorMotionVectors,
    /// An [`AoBudget`](bevy_ao::AoBudget) of this multiple of Bevy's SSAO High's median time at
    /// the same resolution, measured earlier in the same run: timed once the budget settles,
    /// on the rung it settled on, and scored with that rung's own row ([`BUDGET_MULTIPLES`]).
    Budget {
        /// The budget as a multiple of Bevy's SSAO High's time.
        times_bevy_high: f32,
    },
}

impl SweepConfig {
    /// This crate's settings of the row, `None` for Bevy's SSAO and the floor.
    pub fn ours(&self) -> Option<AmbientOcclusion> {
        match self {
            SweepConfig::Default => Some(AmbientOcclusion::default()),
            SweepConfig::Ao { settings, .. } => Some(*settings),
            _ => None,
        }
    }

    /// Variant column: the HBAO estimator (`gl_ssao`, `horizon`, `cosine`) with its option
    /// (`-pyramid`, `-constant` and `-back_faces` thickness); for SSAO and SSAO+ `pyramid` or
    /// empty.
    pub fn variant(&self) -> &'static str {
        match self.ours() {
            Some(settings) if settings.reads_thickness() => match settings.thickness {
                AoThickness::BackFaces { .. } => "cosine-back_faces",
                _ => "cosine-constant",
            },
            Some(settings) => match settings.algorithm {
                AoAlgorithm::Hbao(h) if settings.depth_pyramid => match h.estimator {
                    HbaoEstimator::GlSsao => "gl_ssao-pyramid",
                    HbaoEstimator::Horizon => "horizon-pyramid",
                    HbaoEstimator::Cosine => "cosine-pyramid",
                },
                AoAlgorithm::Hbao(h) => h.estimator.name(),
                _ if settings.depth_pyramid => "pyramid",
                _ => "",
            },
            _ => "",
        }
    }

    /// Algorithm column: `ssao`, `ssao_plus`, `hbao`, `bevy_ssao` or `floor`.
    pub fn algorithm(&self) -> &'static str {
        match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => {
                self.ours().map_or("", |s| s.algorithm.name())
            }
            SweepConfig::BevySsao(_) => "bevy_ssao",
            SweepConfig::Floor => "floor",
            SweepConfig::FloorMotionVectors => "floor-motion_vectors",
            SweepConfig::Budget { .. } => "budget",
        }
    }

    /// Preset column: `low`, `medium`, `high` (Bevy: also `ultra`), `-` for the floor; an HBAO
    /// configuration whose counts are not its preset's shows them as `{directions}x{steps}`; a
    /// budget its multiple of Bevy's SSAO High (`0.25x`).
    pub fn preset(&self) -> String {
        match self {
            SweepConfig::Default => "default".into(),
            SweepConfig::Ao { settings, preset } => match settings.algorithm {
                AoAlgorithm::Hbao(h)
                    if (h.directions, h.steps)
                        != HbaoSettings::counts_for(h.estimator, *preset) =>
                {
                    format!("{}x{}", h.directions, h.steps)
                }
                _ => format!("{preset:?}").to_lowercase(),
            },
            SweepConfig::BevySsao(quality) => match quality {
                ScreenSpaceAmbientOcclusionQualityLevel::Custom {
                    slice_count,
                    samples_per_slice_side,
                } => format!("{slice_count}x{samples_per_slice_side}"),
                other => format!("{other:?}").to_lowercase(),
            },
            SweepConfig::Floor | SweepConfig::FloorMotionVectors => "-".into(),
            SweepConfig::Budget { times_bevy_high } => format!("{times_bevy_high}x"),
        }
    }

    /// Blur column: the blur's name; Bevy's SSAO always runs its own spatial denoiser; `-` for
    /// a budget (its rung's).
    pub fn blur(&self) -> &'static str {
        match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => {
                self.ours().map_or("", |s| s.blur.name())
            }
            SweepConfig::BevySsao(_) => "denoise",
            SweepConfig::Floor | SweepConfig::FloorMotionVectors => "none",
            SweepConfig::Budget { .. } => "-",
        }
    }

    /// Resolution column: `full`, or `half` for ours at [`AoResolution::Half`]; `-` for a
    /// budget (its rung's).
    pub fn resolution(&self) -> &'static str {
        match self {
            SweepConfig::Budget { .. } => "-",
            _ => self
                .ours()
                .map_or(AoResolution::Full, |s| s.resolution)
                .name(),
        }
    }

    /// The algorithm with its variant, if any, `-half` at half resolution and `-temporal` with
    /// a history (`ssao`, `hbao-cosine`, `hbao-cosine-half`, `hbao-cosine-half-temporal`).
    pub fn series_name(&self) -> String {
        let name = match self.variant() {
            "" => self.algorithm().to_string(),
            variant => format!("{}-{variant}", self.algorithm()),
        };
        let name = match self.resolution() {
            "half" => format!("{name}-half"),
            _ => name,
        };
        match self.ours() {
            Some(settings) if settings.temporal != AoTemporal::Off => format!("{name}-temporal"),
            _ => name,
        }
    }

    /// The settings of one of ours that keeps a history, `None` for every other row.
    pub fn temporal_settings(&self) -> Option<AmbientOcclusion> {
        self.ours().filter(|s| s.temporal != AoTemporal::Off)
    }

    /// Bytes of this crate's AO textures per viewport pixel for a full-target camera of `size`
    /// with AO textures in `format`; `None` for Bevy's SSAO (not this crate's textures) and
    /// for a budget (its rung's, known once it ran).
    pub fn bytes_per_pixel(&self, size: UVec2, format: TextureFormat) -> Option<f64> {
        let bytes = match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => {
                bevy_ao::inspect::ao_texture_bytes(&self.ours()?, size, format)
            }
            // One target-sized texture, nothing else (the motion vectors are Bevy's).
            SweepConfig::Floor | SweepConfig::FloorMotionVectors => {
                u64::from(format.block_copy_size(None)?) * u64::from(size.x) * u64::from(size.y)
            }
            SweepConfig::BevySsao(_) | SweepConfig::Budget { .. } => return None,
        };
        Some(bytes as f64 / (f64::from(size.x) * f64::from(size.y)))
    }

    /// A one-line label: `algorithm/preset/blur`, the algorithm with its variant
    /// (`hbao-cosine`).
    pub fn label(&self) -> String {
        format!("{}/{}/{}", self.series_name(), self.preset(), self.blur())
    }

    /// The AO passes (the work a game pays for) this configuration records; none for a budget,
    /// whose passes are its rung's.
    pub fn passes(&self) -> Vec<AoPass> {
        match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => self
                .ours()
                .map(|s| bevy_ao::diagnostics::camera_passes(&s, false, false, false))
                .unwrap_or_default(),
            SweepConfig::BevySsao(_) => vec![AoPass::BevySsao],
            SweepConfig::Floor | SweepConfig::FloorMotionVectors => vec![AoPass::Floor],
            SweepConfig::Budget { .. } => Vec::new(),
        }
    }

    /// The occlusion radius the configuration's AO corresponds to (the reference's ray length).
    pub fn radius(&self) -> f32 {
        match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => {
                match self.ours().unwrap_or_default().sanitized().0.algorithm {
                    AoAlgorithm::Ssao(s) => s.radius,
                    AoAlgorithm::SsaoPlus(s) => s.radius,
                    AoAlgorithm::Hbao(s) => s.radius,
                }
            }
            SweepConfig::BevySsao(_) => BEVY_SSAO_RADIUS,
            // Every rung of the ladder is at the report's radius (a test holds it).
            SweepConfig::Floor | SweepConfig::FloorMotionVectors | SweepConfig::Budget { .. } => {
                REPORT_RADIUS
            }
        }
    }

    /// Every reference radius the configuration is scored at, its own first: Bevy's SSAO at
    /// its reach and at XeGTAO's ground-truth radius, "no AO" at both radii the report uses.
    pub fn scored_radii(&self) -> Vec<f32> {
        match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => vec![self.radius()],
            SweepConfig::BevySsao(_) => vec![BEVY_SSAO_RADIUS, REPORT_RADIUS],
            SweepConfig::Floor => vec![REPORT_RADIUS, BEVY_SSAO_RADIUS],
            // The same image as the floor's: timed, not scored again. A budget's image is its
            // rung's row's.
            SweepConfig::FloorMotionVectors | SweepConfig::Budget { .. } => Vec::new(),
        }
    }

    /// Puts this configuration on a camera, replacing any other AO it had. A budget starts
    /// from the default settings (a rung); its [`AoBudget`](bevy_ao::AoBudget) is the sweep's to
    /// insert, which knows Bevy's time.
    pub fn apply(&self, camera: &mut EntityWorldMut) {
        camera.remove::<(
            bevy_ao::AoBudget,
            AmbientOcclusion,
            bevy_ao::inspect::AoFloorPass,
            ScreenSpaceAmbientOcclusion,
            bevy::core_pipeline::prepass::NormalPrepass,
        )>();
        match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => {
                camera.insert(self.ours().unwrap_or_default());
            }
            SweepConfig::Budget { .. } => {
                camera.insert(AmbientOcclusion::default());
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
                    bevy_ao::inspect::AoFloorPass,
                ));
            }
            // Settings with a history make the plugin add the motion-vector prepass; the floor
            // pass runs alone all the same.
            SweepConfig::FloorMotionVectors => {
                camera.insert((
                    AmbientOcclusion::ssao(SsaoSettings::default())
                        .with_temporal(AoTemporal::accumulate()),
                    bevy_ao::inspect::AoFloorPass,
                ));
            }
        }
    }

    /// Every configuration of a report at [`REPORT_RADIUS`], each with blur off and with its
    /// default blur: SSAO, SSAO+ and HBAO's cosine estimator at each of `presets`, HBAO's
    /// gl_ssao (the seed's bias and intensity) and horizon estimators at the last of `presets`,
    /// the cosine estimator with the depth pyramid at the last of `presets`, SSAO and SSAO+ with
    /// the pyramid and their box blur at the last of `presets`, the cosine estimator with a
    /// constant and a back-face thickness at each of `presets`, the cosine estimator at half
    /// resolution, with the horizon and with back faces, at each of `presets` and, where
    /// `presets` has the low one, at one slice of [`CHEAPEST_HBAO_STEPS`] steps; then Bevy's
    /// SSAO at each of `bevy_levels`, the floor, and, where `bevy_levels` has High, a budget at
    /// each of [`BUDGET_MULTIPLES`] of its time.
    pub fn all(
        presets: &[AoPreset],
        bevy_levels: &[ScreenSpaceAmbientOcclusionQualityLevel],
    ) -> Vec<SweepConfig> {
        let mut configs = Vec::new();
        let last = presets.last().copied();
        let hbao = |base: HbaoSettings| {
            // At the SSAO radius, not the seed's 2 m: one reference radius for all of ours.
            move |p| {
                AmbientOcclusion::hbao(HbaoSettings {
                    radius: REPORT_RADIUS,
                    ..base
                })
                .with_preset(p)
            }
        };
        let makers: [(Box<dyn Fn(AoPreset) -> AmbientOcclusion>, Vec<AoPreset>); 5] = [
            (
                Box::new(|p| AmbientOcclusion::ssao(SsaoSettings::default()).with_preset(p)),
                presets.to_vec(),
            ),
            (
                Box::new(|p| {
                    AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()).with_preset(p)
                }),
                presets.to_vec(),
            ),
            (
                Box::new(hbao(HbaoSettings::seed())),
                last.into_iter().collect(),
            ),
            (
                Box::new(hbao(
                    HbaoSettings::default().with_estimator(HbaoEstimator::Horizon),
                )),
                last.into_iter().collect(),
            ),
            (Box::new(hbao(HbaoSettings::default())), presets.to_vec()),
        ];
        for (make, presets) in makers {
            for preset in presets {
                let settings = make(preset);
                for blur in [AoBlur::None, settings.blur] {
                    configs.push(SweepConfig::Ao {
                        settings: settings.with_blur(blur),
                        preset,
                    });
                }
            }
        }
        // The cosine estimator with far taps from the depth pyramid, at the last preset; SSAO
        // and SSAO+ with it at their default blur (what the pyramid changes is the AO pass).
        if let Some(preset) = last {
            let settings = hbao(HbaoSettings::default())(preset).with_depth_pyramid(true);
            for blur in [AoBlur::None, settings.blur] {
                configs.push(SweepConfig::Ao {
                    settings: settings.with_blur(blur),
                    preset,
                });
            }
            for settings in [
                AmbientOcclusion::ssao(SsaoSettings::default()),
                AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
            ] {
                configs.push(SweepConfig::Ao {
                    settings: settings.with_preset(preset).with_depth_pyramid(true),
                    preset,
                });
            }
        }
        // The cosine estimator with a finite thickness, constant (the screen-space limit's) and
        // from back faces, at every preset: the back faces' rows meet the two one-layer
        // thicknesses at equal counts.
        for preset in presets {
            for thickness in [
                AoThickness::Constant(SCREEN_LIMIT_THICKNESS),
                AoThickness::back_faces(),
            ] {
                let settings = hbao(HbaoSettings::default())(*preset).with_thickness(thickness);
                for blur in [AoBlur::None, settings.blur] {
                    configs.push(SweepConfig::Ao {
                        settings: settings.with_blur(blur),
                        preset: *preset,
                    });
                }
            }
        }
        // The cosine estimator again at half resolution: the fast path, with the horizon and
        // with back faces (where the second layer is worth its cost on the cheap side).
        for preset in presets {
            let settings =
                hbao(HbaoSettings::default())(*preset).with_resolution(AoResolution::Half);
            for settings in [settings, settings.with_thickness(AoThickness::back_faces())] {
                for blur in [AoBlur::None, settings.blur] {
                    configs.push(SweepConfig::Ao {
                        settings: settings.with_blur(blur),
                        preset: *preset,
                    });
                }
            }
        }
        // The cheapest HBAO, below the low preset: one slice (2 directions) of
        // CHEAPEST_HBAO_STEPS steps per side at half resolution, for a budget of a few
        // milliseconds (tagged with the low preset, labelled by its counts).
        if presets.contains(&AoPreset::Low) {
            let settings = AmbientOcclusion::hbao(HbaoSettings {
                radius: REPORT_RADIUS,
                directions: 2,
                steps: CHEAPEST_HBAO_STEPS,
                ..HbaoSettings::default()
            })
            .with_resolution(AoResolution::Half);
            for blur in [AoBlur::None, settings.blur] {
                configs.push(SweepConfig::Ao {
                    settings: settings.with_blur(blur),
                    preset: AoPreset::Low,
                });
            }
            // The same two and the half-resolution low preset with a history: cheap passes
            // whose frames add up.
            let low =
                hbao(HbaoSettings::default())(AoPreset::Low).with_resolution(AoResolution::Half);
            for base in [settings, low] {
                for blur in [AoBlur::None, base.blur] {
                    configs.push(SweepConfig::Ao {
                        settings: base.with_blur(blur).with_temporal(AoTemporal::accumulate()),
                        preset: AoPreset::Low,
                    });
                }
            }
            // The pass a history is built for (`AoQuality::Temporal`, at the report's radius), with
            // one layer and with back faces, each alone and with a history.
            let one_slice = AoQuality::Temporal
                .settings()
                .with_temporal(AoTemporal::Off);
            for base in [
                one_slice,
                one_slice.with_thickness(AoThickness::back_faces()),
            ] {
                for temporal in [AoTemporal::Off, AoTemporal::accumulate()] {
                    configs.push(SweepConfig::Ao {
                        settings: base.with_temporal(temporal),
                        preset: AoPreset::Low,
                    });
                }
            }
        }
        // What a game gets without choosing, where the presets have what it is made from.
        if presets.contains(&AoPreset::Low) {
            configs.push(SweepConfig::Default);
        }
        configs.extend(bevy_levels.iter().map(|q| SweepConfig::BevySsao(*q)));
        configs.push(SweepConfig::Floor);
        if configs.iter().any(|c| c.temporal_settings().is_some()) {
            configs.push(SweepConfig::FloorMotionVectors);
        }
        if bevy_levels.contains(&ScreenSpaceAmbientOcclusionQualityLevel::High) {
            configs.extend(
                BUDGET_MULTIPLES.map(|times_bevy_high| SweepConfig::Budget { times_bevy_high }),
            );
        }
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

/// The floor is the ruler of the "times the floor" goals and costs a few milliseconds a frame:
/// its median over 5 samples moved from 10 to 18.5 ms between runs at 1920x1080 on lavapipe,
/// so it takes this many times the samples of the other configurations.
pub const FLOOR_SAMPLE_FACTOR: usize = 8;

/// Steps per side of the report's cheapest HBAO configuration (one slice at half resolution,
/// `hbao-cosine-half/2x4`): as many as the low preset's, on half its slices.
pub const CHEAPEST_HBAO_STEPS: u32 = 4;

/// The report's budgets, as multiples of Bevy's SSAO High's time in the same run (issue #30):
/// each lands, the goal says, within 10 % of its budget and within [`BUDGET_SKILL_TOLERANCE`]
/// of the most skilful configuration of the run whose time fits it.
pub const BUDGET_MULTIPLES: [f32; 3] = [0.25, 0.5, 1.0];

/// How much skill a budget row may give away against the best configuration that fits it.
pub const BUDGET_SKILL_TOLERANCE: f64 = 0.02;

/// How far over its budget a budget row's median time may land, as a share of the budget.
pub const BUDGET_TIME_TOLERANCE: f64 = 0.1;

/// Frames a budget row is timed over once its budget settled (each pass's median over them).
pub const BUDGET_FRAMES: usize = 30;

/// Interleaved rounds of the full plan at [`COMPARISON_RESOLUTION`] ([`SweepPlan::rounds`]).
pub const FULL_PLAN_ROUNDS: usize = 3;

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
            SweepConfig::Default => named(config),
            SweepConfig::Ao { .. } => named(config) || (budgets && rung(config)),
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
        // cosine HBAO and it with back faces at 3 presets, gl_ssao, horizon and depth-pyramid
        // HBAO at High (x 2 blurs), SSAO and SSAO+ with the pyramid at High, the cheapest HBAO
        // and it and half-resolution Low with a history (x 2 blurs), one slice of more steps
        // unblurred (one layer and back faces, each with and without a history), the default,
        // 4 Bevy levels, the two floors.
        // And three budgets.
        assert_eq!(
            plan.configs.len(),
            7 * 3 * 2 + 3 * 2 + 2 + 2 + 4 + 4 + 1 + 4 + 2 + 3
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
        // Back faces at 3 presets, full and half resolution, 2 blurs, and the one-slice pass
        // with and without a history (which brings the motion vectors' floor).
        assert_eq!(labels.len(), 12 + 2 + 2 + 4 + 2, "{labels:?}");
        assert!(labels.contains(&"hbao-cosine-back_faces/high/bilateral".to_string()));
        assert!(labels.contains(&"hbao-cosine-back_faces-half/low/none".to_string()));
        assert!(labels.contains(&"hbao-cosine/high/none".to_string()));
        // Naming a configuration with a history keeps the motion vectors' floor too.
        let temporal = plan.only(&["temporal/2x4".into()]);
        let labels: Vec<String> = temporal.configs.iter().map(SweepConfig::label).collect();
        assert_eq!(labels.len(), 2 + 4 + 2, "{labels:?}");
        assert!(labels.contains(&"floor-motion_vectors/-/none".to_string()));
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
                plan.configs
                    .iter()
                    .any(|c| matches!(c, SweepConfig::Ao { .. }) && c.ours() == Some(settings)),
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
        let plain = AmbientOcclusion::hbao(HbaoSettings::default());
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
                "hbao-gl_ssao/low/none",
                "hbao-gl_ssao/low/bilateral",
                "hbao-horizon/low/none",
                "hbao-horizon/low/bilateral",
                "hbao-cosine/low/none",
                "hbao-cosine/low/bilateral",
                "hbao-cosine-pyramid/low/none",
                "hbao-cosine-pyramid/low/bilateral",
                "ssao-pyramid/low/box",
                "ssao_plus-pyramid/low/box",
                "hbao-cosine-constant/low/none",
                "hbao-cosine-constant/low/bilateral",
                "hbao-cosine-back_faces/low/none",
                "hbao-cosine-back_faces/low/bilateral",
                "hbao-cosine-half/low/none",
                "hbao-cosine-half/low/bilateral",
                "hbao-cosine-back_faces-half/low/none",
                "hbao-cosine-back_faces-half/low/bilateral",
                "hbao-cosine-half/2x4/none",
                "hbao-cosine-half/2x4/bilateral",
                "hbao-cosine-half-temporal/2x4/none",
                "hbao-cosine-half-temporal/2x4/bilateral",
                "hbao-cosine-half-temporal/low/none",
                "hbao-cosine-half-temporal/low/bilateral",
                "hbao-cosine-half/2x8/none",
                "hbao-cosine-half-temporal/2x8/none",
                "hbao-cosine-back_faces-half/2x8/none",
                "hbao-cosine-back_faces-half-temporal/2x8/none",
                "hbao-cosine-half/default/bilateral",
                "bevy_ssao/ultra/denoise",
                "floor/-/none",
                "floor-motion_vectors/-/none"
            ]
        );
        assert!(configs.iter().all(|c| c.radius() == REPORT_RADIUS
            || *c == SweepConfig::BevySsao(ScreenSpaceAmbientOcclusionQualityLevel::Ultra)));
    }
}
