//! The screen-space limit: the reference's rays marched against the rasterised depth buffer.

use bevy::prelude::*;
use rayon::prelude::*;

use super::{ReferenceAo, ReferenceCamera, stratified_cosine_direction};
use bevy_ao::kernel::SplitMix64;

/// Parameters of the screen-space limit ([`screen_space_limit`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenLimitSettings {
    /// Ray length in world units: the AO radius, as for the reference.
    pub radius: f32,
    /// How far behind every visible surface the depth buffer's geometry is taken to extend.
    pub thickness: f32,
    /// Cosine-weighted rays per pixel, stratified on a square grid.
    pub rays_per_pixel: u32,
    /// Points tested along each ray.
    pub steps: u32,
    /// Seed of the per-pixel random streams.
    pub seed: u64,
}

impl Default for ScreenLimitSettings {
    fn default() -> Self {
        Self {
            radius: 0.5,
            thickness: 0.25,
            rays_per_pixel: 64,
            steps: 24,
            seed: 1,
        }
    }
}

/// The screen-space limit: what AO computed from one depth layer can know at best. The same
/// stratified cosine-weighted rays of length `radius` as the reference, from the rasterised
/// surface point (`view_depth`: view depth per pixel, 0 on sky) along the true normal
/// (`reference.normals`), marched against the depth buffer: a point is occluded when it lies
/// behind a visible surface by less than `thickness`. Points outside the view or in front of
/// sky are open (one depth layer cannot know better). 1 on sky.
pub fn screen_space_limit(
    reference: &ReferenceAo,
    camera: &ReferenceCamera,
    view_depth: &[f32],
    settings: &ScreenLimitSettings,
) -> Vec<f32> {
    let (width, height) = (camera.width, camera.height);
    let grid = (settings.rays_per_pixel.max(1) as f32).sqrt().ceil() as u32;
    let steps = settings.steps.max(1);
    let forward = camera.forward();
    let eye = camera.world_from_view.w_axis.truncate();
    let clip_from_world = camera.clip_from_view * camera.world_from_view.inverse();
    let surface_depth = |x: i64, y: i64| -> Option<f32> {
        if x < 0 || y < 0 || x >= i64::from(width) || y >= i64::from(height) {
            return None;
        }
        let depth = view_depth[(y * i64::from(width) + x) as usize];
        (depth.is_finite() && depth > 0.0).then_some(depth)
    };
    (0..width * height)
        .into_par_iter()
        .map(|index| {
            let (x, y) = (index % width, index / width);
            let Some(depth) = surface_depth(i64::from(x), i64::from(y)) else {
                return 1.0;
            };
            let normal = reference.normals[index as usize];
            if normal == Vec3::ZERO {
                return 1.0;
            }
            let (origin, direction) = camera.primary_ray(x, y);
            let point = origin
                + direction * ((depth - (origin - eye).dot(forward)) / direction.dot(forward));
            let (tangent, bitangent) = normal.any_orthonormal_pair();
            // The depth buffer holds depths at pixel centres only: a margin of 0.4 % of the
            // depth keeps a surface from occluding itself between centres. (Half a pixel's depth
            // step, the exact bound, hides contact occlusion: measured, it raised the limit's
            // bias_occluded on the report's scenes by 0.007 to 0.011 while only halving its
            // false occlusion, which stays under 0.008 and sits on floors seen near the horizon.)
            let margin = 4.0e-3 * depth;
            let mut rng = SplitMix64::new(settings.seed ^ (u64::from(index) << 20) ^ 0x5c5c);
            let mut escaped = 0u32;
            for i in 0..grid {
                for j in 0..grid {
                    let ray = stratified_cosine_direction(
                        (i, j, grid),
                        (tangent, bitangent, normal),
                        &mut rng,
                    );
                    let jitter = rng.next_f32();
                    let occluded = (0..steps).any(|k| {
                        let t = (k as f32 + jitter) / steps as f32 * settings.radius;
                        let p = point + ray * t;
                        let clip = clip_from_world * p.extend(1.0);
                        if clip.w <= 0.0 {
                            return false;
                        }
                        let ndc = clip.truncate() / clip.w;
                        let px = ((ndc.x * 0.5 + 0.5) * width as f32).floor() as i64;
                        let py = ((0.5 - ndc.y * 0.5) * height as f32).floor() as i64;
                        let Some(buffer) = surface_depth(px, py) else {
                            return false;
                        };
                        let behind = (p - eye).dot(forward) - buffer;
                        behind > margin && behind < settings.thickness
                    });
                    if !occluded {
                        escaped += 1;
                    }
                }
            }
            escaped as f32 / (grid * grid) as f32
        })
        .collect()
}
