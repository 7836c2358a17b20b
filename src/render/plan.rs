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
pub(crate) const DEPTH_PYRAMID_LEVELS: u32 = 4;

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

/// Size of the back-face depth texture for a render target: the AO's grid, the whole target at
/// full resolution, half of it at half resolution (rendered from the corner, as the other
/// half-resolution textures).
pub(crate) fn back_face_depth_size(target: UVec2, half_resolution: bool) -> UVec2 {
    match half_resolution {
        true => half_size(target),
        false => target,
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
    /// One direction of the bilateral blur.
    BlurBilateral { horizontal: bool },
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
        match blur {
            AoBlur::None => {}
            AoBlur::Box4x4 => {
                passes.push(blur_pass(AoPass::BlurBox, AoPassKey::BlurBox, Ao, Scratch))
            }
            AoBlur::Bilateral { .. } => passes.extend([
                blur_pass(
                    AoPass::BlurBilateralX,
                    AoPassKey::BlurBilateral { horizontal: true },
                    Ao,
                    Scratch,
                ),
                blur_pass(
                    AoPass::BlurBilateralY,
                    AoPassKey::BlurBilateral { horizontal: false },
                    Scratch,
                    Ao,
                ),
            ]),
        }
        if let AoTemporal::Accumulate { max_frames } = settings.temporal {
            // The cosine estimator weights its slices by their measure; unblurred, each frame's
            // few slices must be weighted so too (blurred, a texel mixes its neighbours' slices).
            let weighted_slices = match key {
                AoPassKey::Hbao {
                    estimator: HbaoEstimator::Cosine,
                    directions,
                    ..
                } if *blur == AoBlur::None => directions.div_ceil(2),
                _ => 0,
            };
            // After the blur, on the AO's grid: the history keeps the spatially filtered AO, and
            // at half resolution it costs a quarter of the texels.
            let last = passes.last().map_or(Ao, |p| p.output);
            let other = match last {
                Ao => Scratch,
                _ => Ao,
            };
            passes.push(blur_pass(
                AoPass::Temporal,
                AoPassKey::Temporal {
                    frames: max_frames,
                    weighted_slices,
                },
                last,
                other,
            ));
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
mod tests {
    use super::*;
    use crate::{HbaoSettings, SsaoPlusSettings, SsaoSettings};

    fn plan(algorithm: AoAlgorithm, blur: AoBlur, floor_only: bool) -> PassPlan {
        let settings = AmbientOcclusion {
            algorithm,
            blur,
            resolution: AoResolution::Full,
            thickness: AoThickness::Infinite,
            depth_pyramid: false,
            temporal: AoTemporal::Off,
        };
        PassPlan::new(&settings, floor_only)
    }

    fn passes(plan: &PassPlan) -> Vec<AoPass> {
        plan.passes().iter().map(|p| p.pass).collect()
    }

    #[test]
    fn every_blur_reads_what_the_pass_before_wrote() {
        for algorithm in [
            AoAlgorithm::Ssao(SsaoSettings::default()),
            AoAlgorithm::SsaoPlus(SsaoPlusSettings::default()),
            AoAlgorithm::Hbao(HbaoSettings::default()),
        ] {
            for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
                let plan = plan(algorithm, blur, false);
                for pair in plan.ao_passes().windows(2) {
                    assert_eq!(pair[1].input, PassInput::Texture(pair[0].output));
                }
                assert_eq!(plan.uses_scratch(), blur != AoBlur::None);
                let reads_pyramid = plan.ao_passes()[0].key.reads_depth_pyramid();
                assert_eq!(plan.uses_depth_pyramid(), reads_pyramid);
                assert!(!reads_pyramid, "only when asked for");
                assert_eq!(plan.passes().len(), plan.ao_passes().len());
                let reads_normals = plan.ao_passes()[0].input == PassInput::PrepassNormals;
                assert_eq!(reads_normals, algorithm.reads_prepass_normals());
            }
        }
    }

    #[test]
    fn output_is_where_the_last_pass_wrote() {
        let ssao = AoAlgorithm::Ssao(SsaoSettings::default());
        let box_plan = plan(ssao, AoBlur::Box4x4, false);
        assert_eq!(box_plan.output(), AoTextureSlot::Scratch);
        assert_eq!(passes(&box_plan), [AoPass::Ssao, AoPass::BlurBox]);
        let bilateral = plan(ssao, AoBlur::bilateral(), false);
        assert_eq!(bilateral.output(), AoTextureSlot::Ao);
        assert_eq!(
            passes(&bilateral),
            [AoPass::Ssao, AoPass::BlurBilateralX, AoPass::BlurBilateralY]
        );
        let floor = plan(ssao, AoBlur::Box4x4, true);
        assert_eq!(passes(&floor), [AoPass::Floor]);
        assert_eq!(floor.textures(), [(AoTextureSlot::Ao, false)]);
    }

    #[test]
    fn half_resolution_ends_in_the_upsample_into_a_full_texture() {
        for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
            let settings = AmbientOcclusion::hbao(HbaoSettings::default())
                .with_blur(blur)
                .with_resolution(AoResolution::Half);
            let plan = PassPlan::new(&settings, false);
            let (upsample, rest) = plan.ao_passes().split_last().unwrap();
            assert_eq!(upsample.pass, AoPass::Upsample);
            // The upsample too runs on the half grid: each texel writes its 2x2 pixels.
            assert!(plan.ao_passes().iter().all(|p| p.half_resolution));
            assert_eq!(
                upsample.input,
                PassInput::Texture(rest.last().unwrap().output)
            );
            assert_eq!(plan.output(), AoTextureSlot::Full);
            for pair in plan.ao_passes().windows(2) {
                assert_eq!(pair[1].input, PassInput::Texture(pair[0].output));
            }
        }
    }

    #[test]
    fn texture_bytes_count_half_textures_at_a_quarter_of_the_target() {
        let half =
            AmbientOcclusion::ssao(SsaoSettings::default()).with_resolution(AoResolution::Half);
        let plan = PassPlan::new(&half, false);
        // Ao and Scratch 1281/2 x 721/2 rounded up (641 x 361), Full the 1281 x 721 target.
        let bytes = plan.texture_bytes(UVec2::new(1281, 721), 2);
        assert_eq!(bytes, (2 * 641 * 361 + 1281 * 721) * 2);
        let full = PassPlan::new(&AmbientOcclusion::ssao(SsaoSettings::default()), false);
        assert_eq!(
            full.texture_bytes(UVec2::new(1281, 721), 2),
            2 * 1281 * 721 * 2
        );
    }

    #[test]
    fn the_depth_pyramid_has_four_levels_from_half_the_target() {
        // Levels 641 x 361, 320 x 180, 160 x 90, 80 x 45 in a 961 x 361 atlas of R32Float.
        let texels = 961 * 361;
        assert_eq!(depth_pyramid_bytes(UVec2::new(1281, 721)), texels * 4);
        // A 1 x 1 target still gets every level: 8 x 8 down to 1 x 1, in 12 x 8.
        assert_eq!(depth_pyramid_bytes(UVec2::ONE), 12 * 8 * 4);
        // Every algorithm reads it when asked: the pyramid pass first, then the AO pass.
        for (settings, pass) in [
            (
                AmbientOcclusion::ssao(SsaoSettings::default()),
                AoPass::Ssao,
            ),
            (
                AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
                AoPass::SsaoPlus,
            ),
            (
                AmbientOcclusion::hbao(HbaoSettings::default()),
                AoPass::Hbao,
            ),
        ] {
            let plan = PassPlan::new(&settings.with_depth_pyramid(true), false);
            assert_eq!(passes(&plan)[..2], [AoPass::DepthPyramid, pass]);
            assert!(plan.passes()[1].key.reads_depth_pyramid());
            assert_eq!(
                plan.texture_bytes(UVec2::new(1281, 721), 2),
                2 * 1281 * 721 * 2 + texels * 4
            );
        }
    }

    /// Back faces are planned for HBAO's cosine estimator under `BackFaces` only, and counted
    /// at the AO's grid: 4 bytes (two layers) per pixel at full resolution, per half-resolution
    /// texel at half.
    #[test]
    fn back_faces_only_where_read_and_counted_at_the_ao_grid() {
        let target = UVec2::new(1281, 721);
        let cosine = AmbientOcclusion::hbao(HbaoSettings::default()).with_blur(AoBlur::None);
        let plain = PassPlan::new(&cosine, false);
        for thickness in [AoThickness::Infinite, AoThickness::Constant(0.25)] {
            let plan = PassPlan::new(&cosine.with_thickness(thickness), false);
            assert!(!plan.uses_back_faces(), "{thickness:?}");
            assert_eq!(
                plan.texture_bytes(target, 2),
                plain.texture_bytes(target, 2)
            );
        }
        let back_faces = cosine.with_thickness(AoThickness::back_faces());
        let full = PassPlan::new(&back_faces, false);
        assert!(full.uses_back_faces());
        assert!(full.passes()[0].key.reads_back_faces());
        assert_eq!(
            full.texture_bytes(target, 2),
            plain.texture_bytes(target, 2) + 1281 * 721 * 4
        );
        let half = back_faces.with_resolution(AoResolution::Half);
        let half_plain = cosine.with_resolution(AoResolution::Half);
        assert_eq!(
            PassPlan::new(&half, false).texture_bytes(target, 2),
            PassPlan::new(&half_plain, false).texture_bytes(target, 2) + 641 * 361 * 4
        );
        // Sanitizing drops the thickness of the other estimators, so they plan none.
        let horizon = HbaoSettings::default().with_estimator(HbaoEstimator::Horizon);
        let horizon = AmbientOcclusion::hbao(horizon).with_thickness(AoThickness::back_faces());
        assert!(!PassPlan::new(&horizon.sanitized().0, false).uses_back_faces());
        assert!(!PassPlan::new(&horizon, false).uses_back_faces());
        assert!(
            !PassPlan::new(&back_faces, true).uses_back_faces(),
            "floor pass"
        );
    }

    /// The temporal pass runs after the blur on the AO's grid (before the upsample at half
    /// resolution), reads what the pass before it wrote into the other AO texture, and its two
    /// histories count at 4 bytes per AO texel.
    #[test]
    fn temporal_follows_the_blur_on_the_grid_and_counts_two_histories() {
        let target = UVec2::new(1281, 721);
        for half in [false, true] {
            for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
                let resolution = match half {
                    true => AoResolution::Half,
                    false => AoResolution::Full,
                };
                let plain = AmbientOcclusion::hbao(HbaoSettings::default())
                    .with_blur(blur)
                    .with_resolution(resolution);
                let temporal = plain.with_temporal(AoTemporal::Accumulate { max_frames: 8 });
                let (before, after) = (
                    PassPlan::new(&plain, false),
                    PassPlan::new(&temporal, false),
                );
                assert_eq!(before.history_frames(), None);
                assert_eq!(after.history_frames(), Some(8));
                let names = passes(&after);
                let at = names.iter().position(|&p| p == AoPass::Temporal).unwrap();
                // Everything before it is the plain plan's, up to (not including) the upsample.
                assert_eq!(names[..at], passes(&before)[..at]);
                assert_eq!(names.len(), passes(&before).len() + 1);
                let temporal_pass = after.passes()[at];
                assert_eq!(temporal_pass.half_resolution, half);
                assert_eq!(
                    temporal_pass.input,
                    PassInput::Texture(after.passes()[at - 1].output)
                );
                assert_ne!(
                    temporal_pass.input,
                    PassInput::Texture(temporal_pass.output)
                );
                if half {
                    assert_eq!(names.last(), Some(&AoPass::Upsample));
                } else {
                    assert_eq!(after.output(), temporal_pass.output);
                }
                let grid = match half {
                    true => 641 * 361,
                    false => 1281 * 721,
                };
                // Blur none now needs the scratch texture as the temporal pass's output.
                let scratch = match (blur, half) {
                    (AoBlur::None, true) => 641 * 361,
                    (AoBlur::None, false) => 1281 * 721,
                    _ => 0,
                };
                assert_eq!(
                    after.texture_bytes(target, 1),
                    before.texture_bytes(target, 1) + scratch + 2 * 4 * grid,
                    "{blur:?} half {half}"
                );
            }
        }
    }

    #[test]
    fn the_atlas_holds_every_level_apart() {
        for target in [
            UVec2::ONE,
            UVec2::new(17, 5),
            UVec2::new(1281, 721),
            UVec2::new(3840, 2160),
        ] {
            let (base, atlas) = (depth_pyramid_size(target), depth_pyramid_atlas_size(target));
            // The shader recovers the first level's size from the atlas's.
            assert_eq!(depth_pyramid_base_of_atlas(atlas), base);
            let rects: Vec<_> = (0..DEPTH_PYRAMID_LEVELS)
                .map(|level| depth_pyramid_level_rect(base, level))
                .collect();
            for (level, &(origin, size)) in rects.iter().enumerate() {
                assert_eq!(size, base >> level as u32);
                assert!(
                    size.cmpge(UVec2::ONE).all(),
                    "{target}: level {level} empty"
                );
                assert!(
                    (origin + size).cmple(atlas).all(),
                    "{target}: level {level} outside"
                );
                for &(other, other_size) in &rects[..level] {
                    let apart = (origin + size).cmple(other).any()
                        || (other + other_size).cmple(origin).any();
                    assert!(apart, "{target}: level {level} overlaps");
                }
            }
        }
    }

    /// Tiles per column strip in the order the AO passes take their tiles (`STRIP_TILES` in
    /// pass_bindings.wgsl): the workgroups in flight read a block of depth about this many
    /// tiles wide. Strips of 2, 8 and 16 tiles timed within 3 % of each other on lavapipe at
    /// 1920x1080; 8 keeps a GPU's thousand-odd workgroups in flight (60-odd tiles) in a
    /// near-square block.
    const STRIP_TILES: u32 = 8;

    /// The texel `surface_pixel_by_layer` (pass_bindings.wgsl) gives invocation `lane` of
    /// workgroup `group` in a dispatch of `groups` workgroups.
    fn layered_texel(group: UVec2, groups: UVec2, lane: UVec2) -> UVec2 {
        let index = group.y * groups.x + group.x;
        let (layer, tile_index) = (index % 16, index / 16);
        let tiles = groups / 4;
        let strip = tile_index / (STRIP_TILES * tiles.y);
        let in_strip = tile_index % (STRIP_TILES * tiles.y);
        let width = STRIP_TILES.min(tiles.x - strip * STRIP_TILES);
        let tile = UVec2::new(strip * STRIP_TILES + in_strip % width, in_strip / width);
        tile * INTERLEAVED_TILE + lane * 4 + UVec2::new(layer % 4, layer / 4)
    }

    #[test]
    fn shader_strip_width_is_the_plans() {
        let source = include_str!("shaders/pass_bindings.wgsl");
        let line = format!("const STRIP_TILES: u32 = {STRIP_TILES}u;");
        assert!(source.contains(&line), "pass_bindings.wgsl lacks `{line}`");
    }

    #[test]
    fn layered_dispatch_reaches_every_texel_once() {
        let hbao = AoPassKey::Hbao {
            estimator: crate::HbaoEstimator::Cosine,
            directions: 4,
            steps: 4,
            prepass_normals: false,
            depth_pyramid: false,
            thickness: ThicknessSource::Infinite,
        };
        // Sizes round, odd and below, at and above whole tiles, one strip and several with a
        // narrower last one (300: 10 tiles, 960: 30).
        for size in [
            (1, 1),
            (7, 3),
            (31, 33),
            (32, 32),
            (33, 65),
            (100, 17),
            (300, 100),
            (960, 540),
        ] {
            let size = UVec2::from(size);
            let groups = workgroups(hbao, size);
            let mut hits = vec![0u32; (size.x * size.y) as usize];
            for group in (0..groups.y).flat_map(|y| (0..groups.x).map(move |x| UVec2::new(x, y))) {
                for lane in (0..8).flat_map(|y| (0..8).map(move |x| UVec2::new(x, y))) {
                    let texel = layered_texel(group, groups, lane);
                    if texel.cmplt(size).all() {
                        hits[(texel.y * size.x + texel.x) as usize] += 1;
                    }
                }
            }
            assert!(
                hits.iter().all(|&h| h == 1),
                "{size}: a texel missed or repeated"
            );
        }
        // By linear index: a tile's 16 layers in a row, then the next tile across the strip,
        // and after `STRIP_TILES` tiles the strip's next row (960x540: 120x68 workgroups).
        let groups = workgroups(hbao, UVec2::new(960, 540));
        let tile_of = |index: u32| {
            let group = UVec2::new(index % groups.x, index / groups.x);
            layered_texel(group, groups, UVec2::ZERO) / INTERLEAVED_TILE
        };
        assert!((0..16).all(|i| tile_of(i) == UVec2::ZERO));
        assert_eq!(tile_of(16), UVec2::new(1, 0));
        assert_eq!(tile_of(16 * STRIP_TILES), UVec2::new(0, 1));
        assert_eq!(tile_of(16 * STRIP_TILES * 17), UVec2::new(STRIP_TILES, 0));
        // A workgroup's invocations share a layer: their texels agree modulo 4.
        let lanes: Vec<UVec2> = (0..8)
            .map(|x| layered_texel(UVec2::new(5, 2), groups, UVec2::new(x, x / 2)))
            .collect();
        assert!(lanes.iter().all(|t| *t % 4 == lanes[0] % 4));
        assert_eq!(
            workgroups(AoPassKey::BlurBox, UVec2::new(33, 8)),
            UVec2::new(5, 1)
        );
    }
}
