//! Render-world wiring: extraction of camera settings, preparation of pipelines, textures and
//! bind groups, and the passes in Bevy's `Core3d` schedule.

mod back_faces;
mod bevy_ssao_copy;
mod bindings;
mod constants;
mod extract;
mod extracted;
mod pass_timestamps;
pub(crate) mod passes;
pub(crate) mod pbr_slot;
pub(crate) mod plan;
mod prepare;
#[cfg(feature = "inspect")]
pub(crate) mod readback;
mod temporal;
mod warm_up;

use bevy::asset::{embedded_asset, load_embedded_asset};
use bevy::core_pipeline::schedule::{Core3d, Core3dSystems};
use bevy::prelude::*;
use bevy::render::extract_component::ExtractComponentPlugin;
use bevy::render::render_resource::{DownlevelFlags, TextureFormat, TextureUsages, WgpuFeatures};
use bevy::render::renderer::{RenderAdapter, RenderDevice};
use bevy::render::{GpuResourceAppExt, Render, RenderApp, RenderSystems};
use bevy::shader::load_shader_library;

use crate::inspect::{AoOutputImage, AoShaderChecks};
use crate::{AmbientOcclusion, AoDebugView, AoSupport};
pub(crate) use extracted::ExtractedAo;
pub(crate) use prepare::{AoPipelines, ViewAoTextures};
#[cfg(feature = "inspect")]
pub use temporal::HistoryTexel;
pub(crate) use temporal::ViewAoHistory;

/// The passes' shaders, loaded here beside their registration in [`build`]: the embedded-asset
/// macros resolve a shader's path from the file that names it.
pub(crate) struct AoShaders {
    /// The copy into an `AoOutputImage`.
    pub copy_to_image: Handle<Shader>,
    /// SSAO and SSAO+.
    pub ssao: Handle<Shader>,
    /// HBAO (its thesis estimators in the `hbao_thesis` library).
    pub hbao: Handle<Shader>,
    /// The 4x4 box blur.
    pub blur_box: Handle<Shader>,
    /// The bilateral blur, both directions.
    pub blur_bilateral: Handle<Shader>,
    /// The floor pass.
    pub floor: Handle<Shader>,
    /// The depth-aware upsample.
    pub upsample: Handle<Shader>,
    /// The depth pyramid.
    pub depth_pyramid: Handle<Shader>,
    /// The history.
    pub temporal: Handle<Shader>,
    /// The debug view (a fragment shader).
    pub debug_view: Handle<Shader>,
}

impl AoShaders {
    /// Handles of every pass's shader.
    pub(crate) fn load(world: &World) -> Self {
        Self {
            copy_to_image: load_embedded_asset!(world, "shaders/copy_to_image.wgsl"),
            ssao: load_embedded_asset!(world, "shaders/ssao.wgsl"),
            hbao: load_embedded_asset!(world, "shaders/hbao.wgsl"),
            blur_box: load_embedded_asset!(world, "shaders/blur_box.wgsl"),
            blur_bilateral: load_embedded_asset!(world, "shaders/blur_bilateral.wgsl"),
            floor: load_embedded_asset!(world, "shaders/floor.wgsl"),
            upsample: load_embedded_asset!(world, "shaders/upsample.wgsl"),
            depth_pyramid: load_embedded_asset!(world, "shaders/depth_pyramid.wgsl"),
            temporal: load_embedded_asset!(world, "shaders/temporal.wgsl"),
            debug_view: load_embedded_asset!(world, "shaders/debug_view.wgsl"),
        }
    }
}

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

/// Whether this device runs the passes (8x8 compute workgroups, 2 storage textures per pass)
/// and has the PBR slot they feed ([`pbr_slot::slot_available`]).
fn device_support(adapter: &RenderAdapter, device: &RenderDevice) -> AoSupport {
    let limits = device.limits();
    let compute = adapter
        .get_downlevel_capabilities()
        .flags
        .contains(DownlevelFlags::COMPUTE_SHADERS)
        && limits.max_compute_invocations_per_workgroup >= 64
        && limits.max_compute_workgroup_size_x >= 8
        && limits.max_compute_workgroup_size_y >= 8
        && limits.max_compute_workgroups_per_dimension > 0;
    if !compute {
        return AoSupport::Unsupported {
            reason: "the device has no compute shaders (WebGL2 has none; WebGPU and native \
                     backends do)"
                .into(),
        };
    }
    pbr_slot::slot_available(device)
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
    load_shader_library!(app, "shaders/hbao_thesis.wgsl");
    load_shader_library!(app, "shaders/history.wgsl");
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
    render_app
        .insert_resource(warm_ups)
        .init_resource::<AoRenderStats>();
    let support = device_support(
        render_app.world().resource::<RenderAdapter>(),
        render_app.world().resource::<RenderDevice>(),
    );
    let supported = support.is_supported();
    app.insert_resource(support);
    if !supported {
        // Nothing below runs: views keep their extracted settings, but no pass, texture or
        // PBR slot is made for them, so they render as without AO.
        return;
    }
    let render_app = app
        .get_sub_app_mut(RenderApp)
        .expect("the render app existed above");
    back_faces::add_to(render_app);
    render_app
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
    bevy_ssao_copy::add_systems(render_app);
    // Bevy's spans take GPU times only where encoders take timestamps; elsewhere (WebGPU) the
    // passes time themselves, for the same diagnostics.
    let timed = app.is_plugin_added::<bevy::render::diagnostic::RenderDiagnosticsPlugin>();
    let device = app.sub_app(RenderApp).world().resource::<RenderDevice>();
    if timed && pass_timestamps::needed(device) {
        pass_timestamps::add_to(app);
    }
}
