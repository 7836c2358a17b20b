//! Procedural scenes with known geometry, and the camera maths to find their parts on screen.

use bevy::prelude::*;

use super::Region;

pub use crate::scenes::{
    ALBEDO, BenchScene, CREASE_FLOOR, CREASE_WALL, spawn_box, spawn_floor_patch, spawn_mesh,
    spawn_sun,
};

/// Bevy's default perspective: vertical field of view and near plane.
pub const FOV_Y: f32 = std::f32::consts::FRAC_PI_4;

/// A horizontal floor, `size` x `size`, centred at the origin, at y = 0.
pub fn spawn_floor(world: &mut World, size: f32) {
    spawn_floor_patch(world, Vec3::ZERO, Vec2::splat(size));
}

/// A camera's pose and projection, to map world points to pixels.
#[derive(Clone, Copy, Debug)]
pub struct Pinhole {
    /// The camera's pose (looking along its -z).
    pub transform: Transform,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Vertical field of view in radians.
    pub fov_y: f32,
}

impl Pinhole {
    /// Whether an image point (pixel units) lies inside the image.
    pub fn contains(&self, pixel: Vec2) -> bool {
        pixel.x >= 0.0
            && pixel.y >= 0.0
            && pixel.x < self.width as f32
            && pixel.y < self.height as f32
    }

    /// World-space direction of the ray through a pixel's centre.
    pub fn pixel_ray(&self, x: u32, y: u32) -> Vec3 {
        self.ray_through(x as f32 + 0.5, y as f32 + 0.5)
    }

    /// World-space direction of the ray through a point of the image (pixel units, centres at
    /// +0.5).
    pub fn ray_through(&self, px: f32, py: f32) -> Vec3 {
        let aspect = self.width as f32 / self.height as f32;
        let f = 1.0 / (self.fov_y / 2.0).tan();
        let ndc = Vec2::new(
            px / self.width as f32 * 2.0 - 1.0,
            1.0 - py / self.height as f32 * 2.0,
        );
        (self.transform.rotation * Vec3::new(ndc.x * aspect / f, ndc.y / f, -1.0)).normalize()
    }

    /// A camera at `eye` looking at `target` with Bevy's default field of view.
    pub fn looking_at(eye: Vec3, target: Vec3, width: u32, height: u32) -> Self {
        Self {
            transform: Transform::from_translation(eye).looking_at(target, Vec3::Y),
            width,
            height,
            fov_y: FOV_Y,
        }
    }

    /// Pixel coordinates (x right, y down) of a world point.
    pub fn project(&self, world: Vec3) -> Vec2 {
        let view = self.transform.compute_affine().inverse();
        let p = view.transform_point3(world);
        let aspect = self.width as f32 / self.height as f32;
        let f = 1.0 / (self.fov_y / 2.0).tan();
        let ndc = Vec2::new(f / aspect * p.x / -p.z, f * p.y / -p.z);
        Vec2::new(
            (ndc.x + 1.0) / 2.0 * self.width as f32,
            (1.0 - ndc.y) / 2.0 * self.height as f32,
        )
    }

    /// Pixels that lie inside the projection of a world-space quad on the floor
    /// (`x0..x1` by `z0..z1` at height `y`): the bounding box of its corners, shrunk by one
    /// pixel so that no pixel of a neighbouring surface slips in.
    pub fn floor_region(&self, x0: f32, x1: f32, z0: f32, z1: f32, y: f32) -> Region {
        let corners = [
            self.project(Vec3::new(x0, y, z0)),
            self.project(Vec3::new(x1, y, z0)),
            self.project(Vec3::new(x0, y, z1)),
            self.project(Vec3::new(x1, y, z1)),
        ];
        // The inner box of a trapezoid: the narrower edge bounds x.
        let near_x = (
            corners[0].x.max(corners[2].x),
            corners[1].x.min(corners[3].x),
        );
        let ys = corners.map(|c| c.y);
        let y_min = ys.iter().copied().fold(f32::MAX, f32::min);
        let y_max = ys.iter().copied().fold(f32::MIN, f32::max);
        let clamp_x = |x: f32| x.clamp(0.0, self.width as f32) as u32;
        let clamp_y = |y: f32| y.clamp(0.0, self.height as f32) as u32;
        Region::new(
            clamp_x(near_x.0.ceil() + 1.0),
            clamp_y(y_min.ceil() + 1.0),
            clamp_x(near_x.1.floor() - 1.0),
            clamp_y(y_max.floor() - 1.0),
        )
    }
}

/// Image size of the crease scene: small, so lavapipe renders it in well under a second.
pub const CREASE_SIZE: (u32, u32) = (320, 240);

/// A floor meeting a 1 m high, 1 m deep wall whose front face is at z = -2, seen from above and
/// in front. The floor ends behind the wall, so there is sky above it. The crease runs along x
/// at z = -2.
pub fn crease_camera() -> Pinhole {
    Pinhole {
        transform: BenchScene::Crease.camera_pose(),
        width: CREASE_SIZE.0,
        height: CREASE_SIZE.1,
        fov_y: FOV_Y,
    }
}

/// Spawns the crease scene's geometry, ambient light `ambient` on the camera, and (if
/// `sun` > 0) a directional light from above and behind the camera.
pub fn crease_scene(world: &mut World, camera: Entity, ambient: f32, sun: f32) {
    spawn_floor_patch(world, CREASE_FLOOR.0, CREASE_FLOOR.1);
    spawn_box(world, CREASE_WALL.0, CREASE_WALL.1);
    if sun > 0.0 {
        spawn_sun(world, sun, Vec3::new(0.3, -1.0, -0.6));
    }
    world.entity_mut(camera).insert((
        crease_camera().transform,
        AmbientLight {
            brightness: ambient,
            ..default()
        },
    ));
}

/// Named regions of the crease scene's image.
pub struct CreaseRegions {
    /// Floor within 1 to 15 cm of the wall: strongly occluded.
    pub crease: Region,
    /// Floor 1 to 1.2 m from the wall, mid-screen: beyond the default 0.5 m radius of the wall and
    /// more than that radius's projection (about 40 px) from the screen edge.
    pub open_floor: Region,
    /// The top rows of the image, above the wall: nothing drawn.
    pub sky: Region,
}

/// The crease scene's regions in its own image.
pub fn crease_regions() -> CreaseRegions {
    let camera = crease_camera();
    CreaseRegions {
        crease: camera.floor_region(-0.6, 0.6, -1.99, -1.85, 0.0),
        open_floor: camera.floor_region(-0.6, 0.6, -1.0, -0.8, 0.0),
        sky: Region::new(0, 0, CREASE_SIZE.0, 10),
    }
}

/// Image size of the top-down floor view.
pub const FLOOR_SIZE: (u32, u32) = (128, 128);

/// An open floor seen straight from above at 3 m: every pixel is floor, nothing occludes it.
pub fn open_floor_scene(world: &mut World, camera: Entity) {
    spawn_floor(world, 40.0);
    world.entity_mut(camera).insert((
        Transform::from_xyz(0.0, 3.0, 0.0).looking_at(Vec3::ZERO, Vec3::NEG_Z),
        AmbientLight {
            brightness: 1500.0,
            ..default()
        },
    ));
}

/// Image size of the grazing-angle floor view.
pub const GRAZING_SIZE: (u32, u32) = (192, 128);

/// An open floor seen from 0.5 m above, looking 5.7 degrees down: the floor between 0 and 6 m
/// ahead is seen at 5 to 10 degrees, where depth-buffer self-occlusion shows first.
pub fn grazing_camera() -> Pinhole {
    Pinhole::looking_at(
        Vec3::new(0.0, 0.5, 3.0),
        Vec3::new(0.0, 0.0, -2.0),
        GRAZING_SIZE.0,
        GRAZING_SIZE.1,
    )
}

/// The grazing-angle floor scene.
pub fn grazing_floor_scene(world: &mut World, camera: Entity) {
    spawn_floor(world, 40.0);
    world.entity_mut(camera).insert((
        grazing_camera().transform,
        AmbientLight {
            brightness: 1500.0,
            ..default()
        },
    ));
}

/// The floor seen at 5 to 10 degrees in the grazing view.
pub fn grazing_floor_region() -> Region {
    grazing_camera().floor_region(-1.0, 1.0, -6.0, 0.0, 0.0)
}

/// Image size of the box-to-wall view.
pub const GAP_SIZE: (u32, u32) = (192, 192);

/// Straight down onto the crease wall's front edge, from 2.5 m above the floor.
pub fn gap_camera() -> Pinhole {
    Pinhole {
        transform: Transform::from_xyz(0.0, 2.5, -2.0)
            .looking_at(Vec3::new(0.0, 0.0, -2.0), Vec3::NEG_Z),
        width: GAP_SIZE.0,
        height: GAP_SIZE.1,
        fov_y: FOV_Y,
    }
}

/// The crease scene's floor and wall, plus a 0.4 m cube `gap` metres in front of the wall.
pub fn box_near_wall_scene(world: &mut World, camera: Entity, gap: f32) {
    spawn_floor_patch(world, CREASE_FLOOR.0, CREASE_FLOOR.1);
    spawn_box(world, CREASE_WALL.0, CREASE_WALL.1);
    spawn_box(
        world,
        Vec3::new(0.0, 0.2, -2.0 + gap + 0.2),
        Vec3::splat(0.4),
    );
    world.entity_mut(camera).insert((
        gap_camera().transform,
        AmbientLight {
            brightness: 1500.0,
            ..default()
        },
    ));
}

/// The floor between the cube and the wall, 2 cm in from both.
pub fn gap_region(gap: f32) -> Region {
    gap_camera().floor_region(-0.15, 0.15, -2.0 + 0.02, -2.0 + gap - 0.02, 0.0)
}

/// Image size of the depth-edge view.
pub const EDGE_SIZE: (u32, u32) = (128, 96);

/// Looking straight ahead at a pillar 4.5 m away whose right edge stands in front of a wall
/// 12 m away: a 7.5 m depth discontinuity down the middle of the image.
pub fn edge_camera() -> Pinhole {
    Pinhole::looking_at(
        Vec3::new(0.5, 1.5, 2.0),
        Vec3::new(0.5, 1.5, -10.0),
        EDGE_SIZE.0,
        EDGE_SIZE.1,
    )
}

/// Centre and size of the edge scene's boxes: the pillar, the far wall.
pub const EDGE_BOXES: [(Vec3, Vec3); 2] = [
    (Vec3::new(-1.0, 1.5, -3.0), Vec3::new(2.0, 3.0, 1.0)),
    (Vec3::new(0.0, 5.0, -10.5), Vec3::new(40.0, 20.0, 1.0)),
];

/// The depth-edge scene.
pub fn edge_scene(world: &mut World, camera: Entity) {
    for (center, size) in EDGE_BOXES {
        spawn_box(world, center, size);
    }
    world.entity_mut(camera).insert((
        edge_camera().transform,
        AmbientLight {
            brightness: 1500.0,
            ..default()
        },
    ));
}

/// Centre and size of the thin-pole scene's boxes: a 5 cm pole 1.5 m in front of a wall.
pub const POLE_BOXES: [(Vec3, Vec3); 2] = [
    (Vec3::new(0.0, 1.0, -1.5), Vec3::new(0.05, 2.0, 0.05)),
    (Vec3::new(0.0, 1.0, -3.5), Vec3::new(40.0, 20.0, 1.0)),
];

/// Image size of the thin-pole view.
pub const POLE_SIZE: (u32, u32) = (160, 96);

/// Looking straight at the wall through the pole, from 5 m in front of the wall.
pub fn pole_camera() -> Pinhole {
    Pinhole::looking_at(
        Vec3::new(0.0, 1.0, 2.0),
        Vec3::new(0.0, 1.0, -3.0),
        POLE_SIZE.0,
        POLE_SIZE.1,
    )
}

/// The thin-pole scene.
pub fn pole_scene(world: &mut World, camera: Entity) {
    for (center, size) in POLE_BOXES {
        spawn_box(world, center, size);
    }
    world.entity_mut(camera).insert((
        pole_camera().transform,
        AmbientLight {
            brightness: 1500.0,
            ..default()
        },
    ));
}

/// A [`BenchScene`] at its own viewpoint with ambient light, as a harness scene.
pub fn bench_scene(scene: BenchScene) -> impl FnOnce(&mut World, Entity) {
    move |world, camera| {
        scene.spawn(world);
        world.entity_mut(camera).insert((
            scene.camera_pose(),
            AmbientLight {
                brightness: 1500.0,
                ..default()
            },
        ));
    }
}
