//! A CPU model of `hbao.wgsl` on box scenes. In `Sampling::Shader` it is the shader's twin: the
//! same slices, noise, sample pixels and estimator arithmetic, with the depth buffer replaced by
//! exact ray casts through pixel centres (which is what the rasteriser stores), far taps read
//! from the same depth pyramid (`depth_pyramid.wgsl`, built here from those ray casts) and the
//! exact face normal in place of the reconstructed one (equal on planes). In
//! `Sampling::Continuum` it
//! evaluates the estimator's own integral: many slices, many steps, exact sub-pixel positions,
//! so sampling error vanishes and what remains is the estimator's definition on exact geometry.
//! With a constant thickness it models the cosine estimator's visibility bitmask (`THICKNESS`).

use std::f32::consts::{PI, TAU};

use bevy::prelude::*;
use bevy_ao::kernel::{
    RESOLVED_GAP_SPACINGS, fast_acos, frame_weight, history_stratum, noise_tile_rotation,
    noise_tile_values, step_spacing,
};
use bevy_ao::{HbaoEstimator, HbaoSettings};

use crate::scenes::Pinhole;
use crate::ssao_model::{Aabb, first_hit};

/// How the model samples.
#[derive(Clone, Copy, Debug)]
pub enum Sampling<'a> {
    /// Exactly as the shader: its slices, steps, noise and pixel rounding, far taps from the
    /// depth pyramid where it reads one.
    Shader(Option<&'a DepthPyramid>),
    /// As `Shader` without a pyramid, in frame `frame_count` of a history of `frames`: the
    /// noise moved by that frame's stratum (`history_stratum`).
    HistoryFrame { frame_count: u32, frames: u32 },
    /// The estimator's integral: `slices` slices of `steps` steps per side at exact positions.
    Continuum { slices: u32, steps: u32 },
}

/// The scene as the shader sees it: view-space positions of image points.
struct View<'a> {
    camera: &'a Pinhole,
    boxes: &'a [Aabb],
    view_from_world: bevy::math::Affine3A,
    /// The depth pyramid far taps read (`Sampling::Shader`), none for exact positions.
    pyramid: Option<&'a DepthPyramid>,
}

impl View<'_> {
    /// View-space position of the surface seen through an image point; `None` on sky.
    fn position(&self, px: f32, py: f32) -> Option<Vec3> {
        position(self.camera, self.boxes, self.view_from_world, px, py)
    }

    /// What a far tap at an image point `distance` pixels from the shaded pixel sees: as the
    /// shader's `load_pyramid_tap`, from the pyramid's level for that distance.
    fn far_tap(&self, sample: Vec2, distance: f32) -> Option<Vec3> {
        let pyramid = self.pyramid.expect("far taps only with a pyramid");
        let (x, y) = (sample.x.floor() as u32, sample.y.floor() as u32);
        let (centre, depth) = pyramid.tap(x, y, distance)?;
        let ray = self.camera.ray_through(centre.x, centre.y);
        let ray = self.view_from_world.transform_vector3(ray);
        Some(ray * (depth / -ray.z))
    }

    /// Pixels per metre at view depth 1: the shader's `pixels_per_metre` constant.
    fn pixels_per_metre(&self) -> f32 {
        0.5 * self.camera.height as f32 / (self.camera.fov_y / 2.0).tan()
    }

    /// The first of `steps` steps that reads the pyramid, given where step k lies (pixels):
    /// the shader's `ceil` of the inverted step formula, or `steps` without a pyramid.
    fn near_steps(&self, first_far: f32, steps: u32) -> u32 {
        match self.pyramid {
            Some(_) => first_far.ceil().clamp(0.0, steps as f32) as u32,
            None => steps,
        }
    }
}

/// View-space position of the surface seen through an image point; `None` on sky.
fn position(
    camera: &Pinhole,
    boxes: &[Aabb],
    view_from_world: bevy::math::Affine3A,
    px: f32,
    py: f32,
) -> Option<Vec3> {
    let eye = camera.transform.translation;
    let ray = camera.ray_through(px, py);
    let hit = eye + ray * first_hit(boxes, eye, ray)?;
    Some(view_from_world.transform_point3(hit))
}

/// Levels of the pyramid, XeGTAO's mip offset and the distance from which taps read the
/// pyramid: the plugin's own (which a test of its own holds equal to `pass_bindings.wgsl`).
const PYRAMID_LEVELS: usize = bevy_ao::inspect::DEPTH_PYRAMID_LEVELS as usize;
use bevy_ao::inspect::DEPTH_MIP_OFFSET;
pub use bevy_ao::inspect::PYRAMID_DISTANCE;

/// A CPU build of `depth_pyramid.wgsl` for a full-target camera: level l holds the depth
/// buffer's mip l + 1, the mean of the surface depths below each texel, computed in f32 over
/// the shader's whole dispatch (8x8 level-0 texels per workgroup, zeros outside the image), as
/// the shader stores them (R32Float).
#[derive(Debug)]
pub struct DepthPyramid {
    /// Per level: the texels the shader stores (its width and height) and their values.
    levels: Vec<(u32, u32, Vec<f32>)>,
}

impl DepthPyramid {
    /// The pyramid the shader builds for `camera` over `boxes`.
    pub fn new(camera: &Pinhole, boxes: &[Aabb]) -> Self {
        let view_from_world = camera.transform.compute_affine().inverse();
        let (w, h) = (camera.width, camera.height);
        let depth = |x: u32, y: u32| -> f32 {
            if x >= w || y >= h {
                return 0.0;
            }
            let p = position(
                camera,
                boxes,
                view_from_world,
                x as f32 + 0.5,
                y as f32 + 0.5,
            );
            p.map_or(0.0, |p| -p.z)
        };
        let mean = |values: [f32; 4]| {
            let surfaces = values.iter().filter(|&&v| v > 0.0).count();
            match surfaces {
                0 => 0.0,
                n => values.iter().sum::<f32>() / n as f32,
            }
        };
        // The dispatch: half the image in level-0 texels, in whole 8x8 workgroups.
        let (half_w, half_h) = (w.div_ceil(2), h.div_ceil(2));
        let (mut grid_w, mut grid_h) = (half_w.div_ceil(8) * 8, half_h.div_ceil(8) * 8);
        let mut computed: Vec<f32> = (0..grid_w * grid_h)
            .map(|i| {
                let (gx, gy) = (i % grid_w * 2, i / grid_w * 2);
                mean([
                    depth(gx, gy),
                    depth(gx + 1, gy),
                    depth(gx, gy + 1),
                    depth(gx + 1, gy + 1),
                ])
            })
            .collect();
        // Stored sizes: half the target, at least 8 a side, halved (rounding down) per level.
        let (base_w, base_h) = (half_w.max(8), half_h.max(8));
        let mut levels = Vec::new();
        for level in 0..PYRAMID_LEVELS {
            let (stored_w, stored_h) = ((base_w >> level).max(1), (base_h >> level).max(1));
            let stored = (0..stored_w * stored_h)
                .map(|i| {
                    let (x, y) = (i % stored_w, i / stored_w);
                    match x < grid_w && y < grid_h {
                        true => computed[(y * grid_w + x) as usize],
                        false => 0.0,
                    }
                })
                .collect();
            levels.push((stored_w, stored_h, stored));
            let (next_w, next_h) = (grid_w / 2, grid_h / 2);
            let at = |x: u32, y: u32| computed[(y * grid_w + x) as usize];
            computed = (0..next_w * next_h)
                .map(|i| {
                    let (x, y) = (i % next_w * 2, i / next_w * 2);
                    mean([at(x, y), at(x + 1, y), at(x, y + 1), at(x + 1, y + 1)])
                })
                .collect();
            (grid_w, grid_h) = (next_w, next_h);
        }
        Self { levels }
    }

    /// The shader's `load_pyramid_tap` for the tap at pixel (x, y), `distance` pixels away:
    /// the block's centre (pixel units) and mean linear depth, `None` where it holds no surface.
    /// Blocks a level does not store read the last stored one.
    pub fn tap(&self, x: u32, y: u32, distance: f32) -> Option<(Vec2, f32)> {
        let mip = (distance.max(1.0).log2() - DEPTH_MIP_OFFSET).floor();
        let mip = mip.clamp(1.0, PYRAMID_LEVELS as f32) as u32;
        let (w, h, values) = &self.levels[mip as usize - 1];
        let (tx, ty) = ((x >> mip).min(w - 1), (y >> mip).min(h - 1));
        let depth = values[(ty * w + tx) as usize];
        let centre = (Vec2::new(tx as f32, ty as f32) + 0.5) * (1u32 << mip) as f32;
        (depth > 0.0).then_some((centre, depth))
    }
}

/// What one direction found, as in the shader's `Side`.
struct Side {
    horizon_cos: f32,
    rise: f32,
    on_screen: f32,
    /// The occluded sectors of the bitmask (thickness only).
    bits: u32,
}

/// How a slice's angles map to the bitmask's sectors, as the shader's `SliceFrame`: the
/// projected normal's angle, the side marched (+1 forward, -1 backward), the measure from the
/// backward tangent to the view vector and 1 / the slice's whole measure.
#[derive(Clone, Copy)]
struct SliceFrame {
    gamma: f32,
    sign: f32,
    lower: f32,
    inverse_total: f32,
}

impl SliceFrame {
    /// The fraction of the slice's cosine-weighted measure from the backward tangent to the
    /// direction `w` on this side (angles past the tangent count as the tangent).
    fn fraction(&self, v: Vec3, w: Vec3) -> f32 {
        let c = w.dot(v) / w.length();
        let measure = self.lower + self.sign * shader_cosine_arc(self.gamma, self.sign, c);
        (measure * self.inverse_total).clamp(0.0, 1.0)
    }
}

/// The shader's `cosine_arc` to the angle sign * acos(c): the linear term's angle from
/// `fast_acos`, the cosine of twice it from c itself, angles past the tangent plane at the
/// tangent.
fn shader_cosine_arc(gamma: f32, sign: f32, c: f32) -> f32 {
    let c = c.clamp(-1.0, 1.0);
    let angle = sign * fast_acos(c);
    let theta = angle.clamp(gamma - 0.5 * PI, gamma + 0.5 * PI);
    let s = sign * (1.0 - c * c).max(0.0).sqrt();
    let cos_double = if theta == angle {
        (2.0 * c * c - 1.0) * gamma.cos() + 2.0 * s * c * gamma.sin()
    } else {
        -gamma.cos()
    };
    (gamma.cos() + 2.0 * theta * gamma.sin() - cos_double) * 0.25
}

/// The shader's `sector_bits`: the sectors of 32 from fraction `a` to `b`, ends rounded.
fn sector_bits(a: f32, b: f32) -> u32 {
    let first = (a.min(b) * 32.0).round_ties_even() as u32;
    let end = (a.max(b) * 32.0).round_ties_even() as u32;
    let below = |k: u32| if k >= 32 { u32::MAX } else { (1u32 << k) - 1 };
    below(end) & !below(first)
}

/// The shader's `clip_to_radius`: the part of the segment from `a` to `b` inside the radius,
/// `None` where none is.
fn clip_to_radius(a: Vec3, b: Vec3, radius_squared: f32) -> (Option<Vec3>, Vec3) {
    let d = b - a;
    let d2 = d.length_squared();
    let c = a.length_squared() - radius_squared;
    if d2 <= 0.0 {
        return ((c < 0.0).then_some(a), a);
    }
    let half_b = a.dot(d);
    let discriminant = half_b * half_b - d2 * c;
    let root = discriminant.max(0.0).sqrt();
    let enter = ((-half_b - root) / d2).max(0.0);
    let leave = ((-half_b + root) / d2).min(1.0);
    let near = (discriminant > 0.0 && enter < leave).then_some(a + d * enter);
    (near, a + d * leave)
}

/// The weight `temporal.wgsl` gives frame `frame_count` of a history of `frames` at pixel (x, y)
/// of a floor or wall point with world normal `normal`, for a cosine pass of `slices` slices
/// (`kernel::frame_weight` at the pixel's rotation that frame); `None` on sky.
pub fn history_frame_weight(
    camera: &Pinhole,
    boxes: &[Aabb],
    normal: Vec3,
    (x, y): (u32, u32),
    (frame_count, frames): (u32, u32),
    slices: u32,
) -> Option<f32> {
    let view = View {
        camera,
        boxes,
        view_from_world: camera.transform.compute_affine().inverse(),
        pyramid: None,
    };
    let p = view.position(x as f32 + 0.5, y as f32 + 0.5)?;
    let n = view.view_from_world.transform_vector3(normal).normalize();
    let turned = noise_tile_rotation(x, y) + history_stratum(frame_count, frames)[0];
    Some(frame_weight(
        n,
        (-p).normalize(),
        turned - turned.floor(),
        slices,
    ))
}

/// What `hbao.wgsl` writes at pixel (x, y) of a floor or wall point with world normal
/// `normal`, after the intensity exponent; `None` on sky.
pub fn predicted_hbao(
    camera: &Pinhole,
    boxes: &[Aabb],
    settings: &HbaoSettings,
    normal: Vec3,
    (x, y): (u32, u32),
    sampling: Sampling,
    thickness: Option<f32>,
) -> Option<f32> {
    let view = View {
        camera,
        boxes,
        view_from_world: camera.transform.compute_affine().inverse(),
        pyramid: match sampling {
            Sampling::Shader(pyramid) => pyramid,
            Sampling::HistoryFrame { .. } | Sampling::Continuum { .. } => None,
        },
    };
    let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
    let p = view.position(centre.x, centre.y)?;
    let n = view.view_from_world.transform_vector3(normal).normalize();
    let v = (-p).normalize();
    let height = camera.height as f32;
    // gl_ssao divides by the point's depth; the other estimators by the sphere's nearest depth.
    let reach_depth = match settings.estimator {
        HbaoEstimator::GlSsao => -p.z,
        _ => (-p.z - settings.radius).max(-0.5 * p.z),
    };
    let radius_pixels = (settings.radius * view.pixels_per_metre() / reach_depth)
        .min(settings.max_screen_radius * height);
    if radius_pixels < 1.0 {
        return Some(1.0);
    }
    let (rotation, offset) = match sampling {
        Sampling::Shader(_) => (noise_tile_rotation(x, y), noise_tile_values(x, y)[1]),
        Sampling::HistoryFrame {
            frame_count,
            frames,
        } => {
            // As `temporal_shift` under TEMPORAL_HISTORY, and the shader's `fract`s.
            let [rotation, offset] = history_stratum(frame_count, frames);
            let fract = |v: f32| v - v.floor();
            (
                fract(noise_tile_rotation(x, y) + rotation),
                fract(noise_tile_values(x, y)[1] + offset),
            )
        }
        Sampling::Continuum { .. } => (0.5, 0.5),
    };
    let visibility = match settings.estimator {
        HbaoEstimator::GlSsao => gl_ssao(
            &view,
            settings,
            p,
            n,
            (x, y),
            radius_pixels,
            rotation,
            offset,
        ),
        _ => slices(
            &view,
            settings,
            p,
            n,
            v,
            centre,
            radius_pixels,
            rotation,
            offset,
            sampling,
            thickness,
        ),
    };
    Some(if settings.intensity <= 0.0 {
        1.0
    } else {
        visibility
            .clamp(0.0, 1.0)
            .max(1e-6)
            .powf(settings.intensity)
            .clamp(0.0, 1.0)
    })
}

/// The shader's sample pixel `distance` pixels along `direction` (WGSL rounds half to even).
fn step_pixel(x: u32, y: u32, direction: Vec2, distance: f32) -> Vec2 {
    let offset = direction * distance;
    let offset = Vec2::new(offset.x.round_ties_even(), offset.y.round_ties_even());
    Vec2::new(x as f32 + offset.x + 0.5, y as f32 + offset.y + 0.5)
}

fn gl_ssao(
    view: &View,
    settings: &HbaoSettings,
    p: Vec3,
    n: Vec3,
    (x, y): (u32, u32),
    radius_pixels: f32,
    rotation: f32,
    offset: f32,
) -> f32 {
    let (directions, steps) = (settings.directions, settings.steps);
    let step_pixels = radius_pixels / (steps + 1) as f32;
    let near = view.near_steps((PYRAMID_DISTANCE - 1.0) / step_pixels - offset, steps);
    let neg_inv_r2 = -1.0 / (settings.radius * settings.radius);
    let mut ao = 0.0;
    let mut on_screen = 0.0f32;
    for d in 0..directions {
        let angle = TAU * (d as f32 + rotation) / directions as f32;
        let direction = Vec2::new(angle.cos(), angle.sin());
        for s in 0..steps {
            let distance = (offset + s as f32) * step_pixels + 1.0;
            let sample = step_pixel(x, y, direction, distance);
            if !view.camera.contains(sample) {
                break;
            }
            on_screen += 1.0;
            let tap = match s < near {
                true => view.position(sample.x, sample.y),
                false => view.far_tap(sample, distance),
            };
            let Some(s) = tap else {
                continue;
            };
            let w = s - p;
            let w2 = w.length_squared();
            if w2 <= 0.0 {
                continue;
            }
            let n_dot_w = n.dot(w) / w2.sqrt();
            ao += (n_dot_w - settings.sine_bias).clamp(0.0, 1.0)
                * (w2 * neg_inv_r2 + 1.0).clamp(0.0, 1.0);
        }
    }
    ao *= 1.0 / (1.0 - settings.sine_bias) / on_screen.max(1.0);
    (1.0 - ao * 2.0).clamp(0.0, 1.0)
}

#[allow(clippy::too_many_arguments)]
fn march(
    view: &View,
    settings: &HbaoSettings,
    p: Vec3,
    n: Vec3,
    v: Vec3,
    centre: Vec2,
    direction: Vec2,
    radius_pixels: f32,
    offset: f32,
    tangent_cos: f32,
    sampling: Sampling,
    slab: Option<(f32, SliceFrame)>,
) -> Side {
    let mut side = Side {
        horizon_cos: tangent_cos,
        rise: 0.0,
        on_screen: 0.0,
        bits: 0,
    };
    let radius_squared = settings.radius * settings.radius;
    let mut inside: Option<Vec3> = None;
    // Thickness: where the last inside sample's solid ends (view depth).
    let mut inside_back = 0.0;
    let occlude = |side: &mut Side, frame: &SliceFrame, (near, far): (Option<Vec3>, Vec3)| {
        let Some(near) = near else { return };
        if n.dot(near) < settings.sine_bias * near.length() {
            return;
        }
        side.bits |= sector_bits(frame.fraction(v, near), frame.fraction(v, far));
    };
    let steps = match sampling {
        Sampling::Shader(_) | Sampling::HistoryFrame { .. } => settings.steps,
        Sampling::Continuum { steps, .. } => steps,
    };
    let reach = (radius_pixels - 1.0).max(0.0);
    let first_far = steps as f32 * ((PYRAMID_DISTANCE - 1.0) / reach.max(1e-6)).sqrt() - offset;
    let near = view.near_steps(first_far, steps);
    for k in 0..steps {
        let t = (k as f32 + offset) / steps as f32;
        let distance = 1.0 + t * t * (radius_pixels - 1.0).max(0.0);
        let sample = match sampling {
            Sampling::Shader(_) | Sampling::HistoryFrame { .. } => {
                step_pixel(centre.x as u32, centre.y as u32, direction, distance)
            }
            Sampling::Continuum { .. } => centre + direction * t * radius_pixels,
        };
        if !view.camera.contains(sample) {
            break;
        }
        side.on_screen += 1.0;
        let tap = match k < near {
            true => view.position(sample.x, sample.y),
            false => view.far_tap(sample, distance),
        };
        let Some(s) = tap else {
            inside = None;
            continue;
        };
        if let Some((thickness, frame)) = slab {
            // visit_slab: the solid from the tap's front to `thickness` deeper on its sight line.
            let w = s - p;
            if w.length_squared() <= 0.0 {
                continue;
            }
            // back_depth: never shallower than the gap the march resolves.
            let spacing = match sampling {
                Sampling::Shader(_) | Sampling::HistoryFrame { .. } => {
                    step_spacing(k, offset, steps, reach)
                }
                Sampling::Continuum { .. } => radius_pixels / steps as f32,
            };
            let resolved = RESOLVED_GAP_SPACINGS * spacing * -s.z / view.pixels_per_metre();
            let back = -s.z + thickness.max(resolved);
            // One solid segment per sample, as the shader: this sample's own slab, or where
            // the last inside sample's solid continues out of the radius, that continuation.
            let mut solid = (w, s * (back / -s.z) - p);
            if w.length_squared() >= radius_squared {
                let continues = inside.take().filter(|last| {
                    (w - *last).length_squared() < radius_squared && -s.z <= inside_back
                });
                if let Some(last) = continues {
                    solid = (last, w);
                }
            } else {
                inside = Some(w);
                inside_back = back;
            }
            occlude(
                &mut side,
                &frame,
                clip_to_radius(solid.0, solid.1, radius_squared),
            );
            continue;
        }
        let mut w = s - p;
        let mut w2 = w.length_squared();
        if w2 <= 0.0 {
            continue;
        }
        if w2 >= radius_squared {
            // The cosine estimator's crossing of the radius between two close samples.
            let crossing = inside
                .take()
                .filter(|_| settings.estimator == HbaoEstimator::Cosine);
            let Some(last) = crossing.filter(|last| (w - *last).length_squared() < radius_squared)
            else {
                continue;
            };
            // As the shader: where the segment from the inside sample leaves the radius.
            w = clip_to_radius(last, w, radius_squared).1;
            w2 = radius_squared;
        } else {
            inside = Some(w);
        }
        let w_unit = w / w2.sqrt();
        if n.dot(w_unit) < settings.sine_bias {
            continue;
        }
        let c = w_unit.dot(v);
        if c > side.horizon_cos {
            if settings.estimator == HbaoEstimator::Horizon {
                side.rise += (1.0 - w2 / radius_squared) * (c - side.horizon_cos);
            }
            side.horizon_cos = c;
        }
    }
    side
}

fn cosine_arc(h: f32, gamma: f32) -> f32 {
    (gamma.cos() + 2.0 * h * gamma.sin() - (2.0 * h - gamma).cos()) * 0.25
}

#[allow(clippy::too_many_arguments)]
fn slices(
    view: &View,
    settings: &HbaoSettings,
    p: Vec3,
    n: Vec3,
    v: Vec3,
    centre: Vec2,
    radius_pixels: f32,
    rotation: f32,
    offset: f32,
    sampling: Sampling,
    thickness: Option<f32>,
) -> f32 {
    let (slices, steps) = match sampling {
        Sampling::Shader(_) | Sampling::HistoryFrame { .. } => {
            (settings.directions.div_ceil(2), settings.steps)
        }
        Sampling::Continuum { slices, steps } => (slices, steps),
    };
    let (mut occluded, mut unoccluded) = (0.0, 0.0);
    for k in 0..slices {
        let phi = PI * (k as f32 + rotation) / slices as f32;
        let direction = Vec2::new(phi.cos(), phi.sin());
        let axis = Vec3::new(direction.x, -direction.y, 0.0);
        let ortho = (axis - v * axis.dot(v)).normalize();
        let slice_normal = v.cross(ortho);
        let projected = n - slice_normal * n.dot(slice_normal);
        let gamma = projected.dot(ortho).atan2(projected.dot(v));
        let total = gamma.cos() + gamma * gamma.sin();
        let frame = |sign: f32| SliceFrame {
            gamma,
            sign,
            lower: cosine_arc(gamma - 0.5 * PI, gamma),
            inverse_total: 1.0 / total.max(1e-6),
        };
        let march = |direction: Vec2, tangent_cos: f32, sign: f32| {
            march(
                view,
                settings,
                p,
                n,
                v,
                centre,
                direction,
                radius_pixels,
                offset,
                tangent_cos,
                sampling,
                thickness.map(|t| (t, frame(sign))),
            )
        };
        let forward = march(direction, -gamma.sin(), 1.0);
        let backward = march(-direction, gamma.sin(), -1.0);
        if settings.estimator == HbaoEstimator::Horizon {
            occluded += forward.rise + backward.rise;
            unoccluded += f32::from(forward.on_screen > 0.0) + f32::from(backward.on_screen > 0.0);
        } else {
            let weight =
                projected.length() * (forward.on_screen + backward.on_screen) / (2 * steps) as f32;
            if thickness.is_some() {
                let sectors = (forward.bits | backward.bits).count_ones() as f32;
                occluded += weight * total * sectors / 32.0;
                unoccluded += weight * total;
                continue;
            }
            let mut arcs = 0.0;
            if forward.horizon_cos > -gamma.sin() {
                arcs += cosine_arc(gamma + 0.5 * PI, gamma)
                    - shader_cosine_arc(gamma, 1.0, forward.horizon_cos);
            }
            if backward.horizon_cos > gamma.sin() {
                arcs += cosine_arc(gamma - 0.5 * PI, gamma)
                    - shader_cosine_arc(gamma, -1.0, backward.horizon_cos);
            }
            occluded += weight * f32::max(arcs, 0.0);
            unoccluded += weight * total;
        }
    }
    if unoccluded <= 0.0 {
        return 1.0;
    }
    (1.0 - occluded / unoccluded).clamp(0.0, 1.0)
}

mod sector_mapping;
