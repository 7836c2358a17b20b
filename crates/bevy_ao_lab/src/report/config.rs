//! What one row of the sweep runs ([`SweepConfig`]): its labels, its passes, its radius, how
//! it goes on a camera, and every configuration of a report.

use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;

use bevy::render::render_resource::TextureFormat;
use bevy_ao::diagnostics::{AoConfiguration, AoPass};
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoPreset, AoQuality, AoResolution, AoTemporal,
    AoThickness, HbaoEstimator, HbaoSettings, SsaoPlusSettings, SsaoSettings,
};

use super::{
    BEVY_SSAO_RADIUS, BUDGET_MULTIPLES, CHEAPEST_HBAO_STEPS, MORE_HBAO_STEPS, REPORT_RADIUS,
    SCREEN_LIMIT_THICKNESS,
};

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
    /// The row of one of ours: the default's own row for `AmbientOcclusion::default()`, else
    /// the settings tagged with the preset whose counts they have (the low preset where none).
    pub fn of_settings(settings: AmbientOcclusion) -> Self {
        if settings == AmbientOcclusion::default() {
            return SweepConfig::Default;
        }
        let preset = AoPreset::ALL
            .into_iter()
            .find(|p| settings.algorithm.with_preset(*p) == settings.algorithm)
            .unwrap_or(AoPreset::Low);
        SweepConfig::Ao { settings, preset }
    }

    /// Adds the floor with Bevy's motion-vector prepass, whose time a history's rows add, once,
    /// where some configuration keeps a history.
    pub fn add_motion_vector_floor(configs: &mut Vec<SweepConfig>) {
        let history = configs.iter().any(|c| c.temporal_settings().is_some());
        if history && !configs.contains(&SweepConfig::FloorMotionVectors) {
            configs.push(SweepConfig::FloorMotionVectors);
        }
    }

    /// This crate's settings of the row, `None` for Bevy's SSAO and the floor.
    pub fn ours(&self) -> Option<AmbientOcclusion> {
        match self {
            SweepConfig::Default => Some(AmbientOcclusion::default()),
            SweepConfig::Ao { settings, .. } => Some(*settings),
            _ => None,
        }
    }

    /// The plugin's name of the row's configuration ([`AoConfiguration`]; Bevy's SSAO and the
    /// floor too), `None` for a budget, whose configuration is its rung's.
    pub fn configuration(&self) -> Option<AoConfiguration> {
        match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => {
                self.ours().as_ref().map(AoConfiguration::of)
            }
            SweepConfig::BevySsao(quality) => {
                Some(AoConfiguration::bevy_ssao(&ScreenSpaceAmbientOcclusion {
                    quality_level: *quality,
                    ..default()
                }))
            }
            SweepConfig::Floor => Some(AoConfiguration::floor()),
            SweepConfig::FloorMotionVectors => Some(AoConfiguration {
                algorithm: "floor-motion_vectors",
                series: "floor-motion_vectors".into(),
                ..AoConfiguration::floor()
            }),
            SweepConfig::Budget { .. } => None,
        }
    }

    /// Variant column: the HBAO estimator (`gl_ssao`, `horizon`, `cosine`) with its option
    /// (`-pyramid`, `-constant` and `-back_faces` thickness); for SSAO and SSAO+ `pyramid` or
    /// empty ([`AoConfiguration::variant`]).
    pub fn variant(&self) -> &'static str {
        self.configuration().map_or("", |c| c.variant)
    }

    /// Algorithm column: `ssao`, `ssao_plus`, `hbao`, `bevy_ssao`, `floor` (and the floor with
    /// motion vectors) or `budget`.
    pub fn algorithm(&self) -> &'static str {
        self.configuration().map_or("budget", |c| c.algorithm)
    }

    /// Preset column: `low`, `medium`, `high` (Bevy: also `ultra`), `-` for the floor; a
    /// configuration whose counts are no preset's shows them (`2x4`); the default settings'
    /// row `default`; a budget its multiple of Bevy's SSAO High (`0.25x`).
    pub fn preset(&self) -> String {
        match (self, self.configuration()) {
            (SweepConfig::Default, _) => "default".into(),
            (SweepConfig::Budget { times_bevy_high }, _) => format!("{times_bevy_high}x"),
            (_, configuration) => configuration.map(|c| c.preset).unwrap_or_default(),
        }
    }

    /// Blur column: the blur's name; Bevy's SSAO always runs its own spatial denoiser; `-` for
    /// a budget (its rung's).
    pub fn blur(&self) -> &'static str {
        self.configuration().map_or("-", |c| c.blur)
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
        self.configuration().map_or("budget".into(), |c| c.series)
    }

    /// The configuration as it runs on a camera with TAA, whose time it has there: ours with
    /// [`AoTemporal::WithTaa`] resolved to its history (the default as the same plain settings,
    /// tagged with the low preset and labelled by its counts), every other unchanged.
    pub fn under_taa(&self) -> SweepConfig {
        match self {
            SweepConfig::Default => SweepConfig::Ao {
                settings: AmbientOcclusion::default().on_camera(true),
                preset: AoPreset::Low,
            },
            SweepConfig::Ao { settings, preset } => SweepConfig::Ao {
                settings: settings.on_camera(true),
                preset: *preset,
            },
            other => other.clone(),
        }
    }

    /// The settings of one of ours that keeps a history, `None` for every other row.
    pub fn temporal_settings(&self) -> Option<AmbientOcclusion> {
        // The sweep's camera has no TAA: `WithTaa` keeps no history there.
        self.ours().filter(|s| s.reads_motion_vectors())
    }

    /// Bytes of this crate's AO textures per viewport pixel for a full-target camera of `size`
    /// with AO textures in `format`; `None` for Bevy's SSAO (not this crate's textures) and
    /// for a budget (its rung's, known once it ran).
    pub fn bytes_per_pixel(&self, size: UVec2, format: TextureFormat) -> Option<f64> {
        match self {
            SweepConfig::Default | SweepConfig::Ao { .. } => {
                Some(ao_bytes_per_pixel(&self.ours()?, size, format))
            }
            // One target-sized texture, nothing else (the motion vectors are Bevy's).
            SweepConfig::Floor | SweepConfig::FloorMotionVectors => {
                Some(f64::from(format.block_copy_size(None)?))
            }
            SweepConfig::BevySsao(_) | SweepConfig::Budget { .. } => None,
        }
    }

    /// A one-line label, `series/preset/blur`: the plugin's [`AoConfiguration`] name, under
    /// which its timings are filed too, but for the default settings' row (`.../default/...`)
    /// and a budget's (`budget/0.5x/-`).
    pub fn label(&self) -> String {
        match (self, self.configuration()) {
            (SweepConfig::Default | SweepConfig::Budget { .. }, _) | (_, None) => {
                format!("{}/{}/{}", self.series_name(), self.preset(), self.blur())
            }
            (_, Some(configuration)) => configuration.to_string(),
        }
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
    /// resolution with each thickness at each of `presets` and, where `presets` has the medium
    /// one, blurred at 4 directions of [`MORE_HBAO_STEPS`] steps, and, where `presets` has the
    /// low one, at one slice of [`CHEAPEST_HBAO_STEPS`] steps, and at one slice of
    /// [`AoQuality::TEMPORAL_STEPS`] and of [`MORE_HBAO_STEPS`] steps with one layer and with
    /// back faces, each with and without a history; then Bevy's SSAO at each of `bevy_levels`,
    /// the floor, and, where `bevy_levels` has High, a budget at each of [`BUDGET_MULTIPLES`] of
    /// its time.
    pub fn all(
        presets: &[AoPreset],
        bevy_levels: &[ScreenSpaceAmbientOcclusionQualityLevel],
    ) -> Vec<SweepConfig> {
        let mut configs = Vec::new();
        let last = presets.last().copied();
        let hbao = |base: HbaoSettings| {
            // At the SSAO radius, not the seed's 2 m: one reference radius for all of ours; at
            // full resolution, as SSAO and SSAO+ run (the half-resolution rows say so).
            move |p| {
                AmbientOcclusion::hbao(HbaoSettings {
                    radius: REPORT_RADIUS,
                    ..base
                })
                .with_preset(p)
                .with_resolution(AoResolution::Full)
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
        // The cosine estimator again at half resolution: the fast path, with the horizon, the
        // constant thickness and back faces (where the second layer is worth its cost on the
        // cheap side, held against both one-layer thicknesses as at full resolution).
        let half_with_every_thickness = |settings: AmbientOcclusion| {
            let settings = settings.with_resolution(AoResolution::Half);
            [
                settings,
                settings.with_thickness(AoThickness::Constant(SCREEN_LIMIT_THICKNESS)),
                settings.with_thickness(AoThickness::back_faces()),
            ]
        };
        for preset in presets {
            for settings in half_with_every_thickness(hbao(HbaoSettings::default())(*preset)) {
                for blur in [AoBlur::None, settings.blur] {
                    configs.push(SweepConfig::Ao {
                        settings: settings.with_blur(blur),
                        preset: *preset,
                    });
                }
            }
        }
        // The medium preset's 4 directions with the high preset's steps at half resolution,
        // with each thickness, each with and without blur (tagged with the medium preset,
        // labelled by its counts).
        if presets.contains(&AoPreset::Medium) {
            let more_steps = AmbientOcclusion::hbao(HbaoSettings {
                radius: REPORT_RADIUS,
                directions: 4,
                steps: MORE_HBAO_STEPS,
                ..HbaoSettings::default()
            });
            for settings in half_with_every_thickness(more_steps) {
                for blur in [AoBlur::None, settings.blur] {
                    configs.push(SweepConfig::Ao {
                        settings: settings.with_blur(blur),
                        preset: AoPreset::Medium,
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
            // The pass a history is built for (`AoQuality::Temporal`, at the report's radius) and
            // that slice with MORE_HBAO_STEPS steps (a history adds slices, not steps), with one
            // layer and with back faces, each alone and with a history.
            let one_slice = AoQuality::Temporal
                .settings()
                .with_temporal(AoTemporal::Off);
            for steps in [AoQuality::TEMPORAL_STEPS, MORE_HBAO_STEPS] {
                let AoAlgorithm::Hbao(hbao) = one_slice.algorithm else {
                    unreachable!("AoQuality::Temporal is HBAO");
                };
                let one_slice = AmbientOcclusion {
                    algorithm: AoAlgorithm::Hbao(HbaoSettings { steps, ..hbao }),
                    ..one_slice
                };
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
            // The one slice of TEMPORAL_STEPS unblurred, alone and with its history: what the
            // blur after the history adds to `AoQuality::Temporal`.
            let unblurred = one_slice.with_blur(AoBlur::None);
            for temporal in [AoTemporal::Off, AoTemporal::accumulate()] {
                configs.push(SweepConfig::Ao {
                    settings: unblurred.with_temporal(temporal),
                    preset: AoPreset::Low,
                });
            }
        }
        // What a game gets without choosing, where the presets have what it is made from.
        if presets.contains(&AoPreset::Low) {
            configs.push(SweepConfig::Default);
        }
        // Each quality level as it runs on a TAA camera (with the history `WithTaa` keeps there),
        // where the presets have it: the still TAA camera's rows take their times from these.
        if presets.contains(&AoPreset::Medium) {
            for level in AoQuality::ALL {
                let settings = level.settings().on_camera(true);
                if !configs.iter().any(|c| c.ours() == Some(settings)) {
                    configs.push(SweepConfig::of_settings(settings));
                }
            }
        }
        configs.extend(bevy_levels.iter().map(|q| SweepConfig::BevySsao(*q)));
        configs.push(SweepConfig::Floor);
        SweepConfig::add_motion_vector_floor(&mut configs);
        if bevy_levels.contains(&ScreenSpaceAmbientOcclusionQualityLevel::High) {
            configs.extend(
                BUDGET_MULTIPLES.map(|times_bevy_high| SweepConfig::Budget { times_bevy_high }),
            );
        }
        configs
    }
}

/// Bytes of this crate's AO textures per viewport pixel for `settings` on a full-target camera
/// of `size`, with AO textures in `format`.
pub(super) fn ao_bytes_per_pixel(
    settings: &AmbientOcclusion,
    size: UVec2,
    format: TextureFormat,
) -> f64 {
    bevy_ao::inspect::ao_texture_bytes(settings, size, format) as f64
        / (f64::from(size.x) * f64::from(size.y))
}

#[cfg(test)]
mod tests {
    use super::*;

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
                "hbao-cosine-constant-half/low/none",
                "hbao-cosine-constant-half/low/bilateral",
                "hbao-cosine-back_faces-half/low/none",
                "hbao-cosine-back_faces-half/low/bilateral",
                "hbao-cosine-half/2x4/none",
                "hbao-cosine-half/2x4/bilateral",
                "hbao-cosine-half-temporal/2x4/none",
                "hbao-cosine-half-temporal/2x4/bilateral",
                "hbao-cosine-half-temporal/low/none",
                "hbao-cosine-half-temporal/low/bilateral",
                "hbao-cosine-half/2x8/bilateral",
                "hbao-cosine-half-temporal/2x8/bilateral",
                "hbao-cosine-back_faces-half/2x8/bilateral",
                "hbao-cosine-back_faces-half-temporal/2x8/bilateral",
                "hbao-cosine-half/2x12/bilateral",
                "hbao-cosine-half-temporal/2x12/bilateral",
                "hbao-cosine-back_faces-half/2x12/bilateral",
                "hbao-cosine-back_faces-half-temporal/2x12/bilateral",
                "hbao-cosine-half/2x8/none",
                "hbao-cosine-half-temporal/2x8/none",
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
