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
use bevy::render::renderer::{RenderAdapter, RenderAdapterInfo, RenderDevice, RenderQueue};
use bevy::render::sync_world::MainEntity;
use bevy::render::texture::{CachedTexture, FallbackImage, GpuImage, TextureCache};
use bevy::render::view::{ViewTarget, ViewUniform, ViewUniforms};
use bevy::shader::ShaderDefVal;

use super::{AoRenderStats, ExtractedAo};
use crate::diagnostics::AoPass;
use crate::settings::AO_IMAGE_FORMAT;
use crate::{
    AoAlgorithm, AoBlur, AoDebugView, AoOutputImage, HbaoEstimator, MAX_KERNEL_SIZE, NormalSource,
    kernel,
};

/// Shader-side parameters of every pass of a view; layout matches `AoParams` in
/// `ao_common.wgsl`.
#[derive(ShaderType, Clone)]
pub(crate) struct AoParams {
    kernel: [Vec4; MAX_KERNEL_SIZE as usize],
    radius: f32,
    bias: f32,
    intensity: f32,
    max_screen_radius: f32,
    blur_sharpness: f32,
    blur_radius: u32,
}

impl AoParams {
    fn new(algorithm: &AoAlgorithm, blur: &AoBlur) -> Self {
        let mut kernel = [Vec4::ZERO; MAX_KERNEL_SIZE as usize];
        let points = match algorithm {
            AoAlgorithm::Ssao(s) => kernel::sphere_kernel(s.kernel_size as usize),
            AoAlgorithm::SsaoPlus(s) => kernel::hemisphere_kernel(s.kernel_size as usize),
            AoAlgorithm::Hbao(_) => Vec::new(),
        };
        for (slot, point) in kernel.iter_mut().zip(points) {
            *slot = point.extend(0.0);
        }
        let (radius, bias, intensity, max_screen_radius) = match algorithm {
            AoAlgorithm::Ssao(s) => (s.radius, s.bias, s.intensity, 1.0),
            AoAlgorithm::SsaoPlus(s) => (s.radius, s.bias, s.intensity, 1.0),
            AoAlgorithm::Hbao(s) => (s.radius, s.bias, s.intensity, s.max_screen_radius),
        };
        let (blur_radius, blur_sharpness) = match *blur {
            AoBlur::Bilateral { radius, sharpness } => (radius, sharpness),
            _ => (0, 0.0),
        };
        Self {
            kernel,
            radius,
            bias,
            intensity,
            max_screen_radius,
            blur_sharpness,
            blur_radius,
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
    /// Layout of every AO and blur pass: depth, an input texture, the output, view, parameters.
    pass_layout: BindGroupLayoutDescriptor,
    copy_layout: BindGroupLayoutDescriptor,
    debug_layout: BindGroupLayoutDescriptor,
    ssao_shader: Handle<Shader>,
    hbao_shader: Handle<Shader>,
    blur_box_shader: Handle<Shader>,
    blur_bilateral_shader: Handle<Shader>,
    floor_shader: Handle<Shader>,
    debug_shader: Handle<Shader>,
    fullscreen: FullscreenShader,
    /// AO and depth to [`AoOutputImage`] copy; one pipeline for all views.
    pub copy_pipeline: CachedComputePipelineId,
    /// A CPU driver (lavapipe): timing spans need eagerly resolved timestamps.
    pub cpu_adapter: bool,
}

impl FromWorld for AoPipelines {
    fn from_world(world: &mut World) -> Self {
        let ao_format = ao_texture_format(world.resource::<RenderAdapter>());
        let pass_layout = BindGroupLayoutDescriptor::new(
            "bevy_ao_pass_layout",
            &BindGroupLayoutEntries::sequential(
                ShaderStages::COMPUTE,
                (
                    texture_depth_2d(),
                    texture_2d(TextureSampleType::Float { filterable: false }),
                    texture_storage_2d(ao_format, StorageTextureAccess::WriteOnly),
                    uniform_buffer::<ViewUniform>(true),
                    uniform_buffer::<AoParams>(false),
                ),
            ),
        );
        let copy_layout = BindGroupLayoutDescriptor::new(
            "bevy_ao_copy_layout",
            &BindGroupLayoutEntries::sequential(
                ShaderStages::COMPUTE,
                (
                    texture_depth_2d(),
                    texture_2d(TextureSampleType::Float { filterable: false }),
                    texture_storage_2d(AO_IMAGE_FORMAT, StorageTextureAccess::WriteOnly),
                    uniform_buffer::<ViewUniform>(true),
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
            pass_layout,
            copy_layout,
            debug_layout,
            ssao_shader: load_embedded_asset!(world, "shaders/ssao.wgsl"),
            hbao_shader: load_embedded_asset!(world, "shaders/hbao.wgsl"),
            blur_box_shader: load_embedded_asset!(world, "shaders/blur_box.wgsl"),
            blur_bilateral_shader: load_embedded_asset!(world, "shaders/blur_bilateral.wgsl"),
            floor_shader: load_embedded_asset!(world, "shaders/floor.wgsl"),
            debug_shader: load_embedded_asset!(world, "shaders/debug_view.wgsl"),
            fullscreen: world.resource::<FullscreenShader>().clone(),
            copy_pipeline,
            cpu_adapter: world.resource::<RenderAdapterInfo>().device_type
                == wgpu_types::DeviceType::Cpu,
        }
    }
}

impl AoPipelines {
    /// The bind group that copies `ao` (any single-channel float texture) and the view depth
    /// into an [`AoOutputImage`]; `None` until the image exists or while its size differs from
    /// the viewport's.
    pub(crate) fn copy_bind_group(
        &self,
        device: &RenderDevice,
        pipeline_cache: &PipelineCache,
        images: &RenderAssets<GpuImage>,
        camera: &ExtractedCamera,
        output_image: &AoOutputImage,
        depth: &TextureView,
        ao: &TextureView,
        view: BindingResource,
    ) -> Option<BindGroup> {
        let image = images.get(&output_image.0)?;
        let size = image.texture_descriptor.size;
        if camera.physical_viewport_size != Some(UVec2::new(size.width, size.height)) {
            return None;
        }
        Some(device.create_bind_group(
            "bevy_ao_copy_bind_group",
            &pipeline_cache.get_bind_group_layout(&self.copy_layout),
            &BindGroupEntries::sequential((depth, ao, &image.texture_view, view)),
        ))
    }
}

/// What changes a compute pass's shader: the pass, its loop bounds and its normal source.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) enum AoPassKey {
    /// SSAO (`hemisphere` false) or SSAO+ (true) with `kernel_size` samples.
    Kernel {
        hemisphere: bool,
        kernel_size: u32,
        prepass_normals: bool,
    },
    /// HBAO with an estimator and `directions` x `steps` samples.
    Hbao {
        estimator: HbaoEstimator,
        directions: u32,
        steps: u32,
        prepass_normals: bool,
    },
    /// The 4x4 box blur.
    BlurBox,
    /// One direction of the bilateral blur.
    BlurBilateral { horizontal: bool },
    /// The [`AoFloorPass`](crate::diagnostics::AoFloorPass) benchmark.
    Floor,
}

impl AoPassKey {
    fn for_algorithm(algorithm: &AoAlgorithm) -> Self {
        let prepass = |normals: NormalSource| normals == NormalSource::Prepass;
        match *algorithm {
            AoAlgorithm::Ssao(s) => Self::Kernel {
                hemisphere: false,
                kernel_size: s.kernel_size,
                prepass_normals: false,
            },
            AoAlgorithm::SsaoPlus(s) => Self::Kernel {
                hemisphere: true,
                kernel_size: s.kernel_size,
                prepass_normals: prepass(s.normals),
            },
            AoAlgorithm::Hbao(s) => Self::Hbao {
                estimator: s.estimator,
                directions: s.directions,
                steps: s.steps,
                prepass_normals: prepass(s.normals),
            },
        }
    }
}

impl SpecializedComputePipeline for AoPipelines {
    type Key = AoPassKey;

    fn specialize(&self, key: Self::Key) -> ComputePipelineDescriptor {
        let mut shader_defs = Vec::new();
        if self.ao_format == TextureFormat::R16Float {
            shader_defs.push("AO_TEXTURE_R16FLOAT".into());
        }
        let mut flag = |on: bool, name: &str| {
            if on {
                shader_defs.push(ShaderDefVal::from(name));
            }
        };
        let (label, shader) = match key {
            AoPassKey::Kernel {
                hemisphere,
                kernel_size,
                prepass_normals,
            } => {
                flag(hemisphere, "HEMISPHERE");
                flag(prepass_normals, "NORMALS_FROM_PREPASS");
                shader_defs.push(ShaderDefVal::UInt("KERNEL_SIZE".into(), kernel_size));
                ("bevy_ao_kernel_pipeline", &self.ssao_shader)
            }
            AoPassKey::Hbao {
                estimator,
                directions,
                steps,
                prepass_normals,
            } => {
                flag(prepass_normals, "NORMALS_FROM_PREPASS");
                shader_defs.push(
                    match estimator {
                        HbaoEstimator::GlSsao => "ESTIMATOR_GL_SSAO",
                        HbaoEstimator::Horizon => "ESTIMATOR_HORIZON",
                        HbaoEstimator::Cosine => "ESTIMATOR_COSINE",
                    }
                    .into(),
                );
                shader_defs.push(ShaderDefVal::UInt("NUM_DIRECTIONS".into(), directions));
                shader_defs.push(ShaderDefVal::UInt("NUM_STEPS".into(), steps));
                ("bevy_ao_hbao_pipeline", &self.hbao_shader)
            }
            AoPassKey::BlurBox => ("bevy_ao_blur_box_pipeline", &self.blur_box_shader),
            AoPassKey::Floor => ("bevy_ao_floor_pipeline", &self.floor_shader),
            AoPassKey::BlurBilateral { horizontal } => {
                flag(horizontal, "BLUR_HORIZONTAL");
                (
                    "bevy_ao_blur_bilateral_pipeline",
                    &self.blur_bilateral_shader,
                )
            }
        };
        ComputePipelineDescriptor {
            label: Some(label.into()),
            layout: vec![self.pass_layout.clone()],
            shader: shader.clone(),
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

/// The compute passes of a view, in order: the AO pass, then zero to two blur passes (or the
/// floor pass alone).
fn pass_sequence(extracted: &ExtractedAo) -> Vec<(AoPassKey, AoPass)> {
    if extracted.floor_only {
        return vec![(AoPassKey::Floor, AoPass::Floor)];
    }
    let mut passes = vec![(
        AoPassKey::for_algorithm(&extracted.algorithm),
        AoPass::for_algorithm(&extracted.algorithm),
    )];
    for &pass in AoPass::for_blur(&extracted.blur) {
        let key = match pass {
            AoPass::BlurBox => AoPassKey::BlurBox,
            AoPass::BlurBilateralX => AoPassKey::BlurBilateral { horizontal: true },
            _ => AoPassKey::BlurBilateral { horizontal: false },
        };
        passes.push((key, pass));
    }
    passes
}

/// Cached pipeline ids of one view: its compute passes with their span names, and the debug
/// view.
#[derive(Component)]
pub struct ViewAoPipelines {
    pub passes: Vec<(CachedComputePipelineId, String)>,
    pub debug_view: Option<CachedRenderPipelineId>,
}

pub(crate) fn prepare_ao_pipelines(
    mut commands: Commands,
    pipeline_cache: Res<PipelineCache>,
    pipelines: Res<AoPipelines>,
    mut compute: ResMut<SpecializedComputePipelines<AoPipelines>>,
    mut render: ResMut<SpecializedRenderPipelines<AoPipelines>>,
    views: Query<(
        Entity,
        &MainEntity,
        &ExtractedAo,
        &ViewTarget,
        Has<AoDebugView>,
    )>,
) {
    for (entity, camera, extracted, target, debug_view) in &views {
        let passes = pass_sequence(extracted)
            .into_iter()
            .map(|(key, pass)| {
                let id = compute.specialize(&pipeline_cache, &pipelines, key);
                (id, pass.span_name(camera.id()))
            })
            .collect();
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
            .insert(ViewAoPipelines { passes, debug_view });
    }
}

/// The AO textures of one view.
#[derive(Component)]
pub struct ViewAoTextures {
    /// Written by the AO pass (and by the bilateral blur's second direction).
    pub ao: CachedTexture,
    /// The blur's other texture, only while a blur is on.
    pub scratch: Option<CachedTexture>,
    /// What PBR, the copy and the debug view read: `scratch` after the box blur, else `ao`.
    pub output: CachedTexture,
}

/// Per-view parameter buffer, rewritten only when the settings change.
#[derive(Component)]
pub struct ViewAoUniform {
    buffer: UniformBuffer<AoParams>,
    written_for: (AoAlgorithm, AoBlur),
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
    let texel_bytes = u64::from(pipelines.ao_format.block_copy_size(None).unwrap_or(4));
    for (entity, camera, extracted, uniform) in &mut views {
        // Target-sized, like the prepass textures: PBR reads AO at framebuffer coordinates, and
        // a viewport's pixels sit at its offset inside the target.
        let Some(size) = camera.physical_target_size else {
            continue;
        };
        let mut texture = |label| {
            texture_cache.get(
                &device,
                TextureDescriptor {
                    label: Some(label),
                    size: size.to_extents(),
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: TextureDimension::D2,
                    format: pipelines.ao_format,
                    usage: TextureUsages::STORAGE_BINDING | TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
            )
        };
        let ao = texture("bevy_ao_texture");
        let scratch = (extracted.blur != AoBlur::None).then(|| texture("bevy_ao_blur_texture"));
        let output = match (&extracted.blur, &scratch) {
            (AoBlur::Box4x4, Some(scratch)) => scratch.clone(),
            _ => ao.clone(),
        };
        let textures = 1 + u64::from(scratch.is_some());
        stats.views += 1;
        stats.ao_texture_bytes += textures * u64::from(size.x) * u64::from(size.y) * texel_bytes;

        let mut entity_commands = commands.entity(entity);
        entity_commands.insert(ViewAoTextures {
            ao,
            scratch,
            output,
        });
        let settings = (extracted.algorithm, extracted.blur);
        match uniform {
            Some(uniform) if uniform.written_for == settings => {}
            Some(mut uniform) => {
                uniform.buffer.set(AoParams::new(&settings.0, &settings.1));
                uniform.buffer.write_buffer(&device, &queue);
                uniform.written_for = settings;
            }
            None => {
                let mut buffer = UniformBuffer::from(AoParams::new(&settings.0, &settings.1));
                buffer.set_label(Some("bevy_ao_params"));
                buffer.write_buffer(&device, &queue);
                entity_commands.insert(ViewAoUniform {
                    buffer,
                    written_for: settings,
                });
            }
        }
    }
}

/// Bind groups of one view's passes.
#[derive(Component)]
pub struct ViewAoBindGroups {
    /// One per compute pass, in [`ViewAoPipelines::passes`] order.
    pub passes: Vec<BindGroup>,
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
    fallback: Res<FallbackImage>,
    views: Query<(
        Entity,
        &ExtractedCamera,
        &ExtractedAo,
        &ViewAoTextures,
        &ViewAoUniform,
        &ViewPrepassTextures,
        Option<&AoOutputImage>,
        Has<AoDebugView>,
    )>,
) {
    let Some(view_binding) = view_uniforms.uniforms.binding() else {
        return;
    };
    let pass_layout = pipeline_cache.get_bind_group_layout(&pipelines.pass_layout);
    for (entity, camera, extracted, textures, uniform, prepass, output_image, debug_view) in &views
    {
        // Stale bind groups must not outlive a frame in which they cannot be rebuilt.
        let mut entity_commands = commands.entity(entity);
        let (Some(depth), Some(params)) = (prepass.depth_view(), uniform.buffer.binding()) else {
            entity_commands.remove::<ViewAoBindGroups>();
            continue;
        };
        let pass_bind_group = |input: &TextureView, output: &TextureView| {
            device.create_bind_group(
                "bevy_ao_pass_bind_group",
                &pass_layout,
                &BindGroupEntries::sequential((
                    depth,
                    input,
                    output,
                    view_binding.clone(),
                    params.clone(),
                )),
            )
        };
        // The AO pass's input slot holds the prepass normals when the algorithm reads them.
        let normals = match extracted.algorithm.reads_prepass_normals() && !extracted.floor_only {
            true => match prepass.normal_view() {
                Some(normals) => normals,
                None => {
                    // The normal prepass is being added to the camera this frame.
                    entity_commands.remove::<ViewAoBindGroups>();
                    continue;
                }
            },
            false => &fallback.d2.texture_view,
        };
        let ao = &textures.ao.default_view;
        let mut passes = vec![pass_bind_group(normals, ao)];
        if let Some(scratch) = &textures.scratch {
            let scratch = &scratch.default_view;
            match extracted.blur {
                AoBlur::Box4x4 => passes.push(pass_bind_group(ao, scratch)),
                AoBlur::Bilateral { .. } => {
                    passes.extend([pass_bind_group(ao, scratch), pass_bind_group(scratch, ao)])
                }
                AoBlur::None => {}
            }
        }
        let output = &textures.output.default_view;
        let copy_to_image = output_image.and_then(|image| {
            pipelines.copy_bind_group(
                &device,
                &pipeline_cache,
                &images,
                camera,
                image,
                depth,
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
