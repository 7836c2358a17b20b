//! The plan of a camera's compute passes: which passes run, in which order, what each reads and
//! writes. Pipelines, textures, bind groups, constants and timing spans are all derived from it,
//! so a new pass is one new entry here.

use bevy::math::UVec2;
use bevy::render::render_resource::TextureFormat;

use crate::pass::AoPass;
use crate::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoResolution, AoTemporal, AoThickness, HbaoEstimator,
    NormalSource,
};

/// The half-resolution grid of a viewport: half its size in each axis, rounded up (texel g
/// takes the depth of pixel 2g).
pub(crate) fn half_size(size: UVec2) -> UVec2 {
    (size + 1) / 2
}

/// Invocations per workgroup side of every compute pass.
pub(crate) const WORKGROUP_SIZE: u32 = 8;

/// Texels per side of the tiles whose 16 interleaved layers the AO passes take one workgroup
/// each (`surface_pixel_by_layer` in pass_bindings.wgsl): 4x4 layers of 8x8 invocations.
pub(crate) const INTERLEAVED_TILE: u32 = 4 * WORKGROUP_SIZE;

/// Workgroups a pass dispatches over a grid of `size` texels: one invocation per texel, or for
/// the passes that take the grid layer by layer, whole tiles (the last ones partly outside).
pub(crate) fn workgroups(key: AoPassKey, size: UVec2) -> UVec2 {
    match key.interleaved() {
        true => size.map(|n| n.div_ceil(INTERLEAVED_TILE) * (INTERLEAVED_TILE / WORKGROUP_SIZE)),
        false => texel_workgroups(size),
    }
}

/// Workgroups of one invocation per texel over a grid of `size` texels.
pub(crate) fn texel_workgroups(size: UVec2) -> UVec2 {
    size.map(|n| n.div_ceil(WORKGROUP_SIZE))
}

/// Levels of the depth pyramid: the depth buffer's mips 1 to 4 (mip 0 is the depth buffer
/// itself, which the passes read directly), as XeGTAO's five levels.
pub const DEPTH_PYRAMID_LEVELS: u32 = 4;

/// XeGTAO's `DepthMIPSamplingOffset`: a tap `D` pixels away reads depth mip `log2(D) - 3.3`, a
/// block about a tenth of its distance wide (`pyramid_mip` in pass_bindings.wgsl).
pub const DEPTH_MIP_OFFSET: f32 = 3.3;

/// Taps nearer than this many pixels read the depth buffer, farther ones the pyramid: where
/// the mip selection reaches mip 1, `exp2(1 + DEPTH_MIP_OFFSET)` to two decimals.
pub const PYRAMID_DISTANCE: f32 = 19.70;

/// Size of the pyramid's first level (the depth buffer's mip 1) for a render target: half the
/// target, rounded up, and at least 8 texels a side so that every level exists. Level l is this
/// size halved l times, rounding down.
pub(crate) fn depth_pyramid_size(target: UVec2) -> UVec2 {
    half_size(target).max(UVec2::splat(1 << (DEPTH_PYRAMID_LEVELS - 1)))
}

/// The pyramid's levels share one single-level texture, an atlas: level 0 at the origin, levels
/// 1 to 3 stacked in a column to its right. The passes read it at mip 0: lavapipe loads from a
/// per-pixel mip level of a mipmapped texture about 1.3 times slower than from mip 0 (HBAO at
/// 640x360). Origin and size of `level` for a first level of `base` texels
/// (`pyramid_level_origin` in `pass_bindings.wgsl`).
#[cfg(any(test, feature = "inspect"))]
pub(crate) fn depth_pyramid_level_rect(base: UVec2, level: u32) -> (UVec2, UVec2) {
    let size = base >> level;
    let origin = match level {
        0 => UVec2::ZERO,
        _ => UVec2::new(base.x, (1..level).map(|j| base.y >> j).sum()),
    };
    (origin, size)
}

/// Size of the pyramid's atlas: the first level and a column half its width.
pub(crate) fn depth_pyramid_atlas_size(target: UVec2) -> UVec2 {
    let base = depth_pyramid_size(target);
    UVec2::new(base.x + base.x / 2, base.y)
}

/// The first level's size recovered from the atlas's (`pyramid_base_size` in
/// `pass_bindings.wgsl` does the same): the inverse of [`depth_pyramid_atlas_size`].
#[cfg(any(test, feature = "inspect"))]
pub(crate) fn depth_pyramid_base_of_atlas(atlas: UVec2) -> UVec2 {
    UVec2::new((2 * atlas.x + 1) / 3, atlas.y)
}

/// Format of the depth pyramid's linear view depth: R32Float, measured. In R16Float (relative
/// error up to 2^-11) a tap D pixels away moves by up to 2^-11 f / D in elevation, f the pixels
/// per unit depth, which grows with resolution: on an open floor seen at 45 degrees from 3 m,
/// HBAO (bias 0.02) read 43 % of the pixels below 1 (min 0.995) at 1920x1080 and 72 % (min
/// 0.986) at 3840x2160 with an R16Float pyramid, none with R32Float.
pub(crate) const DEPTH_PYRAMID_FORMAT: TextureFormat = TextureFormat::R32Float;

/// Bytes of the depth pyramid's atlas for a render target.
pub(crate) fn depth_pyramid_bytes(target: UVec2) -> u64 {
    let texel_bytes = u64::from(DEPTH_PYRAMID_FORMAT.block_copy_size(None).unwrap_or(4));
    let atlas = depth_pyramid_atlas_size(target);
    u64::from(atlas.x) * u64::from(atlas.y) * texel_bytes
}

/// Format of the temporal history: one `u32` per AO texel packing the accumulated visibility
/// (12-bit unorm), the frames it averages (4 bits, 1 to 16; 0 where none) and the view depth of
/// the surface it saw (binary16) for the disocclusion test (`pack_history` in temporal.wgsl).
/// R32Uint is a storage format on every WebGPU device.
pub(crate) const HISTORY_FORMAT: TextureFormat = TextureFormat::R32Uint;

/// Format of the back-face depth ([`AoThickness::BackFaces`](crate::AoThickness)): the same
/// reversed-Z depth as Bevy's prepass (near / z in perspective) of the nearest back face in red
/// and its reciprocal for the farthest in green, both kept by max blending in a half-float
/// colour target (a depth buffer keeps one layer, in 4 bytes). A float's relative step is the
/// same at every distance, so the linear depth keeps it too (at most 2^-10 z: 3 mm at 3 m, 1 cm
/// at 10 m); Depth16Unorm would lose 15 cm at 10 m.
pub(crate) const BACK_FACE_DEPTH_FORMAT: TextureFormat = TextureFormat::Rg16Float;

/// Size of the back-face depth texture for a render target: the whole target at full
/// resolution; at half resolution the half-resolution grid from the corner and one texel more
/// each way, room for the quarter-texel shift of [`back_face_viewport`].
pub(crate) fn back_face_depth_size(target: UVec2, half_resolution: bool) -> UVec2 {
    match half_resolution {
        true => half_size(target) + 1,
        false => target,
    }
}

/// The back-face pass's viewport (x, y, width, height in texels) for a camera viewport at
/// `origin` of `size` pixels. At full resolution the camera's own. At half resolution half its
/// size, from a quarter texel past the corner: texel g's centre then sees through the centre of
/// pixel 2g, the grid pixel whose depth the AO pass reads (a layer rasterised between four
/// pixels gave a pole's edge pixels the back face of the wall behind it).
pub(crate) fn back_face_viewport(origin: UVec2, size: UVec2, half_resolution: bool) -> [f32; 4] {
    match half_resolution {
        true => [0.25, 0.25, size.x as f32 / 2.0, size.y as f32 / 2.0],
        false => [
            origin.x as f32,
            origin.y as f32,
            size.x as f32,
            size.y as f32,
        ],
    }
}

/// What the cosine estimator takes to lie behind a sample's front depth.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) enum ThicknessSource {
    /// Solid all the way back: the horizon.
    Infinite,
    /// A constant depth (in the pass's constants).
    Constant,
    /// The view's back-face depth texture, the constant where it holds none.
    BackFaces,
}

/// One of a view's textures. The AO slots are in the adapter's AO format: at full resolution
/// target-sized; at half resolution `Ao` and `Scratch` are half the target (indexed from the
/// viewport's corner) and `Full` is target-sized. The depth pyramid is an R32Float atlas of its
/// own size ([`depth_pyramid_atlas_size`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AoTextureSlot {
    /// The linear-depth pyramid's atlas ([`depth_pyramid_level_rect`]).
    DepthPyramid,
    /// Written by the AO pass.
    Ao,
    /// The blurs' other texture, allocated only when a planned pass uses it.
    Scratch,
    /// The upsample's full-resolution output (half-resolution plans only).
    Full,
}

/// What a pass reads through its input binding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PassInput {
    /// Nothing (a fallback texture is bound).
    Nothing,
    /// Bevy's normal prepass texture.
    PrepassNormals,
    /// One of the view's AO textures.
    Texture(AoTextureSlot),
}

/// What changes a compute pass's shader: the pass, its loop bounds and its normal source.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) enum AoPassKey {
    /// SSAO (`hemisphere` false) or SSAO+ (true) with `kernel_size` samples, far taps from the
    /// depth pyramid or not.
    Kernel {
        hemisphere: bool,
        kernel_size: u32,
        prepass_normals: bool,
        depth_pyramid: bool,
    },
    /// HBAO with an estimator and `directions` x `steps` samples, far taps from the depth
    /// pyramid or not.
    Hbao {
        estimator: HbaoEstimator,
        directions: u32,
        steps: u32,
        prepass_normals: bool,
        depth_pyramid: bool,
        thickness: ThicknessSource,
    },
    /// The box blur over one noise tile.
    BlurBox,
    /// One direction of the bilateral blur; `after_history`: it follows the temporal pass and
    /// narrows with each texel's history (binding 11).
    BlurBilateral {
        horizontal: bool,
        after_history: bool,
    },
    /// The joint bilateral upsample from half resolution.
    Upsample,
    /// The temporal accumulation: blends the AO into the reprojected history, whose sample
    /// sequence has `frames` strata; each frame weighted by the measure of the
    /// `weighted_slices` slices the AO pass marched (0: every frame alike).
    Temporal { frames: u32, weighted_slices: u32 },
    /// The depth pyramid's reduction of the depth buffer.
    DepthPyramid,
    /// The [`AoFloorPass`](crate::pass::AoFloorPass) benchmark.
    Floor,
}

impl AoPassKey {
    /// Whether the pass takes its grid layer by layer, tile by tile (the AO passes: neighbouring
    /// invocations share their noise and so march side by side).
    pub(crate) fn interleaved(self) -> bool {
        matches!(self, Self::Kernel { .. } | Self::Hbao { .. })
    }

    /// Whether the pass's shader reads a constants struct (binding 4).
    pub(crate) fn has_constants(self) -> bool {
        !matches!(
            self,
            Self::BlurBox | Self::Floor | Self::Upsample | Self::DepthPyramid
        )
    }

    /// Whether the pass reads the back-face depth (binding 7).
    pub(crate) fn reads_back_faces(self) -> bool {
        matches!(
            self,
            Self::Hbao {
                thickness: ThicknessSource::BackFaces,
                ..
            }
        )
    }

    /// Whether the pass reads this frame's history for its frame counts (binding 11): the
    /// bilateral blur after the history.
    pub(crate) fn reads_history_frames(self) -> bool {
        matches!(
            self,
            Self::BlurBilateral {
                after_history: true,
                ..
            }
        )
    }

    /// Whether the pass reads the depth pyramid (binding 5): an AO pass that asks for it.
    pub(crate) fn reads_depth_pyramid(self) -> bool {
        matches!(
            self,
            Self::Kernel {
                depth_pyramid: true,
                ..
            } | Self::Hbao {
                depth_pyramid: true,
                ..
            }
        )
    }
}

/// One planned compute pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PlannedPass {
    /// Which pass (its timing span and report name).
    pub pass: AoPass,
    /// Its pipeline's specialization.
    pub key: AoPassKey,
    /// What it reads.
    pub input: PassInput,
    /// What it writes.
    pub output: AoTextureSlot,
    /// Whether it runs on the half-resolution grid (one invocation per 2x2 pixels).
    pub half_resolution: bool,
}

/// A camera's compute passes, in the order they run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct PassPlan {
    passes: Vec<PlannedPass>,
    /// Whether the view renders its meshes' back faces (a raster pass before the compute
    /// passes, into the back-face depth texture).
    back_faces: bool,
}

impl PassPlan {
    /// The passes of sanitized settings: the AO pass, then zero to two blur passes, then at
    /// half resolution the upsample; or the floor pass alone (at full resolution).
    pub(crate) fn new(settings: &AmbientOcclusion, floor_only: bool) -> Self {
        use AoTextureSlot::{Ao, Full, Scratch};
        let AmbientOcclusion {
            algorithm, blur, ..
        } = settings;
        if floor_only {
            let floor = PlannedPass {
                pass: AoPass::Floor,
                key: AoPassKey::Floor,
                input: PassInput::Nothing,
                output: Ao,
                half_resolution: false,
            };
            return Self {
                passes: vec![floor],
                back_faces: false,
            };
        }
        let prepass = |normals: NormalSource| normals == NormalSource::Prepass;
        let (pass, key) = match *algorithm {
            AoAlgorithm::Ssao(s) => (
                AoPass::Ssao,
                AoPassKey::Kernel {
                    hemisphere: false,
                    kernel_size: s.kernel_size,
                    prepass_normals: false,
                    depth_pyramid: settings.depth_pyramid,
                },
            ),
            AoAlgorithm::SsaoPlus(s) => (
                AoPass::SsaoPlus,
                AoPassKey::Kernel {
                    hemisphere: true,
                    kernel_size: s.kernel_size,
                    prepass_normals: prepass(s.normals),
                    depth_pyramid: settings.depth_pyramid,
                },
            ),
            AoAlgorithm::Hbao(s) => (
                AoPass::Hbao,
                AoPassKey::Hbao {
                    estimator: s.estimator,
                    directions: s.directions,
                    steps: s.steps,
                    prepass_normals: prepass(s.normals),
                    depth_pyramid: settings.depth_pyramid,
                    thickness: match settings.thickness {
                        _ if !settings.reads_thickness() => ThicknessSource::Infinite,
                        AoThickness::BackFaces { .. } => ThicknessSource::BackFaces,
                        _ => ThicknessSource::Constant,
                    },
                },
            ),
        };
        let input = match algorithm.reads_prepass_normals() {
            true => PassInput::PrepassNormals,
            false => PassInput::Nothing,
        };
        let half_resolution = settings.resolution == AoResolution::Half;
        let mut passes = Vec::new();
        if key.reads_depth_pyramid() {
            // One invocation per texel of the first level: the depth buffer's half grid.
            passes.push(PlannedPass {
                pass: AoPass::DepthPyramid,
                key: AoPassKey::DepthPyramid,
                input: PassInput::Nothing,
                output: AoTextureSlot::DepthPyramid,
                half_resolution: true,
            });
        }
        passes.push(PlannedPass {
            pass,
            key,
            input,
            output: Ao,
            half_resolution,
        });
        let blur_pass = |pass, key, from, to| PlannedPass {
            pass,
            key,
            input: PassInput::Texture(from),
            output: to,
            half_resolution,
        };
        // Where the last pass wrote, and the other AO texture on the grid.
        let last_and_other = |passes: &[PlannedPass]| {
            let last = passes.last().map_or(Ao, |p| p.output);
            (last, if last == Ao { Scratch } else { Ao })
        };
        let history = match settings.temporal {
            AoTemporal::Accumulate { max_frames } => Some(max_frames),
            _ => None,
        };
        // The bilateral blur runs after the history and narrows where the history is long (a
        // texel just started over gets the whole blur, a converged one a light one); the box
        // blur, which cancels exactly one noise tile, runs before it.
        let blur_after_history = history.is_some() && matches!(blur, AoBlur::Bilateral { .. });
        let blur_passes = |passes: &mut Vec<PlannedPass>| match blur {
            AoBlur::None => {}
            AoBlur::Box4x4 => {
                let (last, other) = last_and_other(passes);
                passes.push(blur_pass(AoPass::BlurBox, AoPassKey::BlurBox, last, other))
            }
            AoBlur::Bilateral { .. } => {
                let (last, other) = last_and_other(passes);
                let key = |horizontal| AoPassKey::BlurBilateral {
                    horizontal,
                    after_history: blur_after_history,
                };
                passes.extend([
                    blur_pass(AoPass::BlurBilateralX, key(true), last, other),
                    blur_pass(AoPass::BlurBilateralY, key(false), other, last),
                ])
            }
        };
        if !blur_after_history {
            blur_passes(&mut passes);
        }
        if let Some(max_frames) = history {
            // The cosine estimator weights its slices by their measure; a history of unblurred
            // frames must weight each frame's few slices so too (blurred before the history, a
            // texel mixes its neighbours' slices).
            let weighted_slices = match key {
                AoPassKey::Hbao {
                    estimator: HbaoEstimator::Cosine,
                    directions,
                    ..
                } if *blur == AoBlur::None || blur_after_history => directions.div_ceil(2),
                _ => 0,
            };
            // On the AO's grid: at half resolution it costs a quarter of the texels.
            let (last, other) = last_and_other(&passes);
            passes.push(blur_pass(
                AoPass::Temporal,
                AoPassKey::Temporal {
                    frames: max_frames,
                    weighted_slices,
                },
                last,
                other,
            ));
            if blur_after_history {
                blur_passes(&mut passes);
            }
        }
        if half_resolution {
            let last = passes.last().map_or(Ao, |p| p.output);
            // One invocation per half-resolution texel, writing its 2x2 full-resolution pixels.
            passes.push(blur_pass(AoPass::Upsample, AoPassKey::Upsample, last, Full));
        }
        let back_faces = key.reads_back_faces();
        Self { passes, back_faces }
    }

    /// Whether the view renders its meshes' back faces into a depth texture before the compute
    /// passes (read by the AO pass).
    pub(crate) fn uses_back_faces(&self) -> bool {
        self.back_faces
    }

    /// The length of the temporal pass's sample sequence, `None` without a history: the AO
    /// pass then takes its noise from that sequence.
    pub(crate) fn history_frames(&self) -> Option<u32> {
        self.passes.iter().find_map(|p| match p.key {
            AoPassKey::Temporal { frames, .. } => Some(frames),
            _ => None,
        })
    }

    /// The passes, in order.
    pub(crate) fn passes(&self) -> &[PlannedPass] {
        &self.passes
    }

    /// The passes that compute and filter AO: every pass but the depth pyramid.
    #[cfg(test)]
    pub(crate) fn ao_passes(&self) -> &[PlannedPass] {
        let pyramid = usize::from(self.uses_depth_pyramid());
        &self.passes[pyramid..]
    }

    /// Whether a pass reads the depth pyramid (and the plan builds it first).
    pub(crate) fn uses_depth_pyramid(&self) -> bool {
        self.passes.first().map(|p| p.key) == Some(AoPassKey::DepthPyramid)
    }

    /// The texture the last pass writes: what PBR, the copy and the debug view read.
    pub(crate) fn output(&self) -> AoTextureSlot {
        self.passes.last().map_or(AoTextureSlot::Ao, |p| p.output)
    }

    /// Whether any pass needs the scratch texture.
    pub(crate) fn uses_scratch(&self) -> bool {
        self.passes.iter().any(|p| {
            p.output == AoTextureSlot::Scratch
                || p.input == PassInput::Texture(AoTextureSlot::Scratch)
        })
    }

    /// Whether the AO is computed at half resolution (and upsampled into `Full`).
    pub(crate) fn half_resolution(&self) -> bool {
        self.output() == AoTextureSlot::Full
    }

    /// The AO-format textures the plan allocates, each with whether it is half-resolution.
    pub(crate) fn textures(&self) -> Vec<(AoTextureSlot, bool)> {
        let half = self.half_resolution();
        let mut slots = vec![(AoTextureSlot::Ao, half)];
        slots.extend(
            self.uses_scratch()
                .then_some((AoTextureSlot::Scratch, half)),
        );
        slots.extend(half.then_some((AoTextureSlot::Full, false)));
        slots
    }

    /// Bytes of the plan's textures for a render target of `target` pixels, `texel_bytes` per
    /// AO texel: half-resolution textures cover half the target in each axis (rounded up), the
    /// others the whole target, whatever the viewport; the depth pyramid included.
    pub(crate) fn texture_bytes(&self, target: UVec2, texel_bytes: u64) -> u64 {
        let texels = |size: UVec2| u64::from(size.x) * u64::from(size.y);
        self.textures()
            .iter()
            .map(|&(_, half)| match half {
                true => texels(half_size(target)),
                false => texels(target),
            })
            .sum::<u64>()
            * texel_bytes
            + match self.uses_depth_pyramid() {
                true => depth_pyramid_bytes(target),
                false => 0,
            }
            + match self.history_frames() {
                // Two histories (last frame's, read; this frame's, written) on the AO's grid.
                Some(_) => {
                    let grid = match self.half_resolution() {
                        true => half_size(target),
                        false => target,
                    };
                    let texel = HISTORY_FORMAT.block_copy_size(None).unwrap_or(4);
                    2 * texels(grid) * u64::from(texel)
                }
                None => 0,
            }
            + match self.uses_back_faces() {
                true => {
                    let texel = BACK_FACE_DEPTH_FORMAT.block_copy_size(None).unwrap_or(4);
                    texels(back_face_depth_size(target, self.half_resolution())) * u64::from(texel)
                }
                false => 0,
            }
    }
}

#[cfg(test)]
mod tests;
