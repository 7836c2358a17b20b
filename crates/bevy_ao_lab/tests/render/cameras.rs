//! Cameras games use beside the one main view: a second camera rendering into an image
//! (minimaps, portals), a camera with nothing to occlude, and a target resized to a sliver and
//! back (a window dragged small).

use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureFormat, TextureUsages};
use bevy_ao::inspect::AoOutputImage;
use bevy_ao::{AmbientOcclusion, AoQuality};

use crate::hard_cases::assert_valid;
use crate::harness::{Frame, Harness, Region, max_abs_difference};
use crate::scenes::{self, CREASE_SIZE};

/// `region` of the crease image on a target `1 / divisor` its size.
fn scaled(region: Region, divisor: u32) -> Region {
    Region::new(
        region.x0 / divisor,
        region.y0 / divisor,
        region.x1 / divisor,
        region.y1 / divisor,
    )
}

/// A second camera with the main one's view renders into an image of half the size, before the
/// main camera (as a minimap or portal would): it gets its own AO, the same in the crease and
/// on the open floor as the main camera's within 0.06 (a world-space radius is resolution
/// independent; the tolerance of `tiny_and_odd_viewports_render_valid_ao`), and the main
/// camera's AO is exactly what it is without the second camera's. Removing its AO, then the
/// camera, leaves the main camera as it was. Bugs caught: two views sharing one view's AO
/// textures or slot, or AO state that outlives its camera.
#[test]
fn an_image_camera_beside_the_main_one_gets_its_own_ao() {
    let (w, h) = (CREASE_SIZE.0 / 2, CREASE_SIZE.1 / 2);
    let mut second = Entity::PLACEHOLDER;
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(AmbientOcclusion::default());
        let mut target = Image::new_target_texture(w, h, TextureFormat::Rgba8UnormSrgb, None);
        target.texture_descriptor.usage |= TextureUsages::COPY_SRC;
        let mut images = world.resource_mut::<Assets<Image>>();
        let target = images.add(target);
        let ao = images.add(AoOutputImage::new_image(w, h));
        let transform = *world.get::<Transform>(camera).unwrap();
        let ambient = world.get::<AmbientLight>(camera).unwrap().clone();
        second = world
            .spawn((
                Camera3d::default(),
                Camera {
                    order: -1,
                    ..default()
                },
                RenderTarget::Image(target.into()),
                transform,
                ambient,
                Msaa::Off,
                Tonemapping::None,
                AoOutputImage(ao),
                AmbientOcclusion::default(),
            ))
            .id();
    });
    let main_camera = harness.camera;
    harness.render(4);
    assert_eq!(harness.render_stats().views, 2);
    let (main_ao, _) = harness
        .output_now(main_camera)
        .expect("the main camera's AO");
    let (image_ao, _) = harness.output_now(second).expect("the image camera's AO");
    assert_valid(&image_ao, "image camera");
    let regions = scenes::crease_regions();
    for (name, region) in [
        ("crease", regions.crease),
        ("open floor", regions.open_floor),
    ] {
        let ours = Frame::mean(&image_ao, w, scaled(region, 2));
        let main = Frame::mean(&main_ao, CREASE_SIZE.0, region);
        assert!(
            (ours - main).abs() <= 0.06,
            "{name}: image camera {ours}, main camera {main}"
        );
    }
    assert!(Frame::mean(&image_ao, w, scaled(regions.crease, 2)) < 0.75);

    harness
        .app
        .world_mut()
        .entity_mut(second)
        .remove::<AmbientOcclusion>();
    harness.render(4);
    assert_eq!(harness.render_stats().views, 1);
    let (alone, _) = harness.output_now(main_camera).unwrap();
    let change = max_abs_difference(&alone, &main_ao);
    assert!(change <= 1e-3, "the main camera's AO changed by {change}");
    harness.app.world_mut().entity_mut(second).despawn();
    harness.render(4);
    let (after, _) = harness.output_now(main_camera).unwrap();
    assert!(max_abs_difference(&after, &main_ao) <= 1e-3);
}

/// A camera with AO and no mesh in view, at every level: every pixel reads exactly 1 (nothing
/// occludes sky) and no render error. Bug caught: a pass that reads an empty depth prepass
/// as a surface at depth 0 (NaN, or a black frame).
#[test]
fn a_camera_with_nothing_in_view_reads_unoccluded() {
    let mut harness = Harness::new(64, 48, |world, camera| {
        world.entity_mut(camera).insert(AmbientLight {
            brightness: 1500.0,
            ..default()
        });
    });
    for level in AoQuality::ALL {
        harness.camera_mut().insert(AmbientOcclusion::from(level));
        let frame = harness.render_after_change();
        let wrong = frame.ao.iter().filter(|v| **v != 1.0).count();
        assert_eq!(wrong, 0, "{level:?}: {wrong} pixels below 1");
    }
}

/// The camera's target shrinks to one row, then one column, and grows back, every level in
/// turn: no render error or NaN on the way, and back at full size the AO is what it was (within
/// 0.02 in the crease and on the open floor; a single-frame level's noise is fixed without TAA,
/// so its pixels within 0.002). Bugs caught: a division by a zero-sized half-resolution grid,
/// textures that keep the sliver's size, or a history reprojected across the size change.
#[test]
fn a_target_resized_to_a_sliver_and_back_recovers() {
    let (w, h) = CREASE_SIZE;
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let RenderTarget::Image(target) = harness.camera_mut().get::<RenderTarget>().unwrap().clone()
    else {
        panic!("the harness renders into an image");
    };
    let resize = |harness: &mut Harness, width: u32, height: u32| {
        let mut images = harness.app.world_mut().resource_mut::<Assets<Image>>();
        images.get_mut(&target.handle).unwrap().resize(Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        });
    };
    let regions = scenes::crease_regions();
    for level in AoQuality::ALL {
        harness.camera_mut().insert(AmbientOcclusion::from(level));
        let before = harness.render(20);
        for (width, height) in [(w, 1), (1, h), (1, 1)] {
            resize(&mut harness, width, height);
            for _ in 0..3 {
                harness.update();
            }
        }
        resize(&mut harness, w, h);
        let after = harness.render(20);
        assert_valid(&after.ao, &format!("{level:?} after the sliver"));
        for (name, region) in [
            ("crease", regions.crease),
            ("open floor", regions.open_floor),
        ] {
            let (now, then) = (after.ao_mean(region), before.ao_mean(region));
            assert!(
                (now - then).abs() <= 0.02,
                "{level:?} {name}: {now} after the sliver, {then} before"
            );
        }
        if level != AoQuality::Temporal {
            let change = max_abs_difference(&after.ao, &before.ao);
            assert!(change <= 0.002, "{level:?}: pixels changed by {change}");
        }
    }
}
