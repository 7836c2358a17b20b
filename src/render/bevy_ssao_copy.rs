//! The copy of Bevy's own SSAO into an [`AoOutputImage`], so the lab compares Bevy's SSAO with
//! ours pixel for pixel: it reads the final (denoised) AO texture, the one pub field of Bevy's
//! `ScreenSpaceAmbientOcclusionResources`, on cameras that run Bevy's SSAO instead of ours.

use bevy::core_pipeline::prepass::ViewPrepassTextures;
use bevy::core_pipeline::schedule::{Core3d, Core3dSystems};
use bevy::pbr::ScreenSpaceAmbientOcclusionResources;
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::PipelineCache;
use bevy::render::renderer::{RenderContext, RenderDevice, ViewQuery};
use bevy::render::sync_world::MainEntity;
use bevy::render::texture::GpuImage;
use bevy::render::view::{ViewUniformOffset, ViewUniforms};
use bevy::render::{Render, RenderSystems};

use super::pass_timestamps::PassTimestamps;
use super::passes::record_copy;
use super::prepare::CopyBinding;
use super::{AoPipelines, ExtractedAo};
use crate::inspect::AoOutputImage;

/// Adds the copy's preparation and its pass.
pub(super) fn add_systems(render_app: &mut SubApp) {
    render_app.add_systems(
        Render,
        prepare_bevy_ssao_copy.in_set(RenderSystems::PrepareBindGroups),
    );
    // Bevy's `ssao` system is private: after the main pass its AO is certainly written.
    render_app.add_systems(
        Core3d,
        copy_bevy_ssao_to_output_image_pass
            .after(Core3dSystems::MainPass)
            .before(Core3dSystems::PostProcess),
    );
}

/// On a view that runs Bevy's own SSAO and has an [`AoOutputImage`]: the bind group that copies
/// Bevy's AO into that image, so tools compare Bevy's SSAO with ours pixel for pixel.
#[derive(Component)]
pub(crate) struct BevySsaoCopy(pub CopyBinding);

/// Builds each Bevy-SSAO view's [`BevySsaoCopy`] from Bevy's final (denoised) AO texture, the
/// one pub field of its resources. Refused, with one warning, for a viewport that is not the
/// whole render target: Bevy 0.19.1's SSAO then reads its depth from the wrong place (its
/// depth preprocessing maps `pixel / viewport size` over the target-sized prepass), so there
/// is no right AO to copy.
fn prepare_bevy_ssao_copy(
    mut commands: Commands,
    device: Res<RenderDevice>,
    pipeline_cache: Res<PipelineCache>,
    pipelines: Res<AoPipelines>,
    view_uniforms: Res<ViewUniforms>,
    images: Res<RenderAssets<GpuImage>>,
    stale: Query<Entity, With<BevySsaoCopy>>,
    views: Query<
        (
            Entity,
            &ExtractedCamera,
            &ScreenSpaceAmbientOcclusionResources,
            &ViewPrepassTextures,
            &AoOutputImage,
        ),
        Without<ExtractedAo>,
    >,
    mut warned_viewport: Local<bool>,
) {
    for view in &stale {
        commands.entity(view).remove::<BevySsaoCopy>();
    }
    let Some(view_binding) = view_uniforms.uniforms.binding() else {
        return;
    };
    for (view, camera, resources, prepass, output_image) in &views {
        let whole_target = camera.viewport.as_ref().is_none_or(|v| {
            v.physical_position == UVec2::ZERO
                && Some(v.physical_size) == camera.physical_target_size
        });
        if !whole_target {
            if !*warned_viewport {
                *warned_viewport = true;
                warn!(
                    "bevy_ao: Bevy's SSAO on a viewport smaller than its render target computes \
                     its AO from the wrong depth (Bevy 0.19.1); its AoOutputImage is not written"
                );
            }
            continue;
        }
        let Some(depth) = prepass.depth_view() else {
            continue;
        };
        let ao = &resources
            .screen_space_ambient_occlusion_texture
            .default_view;
        // Bevy's SSAO refuses MSAA: its depth is single-sampled.
        if let Some(copy) = pipelines.copy_binding(
            &device,
            &pipeline_cache,
            &images,
            camera,
            output_image,
            (depth, false),
            ao,
            view_binding.clone(),
        ) {
            commands.entity(view).insert(BevySsaoCopy(copy));
        }
    }
}

/// Copies Bevy's own SSAO output into the view's [`AoOutputImage`](crate::inspect::AoOutputImage).
pub(crate) fn copy_bevy_ssao_to_output_image_pass(
    view: ViewQuery<(
        &ExtractedCamera,
        &MainEntity,
        &BevySsaoCopy,
        &ViewUniformOffset,
    )>,
    pipelines: Res<AoPipelines>,
    pipeline_cache: Res<PipelineCache>,
    timestamps: Option<Res<PassTimestamps>>,
    ctx: RenderContext,
) {
    let (camera, main_entity, copy, view_offset) = view.into_inner();
    let view = (camera, main_entity, view_offset);
    let pipelines = (&*pipelines, &*pipeline_cache);
    record_copy(view, &copy.0, pipelines, timestamps.as_deref(), ctx);
}
