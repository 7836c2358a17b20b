//! A view's tile importance ([`HbaoSampling::Adaptive`](crate::HbaoSampling)): one storage
//! buffer of atomic `u32`s that the HBAO pass alone reads, accumulates and clears, three frames
//! in rotation (`tile_importance` in hbao.wgsl), so that it lives as long as the view does.

use bevy::prelude::*;
use bevy::render::render_resource::{Buffer, BufferDescriptor, BufferUsages};
use bevy::render::renderer::RenderDevice;

/// The tile-importance buffer of one view, sized for its render target.
#[derive(Component)]
pub(crate) struct ViewAoImportance {
    /// Zeroed when created (wgpu zero-initialises buffers): no frame before, uniform slices.
    pub buffer: Buffer,
    /// Its size in bytes: a new buffer when the target's tiles change.
    pub bytes: u64,
}

impl ViewAoImportance {
    /// A zeroed buffer of `bytes` (from `importance_buffer_bytes` in plan.rs).
    pub(crate) fn new(device: &RenderDevice, bytes: u64) -> Self {
        let buffer = device.create_buffer(&BufferDescriptor {
            label: Some("bevy_ao_tile_importance"),
            size: bytes,
            // COPY_SRC: read back by the test harness.
            usage: BufferUsages::STORAGE | BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        Self { buffer, bytes }
    }
}
