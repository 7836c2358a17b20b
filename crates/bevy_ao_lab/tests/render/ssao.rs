//! Full-sphere SSAO on analytic scenes.

use bevy_ao::{AmbientOcclusion, AoBlur, SsaoSettings};

use crate::harness::{Frame, Harness, Region};
use crate::scenes::{self, CREASE_SIZE, FLOOR_SIZE};
use crate::ssao_model::{crease_solids, predicted_ssao};

/// The algorithm's own output, no blur: what these tests specify.
fn unblurred_ssao(settings: SsaoSettings) -> AmbientOcclusion {
    AmbientOcclusion::ssao(settings).with_blur(AoBlur::None)
}

fn assert_finite_in_unit_range(frame: &Frame) {
    for (i, ao) in frame.ao.iter().enumerate() {
        assert!(
            ao.is_finite() && (0.0..=1.0).contains(ao),
            "AO pixel {i} = {ao}"
        );
    }
}

/// Full-sphere SSAO sees half of its kernel below any flat surface, so an open floor comes out
/// at 0.5 by construction (seed, chapter 3). The bias lifts that: samples less than `bias` =
/// 0.025 behind the floor (5 % of the radius, about 4 % of the kernel seen head-on) do not
/// count, so the expected mean is about 0.54; the 64-point kernel's imbalance (binomial 3 sigma
/// = 0.19 per rotation, averaged over the 16 rotations of the noise tile to about 0.05) bounds
/// the rest.
#[test]
fn ssao_open_floor_is_about_half_occluded() {
    let mut harness = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, |world, camera| {
        scenes::open_floor_scene(world, camera);
        world
            .entity_mut(camera)
            .insert(unblurred_ssao(SsaoSettings::default()));
    });
    let frame = harness.render(4);
    assert_finite_in_unit_range(&frame);
    // Stay 8 pixels (more than the 0.5 m radius projects to) away from the screen edge.
    let centre = Region::new(8, 8, FLOOR_SIZE.0 - 8, FLOOR_SIZE.1 - 8);
    let mean = frame.ao_mean(centre);
    assert!(
        (0.49..=0.60).contains(&mean),
        "open-floor SSAO mean {mean}, expected about 0.54"
    );
}

/// In the crease where the floor meets a wall, part of the kernel lies inside the wall too, so
/// the crease must be clearly darker than open floor; sky pixels are unoccluded by definition;
/// nothing is NaN.
#[test]
fn ssao_crease_is_darker_than_open_floor_and_sky_is_one() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world
            .entity_mut(camera)
            .insert(unblurred_ssao(SsaoSettings::default()));
    });
    let frame = harness.render(4);
    assert_finite_in_unit_range(&frame);
    let regions = scenes::crease_regions();

    let open = frame.ao_mean(regions.open_floor);
    let crease = frame.ao_mean(regions.crease);
    // The kernel crowds its points near the centre (lengths 0.1 to 1 with the index squared),
    // so the wall darkens only the last few centimetres strongly: the CPU model predicts about
    // 0.46 against 0.60 in these regions. The exact values are checked pixel for pixel below.
    assert!(
        crease < open - 0.08,
        "crease AO {crease} is not darker than open floor {open}"
    );
    assert!((0.45..=0.65).contains(&open), "open floor AO {open}");

    assert_eq!(frame.lit_mean(regions.sky), 0.0, "sky region is not sky");
    for (x, y) in regions.sky.pixels() {
        assert_eq!(frame.ao_at(x, y), 1.0, "sky pixel ({x}, {y})");
    }
}

/// More samples must not change the expected value, only the noise: the open-floor mean of a
/// 16-point kernel stays within the same band as the default 64.
#[test]
fn ssao_kernel_size_changes_noise_not_mean() {
    let mut harness = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, |world, camera| {
        scenes::open_floor_scene(world, camera);
        world
            .entity_mut(camera)
            .insert(unblurred_ssao(SsaoSettings {
                kernel_size: 16,
                ..SsaoSettings::default()
            }));
    });
    let centre = Region::new(8, 8, FLOOR_SIZE.0 - 8, FLOOR_SIZE.1 - 8);
    let small = harness.render(4).ao_mean(centre);
    harness.camera_mut().insert(unblurred_ssao(SsaoSettings {
        kernel_size: 256,
        ..SsaoSettings::default()
    }));
    let large = harness.render(4).ao_mean(centre);
    assert!(
        (small - large).abs() < 0.08,
        "16-point mean {small} vs 256-point mean {large}"
    );
}

/// Every pixel of the GPU's SSAO equals the CPU model's (same kernel, mirror and depth test,
/// exact ray casts instead of a depth buffer). A pixel's value is a count over 64 samples, so
/// depth-buffer pixelation can flip a sample or two: allow 3/64 per pixel on 98 % of pixels,
/// and a mean error below 0.01, which systematic errors (wrong projection, wrong bias sign,
/// misread depth) would exceed many times over.
#[test]
fn ssao_matches_its_cpu_model_pixel_for_pixel() {
    let settings = SsaoSettings::default();
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(unblurred_ssao(settings));
    });
    let frame = harness.render(4);
    let camera = scenes::crease_camera();
    let solids = crease_solids();
    let mut errors = Vec::new();
    for (x, y) in frame.full().pixels() {
        if let Some(expected) = predicted_ssao(&camera, &solids, &settings, x, y) {
            errors.push((frame.ao_at(x, y) - expected).abs());
        }
    }
    assert!(errors.len() > 50_000, "{} surface pixels", errors.len());
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    let within =
        errors.iter().filter(|&&e| e <= 3.0 / 64.0 + 1e-3).count() as f32 / errors.len() as f32;
    assert!(mean < 0.01, "mean |gpu - model| = {mean}");
    assert!(
        within > 0.98,
        "only {:.1} % of pixels within 3/64",
        within * 100.0
    );
}
