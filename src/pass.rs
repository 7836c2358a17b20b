//! The identities of the GPU passes, which the render wiring, the timings and the budget all
//! name: [`AoPass`], its span names and diagnostic paths, and the [`AoFloorPass`] benchmark.

use bevy::diagnostic::DiagnosticPath;
use bevy::prelude::*;

use crate::AmbientOcclusion;

/// One timed GPU pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Reflect)]
#[cfg_attr(
    feature = "serialize",
    derive(serde::Serialize),
    serde(rename_all = "snake_case")
)]
pub enum AoPass {
    /// The [`AoFloorPass`] benchmark: read depth, write the AO texture, nothing else.
    Floor,
    /// The back faces of the camera's meshes, a depth-only raster pass
    /// ([`AoThickness::BackFaces`](crate::AoThickness)).
    BackFaces,
    /// The linear-depth pyramid the AO pass reads its far taps from.
    DepthPyramid,
    /// Full-sphere SSAO.
    Ssao,
    /// Normal-oriented hemisphere SSAO+.
    SsaoPlus,
    /// Horizon-based AO.
    Hbao,
    /// The 4x4 box blur.
    BlurBox,
    /// The bilateral blur's horizontal pass.
    BlurBilateralX,
    /// The bilateral blur's vertical pass.
    BlurBilateralY,
    /// The temporal accumulation into the reprojected history ([`AoTemporal`](crate::AoTemporal)).
    Temporal,
    /// Bevy's motion-vector prepass, which a history needs: Bevy records no span for it, so
    /// only the report fills it in, from frame times with and without it.
    MotionVectors,
    /// The depth-aware upsample from half resolution.
    Upsample,
    /// The copy into an [`AoOutputImage`](crate::inspect::AoOutputImage).
    CopyToImage,
    /// The [`AoDebugView`](crate::AoDebugView) pass.
    DebugView,
    /// Bevy's built-in SSAO (its three passes inside its one `ssao` span).
    BevySsao,
}

impl AoPass {
    /// Every pass, in the order a frame runs them.
    pub const ALL: [AoPass; 15] = [
        AoPass::Floor,
        AoPass::BackFaces,
        AoPass::DepthPyramid,
        AoPass::Ssao,
        AoPass::SsaoPlus,
        AoPass::Hbao,
        AoPass::BlurBox,
        AoPass::BlurBilateralX,
        AoPass::BlurBilateralY,
        AoPass::Temporal,
        AoPass::MotionVectors,
        AoPass::Upsample,
        AoPass::BevySsao,
        AoPass::CopyToImage,
        AoPass::DebugView,
    ];

    /// Short snake-case name, as used in span names and report columns.
    pub fn name(self) -> &'static str {
        match self {
            AoPass::Floor => "floor",
            AoPass::BackFaces => "back_faces",
            AoPass::DepthPyramid => "depth_pyramid",
            AoPass::Ssao => "ssao",
            AoPass::SsaoPlus => "ssao_plus",
            AoPass::Hbao => "hbao",
            AoPass::BlurBox => "blur_box",
            AoPass::BlurBilateralX => "blur_bilateral_x",
            AoPass::BlurBilateralY => "blur_bilateral_y",
            AoPass::Temporal => "temporal",
            AoPass::MotionVectors => "motion_vectors",
            AoPass::Upsample => "upsample",
            AoPass::CopyToImage => "copy_to_image",
            AoPass::DebugView => "debug_view",
            AoPass::BevySsao => "bevy_ssao",
        }
    }

    /// Whether the pass computes or blurs AO (the cost a game pays), as opposed to the tooling
    /// passes (copy, debug view).
    pub fn is_ao_work(self) -> bool {
        !matches!(self, AoPass::CopyToImage | AoPass::DebugView)
    }

    /// The span this pass records for a camera (a main-world entity). Bevy's SSAO records
    /// Bevy's own global `ssao` span.
    pub fn span_name(self, camera: Entity) -> String {
        match self {
            AoPass::BevySsao => BEVY_SSAO_SPAN.to_string(),
            _ => format!("bevy_ao/{camera}/{}", self.name()),
        }
    }
}

/// The span name of Bevy's built-in SSAO (global: Bevy records one per frame, not per camera).
pub const BEVY_SSAO_SPAN: &str = "ssao";

/// Where `RenderDiagnosticsPlugin` stores a pass's GPU time (ms) for a camera.
pub fn gpu_time_path(pass: AoPass, camera: Entity) -> DiagnosticPath {
    span_gpu_time_path(&pass.span_name(camera))
}

/// Where a span's GPU time is stored: Bevy's path for it, which the plugin's own pass
/// timestamps fill where Bevy's spans cannot (no timestamps inside encoders).
pub(crate) fn span_gpu_time_path(span_name: &str) -> DiagnosticPath {
    DiagnosticPath::new(format!("render/{span_name}/elapsed_gpu"))
}

/// Benchmark tool, on a camera with [`AmbientOcclusion`]: replaces its AO passes with one pass
/// that reads each pixel's depth and writes 1 (unoccluded) to the AO texture. Its time is the
/// floor under every AO algorithm on this device (touching every pixel once), and its image is
/// "no AO" for error comparisons.
#[derive(Component, Clone, Copy, Debug, Default, Reflect)]
#[reflect(Component, Default, Clone)]
#[require(AmbientOcclusion)]
pub struct AoFloorPass;
