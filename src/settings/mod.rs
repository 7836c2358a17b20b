//! The public, main-world settings: which algorithm a camera runs and with which parameters.
//!
//! One [`AmbientOcclusion`] component per camera holds exactly one [`AoAlgorithm`], so a camera
//! can never run two algorithms at once, and switching algorithm at run time means assigning a
//! new enum value to one field. The per-algorithm settings sit side by side in `algorithms.rs`;
//! [`AoPreset`] picks cheaper or richer sample counts, [`AoQuality`] names whole
//! configurations from the report's front (the default among them). Every valid range is in
//! [`ranges`].

mod algorithms;
mod blur;
mod quality;
pub mod ranges;
mod temporal;
#[cfg(test)]
mod tests;
mod thickness;

use algorithms::kernel_size_for;
pub use algorithms::{HbaoEstimator, HbaoSettings, SsaoPlusSettings, SsaoSettings};
pub use blur::AoBlur;
pub use quality::AoQuality;
pub use temporal::AoTemporal;
pub(crate) use temporal::TaaCamera;
pub use thickness::AoThickness;

use bevy::core_pipeline::prepass::DepthPrepass;
use bevy::prelude::*;
use bevy::render::extract_component::ExtractComponent;

/// Largest kernel (sample) count of SSAO and SSAO+; larger requests are clamped.
pub const MAX_KERNEL_SIZE: u32 = *ranges::KERNEL_SIZE.end();
/// Largest number of HBAO directions.
pub const MAX_DIRECTIONS: u32 = *ranges::DIRECTIONS.end();
/// Largest number of HBAO steps per direction.
pub const MAX_STEPS: u32 = *ranges::STEPS.end();
/// Smallest world-space radius accepted; smaller (or zero) radii are clamped to it.
pub const MIN_RADIUS: f32 = *ranges::RADIUS.start();
/// Largest world-space radius accepted; larger radii are clamped to it.
pub const MAX_RADIUS: f32 = *ranges::RADIUS.end();
/// Largest intensity exponent accepted.
pub const MAX_INTENSITY: f32 = *ranges::INTENSITY.end();
/// Largest bilateral blur radius in pixels.
pub const MAX_BLUR_RADIUS: u32 = *ranges::BLUR_RADIUS.end();
/// Format of [`AoOutputImage`] images: AO and view depth.
pub(crate) const AO_IMAGE_FORMAT: bevy::render::render_resource::TextureFormat =
    bevy::render::render_resource::TextureFormat::Rg32Float;

/// Screen-space ambient occlusion for a 3D camera, computed by this crate's passes after the
/// depth prepass and applied by Bevy's PBR lighting to indirect (ambient and environment) light.
///
/// Requires [`AmbientOcclusionPlugin`](crate::AmbientOcclusionPlugin). Works with any MSAA
/// setting: under MSAA the passes read sample 0 of the multisampled depth (and normal)
/// prepass, compute AO once per pixel, and PBR applies it to all of the pixel's samples.
///
/// Requires a depth prepass. A normal prepass is added only while the chosen algorithm reads
/// prepass normals (see [`AoAlgorithm::reads_prepass_normals`]), a motion-vector prepass only
/// while the history is on ([`AoTemporal`]), and each is removed again after.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
#[require(DepthPrepass)]
pub struct AmbientOcclusion {
    /// The algorithm and its parameters.
    pub algorithm: AoAlgorithm,
    /// The optional blur pass after the AO pass.
    pub blur: AoBlur,
    /// The resolution AO is computed (and blurred) at.
    pub resolution: AoResolution,
    /// What lies behind the visible surfaces: read by HBAO's cosine estimator (the other
    /// algorithms and estimators see every surface as infinitely thick).
    pub thickness: AoThickness,
    /// Read far taps from a linear-depth pyramid (XeGTAO's prefilter): one extra pass per frame
    /// reduces the depth buffer to its mips 1 to 4, each texel the mean view depth of its
    /// block (R32Float, 0.375 texels per pixel), and every algorithm reads a tap 20 or more
    /// pixels away from the mip its distance picks (`log2(distance) - 3.3`). Off by default:
    /// on the CPU driver the project measures on it saves no time that holds between runs
    /// (`docs/benchmarks.md`), and no GPU, where the cache savings it is built for would show,
    /// has measured it yet.
    pub depth_pyramid: bool,
    /// Whether the AO keeps a reprojected history across frames: by default on cameras with TAA
    /// only ([`AoTemporal::WithTaa`]).
    pub temporal: AoTemporal,
}

impl Default for AmbientOcclusion {
    /// [`AoQuality::Balanced`]: HBAO's cosine estimator, one slice of 8 steps per side at half
    /// resolution with the bilateral blur. The seed thesis's setups are
    /// `AmbientOcclusion::ssao(SsaoSettings::default())` (its SSAO),
    /// `AmbientOcclusion::ssao_plus(SsaoPlusSettings::default())` and
    /// `AmbientOcclusion::hbao(HbaoSettings::seed())`.
    fn default() -> Self {
        AoQuality::default().settings()
    }
}

impl AmbientOcclusion {
    /// Full-sphere SSAO with the 4x4 box blur, at full resolution. With
    /// `SsaoSettings::default()`, the seed thesis's SSAO: it darkens open floors to about half
    /// by construction (skill below 0 on the report's scenes: worse than no AO).
    pub fn ssao(settings: SsaoSettings) -> Self {
        Self {
            algorithm: AoAlgorithm::Ssao(settings),
            blur: AoBlur::Box4x4,
            resolution: AoResolution::Full,
            thickness: AoThickness::Infinite,
            depth_pyramid: false,
            temporal: AoTemporal::default(),
        }
    }

    /// Normal-oriented hemisphere SSAO+ with the 4x4 box blur.
    pub fn ssao_plus(settings: SsaoPlusSettings) -> Self {
        Self {
            algorithm: AoAlgorithm::SsaoPlus(settings),
            blur: AoBlur::Box4x4,
            resolution: AoResolution::Full,
            thickness: AoThickness::Infinite,
            depth_pyramid: false,
            temporal: AoTemporal::default(),
        }
    }

    /// HBAO at the default level's resolution and blur: half resolution, the depth-aware
    /// bilateral blur. `AmbientOcclusion::hbao(HbaoSettings::default())` is
    /// `AmbientOcclusion::default()`; `.with_resolution(AoResolution::Full)` computes one value
    /// per pixel, about four times the AO pass's work.
    pub fn hbao(settings: HbaoSettings) -> Self {
        Self {
            algorithm: AoAlgorithm::Hbao(settings),
            blur: AoBlur::default(),
            resolution: AoResolution::default(),
            thickness: AoThickness::Infinite,
            depth_pyramid: false,
            temporal: AoTemporal::default(),
        }
    }

    /// The same settings with another blur.
    pub fn with_blur(mut self, blur: AoBlur) -> Self {
        self.blur = blur;
        self
    }

    /// The same settings at another resolution.
    pub fn with_resolution(mut self, resolution: AoResolution) -> Self {
        self.resolution = resolution;
        self
    }

    /// The same settings with another thickness behind visible surfaces.
    pub fn with_thickness(mut self, thickness: AoThickness) -> Self {
        self.thickness = thickness;
        self
    }

    /// The same settings with far taps read from the depth pyramid, or not.
    pub fn with_depth_pyramid(mut self, depth_pyramid: bool) -> Self {
        self.depth_pyramid = depth_pyramid;
        self
    }

    /// The same settings with another temporal history setting.
    pub fn with_temporal(mut self, temporal: AoTemporal) -> Self {
        self.temporal = temporal;
        self
    }

    /// The settings as they run on a camera with TAA (`taa`, the camera has `TemporalJitter`)
    /// or without: [`AoTemporal::WithTaa`] resolved to a history or none.
    pub fn on_camera(&self, taa: bool) -> Self {
        self.with_temporal(self.temporal.on_camera(taa))
    }

    /// Whether the camera needs Bevy's motion-vector prepass for these settings (the history
    /// reprojects with it; [`AoTemporal::WithTaa`] runs only where TAA brought one).
    pub fn reads_motion_vectors(&self) -> bool {
        matches!(self.temporal, AoTemporal::Accumulate { .. })
    }

    /// Whether these settings read a thickness other than infinite: HBAO with the cosine
    /// estimator and a constant or back-face thickness.
    pub fn reads_thickness(&self) -> bool {
        self.algorithm.has_thickness() && self.thickness != AoThickness::Infinite
    }

    /// Whether the camera renders its meshes' back faces for these settings (see
    /// [`AoThickness::BackFaces`]).
    pub fn renders_back_faces(&self) -> bool {
        self.reads_thickness() && matches!(self.thickness, AoThickness::BackFaces { .. })
    }

    /// The same settings with the algorithm's sample counts at a preset.
    pub fn with_preset(mut self, preset: AoPreset) -> Self {
        self.algorithm = self.algorithm.with_preset(preset);
        self
    }

    /// The same settings with another radius (metres), whichever the algorithm.
    pub fn with_radius(mut self, radius: f32) -> Self {
        self.algorithm = self.algorithm.with_radius(radius);
        self
    }

    /// The same settings with another intensity (the exponent on the visibility), whichever
    /// the algorithm.
    pub fn with_intensity(mut self, intensity: f32) -> Self {
        self.algorithm = self.algorithm.with_intensity(intensity);
        self
    }

    /// The quality level these settings are, if they are one exactly.
    pub fn quality(&self) -> Option<AoQuality> {
        AoQuality::ALL.into_iter().find(|q| q.settings() == *self)
    }

    /// A copy with every parameter in its valid range, and one message per clamped parameter.
    pub fn sanitized(&self) -> (Self, Vec<String>) {
        let (algorithm, mut messages) = self.algorithm.sanitized();
        let (blur, blur_messages) = self.blur.sanitized();
        messages.extend(blur_messages);
        let resolution = self.resolution;
        let temporal = self.temporal.sanitized(&mut messages);
        let mut thickness = self.thickness.sanitized(&mut messages);
        if !algorithm.has_thickness() && thickness != AoThickness::Infinite {
            messages.push(format!(
                "thickness {thickness:?} is read by HBAO's cosine estimator only; {} sees \
                 every surface as infinitely thick",
                algorithm.name()
            ));
            thickness = AoThickness::Infinite;
        }
        (
            Self {
                algorithm,
                blur,
                resolution,
                thickness,
                depth_pyramid: self.depth_pyramid,
                temporal,
            },
            messages,
        )
    }
}

/// The resolution a camera's AO is computed at; `Default` is the default level's, half.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoResolution {
    /// One AO value per pixel: about four times the AO pass's work of half resolution, for
    /// contact shadows a pixel or two wide.
    Full,
    /// One AO value per 2x2 pixels (every other pixel's depth in each axis), blurred at that
    /// resolution, then a depth-aware (joint bilateral) upsample to the pixels PBR shades: about
    /// a quarter of the AO pass's work, softer contact shadows, no bleeding across depth edges.
    /// The box blur averages one 4x4 tile of half-resolution texels (8x8 pixels); the bilateral
    /// blur's radius stays in pixels (2 texels for radius 4).
    #[default]
    Half,
}

impl AoResolution {
    /// A short, stable name for logs, spans and reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Full => "full",
            Self::Half => "half",
        }
    }
}

/// Sample-count presets shared by all algorithms, for comparing them at equal budgets (the
/// report's `preset` column); a game names its level with [`AoQuality`] instead (whose High
/// and Ultra run the medium preset's counts). `Default` is the seed's counts.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoPreset {
    /// About a quarter of the high preset's samples (SSAO and SSAO+ 16, gl_ssao 4 x 3; HBAO's
    /// cosine and horizon estimators a sixth, 4 directions x 4 steps).
    Low,
    /// About half of the high preset's samples (SSAO and SSAO+ 32, gl_ssao 6 x 4; cosine and
    /// horizon a third, 4 x 8).
    Medium,
    /// The seed's counts for SSAO, SSAO+ (64, their settings' `Default`) and gl_ssao (8 x 4),
    /// 8 directions x 12 steps for the cosine and horizon estimators.
    #[default]
    High,
}

impl AoPreset {
    /// All presets, cheapest first.
    pub const ALL: [Self; 3] = [Self::Low, Self::Medium, Self::High];

    /// `low`, `medium` or `high`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Low => "low",
            Self::Medium => "medium",
            Self::High => "high",
        }
    }
}

/// The screen-space AO algorithm of a camera, each variant carrying its own parameters.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoAlgorithm {
    /// Crytek-style SSAO: random points in a full sphere around the surface point. Reads only
    /// depth. A flat, open surface comes out about 50 % occluded by construction.
    Ssao(SsaoSettings),
    /// SSAO+: the kernel is a hemisphere oriented along the surface normal, with a range check,
    /// so open flat surfaces are unoccluded. Reads depth and a normal (see [`NormalSource`]).
    SsaoPlus(SsaoPlusSettings),
    /// Horizon-based AO: marches a few directions in screen space for the horizon around the
    /// surface point and turns it into visibility with one of three [`HbaoEstimator`]s. Reads
    /// depth (and a normal).
    Hbao(HbaoSettings),
}

impl Default for AoAlgorithm {
    /// HBAO with its default settings (the cosine estimator), the algorithm of every
    /// [`AoQuality`].
    fn default() -> Self {
        Self::Hbao(HbaoSettings::default())
    }
}

impl AoAlgorithm {
    /// A short, stable name for logs, spans and reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Ssao(_) => "ssao",
            Self::SsaoPlus(_) => "ssao_plus",
            Self::Hbao(_) => "hbao",
        }
    }

    /// Where the algorithm's normals come from, if it reads any.
    pub fn normal_source(&self) -> Option<NormalSource> {
        match self {
            Self::Ssao(_) => None,
            Self::SsaoPlus(s) => Some(s.normals),
            Self::Hbao(s) => Some(s.normals),
        }
    }

    /// Whether the algorithm reads an [`AoThickness`]: HBAO with the cosine estimator.
    pub fn has_thickness(&self) -> bool {
        matches!(self, Self::Hbao(s) if s.estimator == HbaoEstimator::Cosine)
    }

    /// Whether the algorithm reads Bevy's normal prepass (the plugin then adds `NormalPrepass`
    /// to the camera, and removes it again when an algorithm that doesn't is chosen).
    pub fn reads_prepass_normals(&self) -> bool {
        self.normal_source() == Some(NormalSource::Prepass)
    }

    /// The radius in metres: how far from the surface point occluders count.
    pub fn radius(&self) -> f32 {
        match self {
            Self::Ssao(s) => s.radius,
            Self::SsaoPlus(s) => s.radius,
            Self::Hbao(s) => s.radius,
        }
    }

    /// The intensity: the exponent applied to the visibility.
    pub fn intensity(&self) -> f32 {
        match self {
            Self::Ssao(s) => s.intensity,
            Self::SsaoPlus(s) => s.intensity,
            Self::Hbao(s) => s.intensity,
        }
    }

    /// The same algorithm with another radius, other parameters unchanged.
    pub fn with_radius(self, radius: f32) -> Self {
        match self {
            Self::Ssao(s) => Self::Ssao(SsaoSettings { radius, ..s }),
            Self::SsaoPlus(s) => Self::SsaoPlus(SsaoPlusSettings { radius, ..s }),
            Self::Hbao(s) => Self::Hbao(HbaoSettings { radius, ..s }),
        }
    }

    /// The same algorithm with another intensity, other parameters unchanged.
    pub fn with_intensity(self, intensity: f32) -> Self {
        match self {
            Self::Ssao(s) => Self::Ssao(SsaoSettings { intensity, ..s }),
            Self::SsaoPlus(s) => Self::SsaoPlus(SsaoPlusSettings { intensity, ..s }),
            Self::Hbao(s) => Self::Hbao(HbaoSettings { intensity, ..s }),
        }
    }

    /// The same algorithm with the preset's sample counts, other parameters unchanged.
    pub fn with_preset(self, preset: AoPreset) -> Self {
        match self {
            Self::Ssao(s) => Self::Ssao(SsaoSettings {
                kernel_size: kernel_size_for(preset),
                ..s
            }),
            Self::SsaoPlus(s) => Self::SsaoPlus(SsaoPlusSettings {
                kernel_size: kernel_size_for(preset),
                ..s
            }),
            Self::Hbao(s) => {
                let (directions, steps) = HbaoSettings::counts_for(s.estimator, preset);
                Self::Hbao(HbaoSettings {
                    directions,
                    steps,
                    ..s
                })
            }
        }
    }

    /// A copy with every parameter in its valid range, and one message per clamped parameter.
    pub fn sanitized(&self) -> (Self, Vec<String>) {
        let mut messages = Vec::new();
        let algorithm = match self {
            Self::Ssao(s) => Self::Ssao(s.sanitized(&mut messages)),
            Self::SsaoPlus(s) => Self::SsaoPlus(s.sanitized(&mut messages)),
            Self::Hbao(s) => Self::Hbao(s.sanitized(&mut messages)),
        };
        (algorithm, messages)
    }
}

/// Where an algorithm gets surface normals from.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum NormalSource {
    /// Bevy's normal prepass: exact (normal-mapped) normals, at the cost of the prepass writing
    /// a normal texture (4 bytes per pixel) for this camera (SSAO+'s seed setup).
    Prepass,
    /// Reconstructed from neighbouring depth values: no extra prepass output, but flat-shaded
    /// and less reliable on one-pixel features. The default level's (HBAO's default).
    #[default]
    FromDepth,
}

/// Debug checks compiled into the AO shaders, for tests and tools. Insert it into the app before
/// [`AmbientOcclusionPlugin`](crate::AmbientOcclusionPlugin) finishes building; it applies to
/// every camera and cannot change afterwards.
#[derive(Resource, Reflect, Clone, Copy, Debug, PartialEq, Eq, Default)]
#[reflect(Resource, Default, Debug, PartialEq, Clone)]
pub struct AoShaderChecks {
    /// Writes [`NON_FINITE_SENTINEL`] where an AO pass computed a NaN or infinite visibility,
    /// instead of clamping it into [0, 1] (where a NaN becomes a plausible-looking 0 or 1). The
    /// sentinel needs a float format: while on, AO textures are never R8Unorm
    /// ([`ao_texture_format`](crate::inspect::ao_texture_format)).
    pub flag_non_finite: bool,
}

/// The AO value [`AoShaderChecks::flag_non_finite`] writes for a non-finite visibility: outside
/// [0, 1], so a test that reads the AO back sees it.
pub const NON_FINITE_SENTINEL: f32 = -1.0;

/// Shows the AO texture as the camera's image (grey, 1 = unoccluded) instead of the lit scene.
#[derive(Component, ExtractComponent, Reflect, Clone, Copy, Debug, PartialEq, Eq, Default)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct AoDebugView;

/// Copies the camera's final AO, as `f32` visibility, and its view depth into this image every
/// frame, for readback (tests, tools) or display: an `Rg32Float` image with r = AO and g = view
/// depth (distance along the camera's forward axis, 0 on sky). Create it with
/// [`AoOutputImage::new_image`]; its size must equal the camera's physical viewport size.
#[derive(Component, ExtractComponent, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Debug, PartialEq, Clone)]
pub struct AoOutputImage(pub Handle<Image>);

impl AoOutputImage {
    /// An `Rg32Float` image of the given size that the AO copy pass can write and that
    /// `bevy::render::gpu_readback::Readback::texture` can read (8 bytes per pixel).
    pub fn new_image(width: u32, height: u32) -> Image {
        use bevy::asset::RenderAssetUsages;
        use bevy::render::render_resource::{Extent3d, TextureDimension, TextureUsages};
        let mut image = Image::new_fill(
            Extent3d {
                width: width.max(1),
                height: height.max(1),
                depth_or_array_layers: 1,
            },
            TextureDimension::D2,
            bytemuck::cast_slice(&[1.0f32, 0.0]),
            AO_IMAGE_FORMAT,
            RenderAssetUsages::RENDER_WORLD,
        );
        image.texture_descriptor.usage |= TextureUsages::STORAGE_BINDING
            | TextureUsages::COPY_SRC
            | TextureUsages::TEXTURE_BINDING;
        image
    }
}
