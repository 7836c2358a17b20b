//! Main world to render world: which cameras run AO, with which (sanitized) settings, and which
//! render-world components go with a camera's AO when it goes.

use bevy::core_pipeline::prepass::NormalPrepass;
use bevy::ecs::query::QueryItem;
use bevy::prelude::*;
use bevy::render::extract_component::ExtractComponent;
use bevy::render::sync_component::SyncComponent;

use super::extracted::ExtractedAo;
use super::{ViewAoTextures, pbr_slot, prepare};
use crate::AmbientOcclusion;
use crate::pass::AoFloorPass;
use crate::settings::TaaCamera;

impl SyncComponent for AmbientOcclusion {
    type Target = (
        ExtractedAo,
        ViewAoTextures,
        prepare::ViewAoPipelines,
        prepare::ViewAoConstants,
        prepare::ViewAoBindGroups,
        pbr_slot::BorrowedSlot,
        super::ViewAoHistory,
    );
}

impl ExtractComponent for AmbientOcclusion {
    type QueryData = (
        &'static AmbientOcclusion,
        &'static Camera,
        &'static Msaa,
        Has<NormalPrepass>,
        Has<AoFloorPass>,
        TaaCamera,
    );
    type QueryFilter = With<Camera3d>;
    type Out = ExtractedAo;

    fn extract_component(
        (settings, camera, msaa, camera_has_normal_prepass, floor_only, taa): QueryItem<
            '_,
            '_,
            Self::QueryData,
        >,
    ) -> Option<Self::Out> {
        if !camera.is_active {
            return None;
        }
        let extracted = ExtractedAo {
            camera_has_normal_prepass,
            samples: msaa.samples(),
            ..ExtractedAo::of_settings(settings, floor_only, taa.keeps_history())
        };
        Some(extracted)
    }
}
