//! Blocking copies of the plugin's render-world textures to the CPU, for tests and tools
//! (feature `inspect`, re-exported by [`crate::inspect`]): the depth pyramid, what the AO pass
//! wrote, the history, the back-face layers and the [`AoOutputImage`]. Each waits for the GPU,
//! so a game never calls them.

use bevy::prelude::*;
use bevy::render::render_resource::TextureFormat;
use bevy::render::renderer::RenderDevice;

use super::temporal::HistoryTexel;
use super::{ViewAoHistory, ViewAoTextures, plan, prepare};
use crate::inspect::AoOutputImage;

/// One level of a view's depth pyramid as read back: width, height and the linear view depth of
/// each texel (0 where its block holds no surface), row-major.
pub type DepthPyramidLevel = (u32, u32, Vec<f32>);

/// The view textures of the camera `camera` (a main-world entity) in the render world.
fn camera_textures(render_world: &mut World, camera: Entity) -> Option<&ViewAoTextures> {
    use bevy::render::sync_world::MainEntity;
    render_world
        .query::<(&MainEntity, &ViewAoTextures)>()
        .iter(render_world)
        .find(|(main, _)| main.id() == camera)
        .map(|(_, textures)| textures)
}

/// Reads back every level of the depth pyramid of the camera `camera` (a main-world entity)
/// from the render world, after a frame; `None` when it has none. A blocking copy for tests.
pub fn read_depth_pyramid(
    render_world: &mut World,
    camera: Entity,
) -> Option<Vec<DepthPyramidLevel>> {
    let texture = camera_textures(render_world, camera)?
        .depth_pyramid
        .clone()?
        .texture;
    let base = plan::depth_pyramid_base_of_atlas(UVec2::new(texture.width(), texture.height()));
    (0..plan::DEPTH_PYRAMID_LEVELS)
        .map(|level| {
            let (origin, size) = plan::depth_pyramid_level_rect(base, level);
            let values = read_f32_texels(render_world, &texture, origin, size)?;
            Some((size.x, size.y, values))
        })
        .collect()
}

/// Reads back the [`AoOutputImage`] of the camera `camera` (a main-world entity) as the last
/// frame's copy pass wrote it: the final AO and the view depth (0 on sky), row-major; `None`
/// until the image exists on the GPU. A blocking copy, so the values are exactly that frame's
/// (a `Readback` arrives frames later).
pub fn read_output_image(render_world: &mut World, camera: Entity) -> Option<(Vec<f32>, Vec<f32>)> {
    use bevy::render::render_asset::RenderAssets;
    use bevy::render::sync_world::MainEntity;
    use bevy::render::texture::GpuImage;
    let handle = render_world
        .query::<(&MainEntity, &AoOutputImage)>()
        .iter(render_world)
        .find(|(main, _)| main.id() == camera)?
        .1
        .0
        .clone();
    let texture = render_world
        .resource::<RenderAssets<GpuImage>>()
        .get(&handle)?
        .texture
        .clone();
    let size = UVec2::new(texture.width(), texture.height());
    let bytes = read_texel_bytes(render_world, &texture, UVec2::ZERO, size, 8)?;
    let value = |t: &[u8]| f32::from_le_bytes([t[0], t[1], t[2], t[3]]);
    Some(
        bytes
            .chunks_exact(8)
            .map(|t| (value(&t[..4]), value(&t[4..])))
            .unzip(),
    )
}

/// Reads back what the AO pass itself wrote this frame for the camera `camera` (a main-world
/// entity), before any blur or history: width, height and the texels row-major (the AO's
/// grid, target-sized at full resolution); `None` when it has no AO textures. A blocking copy
/// for tests.
pub fn read_ao_pass_output(
    render_world: &mut World,
    camera: Entity,
) -> Option<(u32, u32, Vec<f32>)> {
    let texture = camera_textures(render_world, camera)?.ao.texture.clone();
    let size = UVec2::new(texture.width(), texture.height());
    let values = match texture.format() {
        TextureFormat::R16Float => read_half_float_texels(render_world, &texture, size, 1)?,
        TextureFormat::R32Float => read_f32_texels(render_world, &texture, UVec2::ZERO, size)?,
        _ => read_texel_bytes(render_world, &texture, UVec2::ZERO, size, 1)?
            .into_iter()
            .map(|b| f32::from(b) / 255.0)
            .collect(),
    };
    Some((size.x, size.y, values))
}

/// Reads back the newest history of the camera `camera` (a main-world entity) after a frame:
/// width, height and the texels row-major, on the AO's grid; `None` without a history. A
/// blocking copy for tests.
pub fn read_history(
    render_world: &mut World,
    camera: Entity,
) -> Option<(u32, u32, Vec<HistoryTexel>)> {
    use bevy::render::sync_world::MainEntity;
    let texture = render_world
        .query::<(&MainEntity, &ViewAoHistory)>()
        .iter(render_world)
        .find(|(main, _)| main.id() == camera)?
        .1
        .written()
        .clone();
    let size = UVec2::new(texture.width(), texture.height());
    let bytes = read_texel_bytes(render_world, &texture, UVec2::ZERO, size, 4)?;
    let texels = bytes
        .chunks_exact(4)
        .map(|t| HistoryTexel::unpack(u32::from_le_bytes([t[0], t[1], t[2], t[3]])))
        .collect();
    Some((size.x, size.y, texels))
}

/// A view's back-face layers as read back: the linear view depth of the nearest and of the
/// farthest back face per texel (0 where none was drawn), row-major over the whole texture.
#[derive(Clone, Debug)]
pub struct BackFaceLayers {
    /// Texels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// The nearest back face's view depth.
    pub nearest: Vec<f32>,
    /// The farthest back face's view depth.
    pub farthest: Vec<f32>,
}

/// Reads back the back-face layers of the camera `camera` (a main-world entity) after a frame;
/// `None` when its plan renders no back faces. A blocking copy for tests.
pub fn read_back_face_layers(render_world: &mut World, camera: Entity) -> Option<BackFaceLayers> {
    use bevy::render::view::ExtractedView;
    let texture = camera_textures(render_world, camera)?
        .back_faces
        .clone()?
        .texture;
    let clip_from_view = render_world
        .query::<(&bevy::render::sync_world::MainEntity, &ExtractedView)>()
        .iter(render_world)
        .find(|(main, _)| main.id() == camera)?
        .1
        .clip_from_view;
    let size = UVec2::new(texture.width(), texture.height());
    let channels = read_half_float_texels(render_world, &texture, size, 2)?;
    // As `linear_depth_from_buffer` in ao_common.wgsl (perspective; 0 stays "none").
    let (p22, p32) = (clip_from_view.z_axis.z, clip_from_view.w_axis.z);
    let linear = |d: f32| match d > 0.0 {
        true => p32 / (d + p22),
        false => 0.0,
    };
    let (nearest, farthest) = channels
        .chunks_exact(2)
        .map(|t| {
            (
                linear(t[0]),
                if t[1] > 0.0 { linear(1.0 / t[1]) } else { 0.0 },
            )
        })
        .unzip();
    Some(BackFaceLayers {
        width: size.x,
        height: size.y,
        nearest,
        farthest,
    })
}

/// Copies the first `size` texels of a half-float texture of `channels` channels to the CPU as
/// `f32`, channels interleaved, blocking.
fn read_half_float_texels(
    render_world: &World,
    texture: &bevy::render::render_resource::Texture,
    size: UVec2,
    channels: u32,
) -> Option<Vec<f32>> {
    let bytes = read_texel_bytes(render_world, texture, UVec2::ZERO, size, 2 * channels)?;
    Some(
        bytes
            .chunks_exact(2)
            .map(|t| half::f16::from_le_bytes([t[0], t[1]]).to_f32())
            .collect(),
    )
}

/// Copies `size` texels of a single-channel 32-bit float texture (colour or depth) from
/// `origin` to the CPU, blocking.
fn read_f32_texels(
    render_world: &World,
    texture: &bevy::render::render_resource::Texture,
    origin: UVec2,
    size: UVec2,
) -> Option<Vec<f32>> {
    let bytes = read_texel_bytes(render_world, texture, origin, size, 4)?;
    Some(
        bytes
            .chunks_exact(4)
            .map(|t| f32::from_le_bytes([t[0], t[1], t[2], t[3]]))
            .collect(),
    )
}

/// The bytes of `size` texels of `texel_bytes` each from `origin`, rows packed, blocking.
fn read_texel_bytes(
    render_world: &World,
    texture: &bevy::render::render_resource::Texture,
    origin: UVec2,
    size: UVec2,
    texel_bytes: u32,
) -> Option<Vec<u8>> {
    use bevy::render::render_resource::*;
    use bevy::render::renderer::RenderQueue;

    let device = render_world.resource::<RenderDevice>().clone();
    let queue = render_world.resource::<RenderQueue>().clone();
    let extent = Extent3d {
        width: size.x,
        height: size.y,
        depth_or_array_layers: 1,
    };
    let stride = (size.x * texel_bytes).div_ceil(256) * 256;
    let buffer = device.create_buffer(&BufferDescriptor {
        label: Some("bevy_ao_texture_readback"),
        size: u64::from(stride * size.y),
        usage: BufferUsages::COPY_DST | BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&CommandEncoderDescriptor::default());
    encoder.copy_texture_to_buffer(
        prepare::texel_copy_at(texture, origin),
        TexelCopyBufferInfo {
            buffer: &buffer,
            layout: TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(stride),
                rows_per_image: None,
            },
        },
        extent,
    );
    queue.submit([encoder.finish()]);
    buffer.slice(..).map_async(MapMode::Read, |_| {});
    device.poll(PollType::wait_indefinitely()).ok()?;
    let data = buffer.slice(..).get_mapped_range().to_vec();
    let row_bytes = (size.x * texel_bytes) as usize;
    Some(
        (0..size.y as usize)
            .flat_map(|y| data[y * stride as usize..][..row_bytes].iter().copied())
            .collect(),
    )
}
