//! The back-face depth pass of [`AoThickness::BackFaces`](crate::AoThickness): the camera's
//! visible meshes drawn once more, their depth only, with front faces culled, so that each pixel knows
//! where the solid it sees ends. A binned render phase of its own (binned as Bevy's prepass and
//! shadow phases are, batched by Bevy's `BinnedRenderPhasePlugin`), planned only for the
//! cameras that ask for it: no other camera gets a phase, a texture or a draw.

use std::ops::Range;

use bevy::asset::{UntypedAssetId, load_embedded_asset};
use bevy::mesh::{BaseMeshPipelineKey, MeshVertexBufferLayoutRef};
use bevy::pbr::{
    DrawMesh, MeshPipeline, MeshPipelineKey, MeshPipelineSystems, MeshPipelineViewLayoutKey,
    RenderMeshInstances, SetMeshBindGroup, SetMeshViewBindGroup, SetMeshViewEmptyBindGroup,
    ViewKeyCache,
};
use bevy::platform::collections::HashSet;
use bevy::prelude::*;
use bevy::render::batching::gpu_preprocessing::{GpuPreprocessingMode, GpuPreprocessingSupport};
use bevy::render::camera::{DirtySpecializations, ExtractedCamera, PendingQueues};
use bevy::render::diagnostic::RecordDiagnostics;
use bevy::render::mesh::RenderMesh;
use bevy::render::mesh::allocator::{MeshAllocator, MeshSlabs};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_phase::{
    AddRenderCommand, BinnedPhaseItem, BinnedRenderPhasePlugin, BinnedRenderPhaseType,
    CachedRenderPipelinePhaseItem, DrawFunctionId, DrawFunctions, PhaseItem, PhaseItemBatchSetKey,
    PhaseItemExtraIndex, SetItemPipeline, ViewBinnedRenderPhases,
};
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderContext, ViewQuery};
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{
    ExtractedView, NoIndirectDrawing, RenderVisibleEntities, RetainedViewEntity,
};
use bevy::render::{Extract, Render, RenderDebugFlags, RenderStartup, RenderSystems};

use super::pass_timestamps::{PassTimestamps, SpanWrites};
use super::plan::{BACK_FACE_DEPTH_FORMAT, back_face_viewport};
use super::{AoPipelines, ExtractedAo, ViewAoTextures};
use crate::AmbientOcclusion;
use crate::pass::AoPass;

/// Registers the phase's instance buffers and batching with Bevy (`Plugin::build`).
pub(crate) fn build(app: &mut App) {
    app.add_plugins(BinnedRenderPhasePlugin::<BackFace3d, MeshPipeline>::new(
        RenderDebugFlags::default(),
    ));
}

/// Adds the phase, its pipeline and its systems to the render app (the pass itself runs in
/// `Core3d` with the compute passes).
pub(crate) fn add_to(render_app: &mut SubApp) {
    render_app
        .init_resource::<SpecializedMeshPipelines<BackFacePipeline>>()
        .init_resource::<DrawFunctions<BackFace3d>>()
        .add_render_command::<BackFace3d, DrawBackFaces>()
        .init_resource::<PendingBackFaceQueues>()
        .init_resource::<NewBackFaceViews>()
        .add_systems(ExtractSchedule, extract_back_face_phases)
        .add_systems(Render, queue_back_faces.in_set(RenderSystems::QueueMeshes))
        .add_systems(
            RenderStartup,
            init_back_face_pipeline.after(MeshPipelineSystems),
        );
}

/// The meshes of a camera's back-face pass, binned (as Bevy's prepass is): the target is
/// max-blended with no depth test, so draw order changes nothing and meshes of one asset batch.
pub(crate) struct BackFace3d {
    batch_set_key: BackFaceBatchSetKey,
    representative_entity: (Entity, MainEntity),
    batch_range: Range<u32>,
    extra_index: PhaseItemExtraIndex,
}

/// What meshes that can be multi-drawn together share: the pipeline, the draw function and
/// the mesh allocator's slabs.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct BackFaceBatchSetKey {
    pipeline: CachedRenderPipelineId,
    draw_function: DrawFunctionId,
    slabs: MeshSlabs,
}

impl PhaseItemBatchSetKey for BackFaceBatchSetKey {
    fn indexed(&self) -> bool {
        self.slabs.index_slab_id.is_some()
    }
}

/// One bin per mesh asset.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct BackFaceBinKey {
    asset_id: UntypedAssetId,
}

impl PhaseItem for BackFace3d {
    fn entity(&self) -> Entity {
        self.representative_entity.0
    }

    fn main_entity(&self) -> MainEntity {
        self.representative_entity.1
    }

    fn draw_function(&self) -> DrawFunctionId {
        self.batch_set_key.draw_function
    }

    fn batch_range(&self) -> &Range<u32> {
        &self.batch_range
    }

    fn batch_range_mut(&mut self) -> &mut Range<u32> {
        &mut self.batch_range
    }

    fn extra_index(&self) -> PhaseItemExtraIndex {
        self.extra_index.clone()
    }

    fn batch_range_and_extra_index_mut(&mut self) -> (&mut Range<u32>, &mut PhaseItemExtraIndex) {
        (&mut self.batch_range, &mut self.extra_index)
    }
}

impl BinnedPhaseItem for BackFace3d {
    type BatchSetKey = BackFaceBatchSetKey;
    type BinKey = BackFaceBinKey;

    fn new(
        batch_set_key: Self::BatchSetKey,
        _bin_key: Self::BinKey,
        representative_entity: (Entity, MainEntity),
        batch_range: Range<u32>,
        extra_index: PhaseItemExtraIndex,
    ) -> Self {
        Self {
            batch_set_key,
            representative_entity,
            batch_range,
            extra_index,
        }
    }
}

impl CachedRenderPipelinePhaseItem for BackFace3d {
    fn cached_pipeline(&self) -> CachedRenderPipelineId {
        self.batch_set_key.pipeline
    }
}

/// The back-face pipeline: Bevy's mesh bindings, front faces culled, each fragment's depth and
/// its reciprocal max-blended into two half-float channels (the nearest and farthest layers).
#[derive(Resource)]
pub(crate) struct BackFacePipeline {
    mesh_pipeline: MeshPipeline,
    shader: Handle<Shader>,
}

fn init_back_face_pipeline(
    mut commands: Commands,
    mesh_pipeline: Res<MeshPipeline>,
    asset_server: Res<AssetServer>,
) {
    commands.insert_resource(BackFacePipeline {
        mesh_pipeline: mesh_pipeline.clone(),
        shader: load_embedded_asset!(asset_server.as_ref(), "shaders/back_faces.wgsl"),
    });
}

impl SpecializedMeshPipeline for BackFacePipeline {
    type Key = MeshPipelineKey;

    fn specialize(
        &self,
        key: Self::Key,
        layout: &MeshVertexBufferLayoutRef,
    ) -> Result<RenderPipelineDescriptor, SpecializedMeshPipelineError> {
        let vertex_buffer_layout = layout
            .0
            .get_layout(&[Mesh::ATTRIBUTE_POSITION.at_shader_location(0)])?;
        // The view's own bind group is bound, so its layout follows the view's key.
        let view_layout = self
            .mesh_pipeline
            .get_view_layout(MeshPipelineViewLayoutKey::from(key));
        Ok(RenderPipelineDescriptor {
            label: Some("bevy_ao_back_face_pipeline".into()),
            layout: vec![
                view_layout.main_layout,
                view_layout.empty_layout,
                self.mesh_pipeline.mesh_layouts.model_only.clone(),
            ],
            vertex: VertexState {
                shader: self.shader.clone(),
                buffers: vec![vertex_buffer_layout],
                ..default()
            },
            // Reversed Z: the nearest back face has the greatest depth and the farthest the
            // greatest 1 / depth, which max blending keeps (no depth buffer: see
            // BACK_FACE_DEPTH_FORMAT).
            fragment: Some(FragmentState {
                shader: self.shader.clone(),
                targets: vec![Some(ColorTargetState {
                    format: BACK_FACE_DEPTH_FORMAT,
                    blend: Some(BlendState {
                        color: BlendComponent {
                            src_factor: BlendFactor::One,
                            dst_factor: BlendFactor::One,
                            operation: BlendOperation::Max,
                        },
                        alpha: BlendComponent::REPLACE,
                    }),
                    write_mask: ColorWrites::RED | ColorWrites::GREEN,
                })],
                ..default()
            }),
            primitive: PrimitiveState {
                topology: key.primitive_topology(),
                strip_index_format: key.strip_index_format(),
                cull_mode: Some(Face::Front),
                ..default()
            },
            depth_stencil: None,
            // Always one sample: the texture is this plugin's, whatever the camera's MSAA.
            multisample: MultisampleState::default(),
            ..default()
        })
    }
}

/// Sets the pipeline and Bevy's view and mesh bindings, then draws the mesh.
type DrawBackFaces = (
    SetItemPipeline,
    SetMeshViewBindGroup<0>,
    SetMeshViewEmptyBindGroup<1>,
    SetMeshBindGroup<2>,
    DrawMesh,
);

/// The views whose back-face phase is new and not queued yet: they queue every visible mesh,
/// not only the ones Bevy marks as changed (the meshes may have been specialized long before).
#[derive(Default, Resource)]
pub(crate) struct NewBackFaceViews(HashSet<RetainedViewEntity>);

/// Gives a back-face phase to every active camera whose sanitized settings render back faces,
/// and drops the phases of the others.
pub(crate) fn extract_back_face_phases(
    mut phases: ResMut<ViewBinnedRenderPhases<BackFace3d>>,
    mut new_views: ResMut<NewBackFaceViews>,
    cameras: Extract<
        Query<(Entity, &Camera, &AmbientOcclusion, Has<NoIndirectDrawing>), With<Camera3d>>,
    >,
    gpu_preprocessing_support: Res<GpuPreprocessingSupport>,
    mut live: Local<HashSet<RetainedViewEntity>>,
) {
    live.clear();
    for (main_entity, camera, settings, no_indirect_drawing) in &cameras {
        if !camera.is_active || !settings.sanitized().0.renders_back_faces() {
            continue;
        }
        // The camera's main view (subview 0), as Bevy's own phases key it.
        let view = RetainedViewEntity::new(main_entity.into(), None, 0);
        if phases.get(&view).is_none() {
            new_views.0.insert(view);
        }
        // The camera's own phases' mode (Bevy's extract_core_3d_camera_phases).
        let mode = gpu_preprocessing_support.min(match no_indirect_drawing {
            false => GpuPreprocessingMode::Culling,
            true => GpuPreprocessingMode::PreprocessingOnly,
        });
        phases.prepare_for_new_frame(view, mode);
        live.insert(view);
    }
    phases.retain(|view, _| live.contains(view));
    new_views.0.retain(|view| live.contains(view));
}

/// Meshes that could not be queued yet (not loaded), retried next frame.
#[derive(Default, Deref, DerefMut, Resource)]
pub(crate) struct PendingBackFaceQueues(PendingQueues);

/// Queues every visible mesh of a back-face camera, except skinned and morphed meshes (the
/// pass draws rest poses only: those get the fallback thickness instead of a wrong back).
#[allow(clippy::too_many_arguments)]
pub(crate) fn queue_back_faces(
    draw_functions: Res<DrawFunctions<BackFace3d>>,
    mut pipelines: ResMut<SpecializedMeshPipelines<BackFacePipeline>>,
    pipeline_cache: Res<PipelineCache>,
    back_face_pipeline: Res<BackFacePipeline>,
    render_meshes: Res<RenderAssets<RenderMesh>>,
    render_mesh_instances: Res<RenderMeshInstances>,
    mesh_allocator: Res<MeshAllocator>,
    gpu_preprocessing_support: Res<GpuPreprocessingSupport>,
    mut phases: ResMut<ViewBinnedRenderPhases<BackFace3d>>,
    views: Query<(&ExtractedView, &RenderVisibleEntities)>,
    view_key_cache: Res<ViewKeyCache>,
    dirty_specializations: Res<DirtySpecializations>,
    mut pending: ResMut<PendingBackFaceQueues>,
    mut new_views: ResMut<NewBackFaceViews>,
) {
    let draw_function = draw_functions.read().id::<DrawBackFaces>();
    for (view, visible_entities) in &views {
        let Some(phase) = phases.get_mut(&view.retained_view_entity) else {
            continue;
        };
        let Some(&view_key) = view_key_cache.get(&view.retained_view_entity) else {
            continue;
        };
        let Some(visible) = visible_entities.get::<Mesh3d>() else {
            continue;
        };
        let view_pending = pending.prepare_for_new_frame(view.retained_view_entity);
        for &main_entity in
            dirty_specializations.iter_to_dequeue(view.retained_view_entity, visible)
        {
            phase.remove(main_entity);
        }
        let to_queue: Vec<_> = match new_views.0.remove(&view.retained_view_entity) {
            true => visible.iter_visible().collect(),
            false => dirty_specializations
                .iter_to_queue(view.retained_view_entity, visible, &view_pending.prev_frame)
                .collect(),
        };
        for (render_entity, visible_entity) in to_queue {
            let Some(mesh_instance) = render_mesh_instances.render_mesh_queue_data(*visible_entity)
            else {
                view_pending
                    .current_frame
                    .insert((*render_entity, *visible_entity));
                continue;
            };
            let Some(mesh) = render_meshes.get(mesh_instance.mesh_asset_id()) else {
                continue;
            };
            let skinned = mesh.layout.0.contains(Mesh::ATTRIBUTE_JOINT_INDEX);
            if skinned || mesh.key_bits.contains(BaseMeshPipelineKey::MORPH_TARGETS) {
                continue;
            }
            let key = view_key
                | MeshPipelineKey::from_primitive_topology_and_strip_index(
                    mesh.primitive_topology(),
                    mesh.index_format(),
                );
            let pipeline =
                match pipelines.specialize(&pipeline_cache, &back_face_pipeline, key, &mesh.layout)
                {
                    Ok(id) => id,
                    Err(err) => {
                        error!("bevy_ao: back-face pipeline: {err}");
                        continue;
                    }
                };
            let Some(slabs) = mesh_allocator.mesh_slabs(&mesh_instance.mesh_asset_id()) else {
                continue;
            };
            phase.add(
                BackFaceBatchSetKey {
                    pipeline,
                    draw_function,
                    slabs,
                },
                BackFaceBinKey {
                    asset_id: mesh_instance.mesh_asset_id().into(),
                },
                (*render_entity, *visible_entity),
                mesh_instance.current_uniform_index,
                BinnedRenderPhaseType::mesh(
                    mesh_instance.should_batch(),
                    &gpu_preprocessing_support,
                ),
            );
        }
    }
}

/// Renders a camera's back faces into its back-face depth texture (cleared to 0, "none"),
/// inside the pass's own timing span: over the camera's viewport at full resolution, on the
/// half-resolution grid's pixels at half (see `back_face_viewport`).
pub(crate) fn back_face_pass(
    world: &World,
    view: ViewQuery<(
        &ExtractedCamera,
        &ExtractedView,
        &MainEntity,
        &ExtractedAo,
        &ViewAoTextures,
    )>,
    phases: Res<ViewBinnedRenderPhases<BackFace3d>>,
    ao_pipelines: Res<AoPipelines>,
    mut ctx: RenderContext,
) {
    let view_entity = view.entity();
    let (camera, extracted_view, main_entity, extracted, textures) = view.into_inner();
    let (Some(texture), Some(phase)) = (
        textures.back_faces.as_ref(),
        phases.get(&extracted_view.retained_view_entity),
    ) else {
        return;
    };
    let Some(viewport_size) = camera.physical_viewport_size else {
        return;
    };
    let origin = camera
        .viewport
        .as_ref()
        .map_or(UVec2::ZERO, |v| v.physical_position);
    let diagnostics = ctx.diagnostic_recorder();
    let diagnostics = diagnostics.as_deref();
    let span_name = AoPass::BackFaces.span_name(main_entity.id());
    let span = diagnostics.time_span(ctx.command_encoder(), span_name.clone());
    if ao_pipelines.cpu_adapter {
        super::passes::resolve_timestamps(ctx.command_encoder(), &diagnostics);
    }
    let timing = world
        .get_resource::<PassTimestamps>()
        .and_then(|t| t.span(&span_name));
    if let Some(timing) = &timing {
        timing.before(ctx.command_encoder());
    }
    {
        let mut pass = ctx.begin_tracked_render_pass(RenderPassDescriptor {
            label: Some(&span_name),
            // Cleared to 0, the far plane: no back face.
            color_attachments: &[Some(RenderPassColorAttachment {
                view: &texture.default_view,
                depth_slice: None,
                resolve_target: None,
                ops: Operations {
                    load: LoadOp::Clear(LinearRgba::NONE.into()),
                    store: StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: timing.as_ref().map(SpanWrites::render),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let [x, y, width, height] =
            back_face_viewport(origin, viewport_size, extracted.plan.half_resolution());
        pass.set_viewport(x, y, width, height, 0.0, 1.0);
        if let Err(err) = phase.render(&mut pass, world, view_entity) {
            error!("bevy_ao: back-face pass: {err:?}");
        }
    }
    span.end(ctx.command_encoder());
    if let Some(timing) = &timing {
        timing.after(ctx.command_encoder());
    }
    if ao_pipelines.cpu_adapter {
        super::passes::resolve_timestamps(ctx.command_encoder(), &diagnostics);
    }
}
