//! The public, main-world settings: which algorithm a camera runs and with which parameters.
//!
//! One [`AmbientOcclusion`] component per camera holds exactly one [`AoAlgorithm`], so a camera
//! can never run two algorithms at once, and switching algorithm at run time means assigning a
//! new enum value to one field. The per-algorithm settings sit side by side below; each one's
//! `Default` is the seed thesis's setup, and [`AoPreset`] picks cheaper or richer sample counts.

use bevy::core_pipeline::prepass::DepthPrepass;
use bevy::prelude::*;
use bevy::render::extract_component::ExtractComponent;

/// Largest kernel (sample) count of SSAO and SSAO+; larger requests are clamped.
pub const MAX_KERNEL_SIZE: u32 = 256;
/// Largest number of HBAO directions.
pub const MAX_DIRECTIONS: u32 = 32;
/// Largest number of HBAO steps per direction.
pub const MAX_STEPS: u32 = 32;
/// Smallest world-space radius accepted; smaller (or zero) radii are clamped to it.
pub const MIN_RADIUS: f32 = 1.0e-4;
/// Largest world-space radius accepted; larger radii are clamped to it.
pub const MAX_RADIUS: f32 = 1.0e4;
/// Largest intensity exponent accepted.
pub const MAX_INTENSITY: f32 = 16.0;
/// Format of [`AoOutputImage`] images: AO and view depth.
pub(crate) const AO_IMAGE_FORMAT: bevy::render::render_resource::TextureFormat =
    bevy::render::render_resource::TextureFormat::Rg32Float;

/// Largest bilateral blur radius in pixels.
pub const MAX_BLUR_RADIUS: u32 = 16;

/// Screen-space ambient occlusion for a 3D camera, computed by this crate's passes after the
/// depth prepass and applied by Bevy's PBR lighting to indirect (ambient and environment) light.
///
/// Requires [`AmbientOcclusionPlugin`](crate::AmbientOcclusionPlugin). The camera must use
/// `Msaa::Off`; with MSAA the camera renders without AO and one warning is logged.
///
/// Requires a depth prepass. A normal prepass is added only while the chosen algorithm reads
/// prepass normals (see [`AoAlgorithm::reads_prepass_normals`]) and removed again after.
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
#[require(DepthPrepass)]
pub struct AmbientOcclusion {
    /// The algorithm and its parameters.
    pub algorithm: AoAlgorithm,
    /// The optional blur pass after the AO pass.
    pub blur: AoBlur,
}

impl Default for AmbientOcclusion {
    /// The seed's SSAO with the 4x4 box blur that matches its noise tile.
    fn default() -> Self {
        Self::ssao(SsaoSettings::default())
    }
}

impl AmbientOcclusion {
    /// Full-sphere SSAO with the 4x4 box blur.
    pub fn ssao(settings: SsaoSettings) -> Self {
        Self {
            algorithm: AoAlgorithm::Ssao(settings),
            blur: AoBlur::Box4x4,
        }
    }

    /// Normal-oriented hemisphere SSAO+ with the 4x4 box blur.
    pub fn ssao_plus(settings: SsaoPlusSettings) -> Self {
        Self {
            algorithm: AoAlgorithm::SsaoPlus(settings),
            blur: AoBlur::Box4x4,
        }
    }

    /// HBAO with the seed's depth-aware blur (radius 4, sharpness 40).
    pub fn hbao(settings: HbaoSettings) -> Self {
        Self {
            algorithm: AoAlgorithm::Hbao(settings),
            blur: AoBlur::bilateral(),
        }
    }

    /// The same settings with another blur.
    pub fn with_blur(mut self, blur: AoBlur) -> Self {
        self.blur = blur;
        self
    }

    /// The same settings with the algorithm's sample counts at a preset.
    pub fn with_preset(mut self, preset: AoPreset) -> Self {
        self.algorithm = self.algorithm.with_preset(preset);
        self
    }

    /// A copy with every parameter in its valid range, and one message per clamped parameter.
    pub fn sanitized(&self) -> (Self, Vec<String>) {
        let (algorithm, mut messages) = self.algorithm.sanitized();
        let (blur, blur_messages) = self.blur.sanitized();
        messages.extend(blur_messages);
        (Self { algorithm, blur }, messages)
    }
}

/// Sample-count presets shared by all algorithms.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoPreset {
    /// About a quarter of the seed's samples.
    Low,
    /// About half of the seed's samples.
    Medium,
    /// The seed's sample counts (the `Default` of each settings type).
    #[default]
    High,
}

impl AoPreset {
    /// All presets, cheapest first.
    pub const ALL: [Self; 3] = [Self::Low, Self::Medium, Self::High];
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
    fn default() -> Self {
        Self::Ssao(SsaoSettings::default())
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

    /// Whether the algorithm reads Bevy's normal prepass (the plugin then adds `NormalPrepass`
    /// to the camera, and removes it again when an algorithm that doesn't is chosen).
    pub fn reads_prepass_normals(&self) -> bool {
        self.normal_source() == Some(NormalSource::Prepass)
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

fn kernel_size_for(preset: AoPreset) -> u32 {
    match preset {
        AoPreset::Low => 16,
        AoPreset::Medium => 32,
        AoPreset::High => 64,
    }
}

/// Where an algorithm gets surface normals from.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum NormalSource {
    /// Bevy's normal prepass: exact (normal-mapped) normals, at the cost of the prepass writing
    /// a normal texture (4 bytes per pixel) for this camera.
    #[default]
    Prepass,
    /// Reconstructed from neighbouring depth values: no extra prepass output, but flat-shaded
    /// and less reliable on one-pixel features.
    FromDepth,
}

/// Parameters of full-sphere SSAO (the seed thesis, listing 1). `Default` is the seed's setup.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub struct SsaoSettings {
    /// Number of kernel points per pixel, 1 to [`MAX_KERNEL_SIZE`].
    pub kernel_size: u32,
    /// Radius of the sampling sphere in world units.
    pub radius: f32,
    /// View-space depth margin (world units) a sample must lie behind the stored depth to count
    /// as occluded; suppresses self-occlusion from depth quantisation. 0 to `radius`.
    pub bias: f32,
    /// Exponent applied to the visibility (`ao = visibility^intensity`), 0 to [`MAX_INTENSITY`].
    pub intensity: f32,
}

impl Default for SsaoSettings {
    fn default() -> Self {
        Self {
            kernel_size: 64,
            radius: 0.5,
            bias: 0.025,
            intensity: 1.0,
        }
    }
}

impl SsaoSettings {
    fn sanitized(&self, messages: &mut Vec<String>) -> Self {
        let d = Self::default();
        let (kernel_size, radius, bias, intensity) = sanitize_kernel_params(
            (self.kernel_size, self.radius, self.bias, self.intensity),
            (d.radius, d.bias, d.intensity),
            messages,
        );
        Self {
            kernel_size,
            radius,
            bias,
            intensity,
        }
    }
}

/// Clamps what SSAO and SSAO+ share: kernel size, radius, bias (up to the radius) and
/// intensity, with the defaults (radius, bias, intensity) standing in for NaN.
fn sanitize_kernel_params(
    (kernel_size, radius, bias, intensity): (u32, f32, f32, f32),
    defaults: (f32, f32, f32),
    messages: &mut Vec<String>,
) -> (u32, f32, f32, f32) {
    let kernel_size = clamp_count(kernel_size, MAX_KERNEL_SIZE, "kernel_size", messages);
    let radius = clamp_value(
        radius, defaults.0, MIN_RADIUS, MAX_RADIUS, "radius", messages,
    );
    let bias = clamp_value(bias, defaults.1, 0.0, radius, "bias", messages);
    let intensity = clamp_intensity(intensity, defaults.2, messages);
    (kernel_size, radius, bias, intensity)
}

/// Parameters of hemisphere SSAO+ (the seed thesis, listing 3). `Default` is the seed's setup.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub struct SsaoPlusSettings {
    /// Number of kernel points per pixel, 1 to [`MAX_KERNEL_SIZE`].
    pub kernel_size: u32,
    /// Radius of the sampling hemisphere in world units; occluders farther than this in depth
    /// fade out (the range check).
    pub radius: f32,
    /// View-space depth margin (world units) against self-occlusion, 0 to `radius`.
    pub bias: f32,
    /// Exponent applied to the visibility, 0 to [`MAX_INTENSITY`].
    pub intensity: f32,
    /// Where the hemisphere's normal comes from.
    pub normals: NormalSource,
}

impl Default for SsaoPlusSettings {
    fn default() -> Self {
        Self {
            kernel_size: 64,
            radius: 0.5,
            bias: 0.025,
            intensity: 1.0,
            normals: NormalSource::Prepass,
        }
    }
}

impl SsaoPlusSettings {
    fn sanitized(&self, messages: &mut Vec<String>) -> Self {
        let d = Self::default();
        let (kernel_size, radius, bias, intensity) = sanitize_kernel_params(
            (self.kernel_size, self.radius, self.bias, self.intensity),
            (d.radius, d.bias, d.intensity),
            messages,
        );
        Self {
            kernel_size,
            radius,
            bias,
            intensity,
            normals: self.normals,
        }
    }
}

/// What HBAO's horizon search estimates (the report's `variant` column).
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum HbaoEstimator {
    /// NVIDIA gl_ssao's HBAO (the seed's listing 4): the mean over the on-screen samples of the
    /// sine of each sample's elevation above the tangent plane less the bias, with quadratic
    /// falloff, returned as `1 - 2 AO`. Kept for the comparison with the thesis; it estimates
    /// no physical quantity.
    GlSsao,
    /// The seed's horizon integral (Bavoil and Sainz 2008):
    /// `1 - 1/(2 pi) integral W(theta) (sin h(theta) - sin t(theta)) dtheta`, per direction the
    /// running maximum elevation `h` above the tangent `t`, elevations measured from the plane
    /// facing the camera, each rise weighted by the falloff `W = 1 - r^2 / R^2`.
    Horizon,
    /// The slice formulation of GTAO (Jimenez et al. 2016): per slice through the view vector
    /// the two horizon angles within the radius and the normal projected onto the slice,
    /// integrated in closed form with the cosine weight. It estimates the quantity the
    /// ray-traced reference defines: cosine-weighted visibility within the radius.
    #[default]
    Cosine,
}

impl HbaoEstimator {
    /// All estimators, in the order the report lists them.
    pub const ALL: [Self; 3] = [Self::GlSsao, Self::Horizon, Self::Cosine];

    /// A short, stable name for reports (`gl_ssao`, `horizon`, `cosine`).
    pub fn name(self) -> &'static str {
        match self {
            Self::GlSsao => "gl_ssao",
            Self::Horizon => "horizon",
            Self::Cosine => "cosine",
        }
    }
}

/// Parameters of HBAO. `Default` is the [`HbaoEstimator::Cosine`] estimator at the radius of
/// the SSAO defaults; [`HbaoSettings::seed`] is the seed thesis's gl_ssao setup (listing 4).
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub struct HbaoSettings {
    /// What the horizon search estimates.
    pub estimator: HbaoEstimator,
    /// Directions marched per pixel (rotated by a per-pixel jitter), 1 to [`MAX_DIRECTIONS`].
    /// The horizon and cosine estimators pair opposite directions into `ceil(directions / 2)`
    /// slices.
    pub directions: u32,
    /// Steps per direction, 1 to [`MAX_STEPS`].
    pub steps: u32,
    /// World-space radius; its screen size is `radius / view depth`, clamped below.
    pub radius: f32,
    /// Angle bias, 0 to 0.99: the sine of the smallest elevation above the tangent plane at
    /// which a sample occludes (gl_ssao also subtracts it from every sample's sine). Hides
    /// tessellation and depth-precision self-occlusion.
    pub bias: f32,
    /// Exponent applied to the visibility, 0 to [`MAX_INTENSITY`].
    pub intensity: f32,
    /// Largest screen-space radius as a fraction of the view height, so close-ups and large
    /// radii do not thrash the texture cache. 0.001 to 1.
    pub max_screen_radius: f32,
    /// Where the surface normal comes from (gl_ssao reconstructs it from depth).
    pub normals: NormalSource,
}

impl Default for HbaoSettings {
    fn default() -> Self {
        Self {
            estimator: HbaoEstimator::Cosine,
            directions: 8,
            steps: 12,
            radius: 0.5,
            // sin(1.1 degrees): above reconstructed-normal and depth rounding on flat floors.
            bias: 0.02,
            intensity: 1.0,
            max_screen_radius: 0.25,
            normals: NormalSource::FromDepth,
        }
    }
}

impl HbaoSettings {
    /// The seed thesis's HBAO: gl_ssao's estimator, radius 2, bias 0.1, intensity 1.5, with
    /// gl_ssao's 8 directions x 4 steps.
    pub fn seed() -> Self {
        Self {
            estimator: HbaoEstimator::GlSsao,
            directions: 8,
            steps: 4,
            radius: 2.0,
            bias: 0.1,
            intensity: 1.5,
            ..Self::default()
        }
    }

    /// The same settings with another estimator.
    pub fn with_estimator(self, estimator: HbaoEstimator) -> Self {
        Self { estimator, ..self }
    }

    /// Directions and steps of a preset. gl_ssao keeps the seed's counts; the horizon and
    /// cosine estimators spend more on steps than on directions: with the 4x4 tile's 16
    /// rotations each pixel's few slices become 16 times as many after the blur, while a
    /// horizon missed between two steps stays missed (measured on the report's scenes: 4
    /// directions x 8 steps is as accurate as 8 x 8, and clearly better than 6 x 6).
    fn counts_for(estimator: HbaoEstimator, preset: AoPreset) -> (u32, u32) {
        match (estimator, preset) {
            (HbaoEstimator::GlSsao, AoPreset::Low) => (4, 3),
            (HbaoEstimator::GlSsao, AoPreset::Medium) => (6, 4),
            (HbaoEstimator::GlSsao, AoPreset::High) => (8, 4),
            (_, AoPreset::Low) => (4, 4),
            (_, AoPreset::Medium) => (4, 8),
            (_, AoPreset::High) => (8, 12),
        }
    }

    fn sanitized(&self, messages: &mut Vec<String>) -> Self {
        let d = Self::default();
        Self {
            estimator: self.estimator,
            directions: clamp_count(self.directions, MAX_DIRECTIONS, "directions", messages),
            steps: clamp_count(self.steps, MAX_STEPS, "steps", messages),
            radius: clamp_value(
                self.radius,
                d.radius,
                MIN_RADIUS,
                MAX_RADIUS,
                "radius",
                messages,
            ),
            bias: clamp_value(self.bias, d.bias, 0.0, 0.99, "bias", messages),
            intensity: clamp_intensity(self.intensity, d.intensity, messages),
            max_screen_radius: clamp_value(
                self.max_screen_radius,
                d.max_screen_radius,
                0.001,
                1.0,
                "max_screen_radius",
                messages,
            ),
            normals: self.normals,
        }
    }
}

/// The optional blur after the AO pass; any algorithm can use any blur.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoBlur {
    /// The raw AO, noise included.
    None,
    /// Average of one 4x4 noise tile, centred on the pixel (a 5x5 window whose outer rows and
    /// columns weigh 1/2): removes the noise pattern exactly on flat surfaces, blurs across
    /// edges (the classic SSAO blur).
    #[default]
    Box4x4,
    /// Depth-aware separable cross-bilateral blur (gl_ssao): Gaussian in screen space, weights
    /// falling off with the view-depth difference so edges stay sharp.
    Bilateral {
        /// Half-width in pixels, 1 to [`MAX_BLUR_RADIUS`].
        radius: u32,
        /// How fast weights drop with depth difference (per world unit); the seed uses 40.
        sharpness: f32,
    },
}

impl AoBlur {
    /// The seed's HBAO blur: radius 4 pixels, sharpness 40.
    pub fn bilateral() -> Self {
        Self::Bilateral {
            radius: 4,
            sharpness: 40.0,
        }
    }

    /// A short, stable name for logs, spans and reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Box4x4 => "box",
            Self::Bilateral { .. } => "bilateral",
        }
    }

    fn sanitized(&self) -> (Self, Vec<String>) {
        let mut messages = Vec::new();
        let blur = match *self {
            Self::Bilateral { radius, sharpness } => Self::Bilateral {
                radius: clamp_count(radius, MAX_BLUR_RADIUS, "blur radius", &mut messages),
                sharpness: clamp_value(
                    sharpness,
                    40.0,
                    0.0,
                    1.0e4,
                    "blur sharpness",
                    &mut messages,
                ),
            },
            other => other,
        };
        (blur, messages)
    }
}

fn clamp_intensity(value: f32, default: f32, messages: &mut Vec<String>) -> f32 {
    clamp_value(value, default, 0.0, MAX_INTENSITY, "intensity", messages)
}

fn clamp_count(value: u32, max: u32, name: &str, messages: &mut Vec<String>) -> u32 {
    let clamped = value.clamp(1, max);
    if clamped != value {
        messages.push(format!(
            "{name} = {value} is outside 1..={max}; using {clamped}"
        ));
    }
    clamped
}

fn clamp_value(
    value: f32,
    default: f32,
    min: f32,
    max: f32,
    name: &str,
    messages: &mut Vec<String>,
) -> f32 {
    if value.is_nan() {
        messages.push(format!("{name} is NaN; using the default {default}"));
        return default.clamp(min, max);
    }
    let clamped = value.clamp(min, max);
    if clamped != value {
        messages.push(format!(
            "{name} = {value} is outside {min}..={max}; using {clamped}"
        ));
    }
    clamped
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_seed_values() {
        let s = SsaoSettings::default();
        assert_eq!(
            (s.kernel_size, s.radius, s.bias, s.intensity),
            (64, 0.5, 0.025, 1.0)
        );
        let p = SsaoPlusSettings::default();
        assert_eq!(
            (p.kernel_size, p.radius, p.bias, p.intensity),
            (64, 0.5, 0.025, 1.0)
        );
        let h = HbaoSettings::seed();
        assert_eq!((h.radius, h.bias, h.intensity), (2.0, 0.1, 1.5));
        assert_eq!((h.directions, h.steps), (8, 4));
        assert_eq!(h.estimator, HbaoEstimator::GlSsao);
        assert_eq!(HbaoSettings::default().estimator, HbaoEstimator::Cosine);
        assert_eq!(
            AoBlur::bilateral(),
            AoBlur::Bilateral {
                radius: 4,
                sharpness: 40.0
            }
        );
        for algorithm in [
            AoAlgorithm::Ssao(s),
            AoAlgorithm::SsaoPlus(p),
            AoAlgorithm::Hbao(h),
            AoAlgorithm::Hbao(HbaoSettings::default()),
        ] {
            assert!(
                algorithm.sanitized().1.is_empty(),
                "{algorithm:?} defaults must be valid"
            );
            assert_eq!(
                algorithm.with_preset(AoPreset::High),
                algorithm,
                "High is the seed"
            );
        }
    }

    #[test]
    fn presets_grow_in_samples() {
        let counts = |a: AoAlgorithm| match a {
            AoAlgorithm::Ssao(s) => s.kernel_size,
            AoAlgorithm::SsaoPlus(s) => s.kernel_size,
            AoAlgorithm::Hbao(s) => s.directions * s.steps,
        };
        for base in [
            AoAlgorithm::default(),
            AoAlgorithm::SsaoPlus(default()),
            AoAlgorithm::Hbao(default()),
        ] {
            let [low, medium, high] = AoPreset::ALL.map(|p| counts(base.with_preset(p)));
            assert!(
                low < medium && medium < high,
                "{base:?}: {low} {medium} {high}"
            );
        }
    }

    #[test]
    fn bad_values_are_clamped_with_one_message_each() {
        let bad = SsaoSettings {
            kernel_size: 0,
            radius: f32::NAN,
            bias: -1.0,
            intensity: f32::INFINITY,
        };
        let (algorithm, messages) = AoAlgorithm::Ssao(bad).sanitized();
        let AoAlgorithm::Ssao(s) = algorithm else {
            unreachable!()
        };
        assert_eq!(s.kernel_size, 1);
        assert_eq!(s.radius, 0.5);
        assert_eq!(s.bias, 0.0);
        assert_eq!(s.intensity, MAX_INTENSITY);
        assert_eq!(messages.len(), 4, "{messages:?}");
    }

    #[test]
    fn hbao_and_blur_extremes_are_clamped() {
        let settings = AmbientOcclusion {
            algorithm: AoAlgorithm::Hbao(HbaoSettings {
                estimator: HbaoEstimator::Horizon,
                directions: 0,
                steps: 1000,
                radius: f32::INFINITY,
                bias: 2.0,
                intensity: -1.0,
                max_screen_radius: 0.0,
                normals: NormalSource::FromDepth,
            }),
            blur: AoBlur::Bilateral {
                radius: 0,
                sharpness: f32::NAN,
            },
        };
        let (clamped, messages) = settings.sanitized();
        assert_eq!(messages.len(), 8, "{messages:?}");
        let AoAlgorithm::Hbao(h) = clamped.algorithm else {
            unreachable!()
        };
        assert_eq!((h.directions, h.steps), (1, MAX_STEPS));
        assert_eq!((h.radius, h.bias, h.intensity), (MAX_RADIUS, 0.99, 0.0));
        assert_eq!(
            clamped.blur,
            AoBlur::Bilateral {
                radius: 1,
                sharpness: 40.0
            }
        );
        assert!(clamped.sanitized().1.is_empty(), "sanitizing is idempotent");
    }

    #[test]
    fn radius_extremes_are_clamped_and_bias_follows_radius() {
        let (a, _) = AoAlgorithm::SsaoPlus(SsaoPlusSettings {
            radius: 0.0,
            ..default()
        })
        .sanitized();
        let AoAlgorithm::SsaoPlus(s) = a else {
            unreachable!()
        };
        assert_eq!(s.radius, MIN_RADIUS);
        assert!(s.bias <= s.radius);
    }

    #[test]
    fn only_prepass_normal_sources_need_the_normal_prepass() {
        assert!(!AoAlgorithm::default().reads_prepass_normals());
        assert!(AoAlgorithm::SsaoPlus(default()).reads_prepass_normals());
        assert!(!AoAlgorithm::Hbao(default()).reads_prepass_normals());
        let from_depth = SsaoPlusSettings {
            normals: NormalSource::FromDepth,
            ..default()
        };
        assert!(!AoAlgorithm::SsaoPlus(from_depth).reads_prepass_normals());
    }
}

#[cfg(test)]
mod properties {
    use super::*;
    use crate::kernel::SplitMix64;

    /// Any f32 bit pattern: NaNs, infinities, subnormals, negatives and huge values included.
    fn any_f32(rng: &mut SplitMix64) -> f32 {
        match rng.next_u64() % 4 {
            0 => f32::from_bits(rng.next_u64() as u32),
            1 => [
                f32::NAN,
                f32::INFINITY,
                f32::NEG_INFINITY,
                0.0,
                -0.0,
                1e-6,
                1e6,
            ][rng.next_u64() as usize % 7],
            _ => (rng.next_f32() - 0.25) * 4.0,
        }
    }

    fn any_count(rng: &mut SplitMix64) -> u32 {
        match rng.next_u64() % 3 {
            0 => rng.next_u64() as u32,
            _ => (rng.next_u64() % 300) as u32,
        }
    }

    fn any_settings(rng: &mut SplitMix64) -> AmbientOcclusion {
        let normals = [NormalSource::Prepass, NormalSource::FromDepth][rng.next_u64() as usize % 2];
        let algorithm = match rng.next_u64() % 3 {
            0 => AoAlgorithm::Ssao(SsaoSettings {
                kernel_size: any_count(rng),
                radius: any_f32(rng),
                bias: any_f32(rng),
                intensity: any_f32(rng),
            }),
            1 => AoAlgorithm::SsaoPlus(SsaoPlusSettings {
                kernel_size: any_count(rng),
                radius: any_f32(rng),
                bias: any_f32(rng),
                intensity: any_f32(rng),
                normals,
            }),
            _ => AoAlgorithm::Hbao(HbaoSettings {
                estimator: HbaoEstimator::ALL[rng.next_u64() as usize % 3],
                directions: any_count(rng),
                steps: any_count(rng),
                radius: any_f32(rng),
                bias: any_f32(rng),
                intensity: any_f32(rng),
                max_screen_radius: any_f32(rng),
                normals,
            }),
        };
        let blur = match rng.next_u64() % 3 {
            0 => AoBlur::None,
            1 => AoBlur::Box4x4,
            _ => AoBlur::Bilateral {
                radius: any_count(rng),
                sharpness: any_f32(rng),
            },
        };
        AmbientOcclusion { algorithm, blur }
    }

    /// For 20,000 random settings: every sanitized parameter is finite and in its documented
    /// range, sanitizing twice changes nothing and reports nothing, and valid input passes
    /// through untouched without a message.
    #[test]
    fn sanitized_settings_are_always_in_range_and_idempotent() {
        let mut rng = SplitMix64::new(2024);
        for _ in 0..20_000 {
            let input = any_settings(&mut rng);
            let (clean, messages) = input.sanitized();
            let in_range = |v: f32, lo: f32, hi: f32| v.is_finite() && (lo..=hi).contains(&v);
            match clean.algorithm {
                AoAlgorithm::Ssao(s) => {
                    assert!((1..=MAX_KERNEL_SIZE).contains(&s.kernel_size));
                    assert!(in_range(s.radius, MIN_RADIUS, MAX_RADIUS));
                    assert!(in_range(s.bias, 0.0, s.radius));
                    assert!(in_range(s.intensity, 0.0, MAX_INTENSITY));
                }
                AoAlgorithm::SsaoPlus(s) => {
                    assert!((1..=MAX_KERNEL_SIZE).contains(&s.kernel_size));
                    assert!(in_range(s.radius, MIN_RADIUS, MAX_RADIUS));
                    assert!(in_range(s.bias, 0.0, s.radius));
                    assert!(in_range(s.intensity, 0.0, MAX_INTENSITY));
                }
                AoAlgorithm::Hbao(s) => {
                    assert!((1..=MAX_DIRECTIONS).contains(&s.directions));
                    assert!((1..=MAX_STEPS).contains(&s.steps));
                    assert!(in_range(s.radius, MIN_RADIUS, MAX_RADIUS));
                    assert!(in_range(s.bias, 0.0, 0.99));
                    assert!(in_range(s.intensity, 0.0, MAX_INTENSITY));
                    assert!(in_range(s.max_screen_radius, 0.001, 1.0));
                }
            }
            if let AoBlur::Bilateral { radius, sharpness } = clean.blur {
                assert!((1..=MAX_BLUR_RADIUS).contains(&radius));
                assert!(in_range(sharpness, 0.0, 1.0e4));
            }
            let (again, again_messages) = clean.sanitized();
            assert_eq!(again, clean);
            assert!(again_messages.is_empty(), "{again_messages:?}");
            // Bit-identical input and output (NaN != NaN, so compare debug strings) means no
            // message; any change means at least one.
            let unchanged = format!("{input:?}") == format!("{clean:?}");
            assert_eq!(
                messages.is_empty(),
                unchanged,
                "{input:?} -> {clean:?}: {messages:?}"
            );
        }
    }

    /// Presets keep every other parameter and produce valid settings. A preset that also reset
    /// the radius, bias, intensity or estimator (say, by building from `default()`) fails:
    /// putting the original sample counts back must give the original settings.
    #[test]
    fn presets_change_only_sample_counts() {
        let mut rng = SplitMix64::new(7);
        for _ in 0..1000 {
            let (clean, _) = any_settings(&mut rng).sanitized();
            for preset in AoPreset::ALL {
                let with = clean.algorithm.with_preset(preset);
                assert!(with.sanitized().1.is_empty());
                let restored = match (with, clean.algorithm) {
                    (AoAlgorithm::Ssao(a), AoAlgorithm::Ssao(b)) => {
                        AoAlgorithm::Ssao(SsaoSettings {
                            kernel_size: b.kernel_size,
                            ..a
                        })
                    }
                    (AoAlgorithm::SsaoPlus(a), AoAlgorithm::SsaoPlus(b)) => {
                        AoAlgorithm::SsaoPlus(SsaoPlusSettings {
                            kernel_size: b.kernel_size,
                            ..a
                        })
                    }
                    (AoAlgorithm::Hbao(a), AoAlgorithm::Hbao(b)) => {
                        AoAlgorithm::Hbao(HbaoSettings {
                            directions: b.directions,
                            steps: b.steps,
                            ..a
                        })
                    }
                    (a, b) => panic!("a preset changed the algorithm: {b:?} -> {a:?}"),
                };
                assert_eq!(restored, clean.algorithm, "{preset:?}");
            }
        }
    }
}
