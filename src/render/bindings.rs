//! The bind group of the AO's compute passes, declared once: which bindings a pass has (from
//! its [`AoPassKey`]), at which index and under which WGSL name. The layout
//! (prepare/pipelines.rs) and the bind group (prepare/bind_groups.rs) are both built from
//! [`AoPassKey::bindings`]; a test checks every shader's declarations against it.

use crate::render::plan::AoPassKey;

/// One binding of group 0 of a compute pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PassBinding {
    /// The depth prepass (multisampled under MSAA).
    Depth,
    /// The pass's input: prepass normals, a dummy, or the AO it blurs, upsamples or blends.
    Input,
    /// The AO texture the pass writes.
    Output,
    /// Bevy's view uniform (dynamic offset).
    View,
    /// The pass's own constants struct (render/constants.rs).
    Constants,
    /// The depth pyramid's atlas, read by the AO passes that take far taps from it.
    DepthPyramid,
    /// The same atlas, written by the depth pyramid's own pass.
    DepthPyramidAtlas,
    /// The nearest and farthest back faces (back_faces.rs).
    BackFaceDepth,
    /// Bevy's motion-vector prepass (multisampled under MSAA).
    MotionVectors,
    /// Last frame's AO history.
    HistoryIn,
    /// This frame's AO history.
    HistoryOut,
    /// This frame's AO history again, read by the blur after it for each texel's frame count.
    HistoryFrames,
}

impl PassBinding {
    /// Every binding, in index order.
    #[cfg(test)]
    pub(crate) const ALL: [Self; 12] = [
        Self::Depth,
        Self::Input,
        Self::Output,
        Self::View,
        Self::Constants,
        Self::DepthPyramid,
        Self::DepthPyramidAtlas,
        Self::BackFaceDepth,
        Self::MotionVectors,
        Self::HistoryIn,
        Self::HistoryOut,
        Self::HistoryFrames,
    ];

    /// The binding's index in group 0, the same in every pass that has it.
    pub(crate) fn index(self) -> u32 {
        match self {
            Self::Depth => 0,
            Self::Input => 1,
            Self::Output => 2,
            Self::View => 3,
            Self::Constants => 4,
            Self::DepthPyramid => 5,
            Self::DepthPyramidAtlas => 6,
            Self::BackFaceDepth => 7,
            Self::MotionVectors => 8,
            Self::HistoryIn => 9,
            Self::HistoryOut => 10,
            Self::HistoryFrames => 11,
        }
    }

    /// The variable the shaders declare at this binding (pass_bindings.wgsl or the pass's own
    /// shader).
    #[cfg(test)]
    pub(crate) fn wgsl_name(self) -> &'static str {
        match self {
            Self::Depth => "depth_texture",
            Self::Input => "input_texture",
            Self::Output => "ao_output",
            Self::View => "view",
            Self::Constants => "constants",
            Self::DepthPyramid => "depth_pyramid",
            Self::DepthPyramidAtlas => "pyramid",
            Self::BackFaceDepth => "back_face_depth",
            Self::MotionVectors => "motion_vectors",
            Self::HistoryIn => "history_in",
            Self::HistoryOut => "history_out",
            Self::HistoryFrames => "history_frames",
        }
    }
}

impl AoPassKey {
    /// The bindings of the pass, in index order.
    pub(crate) fn bindings(self) -> Vec<PassBinding> {
        use PassBinding::*;
        match self {
            AoPassKey::DepthPyramid => vec![Depth, View, DepthPyramidAtlas],
            AoPassKey::Temporal { .. } => vec![
                Depth,
                Input,
                Output,
                View,
                Constants,
                MotionVectors,
                HistoryIn,
                HistoryOut,
            ],
            _ => {
                let mut bindings = vec![Depth, Input, Output, View];
                bindings.extend(self.has_constants().then_some(Constants));
                bindings.extend(self.reads_depth_pyramid().then_some(DepthPyramid));
                bindings.extend(self.reads_back_faces().then_some(BackFaceDepth));
                bindings.extend(self.reads_history_frames().then_some(HistoryFrames));
                bindings
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::HbaoEstimator;
    use crate::render::plan::ThicknessSource;

    /// Every `@group(0) @binding(i) var... name` a WGSL source declares (under any `#ifdef`).
    fn declarations(source: &str) -> Vec<(u32, String)> {
        source
            .lines()
            .filter_map(|line| {
                let rest = line.trim().strip_prefix("@group(0) @binding(")?;
                let (index, rest) = rest.split_once(')')?;
                let rest = rest.trim().strip_prefix("var")?;
                let rest = rest.trim_start_matches(|c: char| c != ' ').trim();
                let name = rest.split(':').next()?.trim();
                Some((index.parse().ok()?, name.to_string()))
            })
            .collect()
    }

    const SHARED: &str = include_str!("shaders/pass_bindings.wgsl");

    /// Each kind of pass (every flag that changes its bindings) with its own shader.
    fn passes() -> Vec<(AoPassKey, &'static str)> {
        let kernel = |depth_pyramid| AoPassKey::Kernel {
            hemisphere: true,
            kernel_size: 16,
            prepass_normals: true,
            depth_pyramid,
        };
        let hbao = |depth_pyramid, thickness| AoPassKey::Hbao {
            estimator: HbaoEstimator::Cosine,
            directions: 4,
            steps: 4,
            prepass_normals: true,
            depth_pyramid,
            thickness,
        };
        let ssao = include_str!("shaders/ssao.wgsl");
        let hbao_source = include_str!("shaders/hbao.wgsl");
        vec![
            (kernel(false), ssao),
            (kernel(true), ssao),
            (hbao(false, ThicknessSource::Infinite), hbao_source),
            (hbao(true, ThicknessSource::Constant), hbao_source),
            (hbao(false, ThicknessSource::BackFaces), hbao_source),
            (AoPassKey::BlurBox, include_str!("shaders/blur_box.wgsl")),
            (
                AoPassKey::BlurBilateral {
                    horizontal: true,
                    after_history: false,
                },
                include_str!("shaders/blur_bilateral.wgsl"),
            ),
            (
                AoPassKey::BlurBilateral {
                    horizontal: false,
                    after_history: true,
                },
                include_str!("shaders/blur_bilateral.wgsl"),
            ),
            (AoPassKey::Upsample, include_str!("shaders/upsample.wgsl")),
            (
                AoPassKey::Temporal {
                    frames: 8,
                    weighted_slices: 0,
                },
                include_str!("shaders/temporal.wgsl"),
            ),
            (
                AoPassKey::DepthPyramid,
                include_str!("shaders/depth_pyramid.wgsl"),
            ),
            (AoPassKey::Floor, include_str!("shaders/floor.wgsl")),
        ]
    }

    /// Each pass's shader (with the shared pass_bindings.wgsl it imports) declares every binding
    /// the layout and the bind group give it, at its index and under its name; and no shader
    /// declares a group-0 binding at an index or under a name this table does not know. Bugs
    /// caught: a binding renumbered in WGSL or in Rust alone, a pass given a binding its shader
    /// does not declare, a new binding declared in a shader but not here.
    #[test]
    fn every_pass_binding_is_declared_where_its_shader_reads_it() {
        for (key, source) in passes() {
            assert!(
                source.contains("#import bevy_ao::pass_bindings"),
                "{key:?}: its shader does not import pass_bindings.wgsl"
            );
            let declared: Vec<(u32, String)> = declarations(SHARED)
                .into_iter()
                .chain(declarations(source))
                .collect();
            for binding in key.bindings() {
                let wanted = (binding.index(), binding.wgsl_name().to_string());
                assert!(
                    declared.contains(&wanted),
                    "{key:?}: no `@group(0) @binding({}) var {}` in its shader",
                    wanted.0,
                    wanted.1
                );
            }
            for (index, name) in &declared {
                assert!(
                    PassBinding::ALL
                        .iter()
                        .any(|b| b.index() == *index && b.wgsl_name() == name),
                    "{key:?}: `@binding({index}) var {name}` is not in PassBinding"
                );
            }
        }
    }

    /// The bindings of a pass are in index order, each index at most once.
    #[test]
    fn bindings_are_ordered_and_unique() {
        for (key, _) in passes() {
            let indices: Vec<u32> = key.bindings().iter().map(|b| b.index()).collect();
            assert!(
                indices.windows(2).all(|w| w[0] < w[1]),
                "{key:?}: {indices:?}"
            );
        }
        let all: Vec<u32> = PassBinding::ALL.iter().map(|b| b.index()).collect();
        assert_eq!(all, (0..12).collect::<Vec<u32>>());
    }
}
