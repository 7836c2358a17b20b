//! The passes, as systems in Bevy's `Core3d` schedule, each inside its own GPU timing span.

use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::diagnostic::RecordDiagnostics;
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderContext, ViewQuery};
use bevy::render::view::{ViewTarget, ViewUniformOffset};

use super::pass_timestamps::{PassTimestamps, SpanWrites};
use super::prepare::{CopyBinding, ViewAoBindGroups, ViewAoPipelines};
use super::{AoPipelines, ViewAoHistory};
use bevy::render::sync_world::MainEntity;

use crate::pass::AoPass;

/// Computes the view's AO texture from its prepass, then blurs it: one compute pass each,
/// each in its own timing span.
pub(crate) fn ambient_occlusion_pass(
    view: ViewQuery<(
        &ExtractedCamera,
        &ViewAoPipelines,
        &ViewAoBindGroups,
        &ViewUniformOffset,
        Option<&ViewAoHistory>,
    )>,
    ao_pipelines: Res<AoPipelines>,
    pipeline_cache: Res<PipelineCache>,
    timestamps: Option<Res<PassTimestamps>>,
    mut ctx: RenderContext,
) {
    let (camera, pipelines, bind_groups, view_offset, history) = view.into_inner();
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
        .map(|p| pipeline_cache.get_compute_pipeline(p.id).map(|c| (c, p)))
        .collect::<Option<Vec<_>>>()
    else {
        return;
    };
    let diagnostics = ctx.diagnostic_recorder();
    let diagnostics = diagnostics.as_deref();
    let encoder = ctx.command_encoder();
    for ((pipeline, planned), bind_group) in compiled.into_iter().zip(&bind_groups.passes) {
        let pass = ViewportPass {
            timing: timestamps
                .as_deref()
                .and_then(|t| t.span(&planned.span_name)),
            span_name: planned.span_name.clone(),
            pipeline,
            bind_group,
            view_offset: view_offset.offset,
            // The pass's grid: the viewport, or the half-resolution grid.
            workgroups: super::plan::workgroups(
                planned.key.pass,
                match planned.half_resolution {
                    true => super::plan::half_size(size),
                    false => size,
                },
            ),
            resolve_timestamps_eagerly: ao_pipelines.cpu_adapter,
        };
        pass.record(encoder, &diagnostics);
    }
    // The history this frame writes may be read next frame.
    if let Some(history) = history {
        history.mark_run();
    }
}

/// Writes a throw-away timestamp pair (span `timestamp_resolve`) so that the timestamp just
/// written gets its value now. lavapipe (and other CPU drivers built on llvmpipe) fills in a
/// timestamp only at the next flush, which the next timestamp write triggers: without this, a
/// span's start is stamped after its own dispatch ran and it reports the next pass's time.
pub(super) fn resolve_timestamps(
    encoder: &mut CommandEncoder,
    diagnostics: &impl RecordDiagnostics,
) {
    diagnostics
        .time_span(encoder, "timestamp_resolve")
        .end(encoder);
}

/// One compute pass over a view's viewport, 8x8 threads per workgroup.
struct ViewportPass<'a> {
    span_name: String,
    /// The pass's own timestamps, where encoders take none (pass_timestamps.rs).
    timing: Option<SpanWrites>,
    pipeline: &'a ComputePipeline,
    bind_group: &'a BindGroup,
    view_offset: u32,
    workgroups: UVec2,
    /// See [`resolve_timestamps`]; set on CPU adapters only.
    resolve_timestamps_eagerly: bool,
}

impl ViewportPass<'_> {
    /// Records the pass inside its own GPU timing span. The span's timestamps sit on the
    /// encoder around the pass, as Bevy's SSAO does: timestamps inside a compute pass are not
    /// available everywhere, and lavapipe writes them before the dispatch has run (0.04 ms for
    /// a 64-sample SSAO pass).
    fn record(&self, encoder: &mut CommandEncoder, diagnostics: &impl RecordDiagnostics) {
        let span = diagnostics.time_span(encoder, self.span_name.clone());
        if self.resolve_timestamps_eagerly {
            resolve_timestamps(encoder, diagnostics);
        }
        if let Some(timing) = &self.timing {
            timing.before(encoder);
        }
        {
            let mut pass = encoder.begin_compute_pass(&ComputePassDescriptor {
                label: Some(&self.span_name),
                timestamp_writes: self.timing.as_ref().map(SpanWrites::compute),
            });
            pass.set_pipeline(self.pipeline);
            pass.set_bind_group(0, self.bind_group, &[self.view_offset]);
            pass.dispatch_workgroups(self.workgroups.x, self.workgroups.y, 1);
        }
        span.end(encoder);
        if let Some(timing) = &self.timing {
            timing.after(encoder);
        }
        if self.resolve_timestamps_eagerly {
            resolve_timestamps(encoder, diagnostics);
        }
    }
}

/// Copies the AO texture into the view's [`AoOutputImage`](crate::inspect::AoOutputImage), if any.
pub(crate) fn copy_to_output_image_pass(
    view: ViewQuery<(
        &ExtractedCamera,
        &MainEntity,
        &ViewAoBindGroups,
        &ViewUniformOffset,
    )>,
    pipelines: Res<AoPipelines>,
    pipeline_cache: Res<PipelineCache>,
    timestamps: Option<Res<PassTimestamps>>,
    ctx: RenderContext,
) {
    let (camera, main_entity, bind_groups, view_offset) = view.into_inner();
    if let Some(copy) = &bind_groups.copy_to_image {
        let view = (camera, main_entity, view_offset);
        let (pipelines, timestamps) = ((&*pipelines, &*pipeline_cache), timestamps.as_deref());
        record_copy(view, copy, pipelines, timestamps, ctx);
    }
}

/// The copy into an [`AoOutputImage`](crate::inspect::AoOutputImage), whichever AO its bind group reads.
pub(super) fn record_copy(
    (camera, main_entity, view_offset): (&ExtractedCamera, &MainEntity, &ViewUniformOffset),
    copy: &CopyBinding,
    (pipelines, pipeline_cache): (&AoPipelines, &PipelineCache),
    timestamps: Option<&PassTimestamps>,
    mut ctx: RenderContext,
) {
    let (Some(size), Some(pipeline)) = (
        camera.physical_viewport_size,
        pipeline_cache.get_compute_pipeline(copy.pipeline),
    ) else {
        return;
    };
    let diagnostics = ctx.diagnostic_recorder();
    let diagnostics = diagnostics.as_deref();
    let span_name = AoPass::CopyToImage.span_name(main_entity.id());
    let pass = ViewportPass {
        timing: timestamps.and_then(|t| t.span(&span_name)),
        span_name,
        pipeline,
        bind_group: &copy.bind_group,
        view_offset: view_offset.offset,
        workgroups: super::plan::texel_workgroups(size),
        resolve_timestamps_eagerly: pipelines.cpu_adapter,
    };
    pass.record(ctx.command_encoder(), &diagnostics);
}

/// Replaces the view's image with the AO texture (the [`AoDebugView`](crate::AoDebugView)),
/// inside the camera's viewport only, so split-screen neighbours keep their pixels.
pub(crate) fn debug_view_pass(
    view: ViewQuery<(
        &ExtractedCamera,
        &MainEntity,
        &ViewTarget,
        &ViewAoPipelines,
        &ViewAoBindGroups,
    )>,
    ao_pipelines: Res<AoPipelines>,
    pipeline_cache: Res<PipelineCache>,
    timestamps: Option<Res<PassTimestamps>>,
    mut ctx: RenderContext,
) {
    let (camera, main_entity, target, pipelines, bind_groups) = view.into_inner();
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
    let span_name = AoPass::DebugView.span_name(main_entity.id());
    let encoder = ctx.command_encoder();
    let span = diagnostics.time_span(encoder, span_name.clone());
    if ao_pipelines.cpu_adapter {
        resolve_timestamps(encoder, &diagnostics);
    }
    let timing = timestamps.as_deref().and_then(|t| t.span(&span_name));
    if let Some(timing) = &timing {
        timing.before(encoder);
    }
    let mut pass = encoder.begin_render_pass(&RenderPassDescriptor {
        label: Some(&span_name),
        color_attachments: &[Some(RenderPassColorAttachment {
            view: destination,
            depth_slice: None,
            resolve_target: None,
            ops: Operations::default(),
        })],
        depth_stencil_attachment: None,
        timestamp_writes: timing.as_ref().map(SpanWrites::render),
        occlusion_query_set: None,
        multiview_mask: None,
    });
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
    drop(pass);
    span.end(encoder);
    if let Some(timing) = &timing {
        timing.after(encoder);
    }
    if ao_pipelines.cpu_adapter {
        resolve_timestamps(encoder, &diagnostics);
    }
}
