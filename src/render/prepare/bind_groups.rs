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
use crate::render::plan::{AoPassKey, AoTextureSlot, PassInput};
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
                let input = match planned.input {
                    PassInput::Nothing => Some(&fallback.d2.texture_view),
                    // None while the normal prepass is being added to the camera.
                    PassInput::PrepassNormals => prepass.normal_view(),
                    PassInput::Texture(slot) => textures.slot(slot),
                }?;
                let view = view_binding.clone();
                let layout =
                    pipeline_cache.get_bind_group_layout(&pipelines.pass_layout(pipeline.key));
                if let AoPassKey::Temporal { .. } = planned.key {
                    let (read, write) = history?.read_and_write();
                    return Some(device.create_bind_group(
                        "bevy_ao_temporal_bind_group",
                        &layout,
                        &BindGroupEntries::with_indices((
                            (0, depth),
                            (1, input),
                            (2, textures.slot(planned.output)?),
                            (3, view),
                            (4, constants.as_ref()?.buffer.as_entire_binding()),
                            // None while the motion-vector prepass is being added.
                            (8, prepass.motion_vectors_view()?),
                            (9, read),
                            (10, write),
                        )),
                    ));
                }
                if planned.key == AoPassKey::DepthPyramid {
                    let pyramid = textures.slot(AoTextureSlot::DepthPyramid)?;
                    return Some(device.create_bind_group(
                        "bevy_ao_depth_pyramid_bind_group",
                        &layout,
                        &BindGroupEntries::with_indices(((0, depth), (3, view), (6, pyramid))),
                    ));
                }
                let output = textures.slot(planned.output)?;
                // Cut off after the constants for the passes that do not read the pyramid.
                let (pyramid, count) = match planned.key.reads_depth_pyramid() {
                    true => (textures.slot(AoTextureSlot::DepthPyramid)?, 6),
                    false => (&fallback.d2.texture_view, 5),
                };
                Some(match constants {
                    Some(constants) => {
                        let mut entries = BindGroupEntries::sequential((
                            depth,
                            input,
                            output,
                            view,
                            constants.buffer.as_entire_binding(),
                            pyramid,
                        ))[..count]
                            .to_vec();
                        if planned.key.reads_back_faces() {
                            let back_faces = textures.back_faces.as_ref()?;
                            entries.push(BindGroupEntry {
                                binding: 7,
                                resource: BindingResource::TextureView(&back_faces.default_view),
                            });
                        }
                        device.create_bind_group("bevy_ao_pass_bind_group", &layout, &entries)
                    }
                    None => device.create_bind_group(
                        "bevy_ao_pass_bind_group",
                        &layout,
                        &BindGroupEntries::sequential((depth, input, output, view)),
                    ),
                })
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
