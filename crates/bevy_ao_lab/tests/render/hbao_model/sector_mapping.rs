//! The bitmask's sector mapping with `fast_acos` against the same mapping with the exact
//! acos in f64, on a dense grid of slices (gamma) and directions (c) on both sides.

use super::*;
use bevy_ao::kernel::FAST_ACOS_MAX_ERROR;

fn frame(gamma: f32, sign: f32) -> SliceFrame {
    SliceFrame {
        gamma,
        sign,
        lower: cosine_arc(gamma - 0.5 * PI, gamma),
        inverse_total: 1.0 / (gamma.cos() + gamma * gamma.sin()),
    }
}

/// The exact fraction of the slice's measure up to the direction of cosine `c`.
fn exact_fraction(gamma: f32, sign: f32, c: f32) -> f64 {
    let (gamma, sign, c) = (gamma as f64, sign as f64, c as f64);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let theta = (sign * c.acos()).clamp(gamma - half_pi, gamma + half_pi);
    let arc = |t: f64| (gamma.cos() + 2.0 * t * gamma.sin() - (2.0 * t - gamma).cos()) * 0.25;
    let total = gamma.cos() + gamma * gamma.sin();
    ((arc(gamma - half_pi) + sign * arc(theta)) / total).clamp(0.0, 1.0)
}

/// A direction at cosine `c` from the view vector +z, on the slice's side `sign` (the
/// fraction reads only its cosine).
fn direction(c: f32) -> Vec3 {
    Vec3::new((1.0 - c * c).max(0.0).sqrt(), 0.0, c)
}

/// The fraction moves by at most the acos error over the slice's measure (the measure's
/// slope in the angle is at most 1 and the measure at least 1), plus f32 rounding.
/// Bug this catches: `fast_acos` off its bound (a lost mirror gives errors of 1; a model
/// back on the exact acos fails the second assertion).
#[test]
fn the_fast_fraction_is_within_the_acos_bound_of_the_exact_one() {
    let bound = FAST_ACOS_MAX_ERROR as f64 + 2.0e-6;
    let mut worst = 0.0f64;
    for g in 0..=180 {
        let gamma = (g as f32 - 90.0) / 90.0 * 0.5 * PI * 0.999;
        for sign in [1.0, -1.0] {
            let frame = frame(gamma, sign);
            for i in 0..=4000 {
                let c = -1.0 + 2.0 * i as f32 / 4000.0;
                let fast = frame.fraction(Vec3::Z, direction(c)) as f64;
                worst = worst.max((fast - exact_fraction(gamma, sign, c)).abs());
            }
        }
    }
    assert!(
        worst <= bound,
        "the fast mapping is {worst:.2e} off (bound {bound:.2e})"
    );
    assert!(
        worst > 1.0e-6,
        "{worst:.2e}: the model no longer uses fast_acos"
    );
}

/// The sectors an arc sets are the exact mapping's, except where an exact end lies within
/// the fraction bound of a rounding boundary (k + 1/2 sectors): there, and only there, one
/// boundary sector may flip.
#[test]
fn the_fast_sectors_are_the_exact_ones_away_from_rounding_boundaries() {
    let bound = 32.0 * (FAST_ACOS_MAX_ERROR as f64 + 2.0e-6);
    let near_boundary = |f: f64| ((f * 32.0).fract() - 0.5).abs() <= bound;
    let mut hash = 0x1234_5678u32;
    let mut unit = || {
        hash = bevy_ao::kernel::pcg_hash(hash);
        hash as f32 / u32::MAX as f32
    };
    let (mut arcs, mut flipped) = (0, 0);
    for _ in 0..200_000 {
        let gamma = (unit() - 0.5) * PI * 0.999;
        let sign = if unit() < 0.5 { 1.0 } else { -1.0 };
        let (c_near, c_far) = (unit() * 2.0 - 1.0, unit() * 2.0 - 1.0);
        let frame = frame(gamma, sign);
        let fast = sector_bits(
            frame.fraction(Vec3::Z, direction(c_near)),
            frame.fraction(Vec3::Z, direction(c_far)),
        );
        let (a, b) = (
            exact_fraction(gamma, sign, c_near),
            exact_fraction(gamma, sign, c_far),
        );
        let exact = sector_bits(a as f32, b as f32);
        arcs += 1;
        if fast != exact {
            flipped += 1;
            assert!(
                near_boundary(a) || near_boundary(b),
                "gamma {gamma}, sign {sign}, c {c_near} to {c_far}: sectors {fast:032b} \
                 against {exact:032b} away from a boundary"
            );
            assert!((fast ^ exact).count_ones() <= 2, "{fast:032b} {exact:032b}");
        }
    }
    // Ends fall within the bound of a boundary with probability 2 x 2 x bound per arc.
    assert!(
        flipped as f64 <= 4.0 * bound * arcs as f64 * 1.5 + 10.0,
        "{flipped} of {arcs}"
    );
}
