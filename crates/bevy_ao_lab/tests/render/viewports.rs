//! Viewports and projections for every algorithm: tiny and odd sizes, resizing, split screen,
//! orthographic and HDR cameras, fields of view.

use std::sync::{Arc, Mutex};

use bevy::camera::{RenderTarget, ScalingMode, Viewport};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy_ao::inspect::AoOutputImage;
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoResolution, HbaoSettings, SsaoPlusSettings,
    SsaoSettings,
};

use crate::hard_cases::{assert_valid, every_algorithm, second_camera};
use crate::harness::{Frame, Harness, Region};
use crate::scenes::{self, CREASE_SIZE};

/// 1x1, 2x3 and an odd 1023x767 (not a multiple of the 8x8 workgroup): every algorithm and
/// blur renders without a render error or a NaN (the harness's sentinel shows as -1). At
/// 1023x767 the AO is the 320x240 frame's, resolution-independent as a world-space radius makes
/// it: the crease within 0.06 of it (16 noise rotations per tile at both sizes; measured within
/// 0.03), and the bottom-right 8x8 block (open floor, the last partial workgroup) within 0.05 of
/// the block left of it. Each algorithm at half resolution too (valid, and the same crease at
/// 1023x767). Bugs caught: a dispatch rounded down (the last partial workgroups never written),
/// or a radius in pixels rather than metres.
#[test]
fn tiny_and_odd_viewports_render_valid_ao() {
    let mut at_crease_size = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let mut crease_means = Vec::new();
    for settings in every_algorithm() {
        at_crease_size.camera_mut().insert(settings);
        let frame = at_crease_size.render(4);
        crease_means.push(frame.ao_mean(scenes::crease_regions().crease));
    }
    drop(at_crease_size);
    for (w, h) in [(1, 1), (2, 3), (1023, 767)] {
        let mut harness = Harness::new(w, h, |world, camera| {
            scenes::crease_scene(world, camera, 1500.0, 0.0);
        });
        for (settings, crease_mean) in every_algorithm().into_iter().zip(&crease_means) {
            for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
                harness.camera_mut().insert(settings.with_blur(blur));
                let frame = harness.render(3);
                let context = format!("{w}x{h} {} {}", settings.algorithm.name(), blur.name());
                assert_valid(&frame.ao, &context);
                if w < 1000 || blur != settings.blur {
                    continue;
                }
                assert_same_crease(&frame, *crease_mean, &context);
                let corner = frame.ao_mean(Region::new(w - 8, h - 8, w, h));
                let beside = frame.ao_mean(Region::new(w - 16, h - 8, w - 8, h));
                assert!(
                    (corner - beside).abs() < 0.05,
                    "{context}: last workgroup {corner} vs its neighbour {beside}"
                );
            }
        }
        // At half resolution too: 1x1 is a one-texel grid, 1023x767 a 512x384 one.
        for (settings, crease_mean) in every_algorithm().into_iter().zip(&crease_means) {
            harness
                .camera_mut()
                .insert(settings.with_resolution(AoResolution::Half));
            let frame = harness.render(3);
            let context = format!("{w}x{h} {} half", settings.algorithm.name());
            assert_valid(&frame.ao, &context);
            if w > 1000 {
                assert_same_crease(&frame, *crease_mean, &context);
            }
        }
    }
}

/// The crease of a frame of the crease scene at any size, within 0.06 of its mean at 320x240.
fn assert_same_crease(frame: &Frame, at_crease_size: f32, context: &str) {
    let camera = scenes::Pinhole {
        width: frame.width,
        height: frame.height,
        ..scenes::crease_camera()
    };
    let crease = frame.ao_mean(camera.floor_region(-0.6, 0.6, -1.99, -1.85, 0.0));
    assert!(
        (crease - at_crease_size).abs() < 0.06,
        "{context}: crease {crease} vs {at_crease_size} at 320x240"
    );
}

/// The viewport changes size every frame for 300 frames, at full and at half resolution: no
/// render error, and the AO memory stays exactly that of the first frame: two target-sized
/// textures (HBAO and its bilateral blur) of 2 or 4 bytes per pixel, or at half resolution two
/// of half the target's size and the full-resolution output, whatever the viewport. Bug caught:
/// textures sized to the viewport, reallocated on every resize (or a scratch texture per size).
#[test]
fn resizing_the_viewport_every_frame_is_safe() {
    for resolution in [AoResolution::Full, AoResolution::Half] {
        resize_every_frame(resolution);
    }
}

fn resize_every_frame(resolution: AoResolution) {
    let (w, h) = (96, 64);
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(
            AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
                .with_resolution(resolution),
        );
    });
    harness.update();
    let first = harness.render_stats().ao_texture_bytes;
    // Full: the AO texture and the blur's, target-sized. Half: those two at half the target in
    // each axis (48x32) and the full-resolution output.
    let texels = match resolution {
        AoResolution::Full => 2 * u64::from(w * h),
        AoResolution::Half => 2 * u64::from(w * h / 4) + u64::from(w * h),
    };
    let texel = first / texels;
    assert!(
        first == texels * texel && (texel == 2 || texel == 4),
        "{resolution:?}: {first} bytes for {texels} texels"
    );
    for frame in 0..300u32 {
        let size = UVec2::new(8 + (frame * 13) % (w - 8), 4 + (frame * 7) % (h - 4));
        harness.camera_mut().get_mut::<Camera>().unwrap().viewport = Some(Viewport {
            physical_position: UVec2::ZERO,
            physical_size: size,
            ..default()
        });
        harness.update();
        let stats = harness.render_stats();
        assert_eq!(
            stats.ao_texture_bytes, first,
            "{resolution:?}: frame {frame}, viewport {size}"
        );
    }
}

/// Two cameras share one target side by side, SSAO on the left and SSAO+ on the right, both at
/// full and then both at half resolution. Each camera's AO lands in its own viewport and PBR
/// reads it there: on open floor the right half's lit image matches the plain image (SSAO+
/// reads 1 there), the left half's is darker (SSAO reads about 0.55). At half resolution each
/// camera's half-resolution textures are its own, indexed from its viewport's corner.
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
            .spawn((second_camera(target, transform), ambient, Tonemapping::None))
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
    for resolution in [AoResolution::Full, AoResolution::Half] {
        harness
            .camera_mut()
            .insert(AmbientOcclusion::ssao(SsaoSettings::default()).with_resolution(resolution));
        harness.app.world_mut().entity_mut(right).insert(
            AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()).with_resolution(resolution),
        );
        let lit = harness.render(6);
        assert_eq!(harness.render_stats().views, 2);
        check_split_screen(&lit, &plain, half, &captured.lock().unwrap(), resolution);
    }
}

/// The split screen's checks: each half's lit ratio and AO on open floor.
fn check_split_screen(
    lit: &Frame,
    plain: &Frame,
    half: UVec2,
    images: &[Option<Vec<u8>>; 2],
    resolution: AoResolution,
) {
    let h = half.y;

    // Open floor, in each half's own coordinates: the middle of the lower third.
    let local = Region::new(half.x / 4, h * 2 / 3, half.x * 3 / 4, h * 5 / 6);
    let shifted = |dx: u32| Region::new(local.x0 + dx, local.y0, local.x1 + dx, local.y1);
    let ratio = |region| lit.lit_mean(region) / plain.lit_mean(region);
    let (left_ratio, right_ratio) = (ratio(shifted(0)), ratio(shifted(half.x)));
    assert!(
        (right_ratio - 1.0).abs() < 0.03,
        "{resolution:?}: right (SSAO+) lit ratio {right_ratio}"
    );
    assert!(
        left_ratio < 0.9,
        "{resolution:?}: left (SSAO) lit ratio {left_ratio}"
    );

    let decode = |bytes: &[u8]| bevy_ao_lab::report::decode_ao_readback(bytes, half.x, half.y).0;
    let [Some(left_ao), Some(right_ao)] = images.clone().map(|b| b.map(|b| decode(&b))) else {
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
        "{resolution:?}: left AO {}",
        mean(&left_ao)
    );
    assert!(
        mean(&right_ao) > 0.95,
        "{resolution:?}: right AO {}",
        mean(&right_ao)
    );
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

/// HDR cameras run AO the same way (the AO texture does not depend on the target format).
#[test]
fn hdr_cameras_get_the_same_ao() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(AmbientOcclusion::default());
    });
    let ldr = harness.render(4).ao;
    harness.camera_mut().insert(bevy::camera::Hdr);
    let hdr = harness.render(4).ao;
    assert_eq!(ldr, hdr);
}

/// The radius is in world units, not pixels: the same crease strip (world region) reads the
/// same AO through fields of view of 30, 45 and 70 degrees, within 0.05 (the strip covers
/// different pixels, so noise and pixelation differ). HBAO runs at a 0.4 m radius here: its
/// `max_screen_radius` clamp is a screen-space limit by design, and the seed's 2 m radius hits
/// it at this distance (then the crease reads 0.52, 0.45 and 0.42 at the three angles).
#[test]
fn field_of_view_keeps_ao_in_world_units() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let unclamped_hbao = AmbientOcclusion::hbao(HbaoSettings {
        radius: 0.4,
        ..HbaoSettings::default().with_counts(8, 12)
    })
    .with_resolution(AoResolution::Full);
    let [ssao, ssao_plus, ..] = every_algorithm();
    for settings in [ssao, ssao_plus, unclamped_hbao] {
        let mut means = Vec::new();
        for degrees in [30.0f32, 45.0, 70.0] {
            let fov_y = degrees.to_radians();
            harness.camera_mut().insert((
                settings,
                Projection::Perspective(PerspectiveProjection {
                    fov: fov_y,
                    ..default()
                }),
            ));
            let frame = harness.render(4);
            let camera = scenes::Pinhole {
                fov_y,
                ..scenes::crease_camera()
            };
            means.push(frame.ao_mean(camera.floor_region(-0.3, 0.3, -1.99, -1.8, 0.0)));
        }
        let (lo, hi) = means
            .iter()
            .fold((1.0f32, 0.0f32), |(l, h), &m| (l.min(m), h.max(m)));
        assert!(
            hi - lo < 0.05,
            "{}: crease AO {means:?} across fields of view",
            settings.algorithm.name()
        );
    }
}
