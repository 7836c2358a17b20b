//! Render-world wiring: extraction of camera settings, preparation of pipelines, textures and
//! bind groups, and the passes in Bevy's `Core3d` schedule.

mod back_faces;
mod constants;
mod extract;
pub(crate) mod passes;
pub(crate) mod pbr_slot;
pub(crate) mod plan;
mod prepare;
mod temporal;
mod warm_up;

use bevy::asset::embedded_asset;
use bevy::core_pipeline::schedule::{Core3d, Core3dSystems};
use bevy::prelude::*;
use bevy::render::extract_component::ExtractComponentPlugin;
use bevy::render::render_resource::{TextureFormat, TextureUsages, WgpuFeatures};
use bevy::render::renderer::{RenderAdapter, RenderDevice};
use bevy::render::{GpuResourceAppExt, Render, RenderApp, RenderSystems};
use bevy::shader::load_shader_library;

use crate::inspect::{AoOutputImage, AoShaderChecks};
use crate::{AmbientOcclusion, AoDebugView};
pub(crate) use extract::ExtractedAo;
pub(crate) use prepare::{AoPipelines, ViewAoTextures};
#[cfg(feature = "harness")]
pub use temporal::HistoryTexel;
pub(crate) use temporal::ViewAoHistory;

/// Render-world counters of what the plugin prepared in the last frame, for tests and tools
/// (read it from the render sub-app's world).
#[derive(Resource, Default, Debug, Clone, Copy, PartialEq, Eq)]
pub struct AoRenderStats {
    /// Views that ran AO.
    pub views: usize,
    /// Bytes of AO textures the plugin holds for those views.
    pub ao_texture_bytes: u64,
}

/// The format of every AO texture on a device: the narrowest one a compute shader can write.
/// R8Unorm where the device stores it (one byte per texel; visibility steps of 1/255 sit below
/// what indirect light shows and the blurs' noise), else R16Float (11 mantissa bits), else
/// R32Float. [`AoShaderChecks::flag_non_finite`] writes -1, which only a float format keeps,
/// so it skips R8Unorm.
pub fn ao_texture_format(
    adapter: &RenderAdapter,
    device: &RenderDevice,
    checks: AoShaderChecks,
) -> TextureFormat {
    // Beyond WebGPU's storage formats: the device must honour the adapter's own format table.
    let adapter_formats = device
        .features()
        .contains(WgpuFeatures::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES);
    let storable = |format: TextureFormat| {
        adapter_formats
            && adapter
                .get_texture_format_features(format)
                .allowed_usages
                .contains(TextureUsages::STORAGE_BINDING)
    };
    if !checks.flag_non_finite && storable(TextureFormat::R8Unorm) {
        TextureFormat::R8Unorm
    } else if storable(TextureFormat::R16Float) {
        TextureFormat::R16Float
    } else {
        TextureFormat::R32Float
    }
}

/// Bytes of the AO textures the plugin holds for a camera with these settings (what
/// [`AoRenderStats::ao_texture_bytes`] counts) on a render target of `target` pixels, in
/// `format` ([`ao_texture_format`]); any viewport of that target holds the same.
pub fn ao_texture_bytes(settings: &AmbientOcclusion, target: UVec2, format: TextureFormat) -> u64 {
    let plan = plan::PassPlan::new(&settings.sanitized().0, false);
    let texel_bytes = u64::from(format.block_copy_size(None).unwrap_or(4));
    plan.texture_bytes(target, texel_bytes)
}

/// Registers shaders and extraction (called from `Plugin::build`).
pub(crate) fn build(app: &mut App) {
    load_shader_library!(app, "shaders/ao_common.wgsl");
    load_shader_library!(app, "shaders/pass_bindings.wgsl");
    embedded_asset!(app, "shaders/ssao.wgsl");
    embedded_asset!(app, "shaders/hbao.wgsl");
    embedded_asset!(app, "shaders/blur_box.wgsl");
    embedded_asset!(app, "shaders/blur_bilateral.wgsl");
    embedded_asset!(app, "shaders/copy_to_image.wgsl");
    embedded_asset!(app, "shaders/debug_view.wgsl");
    embedded_asset!(app, "shaders/floor.wgsl");
    embedded_asset!(app, "shaders/upsample.wgsl");
    embedded_asset!(app, "shaders/depth_pyramid.wgsl");
    embedded_asset!(app, "shaders/back_faces.wgsl");
    embedded_asset!(app, "shaders/temporal.wgsl");
    back_faces::build(app);
    app.add_plugins((
        ExtractComponentPlugin::<AmbientOcclusion>::default(),
        ExtractComponentPlugin::<AoDebugView>::default(),
        ExtractComponentPlugin::<AoOutputImage>::default(),
    ));
}

/// Adds render-world resources and systems once the GPU device exists (`Plugin::finish`).
pub(crate) fn finish(app: &mut App) {
    let checks = app.world().get_resource::<AoShaderChecks>().copied();
    let warm_ups = app
        .world()
        .get_resource::<crate::budget::AoWarmUps>()
        .cloned()
        .unwrap_or_default();
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    if let Some(checks) = checks {
        render_app.insert_resource(checks);
    }
    render_app.insert_resource(warm_ups);
    if !pbr_slot::slot_available(render_app.world().resource::<RenderDevice>()) {
        warn!(
            "bevy_ao: this GPU has too few storage textures per shader stage for Bevy's PBR \
             ambient-occlusion input; cameras render without AO"
        );
        return;
    }
    back_faces::add_to(render_app);
    render_app
        .init_resource::<AoRenderStats>()
        .init_gpu_resource::<AoPipelines>()
        .init_gpu_resource::<bevy::render::render_resource::SpecializedComputePipelines<AoPipelines>>()
        .init_gpu_resource::<bevy::render::render_resource::SpecializedRenderPipelines<AoPipelines>>()
        .add_systems(
            Render,
            (
                prepare::prepare_ao_pipelines.in_set(RenderSystems::Prepare),
                warm_up::warm_up_ao_pipelines.in_set(RenderSystems::Prepare),
                prepare::prepare_ao_textures.in_set(RenderSystems::PrepareResources),
                prepare::prepare_ao_bind_groups.in_set(RenderSystems::PrepareBindGroups),
            ),
        )
        .add_systems(
            Core3d,
            (
                (
                    back_faces::back_face_pass,
                    passes::ambient_occlusion_pass,
                    passes::copy_to_output_image_pass,
                )
                    .chain()
                    .after(Core3dSystems::Prepass)
                    .before(Core3dSystems::MainPass),
                passes::debug_view_pass
                    .after(Core3dSystems::PostProcess)
                    .before(bevy::core_pipeline::upscaling::upscaling),
            ),
        );
    pbr_slot::add_systems(render_app);
}

/// One level of a view's depth pyramid as read back: width, height and the linear view depth of
/// each texel (0 where its block holds no surface), row-major.
#[cfg(feature = "harness")]
pub type DepthPyramidLevel = (u32, u32, Vec<f32>);

/// The view textures of the camera `camera` (a main-world entity) in the render world.
#[cfg(feature = "harness")]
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
#[cfg(feature = "harness")]
pub(crate) fn read_depth_pyramid(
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
#[cfg(feature = "harness")]
pub(crate) fn read_output_image(
    render_world: &mut World,
    camera: Entity,
) -> Option<(Vec<f32>, Vec<f32>)> {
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
#[cfg(feature = "harness")]
pub(crate) fn read_ao_pass_output(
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
#[cfg(feature = "harness")]
pub(crate) fn read_history(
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
#[cfg(feature = "harness")]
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
#[cfg(feature = "harness")]
pub(crate) fn read_back_face_layers(
    render_world: &mut World,
    camera: Entity,
) -> Option<BackFaceLayers> {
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
#[cfg(feature = "harness")]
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
#[cfg(feature = "harness")]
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
#[cfg(feature = "harness")]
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
