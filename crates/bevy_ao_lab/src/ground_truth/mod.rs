//! A CPU ray-traced reference AO: the cosine-weighted fraction of the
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

use bevy_ao::kernel::SplitMix64;

mod screen_limit;
#[cfg(test)]
mod tests;

pub use screen_limit::{ScreenLimitSettings, screen_space_limit};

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

/// A cosine-weighted direction around `normal` in cell (i, j) of a `grid` x `grid`
/// stratification, jittered by two draws of `rng` (Malley's method: uniform on the disk,
/// projected up to the hemisphere).
pub(crate) fn stratified_cosine_direction(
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
pub(crate) fn hemisphere_visibility(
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
