//! Names of the GPU timing spans the passes record. With Bevy's `RenderDiagnosticsPlugin`
//! added, each shows up in `DiagnosticsStore` under [`gpu_time_path`].

use bevy::diagnostic::DiagnosticPath;

use crate::AoAlgorithm;

/// Span of the full-sphere SSAO pass.
pub const SPAN_SSAO: &str = "bevy_ao/ssao";
/// Span of the hemisphere SSAO+ pass.
pub const SPAN_SSAO_PLUS: &str = "bevy_ao/ssao_plus";
/// Span of the HBAO pass.
pub const SPAN_HBAO: &str = "bevy_ao/hbao";
/// Span of the 4x4 box blur pass.
pub const SPAN_BLUR_BOX: &str = "bevy_ao/blur_box";
/// Span of the bilateral blur's horizontal pass.
pub const SPAN_BLUR_BILATERAL_X: &str = "bevy_ao/blur_bilateral_x";
/// Span of the bilateral blur's vertical pass.
pub const SPAN_BLUR_BILATERAL_Y: &str = "bevy_ao/blur_bilateral_y";
/// Span of the copy into an [`AoOutputImage`](crate::AoOutputImage).
pub const SPAN_COPY_TO_IMAGE: &str = "bevy_ao/copy_to_image";
/// Span of the [`AoDebugView`](crate::AoDebugView) pass.
pub const SPAN_DEBUG_VIEW: &str = "bevy_ao/debug_view";

/// The span of an algorithm's main AO pass.
pub fn span_for(algorithm: &AoAlgorithm) -> &'static str {
    match algorithm {
        AoAlgorithm::Ssao(_) => SPAN_SSAO,
        AoAlgorithm::SsaoPlus(_) => SPAN_SSAO_PLUS,
        AoAlgorithm::Hbao(_) => SPAN_HBAO,
    }
}

/// Every span the plugin records, for tools that list them.
pub const ALL_SPANS: [&str; 8] = [
    SPAN_SSAO,
    SPAN_SSAO_PLUS,
    SPAN_HBAO,
    SPAN_BLUR_BOX,
    SPAN_BLUR_BILATERAL_X,
    SPAN_BLUR_BILATERAL_Y,
    SPAN_COPY_TO_IMAGE,
    SPAN_DEBUG_VIEW,
];

/// Where `RenderDiagnosticsPlugin` stores a span's GPU time in milliseconds.
pub fn gpu_time_path(span: &str) -> DiagnosticPath {
    DiagnosticPath::new(format!("render/{span}/elapsed_gpu"))
}

#[cfg(test)]
mod tests {
    #[test]
    fn span_names_do_not_clash_with_bevys() {
        for span in [
            super::SPAN_SSAO,
            super::SPAN_COPY_TO_IMAGE,
            super::SPAN_DEBUG_VIEW,
        ] {
            assert!(span.starts_with("bevy_ao/"), "{span}");
        }
    }
}
