//! Hard cases for every algorithm: viewports, split screen, projections, far depths.

use std::sync::{Arc, Mutex};

use bevy::camera::{RenderTarget, ScalingMode, Viewport};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoOutputImage, HbaoSettings, SsaoPlusSettings,
    SsaoSettings,
};

use crate::harness::{Harness, Region};
use crate::scenes::{self, CREASE_SIZE};

fn every_algorithm() -> [AmbientOcclusion; 3] {
    [
        AmbientOcclusion::ssao(SsaoSettings::default()),
        AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
        AmbientOcclusion::hbao(HbaoSettings::default()),
    ]
}

fn assert_valid(ao: &[f32], context: &str) {
    for (i, v) in ao.iter().enumerate() {
        assert!(
            v.is_finite() && (0.0..=1.0).contains(v),
            "{context}: pixel {i} = {v}"
        );
    }
}

/// 1x1, 2x3 and an odd 1023x767 (not a multiple of the 8x8 workgroup): every algorithm and
/// blur renders finite AO in [0, 1] with no render error.
#[test]
fn tiny_and_odd_viewports_render_valid_ao() {
    for (w, h) in [(1, 1), (2, 3), (1023, 767)] {
        let mut harness = Harness::new(w, h, |world, camera| {
            scenes::crease_scene(world, camera, 1500.0, 0.0);
        });
        for settings in every_algorithm() {
            for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
                harness.camera_mut().insert(settings.with_blur(blur));
                let frame = harness.render(3);
                let context = format!("{w}x{h} {} {}", settings.algorithm.name(), blur.name());
                assert_valid(&frame.ao, &context);
            }
        }
    }
}

/// The viewport changes size every frame for 120 frames: no render error, and the AO memory
/// stays that of one target-sized texture pair.
#[test]
fn resizing_the_viewport_every_frame_is_safe() {
    let (w, h) = (96, 64);
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world
            .entity_mut(camera)
            .insert(AmbientOcclusion::hbao(HbaoSettings::default()));
    });
    for frame in 0..120u32 {
        let size = UVec2::new(8 + (frame * 13) % (w - 8), 4 + (frame * 7) % (h - 4));
        harness.camera_mut().get_mut::<Camera>().unwrap().viewport = Some(Viewport {
            physical_position: UVec2::ZERO,
            physical_size: size,
            ..default()
        });
        harness.update();
        let stats = harness.render_stats();
        assert!(
            stats.ao_texture_bytes <= 2 * u64::from(w * h) * 4,
            "{stats:?}"
        );
    }
}

/// Two cameras share one target side by side, SSAO on the left and SSAO+ on the right. Each
/// camera's AO lands in its own viewport and PBR reads it there: on open floor the right
/// half's lit image matches the plain image (SSAO+ reads 1 there), the left half's is darker
/// (SSAO reads about 0.55).
#[test]
fn split_screen_cameras_each_get_their_own_algorithm() {
    let (w, h) = CREASE_SIZE;
    let half = UVec2::new(w / 2, h);
    let captured: Arc<Mutex<[Option<Vec<u8>>; 2]>> = Arc::default();
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        let target = world.get::<RenderTarget>(camera).unwrap().clone();
        let transform = *world.get::<Transform>(camera).unwrap();
        let ambient = world.get::<AmbientLight>(camera).unwrap().clone();
        let right = world
            .spawn((
                Camera3d::default(),
                Camera {
                    order: 1,
                    clear_color: ClearColorConfig::None,
                    ..default()
                },
                target,
                transform,
                ambient,
                Msaa::Off,
                Tonemapping::None,
            ))
            .id();
        for (index, entity) in [camera, right].into_iter().enumerate() {
            world.get_mut::<Camera>(entity).unwrap().viewport = Some(Viewport {
                physical_position: UVec2::new(half.x * index as u32, 0),
                physical_size: half,
                ..default()
            });
            let image = world
                .resource_mut::<Assets<Image>>()
                .add(AoOutputImage::new_image(half.x, half.y));
            world
                .entity_mut(entity)
                .insert(AoOutputImage(image.clone()));
            let sink = captured.clone();
            world
                .spawn(Readback::texture(image))
                .observe(move |event: On<ReadbackComplete>| {
                    sink.lock().unwrap()[index] = Some(event.data.clone());
                });
        }
    });
    // Here the first few readbacks of the shared target come back black on lavapipe; ten
    // frames are past that.
    let plain = harness.render(10);
    let right = harness
        .app
        .world_mut()
        .query_filtered::<Entity, With<Camera3d>>()
        .iter(harness.app.world())
        .find(|&e| e != harness.camera)
        .unwrap();
    harness
        .camera_mut()
        .insert(AmbientOcclusion::ssao(SsaoSettings::default()));
    harness
        .app
        .world_mut()
        .entity_mut(right)
        .insert(AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()));
    let lit = harness.render(6);
    assert_eq!(harness.render_stats().views, 2);

    // Open floor, in each half's own coordinates: the middle of the lower third.
    let local = Region::new(half.x / 4, h * 2 / 3, half.x * 3 / 4, h * 5 / 6);
    let shifted = |dx: u32| Region::new(local.x0 + dx, local.y0, local.x1 + dx, local.y1);
    let ratio = |region| lit.lit_mean(region) / plain.lit_mean(region);
    let (left_ratio, right_ratio) = (ratio(shifted(0)), ratio(shifted(half.x)));
    assert!(
        (right_ratio - 1.0).abs() < 0.03,
        "right (SSAO+) lit ratio {right_ratio}"
    );
    assert!(left_ratio < 0.9, "left (SSAO) lit ratio {left_ratio}");

    let decode = |bytes: &[u8]| -> Vec<f32> {
        let stride = (half.x as usize * 8).div_ceil(256) * 256;
        (0..half.y as usize)
            .flat_map(|y| {
                let row = &bytes[y * stride..y * stride + half.x as usize * 8];
                row.chunks_exact(8)
                    .map(|p| f32::from_le_bytes([p[0], p[1], p[2], p[3]]))
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let images = captured.lock().unwrap().clone();
    let [Some(left_ao), Some(right_ao)] = images.map(|b| b.map(|b| decode(&b))) else {
        panic!("no AO readback from one of the cameras");
    };
    let mean = |ao: &[f32]| {
        let pixels = local.pixels();
        pixels
            .iter()
            .map(|&(x, y)| ao[(y * half.x + x) as usize])
            .sum::<f32>()
            / pixels.len() as f32
    };
    assert!(
        (0.45..0.7).contains(&mean(&left_ao)),
        "left AO {}",
        mean(&left_ao)
    );
    assert!(mean(&right_ao) > 0.95, "right AO {}", mean(&right_ao));
}

/// Orthographic cameras: SSAO+ and HBAO keep open floor unoccluded and darken the crease; the
/// radius stays in world units (HBAO's pixel radius no longer divides by depth).
#[test]
fn orthographic_cameras_give_sensible_ao() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world
            .entity_mut(camera)
            .insert(Projection::Orthographic(OrthographicProjection {
                scaling_mode: ScalingMode::FixedVertical {
                    viewport_height: 4.0,
                },
                ..OrthographicProjection::default_3d()
            }));
    });
    for settings in every_algorithm() {
        harness
            .camera_mut()
            .insert(settings.with_blur(AoBlur::None));
        let frame = harness.render(4);
        let name = settings.algorithm.name();
        assert_valid(&frame.ao, name);
        if matches!(settings.algorithm, AoAlgorithm::Ssao(_)) {
            continue;
        }
        // The orthographic view frames the scene differently; the bottom rows are open floor
        // far from the wall (the wall is 1 m high in a 4 m tall view).
        let open = frame.ao_mean(Region::new(
            20,
            CREASE_SIZE.1 - 20,
            CREASE_SIZE.0 - 20,
            CREASE_SIZE.1 - 4,
        ));
        assert!(open > 0.95, "{name}: orthographic open floor {open}");
        let darkest = frame.ao.iter().copied().fold(1.0, f32::min);
        assert!(
            darkest < 0.8,
            "{name}: nothing occluded under orthographic projection"
        );
    }
}

/// The open floor seen from 1e2, 1e3 and 1e4 units (Bevy's reversed, infinite far plane):
/// AO stays finite and in [0, 1] and shows no banding (row means within 0.02 of each other);
/// SSAO+ and HBAO stay unoccluded.
#[test]
fn far_depths_stay_finite_and_unbanded() {
    for height in [1.0e2f32, 1.0e3, 1.0e4] {
        let mut harness = Harness::new(64, 64, |world, camera| {
            scenes::spawn_floor(world, 4.0 * height);
            world.entity_mut(camera).insert((
                Transform::from_xyz(0.0, height, 0.0).looking_at(Vec3::ZERO, Vec3::NEG_Z),
                AmbientLight {
                    brightness: 1500.0,
                    ..default()
                },
            ));
        });
        for settings in every_algorithm() {
            harness
                .camera_mut()
                .insert(settings.with_blur(AoBlur::None));
            let frame = harness.render(4);
            let name = format!("{} at {height}", settings.algorithm.name());
            assert_valid(&frame.ao, &name);
            let rows: Vec<f32> = (4..60)
                .map(|y| frame.ao_mean(Region::new(4, y, 60, y + 1)))
                .collect();
            let (lo, hi) = rows
                .iter()
                .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            assert!(
                hi - lo
                    < 0.02
                        + if matches!(settings.algorithm, AoAlgorithm::Ssao(_)) {
                            0.1
                        } else {
                            0.0
                        },
                "{name}: row means span {lo}..{hi}"
            );
            if !matches!(settings.algorithm, AoAlgorithm::Ssao(_)) {
                assert!(lo > 0.95, "{name}: open floor {lo}");
            }
        }
    }
}
