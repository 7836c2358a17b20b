//! Each view's bind groups: one per planned pass, the copy into an `AoOutputImage` and the
//! debug view.

use bevy::core_pipeline::prepass::ViewPrepassTextures;
use bevy::image::ToExtents;
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::texture::{CachedTexture, FallbackImage, GpuImage};
use bevy::render::view::ViewUniforms;

use crate::AoDebugView;
use crate::inspect::AoOutputImage;
use crate::render::ExtractedAo;
use crate::render::bindings::PassBinding;
use crate::render::plan::{AoTextureSlot, PassInput};
use crate::render::temporal::ViewAoHistory;

use super::pipelines::{AoPipelines, CopyBinding, ViewAoPipelines};
use super::textures::{ViewAoConstants, ViewAoTextures, texel_copy_at};

/// Bind groups of one view's passes.
#[derive(Component)]
pub struct ViewAoBindGroups {
    /// One per compute pass, in [`ViewAoPipelines::passes`] order.
    pub passes: Vec<BindGroup>,
    /// Present when the view has an [`AoOutputImage`] of the right size.
    pub copy_to_image: Option<CopyBinding>,
    /// Present when the view has [`AoDebugView`].
    pub debug_view: Option<BindGroup>,
}

pub(crate) fn prepare_ao_bind_groups(
    mut commands: Commands,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    pipeline_cache: Res<PipelineCache>,
    pipelines: Res<AoPipelines>,
    view_uniforms: Res<ViewUniforms>,
    images: Res<RenderAssets<GpuImage>>,
    fallback: Res<FallbackImage>,
    views: Query<(
        Entity,
        &ExtractedCamera,
        &ExtractedAo,
        &ViewAoTextures,
        &ViewAoConstants,
        &ViewPrepassTextures,
        Option<&AoOutputImage>,
        Has<AoDebugView>,
        &ViewAoPipelines,
        Option<&ViewAoHistory>,
    )>,
) {
    let Some(view_binding) = view_uniforms.uniforms.binding() else {
        return;
    };
    for (
        entity,
        camera,
        extracted,
        textures,
        constants,
        prepass,
        output_image,
        debug_view,
        view_pipelines,
        history,
    ) in &views
    {
        // Until every pass can run (pipelines compiling, a prepass texture not there yet) the
        // texture PBR reads holds 1: never zeroed, uninitialised or another setting's AO.
        let compiled = view_pipelines
            .passes
            .iter()
            .all(|p| pipeline_cache.get_compute_pipeline(p.id).is_some());
        let fill_if_not_run = |ran: bool| {
            if !ran {
                fill_with_unoccluded(&queue, &textures.output, camera, pipelines.ao_format);
            }
        };
        // Stale bind groups must not outlive a frame in which they cannot be rebuilt.
        let mut entity_commands = commands.entity(entity);
        let Some(depth) = prepass.depth_view() else {
            entity_commands.remove::<ViewAoBindGroups>();
            fill_if_not_run(false);
            continue;
        };
        let passes = extracted
            .plan
            .passes()
            .iter()
            .zip(&constants.buffers)
            .zip(&view_pipelines.passes)
            .map(|((planned, constants), pipeline)| {
                let history = history.map(ViewAoHistory::read_and_write);
                // None where a texture is not there yet (the normal or motion-vector prepass
                // being added to the camera, a history not yet allocated): the pass waits.
                let resource = |binding: PassBinding| -> Option<BindingResource> {
                    Some(match binding {
                        PassBinding::Depth => depth.into_binding(),
                        PassBinding::Input => match planned.input {
                            PassInput::Nothing => fallback.d2.texture_view.into_binding(),
                            PassInput::PrepassNormals => prepass.normal_view()?.into_binding(),
                            PassInput::Texture(slot) => textures.slot(slot)?.into_binding(),
                        },
                        PassBinding::Output => textures.slot(planned.output)?.into_binding(),
                        PassBinding::View => view_binding.clone(),
                        PassBinding::Constants => constants.as_ref()?.buffer.as_entire_binding(),
                        PassBinding::DepthPyramid | PassBinding::DepthPyramidAtlas => {
                            textures.slot(AoTextureSlot::DepthPyramid)?.into_binding()
                        }
                        PassBinding::BackFaceDepth => {
                            textures.back_faces.as_ref()?.default_view.into_binding()
                        }
                        PassBinding::MotionVectors => prepass.motion_vectors_view()?.into_binding(),
                        PassBinding::HistoryIn => history?.0.into_binding(),
                        PassBinding::HistoryOut | PassBinding::HistoryFrames => {
                            history?.1.into_binding()
                        }
                    })
                };
                let entries = planned
                    .key
                    .bindings()
                    .into_iter()
                    .map(|binding| {
                        Some(BindGroupEntry {
                            binding: binding.index(),
                            resource: resource(binding)?,
                        })
                    })
                    .collect::<Option<Vec<_>>>()?;
                let layout =
                    pipeline_cache.get_bind_group_layout(&pipelines.pass_layout(pipeline.key));
                Some(device.create_bind_group("bevy_ao_pass_bind_group", &layout, &entries))
            })
            .collect::<Option<Vec<_>>>();
        let Some(passes) = passes else {
            entity_commands.remove::<ViewAoBindGroups>();
            fill_if_not_run(false);
            continue;
        };
        fill_if_not_run(compiled);
        let output = &textures.output.default_view;
        let copy_to_image = output_image.and_then(|image| {
            pipelines.copy_binding(
                &device,
                &pipeline_cache,
                &images,
                camera,
                image,
                (depth, extracted.samples > 1),
                output,
                view_binding.clone(),
            )
        });
        let debug_view = debug_view.then(|| {
            device.create_bind_group(
                "bevy_ao_debug_view_bind_group",
                &pipeline_cache.get_bind_group_layout(&pipelines.debug_layout),
                &BindGroupEntries::single(output),
            )
        });
        entity_commands.insert(ViewAoBindGroups {
            passes,
            copy_to_image,
            debug_view,
        });
    }
}

/// Writes 1 (unoccluded) over a view's viewport in `texture`, from the CPU: it needs no pipeline,
/// so it works while every pipeline is still compiling.
fn fill_with_unoccluded(
    queue: &RenderQueue,
    texture: &CachedTexture,
    camera: &ExtractedCamera,
    format: TextureFormat,
) {
    let Some((origin, size)) = camera
        .viewport
        .as_ref()
        .map(|v| (v.physical_position, v.physical_size))
        .or_else(|| camera.physical_target_size.map(|size| (UVec2::ZERO, size)))
    else {
        return;
    };
    let one: &[u8] = match format {
        TextureFormat::R8Unorm => &[0xff],
        TextureFormat::R16Float => &[0x00, 0x3c],
        _ => &[0x00, 0x00, 0x80, 0x3f],
    };
    let data = one.repeat((size.x * size.y) as usize);
    queue.write_texture(
        texel_copy_at(&texture.texture, origin),
        &data,
        TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(size.x * one.len() as u32),
            rows_per_image: None,
        },
        size.to_extents(),
    );
}
