//! Full-sphere SSAO on analytic scenes.

use bevy_ao::{AmbientOcclusion, SsaoSettings};

use crate::harness::{Frame, Harness, Region};
use crate::scenes::{self, CREASE_SIZE, FLOOR_SIZE};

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
        world.entity_mut(camera).insert(AmbientOcclusion::default());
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
        world.entity_mut(camera).insert(AmbientOcclusion::default());
    });
    let frame = harness.render(4);
    assert_finite_in_unit_range(&frame);
    let regions = scenes::crease_regions();

    let open = frame.ao_mean(regions.open_floor);
    let crease = frame.ao_mean(regions.crease);
    // A point at the foot of a wall has a further quarter of its sphere inside the wall: about
    // 0.25 instead of 0.5 for full-sphere SSAO. Ask for a clear margin, not the exact value.
    assert!(
        crease < open - 0.1,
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
        world.entity_mut(camera).insert(AmbientOcclusion::ssao(SsaoSettings {
            kernel_size: 16,
            ..SsaoSettings::default()
        }));
    });
    let centre = Region::new(8, 8, FLOOR_SIZE.0 - 8, FLOOR_SIZE.1 - 8);
    let small = harness.render(4).ao_mean(centre);
    harness
        .camera_mut()
        .insert(AmbientOcclusion::ssao(SsaoSettings {
            kernel_size: 256,
            ..SsaoSettings::default()
        }));
    let large = harness.render(4).ao_mean(centre);
    assert!(
        (small - large).abs() < 0.08,
        "16-point mean {small} vs 256-point mean {large}"
    );
}
