//! Deterministic sample kernels, generated on the CPU and uploaded once per settings change.

use bevy::math::Vec3;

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
}
