//! The passes' pipelines: the layouts and shaders every view shares, specialised per pass,
//! MSAA and projection, and the pipelines of each view's planned passes.

use bevy::core_pipeline::FullscreenShader;
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::binding_types::{
    texture_2d, texture_2d_multisampled, texture_depth_2d, texture_depth_2d_multisampled,
    texture_storage_2d, uniform_buffer, uniform_buffer_sized,
};
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderAdapter, RenderAdapterInfo, RenderDevice};
use bevy::render::sync_world::MainEntity;
use bevy::render::texture::GpuImage;
use bevy::render::view::{ExtractedView, ViewTarget, ViewUniform};
use bevy::shader::ShaderDefVal;

use crate::inspect::{AoOutputImage, AoShaderChecks};
use crate::render::ExtractedAo;
use crate::render::bindings::PassBinding;
use crate::render::plan::{
    AoPassKey, DEPTH_PYRAMID_FORMAT, HISTORY_FORMAT, PassInput, PlannedPass, ThicknessSource,
};
use crate::settings::AO_IMAGE_FORMAT;
use crate::{AoDebugView, HbaoEstimator};

/// Layouts, shaders and fixed pipelines shared by every view.
#[derive(Resource)]
pub(crate) struct AoPipelines {
    /// Format of every AO texture on this adapter.
    pub ao_format: TextureFormat,
    /// The copy's layouts: single-sampled depth, and multisampled (MSAA cameras).
    copy_layouts: [BindGroupLayoutDescriptor; 2],
    /// The debug view's layout.
    pub(super) debug_layout: BindGroupLayoutDescriptor,
    ssao_shader: Handle<Shader>,
    hbao_shader: Handle<Shader>,
    blur_box_shader: Handle<Shader>,
    blur_bilateral_shader: Handle<Shader>,
    floor_shader: Handle<Shader>,
    upsample_shader: Handle<Shader>,
    depth_pyramid_shader: Handle<Shader>,
    temporal_shader: Handle<Shader>,
    debug_shader: Handle<Shader>,
    fullscreen: FullscreenShader,
    /// AO and depth to [`AoOutputImage`] copies, single-sampled and multisampled depth.
    copy_pipelines: [CachedComputePipelineId; 2],
    /// A CPU driver (lavapipe): timing spans need eagerly resolved timestamps.
    pub cpu_adapter: bool,
    /// Debug checks compiled into every AO shader.
    checks: AoShaderChecks,
}

/// What a compute pass's pipeline is specialized on: the pass, and which of its textures are
/// multisampled (the depth and normal prepasses of an MSAA camera).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) struct AoPipelineKey {
    pub(crate) pass: AoPassKey,
    multisampled_depth: bool,
    multisampled_input: bool,
    /// The AO pass of a camera with a history: its noise takes the history's sequence of this
    /// many strata (and a temporal pass that weighs its slices follows that sequence).
    history_frames: Option<u32>,
    /// The pass runs on the half-resolution grid.
    half_resolution: bool,
    /// The view's projection is orthographic: every depth read compiles one projection only.
    orthographic: bool,
}

impl AoPipelineKey {
    /// The key of a planned pass on a view whose projection is `clip_from_view`.
    pub(crate) fn new(planned: &PlannedPass, view: &ExtractedAo, clip_from_view: &Mat4) -> Self {
        let samples = view.samples;
        let ao_pass = matches!(
            planned.key,
            AoPassKey::Kernel { .. } | AoPassKey::Hbao { .. }
        );
        // A temporal pass that weighs the AO pass's slices follows their rotations.
        let follows_rotations = matches!(
            planned.key,
            AoPassKey::Temporal { weighted_slices, .. } if weighted_slices > 0
        );
        Self {
            pass: planned.key,
            multisampled_depth: samples > 1,
            multisampled_input: samples > 1 && planned.input == PassInput::PrepassNormals,
            history_frames: view
                .plan
                .history_frames()
                .filter(|_| ao_pass || follows_rotations),
            half_resolution: planned.half_resolution,
            // Bevy's convention: an orthographic projection keeps w = 1.
            orthographic: clip_from_view.w_axis.w == 1.0,
        }
    }
}

fn depth_entry(multisampled: bool) -> BindGroupLayoutEntryBuilder {
    match multisampled {
        true => texture_depth_2d_multisampled(),
        false => texture_depth_2d(),
    }
}

impl FromWorld for AoPipelines {
    fn from_world(world: &mut World) -> Self {
        let checks = world
            .get_resource::<AoShaderChecks>()
            .copied()
            .unwrap_or_default();
        let ao_format = crate::render::ao_texture_format(
            world.resource::<RenderAdapter>(),
            world.resource::<RenderDevice>(),
            checks,
        );
        let copy_layouts = [false, true].map(|multisampled| {
            BindGroupLayoutDescriptor::new(
                "bevy_ao_copy_layout",
                &BindGroupLayoutEntries::sequential(
                    ShaderStages::COMPUTE,
                    (
                        depth_entry(multisampled),
                        texture_2d(TextureSampleType::Float { filterable: false }),
                        texture_storage_2d(AO_IMAGE_FORMAT, StorageTextureAccess::WriteOnly),
                        uniform_buffer::<ViewUniform>(true),
                    ),
                ),
            )
        });
        let debug_layout = BindGroupLayoutDescriptor::new(
            "bevy_ao_debug_view_layout",
            &BindGroupLayoutEntries::single(
                ShaderStages::FRAGMENT,
                texture_2d(TextureSampleType::Float { filterable: false }),
            ),
        );
        let shaders = crate::render::AoShaders::load(world);
        let copy_shader = shaders.copy_to_image;
        let copy_pipelines = [false, true].map(|multisampled| {
            world
                .resource::<PipelineCache>()
                .queue_compute_pipeline(ComputePipelineDescriptor {
                    label: Some("bevy_ao_copy_to_image_pipeline".into()),
                    layout: vec![copy_layouts[usize::from(multisampled)].clone()],
                    shader: copy_shader.clone(),
                    shader_defs: multisampled
                        .then(|| "MULTISAMPLED_DEPTH".into())
                        .into_iter()
                        .collect(),
                    ..default()
                })
        });
        Self {
            ao_format,
            copy_layouts,
            debug_layout,
            ssao_shader: shaders.ssao,
            hbao_shader: shaders.hbao,
            blur_box_shader: shaders.blur_box,
            blur_bilateral_shader: shaders.blur_bilateral,
            floor_shader: shaders.floor,
            upsample_shader: shaders.upsample,
            depth_pyramid_shader: shaders.depth_pyramid,
            temporal_shader: shaders.temporal,
            debug_shader: shaders.debug_view,
            fullscreen: world.resource::<FullscreenShader>().clone(),
            copy_pipelines,
            cpu_adapter: world.resource::<RenderAdapterInfo>().device_type
                == wgpu_types::DeviceType::Cpu,
            checks,
        }
    }
}

/// A view's copy into its [`AoOutputImage`]: the bind group and the pipeline that reads it.
pub struct CopyBinding {
    pub bind_group: BindGroup,
    pub pipeline: CachedComputePipelineId,
}

impl AoPipelines {
    /// The layout of a compute pass: its [`bindings`](AoPassKey::bindings), each typed for the
    /// camera's MSAA and the adapter's AO format.
    pub(crate) fn pass_layout(&self, key: AoPipelineKey) -> BindGroupLayoutDescriptor {
        let float_texture = texture_2d(TextureSampleType::Float { filterable: false });
        let multisampled_float =
            texture_2d_multisampled(TextureSampleType::Float { filterable: false });
        let entries: Vec<BindGroupLayoutEntry> = key
            .pass
            .bindings()
            .into_iter()
            .map(|binding| {
                let entry = match binding {
                    PassBinding::Depth => depth_entry(key.multisampled_depth),
                    PassBinding::Input if key.multisampled_input => multisampled_float,
                    // The back faces are always single-sampled: this plugin's own texture.
                    PassBinding::Input | PassBinding::DepthPyramid | PassBinding::BackFaceDepth => {
                        float_texture
                    }
                    PassBinding::Output => {
                        texture_storage_2d(self.ao_format, StorageTextureAccess::WriteOnly)
                    }
                    PassBinding::View => uniform_buffer::<ViewUniform>(true),
                    // Each pass's own constants struct (constants.rs); sized by its shader.
                    PassBinding::Constants => uniform_buffer_sized(false, None),
                    PassBinding::DepthPyramidAtlas => {
                        texture_storage_2d(DEPTH_PYRAMID_FORMAT, StorageTextureAccess::WriteOnly)
                    }
                    // Motion vectors are multisampled exactly when depth is (the camera's MSAA).
                    PassBinding::MotionVectors if key.multisampled_depth => multisampled_float,
                    PassBinding::MotionVectors => float_texture,
                    PassBinding::HistoryIn | PassBinding::HistoryFrames => {
                        texture_2d(TextureSampleType::Uint)
                    }
                    PassBinding::HistoryOut => {
                        texture_storage_2d(HISTORY_FORMAT, StorageTextureAccess::WriteOnly)
                    }
                };
                entry.build(binding.index(), ShaderStages::COMPUTE)
            })
            .collect();
        BindGroupLayoutDescriptor::new("bevy_ao_pass_layout", &entries)
    }

    /// The copy of `ao` (any single-channel float texture) and the view depth into an
    /// [`AoOutputImage`]; `None` until the image exists or while its size differs from the
    /// viewport's.
    pub(crate) fn copy_binding(
        &self,
        device: &RenderDevice,
        pipeline_cache: &PipelineCache,
        images: &RenderAssets<GpuImage>,
        camera: &ExtractedCamera,
        output_image: &AoOutputImage,
        (depth, multisampled): (&TextureView, bool),
        ao: &TextureView,
        view: BindingResource,
    ) -> Option<CopyBinding> {
        let image = images.get(&output_image.0)?;
        let size = image.texture_descriptor.size;
        if camera.physical_viewport_size != Some(UVec2::new(size.width, size.height)) {
            return None;
        }
        let index = usize::from(multisampled);
        Some(CopyBinding {
            bind_group: device.create_bind_group(
                "bevy_ao_copy_bind_group",
                &pipeline_cache.get_bind_group_layout(&self.copy_layouts[index]),
                &BindGroupEntries::sequential((depth, ao, &image.texture_view, view)),
            ),
            pipeline: self.copy_pipelines[index],
        })
    }
}

impl SpecializedComputePipeline for AoPipelines {
    type Key = AoPipelineKey;

    fn specialize(&self, pipeline_key: Self::Key) -> ComputePipelineDescriptor {
        let key = pipeline_key.pass;
        let mut shader_defs = Vec::new();
        if pipeline_key.multisampled_depth {
            shader_defs.push("MULTISAMPLED_DEPTH".into());
        }
        if pipeline_key.multisampled_input {
            shader_defs.push("MULTISAMPLED_INPUT".into());
        }
        if let Some(frames) = pipeline_key.history_frames {
            shader_defs.push("TEMPORAL_HISTORY".into());
            shader_defs.push(ShaderDefVal::UInt("HISTORY_FRAMES".into(), frames));
        }
        if pipeline_key.half_resolution {
            shader_defs.push("HALF_RESOLUTION".into());
        }
        shader_defs.push(match pipeline_key.orthographic {
            true => "PROJECTION_ORTHOGRAPHIC".into(),
            false => "PROJECTION_PERSPECTIVE".into(),
        });
        shader_defs.push(match self.ao_format {
            TextureFormat::R8Unorm => "AO_TEXTURE_R8UNORM".into(),
            TextureFormat::R16Float => "AO_TEXTURE_R16FLOAT".into(),
            _ => "AO_TEXTURE_R32FLOAT".into(),
        });
        if self.checks.flag_non_finite {
            shader_defs.push("FLAG_NON_FINITE".into());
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
                depth_pyramid,
            } => {
                flag(hemisphere, "HEMISPHERE");
                flag(prepass_normals, "NORMALS_FROM_PREPASS");
                flag(depth_pyramid, "DEPTH_PYRAMID");
                shader_defs.push(ShaderDefVal::UInt("KERNEL_SIZE".into(), kernel_size));
                ("bevy_ao_kernel_pipeline", &self.ssao_shader)
            }
            AoPassKey::Hbao {
                estimator,
                directions,
                steps,
                prepass_normals,
                depth_pyramid,
                thickness,
            } => {
                flag(prepass_normals, "NORMALS_FROM_PREPASS");
                flag(depth_pyramid, "DEPTH_PYRAMID");
                flag(thickness != ThicknessSource::Infinite, "THICKNESS");
                flag(
                    thickness == ThicknessSource::BackFaces,
                    "THICKNESS_BACK_FACES",
                );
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
            AoPassKey::Upsample => ("bevy_ao_upsample_pipeline", &self.upsample_shader),
            AoPassKey::Temporal {
                weighted_slices, ..
            } => {
                if weighted_slices > 0 {
                    shader_defs.push(ShaderDefVal::UInt(
                        "WEIGHTED_SLICES".into(),
                        weighted_slices,
                    ));
                }
                ("bevy_ao_temporal_pipeline", &self.temporal_shader)
            }
            AoPassKey::DepthPyramid => {
                ("bevy_ao_depth_pyramid_pipeline", &self.depth_pyramid_shader)
            }
            AoPassKey::BlurBilateral {
                horizontal,
                after_history,
            } => {
                flag(horizontal, "BLUR_HORIZONTAL");
                flag(after_history, "AFTER_HISTORY");
                (
                    "bevy_ao_blur_bilateral_pipeline",
                    &self.blur_bilateral_shader,
                )
            }
        };
        ComputePipelineDescriptor {
            label: Some(label.into()),
            layout: vec![self.pass_layout(pipeline_key)],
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

/// One planned pass's pipeline on a view.
pub struct PassPipeline {
    pub id: CachedComputePipelineId,
    /// What it was specialized on (its bind group layout follows from it).
    pub(crate) key: AoPipelineKey,
    /// Its timing span.
    pub span_name: String,
    /// It runs on the half-resolution grid (its dispatch covers half the viewport).
    pub half_resolution: bool,
}

/// Cached pipeline ids of one view: one per planned pass, and the debug view.
#[derive(Component)]
pub struct ViewAoPipelines {
    pub passes: Vec<PassPipeline>,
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
        &ExtractedView,
        &ViewTarget,
        Has<AoDebugView>,
    )>,
) {
    for (entity, camera, extracted, view, target, debug_view) in &views {
        let passes = extracted
            .plan
            .passes()
            .iter()
            .map(|planned| {
                let key = AoPipelineKey::new(planned, extracted, &view.clip_from_view);
                PassPipeline {
                    id: compute.specialize(&pipeline_cache, &pipelines, key),
                    key,
                    span_name: planned.pass.span_name(camera.id()),
                    half_resolution: planned.half_resolution,
                }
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
