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
    /// After the history: the largest falloff a long history narrows the Gaussian to.
    max_falloff: f32,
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
            let min_sigma = AoBlur::HISTORY_MIN_SIGMA;
            Some(bytes(&BilateralConstants {
                radius: radius as i32,
                falloff: 1.0 / (2.0 * sigma * sigma),
                sharpness,
                max_falloff: 1.0 / (2.0 * min_sigma * min_sigma),
            }))
        }
        (AoPassKey::Temporal { frames, .. }, _, _) => Some(bytes(&TemporalConstants {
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

/// The Rust structs above and their WGSL twins are declared twice; these tests hold the two
/// declarations to one layout.
#[cfg(test)]
mod layout_tests {
    use super::*;

    /// Each member of the WGSL struct `name` in `source`: its name, byte offset and size, as
    /// naga lays it out for a uniform buffer.
    fn wgsl_members(source: &str, name: &str) -> (Vec<(String, usize, usize)>, usize) {
        let start = source
            .find(&format!("struct {name} {{"))
            .unwrap_or_else(|| panic!("no struct {name} in its shader"));
        let end = start + source[start..].find("\n}").expect("the struct ends") + 2;
        let module = naga::front::wgsl::parse_str(&source[start..end])
            .unwrap_or_else(|e| panic!("struct {name}: {e}"));
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .expect("the struct is a type");
        let naga::TypeInner::Struct { members, .. } = &ty.inner else {
            panic!("{name} is not a struct")
        };
        let members = members
            .iter()
            .map(|m| {
                let size = layouter[m.ty].size as usize;
                (m.name.clone().unwrap(), m.offset as usize, size)
            })
            .collect();
        (members, layouter[handle].size as usize)
    }

    /// The encoded Rust struct holds each field's bytes exactly where the WGSL struct reads the
    /// member of the same name, and both are the same size.
    fn assert_same_layout(source: &str, name: &str, encoded: &[u8], fields: &[(&str, Vec<u8>)]) {
        let (members, size) = wgsl_members(source, name);
        assert_eq!(encoded.len(), size, "{name}: Rust and WGSL sizes differ");
        let wgsl_names: Vec<&str> = members.iter().map(|m| m.0.as_str()).collect();
        let rust_names: Vec<&str> = fields.iter().map(|f| f.0).collect();
        assert_eq!(wgsl_names, rust_names, "{name}: members differ");
        for ((member, offset, size), (_, bytes)) in members.iter().zip(fields) {
            assert_eq!(size, &bytes.len(), "{name}.{member}: size");
            assert_eq!(
                &encoded[*offset..offset + size],
                &bytes[..],
                "{name}.{member}: the WGSL member reads another Rust field's bytes"
            );
        }
    }

    fn f32_bytes(values: &[f32]) -> Vec<u8> {
        values.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    /// Bug this catches: a field reordered, added or retyped in Rust and not in its shader
    /// (the GPU would then read, say, the radius as the bias, silently).
    #[test]
    fn constants_structs_match_their_wgsl_twins() {
        let hbao = HbaoConstants {
            radius: 1.0,
            radius_squared: 2.0,
            sine_bias: 3.0,
            gl_ssao_scale: 4.0,
            intensity: 5.0,
            pixels_per_metre: 6.0,
            max_radius_pixels: 7.0,
            thickness: 8.0,
        };
        assert_same_layout(
            include_str!("shaders/hbao.wgsl"),
            "HbaoConstants",
            &bytes(&hbao),
            &[
                ("radius", f32_bytes(&[1.0])),
                ("radius_squared", f32_bytes(&[2.0])),
                ("sine_bias", f32_bytes(&[3.0])),
                ("gl_ssao_scale", f32_bytes(&[4.0])),
                ("intensity", f32_bytes(&[5.0])),
                ("pixels_per_metre", f32_bytes(&[6.0])),
                ("max_radius_pixels", f32_bytes(&[7.0])),
                ("thickness", f32_bytes(&[8.0])),
            ],
        );

        let points: Vec<Vec4> = (0..MAX_KERNEL_SIZE)
            .map(|i| Vec4::new(i as f32, 0.5, -0.5, 1.0 + i as f32))
            .collect();
        let kernel = KernelConstants {
            kernel: points.clone().try_into().unwrap(),
            radius: 1.5,
            depth_bias: 2.5,
            intensity: 3.5,
        };
        let point_bytes: Vec<f32> = points.iter().flat_map(|p| p.to_array()).collect();
        assert_same_layout(
            include_str!("shaders/ssao.wgsl"),
            "KernelConstants",
            &bytes(&kernel),
            &[
                ("kernel", f32_bytes(&point_bytes)),
                ("radius", f32_bytes(&[1.5])),
                ("depth_bias", f32_bytes(&[2.5])),
                ("intensity", f32_bytes(&[3.5])),
            ],
        );

        let bilateral = BilateralConstants {
            radius: -3,
            falloff: 0.25,
            sharpness: 40.0,
            max_falloff: 2.5,
        };
        assert_same_layout(
            include_str!("shaders/blur_bilateral.wgsl"),
            "BilateralConstants",
            &bytes(&bilateral),
            &[
                ("radius", (-3i32).to_le_bytes().to_vec()),
                ("falloff", f32_bytes(&[0.25])),
                ("sharpness", f32_bytes(&[40.0])),
                ("max_falloff", f32_bytes(&[2.5])),
            ],
        );

        let matrix = Mat4::from_cols_array(&std::array::from_fn(|i| i as f32 + 0.5));
        let temporal = TemporalConstants {
            previous_view_from_view: matrix,
            max_frames: 16.0,
            history_valid: 7,
            clamp_margin: 0.05,
            plane_tolerance: 0.01,
        };
        assert_same_layout(
            include_str!("shaders/temporal.wgsl"),
            "TemporalConstants",
            &bytes(&temporal),
            &[
                (
                    "previous_view_from_view",
                    f32_bytes(&matrix.to_cols_array()),
                ),
                ("max_frames", f32_bytes(&[16.0])),
                ("history_valid", 7u32.to_le_bytes().to_vec()),
                ("clamp_margin", f32_bytes(&[0.05])),
                ("plane_tolerance", f32_bytes(&[0.01])),
            ],
        );
    }
}
