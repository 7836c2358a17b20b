//! Deterministic sample kernels, generated on the CPU and uploaded once per settings change, and
//! the CPU twins of the shaders' noise and approximations.

use bevy::math::{Vec2, Vec3};

/// Seed of the kernel generator: every run and every machine gets the same kernel, so images are
/// reproducible and tests are stable.
pub const KERNEL_SEED: u64 = 0x5eed_a0a0_2024;

/// A small, fast, deterministic generator (SplitMix64); statistical quality is ample for kernels.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator starting from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform value in `[0, 1)` with 24 bits of precision.
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// `count` points inside the unit ball, for full-sphere SSAO.
///
/// Points are uniform in direction; their lengths grow from 0.1 to 1 with the index squared
/// (Crytek's scheme), so more samples land close to the surface point, where occlusion matters
/// most.
pub fn sphere_kernel(count: usize) -> Vec<Vec3> {
    let mut rng = SplitMix64::new(KERNEL_SEED);
    (0..count)
        .map(|i| {
            let direction = random_unit_vector(&mut rng);
            let t = (i as f32 + 1.0) / count as f32;
            let length = 0.1 + 0.9 * t * t;
            direction * length
        })
        .collect()
}

/// `count` points inside the unit hemisphere around +z, for SSAO+ (tangent space: the shader
/// turns +z to the surface normal). Directions are uniform over the hemisphere, lengths grow
/// from 0.1 to 1 with the index squared as in [`sphere_kernel`].
pub fn hemisphere_kernel(count: usize) -> Vec<Vec3> {
    sphere_kernel(count)
        .into_iter()
        .map(|p| Vec3::new(p.x, p.y, p.z.abs()))
        .collect()
}

/// CPU twin of `pcg_hash` in `ao_common.wgsl` (Jarzynski & Olano 2020).
pub fn pcg_hash(input: u32) -> u32 {
    let state = input.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

fn unit_float(hash: u32) -> f32 {
    (hash >> 8) as f32 / 16_777_216.0
}

/// CPU twin of `noise_tile_values` in `ao_common.wgsl`: three uniform values in [0, 1) that
/// repeat every 4x4 pixels.
pub fn noise_tile_values(x: u32, y: u32) -> [f32; 3] {
    let index = (y & 3) * 4 + (x & 3);
    let h = pcg_hash(index.wrapping_add(0x9e37_79b9));
    [
        unit_float(h),
        unit_float(pcg_hash(h)),
        unit_float(pcg_hash(h ^ 0x85eb_ca6b)),
    ]
}

/// The 4x4 Bayer matrix entry of a pixel, as `noise_tile_rotation` in `ao_common.wgsl` builds
/// it from bits (a table is a per-lane memory lookup on lavapipe): the bit-reversed interleave
/// of x ^ y and y.
fn bayer_4x4(x: u32, y: u32) -> u32 {
    let v = x ^ y;
    ((v & 1) << 3) | ((y & 1) << 2) | (v & 2) | ((y >> 1) & 1)
}

/// CPU twin of `noise_tile_rotation` in `ao_common.wgsl`: the rotation (in turns, 0..1) of the
/// pixel's samples, one of 16 evenly spaced strata per 4x4 tile.
pub fn noise_tile_rotation(x: u32, y: u32) -> f32 {
    (bayer_4x4(x, y) as f32 + 0.5) / 16.0
}

/// CPU twin of `noise_tile_direction` in `ao_common.wgsl`: the unit vector that the shaders
/// use at `pixel`, repeating every 4x4 pixels. Lets tests predict the shaders' output exactly.
pub fn noise_tile_direction(x: u32, y: u32) -> Vec3 {
    let r = noise_tile_values(x, y);
    let z = r[0] * 2.0 - 1.0;
    let phi = r[1] * std::f32::consts::TAU;
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// CPU twin of `temporal_shift` in `ao_common.wgsl` under `TEMPORAL_HISTORY`: the shift of the
/// rotation (turns) and of the step offset in frame `frame_count` of a history of `frames`. The
/// rotation turns by the base-2 radical inverse of the frame's index n in the cycle, so each
/// pixel's own frames spread over the whole half circle (a still pixel averages them), plus
/// (n + 1/2) / (16 frames) less the tile's 1/32, so the tile's 16 pixels over a cycle take
/// 16 x frames distinct angles; the offset moves by Sobol's second dimension.
pub fn history_stratum(frame_count: u32, frames: u32) -> [f32; 2] {
    let frames = frames.max(1);
    let n = frame_count % frames;
    let fine = (n as f32 + 0.5) / (16.0 * frames as f32) - 0.5 / 16.0;
    [radical_inverse(n) + fine, sobol_second(n)]
}

/// CPU twin of `slice_measure` in `ao_common.wgsl`: a slice's share of the cosine-weighted
/// hemisphere about the view-space normal `n`, seen along `v`, for the slice's unit axis
/// `ortho` (perpendicular to `v`): `n.v + (n.o) atan2(n.o, n.v)`, the cosine estimator's slice
/// weight (the projected normal's length times `cos(gamma) + gamma sin(gamma)`). Its mean over
/// the slice's angle is exactly 1 for every normal: with `n.v = cos(t)` and `n.o = sin(t)
/// cos(p)`, the mean over `p` of `cos(p) atan(tan(t) cos(p))` is `(1 - cos(t)) / sin(t)`.
pub fn slice_measure(n: Vec3, v: Vec3, ortho: Vec3) -> f32 {
    let along_view = n.dot(v);
    let along_ortho = n.dot(ortho);
    along_view + along_ortho * along_ortho.atan2(along_view)
}

/// CPU twin of `slice_axis` in `ao_common.wgsl`: the view-space axis of the slice through `v`
/// along the screen `direction` (pixel rows grow downwards).
pub fn slice_axis(direction: Vec2, v: Vec3) -> Vec3 {
    let axis = Vec3::new(direction.x, -direction.y, 0.0);
    (axis - v * axis.dot(v)).normalize()
}

/// CPU twin of `frame_weight` in `temporal.wgsl`: the mean [`slice_measure`] of the `slices`
/// slices at `rotation` (a fraction of the span between two, as `slice_rotation` gives it).
pub fn frame_weight(n: Vec3, v: Vec3, rotation: f32, slices: u32) -> f32 {
    let span = std::f32::consts::PI / slices as f32;
    (0..slices)
        .map(|k| {
            let angle = span * (rotation + k as f32);
            slice_measure(n, v, slice_axis(Vec2::new(angle.cos(), angle.sin()), v))
        })
        .sum::<f32>()
        / slices as f32
}

/// CPU twin of the temporal pass's blend: the weight of frame `frames` (1 after a reset) whose
/// [`frame_weight`] is `weight`, `weight / (frames - 1 + weight)`: the earlier frames' weights
/// are taken at their mean, 1, so the history is the weighted mean of its frames wherever
/// their weights average 1 (a stratified cycle). 1 on the first frame; `1 / frames` for equal
/// weights.
pub fn history_blend(weight: f32, frames: u32) -> f32 {
    match frames {
        0 | 1 => 1.0,
        _ => weight / ((frames - 1) as f32 + weight),
    }
}

/// The base-2 radical inverse of `n` in [0, 1), to 24 bits (`radical_inverse` in
/// `ao_common.wgsl`).
pub fn radical_inverse(n: u32) -> f32 {
    unit_float(n.reverse_bits())
}

/// Sobol's second dimension of index `n` in [0, 1), to 24 bits (`sobol_second` in
/// `ao_common.wgsl`): direction numbers 1/2 and then each the last xor half of it.
pub fn sobol_second(n: u32) -> f32 {
    let (mut direction, mut bits, mut i) = (1u32 << 31, 0u32, n);
    while i != 0 {
        if i & 1 != 0 {
            bits ^= direction;
        }
        i >>= 1;
        direction ^= direction >> 1;
    }
    unit_float(bits)
}

/// The cubic of `fast_acos` in `hbao.wgsl` (Abramowitz and Stegun 4.4.45): acos |c| is
/// sqrt(1 - |c|) times this polynomial in |c|, lowest power first.
pub const FAST_ACOS_COEFFICIENTS: [f32; 4] = [1.5707288, -0.2121144, 0.074261, -0.0187293];

/// The largest error of [`fast_acos`] in radians on [-1, 1], measured in f32 by the test
/// below (the polynomial's own bound is 6.8e-5 at c = 0, where it gives 1.5707288 for pi / 2).
pub const FAST_ACOS_MAX_ERROR: f32 = 7.0e-5;

/// `fast_acos` of `hbao.wgsl`: acos without a transcendental function, within
/// [`FAST_ACOS_MAX_ERROR`] radians, for the visibility bitmask's per-sample sector mapping.
/// Inputs are clamped to [-1, 1].
pub fn fast_acos(c: f32) -> f32 {
    let x = c.abs().min(1.0);
    let [k0, k1, k2, k3] = FAST_ACOS_COEFFICIENTS;
    let r = (1.0 - x).sqrt() * (k0 + x * (k1 + x * (k2 + x * k3)));
    if c < 0.0 { std::f32::consts::PI - r } else { r }
}

/// A march's sample is solid at least this many step spacings deep behind its front, whatever
/// the thickness says (`RESOLVED_GAP_SPACINGS` in `hbao.wgsl`): a march cannot tell a gap
/// between its samples narrower than about their spacing from solid, so a thinner slab would
/// leave open, between two sparse samples, what it cannot see. The multiple is measured
/// (`docs/benchmarks.md`).
pub const RESOLVED_GAP_SPACINGS: f32 = 1.5;

/// `step_spacing` of `hbao.wgsl`: pixels from sample `k` of a march of `steps` quadratically
/// spaced samples (at 1 + ((k + offset) / steps)^2 `reach` pixels) to the next.
pub fn step_spacing(k: u32, offset: f32, steps: u32, reach: f32) -> f32 {
    (2.0 * (k as f32 + offset) + 1.0) / (steps * steps) as f32 * reach
}

fn random_unit_vector(rng: &mut SplitMix64) -> Vec3 {
    loop {
        let p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        let length_squared = p.length_squared();
        if length_squared > 1.0e-4 && length_squared <= 1.0 {
            return p / length_squared.sqrt();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_kernel_lies_in_the_unit_ball_and_is_deterministic() {
        let kernel = sphere_kernel(256);
        assert_eq!(kernel, sphere_kernel(256));
        for p in &kernel {
            assert!(p.is_finite() && p.length() <= 1.0 + 1e-6, "{p}");
            assert!(p.length() >= 0.1 - 1e-6, "{p}");
        }
    }

    /// The kernel shaders split the kernel into near and far taps at the first point long
    /// enough to read the depth pyramid: that needs lengths in order.
    #[test]
    fn kernel_lengths_never_decrease() {
        for count in [1, 2, 16, 64, 256] {
            for kernel in [sphere_kernel(count), hemisphere_kernel(count)] {
                for pair in kernel.windows(2) {
                    assert!(pair[0].length() <= pair[1].length(), "{count}: {pair:?}");
                }
            }
        }
    }

    #[test]
    fn hemisphere_kernel_lies_in_the_upper_unit_hemisphere() {
        let kernel = hemisphere_kernel(256);
        for p in &kernel {
            assert!(p.z >= 0.0 && p.length() <= 1.0 + 1e-6, "{p}");
        }
        // Uniform directions over the hemisphere: the mean of z is 1/2 for unit vectors, so
        // the mean of z / |p| is 0.5 within 3 sigma = 3 * sqrt(1/12 / 256) = 0.054.
        let mean_cos = kernel.iter().map(|p| p.z / p.length()).sum::<f32>() / 256.0;
        assert!((mean_cos - 0.5).abs() < 0.054, "mean cosine {mean_cos}");
    }

    #[test]
    fn noise_tile_directions_are_unit_and_distinct() {
        let directions: Vec<Vec3> = (0..16)
            .map(|i| noise_tile_direction(i % 4, i / 4))
            .collect();
        for (i, d) in directions.iter().enumerate() {
            assert!((d.length() - 1.0).abs() < 1e-5, "{d}");
            assert_eq!(*d, noise_tile_direction(i as u32 % 4 + 4, i as u32 / 4 + 8));
            for e in &directions[..i] {
                assert!(d.distance(*e) > 1e-3, "repeated direction {d}");
            }
        }
    }

    /// The bit formula is the 4x4 Bayer matrix (Bayer 1973), row by row.
    #[test]
    fn bayer_bits_are_the_bayer_matrix() {
        const BAYER_4X4: [u32; 16] = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];
        let from_bits: Vec<u32> = (0..16).map(|i| bayer_4x4(i % 4 + 4, i / 4 + 8)).collect();
        assert_eq!(from_bits, BAYER_4X4);
    }

    /// Each 4x4 tile holds each of the 16 rotation strata exactly once, so the box blur averages
    /// evenly spaced rotations (a hashed rotation repeats some and misses others).
    #[test]
    fn noise_tile_rotations_are_the_16_strata() {
        let mut strata: Vec<u32> = (0..16)
            .map(|i| (noise_tile_rotation(i % 4 + 8, i / 4 + 4) * 16.0 - 0.5) as u32)
            .collect();
        strata.sort();
        assert_eq!(strata, (0..16).collect::<Vec<u32>>());
    }

    /// The rotation of one pixel (tile stratum b) in frame `frame` of a 16-frame history, in
    /// turns in [0, 1), as the shader's `fract(noise_tile_rotation + shift)`.
    fn history_rotation(b: u32, frame: u32) -> f32 {
        let turned = (b as f32 + 0.5) / 16.0 + history_stratum(frame, 16)[0];
        turned - turned.floor()
    }

    /// The first 2^k frames of a history's cycle give each pixel 2^k rotations in 2^k distinct
    /// strata of the half circle, counted from the pixel's own phase (a still pixel averages
    /// directions all round, not the sixteenth its tile stratum holds), and 2^k step offsets in
    /// 2^k distinct strata; a whole cycle (any 16 consecutive frames) gives a tile's 16 pixels 256 distinct rotations, one in each
    /// 1/256 of the turn, and (rotation, offset) pairs that form a (0, 2)-net. Shifting by a
    /// sixteenth of the radical inverse (each pixel stuck in its tile's stratum: measured skill
    /// 0.580 after 16 frames on the showcase where the mean of TAA's frames reaches 0.76),
    /// dropping the fine shift (16 angles per tile) or the Sobol dimension fails it.
    #[test]
    fn history_strata_fill_rotations_and_offsets_evenly() {
        let sorted = |mut v: Vec<u32>| {
            v.sort();
            v
        };
        for k in 0..=4u32 {
            let count = 1u32 << k;
            for start in [0, 16, 4096] {
                for b in [0, 5, 15] {
                    let frames = start..start + count;
                    let phase = (b as f32 + 0.5) / 16.0 - 0.5 / 16.0;
                    let rotations: Vec<u32> = frames
                        .clone()
                        .map(|f| {
                            let relative = history_rotation(b, f) - phase;
                            ((relative - relative.floor()) * count as f32) as u32
                        })
                        .collect();
                    let offsets: Vec<u32> = frames
                        .map(|f| (history_stratum(f, 16)[1] * count as f32) as u32)
                        .collect();
                    let all = (0..count).collect::<Vec<_>>();
                    assert_eq!(sorted(rotations), all, "k {k}, start {start}, b {b}");
                    assert_eq!(sorted(offsets), all, "k {k}, start {start}");
                }
            }
        }
        // A whole cycle: 256 distinct rotations per tile, and a (0, 2)-net of one pixel's
        // (rotation, offset) pairs in 4 x 4 boxes.
        for start in [0, 7] {
            let tile: Vec<u32> = (0..16)
                .flat_map(|b| {
                    (start..start + 16).map(move |f| (history_rotation(b, f) * 256.0) as u32)
                })
                .collect();
            assert_eq!(sorted(tile), (0..256).collect::<Vec<_>>(), "start {start}");
        }
        let mut cells: Vec<(u32, u32)> = (0..16)
            .map(|f| {
                let offset = history_stratum(f, 16)[1];
                ((history_rotation(0, f) * 4.0) as u32, (offset * 4.0) as u32)
            })
            .collect();
        cells.sort();
        cells.dedup();
        assert_eq!(cells.len(), 16);
        // The first frames' offsets are Sobol's 0, 1/2, 3/4, 1/4; a cycle of 16 repeats.
        let offsets: Vec<f32> = (0..4).map(|n| history_stratum(n, 16)[1]).collect();
        assert_eq!(offsets, [0.0, 0.5, 0.75, 0.25]);
        assert_eq!(history_stratum(21, 16), history_stratum(5, 16));
    }

    /// Bug this catches: a coefficient mistyped or a mirror lost (c < 0 would then give the
    /// acute angle): the error would exceed the documented bound somewhere on the grid.
    #[test]
    fn fast_acos_is_within_its_bound_of_acos_everywhere() {
        let steps = 1 << 20;
        let mut worst = (0.0f64, 0.0f64);
        for i in 0..=steps {
            let c = -1.0 + 2.0 * i as f64 / steps as f64;
            let error = (fast_acos(c as f32) as f64 - c.acos()).abs();
            if error > worst.0 {
                worst = (error, c);
            }
        }
        assert!(
            worst.0 <= FAST_ACOS_MAX_ERROR as f64,
            "fast_acos is {:.2e} off at c = {}",
            worst.0,
            worst.1
        );
        // The bound is tight: a looser one would hide a worse polynomial.
        assert!(
            worst.0 > 0.5 * FAST_ACOS_MAX_ERROR as f64,
            "{:.2e}",
            worst.0
        );
        assert_eq!(fast_acos(1.0), 0.0);
        assert_eq!(fast_acos(-1.0), std::f32::consts::PI);
    }

    /// `hbao.wgsl`'s declaration of the constant `name`, parsed on its own, and its value.
    fn shader_constant(name: &str) -> (naga::Module, naga::Handle<naga::Expression>) {
        let source = include_str!("render/shaders/hbao.wgsl");
        let start = source
            .find(&format!("const {name}"))
            .unwrap_or_else(|| panic!("hbao.wgsl declares {name}"));
        let end = start + source[start..].find(';').expect("the declaration ends") + 1;
        let module = naga::front::wgsl::parse_str(&source[start..end]).expect("it parses");
        let (_, constant) = module.constants.iter().next().expect("one constant");
        let init = constant.init;
        (module, init)
    }

    /// The value of an f32 literal expression of `module`.
    fn f32_literal(module: &naga::Module, value: naga::Handle<naga::Expression>) -> f32 {
        match module.global_expressions[value] {
            naga::Expression::Literal(naga::Literal::F32(v)) => v,
            ref other => panic!("not an f32 literal: {other:?}"),
        }
    }

    /// Bug this catches: the shader's polynomial edited without its twin (or the reverse): the
    /// Rust model and the bound above would then describe another function than the GPU runs.
    #[test]
    fn fast_acos_coefficients_are_the_shaders() {
        let (module, value) = shader_constant("FAST_ACOS_COEFFICIENTS");
        let naga::Expression::Compose { components, .. } = &module.global_expressions[value] else {
            panic!("FAST_ACOS_COEFFICIENTS is not an array literal")
        };
        let wgsl: Vec<f32> = components
            .iter()
            .map(|&c| f32_literal(&module, c))
            .collect();
        assert_eq!(wgsl, FAST_ACOS_COEFFICIENTS);
    }

    /// Bug this catches: the shader's multiple edited without its twin, which the render
    /// tests' CPU model of the march reads.
    #[test]
    fn resolved_gap_spacings_are_the_shaders() {
        let (module, value) = shader_constant("RESOLVED_GAP_SPACINGS");
        assert_eq!(f32_literal(&module, value), RESOLVED_GAP_SPACINGS);
    }

    /// Each spacing is the distance from one sample (at 1 + ((k + offset) / steps)^2 reach
    /// pixels) to the next, so at offset 0 they add up to the reach.
    #[test]
    fn step_spacings_sum_to_the_reach() {
        let (steps, reach) = (12, 90.0);
        let total: f32 = (0..steps).map(|k| step_spacing(k, 0.0, steps, reach)).sum();
        assert!((total - reach).abs() < 1e-4, "{total}");
        // Each is the distance between consecutive samples.
        let at = |k: u32, offset: f32| ((k as f32 + offset) / steps as f32).powi(2) * reach;
        let gap = at(4, 0.3) - at(3, 0.3);
        assert!((step_spacing(3, 0.3, steps, reach) - gap).abs() < 1e-4);
    }

    #[test]
    fn sphere_kernel_is_balanced_so_a_flat_plane_is_half_occluded() {
        // Half of a symmetric kernel lies below any plane through the centre: the +z share of a
        // 256-point kernel is binomial(256, 1/2), 3 sigma = 3 * 8 = 24 points.
        let kernel = sphere_kernel(256);
        let above = kernel.iter().filter(|p| p.z > 0.0).count() as i64;
        assert!((above - 128).abs() <= 24, "{above} of 256 above the plane");
        let mean = kernel.iter().copied().sum::<Vec3>() / kernel.len() as f32;
        assert!(mean.length() < 0.1, "kernel centroid {mean} is off-centre");
    }

    /// Normals from head-on to grazing (n.v from 1 down to 0.05), turned about the view vector.
    fn test_normals() -> Vec<Vec3> {
        let mut normals = Vec::new();
        for tilt in [0.0f32, 0.4, 0.9, 1.3, 1.52] {
            for turn in [0.0f32, 1.1, 2.5] {
                normals.push(Vec3::new(
                    tilt.sin() * turn.cos(),
                    tilt.sin() * turn.sin(),
                    tilt.cos(),
                ));
            }
        }
        normals
    }

    /// The slice measure is the cosine estimator's slice weight as `hbao.wgsl` computes it (the
    /// projected normal's length times cos(gamma) + gamma sin(gamma), gamma its angle from the
    /// view vector), and its mean over 4096 slice angles is 1 within 1e-4 for every normal
    /// (the quadrature's own error on the grazing kink is below that): frames of one slice each
    /// can then be weighted against a mean of 1. Dropping either term, or using the projected
    /// length alone (what the pass weighs on-screen steps by), fails.
    #[test]
    fn slice_measures_are_the_estimators_weights_and_average_one() {
        let v = Vec3::Z;
        for n in test_normals() {
            let mut sum = 0.0f64;
            let count = 4096;
            for i in 0..count {
                let angle = std::f32::consts::PI * (i as f32 + 0.5) / count as f32;
                let ortho = slice_axis(Vec2::new(angle.cos(), angle.sin()), v);
                let measure = slice_measure(n, v, ortho);
                let slice_normal = v.cross(ortho);
                let projected = n - slice_normal * n.dot(slice_normal);
                let gamma = projected.dot(ortho).atan2(projected.dot(v));
                let shader = projected.length() * (gamma.cos() + gamma * gamma.sin());
                assert!(
                    (measure - shader).abs() < 1e-5,
                    "{n}: {measure} against {shader}"
                );
                sum += f64::from(measure);
            }
            let mean = sum / f64::from(count);
            assert!((mean - 1.0).abs() < 1e-4, "{n}: mean slice measure {mean}");
        }
    }

    /// Over one cycle of the history's 16 strata a pixel's one-slice frames weigh 1 on
    /// average, for pixels across a 4x4 tile: the 16 angles are one per sixteenth of the half
    /// circle, each moved by its fine shift, so the error is a stratified quadrature's (worst
    /// 0.013, at the grazing n.v = 0.05 where the measure has a kink; asserted within 0.02), and
    /// the blend, which takes earlier frames at weight 1, is the weighted mean of the cycle. A
    /// sequence that keeps to half the circle fails it.
    #[test]
    fn a_cycle_of_one_slice_frames_weighs_one_on_average() {
        let v = Vec3::Z;
        for n in test_normals() {
            for (x, y) in [(0, 0), (1, 2), (3, 3)] {
                let mean = (0..16)
                    .map(|frame| {
                        let turned = noise_tile_rotation(x, y) + history_stratum(frame, 16)[0];
                        frame_weight(n, v, turned - turned.floor(), 1)
                    })
                    .sum::<f32>()
                    / 16.0;
                assert!((mean - 1.0).abs() < 0.02, "{n} at ({x}, {y}): {mean}");
            }
        }
    }

    /// Equal weights blend 1 / k (the plain mean); a first frame is taken whole whatever its
    /// weight; frames weighted 0.5 and 1.5 in a history of one earlier frame of weight 1 give
    /// exactly their weighted means.
    #[test]
    fn history_blend_is_the_weighted_running_mean() {
        for k in 1..=16 {
            assert!((history_blend(1.0, k) - 1.0 / k as f32).abs() < 1e-7);
        }
        assert_eq!(history_blend(0.3, 1), 1.0);
        assert_eq!(history_blend(0.0, 1), 1.0);
        assert!((history_blend(0.5, 2) - 0.5 / 1.5).abs() < 1e-7);
        assert!((history_blend(1.5, 2) - 1.5 / 2.5).abs() < 1e-7);
    }
}
