//! Pipelines, per-view textures, uniforms and bind groups.

use bevy::asset::load_embedded_asset;
use bevy::core_pipeline::FullscreenShader;
use bevy::core_pipeline::prepass::ViewPrepassTextures;
use bevy::image::ToExtents;
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::binding_types::{
    texture_2d, texture_depth_2d, texture_storage_2d, uniform_buffer,
};
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderAdapter, RenderDevice, RenderQueue};
use bevy::render::texture::{GpuImage, TextureCache};
use bevy::render::view::{ViewTarget, ViewUniform, ViewUniforms};
use bevy::shader::ShaderDefVal;

use super::{AoRenderStats, ExtractedAo, ViewAoTexture};
use crate::{AoAlgorithm, AoDebugView, AoOutputImage, MAX_KERNEL_SIZE, kernel};

/// Shader-side parameters of full-sphere SSAO; layout matches `SsaoParams` in `ssao.wgsl`.
#[derive(ShaderType, Clone)]
pub(crate) struct SsaoParams {
    kernel: [Vec4; MAX_KERNEL_SIZE as usize],
    radius: f32,
    bias: f32,
    intensity: f32,
}

impl SsaoParams {
    fn new(settings: &crate::SsaoSettings) -> Self {
        let mut kernel = [Vec4::ZERO; MAX_KERNEL_SIZE as usize];
        for (slot, point) in kernel
            .iter_mut()
            .zip(kernel::sphere_kernel(settings.kernel_size as usize))
        {
            *slot = point.extend(0.0);
        }
        Self {
            kernel,
            radius: settings.radius,
            bias: settings.bias,
            intensity: settings.intensity,
        }
    }
}

/// Half-float AO where the adapter can write it from a compute shader (half the bandwidth; 11
/// mantissa bits are ample for visibility), else single float.
fn ao_texture_format(adapter: &RenderAdapter) -> TextureFormat {
    let r16_storage = adapter
        .get_texture_format_features(TextureFormat::R16Float)
        .allowed_usages
        .contains(TextureUsages::STORAGE_BINDING);
    if r16_storage {
        TextureFormat::R16Float
    } else {
        TextureFormat::R32Float
    }
}

/// Layouts, shaders and fixed pipelines shared by every view.
#[derive(Resource)]
pub(crate) struct AoPipelines {
    /// Format of every AO texture on this adapter.
    pub ao_format: TextureFormat,
    ssao_layout: BindGroupLayoutDescriptor,
    copy_layout: BindGroupLayoutDescriptor,
    debug_layout: BindGroupLayoutDescriptor,
    ssao_shader: Handle<Shader>,
    debug_shader: Handle<Shader>,
    fullscreen: FullscreenShader,
    /// AO texture to `R32Float` image copy; one pipeline for all views.
    pub copy_pipeline: CachedComputePipelineId,
}

impl FromWorld for AoPipelines {
    fn from_world(world: &mut World) -> Self {
        let ao_format = ao_texture_format(world.resource::<RenderAdapter>());
        let ssao_layout = BindGroupLayoutDescriptor::new(
            "bevy_ao_ssao_layout",
            &BindGroupLayoutEntries::sequential(
                ShaderStages::COMPUTE,
                (
                    texture_depth_2d(),
                    texture_storage_2d(ao_format, StorageTextureAccess::WriteOnly),
                    uniform_buffer::<ViewUniform>(true),
                    uniform_buffer::<SsaoParams>(false),
                ),
            ),
        );
        let copy_layout = BindGroupLayoutDescriptor::new(
            "bevy_ao_copy_layout",
            &BindGroupLayoutEntries::sequential(
                ShaderStages::COMPUTE,
                (
                    texture_2d(TextureSampleType::Float { filterable: false }),
                    texture_storage_2d(TextureFormat::R32Float, StorageTextureAccess::WriteOnly),
                ),
            ),
        );
        let debug_layout = BindGroupLayoutDescriptor::new(
            "bevy_ao_debug_view_layout",
            &BindGroupLayoutEntries::single(
                ShaderStages::FRAGMENT,
                texture_2d(TextureSampleType::Float { filterable: false }),
            ),
        );
        let copy_pipeline =
            world
                .resource::<PipelineCache>()
                .queue_compute_pipeline(ComputePipelineDescriptor {
                    label: Some("bevy_ao_copy_to_image_pipeline".into()),
                    layout: vec![copy_layout.clone()],
                    shader: load_embedded_asset!(world, "shaders/copy_to_image.wgsl"),
                    ..default()
                });
        Self {
            ao_format,
            ssao_layout,
            copy_layout,
            debug_layout,
            ssao_shader: load_embedded_asset!(world, "shaders/ssao.wgsl"),
            debug_shader: load_embedded_asset!(world, "shaders/debug_view.wgsl"),
            fullscreen: world.resource::<FullscreenShader>().clone(),
            copy_pipeline,
        }
    }
}

/// What changes the AO shader: the algorithm and its loop bound.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) struct AoPipelineKey {
    /// Sample count, a shader constant so the loop can be unrolled.
    kernel_size: u32,
}

impl AoPipelineKey {
    fn for_algorithm(algorithm: &AoAlgorithm) -> Self {
        match algorithm {
            AoAlgorithm::Ssao(s) => Self {
                kernel_size: s.kernel_size,
            },
        }
    }
}

impl SpecializedComputePipeline for AoPipelines {
    type Key = AoPipelineKey;

    fn specialize(&self, key: Self::Key) -> ComputePipelineDescriptor {
        let mut shader_defs = vec![ShaderDefVal::UInt("KERNEL_SIZE".into(), key.kernel_size)];
        if self.ao_format == TextureFormat::R16Float {
            shader_defs.push("AO_TEXTURE_R16FLOAT".into());
        }
        ComputePipelineDescriptor {
            label: Some("bevy_ao_ssao_pipeline".into()),
            layout: vec![self.ssao_layout.clone()],
            shader: self.ssao_shader.clone(),
            shader_defs,
            ..default()
        }
    }
}

/// The debug view's pipeline depends only on the view target's format.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) struct DebugViewKey {
    target_format: TextureFormat,
}

impl SpecializedRenderPipeline for AoPipelines {
    type Key = DebugViewKey;

    fn specialize(&self, key: Self::Key) -> RenderPipelineDescriptor {
        RenderPipelineDescriptor {
            label: Some("bevy_ao_debug_view_pipeline".into()),
            layout: vec![self.debug_layout.clone()],
            vertex: self.fullscreen.to_vertex_state(),
            fragment: Some(FragmentState {
                shader: self.debug_shader.clone(),
                targets: vec![Some(ColorTargetState {
                    format: key.target_format,
                    blend: None,
                    write_mask: ColorWrites::ALL,
                })],
                ..default()
            }),
            ..default()
        }
    }
}

/// Cached pipeline ids of one view.
#[derive(Component)]
pub struct ViewAoPipelines {
    pub ao: CachedComputePipelineId,
    pub debug_view: Option<CachedRenderPipelineId>,
}

pub(crate) fn prepare_ao_pipelines(
    mut commands: Commands,
    pipeline_cache: Res<PipelineCache>,
    pipelines: Res<AoPipelines>,
    mut compute: ResMut<SpecializedComputePipelines<AoPipelines>>,
    mut render: ResMut<SpecializedRenderPipelines<AoPipelines>>,
    views: Query<(Entity, &ExtractedAo, &ViewTarget, Has<AoDebugView>)>,
) {
    for (entity, extracted, target, debug_view) in &views {
        let ao = compute.specialize(
            &pipeline_cache,
            &pipelines,
            AoPipelineKey::for_algorithm(&extracted.algorithm),
        );
        let debug_view = debug_view.then(|| {
            render.specialize(
                &pipeline_cache,
                &pipelines,
                DebugViewKey {
                    target_format: target.main_texture_format(),
                },
            )
        });
        commands
            .entity(entity)
            .insert(ViewAoPipelines { ao, debug_view });
    }
}

/// Per-view parameter buffer, rewritten only when the settings change.
#[derive(Component)]
pub struct ViewAoUniform {
    buffer: UniformBuffer<SsaoParams>,
    written_for: AoAlgorithm,
}

pub(crate) fn prepare_ao_textures(
    mut commands: Commands,
    mut texture_cache: ResMut<TextureCache>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    pipelines: Res<AoPipelines>,
    mut stats: ResMut<AoRenderStats>,
    mut views: Query<(
        Entity,
        &ExtractedCamera,
        &ExtractedAo,
        Option<&mut ViewAoUniform>,
    )>,
) {
    *stats = AoRenderStats::default();
    for (entity, camera, extracted, uniform) in &mut views {
        let Some(size) = camera.physical_viewport_size else {
            continue;
        };
        let output = texture_cache.get(
            &device,
            TextureDescriptor {
                label: Some("bevy_ao_texture"),
                size: size.to_extents(),
                mip_level_count: 1,
                sample_count: 1,
                dimension: TextureDimension::D2,
                format: pipelines.ao_format,
                usage: TextureUsages::STORAGE_BINDING | TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
        );
        stats.views += 1;
        stats.ao_texture_bytes += u64::from(size.x)
            * u64::from(size.y)
            * u64::from(pipelines.ao_format.block_copy_size(None).unwrap_or(4));
        let mut entity_commands = commands.entity(entity);
        entity_commands.insert(ViewAoTexture { output });
        let AoAlgorithm::Ssao(settings) = &extracted.algorithm;
        match uniform {
            Some(uniform) if uniform.written_for == extracted.algorithm => {}
            Some(mut uniform) => {
                uniform.buffer.set(SsaoParams::new(settings));
                uniform.buffer.write_buffer(&device, &queue);
                uniform.written_for = extracted.algorithm;
            }
            None => {
                let mut buffer = UniformBuffer::from(SsaoParams::new(settings));
                buffer.set_label(Some("bevy_ao_params"));
                buffer.write_buffer(&device, &queue);
                entity_commands.insert(ViewAoUniform {
                    buffer,
                    written_for: extracted.algorithm,
                });
            }
        }
    }
}

/// Bind groups of one view's AO passes.
#[derive(Component)]
pub struct ViewAoBindGroups {
    pub ao: BindGroup,
    /// Present when the view has an [`AoOutputImage`] of the right size.
    pub copy_to_image: Option<BindGroup>,
    /// Present when the view has [`AoDebugView`].
    pub debug_view: Option<BindGroup>,
}

pub(crate) fn prepare_ao_bind_groups(
    mut commands: Commands,
    device: Res<RenderDevice>,
    pipeline_cache: Res<PipelineCache>,
    pipelines: Res<AoPipelines>,
    view_uniforms: Res<ViewUniforms>,
    images: Res<RenderAssets<GpuImage>>,
    views: Query<(
        Entity,
        &ViewAoTexture,
        &ViewAoUniform,
        &ViewPrepassTextures,
        Option<&AoOutputImage>,
        Has<AoDebugView>,
    )>,
) {
    let Some(view_binding) = view_uniforms.uniforms.binding() else {
        return;
    };
    for (entity, texture, uniform, prepass, output_image, debug_view) in &views {
        let (Some(depth), Some(params)) = (prepass.depth_view(), uniform.buffer.binding()) else {
            continue;
        };
        let ao = device.create_bind_group(
            "bevy_ao_ssao_bind_group",
            &pipeline_cache.get_bind_group_layout(&pipelines.ssao_layout),
            &BindGroupEntries::sequential((
                depth,
                &texture.output.default_view,
                view_binding.clone(),
                params,
            )),
        );
        let copy_to_image = output_image
            .and_then(|image| images.get(&image.0))
            .filter(|image| image.texture_descriptor.size == texture.output.texture.size())
            .map(|image| {
                device.create_bind_group(
                    "bevy_ao_copy_bind_group",
                    &pipeline_cache.get_bind_group_layout(&pipelines.copy_layout),
                    &BindGroupEntries::sequential((
                        &texture.output.default_view,
                        &image.texture_view,
                    )),
                )
            });
        let debug_view = debug_view.then(|| {
            device.create_bind_group(
                "bevy_ao_debug_view_bind_group",
                &pipeline_cache.get_bind_group_layout(&pipelines.debug_layout),
                &BindGroupEntries::single(&texture.output.default_view),
            )
        });
        commands.entity(entity).insert(ViewAoBindGroups {
            ao,
            copy_to_image,
            debug_view,
        });
    }
}
