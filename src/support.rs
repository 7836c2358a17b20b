//! Whether this device runs the plugin's AO at all: [`AoSupport`], decided once when the GPU
//! device exists, and the one warning a camera that asks for AO on a device without it gets.

use bevy::prelude::*;

use crate::AmbientOcclusion;

/// Whether the render device runs this crate's AO: a main-world resource the plugin inserts
/// once the GPU device exists (in `Plugin::finish`).
///
/// Where it says [`Unsupported`](AoSupport::Unsupported), a camera with [`AmbientOcclusion`]
/// renders exactly as without it: no pass runs and no prepass is added for it, and the plugin
/// logs one warning with the reason. Two things rule a device out: no compute shaders (WebGL2),
/// and fewer than 5 storage textures per shader stage (WebGPU's default limits), where Bevy's
/// SSAO plugin does not load and with it the PBR input this crate's AO reaches the lighting
/// through.
#[derive(Resource, Reflect, Clone, Debug, PartialEq, Eq, Default)]
#[reflect(Resource, Default, Debug, PartialEq, Clone)]
pub enum AoSupport {
    /// Cameras with [`AmbientOcclusion`] get AO.
    #[default]
    Supported,
    /// Cameras render without AO.
    Unsupported {
        /// What the device lacks, in a sentence.
        reason: String,
    },
}

impl AoSupport {
    /// Whether cameras get AO on this device.
    pub fn is_supported(&self) -> bool {
        matches!(self, AoSupport::Supported)
    }
}

/// Whether the device (or its absence) lets AO run: the main world's systems that add prepasses
/// for AO skip cameras on a device that runs none.
pub(crate) fn ao_supported(support: Option<Res<AoSupport>>) -> bool {
    support.is_none_or(|support| support.is_supported())
}

/// The one warning, when the first camera asks for AO on a device that runs none.
pub(crate) fn warn_about_unsupported_device(
    support: Option<Res<AoSupport>>,
    cameras: Query<Entity, Added<AmbientOcclusion>>,
    mut warned: Local<bool>,
) {
    let Some(AoSupport::Unsupported { reason }) = support.as_deref() else {
        return;
    };
    if *warned {
        return;
    }
    if let Some(camera) = cameras.iter().next() {
        *warned = true;
        warn!(
            "bevy_ao: no camera gets ambient occlusion on this device (camera {camera} asked \
             for it) because {reason}; cameras render as without it"
        );
    }
}
