//! The per-algorithm parameters, side by side: SSAO, SSAO+ and HBAO.

use bevy::prelude::*;

use super::ranges::{self, clamp_count, clamp_value};
use super::{AoPreset, NormalSource};

/// Parameters of full-sphere SSAO (the seed thesis, listing 1). `Default` is the seed's setup.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub struct SsaoSettings {
    /// Number of kernel points per pixel, 1 to [`MAX_KERNEL_SIZE`](crate::MAX_KERNEL_SIZE).
    pub kernel_size: u32,
    /// Radius of the sampling sphere in world units.
    pub radius: f32,
    /// View-space depth margin (world units) a sample must lie behind the stored depth to count
    /// as occluded; suppresses self-occlusion from depth quantisation. 0 to `radius`.
    pub depth_bias: f32,
    /// Exponent applied to the visibility (`ao = visibility^intensity`), 0 to [`MAX_INTENSITY`](crate::MAX_INTENSITY).
    pub intensity: f32,
}

impl Default for SsaoSettings {
    fn default() -> Self {
        Self {
            kernel_size: 64,
            radius: 0.5,
            depth_bias: 0.025,
            intensity: 1.0,
        }
    }
}

impl SsaoSettings {
    pub(super) fn sanitized(&self, messages: &mut Vec<String>) -> Self {
        let d = Self::default();
        let (kernel_size, radius, bias, intensity) = sanitize_kernel_params(
            (
                self.kernel_size,
                self.radius,
                self.depth_bias,
                self.intensity,
            ),
            (d.radius, d.depth_bias, d.intensity),
            messages,
        );
        Self {
            kernel_size,
            radius,
            depth_bias: bias,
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
    let kernel_size = clamp_count(kernel_size, ranges::KERNEL_SIZE, "kernel_size", messages);
    let radius = clamp_value(radius, defaults.0, ranges::RADIUS, "radius", messages);
    let bias = clamp_value(
        bias,
        defaults.1,
        ranges::depth_bias(radius),
        "depth_bias",
        messages,
    );
    let intensity = clamp_intensity(intensity, defaults.2, messages);
    (kernel_size, radius, bias, intensity)
}

/// Parameters of hemisphere SSAO+ (the seed thesis, listing 3). `Default` is the seed's setup.
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub struct SsaoPlusSettings {
    /// Number of kernel points per pixel, 1 to [`MAX_KERNEL_SIZE`](crate::MAX_KERNEL_SIZE).
    pub kernel_size: u32,
    /// Radius of the sampling hemisphere in world units; occluders farther than this in depth
    /// fade out (the range check).
    pub radius: f32,
    /// View-space depth margin (world units) against self-occlusion, 0 to `radius`.
    pub depth_bias: f32,
    /// Exponent applied to the visibility, 0 to [`MAX_INTENSITY`](crate::MAX_INTENSITY).
    pub intensity: f32,
    /// Where the hemisphere's normal comes from.
    pub normals: NormalSource,
}

impl Default for SsaoPlusSettings {
    fn default() -> Self {
        Self {
            kernel_size: 64,
            radius: 0.5,
            depth_bias: 0.025,
            intensity: 1.0,
            normals: NormalSource::Prepass,
        }
    }
}

impl SsaoPlusSettings {
    pub(super) fn sanitized(&self, messages: &mut Vec<String>) -> Self {
        let d = Self::default();
        let (kernel_size, radius, bias, intensity) = sanitize_kernel_params(
            (
                self.kernel_size,
                self.radius,
                self.depth_bias,
                self.intensity,
            ),
            (d.radius, d.depth_bias, d.intensity),
            messages,
        );
        Self {
            kernel_size,
            radius,
            depth_bias: bias,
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

/// Parameters of HBAO. `Default` is the default level's (`AoQuality::Balanced`): the
/// [`HbaoEstimator::Cosine`] estimator, one slice (2 directions) of
/// `AoQuality::BALANCED_STEPS` steps per side, at the radius of the SSAO defaults, so
/// `AmbientOcclusion::hbao(HbaoSettings { radius: 1.0, ..default() })` is the default level at
/// another radius; [`HbaoSettings::seed`] is the seed thesis's gl_ssao setup (listing 4).
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub struct HbaoSettings {
    /// What the horizon search estimates.
    pub estimator: HbaoEstimator,
    /// Directions marched per pixel (rotated by a per-pixel jitter), 1 to [`MAX_DIRECTIONS`](crate::MAX_DIRECTIONS).
    /// The horizon and cosine estimators pair opposite directions into `ceil(directions / 2)`
    /// slices.
    pub directions: u32,
    /// Steps per direction, 1 to [`MAX_STEPS`](crate::MAX_STEPS).
    pub steps: u32,
    /// World-space radius; its screen size is `radius / view depth`, clamped below.
    pub radius: f32,
    /// Angle bias, 0 to 0.99: the sine of the smallest elevation above the tangent plane at
    /// which a sample occludes (gl_ssao also subtracts it from every sample's sine). Hides
    /// tessellation and depth-precision self-occlusion.
    pub sine_bias: f32,
    /// Exponent applied to the visibility, 0 to [`MAX_INTENSITY`](crate::MAX_INTENSITY).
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
            directions: 2,
            steps: Self::DEFAULT_STEPS,
            radius: 0.5,
            // sin(1.1 degrees): above reconstructed-normal and depth rounding on flat floors.
            sine_bias: 0.02,
            intensity: 1.0,
            max_screen_radius: 0.25,
            normals: NormalSource::FromDepth,
        }
    }
}

impl HbaoSettings {
    /// Steps per side of the default's one slice (`AoQuality::BALANCED_STEPS` is this).
    pub(crate) const DEFAULT_STEPS: u32 = 8;

    /// The seed thesis's HBAO: gl_ssao's estimator, radius 2, bias 0.1, intensity 1.5, with
    /// gl_ssao's 8 directions x 4 steps.
    pub fn seed() -> Self {
        Self {
            estimator: HbaoEstimator::GlSsao,
            directions: 8,
            steps: 4,
            radius: 2.0,
            sine_bias: 0.1,
            intensity: 1.5,
            ..Self::default()
        }
    }

    /// The same settings with another estimator.
    pub fn with_estimator(self, estimator: HbaoEstimator) -> Self {
        Self { estimator, ..self }
    }

    /// The same settings with `directions` marched per pixel and `steps` per direction
    /// (clamped to their ranges when the camera runs them).
    pub fn with_counts(self, directions: u32, steps: u32) -> Self {
        Self {
            directions,
            steps,
            ..self
        }
    }

    /// Directions and steps of a preset. gl_ssao keeps the seed's counts; the horizon and
    /// cosine estimators spend more on steps than on directions: with the 4x4 tile's 16
    /// rotations each pixel's few slices become 16 times as many after the blur, while a
    /// horizon missed between two steps stays missed (measured on the report's scenes: 4
    /// directions x 8 steps is as accurate as 8 x 8, and clearly better than 6 x 6).
    pub fn counts_for(estimator: HbaoEstimator, preset: AoPreset) -> (u32, u32) {
        match (estimator, preset) {
            (HbaoEstimator::GlSsao, AoPreset::Low) => (4, 3),
            (HbaoEstimator::GlSsao, AoPreset::Medium) => (6, 4),
            (HbaoEstimator::GlSsao, AoPreset::High) => (8, 4),
            (_, AoPreset::Low) => (4, 4),
            (_, AoPreset::Medium) => (4, 8),
            (_, AoPreset::High) => (8, 12),
        }
    }

    pub(super) fn sanitized(&self, messages: &mut Vec<String>) -> Self {
        let d = Self::default();
        Self {
            estimator: self.estimator,
            directions: clamp_count(self.directions, ranges::DIRECTIONS, "directions", messages),
            steps: clamp_count(self.steps, ranges::STEPS, "steps", messages),
            radius: clamp_value(self.radius, d.radius, ranges::RADIUS, "radius", messages),
            sine_bias: clamp_value(
                self.sine_bias,
                d.sine_bias,
                ranges::SINE_BIAS,
                "sine_bias",
                messages,
            ),
            intensity: clamp_intensity(self.intensity, d.intensity, messages),
            max_screen_radius: clamp_value(
                self.max_screen_radius,
                d.max_screen_radius,
                ranges::MAX_SCREEN_RADIUS,
                "max_screen_radius",
                messages,
            ),
            normals: self.normals,
        }
    }
}

pub(super) fn kernel_size_for(preset: AoPreset) -> u32 {
    match preset {
        AoPreset::Low => 16,
        AoPreset::Medium => 32,
        AoPreset::High => 64,
    }
}

fn clamp_intensity(value: f32, default: f32, messages: &mut Vec<String>) -> f32 {
    clamp_value(value, default, ranges::INTENSITY, "intensity", messages)
}
