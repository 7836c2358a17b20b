//! A CPU ray-traced reference AO (feature `ground-truth`): the cosine-weighted fraction of the
//! hemisphere around the true geometric normal whose rays escape within the AO radius.
//!
//! Geometry comes from a Bevy [`World`] (every `Mesh3d` with its `GlobalTransform`), so any scene
//! the plugin renders, glTF included, can be referenced; primary rays use the camera's own
//! projection and pixel centres, so surface points match the rasterised ones.

use std::time::Duration;

use bevy::camera::Projection;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use rayon::prelude::*;

use crate::kernel::SplitMix64;

/// Why a reference could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceError {
    /// The world holds no triangle mesh whose vertex data is still in the main world.
    NoGeometry,
    /// The camera entity is missing, has no `Camera`, `GlobalTransform` or `Projection`, or
    /// its viewport size is not known yet (run one app update first).
    Camera(String),
}

impl std::fmt::Display for ReferenceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoGeometry => write!(
                f,
                "no triangle meshes with main-world vertex data (RenderAssetUsages::MAIN_WORLD)"
            ),
            Self::Camera(why) => write!(f, "unusable camera: {why}"),
        }
    }
}

impl std::error::Error for ReferenceError {}

/// World-space triangles in a BVH.
pub struct ReferenceScene {
    triangles: Vec<Triangle>,
    bvh: CwBvh,
}

impl ReferenceScene {
    /// A scene from world-space triangles.
    pub fn from_triangles(
        triangles: impl IntoIterator<Item = [Vec3; 3]>,
    ) -> Result<Self, ReferenceError> {
        let triangles: Vec<Triangle> = triangles
            .into_iter()
            .map(|[a, b, c]| Triangle {
                v0: a.into(),
                v1: b.into(),
                v2: c.into(),
            })
            .collect();
        if triangles.is_empty() {
            return Err(ReferenceError::NoGeometry);
        }
        let bvh = build_cwbvh_from_tris(
            &triangles,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        Ok(Self { triangles, bvh })
    }

    /// Every triangle-list `Mesh3d` of the world, placed by its `GlobalTransform`. Meshes whose
    /// vertex data lives only in the render world, and other topologies, are skipped.
    pub fn from_world(world: &mut World) -> Result<Self, ReferenceError> {
        let mut query = world.query::<(&Mesh3d, &GlobalTransform)>();
        let meshes = world.resource::<Assets<Mesh>>();
        let mut triangles = Vec::new();
        for (mesh, transform) in query.iter(world) {
            let Some(mesh) = meshes.get(&mesh.0) else {
                continue;
            };
            mesh_triangles(mesh, &transform.affine(), &mut triangles);
        }
        Self::from_triangles(triangles)
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The nearest hit along a ray: distance and triangle index.
    pub fn closest_hit(&self, origin: Vec3, direction: Vec3) -> Option<(f32, usize)> {
        let ray = Ray::new_inf(origin.into(), direction.into());
        let mut hit = RayHit::none();
        self.bvh
            .ray_traverse(ray, &mut hit, |ray, id| {
                self.triangles[self.bvh.primitive_indices[id] as usize].intersect(ray)
            })
            .then(|| {
                (
                    hit.t,
                    self.bvh.primitive_indices[hit.primitive_id as usize] as usize,
                )
            })
    }

    /// Whether anything lies along a ray between `t_min` and `t_max`.
    pub fn occluded(&self, origin: Vec3, direction: Vec3, t_min: f32, t_max: f32) -> bool {
        let ray = Ray::new(origin.into(), direction.into(), t_min, t_max);
        !self.bvh.ray_traverse_miss(ray, |ray, id| {
            self.triangles[self.bvh.primitive_indices[id] as usize].intersect(ray)
        })
    }

    /// Unit geometric normal of a triangle.
    pub fn face_normal(&self, triangle: usize) -> Vec3 {
        Vec3::from(self.triangles[triangle].compute_normal()).normalize_or_zero()
    }
}

fn mesh_triangles(mesh: &Mesh, transform: &bevy::math::Affine3A, out: &mut Vec<[Vec3; 3]>) {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return;
    }
    let Some(VertexAttributeValues::Float32x3(positions)) = mesh
        .try_attribute_option(Mesh::ATTRIBUTE_POSITION)
        .ok()
        .flatten()
    else {
        return;
    };
    let world: Vec<Vec3> = positions
        .iter()
        .map(|&p| transform.transform_point3(Vec3::from(p)))
        .collect();
    let indices: Vec<usize> = match mesh.try_indices_option().ok().flatten() {
        Some(Indices::U16(i)) => i.iter().map(|&i| i as usize).collect(),
        Some(Indices::U32(i)) => i.iter().map(|&i| i as usize).collect(),
        None => (0..world.len()).collect(),
    };
    out.extend(
        indices
            .chunks_exact(3)
            .filter(|t| t.iter().all(|&i| i < world.len()))
            .map(|t| [world[t[0]], world[t[1]], world[t[2]]]),
    );
}

/// A camera as the rasteriser sees it: pose, projection and viewport size.
#[derive(Clone, Copy, Debug)]
pub struct ReferenceCamera {
    /// Camera to world.
    pub world_from_view: Mat4,
    /// The camera's projection matrix (Bevy's reversed-Z convention).
    pub clip_from_view: Mat4,
    /// Viewport width in pixels.
    pub width: u32,
    /// Viewport height in pixels.
    pub height: u32,
}

impl ReferenceCamera {
    /// The camera entity's pose, projection and physical viewport size. Run at least one app
    /// update first so that Bevy has computed the target size and the projection's aspect.
    pub fn from_world(world: &World, camera: Entity) -> Result<Self, ReferenceError> {
        let entity = world
            .get_entity(camera)
            .map_err(|_| ReferenceError::Camera(format!("{camera} does not exist")))?;
        let missing = |what: &str| ReferenceError::Camera(format!("{camera} has no {what}"));
        let size = entity
            .get::<Camera>()
            .ok_or_else(|| missing("Camera"))?
            .physical_viewport_size()
            .ok_or_else(|| missing("viewport size yet"))?;
        let transform = entity
            .get::<GlobalTransform>()
            .ok_or_else(|| missing("GlobalTransform"))?;
        let projection = entity
            .get::<Projection>()
            .ok_or_else(|| missing("Projection"))?;
        Ok(Self {
            world_from_view: transform.to_matrix(),
            clip_from_view: projection.get_clip_from_view(),
            width: size.x,
            height: size.y,
        })
    }

    /// World-space origin and unit direction of the ray through a pixel's centre.
    pub fn primary_ray(&self, x: u32, y: u32) -> (Vec3, Vec3) {
        let ndc = Vec2::new(
            (x as f32 + 0.5) / self.width as f32 * 2.0 - 1.0,
            1.0 - (y as f32 + 0.5) / self.height as f32 * 2.0,
        );
        let view_from_clip = self.clip_from_view.inverse();
        // Reversed Z: depth 1 is the near plane; 0.5 lies farther along the same ray.
        let near = view_from_clip.project_point3(ndc.extend(1.0));
        let farther = view_from_clip.project_point3(ndc.extend(0.5));
        let origin = self.world_from_view.transform_point3(near);
        let direction = self
            .world_from_view
            .transform_vector3(farther - near)
            .normalize();
        (origin, direction)
    }

    /// The camera's forward axis in world space.
    pub fn forward(&self) -> Vec3 {
        self.world_from_view
            .transform_vector3(Vec3::NEG_Z)
            .normalize()
    }
}

/// Parameters of a reference render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSettings {
    /// Rays escaping farther than this (world units) count as unoccluded: the AO radius.
    pub radius: f32,
    /// Cosine-weighted rays per pixel, stratified on a square grid (rounded up to one).
    pub rays_per_pixel: u32,
    /// Seed of the per-pixel random streams; the same seed gives the same image.
    pub seed: u64,
}

impl Default for ReferenceSettings {
    fn default() -> Self {
        Self {
            radius: 0.5,
            rays_per_pixel: 256,
            seed: 1,
        }
    }
}

impl ReferenceSettings {
    /// One standard deviation of a pixel's Monte Carlo error: at most `0.5 / sqrt(N)` (a
    /// Bernoulli variable's variance is at most 1/4; stratification only lowers it).
    pub fn pixel_sigma(&self) -> f32 {
        0.5 / (self.rays_per_pixel.max(1) as f32).sqrt()
    }
}

/// A reference AO image with the surface it saw per pixel.
#[derive(Clone, Debug)]
pub struct ReferenceAo {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Visibility per pixel, row-major, top row first; 1 on sky.
    pub ao: Vec<f32>,
    /// View depth (distance along the camera's forward axis) per pixel; `None` on sky.
    pub depth: Vec<Option<f32>>,
    /// World-space geometric normal per pixel, facing the camera; zero on sky.
    pub normals: Vec<Vec3>,
    /// Rays traced, primary rays included.
    pub rays: u64,
}

impl ReferenceAo {
    /// Pixels where this reference and a rasterised depth image (view depth, 0 or non-finite
    /// for sky) disagree on the surface: one sees sky and the other not, or the depths differ
    /// by more than `relative_tolerance`. These are silhouette pixels.
    pub fn surface_mismatches(&self, rasterised_depth: &[f32], relative_tolerance: f32) -> usize {
        self.mismatch_mask(rasterised_depth, relative_tolerance)
            .iter()
            .filter(|m| **m)
            .count()
    }

    /// Per pixel, whether [`Self::surface_mismatches`] counts it.
    pub fn mismatch_mask(&self, rasterised_depth: &[f32], relative_tolerance: f32) -> Vec<bool> {
        self.depth
            .iter()
            .zip(rasterised_depth)
            .map(|(reference, &raster)| {
                let raster = (raster.is_finite() && raster > 0.0).then_some(raster);
                match (*reference, raster) {
                    (None, None) => false,
                    (Some(a), Some(b)) => (a - b).abs() > relative_tolerance * a.max(b),
                    _ => true,
                }
            })
            .collect()
    }

    /// The pixels every error metric scores: surfaces (not sky) on which this reference and
    /// the rasterised depth agree within `relative_tolerance`.
    pub fn scored_mask(&self, rasterised_depth: &[f32], relative_tolerance: f32) -> Vec<bool> {
        self.mismatch_mask(rasterised_depth, relative_tolerance)
            .iter()
            .zip(&self.depth)
            .map(|(mismatch, depth)| !mismatch && depth.is_some())
            .collect()
    }
}

/// Traces the reference AO of `scene` as seen by `camera` (all cores, deterministic).
pub fn render_reference(
    scene: &ReferenceScene,
    camera: &ReferenceCamera,
    settings: &ReferenceSettings,
) -> ReferenceAo {
    let grid = (settings.rays_per_pixel.max(1) as f32).sqrt().ceil() as u32;
    let forward = camera.forward();
    let pixels: Vec<(f32, Option<f32>, Vec3, u64)> = (0..camera.width * camera.height)
        .into_par_iter()
        .map(|index| {
            let (x, y) = (index % camera.width, index / camera.width);
            let (origin, direction) = camera.primary_ray(x, y);
            let Some((t, triangle)) = scene.closest_hit(origin, direction) else {
                return (1.0, None, Vec3::ZERO, 1);
            };
            let point = origin + direction * t;
            let depth = (point - camera.world_from_view.w_axis.truncate()).dot(forward);
            let mut normal = scene.face_normal(triangle);
            if normal.dot(direction) > 0.0 {
                normal = -normal;
            }
            let mut rng = SplitMix64::new(settings.seed ^ (u64::from(index) << 20) ^ 0x0a0a);
            let (visibility, rays) =
                hemisphere_visibility(scene, point, normal, grid, settings.radius, &mut rng);
            (visibility, Some(depth), normal, rays + 1)
        })
        .collect();
    ReferenceAo {
        width: camera.width,
        height: camera.height,
        ao: pixels.iter().map(|p| p.0).collect(),
        depth: pixels.iter().map(|p| p.1).collect(),
        normals: pixels.iter().map(|p| p.2).collect(),
        rays: pixels.iter().map(|p| p.3).sum(),
    }
}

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

/// A cosine-weighted direction around `normal` in cell (i, j) of a `grid` x `grid`
/// stratification, jittered by two draws of `rng` (Malley's method: uniform on the disk,
/// projected up to the hemisphere).
fn stratified_cosine_direction(
    (i, j, grid): (u32, u32, u32),
    (tangent, bitangent, normal): (Vec3, Vec3, Vec3),
    rng: &mut SplitMix64,
) -> Vec3 {
    let u = (i as f32 + rng.next_f32()) / grid as f32;
    let v = (j as f32 + rng.next_f32()) / grid as f32;
    let r = u.sqrt();
    let phi = std::f32::consts::TAU * v;
    let local = Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u).max(0.0).sqrt());
    tangent * local.x + bitangent * local.y + normal * local.z
}

/// Fraction of `grid` x `grid` stratified cosine-weighted rays from `point` that travel
/// `radius` without a hit.
fn hemisphere_visibility(
    scene: &ReferenceScene,
    point: Vec3,
    normal: Vec3,
    grid: u32,
    radius: f32,
    rng: &mut SplitMix64,
) -> (f32, u64) {
    let (tangent, bitangent) = normal.any_orthonormal_pair();
    // Start rays off the surface by a margin that scales with the point's magnitude, so that
    // far scenes do not hit their own triangle through float rounding.
    let epsilon = 1.0e-4 * (1.0 + point.abs().max_element());
    let origin = point + normal * epsilon;
    let mut escaped = 0u32;
    for i in 0..grid {
        for j in 0..grid {
            let direction =
                stratified_cosine_direction((i, j, grid), (tangent, bitangent, normal), rng);
            if !scene.occluded(origin, direction, 0.0, radius) {
                escaped += 1;
            }
        }
    }
    let rays = u64::from(grid * grid);
    (escaped as f32 / rays as f32, rays)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov: f32,
        width: u32,
        height: u32,
    ) -> ReferenceCamera {
        ReferenceCamera {
            world_from_view: Transform::from_translation(eye)
                .looking_at(target, up)
                .to_matrix(),
            clip_from_view: Mat4::perspective_infinite_reverse_rh(
                fov,
                width as f32 / height as f32,
                0.1,
            ),
            width,
            height,
        }
    }

    fn quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> [[Vec3; 3]; 2] {
        [[a, b, c], [a, c, d]]
    }

    fn sphere_triangles(radius: f32) -> Vec<[Vec3; 3]> {
        let mesh = Sphere::new(radius).mesh().ico(5).unwrap();
        let mut triangles = Vec::new();
        mesh_triangles(&mesh, &bevy::math::Affine3A::IDENTITY, &mut triangles);
        triangles
    }

    /// Mean of reference values and of the analytic prediction over a set of pixels, and the
    /// 4-sigma Monte Carlo bound of the difference of means.
    fn region_check(
        reference: &ReferenceAo,
        settings: &ReferenceSettings,
        pixels: &[usize],
        analytic: impl Fn(usize) -> f32,
    ) -> (f32, f32, f32) {
        let n = pixels.len() as f32;
        let measured = pixels.iter().map(|&i| reference.ao[i]).sum::<f32>() / n;
        let expected = pixels.iter().map(|&i| analytic(i)).sum::<f32>() / n;
        (measured, expected, 4.0 * settings.pixel_sigma() / n.sqrt())
    }

    #[test]
    fn an_open_plane_is_fully_visible() {
        let scene = open_plane();
        let camera = camera(
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::ZERO,
            Vec3::NEG_Z,
            0.8,
            32,
            32,
        );
        let settings = ReferenceSettings {
            rays_per_pixel: 64,
            ..default()
        };
        let reference = render_reference(&scene, &camera, &settings);
        assert!(reference.depth.iter().all(Option::is_some));
        assert!(reference.ao.iter().all(|&a| a == 1.0));
    }

    /// A 100 m square plane at y = 0.
    fn open_plane() -> ReferenceScene {
        ReferenceScene::from_triangles(quad(
            Vec3::new(-50.0, 0.0, -50.0),
            Vec3::new(-50.0, 0.0, 50.0),
            Vec3::new(50.0, 0.0, 50.0),
            Vec3::new(50.0, 0.0, -50.0),
        ))
        .unwrap()
    }

    /// A floor (z >= 0, y = 0) meeting a wall (z = 0, y >= 0), both 50 m across.
    fn floor_and_wall() -> ReferenceScene {
        let mut triangles = quad(
            Vec3::new(-50.0, 0.0, 0.0),
            Vec3::new(-50.0, 0.0, 50.0),
            Vec3::new(50.0, 0.0, 50.0),
            Vec3::new(50.0, 0.0, 0.0),
        )
        .to_vec();
        triangles.extend(quad(
            Vec3::new(-50.0, 0.0, 0.0),
            Vec3::new(50.0, 0.0, 0.0),
            Vec3::new(50.0, 50.0, 0.0),
            Vec3::new(-50.0, 50.0, 0.0),
        ));
        ReferenceScene::from_triangles(triangles).unwrap()
    }

    /// Floor points at distance d from an infinite wall: with c = min(d / R, 1),
    /// A = 1 - (acos c - c sqrt(1 - c^2)) / pi, checked in bands of equal d.
    #[test]
    fn floor_next_to_a_wall_matches_the_analytic_value() {
        let scene = floor_and_wall();
        let radius = 0.5;
        let camera = camera(
            Vec3::new(0.0, 2.0, 0.35),
            Vec3::new(0.0, 0.0, 0.35),
            Vec3::NEG_Z,
            0.6,
            64,
            64,
        );
        let settings = ReferenceSettings {
            radius,
            rays_per_pixel: 64,
            seed: 11,
        };
        let reference = render_reference(&scene, &camera, &settings);
        let analytic = |d: f32| {
            let c = (d / radius).min(1.0);
            1.0 - (c.acos() - c * (1.0 - c * c).sqrt()) / std::f32::consts::PI
        };
        // The floor point of each pixel (the camera looks straight down at y = 0).
        let distance_to_wall = |i: usize| {
            let (origin, direction) = camera.primary_ray(i as u32 % 64, i as u32 / 64);
            (origin + direction * (-origin.y / direction.y)).z
        };
        let floor: Vec<usize> = (0..64 * 64)
            .filter(|&i| distance_to_wall(i) > 0.01)
            .collect();
        for band in [(0.02, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.45), (0.5, 0.7)] {
            let pixels: Vec<usize> = floor
                .iter()
                .copied()
                .filter(|&i| (band.0..band.1).contains(&distance_to_wall(i)))
                .collect();
            assert!(pixels.len() > 50, "band {band:?}: {} pixels", pixels.len());
            let (measured, expected, bound) = region_check(&reference, &settings, &pixels, |i| {
                analytic(distance_to_wall(i))
            });
            assert!(
                (measured - expected).abs() < bound,
                "band {band:?}: {measured} vs {expected} (bound {bound})"
            );
        }
    }

    /// The rasterised view depth of a reference (0 on sky), as the screen limit reads it.
    fn view_depth(reference: &ReferenceAo) -> Vec<f32> {
        reference.depth.iter().map(|d| d.unwrap_or(0.0)).collect()
    }

    /// On an open plane no marched point should lie behind a visible surface. Only rays within
    /// a degree or so of the plane can land in a pixel whose centre depth differs from the
    /// plane's at the point by more than the margin: at most a few of 256 rays at a few
    /// pixels (measured: 1 ray at 11 of 1,536 pixels). A sign error in "behind" or a missing
    /// margin darkens every pixel by a quarter or more.
    #[test]
    fn screen_limit_of_an_open_plane_is_one() {
        let scene = open_plane();
        let camera = camera(Vec3::new(0.0, 3.0, 1.0), Vec3::ZERO, Vec3::Y, 0.8, 48, 32);
        let reference = render_reference(&scene, &camera, &ReferenceSettings::default());
        let limit = screen_space_limit(
            &reference,
            &camera,
            &view_depth(&reference),
            &ScreenLimitSettings::default(),
        );
        let mean = limit.iter().sum::<f32>() / limit.len() as f32;
        let min = limit.iter().copied().fold(1.0, f32::min);
        assert!(
            mean > 0.999 && min >= 1.0 - 4.0 / 256.0,
            "mean {mean}, min {min}"
        );
    }

    /// In front of a visible wall thicker than the limit's thickness, one depth layer knows
    /// everything: the screen limit equals the reference in bands of equal distance from the
    /// wall, within 0.03 (24 steps along each ray place the hit up to 2 cm late, about 0.02 of
    /// visibility next to the wall) plus 4 sigma of the two images' independent Monte Carlo
    /// noise. "No occlusion" is off by 0.37 at the nearest band.
    #[test]
    fn screen_limit_beside_a_visible_wall_matches_the_reference() {
        let scene = floor_and_wall();
        let camera = camera(
            Vec3::new(0.0, 1.5, 2.0),
            Vec3::new(0.0, 0.2, 0.0),
            Vec3::Y,
            0.9,
            64,
            64,
        );
        let settings = ReferenceSettings {
            radius: 0.5,
            rays_per_pixel: 64,
            seed: 3,
        };
        let reference = render_reference(&scene, &camera, &settings);
        let limit = screen_space_limit(
            &reference,
            &camera,
            &view_depth(&reference),
            &ScreenLimitSettings {
                radius: 0.5,
                rays_per_pixel: 64,
                ..default()
            },
        );
        let distance_to_wall = |i: usize| {
            let (origin, direction) = camera.primary_ray(i as u32 % 64, i as u32 / 64);
            let t = -origin.y / direction.y;
            (t > 0.0)
                .then(|| (origin + direction * t).z)
                .filter(|z| *z > 0.0)
        };
        for band in [(0.02, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.45)] {
            let pixels: Vec<usize> = (0..64 * 64)
                .filter(|&i| distance_to_wall(i).is_some_and(|d| (band.0..band.1).contains(&d)))
                .collect();
            assert!(pixels.len() > 30, "band {band:?}: {} pixels", pixels.len());
            let n = pixels.len() as f32;
            let truth = pixels.iter().map(|&i| reference.ao[i]).sum::<f32>() / n;
            let screen = pixels.iter().map(|&i| limit[i]).sum::<f32>() / n;
            let bound = 0.03 + 4.0 * settings.pixel_sigma() * (2.0 / n).sqrt();
            assert!(
                (truth - screen).abs() < bound && truth < 0.97,
                "band {band:?}: reference {truth}, screen limit {screen} (bound {bound})"
            );
        }
    }

    /// Inside a closed sphere of radius r, every point sees A = max(0, 1 - R^2 / (4 r^2)).
    #[test]
    fn inside_a_closed_sphere_matches_the_analytic_value() {
        let scene = ReferenceScene::from_triangles(sphere_triangles(1.0)).unwrap();
        let camera = camera(
            Vec3::new(0.2, 0.1, 0.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::Y,
            1.2,
            32,
            32,
        );
        for radius in [0.6, 1.0, 1.5, 2.5] {
            let settings = ReferenceSettings {
                radius,
                rays_per_pixel: 64,
                seed: 5,
            };
            let reference = render_reference(&scene, &camera, &settings);
            let pixels: Vec<usize> = (0..32 * 32).collect();
            let expected = (1.0 - radius * radius / 4.0).max(0.0);
            // The icosphere's flat faces sit up to 1e-4 inside the sphere: far below the noise.
            let (measured, _, bound) = region_check(&reference, &settings, &pixels, |_| expected);
            assert!(
                (measured - expected).abs() < bound + 2e-3,
                "R = {radius}: {measured} vs {expected}"
            );
        }
    }

    /// At the bottom of a hemispherical bowl of radius r, A = 1 - R^2 / (4 r^2) for
    /// R <= sqrt(2) r. A 4-degree camera sees only the bottom 5 cm, where the value changes by
    /// less than 1e-3. R stays at or below 1.2 r: near sqrt(2) r the rays that graze the rim
    /// decide, and the icosphere's jagged rim (faces cut at the equator) shifts the value.
    #[test]
    fn bottom_of_a_bowl_matches_the_analytic_value() {
        let bowl: Vec<[Vec3; 3]> = sphere_triangles(1.0)
            .into_iter()
            .filter(|t| t.iter().all(|v| v.y <= 1e-6))
            .collect();
        let scene = ReferenceScene::from_triangles(bowl).unwrap();
        let camera = camera(
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::NEG_Z,
            0.07,
            24,
            24,
        );
        for radius in [0.5, 1.0, 1.2] {
            let settings = ReferenceSettings {
                radius,
                rays_per_pixel: 64,
                seed: 9,
            };
            let reference = render_reference(&scene, &camera, &settings);
            let expected = 1.0 - radius * radius / 4.0;
            let pixels: Vec<usize> = (0..24 * 24).collect();
            let (measured, _, bound) = region_check(&reference, &settings, &pixels, |_| expected);
            assert!(
                (measured - expected).abs() < bound + 2e-3,
                "R = {radius}: {measured} vs {expected}"
            );
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_image() {
        let scene = ReferenceScene::from_triangles(sphere_triangles(1.0)).unwrap();
        let camera = camera(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y, 1.0, 16, 16);
        let settings = ReferenceSettings {
            rays_per_pixel: 16,
            radius: 1.0,
            seed: 3,
        };
        let a = render_reference(&scene, &camera, &settings);
        let b = render_reference(&scene, &camera, &settings);
        assert_eq!(a.ao, b.ao);
        let c = render_reference(
            &scene,
            &camera,
            &ReferenceSettings {
                seed: 4,
                ..settings
            },
        );
        assert_ne!(a.ao, c.ao);
        assert_eq!(a.rays, 16 * 16 * 17);
    }

    #[test]
    fn empty_scenes_are_an_error() {
        assert_eq!(
            ReferenceScene::from_triangles(Vec::new()).err(),
            Some(ReferenceError::NoGeometry)
        );
    }
}
