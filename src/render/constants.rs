//! Each pass's own GPU constants, built on the CPU once per view (as XeGTAO's
//! `GTAOUpdateConstants`): every field means one thing, in the unit its shader uses, and what
//! depends only on the view and the settings is not recomputed in every pixel.

use bevy::math::{Mat4, Vec4};
use bevy::render::render_resource::encase::UniformBuffer as EncaseBuffer;
use bevy::render::render_resource::encase::internal::WriteInto;
use bevy::render::render_resource::{Buffer, BufferDescriptor, BufferUsages, ShaderType};
use bevy::render::renderer::{RenderDevice, RenderQueue};

use super::plan::{AoPassKey, PlannedPass};
use crate::{AoAlgorithm, AoBlur, AoTemporal, AoThickness, MAX_KERNEL_SIZE, kernel};

/// `KernelConstants` in `ssao.wgsl`: SSAO and SSAO+.
#[derive(ShaderType)]
pub(crate) struct KernelConstants {
    /// xyz: kernel point (SSAO: unit ball; SSAO+: unit hemisphere around +z); w: its length,
    /// which grows with the index (the depth pyramid's split into near and far taps).
    kernel: [Vec4; MAX_KERNEL_SIZE as usize],
    /// Radius of the kernel in metres.
    radius: f32,
    /// How far (metres) a sample must lie behind the depth buffer to count as occluded.
    depth_bias: f32,
    /// Exponent applied to the visibility.
    intensity: f32,
}

/// `HbaoConstants` in `hbao.wgsl`.
#[derive(ShaderType)]
pub(crate) struct HbaoConstants {
    /// Radius in metres, and its square.
    radius: f32,
    radius_squared: f32,
    /// The sine of the smallest elevation above the tangent plane that occludes (N·V bias).
    sine_bias: f32,
    /// gl_ssao's normalisation of the biased sines, `1 / (1 - sine_bias)`.
    gl_ssao_scale: f32,
    /// Exponent applied to the visibility.
    intensity: f32,
    /// Pixels per metre at view depth 1 (perspective) or at any depth (orthographic).
    pixels_per_metre: f32,
    /// Largest screen radius in pixels (`max_screen_radius` x viewport height).
    max_radius_pixels: f32,
    /// View depth (metres) of solid behind a sample's front depth, where the pass reads a
    /// constant thickness (or a back-face depth is missing); unused for infinite thickness.
    thickness: f32,
}

/// `BilateralConstants` in `blur_bilateral.wgsl`.
#[derive(ShaderType)]
pub(crate) struct BilateralConstants {
    /// Half-width in texels of the AO's grid (the setting's pixels, halved at half resolution).
    radius: i32,
    /// gl_ssao's Gaussian: weight `exp2(-r^2 falloff)`, sigma `(radius + 1) / 2`.
    falloff: f32,
    /// Weight `exp2(-(sharpness * depth difference / centre depth)^2)`.
    sharpness: f32,
}

/// `TemporalConstants` in `temporal.wgsl`.
#[derive(ShaderType)]
pub(crate) struct TemporalConstants {
    /// A view-space point of this frame in last frame's view space (a static world).
    previous_view_from_view: Mat4,
    /// The most frames the history averages.
    max_frames: f32,
    /// 0 on a camera's first frame and after a cut.
    history_valid: u32,
    /// How far the history may lie outside this frame's 3x3 neighbourhood.
    clamp_margin: f32,
    /// The largest distance from the surface's plane, over view depth, of a kept history tap.
    plane_tolerance: f32,
}

/// What a view's constants depend on besides the settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ViewGeometry {
    /// The view's projection.
    pub clip_from_view: Mat4,
    /// Viewport height in physical pixels.
    pub height: f32,
    /// This frame's view space to last frame's (identity without a history).
    pub previous_view_from_view: Mat4,
    /// Whether the history may be read this frame (see `ViewAoHistory`).
    pub history_valid: bool,
}

/// The bytes of a pass's constants, or `None` for a pass without any.
pub(crate) fn encode(
    planned: &PlannedPass,
    (algorithm, blur, thickness): (&AoAlgorithm, &AoBlur, AoThickness),
    view: ViewGeometry,
) -> Option<Vec<u8>> {
    match (planned.key, algorithm, *blur) {
        (AoPassKey::Kernel { .. }, _, _) => Some(bytes(&kernel_constants(algorithm))),
        (AoPassKey::Hbao { .. }, AoAlgorithm::Hbao(s), _) => {
            let sine_bias = s.sine_bias;
            Some(bytes(&HbaoConstants {
                radius: s.radius,
                radius_squared: s.radius * s.radius,
                sine_bias,
                gl_ssao_scale: 1.0 / (1.0 - sine_bias),
                intensity: s.intensity,
                pixels_per_metre: 0.5 * view.height * view.clip_from_view.y_axis.y,
                max_radius_pixels: s.max_screen_radius * view.height,
                // Finite for every source that reads it (sanitized into range).
                thickness: thickness.metres().min(*crate::ranges::THICKNESS.end()),
            }))
        }
        (AoPassKey::BlurBilateral { .. }, _, AoBlur::Bilateral { radius, sharpness }) => {
            // The radius is in pixels: on the half-resolution grid, half as many texels.
            let radius = match planned.half_resolution {
                true => radius.div_ceil(2),
                false => radius,
            };
            let sigma = (radius as f32 + 1.0) * 0.5;
            Some(bytes(&BilateralConstants {
                radius: radius as i32,
                falloff: 1.0 / (2.0 * sigma * sigma),
                sharpness,
            }))
        }
        (AoPassKey::Temporal { frames }, _, _) => Some(bytes(&TemporalConstants {
            previous_view_from_view: view.previous_view_from_view,
            max_frames: frames as f32,
            history_valid: u32::from(view.history_valid),
            clamp_margin: AoTemporal::CLAMP_MARGIN,
            plane_tolerance: AoTemporal::PLANE_TOLERANCE,
        })),
        _ => None,
    }
}

fn kernel_constants(algorithm: &AoAlgorithm) -> KernelConstants {
    let (points, radius, depth_bias, intensity) = match algorithm {
        AoAlgorithm::Ssao(s) => (
            kernel::sphere_kernel(s.kernel_size as usize),
            s.radius,
            s.depth_bias,
            s.intensity,
        ),
        AoAlgorithm::SsaoPlus(s) => (
            kernel::hemisphere_kernel(s.kernel_size as usize),
            s.radius,
            s.depth_bias,
            s.intensity,
        ),
        AoAlgorithm::Hbao(_) => (Vec::new(), 0.0, 0.0, 1.0),
    };
    let mut kernel = [Vec4::ZERO; MAX_KERNEL_SIZE as usize];
    for (slot, point) in kernel.iter_mut().zip(points) {
        *slot = point.extend(point.length());
    }
    KernelConstants {
        kernel,
        radius,
        depth_bias,
        intensity,
    }
}

fn bytes<T: ShaderType + WriteInto>(value: &T) -> Vec<u8> {
    let mut buffer = EncaseBuffer::new(Vec::new());
    buffer
        .write(value)
        .expect("a constants struct always encodes into a Vec");
    buffer.into_inner()
}

/// A pass's uniform buffer, written only when its bytes change.
pub(crate) struct ConstantsBuffer {
    /// The GPU buffer bound at binding 4.
    pub buffer: Buffer,
    bytes: Vec<u8>,
}

impl ConstantsBuffer {
    /// Reuses `previous` when it has the same size, writing it only if the bytes differ.
    pub(crate) fn update(
        previous: Option<ConstantsBuffer>,
        bytes: Vec<u8>,
        device: &RenderDevice,
        queue: &RenderQueue,
    ) -> Self {
        match previous {
            Some(previous) if previous.bytes == bytes => previous,
            Some(previous) if previous.bytes.len() == bytes.len() => {
                queue.write_buffer(&previous.buffer, 0, &bytes);
                Self {
                    buffer: previous.buffer,
                    bytes,
                }
            }
            _ => {
                let buffer = device.create_buffer(&BufferDescriptor {
                    label: Some("bevy_ao_pass_constants"),
                    size: bytes.len() as u64,
                    usage: BufferUsages::UNIFORM | BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                queue.write_buffer(&buffer, 0, &bytes);
                Self { buffer, bytes }
            }
        }
    }
}
