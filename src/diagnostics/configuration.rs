//! The one name of a configuration, shared by [`AoTimings`](super::AoTimings) and the lab's
//! report: `series/preset/blur`, e.g. `hbao-cosine-half/medium/bilateral`.

use std::fmt;

use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};

use crate::{
    AmbientOcclusion, AoAlgorithm, AoPreset, AoResolution, AoTemporal, AoThickness, HbaoEstimator,
};

/// What a camera ran, named once: the algorithm, the series it belongs to (the algorithm with
/// its variant, resolution and history), its sample counts and its blur.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serialize", derive(serde::Serialize))]
pub struct AoConfiguration {
    /// `ssao`, `ssao_plus`, `hbao`, `bevy_ssao` or `floor`.
    pub algorithm: &'static str,
    /// HBAO's estimator with its option (`cosine-pyramid`, `cosine-back_faces`), `pyramid`
    /// or empty for SSAO and SSAO+ and for Bevy's SSAO and the floor.
    pub variant: &'static str,
    /// The algorithm with its variant (HBAO's estimator, the depth pyramid, a thickness),
    /// `-half` at half resolution and `-temporal` with a history: `hbao-cosine-half-temporal`.
    pub series: String,
    /// `low`, `medium` or `high` when the counts are a preset's, else the counts (`2x4` for
    /// HBAO's directions x steps, `24` for a kernel); Bevy's quality level; `-` for the floor.
    pub preset: String,
    /// The blur's name; `denoise` for Bevy's SSAO (its own denoiser), `none` for the floor.
    pub blur: &'static str,
}

impl AoConfiguration {
    /// The name of one of this crate's configurations (of its sanitized settings).
    pub fn of(settings: &AmbientOcclusion) -> Self {
        let settings = settings.sanitized().0;
        let algorithm = settings.algorithm.name();
        let variant = Self::variant(&settings);
        let mut series = match variant {
            "" => algorithm.to_string(),
            variant => format!("{algorithm}-{variant}"),
        };
        if settings.resolution == AoResolution::Half {
            series += "-half";
        }
        // `WithTaa` names what runs: a TAA camera's timings are filed with its resolved settings.
        if matches!(settings.temporal, AoTemporal::Accumulate { .. }) {
            series += "-temporal";
        }
        let preset = AoPreset::ALL
            .into_iter()
            .find(|p| settings.algorithm.with_preset(*p) == settings.algorithm);
        let preset = match (preset, settings.algorithm) {
            (Some(preset), _) => preset.name().to_string(),
            (None, AoAlgorithm::Hbao(h)) => format!("{}x{}", h.directions, h.steps),
            (None, AoAlgorithm::Ssao(s)) => s.kernel_size.to_string(),
            (None, AoAlgorithm::SsaoPlus(s)) => s.kernel_size.to_string(),
        };
        Self {
            algorithm,
            variant,
            series,
            preset,
            blur: settings.blur.name(),
        }
    }

    /// The name of a camera running Bevy's built-in SSAO: `bevy_ssao/high/denoise`, a custom
    /// level as `slices x samples per side`.
    pub fn bevy_ssao(settings: &ScreenSpaceAmbientOcclusion) -> Self {
        let preset = match settings.quality_level {
            ScreenSpaceAmbientOcclusionQualityLevel::Low => "low".to_string(),
            ScreenSpaceAmbientOcclusionQualityLevel::Medium => "medium".to_string(),
            ScreenSpaceAmbientOcclusionQualityLevel::High => "high".to_string(),
            ScreenSpaceAmbientOcclusionQualityLevel::Ultra => "ultra".to_string(),
            ScreenSpaceAmbientOcclusionQualityLevel::Custom {
                slice_count,
                samples_per_slice_side,
            } => format!("{slice_count}x{samples_per_slice_side}"),
        };
        Self {
            algorithm: "bevy_ssao",
            variant: "",
            series: "bevy_ssao".into(),
            preset,
            blur: "denoise",
        }
    }

    /// The name of the floor pass ([`AoFloorPass`](super::AoFloorPass)): `floor/-/none`.
    pub fn floor() -> Self {
        Self {
            algorithm: "floor",
            variant: "",
            series: "floor".into(),
            preset: "-".into(),
            blur: "none",
        }
    }

    /// HBAO's estimator with its option (`-pyramid`; a `-constant` or `-back_faces` thickness,
    /// which replaces the pyramid in the name); `pyramid` or empty for SSAO and SSAO+.
    fn variant(settings: &AmbientOcclusion) -> &'static str {
        if settings.reads_thickness() {
            return match settings.thickness {
                AoThickness::BackFaces { .. } => "cosine-back_faces",
                _ => "cosine-constant",
            };
        }
        match (settings.algorithm, settings.depth_pyramid) {
            (AoAlgorithm::Hbao(h), true) => match h.estimator {
                HbaoEstimator::GlSsao => "gl_ssao-pyramid",
                HbaoEstimator::Horizon => "horizon-pyramid",
                HbaoEstimator::Cosine => "cosine-pyramid",
            },
            (AoAlgorithm::Hbao(h), false) => h.estimator.name(),
            (_, true) => "pyramid",
            (_, false) => "",
        }
    }
}

impl fmt::Display for AoConfiguration {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}/{}", self.series, self.preset, self.blur)
    }
}
