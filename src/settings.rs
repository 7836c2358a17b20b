//! The public, main-world settings: which algorithm a camera runs and with which parameters.
//!
//! One [`AmbientOcclusion`] component per camera holds exactly one [`AoAlgorithm`], so a camera
//! can never run two algorithms at once, and switching algorithm at run time means assigning a
//! new enum value to one field.

use bevy::core_pipeline::prepass::DepthPrepass;
use bevy::prelude::*;
use bevy::render::extract_component::ExtractComponent;

/// Largest kernel (sample) count any algorithm accepts; larger requests are clamped.
pub const MAX_KERNEL_SIZE: u32 = 256;
/// Smallest world-space radius accepted; smaller (or zero) radii are clamped to it.
pub const MIN_RADIUS: f32 = 1.0e-4;
/// Largest world-space radius accepted; larger radii are clamped to it.
pub const MAX_RADIUS: f32 = 1.0e4;
/// Largest intensity exponent accepted.
pub const MAX_INTENSITY: f32 = 16.0;

/// Screen-space ambient occlusion for a 3D camera, computed by this crate's passes after the
/// depth prepass and applied by Bevy's PBR lighting to indirect (ambient and environment) light.
///
/// Requires [`AmbientOcclusionPlugin`](crate::AmbientOcclusionPlugin). The camera must use
/// `Msaa::Off`; with MSAA the camera renders without AO and one warning is logged.
///
/// Requires a depth prepass. A normal prepass is added only while the chosen algorithm reads
/// prepass normals (see [`AoAlgorithm::reads_prepass_normals`]).
#[derive(Component, Reflect, Clone, Debug, PartialEq, Default)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
#[require(DepthPrepass)]
pub struct AmbientOcclusion {
    /// The algorithm and its parameters.
    pub algorithm: AoAlgorithm,
}

impl AmbientOcclusion {
    /// Full-sphere SSAO with the given settings.
    pub fn ssao(settings: SsaoSettings) -> Self {
        Self {
            algorithm: AoAlgorithm::Ssao(settings),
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
        }
    }

    /// Whether the algorithm reads Bevy's normal prepass (the plugin then adds `NormalPrepass`
    /// to the camera, and removes it again when an algorithm that doesn't is chosen).
    pub fn reads_prepass_normals(&self) -> bool {
        match self {
            Self::Ssao(_) => false,
        }
    }

    /// A copy with every parameter in its valid range, and one message per clamped parameter.
    pub fn sanitized(&self) -> (Self, Vec<String>) {
        match self {
            Self::Ssao(settings) => {
                let (settings, messages) = settings.sanitized();
                (Self::Ssao(settings), messages)
            }
        }
    }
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
    /// A copy with every parameter in its valid range, and one message per clamped parameter.
    pub fn sanitized(&self) -> (Self, Vec<String>) {
        let defaults = Self::default();
        let mut messages = Vec::new();
        let kernel_size = clamp_count(self.kernel_size, "kernel_size", &mut messages);
        let radius = clamp_value(
            self.radius,
            defaults.radius,
            MIN_RADIUS,
            MAX_RADIUS,
            "radius",
            &mut messages,
        );
        let bias = clamp_value(self.bias, defaults.bias, 0.0, radius, "bias", &mut messages);
        let intensity = clamp_value(
            self.intensity,
            defaults.intensity,
            0.0,
            MAX_INTENSITY,
            "intensity",
            &mut messages,
        );
        (
            Self {
                kernel_size,
                radius,
                bias,
                intensity,
            },
            messages,
        )
    }
}

fn clamp_count(value: u32, name: &str, messages: &mut Vec<String>) -> u32 {
    let clamped = value.clamp(1, MAX_KERNEL_SIZE);
    if clamped != value {
        messages.push(format!(
            "{name} = {value} is outside 1..={MAX_KERNEL_SIZE}; using {clamped}"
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

/// Copies the camera's AO texture, as `f32` visibility, into this image every frame, for
/// readback (tests, tools) or for display. Create the image with [`AoOutputImage::new_image`];
/// its size must equal the camera's physical viewport size.
#[derive(Component, ExtractComponent, Reflect, Clone, Debug, PartialEq)]
#[reflect(Component, Debug, PartialEq, Clone)]
pub struct AoOutputImage(pub Handle<Image>);

impl AoOutputImage {
    /// An `R32Float` image of the given size that the AO copy pass can write and that
    /// `bevy::render::gpu_readback::Readback::texture` can read.
    pub fn new_image(width: u32, height: u32) -> Image {
        use bevy::asset::RenderAssetUsages;
        use bevy::render::render_resource::{
            Extent3d, TextureDimension, TextureFormat, TextureUsages,
        };
        let mut image = Image::new_fill(
            Extent3d {
                width: width.max(1),
                height: height.max(1),
                depth_or_array_layers: 1,
            },
            TextureDimension::D2,
            &1.0f32.to_le_bytes(),
            TextureFormat::R32Float,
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
        assert!(s.sanitized().1.is_empty(), "defaults must be valid");
    }

    #[test]
    fn bad_values_are_clamped_with_one_message_each() {
        let bad = SsaoSettings {
            kernel_size: 0,
            radius: f32::NAN,
            bias: -1.0,
            intensity: f32::INFINITY,
        };
        let (s, messages) = bad.sanitized();
        assert_eq!(s.kernel_size, 1);
        assert_eq!(s.radius, 0.5);
        assert_eq!(s.bias, 0.0);
        assert_eq!(s.intensity, MAX_INTENSITY);
        assert_eq!(messages.len(), 4, "{messages:?}");
    }

    #[test]
    fn radius_extremes_are_clamped_and_bias_follows_radius() {
        let (s, _) = SsaoSettings {
            radius: 0.0,
            ..default()
        }
        .sanitized();
        assert_eq!(s.radius, MIN_RADIUS);
        assert!(s.bias <= s.radius);
        let (s, m) = SsaoSettings {
            radius: 1.0e6,
            kernel_size: 10_000,
            ..default()
        }
        .sanitized();
        assert_eq!((s.radius, s.kernel_size), (MAX_RADIUS, MAX_KERNEL_SIZE));
        assert_eq!(m.len(), 2);
    }
}
