//! GPU times where command encoders take no timestamps (WebGPU, and any adapter with
//! `TIMESTAMP_QUERY` but not `TIMESTAMP_QUERY_INSIDE_ENCODERS`): Bevy's spans then record CPU
//! times only, so each of our passes asks its descriptor to write timestamps at its beginning
//! and end, and the times reach the main world's `DiagnosticsStore` under the paths Bevy's
//! spans would have filled ([`gpu_time_path`](crate::diagnostics::gpu_time_path)), where
//! [`AoTimings`](crate::AoTimings) and the budget read them unchanged.
//!
//! A frame's timestamps go into one query set, resolved after Bevy's render phase, copied to a
//! buffer mapped after submission, and read a frame or more later (like Bevy's own spans).

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use bevy::diagnostic::{Diagnostic, DiagnosticMeasurement, DiagnosticPath, DiagnosticsStore};
use bevy::prelude::*;
use bevy::render::render_resource::{
    Buffer, BufferDescriptor, BufferUsages, CommandEncoder, CommandEncoderDescriptor,
    ComputePassDescriptor, MapMode, WgpuFeatures,
};
use bevy::render::renderer::{
    PendingCommandBuffers, RenderAdapterInfo, RenderDevice, RenderGraph, RenderGraphSystems,
    RenderQueue,
};
use wgpu::{
    ComputePassTimestampWrites, QuerySet, QuerySetDescriptor, QueryType, RenderPassTimestampWrites,
};

use crate::pass::span_gpu_time_path;

/// Timestamps one frame's query set holds: 2 per span on a GPU, 5 on a CPU driver (see
/// [`PassTimestamps::span`]); the most passes a frame of several AO cameras records is far
/// below either limit, and a span past it goes untimed.
const TIMESTAMPS_PER_FRAME: u32 = 256;
/// Bytes of one resolved timestamp.
const TIMESTAMP_BYTES: u64 = 8;
/// A frame's read buffer is being mapped.
const MAP_PENDING: u8 = 0;
/// Its map completed: the times can be read.
const MAP_DONE: u8 = 1;
/// Its map failed: the frame is reused without its times.
const MAP_FAILED: u8 = 2;

/// Whether passes must time themselves: the device has timestamp queries, but not inside
/// encoders, where Bevy's spans take theirs.
pub(crate) fn needed(device: &RenderDevice) -> bool {
    let features = device.features();
    features.contains(WgpuFeatures::TIMESTAMP_QUERY)
        && !features.contains(WgpuFeatures::TIMESTAMP_QUERY_INSIDE_ENCODERS)
}

/// GPU times in ms by diagnostic path, from the render world to the main world.
#[derive(Resource, Clone, Default)]
pub(crate) struct PassTimes(Arc<Mutex<Vec<(DiagnosticPath, f64)>>>);

/// Adds the render world's pass timestamps and the main world's system that files their times.
pub(crate) fn add_to(app: &mut App) {
    let times = PassTimes::default();
    app.insert_resource(times.clone())
        .add_systems(PreUpdate, file_pass_times);
    let Some(render_app) = app.get_sub_app_mut(bevy::render::RenderApp) else {
        return;
    };
    let world = render_app.world();
    let timestamps = PassTimestamps {
        device: world.resource::<RenderDevice>().clone(),
        period_ns: world.resource::<RenderQueue>().get_timestamp_period(),
        cpu_adapter: world.resource::<RenderAdapterInfo>().device_type
            == wgpu_types::DeviceType::Cpu,
        frames: Mutex::default(),
        times,
    };
    render_app.insert_resource(timestamps).add_systems(
        RenderGraph,
        (
            begin_frame.in_set(RenderGraphSystems::Begin),
            resolve_frame
                .after(RenderGraphSystems::Render)
                .before(RenderGraphSystems::Submit),
            finish_frame.in_set(RenderGraphSystems::Finish),
        ),
    );
}

/// Moves the render world's new times into `DiagnosticsStore`.
fn file_pass_times(times: Res<PassTimes>, store: Option<ResMut<DiagnosticsStore>>) {
    let Some(mut store) = store else {
        return;
    };
    let new = std::mem::take(&mut *times.0.lock().unwrap_or_else(|e| e.into_inner()));
    let time = Instant::now();
    for (path, value) in new {
        if store.get(&path).is_none() {
            store.add(Diagnostic::new(path.clone()).with_suffix("ms"));
        }
        if let Some(diagnostic) = store.get_mut(&path) {
            diagnostic.add_measurement(DiagnosticMeasurement { time, value });
        }
    }
}

/// One frame's query set, its buffers and the spans recorded into it.
struct FrameQueries {
    query_set: QuerySet,
    resolve: Buffer,
    read: Buffer,
    /// Timestamps written so far.
    used: u32,
    /// Each span's diagnostic path and its (begin, end) timestamp indices.
    spans: Vec<(DiagnosticPath, u32, u32)>,
    /// The read buffer's map: [`MAP_PENDING`], [`MAP_DONE`] or [`MAP_FAILED`].
    map: Arc<AtomicU8>,
}

/// Frames being recorded, waiting for their read-back, and free for reuse.
#[derive(Default)]
struct Frames {
    current: Option<FrameQueries>,
    submitted: Vec<FrameQueries>,
    free: Vec<FrameQueries>,
}

/// The render world's timestamp queries on pass boundaries (present only where [`needed`]).
#[derive(Resource)]
pub(crate) struct PassTimestamps {
    device: RenderDevice,
    period_ns: f32,
    /// lavapipe and other llvmpipe drivers fill a timestamp in at the next flush, which the next
    /// timestamp write triggers: each stamp then needs a throw-away write right after it.
    cpu_adapter: bool,
    frames: Mutex<Frames>,
    times: PassTimes,
}

/// The timestamp writes of one timed pass.
pub(crate) struct SpanWrites {
    query_set: QuerySet,
    /// Written by the pass's beginning, or (CPU driver) by an empty pass before it.
    begin: u32,
    end: u32,
    /// CPU driver: the throw-away indices that flush `begin` and `end`.
    flushes: Option<[u32; 3]>,
}

impl PassTimestamps {
    /// Timestamp writes for the pass of span `span_name`, whose time is filed under that span's
    /// GPU-time path; `None` once the frame's set is full.
    pub(crate) fn span(&self, span_name: &str) -> Option<SpanWrites> {
        let mut frames = self.frames.lock().unwrap_or_else(|e| e.into_inner());
        let frame = frames.current.as_mut()?;
        let needed = if self.cpu_adapter { 5 } else { 2 };
        if frame.used + needed > TIMESTAMPS_PER_FRAME {
            return None;
        }
        let first = frame.used;
        frame.used += needed;
        let writes = SpanWrites {
            query_set: frame.query_set.clone(),
            begin: first,
            end: first + 1,
            flushes: self
                .cpu_adapter
                .then_some([first + 2, first + 3, first + 4]),
        };
        frame
            .spans
            .push((span_gpu_time_path(span_name), writes.begin, writes.end));
        Some(writes)
    }

    fn new_frame(&self) -> FrameQueries {
        let buffer = |label: &str, usage: BufferUsages| {
            self.device.create_buffer(&BufferDescriptor {
                label: Some(label),
                size: u64::from(TIMESTAMPS_PER_FRAME) * TIMESTAMP_BYTES,
                usage,
                mapped_at_creation: false,
            })
        };
        FrameQueries {
            query_set: self
                .device
                .wgpu_device()
                .create_query_set(&QuerySetDescriptor {
                    label: Some("bevy_ao_pass_timestamps"),
                    ty: QueryType::Timestamp,
                    count: TIMESTAMPS_PER_FRAME,
                }),
            resolve: buffer(
                "bevy_ao_pass_timestamps_resolve",
                BufferUsages::QUERY_RESOLVE | BufferUsages::COPY_SRC,
            ),
            read: buffer(
                "bevy_ao_pass_timestamps_read",
                BufferUsages::COPY_DST | BufferUsages::MAP_READ,
            ),
            used: 0,
            spans: Vec::new(),
            map: Arc::default(),
        }
    }

    /// The times of a read-back frame, in ms by path.
    fn times_of(&self, frame: &FrameQueries) -> Vec<(DiagnosticPath, f64)> {
        let data = frame.read.slice(..).get_mapped_range();
        let stamp = |index: u32| {
            let at = index as usize * TIMESTAMP_BYTES as usize;
            let bytes: [u8; 8] = data[at..at + 8].try_into().expect("8 bytes");
            u64::from_le_bytes(bytes)
        };
        frame
            .spans
            .iter()
            .map(|(path, begin, end)| {
                let ticks = stamp(*end).saturating_sub(stamp(*begin));
                (path.clone(), ticks as f64 * f64::from(self.period_ns) / 1e6)
            })
            .collect()
    }
}

impl SpanWrites {
    /// On a CPU driver, an empty pass that writes the span's beginning and flushes it, so that
    /// it is stamped before the timed pass runs.
    pub(crate) fn before(&self, encoder: &mut CommandEncoder) {
        if let Some([flush, ..]) = self.flushes {
            self.empty_pass(encoder, self.begin, flush);
        }
    }

    /// On a CPU driver, an empty pass that flushes the span's end right after the timed pass.
    pub(crate) fn after(&self, encoder: &mut CommandEncoder) {
        if let Some([_, first, second]) = self.flushes {
            self.empty_pass(encoder, first, second);
        }
    }

    fn empty_pass(&self, encoder: &mut CommandEncoder, beginning: u32, end: u32) {
        encoder.begin_compute_pass(&ComputePassDescriptor {
            label: Some("bevy_ao_timestamp_flush"),
            timestamp_writes: Some(ComputePassTimestampWrites {
                query_set: &self.query_set,
                beginning_of_pass_write_index: Some(beginning),
                end_of_pass_write_index: Some(end),
            }),
        });
    }

    /// The timed compute pass's writes (its beginning only where [`before`](Self::before)
    /// does not write it).
    pub(crate) fn compute(&self) -> ComputePassTimestampWrites<'_> {
        ComputePassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: self.flushes.is_none().then_some(self.begin),
            end_of_pass_write_index: Some(self.end),
        }
    }

    /// The timed render pass's writes, as [`compute`](Self::compute).
    pub(crate) fn render(&self) -> RenderPassTimestampWrites<'_> {
        RenderPassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: self.flushes.is_none().then_some(self.begin),
            end_of_pass_write_index: Some(self.end),
        }
    }
}

/// Files the times of every frame whose read-back arrived, and opens this frame's query set.
fn begin_frame(timestamps: Res<PassTimestamps>) {
    let mut frames = timestamps.frames.lock().unwrap_or_else(|e| e.into_inner());
    let frames = &mut *frames;
    let (ready, waiting): (Vec<_>, Vec<_>) = frames
        .submitted
        .drain(..)
        .partition(|frame| frame.map.load(Ordering::Acquire) != MAP_PENDING);
    frames.submitted = waiting;
    for frame in ready {
        if frame.map.load(Ordering::Acquire) == MAP_DONE {
            let times = timestamps.times_of(&frame);
            frame.read.unmap();
            if let Ok(mut shared) = timestamps.times.0.lock() {
                shared.extend(times);
            }
        }
        frame.map.store(MAP_PENDING, Ordering::Release);
        frames.free.push(frame);
    }
    if let Some(unsubmitted) = frames.current.take() {
        frames.free.push(unsubmitted);
    }
    let mut current = frames.free.pop().unwrap_or_else(|| timestamps.new_frame());
    current.used = 0;
    current.spans.clear();
    frames.current = Some(current);
}

/// Resolves this frame's timestamps into its read buffer, after every pass was recorded.
fn resolve_frame(
    timestamps: Res<PassTimestamps>,
    device: Res<RenderDevice>,
    mut pending: ResMut<PendingCommandBuffers>,
) {
    let frames = timestamps.frames.lock().unwrap_or_else(|e| e.into_inner());
    let Some(frame) = frames.current.as_ref().filter(|f| f.used > 0) else {
        return;
    };
    let mut encoder = device.create_command_encoder(&CommandEncoderDescriptor {
        label: Some("bevy_ao_pass_timestamps_resolve"),
    });
    encoder.resolve_query_set(&frame.query_set, 0..frame.used, &frame.resolve, 0);
    let bytes = u64::from(frame.used) * TIMESTAMP_BYTES;
    encoder.copy_buffer_to_buffer(&frame.resolve, 0, &frame.read, 0, bytes);
    pending.push_encoder(encoder);
}

/// Maps the submitted frame's read buffer; its times are filed once the map completes.
fn finish_frame(timestamps: Res<PassTimestamps>) {
    let mut frames = timestamps.frames.lock().unwrap_or_else(|e| e.into_inner());
    let Some(frame) = frames.current.take() else {
        return;
    };
    if frame.used == 0 {
        frames.free.push(frame);
        return;
    }
    let map = frame.map.clone();
    frame
        .read
        .slice(..)
        .map_async(MapMode::Read, move |result| {
            let state = if result.is_ok() { MAP_DONE } else { MAP_FAILED };
            map.store(state, Ordering::Release);
        });
    frames.submitted.push(frame);
}
