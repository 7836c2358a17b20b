//! The plugin as a game uses it, with no feature of this crate: one camera with the default
//! ambient occlusion over a few meshes lit by ambient light and a sun.
//!
//! ```text
//! cargo run --example basic
//! ```

use bevy::prelude::*;
use bevy_ao::prelude::*;

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, AmbientOcclusionPlugin))
        .add_systems(Startup, setup)
        .run();
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(-2.5, 2.0, 4.0).looking_at(Vec3::new(0.0, 0.5, 0.0), Vec3::Y),
        // AoQuality::Balanced; `AmbientOcclusion::from(AoQuality::High)` for another level.
        AmbientOcclusion::default(),
        // AO darkens indirect light only, so the scene needs some.
        AmbientLight {
            brightness: 800.0,
            ..default()
        },
    ));
    commands.spawn((
        DirectionalLight::default(),
        Transform::from_xyz(3.0, 6.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    let grey = materials.add(Color::srgb(0.8, 0.8, 0.8));
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(10.0, 10.0))),
        MeshMaterial3d(grey.clone()),
    ));
    let cube = meshes.add(Cuboid::new(1.0, 1.0, 1.0));
    for (x, z) in [(0.0, 0.0), (1.05, 0.2), (0.4, -1.1)] {
        commands.spawn((
            Mesh3d(cube.clone()),
            MeshMaterial3d(grey.clone()),
            Transform::from_xyz(x, 0.5, z),
        ));
    }
    commands.spawn((
        Mesh3d(meshes.add(Sphere::new(0.5))),
        MeshMaterial3d(grey),
        Transform::from_xyz(-1.2, 0.5, 0.6),
    ));
}
