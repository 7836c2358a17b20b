//! The ray-traced reference against the rasteriser, and the algorithms against the reference.

use bevy::prelude::*;
use bevy_ao::ground_truth::{ReferenceCamera, ReferenceScene, ReferenceSettings, render_reference};
use bevy_ao::metrics::{AoImage, compare};
use bevy_ao::{AmbientOcclusion, AoBlur, SsaoPlusSettings, SsaoSettings};

use crate::harness::Harness;
use crate::scenes::{self, CREASE_SIZE};

/// The reference's primary rays hit the same surface point as the rasteriser: view depths
/// agree to 0.1 % on every pixel but those straddling a silhouette (at most 2 % of the image
/// here, where ray casts and the rasteriser's coverage rule pick different surfaces).
#[test]
fn reference_and_rasterised_depth_agree_off_silhouettes() {
    let (w, h) = CREASE_SIZE;
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(AmbientOcclusion::default());
    });
    let frame = harness.render(4);
    let camera = harness.camera;
    let world = harness.app.world_mut();
    let scene = ReferenceScene::from_world(world).unwrap();
    assert_eq!(scene.triangle_count(), 2 + 12, "floor quad and wall box");
    let camera = ReferenceCamera::from_world(world, camera).unwrap();
    assert_eq!((camera.width, camera.height), (w, h));
    let reference = render_reference(
        &scene,
        &camera,
        &ReferenceSettings {
            rays_per_pixel: 1,
            ..default()
        },
    );
    let mismatches = reference.surface_mismatches(&frame.depth, 1e-3);
    assert!(
        mismatches <= (w * h / 50) as usize,
        "{mismatches} of {} pixels hit another surface",
        w * h
    );
}

/// Against the ray-traced truth on the crease scene (radius 0.5 for all), SSAO+ is much closer
/// than full-sphere SSAO, whose flat surfaces read about 0.5 instead of 1; and the truth itself
/// is 1 on open floor and darker in the crease. 256 rays per pixel: noise sigma 0.031 per pixel,
/// negligible in region means.
#[test]
fn ssao_plus_is_closer_to_the_truth_than_ssao() {
    let (w, h) = CREASE_SIZE;
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let mut render = |settings: AmbientOcclusion| {
        harness.camera_mut().insert(settings);
        harness.render(4).ao
    };
    let ssao = render(AmbientOcclusion::ssao(SsaoSettings::default()).with_blur(AoBlur::None));
    let ssao_plus =
        render(AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()).with_blur(AoBlur::None));
    let camera = harness.camera;
    let world = harness.app.world_mut();
    let scene = ReferenceScene::from_world(world).unwrap();
    let camera = ReferenceCamera::from_world(world, camera).unwrap();
    let truth = render_reference(&scene, &camera, &ReferenceSettings::default());
    let image = |data: Vec<f32>| AoImage::new(w, h, data).unwrap();
    let truth_image = image(truth.ao.clone());
    let regions = scenes::crease_regions();
    let region_mean = |region: crate::harness::Region| {
        let pixels = region.pixels();
        pixels
            .iter()
            .map(|&(x, y)| truth.ao[(y * w + x) as usize])
            .sum::<f32>()
            / pixels.len() as f32
    };
    assert!(region_mean(regions.open_floor) > 0.99);
    assert!(region_mean(regions.crease) < 0.85);

    let ssao_metrics = compare(&image(ssao), &truth_image).unwrap();
    let plus_metrics = compare(&image(ssao_plus), &truth_image).unwrap();
    assert!(
        ssao_metrics.bias < -0.3,
        "SSAO's flat-surface darkening: {ssao_metrics:?}"
    );
    assert!(
        plus_metrics.rmse < 0.5 * ssao_metrics.rmse,
        "SSAO+ rmse {} vs SSAO {}",
        plus_metrics.rmse,
        ssao_metrics.rmse
    );
    assert!(plus_metrics.within_0_05 > 0.8, "{plus_metrics:?}");
}
