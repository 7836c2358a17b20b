//! A CPU model of full-sphere SSAO on box scenes: the same kernel, the same per-pixel mirror
//! and the same depth test as `ssao.wgsl`, but with the depth buffer replaced by exact ray
//! casts. Differences from the GPU come only from depth-buffer pixelation and float precision,
//! so the GPU must match it closely.

use bevy::prelude::*;
use bevy_ao::kernel::{
    hemisphere_kernel, noise_tile_direction, noise_tile_rotation, sphere_kernel,
};
use bevy_ao::{SsaoPlusSettings, SsaoSettings};

use crate::hbao_model::{DepthPyramid, PYRAMID_DISTANCE};
use crate::scenes::{CREASE_FLOOR, CREASE_WALL, Pinhole};

/// An axis-aligned solid box.
#[derive(Clone, Copy, Debug)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub fn from_center_size(center: Vec3, size: Vec3) -> Self {
        Self {
            min: center - size / 2.0,
            max: center + size / 2.0,
        }
    }

    /// Distances along a ray to where it enters and leaves the box, if it meets the box.
    fn span(&self, origin: Vec3, direction: Vec3) -> Option<(f32, f32)> {
        let inverse = direction.recip();
        let t0 = (self.min - origin) * inverse;
        let t1 = (self.max - origin) * inverse;
        let near = t0.min(t1).max_element();
        let far = t0.max(t1).min_element();
        (near <= far).then_some((near, far))
    }

    /// Distance along a ray to its entry into the box, if it enters in front of the origin.
    fn entry(&self, origin: Vec3, direction: Vec3) -> Option<f32> {
        let (near, _) = self.span(origin, direction)?;
        (near > 0.0).then_some(near)
    }

    /// Distance along a ray to its exit from the box (the back face it meets), if the ray
    /// passes through the box in front of the origin.
    pub fn exit(&self, origin: Vec3, direction: Vec3) -> Option<f32> {
        let (_, far) = self.span(origin, direction)?;
        (far > 0.0).then_some(far)
    }
}

/// The first surface a ray from `origin` hits, as a distance along `direction`.
pub fn first_hit(boxes: &[Aabb], origin: Vec3, direction: Vec3) -> Option<f32> {
    boxes
        .iter()
        .filter_map(|b| b.entry(origin, direction))
        .min_by(f32::total_cmp)
}

/// What `ssao.wgsl` computes at a pixel, before the intensity exponent; `None` for sky.
pub fn predicted_ssao(
    camera: &Pinhole,
    boxes: &[Aabb],
    settings: &SsaoSettings,
    x: u32,
    y: u32,
) -> Option<f32> {
    let eye = camera.transform.translation;
    let forward = camera.transform.forward().as_vec3();
    let ray = camera.pixel_ray(x, y);
    let origin = eye + ray * first_hit(boxes, eye, ray)?;
    let mirror = noise_tile_direction(x, y);
    let (mut occluded, mut valid) = (0u32, 0u32);
    for point in sphere_kernel(settings.kernel_size as usize) {
        let offset_view = point - 2.0 * point.dot(mirror) * mirror;
        let sample = origin + camera.transform.rotation * offset_view * settings.radius;
        let depth_of_sample = (sample - eye).dot(forward);
        if depth_of_sample <= 0.0 {
            continue;
        }
        let pixel = camera.project(sample);
        if !camera.contains(pixel) {
            continue;
        }
        valid += 1;
        let to_sample = (sample - eye).normalize();
        let Some(t) = first_hit(boxes, eye, to_sample) else {
            continue;
        };
        let depth_of_scene = (to_sample * t).dot(forward);
        if depth_of_sample - depth_of_scene >= settings.depth_bias {
            occluded += 1;
        }
    }
    Some(if valid == 0 {
        1.0
    } else {
        1.0 - occluded as f32 / valid as f32
    })
}

/// CPU twin of `tangent_frame` in `ao_common.wgsl`: the columns of the frame whose z is `n`.
fn tangent_frame(n: Vec3, rotation: f32) -> Mat3 {
    let helper = if n.x.abs() > 0.9 { Vec3::Y } else { Vec3::X };
    let tangent0 = (helper - n * helper.dot(n)).normalize();
    let bitangent0 = n.cross(tangent0);
    let angle = std::f32::consts::TAU * rotation;
    let tangent = tangent0 * angle.cos() + bitangent0 * angle.sin();
    Mat3::from_cols(tangent, n.cross(tangent), n)
}

/// What `ssao.wgsl` with `HEMISPHERE` (SSAO+) computes at pixel (x, y) of a surface with world
/// normal `normal`, before the intensity exponent; `None` for sky. The depth buffer is replaced
/// by exact ray casts through the centre of the pixel a sample lands in, as the shader reads it.
pub fn predicted_ssao_plus(
    camera: &Pinhole,
    boxes: &[Aabb],
    settings: &SsaoPlusSettings,
    pyramid: Option<&DepthPyramid>,
    normal: Vec3,
    x: u32,
    y: u32,
) -> Option<f32> {
    let eye = camera.transform.translation;
    let view_from_world = camera.transform.compute_affine().inverse();
    let view_z = |px: u32, py: u32| {
        let ray = camera.pixel_ray(px, py);
        first_hit(boxes, eye, ray).map(|t| view_from_world.transform_point3(eye + ray * t).z)
    };
    let ray = camera.pixel_ray(x, y);
    let origin = view_from_world.transform_point3(eye + ray * first_hit(boxes, eye, ray)?);
    let n = view_from_world.transform_vector3(normal).normalize();
    let frame = tangent_frame(n, noise_tile_rotation(x, y));
    // The shader's split: kernel points nominally PYRAMID_DISTANCE pixels away or more (their
    // length times the radius in pixels at the origin's depth) read the pyramid.
    let project_x = |view: Vec3| camera.project(camera.transform.transform_point(view)).x;
    let radius_pixels = (project_x(origin + Vec3::X * settings.radius) - project_x(origin)).abs();
    let (mut occluded, mut valid) = (0.0f32, 0u32);
    for point in hemisphere_kernel(settings.kernel_size as usize) {
        let sample = origin + frame * point * settings.radius;
        if -sample.z <= 0.0 {
            continue;
        }
        let world = camera.transform.transform_point(sample);
        let pixel = camera.project(world);
        if !camera.contains(pixel) {
            continue;
        }
        valid += 1;
        let (px, py) = (pixel.x as u32, pixel.y as u32);
        let far = point.length() * radius_pixels >= PYRAMID_DISTANCE;
        let scene_z = match pyramid {
            Some(pyramid) if far => {
                let distance =
                    (Vec2::new(px as f32, py as f32) - Vec2::new(x as f32, y as f32)).length();
                pyramid.tap(px, py, distance).map(|(_, depth)| -depth)
            }
            _ => view_z(px, py),
        };
        let Some(scene_z) = scene_z else {
            continue;
        };
        if scene_z >= sample.z + settings.depth_bias {
            let t = (settings.radius / (origin.z - scene_z).abs()).clamp(0.0, 1.0);
            occluded += t * t * (3.0 - 2.0 * t);
        }
    }
    Some(if valid == 0 {
        1.0
    } else {
        1.0 - occluded / valid as f32
    })
}

/// The crease scene as solids for the CPU model: the floor as a slab below y = 0, the wall.
pub fn crease_solids() -> Vec<Aabb> {
    let (floor_center, floor_size) = CREASE_FLOOR;
    vec![
        Aabb::from_center_size(
            floor_center - Vec3::Y * 0.5,
            Vec3::new(floor_size.x, 1.0, floor_size.y),
        ),
        Aabb::from_center_size(CREASE_WALL.0, CREASE_WALL.1),
    ]
}

/// View depth (distance along the camera's forward axis) of every pixel's surface, row-major;
/// `None` for sky.
pub fn depth_image(camera: &Pinhole, boxes: &[Aabb]) -> Vec<Option<f32>> {
    let eye = camera.transform.translation;
    let forward = camera.transform.forward().as_vec3();
    (0..camera.height)
        .flat_map(|y| (0..camera.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let ray = camera.pixel_ray(x, y);
            first_hit(boxes, eye, ray).map(|t| (ray * t).dot(forward))
        })
        .collect()
}

/// CPU twin of `blur_box.wgsl`: the weighted mean over the centred 5x5 window whose outer rows
/// and columns weigh 1/2 (one whole noise tile), sky excluded.
pub fn box_blur(ao: &[f32], depth: &[Option<f32>], width: u32, height: u32) -> Vec<f32> {
    let (w, h) = (width as i32, height as i32);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            if depth[(y * w + x) as usize].is_none() {
                return 1.0;
            }
            let (mut sum, mut weight_sum) = (0.0, 0.0);
            let edge = |d: i32| if d.abs() == 2 { 0.5 } else { 1.0 };
            for dy in -2..=2 {
                for dx in -2..=2 {
                    let (px, py) = (x + dx, y + dy);
                    if px < 0 || py < 0 || px >= w || py >= h {
                        continue;
                    }
                    let i = (py * w + px) as usize;
                    if depth[i].is_some() {
                        let weight = edge(dx) * edge(dy);
                        sum += ao[i] * weight;
                        weight_sum += weight;
                    }
                }
            }
            sum / f32::max(weight_sum, 1.0e-6)
        })
        .collect()
}

/// CPU twin of the two `blur_bilateral.wgsl` passes (horizontal, then vertical), on any grid:
/// `ao` and `depth` (view depth, `None` on sky) hold one value per texel.
pub fn bilateral_blur(
    ao: &[f32],
    depth: &[Option<f32>],
    width: u32,
    height: u32,
    radius: i32,
    sharpness: f32,
) -> Vec<f32> {
    let pass = |input: &[f32], axis: (i32, i32)| -> Vec<f32> {
        let (w, h) = (width as i32, height as i32);
        let sigma = (radius + 1) as f32 * 0.5;
        let falloff = 1.0 / (2.0 * sigma * sigma);
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                let Some(center) = depth[(y * w + x) as usize] else {
                    return 1.0;
                };
                let (mut sum, mut weights) = (0.0, 0.0);
                for r in -radius..=radius {
                    let (px, py) = (x + axis.0 * r, y + axis.1 * r);
                    if px < 0 || py < 0 || px >= w || py >= h {
                        continue;
                    }
                    let i = (py * w + px) as usize;
                    let Some(d) = depth[i] else {
                        continue;
                    };
                    let dd = (d - center) / center * sharpness;
                    let weight = (-(r * r) as f32 * falloff - dd * dd).exp2();
                    sum += input[i] * weight;
                    weights += weight;
                }
                sum / f32::max(weights, 1.0e-6)
            })
            .collect()
    };
    let horizontal = pass(ao, (1, 0));
    pass(&horizontal, (0, 1))
}

/// CPU twin of `upsample.wgsl`: `half` holds the half-resolution texels (texel g took pixel 2g;
/// `width.div_ceil(2)` per row), `depth` the full-resolution view depth (`None` on sky).
/// `depth_sharpness` is the shader's constant (20); 0 gives a depth-blind bilinear upsample.
pub fn upsample(
    half: &[f32],
    depth: &[Option<f32>],
    width: u32,
    height: u32,
    depth_sharpness: f32,
) -> Vec<f32> {
    let (w, h) = (width as i32, height as i32);
    let (gw, gh) = ((w + 1) / 2, (h + 1) / 2);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let Some(z) = depth[(y * w + x) as usize] else {
                return 1.0;
            };
            let (bx, by) = (x / 2, y / 2);
            let fraction = ((x - 2 * bx) as f32 * 0.5, (y - 2 * by) as f32 * 0.5);
            let (mut sum, mut weights) = (0.0, 0.0);
            let (mut nearest, mut nearest_difference) = (1.0, f32::MAX);
            for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (gx, gy) = (bx + dx, by + dy);
                let along = |d: i32, f: f32| if d == 1 { f } else { 1.0 - f };
                let bilinear = along(dx, fraction.0) * along(dy, fraction.1);
                if bilinear <= 0.0 || gx >= gw || gy >= gh {
                    continue;
                }
                let Some(texel_z) = depth[(2 * gy * w + 2 * gx) as usize] else {
                    continue;
                };
                let difference = (texel_z - z).abs() / z;
                let ao = half[(gy * gw + gx) as usize];
                if difference < nearest_difference {
                    nearest_difference = difference;
                    nearest = ao;
                }
                let d = difference * depth_sharpness;
                let weight = bilinear * (-d * d).exp2();
                sum += ao * weight;
                weights += weight;
            }
            if weights >= 1.0e-3 {
                sum / weights
            } else {
                nearest
            }
        })
        .collect()
}

/// The texels of the half-resolution grid of a full-resolution image: texel g is pixel 2g.
pub fn half_grid<T: Copy>(values: &[T], width: u32, height: u32) -> Vec<T> {
    let (gw, gh) = (width.div_ceil(2), height.div_ceil(2));
    (0..gh)
        .flat_map(|y| (0..gw).map(move |x| values[(2 * y * width + 2 * x) as usize]))
        .collect()
}
