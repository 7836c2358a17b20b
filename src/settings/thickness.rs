//! What a screen-space AO assumes lies behind the one depth layer it sees.

use bevy::prelude::*;

use super::ranges::{self, clamp_value};

/// The thickness of the surfaces a camera sees: how far behind a visible surface the space is
/// still solid. A depth buffer stores only the nearest surface, so every screen-space AO must
/// assume one; a ray that passes behind a surface, further back than this, is open.
///
/// Read by HBAO's [`Cosine`](crate::HbaoEstimator::Cosine) estimator, which then treats each
/// sample as a segment of solid between its front and back depth (a visibility bitmask of 32
/// sectors per slice) instead of a horizon. Sanitizing turns any other algorithm's setting into
/// `Infinite`, with a warning.
///
/// A finite thickness is a floor, not an exact depth, where the samples are sparse: the march
/// cannot tell a gap between two samples narrower than about their spacing from solid, so each
/// sample's solid runs at least 1.5 spacings deep ([`RESOLVED_GAP_SPACINGS`]). At 12 steps
/// (the high preset) that is 2 % of the radius at the first sample and a quarter of it at the
/// last; at the low preset's 4 steps a fifth to three quarters of it, so there far samples are
/// nearly `Infinite` and near ones keep their thickness.
///
/// [`RESOLVED_GAP_SPACINGS`]: crate::kernel::RESOLVED_GAP_SPACINGS
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoThickness {
    /// Every surface is solid all the way back (the horizon estimators' assumption): the space
    /// behind a sphere, a chair or a column reads as occluding; only occluders whose visible
    /// surface lies within the radius count. No extra cost.
    Infinite,
    /// Every surface is this many metres thick (in view depth). One guess for every object:
    /// thin chair legs and thick stairs cannot both be right.
    Constant(f32),
    /// The camera also renders its visible meshes with front faces culled, into a texture at
    /// the AO's resolution (4 bytes per texel: the nearest and the farthest back face, one
    /// depth-only pass): each pixel's solid ends at the farthest back face behind it where that
    /// lies within the radius of the visible surface (a prop of thin planks is solid through
    /// its hollow and its hidden parts, as every ray from outside finds it), else at the nearest
    /// (a pole before a wall is not a slab). Where there is no back face behind the visible
    /// surface (a single plane such as a floor patch, an open mesh, the sky), `fallback` metres
    /// are assumed, as for `Constant`. Skinned and morphed meshes are not drawn (the pass has
    /// only rest poses; they get the fallback), and transparent meshes count as solid.
    BackFaces {
        /// The thickness where no back face lies behind the visible surface, in metres.
        fallback: f32,
    },
}

impl Default for AoThickness {
    /// `Infinite`: what every estimator assumed before, and free.
    fn default() -> Self {
        Self::Infinite
    }
}

impl AoThickness {
    /// The constant thickness the report's screen-space limit also assumes, in metres.
    pub const DEFAULT_METRES: f32 = 0.25;

    /// Back faces, with [`Self::DEFAULT_METRES`] where a surface has none.
    pub fn back_faces() -> Self {
        Self::BackFaces {
            fallback: Self::DEFAULT_METRES,
        }
    }

    /// A short, stable name for logs and reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Infinite => "infinite",
            Self::Constant(_) => "constant",
            Self::BackFaces { .. } => "back_faces",
        }
    }

    /// The constant (or fallback) thickness in metres; infinite for `Infinite`.
    pub fn metres(&self) -> f32 {
        match *self {
            Self::Infinite => f32::INFINITY,
            Self::Constant(metres) => metres,
            Self::BackFaces { fallback } => fallback,
        }
    }

    /// A copy with the metres in [`ranges::THICKNESS`] (NaN becoming
    /// [`Self::DEFAULT_METRES`]), and one message per clamped value.
    pub(super) fn sanitized(&self, messages: &mut Vec<String>) -> Self {
        let clamp = |metres: f32, name: &str, messages: &mut Vec<String>| {
            clamp_value(
                metres,
                Self::DEFAULT_METRES,
                ranges::THICKNESS,
                name,
                messages,
            )
        };
        match *self {
            Self::Infinite => Self::Infinite,
            Self::Constant(metres) => Self::Constant(clamp(metres, "thickness", messages)),
            Self::BackFaces { fallback } => Self::BackFaces {
                fallback: clamp(fallback, "thickness fallback", messages),
            },
        }
    }
}
