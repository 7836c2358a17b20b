//! A user's glTF scene, as the report and the showcase load it: it renders with AO and the
//! reference sees its triangles; a missing file is a clear error.

use std::path::Path;

use bevy::prelude::*;
use bevy_ao::AmbientOcclusion;
use bevy_ao_lab::ground_truth::ReferenceScene;

use crate::gltf_support as gltf;
use crate::harness::Harness;
use crate::scenes::{FOV_Y, Pinhole};

const SIZE: (u32, u32) = (160, 120);

fn camera() -> Pinhole {
    Pinhole {
        transform: Transform::from_xyz(0.0, 2.5, 3.5).looking_at(Vec3::ZERO, Vec3::Y),
        width: SIZE.0,
        height: SIZE.1,
        fov_y: FOV_Y,
    }
}

/// `tests/data/box_on_floor.gltf`: a 1 m cube on a 6 m floor (12 triangles). The floor right in
/// front of the cube is occluded, floor 1.5 m away is not.
#[test]
fn gltf_scene_gets_ao_and_a_reference() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/box_on_floor.gltf");
    let mut handle = None;
    let mut harness = Harness::new(SIZE.0, SIZE.1, |world, entity| {
        handle = Some(gltf::spawn(world, &path).expect("test file"));
        world.entity_mut(entity).insert((
            camera().transform,
            AmbientOcclusion::ssao_plus(default()),
            AmbientLight {
                brightness: 1500.0,
                ..default()
            },
        ));
    });
    let handle = handle.unwrap();
    let mut frames = 0;
    while !gltf::loaded(harness.app.world(), &handle).unwrap() {
        harness.update();
        frames += 1;
        assert!(frames < 500, "the glTF file did not load");
    }
    let frame = harness.render(6);
    let scene = ReferenceScene::from_world(harness.app.world_mut()).unwrap();
    assert_eq!(scene.triangle_count(), 12);
    let probe = |p: Vec3| {
        let pixel = camera().project(p);
        frame.ao_at(pixel.x as u32, pixel.y as u32)
    };
    let (crease, open) = (
        probe(Vec3::new(0.0, 0.0, 0.56)),
        probe(Vec3::new(1.5, 0.0, 1.5)),
    );
    // SSAO+ reads about 0.8 within a few centimetres of a wall and 1 on open floor.
    assert!(crease < 0.9 && open > 0.95, "crease {crease}, open {open}");
}

#[test]
fn a_missing_gltf_file_is_a_clear_error() {
    // The path is checked before the asset server is asked.
    let mut world = World::new();
    let error = gltf::spawn(&mut world, Path::new("no/such/scene.glb")).unwrap_err();
    assert!(error.contains("no/such/scene.glb"), "{error}");
}
