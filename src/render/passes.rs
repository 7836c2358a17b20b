//! The passes, as systems in Bevy's `Core3d` schedule, each inside its own GPU timing span.

use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::diagnostic::RecordDiagnostics;
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderContext, ViewQuery};
use bevy::render::view::{ViewTarget, ViewUniformOffset};

use super::AoPipelines;
use super::prepare::{ViewAoBindGroups, ViewAoPipelines};
use crate::diagnostics::{SPAN_COPY_TO_IMAGE, SPAN_DEBUG_VIEW};

/// Threads per workgroup side of every AO compute shader.
const WORKGROUP_SIZE: u32 = 8;

/// Computes the view's AO texture from its prepass, then blurs it: one compute pass each,
/// each in its own timing span.
pub(crate) fn ambient_occlusion_pass(
    view: ViewQuery<(
        &ExtractedCamera,
        &ViewAoPipelines,
        &ViewAoBindGroups,
        &ViewUniformOffset,
    )>,
    pipeline_cache: Res<PipelineCache>,
    mut ctx: RenderContext,
) {
    let (camera, pipelines, bind_groups, view_offset) = view.into_inner();
    let Some(size) = camera.physical_viewport_size else {
        return;
    };
    if pipelines.passes.len() != bind_groups.passes.len() {
        return;
    }
    // All passes or none: a half-compiled sequence would show an unblurred or stale image.
    let Some(compiled) = pipelines
        .passes
        .iter()
        .map(|(id, span)| pipeline_cache.get_compute_pipeline(*id).map(|p| (p, *span)))
        .collect::<Option<Vec<_>>>()
    else {
        return;
    };
    let diagnostics = ctx.diagnostic_recorder();
    let diagnostics = diagnostics.as_deref();
    let encoder = ctx.command_encoder();
    for ((pipeline, span_name), bind_group) in compiled.into_iter().zip(&bind_groups.passes) {
        let pass = ViewportPass {
            span_name,
            pipeline,
            bind_group,
            view_offset: view_offset.offset,
            size,
        };
        pass.record(encoder, &diagnostics);
    }
}

/// One compute pass over a view's viewport, 8x8 threads per workgroup.
struct ViewportPass<'a> {
    span_name: &'static str,
    pipeline: &'a ComputePipeline,
    bind_group: &'a BindGroup,
    view_offset: u32,
    size: UVec2,
}

impl ViewportPass<'_> {
    /// Records the pass inside its own GPU timing span.
    fn record(&self, encoder: &mut CommandEncoder, diagnostics: &impl RecordDiagnostics) {
        let mut pass = encoder.begin_compute_pass(&ComputePassDescriptor {
            label: Some(self.span_name),
            timestamp_writes: None,
        });
        let span = diagnostics.pass_span(&mut pass, self.span_name);
        pass.set_pipeline(self.pipeline);
        pass.set_bind_group(0, self.bind_group, &[self.view_offset]);
        pass.dispatch_workgroups(
            self.size.x.div_ceil(WORKGROUP_SIZE),
            self.size.y.div_ceil(WORKGROUP_SIZE),
            1,
        );
        span.end(&mut pass);
    }
}

/// Copies the AO texture into the view's [`AoOutputImage`](crate::AoOutputImage), if any.
pub(crate) fn copy_to_output_image_pass(
    view: ViewQuery<(&ExtractedCamera, &ViewAoBindGroups, &ViewUniformOffset)>,
    pipelines: Res<AoPipelines>,
    pipeline_cache: Res<PipelineCache>,
    mut ctx: RenderContext,
) {
    let (camera, bind_groups, view_offset) = view.into_inner();
    let (Some(size), Some(bind_group), Some(pipeline)) = (
        camera.physical_viewport_size,
        bind_groups.copy_to_image.as_ref(),
        pipeline_cache.get_compute_pipeline(pipelines.copy_pipeline),
    ) else {
        return;
    };
    let diagnostics = ctx.diagnostic_recorder();
    let diagnostics = diagnostics.as_deref();
    let pass = ViewportPass {
        span_name: SPAN_COPY_TO_IMAGE,
        pipeline,
        bind_group,
        view_offset: view_offset.offset,
        size,
    };
    pass.record(ctx.command_encoder(), &diagnostics);
}

/// Replaces the view's image with the AO texture (the [`AoDebugView`](crate::AoDebugView)),
/// inside the camera's viewport only, so split-screen neighbours keep their pixels.
pub(crate) fn debug_view_pass(
    view: ViewQuery<(
        &ExtractedCamera,
        &ViewTarget,
        &ViewAoPipelines,
        &ViewAoBindGroups,
    )>,
    pipeline_cache: Res<PipelineCache>,
    mut ctx: RenderContext,
) {
    let (camera, target, pipelines, bind_groups) = view.into_inner();
    let (Some(pipeline_id), Some(bind_group)) =
        (pipelines.debug_view, bind_groups.debug_view.as_ref())
    else {
        return;
    };
    let Some(pipeline) = pipeline_cache.get_render_pipeline(pipeline_id) else {
        return;
    };
    let diagnostics = ctx.diagnostic_recorder();
    let diagnostics = diagnostics.as_deref();
    let destination = target.post_process_write().destination;
    let mut pass = ctx
        .command_encoder()
        .begin_render_pass(&RenderPassDescriptor {
            label: Some(SPAN_DEBUG_VIEW),
            color_attachments: &[Some(RenderPassColorAttachment {
                view: destination,
                depth_slice: None,
                resolve_target: None,
                ops: Operations::default(),
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
    let span = diagnostics.pass_span(&mut pass, SPAN_DEBUG_VIEW);
    if let Some(viewport) = &camera.viewport {
        let (position, size) = (viewport.physical_position, viewport.physical_size);
        pass.set_viewport(
            position.x as f32,
            position.y as f32,
            size.x as f32,
            size.y as f32,
            viewport.depth.start,
            viewport.depth.end,
        );
    }
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[]);
    pass.draw(0..3, 0..1);
    span.end(&mut pass);
}
