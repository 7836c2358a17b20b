//! Each view's AO textures (from the plan, through Bevy's texture cache) and its passes'
//! constants buffers.

use bevy::diagnostic::FrameCount;
use bevy::image::ToExtents;
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::texture::{CachedTexture, TextureCache};
use bevy::render::view::ExtractedView;

use crate::render::constants::{self, ConstantsBuffer, ViewGeometry};
use crate::render::plan::{
    AoTextureSlot, BACK_FACE_DEPTH_FORMAT, DEPTH_PYRAMID_FORMAT, back_face_depth_size,
    depth_pyramid_atlas_size,
};
use crate::render::temporal::{HistoryFrame, ViewAoHistory};
use crate::render::{AoRenderStats, ExtractedAo};

use super::pipelines::AoPipelines;

/// The AO textures of one view.
#[derive(Component)]
pub struct ViewAoTextures {
    /// Written by the AO pass (and by the bilateral blur's second direction).
    pub ao: CachedTexture,
    /// The blurs' other texture, only while the plan uses it.
    pub scratch: Option<CachedTexture>,
    /// The upsample's full-resolution output, only at half resolution.
    pub full: Option<CachedTexture>,
    /// The linear-depth pyramid, only while a planned pass reads it.
    pub depth_pyramid: Option<CachedTexture>,
    /// The nearest back faces' depth, only while the AO pass reads it.
    pub back_faces: Option<CachedTexture>,
    /// What PBR, the copy and the debug view read: where the plan's last pass wrote.
    pub output: CachedTexture,
}

impl ViewAoTextures {
    /// The view of the texture in `slot`, if the plan allocated it.
    pub(super) fn slot(&self, slot: AoTextureSlot) -> Option<&TextureView> {
        match slot {
            AoTextureSlot::Ao => Some(&self.ao.default_view),
            AoTextureSlot::Scratch => self.scratch.as_ref().map(|t| &t.default_view),
            AoTextureSlot::Full => self.full.as_ref().map(|t| &t.default_view),
            AoTextureSlot::DepthPyramid => self.depth_pyramid.as_ref().map(|t| &t.default_view),
        }
    }
}

/// Per-view constants, one entry per planned pass (`None` for passes without constants).
#[derive(Component, Default)]
pub struct ViewAoConstants {
    pub(super) buffers: Vec<Option<ConstantsBuffer>>,
}

pub(crate) fn prepare_ao_textures(
    mut commands: Commands,
    mut texture_cache: ResMut<TextureCache>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    pipelines: Res<AoPipelines>,
    mut stats: ResMut<AoRenderStats>,
    frame_count: Res<FrameCount>,
    mut views: Query<(
        Entity,
        &ExtractedCamera,
        &ExtractedView,
        &ExtractedAo,
        Option<&mut ViewAoConstants>,
        Option<&mut ViewAoHistory>,
    )>,
) {
    *stats = AoRenderStats::default();
    let texel_bytes = u64::from(pipelines.ao_format.block_copy_size(None).unwrap_or(4));
    for (entity, camera, view, extracted, constants, history) in &mut views {
        // Target-sized, like the prepass textures: PBR reads AO at framebuffer coordinates, and
        // a viewport's pixels sit at its offset inside the target.
        let Some(target) = camera.physical_target_size else {
            continue;
        };
        let plan = &extracted.plan;
        // Target-sized, like the prepass textures: PBR reads AO at framebuffer coordinates, and
        // a viewport's pixels sit at its offset inside the target. Half-resolution textures are
        // half the target, indexed from the viewport's corner (no other view reads them). Either
        // way a viewport that changes size keeps its textures.
        let mut texture = |label, size: UVec2, mip_level_count, format| {
            texture_cache.get(
                &device,
                TextureDescriptor {
                    label: Some(label),
                    size: size.to_extents(),
                    mip_level_count,
                    sample_count: 1,
                    dimension: TextureDimension::D2,
                    format,
                    // COPY_DST: filled with 1 from the CPU while the passes cannot run;
                    // COPY_SRC: read back by the test harness.
                    usage: TextureUsages::STORAGE_BINDING
                        | TextureUsages::TEXTURE_BINDING
                        | TextureUsages::COPY_DST
                        | TextureUsages::COPY_SRC,
                    view_formats: &[],
                },
            )
        };
        let half = plan.half_resolution();
        let ao_size = match half {
            true => crate::render::plan::half_size(target),
            false => target,
        };
        let format = pipelines.ao_format;
        let ao = texture("bevy_ao_texture", ao_size, 1, format);
        let scratch = plan
            .uses_scratch()
            .then(|| texture("bevy_ao_blur_texture", ao_size, 1, format));
        let full = half.then(|| texture("bevy_ao_full_resolution_texture", target, 1, format));
        let depth_pyramid = plan.uses_depth_pyramid().then(|| {
            let size = depth_pyramid_atlas_size(target);
            texture("bevy_ao_depth_pyramid", size, 1, DEPTH_PYRAMID_FORMAT)
        });
        let back_faces = plan.uses_back_faces().then(|| {
            texture_cache.get(
                &device,
                TextureDescriptor {
                    label: Some("bevy_ao_back_face_depth"),
                    size: back_face_depth_size(target, half).to_extents(),
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: TextureDimension::D2,
                    format: BACK_FACE_DEPTH_FORMAT,
                    // COPY_SRC: read back by the test harness.
                    usage: TextureUsages::RENDER_ATTACHMENT
                        | TextureUsages::TEXTURE_BINDING
                        | TextureUsages::COPY_SRC,
                    view_formats: &[],
                },
            )
        });
        let output = match plan.output() {
            AoTextureSlot::Ao => &ao,
            AoTextureSlot::Scratch => scratch.as_ref().unwrap_or(&ao),
            AoTextureSlot::Full => full.as_ref().unwrap_or(&ao),
            // Never a plan's output: the pyramid is read by the AO pass, not by PBR.
            AoTextureSlot::DepthPyramid => &ao,
        }
        .clone();
        stats.views += 1;
        stats.ao_texture_bytes += plan.texture_bytes(target, texel_bytes);

        let (previous_view_from_view, history_valid) = match plan.history_frames() {
            Some(_) => {
                let frame = HistoryFrame {
                    world_from_view: view.world_from_view.to_matrix(),
                    clip_from_view: view.clip_from_view,
                    viewport: view.viewport,
                    settings: extracted.clone(),
                };
                match history {
                    Some(mut history) if history.size() == ao_size => {
                        history.begin_frame(frame_count.0, frame)
                    }
                    // New, or resized with the target: zeroed textures, no history.
                    _ => {
                        let mut history = ViewAoHistory::new(&device, ao_size);
                        let started = history.begin_frame(frame_count.0, frame);
                        commands.entity(entity).insert(history);
                        started
                    }
                }
            }
            None => {
                if history.is_some() {
                    commands.entity(entity).remove::<ViewAoHistory>();
                }
                (Mat4::IDENTITY, false)
            }
        };
        let geometry = ViewGeometry {
            clip_from_view: view.clip_from_view,
            height: view.viewport.w as f32,
            previous_view_from_view,
            history_valid,
        };
        let mut previous = constants
            .map(|mut c| std::mem::take(&mut c.buffers))
            .unwrap_or_default()
            .into_iter();
        let buffers = plan
            .passes()
            .iter()
            .map(|planned| {
                let old = previous.next().flatten();
                constants::encode(
                    planned,
                    (&extracted.algorithm, &extracted.blur, extracted.thickness),
                    geometry,
                )
                .map(|bytes| ConstantsBuffer::update(old, bytes, &device, &queue))
            })
            .collect();
        commands.entity(entity).insert((
            ViewAoTextures {
                ao,
                scratch,
                full,
                depth_pyramid,
                back_faces,
                output,
            },
            ViewAoConstants { buffers },
        ));
    }
}

/// A copy to or from `texture`'s mip 0, starting at texel `origin`.
pub(crate) fn texel_copy_at(texture: &Texture, origin: UVec2) -> TexelCopyTextureInfo<'_> {
    TexelCopyTextureInfo {
        texture,
        mip_level: 0,
        origin: Origin3d {
            x: origin.x,
            y: origin.y,
            z: 0,
        },
        aspect: TextureAspect::All,
    }
}
