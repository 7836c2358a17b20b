//! The plan of a camera's compute passes: which passes run, in which order, what each reads and
//! writes. Pipelines, textures, bind groups, constants and timing spans are all derived from it,
//! so a new pass is one new entry here.

use crate::diagnostics::AoPass;
use crate::{AoAlgorithm, AoBlur, HbaoEstimator, NormalSource};

/// One of a view's AO textures (both target-sized, in the adapter's AO format).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AoTextureSlot {
    /// Written by the AO pass.
    Ao,
    /// The blurs' other texture, allocated only when a planned pass uses it.
    Scratch,
}

/// What a pass reads through its input binding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PassInput {
    /// Nothing (a fallback texture is bound).
    Nothing,
    /// Bevy's normal prepass texture.
    PrepassNormals,
    /// One of the view's AO textures.
    Texture(AoTextureSlot),
}

/// What changes a compute pass's shader: the pass, its loop bounds and its normal source.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub(crate) enum AoPassKey {
    /// SSAO (`hemisphere` false) or SSAO+ (true) with `kernel_size` samples.
    Kernel {
        hemisphere: bool,
        kernel_size: u32,
        prepass_normals: bool,
    },
    /// HBAO with an estimator and `directions` x `steps` samples.
    Hbao {
        estimator: HbaoEstimator,
        directions: u32,
        steps: u32,
        prepass_normals: bool,
    },
    /// The box blur over one noise tile.
    BlurBox,
    /// One direction of the bilateral blur.
    BlurBilateral { horizontal: bool },
    /// The [`AoFloorPass`](crate::diagnostics::AoFloorPass) benchmark.
    Floor,
}

impl AoPassKey {
    /// Whether the pass's shader reads a constants struct (binding 4).
    pub(crate) fn has_constants(self) -> bool {
        !matches!(self, Self::BlurBox | Self::Floor)
    }
}

/// One planned compute pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PlannedPass {
    /// Which pass (its timing span and report name).
    pub pass: AoPass,
    /// Its pipeline's specialization.
    pub key: AoPassKey,
    /// What it reads.
    pub input: PassInput,
    /// What it writes.
    pub output: AoTextureSlot,
}

/// A camera's compute passes, in the order they run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct PassPlan {
    passes: Vec<PlannedPass>,
}

impl PassPlan {
    /// The passes of sanitized settings: the AO pass, then zero to two blur passes; or the
    /// floor pass alone.
    pub(crate) fn new(algorithm: &AoAlgorithm, blur: &AoBlur, floor_only: bool) -> Self {
        use AoTextureSlot::{Ao, Scratch};
        if floor_only {
            let floor = PlannedPass {
                pass: AoPass::Floor,
                key: AoPassKey::Floor,
                input: PassInput::Nothing,
                output: Ao,
            };
            return Self {
                passes: vec![floor],
            };
        }
        let prepass = |normals: NormalSource| normals == NormalSource::Prepass;
        let (pass, key) = match *algorithm {
            AoAlgorithm::Ssao(s) => (
                AoPass::Ssao,
                AoPassKey::Kernel {
                    hemisphere: false,
                    kernel_size: s.kernel_size,
                    prepass_normals: false,
                },
            ),
            AoAlgorithm::SsaoPlus(s) => (
                AoPass::SsaoPlus,
                AoPassKey::Kernel {
                    hemisphere: true,
                    kernel_size: s.kernel_size,
                    prepass_normals: prepass(s.normals),
                },
            ),
            AoAlgorithm::Hbao(s) => (
                AoPass::Hbao,
                AoPassKey::Hbao {
                    estimator: s.estimator,
                    directions: s.directions,
                    steps: s.steps,
                    prepass_normals: prepass(s.normals),
                },
            ),
        };
        let input = match algorithm.reads_prepass_normals() {
            true => PassInput::PrepassNormals,
            false => PassInput::Nothing,
        };
        let mut passes = vec![PlannedPass {
            pass,
            key,
            input,
            output: Ao,
        }];
        let blur_pass = |pass, key, from, to| PlannedPass {
            pass,
            key,
            input: PassInput::Texture(from),
            output: to,
        };
        match blur {
            AoBlur::None => {}
            AoBlur::Box4x4 => {
                passes.push(blur_pass(AoPass::BlurBox, AoPassKey::BlurBox, Ao, Scratch))
            }
            AoBlur::Bilateral { .. } => passes.extend([
                blur_pass(
                    AoPass::BlurBilateralX,
                    AoPassKey::BlurBilateral { horizontal: true },
                    Ao,
                    Scratch,
                ),
                blur_pass(
                    AoPass::BlurBilateralY,
                    AoPassKey::BlurBilateral { horizontal: false },
                    Scratch,
                    Ao,
                ),
            ]),
        }
        Self { passes }
    }

    /// The passes, in order.
    pub(crate) fn passes(&self) -> &[PlannedPass] {
        &self.passes
    }

    /// The texture the last pass writes: what PBR, the copy and the debug view read.
    pub(crate) fn output(&self) -> AoTextureSlot {
        self.passes.last().map_or(AoTextureSlot::Ao, |p| p.output)
    }

    /// Whether any pass needs the scratch texture.
    pub(crate) fn uses_scratch(&self) -> bool {
        self.passes.iter().any(|p| {
            p.output == AoTextureSlot::Scratch
                || p.input == PassInput::Texture(AoTextureSlot::Scratch)
        })
    }

    /// The AO textures the plan allocates.
    pub(crate) fn texture_count(&self) -> u64 {
        1 + u64::from(self.uses_scratch())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{HbaoSettings, SsaoPlusSettings, SsaoSettings};

    fn passes(plan: &PassPlan) -> Vec<AoPass> {
        plan.passes().iter().map(|p| p.pass).collect()
    }

    #[test]
    fn every_blur_reads_what_the_pass_before_wrote() {
        for algorithm in [
            AoAlgorithm::Ssao(SsaoSettings::default()),
            AoAlgorithm::SsaoPlus(SsaoPlusSettings::default()),
            AoAlgorithm::Hbao(HbaoSettings::default()),
        ] {
            for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
                let plan = PassPlan::new(&algorithm, &blur, false);
                for pair in plan.passes().windows(2) {
                    assert_eq!(pair[1].input, PassInput::Texture(pair[0].output));
                }
                assert_eq!(plan.uses_scratch(), blur != AoBlur::None);
                let reads_normals = plan.passes()[0].input == PassInput::PrepassNormals;
                assert_eq!(reads_normals, algorithm.reads_prepass_normals());
            }
        }
    }

    #[test]
    fn output_is_where_the_last_pass_wrote() {
        let ssao = AoAlgorithm::Ssao(SsaoSettings::default());
        let box_plan = PassPlan::new(&ssao, &AoBlur::Box4x4, false);
        assert_eq!(box_plan.output(), AoTextureSlot::Scratch);
        assert_eq!(passes(&box_plan), [AoPass::Ssao, AoPass::BlurBox]);
        let bilateral = PassPlan::new(&ssao, &AoBlur::bilateral(), false);
        assert_eq!(bilateral.output(), AoTextureSlot::Ao);
        assert_eq!(
            passes(&bilateral),
            [AoPass::Ssao, AoPass::BlurBilateralX, AoPass::BlurBilateralY]
        );
        let floor = PassPlan::new(&ssao, &AoBlur::Box4x4, true);
        assert_eq!(passes(&floor), [AoPass::Floor]);
        assert_eq!(floor.texture_count(), 1);
    }
}
