//! Procedural scenes shared by the render tests, the report and the showcase (feature
//! `scenes`): spawn helpers, and four [`BenchScene`]s with a camera pose each.
//!
//! Every surface is matte grey ([`ALBEDO`]), so AO differences show as luminance differences
//! and no specular highlight confuses a comparison.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;

/// Linear albedo of every scene surface; mid-grey keeps the lit image far from 0 and 1.
pub const ALBEDO: f32 = 0.3;

/// Centre and (x, z) size of the crease scene's floor.
pub const CREASE_FLOOR: (Vec3, Vec2) = (Vec3::new(0.0, 0.0, 3.5), Vec2::new(40.0, 13.0));
/// Centre and size of the crease scene's wall: 1 m high and deep, front face at z = -2.
pub const CREASE_WALL: (Vec3, Vec3) = (Vec3::new(0.0, 0.5, -2.5), Vec3::new(20.0, 1.0, 1.0));

/// A matte grey material (no specular highlight).
pub fn grey_material(world: &mut World) -> Handle<StandardMaterial> {
    world
        .resource_mut::<Assets<StandardMaterial>>()
        .add(StandardMaterial {
            base_color: Color::linear_rgb(ALBEDO, ALBEDO, ALBEDO),
            perceptual_roughness: 1.0,
            reflectance: 0.0,
            ..default()
        })
}

/// Spawns a mesh with a fresh grey material.
pub fn spawn_mesh(world: &mut World, mesh: Mesh, transform: Transform) -> Entity {
    let mesh = world.resource_mut::<Assets<Mesh>>().add(mesh);
    let material = grey_material(world);
    world
        .spawn((Mesh3d(mesh), MeshMaterial3d(material), transform))
        .id()
}

/// A horizontal floor rectangle (x by z extent) centred at `center`.
pub fn spawn_floor_patch(world: &mut World, center: Vec3, size: Vec2) -> Entity {
    let mesh = Plane3d::default().mesh().size(size.x, size.y).build();
    spawn_mesh(world, mesh, Transform::from_translation(center))
}

/// An axis-aligned box.
pub fn spawn_box(world: &mut World, center: Vec3, size: Vec3) -> Entity {
    spawn_mesh(
        world,
        Cuboid::from_size(size).into(),
        Transform::from_translation(center),
    )
}

/// A directional light shining along `direction`, without shadows (AO is what is compared).
pub fn spawn_sun(world: &mut World, illuminance: f32, direction: Vec3) -> Entity {
    world
        .spawn((
            DirectionalLight {
                illuminance,
                shadow_maps_enabled: false,
                ..default()
            },
            Transform::default().looking_to(direction, Vec3::Y),
        ))
        .id()
}

/// A cloth-like sheet, `width` (x) by `depth` (z), centred at the origin, folded into `folds`
/// sharp ridges along z of height `height`: a triangle-wave profile, the concave folds of a
/// draped cloth, with flat shading (each face its own normal).
pub fn folded_cloth_mesh(width: f32, depth: f32, folds: u32, height: f32) -> Mesh {
    let segments = (2 * folds.max(1)) as usize;
    let profile: Vec<Vec2> = (0..=segments)
        .map(|i| {
            let x = -width / 2.0 + width * i as f32 / segments as f32;
            Vec2::new(x, if i % 2 == 1 { height } else { 0.0 })
        })
        .collect();
    let (mut positions, mut normals, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for pair in profile.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let slope = (b - a).normalize();
        let normal = Vec3::new(-slope.y, slope.x, 0.0);
        let base = positions.len() as u32;
        for (p, z) in [
            (a, -depth / 2.0),
            (b, -depth / 2.0),
            (b, depth / 2.0),
            (a, depth / 2.0),
        ] {
            positions.push([p.x, p.y, z]);
            normals.push(normal.to_array());
        }
        // Counter-clockwise seen from above (+y).
        indices.extend([base, base + 3, base + 2, base, base + 2, base + 1]);
    }
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
    .with_inserted_indices(Indices::U32(indices))
}

/// A scene of the report and the showcase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Reflect)]
pub enum BenchScene {
    /// A floor meeting a wall: the analytic crease, with open floor and sky.
    Crease,
    /// Hard cases in one view: a thin pole before a wall, a 10 cm gap between a box and the
    /// wall, a 7 m depth edge, and floor at grazing angles towards the horizon.
    HardCases,
    /// The showcase: a crease, stairs, columns, a chair with thin legs, a sphere resting on the
    /// floor and a folded cloth.
    Showcase,
    /// Hollow props of thin closed planks (3 cm and less) on a floor, with space beneath and
    /// parts that run through each other: an open-topped cart on posts, axle and wheels, a table
    /// with an apron under its top, and a closed crate. Behind a visible plank lies more of the
    /// same prop, hidden, so one back-face layer says "open" where the prop occludes.
    HollowProps,
}

impl BenchScene {
    /// Every scene, in report order.
    pub const ALL: [BenchScene; 4] = [
        BenchScene::Crease,
        BenchScene::HardCases,
        BenchScene::Showcase,
        BenchScene::HollowProps,
    ];

    /// Short snake-case name, as used in the report.
    pub fn name(self) -> &'static str {
        match self {
            BenchScene::Crease => "crease",
            BenchScene::HardCases => "hard_cases",
            BenchScene::Showcase => "showcase",
            BenchScene::HollowProps => "hollow_props",
        }
    }

    /// The scene's viewpoint (Bevy's default 45 degree perspective is assumed).
    pub fn camera_pose(self) -> Transform {
        match self {
            BenchScene::Crease => {
                Transform::from_xyz(0.0, 2.2, 1.2).looking_at(Vec3::new(0.0, 0.2, -1.6), Vec3::Y)
            }
            BenchScene::HardCases => {
                Transform::from_xyz(0.6, 0.9, 2.5).looking_at(Vec3::new(0.0, 0.6, -2.0), Vec3::Y)
            }
            BenchScene::Showcase => {
                Transform::from_xyz(0.5, 2.2, 3.5).looking_at(Vec3::new(0.0, 0.3, -1.0), Vec3::Y)
            }
            BenchScene::HollowProps => {
                Transform::from_xyz(0.4, 1.5, 2.6).looking_at(Vec3::new(0.0, 0.35, -0.6), Vec3::Y)
            }
        }
    }

    /// Spawns the scene's geometry and a sun (no camera, no ambient light: both belong to the
    /// camera's owner).
    pub fn spawn(self, world: &mut World) {
        match self {
            BenchScene::Crease => {
                spawn_floor_patch(world, CREASE_FLOOR.0, CREASE_FLOOR.1);
                spawn_box(world, CREASE_WALL.0, CREASE_WALL.1);
            }
            BenchScene::HardCases => spawn_hard_cases(world),
            BenchScene::Showcase => spawn_showcase(world),
            BenchScene::HollowProps => spawn_hollow_props(world),
        }
        spawn_sun(world, 2000.0, Vec3::new(0.4, -1.0, -0.5));
    }
}

fn spawn_hard_cases(world: &mut World) {
    spawn_floor_patch(world, Vec3::new(0.0, 0.0, -20.0), Vec2::new(60.0, 60.0));
    spawn_box(world, CREASE_WALL.0, CREASE_WALL.1);
    // A 5 cm pole 1 m before the wall: halos around thin objects.
    spawn_box(
        world,
        Vec3::new(-0.8, 0.75, -1.0),
        Vec3::new(0.05, 1.5, 0.05),
    );
    // A cube 10 cm from the wall: a narrow gap.
    spawn_box(world, Vec3::new(0.6, 0.2, -1.7), Vec3::splat(0.4));
    // A pillar far behind the wall on the left: a large depth discontinuity at its edge.
    spawn_box(world, Vec3::new(-3.0, 1.5, -9.0), Vec3::new(1.0, 3.0, 1.0));
}

fn spawn_showcase(world: &mut World) {
    spawn_floor_patch(world, Vec3::ZERO, Vec2::splat(40.0));
    spawn_box(world, CREASE_WALL.0, CREASE_WALL.1);
    for step in 0..3 {
        let h = 0.2 * (step + 1) as f32;
        spawn_box(
            world,
            Vec3::new(-2.0, h / 2.0, -1.6 + 0.4 * step as f32),
            Vec3::new(1.2, h, 0.4),
        );
    }
    spawn_mesh(
        world,
        Sphere::new(0.5).mesh().uv(48, 24),
        Transform::from_xyz(0.3, 0.5, -0.6),
    );
    for x in [1.6, 2.4, 3.2] {
        spawn_mesh(
            world,
            Cylinder::new(0.2, 2.0).mesh().resolution(32).build(),
            Transform::from_xyz(x, 1.0, -1.4),
        );
    }
    // A chair: four 4 cm legs, a seat and a back.
    for (x, z) in [(-0.9, 0.5), (-0.5, 0.5), (-0.9, 0.9), (-0.5, 0.9)] {
        spawn_box(world, Vec3::new(x, 0.25, z), Vec3::new(0.04, 0.5, 0.04));
    }
    spawn_box(world, Vec3::new(-0.7, 0.52, 0.7), Vec3::new(0.5, 0.04, 0.5));
    spawn_box(world, Vec3::new(-0.7, 0.8, 0.93), Vec3::new(0.5, 0.5, 0.04));
    spawn_mesh(
        world,
        folded_cloth_mesh(1.2, 0.8, 4, 0.12),
        Transform::from_xyz(1.6, 0.0, 0.4),
    );
}

/// The boxes of [`BenchScene::HollowProps`] (centre, size), each a closed plank, post or panel.
fn hollow_prop_boxes() -> Vec<(Vec3, Vec3)> {
    let mut boxes = Vec::new();
    // An open-topped cart body of 3 cm planks, 0.3 m above the floor...
    let (centre, size, plank) = (Vec3::new(-0.6, 0.55, -0.8), Vec3::new(1.2, 0.5, 0.7), 0.03);
    boxes.extend(open_box_planks(centre, size, plank));
    // ... on four 5 cm posts that run through its corners and stand above its rim...
    for (sx, sz) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let corner = Vec3::new(
            sx * (size.x / 2.0 - 0.025),
            0.0,
            sz * (size.z / 2.0 - 0.025),
        );
        boxes.push((
            Vec3::new(centre.x + corner.x, 0.45, centre.z + corner.z),
            Vec3::new(0.05, 0.9, 0.05),
        ));
    }
    // ... and an axle under it, through both wheels (spawned as cylinders).
    boxes.push((Vec3::new(-0.6, 0.18, -0.8), Vec3::new(1.5, 0.05, 0.05)));
    // A table: a 4 cm top at 0.74 m, an apron of 2.5 cm planks 12 cm deep under it, 5 cm legs.
    let (top_centre, top_size) = (Vec3::new(1.1, 0.76, -0.5), Vec3::new(1.0, 0.04, 0.6));
    boxes.push((top_centre, top_size));
    let apron = Vec3::new(top_size.x - 0.1, 0.12, top_size.z - 0.1);
    for (centre, size) in open_box_planks(
        top_centre - Vec3::Y * (top_size.y / 2.0 + apron.y / 2.0),
        apron,
        0.025,
    )
    .into_iter()
    .skip(1)
    {
        boxes.push((centre, size));
    }
    for (sx, sz) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let x = top_centre.x + sx * (apron.x / 2.0 - 0.025);
        let z = top_centre.z + sz * (apron.z / 2.0 - 0.025);
        boxes.push((Vec3::new(x, 0.37, z), Vec3::new(0.05, 0.74, 0.05)));
    }
    // A closed crate of 2 cm panels on the floor, its lid overhanging by 1 cm.
    let (crate_centre, crate_size) = (Vec3::new(0.3, 0.2, 0.3), Vec3::splat(0.4));
    boxes.extend(open_box_planks(crate_centre, crate_size, 0.02));
    boxes.push((
        crate_centre + Vec3::Y * (crate_size.y / 2.0 + 0.01),
        Vec3::new(crate_size.x + 0.02, 0.02, crate_size.z + 0.02),
    ));
    boxes
}

/// The wheels of [`BenchScene::HollowProps`]' cart: (centre, radius, width) of cylinders along x.
const HOLLOW_PROP_WHEELS: [(Vec3, f32, f32); 2] = [
    (Vec3::new(-1.28, 0.18, -0.8), 0.18, 0.05),
    (Vec3::new(0.08, 0.18, -0.8), 0.18, 0.05),
];

/// The planks of an open-topped box of outer `size` centred at `centre`: the bottom first, then
/// the four walls, standing on the bottom and overlapping at the corners.
fn open_box_planks(centre: Vec3, size: Vec3, plank: f32) -> [(Vec3, Vec3); 5] {
    let half = size / 2.0;
    let wall_y = centre.y + plank / 2.0;
    let wall_height = size.y - plank;
    [
        (
            centre - Vec3::Y * (half.y - plank / 2.0),
            Vec3::new(size.x, plank, size.z),
        ),
        (
            Vec3::new(centre.x, wall_y, centre.z + half.z - plank / 2.0),
            Vec3::new(size.x, wall_height, plank),
        ),
        (
            Vec3::new(centre.x, wall_y, centre.z - half.z + plank / 2.0),
            Vec3::new(size.x, wall_height, plank),
        ),
        (
            Vec3::new(centre.x - half.x + plank / 2.0, wall_y, centre.z),
            Vec3::new(plank, wall_height, size.z),
        ),
        (
            Vec3::new(centre.x + half.x - plank / 2.0, wall_y, centre.z),
            Vec3::new(plank, wall_height, size.z),
        ),
    ]
}

fn spawn_hollow_props(world: &mut World) {
    spawn_floor_patch(world, Vec3::ZERO, Vec2::splat(40.0));
    for (centre, size) in hollow_prop_boxes() {
        spawn_box(world, centre, size);
    }
    for (centre, radius, width) in HOLLOW_PROP_WHEELS {
        spawn_mesh(
            world,
            Cylinder::new(radius, width).mesh().resolution(32).build(),
            Transform::from_translation(centre)
                .with_rotation(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::mesh::VertexAttributeValues;

    #[test]
    fn cloth_faces_point_up_and_span_the_requested_size() {
        let mesh = folded_cloth_mesh(1.2, 0.8, 4, 0.12);
        let Some(VertexAttributeValues::Float32x3(positions)) =
            mesh.attribute(Mesh::ATTRIBUTE_POSITION)
        else {
            panic!("no positions");
        };
        let Some(VertexAttributeValues::Float32x3(normals)) =
            mesh.attribute(Mesh::ATTRIBUTE_NORMAL)
        else {
            panic!("no normals");
        };
        assert_eq!(positions.len(), 8 * 4);
        assert!(normals.iter().all(|n| n[1] > 0.5));
        let max_y = positions.iter().map(|p| p[1]).fold(0.0, f32::max);
        let max_x = positions.iter().map(|p| p[0]).fold(0.0, f32::max);
        assert_eq!((max_y, max_x), (0.12, 0.6));
        // Winding agrees with the normals: counter-clockwise seen from where they point.
        let Some(Indices::U32(indices)) = mesh.indices() else {
            panic!("no indices");
        };
        for tri in indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|i| Vec3::from(positions[tri[i] as usize]));
            let n = Vec3::from(normals[tri[0] as usize]);
            assert!((b - a).cross(c - a).dot(n) > 0.0);
        }
    }
}
