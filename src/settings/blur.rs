//! The optional blur after the AO pass.

use bevy::prelude::*;

use super::ranges::{self, clamp_count, clamp_value};

/// The optional blur after the AO pass; any algorithm can use any blur. `Default` is the
/// default level's, [`AoBlur::bilateral`].
#[derive(Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoBlur {
    /// The raw AO, noise included.
    None,
    /// Average of one 4x4 noise tile, centred on the pixel (a 5x5 window whose outer rows and
    /// columns weigh 1/2): removes the noise pattern exactly on flat surfaces, blurs across
    /// edges (the classic SSAO blur).
    Box4x4,
    /// Depth-aware separable cross-bilateral blur (gl_ssao): Gaussian in screen space, weights
    /// falling off with the view-depth difference relative to the pixel's depth, so edges stay
    /// sharp and slanted floors stay blurred at every distance. With a history
    /// ([`AoTemporal::Accumulate`](crate::AoTemporal)) it runs after the history and narrows
    /// where the history is long: its Gaussian's variance over the texel's frames, down to
    /// [`AoBlur::HISTORY_MIN_SIGMA`].
    Bilateral {
        /// Half-width in pixels, 1 to [`MAX_BLUR_RADIUS`](crate::MAX_BLUR_RADIUS); at
        /// [`AoResolution::Half`](crate::AoResolution::Half) half as many texels (rounded up),
        /// so the blur covers the same part of the screen.
        radius: u32,
        /// How fast weights drop with the relative depth difference: a neighbour `1 /
        /// sharpness` of the pixel's depth nearer or farther weighs half. 40 (a 2.5 %
        /// difference) is the seed's per-metre 40 at a view depth of 1 m.
        sharpness: f32,
    },
}

impl Default for AoBlur {
    fn default() -> Self {
        Self::bilateral()
    }
}

impl AoBlur {
    /// The narrowest Gaussian (sigma in texels of the AO's grid) the bilateral blur after a
    /// history narrows to: a long history's mean still carries a per-texel error (its frames'
    /// strata are the same at a texel every cycle) that this much blur evens out.
    pub const HISTORY_MIN_SIGMA: f32 = 0.5;

    /// The seed's HBAO blur: radius 4 pixels, sharpness 40.
    pub fn bilateral() -> Self {
        Self::Bilateral {
            radius: 4,
            sharpness: 40.0,
        }
    }

    /// A short, stable name for logs, spans and reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Box4x4 => "box",
            Self::Bilateral { .. } => "bilateral",
        }
    }

    pub(super) fn sanitized(&self) -> (Self, Vec<String>) {
        let mut messages = Vec::new();
        let blur = match *self {
            Self::Bilateral { radius, sharpness } => Self::Bilateral {
                radius: clamp_count(radius, ranges::BLUR_RADIUS, "blur radius", &mut messages),
                sharpness: clamp_value(
                    sharpness,
                    40.0,
                    ranges::BLUR_SHARPNESS,
                    "blur sharpness",
                    &mut messages,
                ),
            },
            other => other,
        };
        (blur, messages)
    }
}
