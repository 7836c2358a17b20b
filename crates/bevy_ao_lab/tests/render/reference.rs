//! The ray-traced reference against the rasteriser, and the algorithms against the reference.

use bevy::prelude::*;
use bevy_ao::{AmbientOcclusion, AoBlur, SsaoPlusSettings, SsaoSettings};
use bevy_ao_lab::ground_truth::{
    ReferenceCamera, ReferenceScene, ReferenceSettings, render_reference,
};
use bevy_ao_lab::metrics::{AoImage, compare_surface};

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
        world
            .entity_mut(camera)
            .insert(AmbientOcclusion::ssao(SsaoSettings::default()));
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

/// Skill against the ray-traced truth on the crease scene (radius 0.5 for all, sky and
/// silhouettes masked): 1 - MSE / MSE of no AO, so "AO = 1 everywhere" scores exactly 0 and
/// fails every bound below. The truth itself is 1 on open floor and darker in the crease. With
/// 256 rays per pixel its noise (sigma 0.031) adds about 0.001 to every MSE, about 0.05 of no
/// AO's 0.017, so the bounds sit 0.1 below the values measured here (cosine HBAO 0.99, SSAO+
/// 0.67; SSAO -7.8, its flat-surface darkening of 0.40). This replaces an RMSE ordering that no
/// AO at all passed.
#[test]
fn skill_against_the_truth_on_the_crease() {
    let (w, h) = CREASE_SIZE;
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let mut render = |settings: AmbientOcclusion| {
        harness
            .camera_mut()
            .insert(settings.with_blur(AoBlur::None));
        harness.render(4)
    };
    let ssao = render(AmbientOcclusion::ssao(SsaoSettings::default()));
    let ssao_plus = render(AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()));
    let cosine = render(
        AmbientOcclusion::hbao(bevy_ao::HbaoSettings::default().with_counts(8, 12))
            .with_resolution(bevy_ao::AoResolution::Full),
    );
    let camera = harness.camera;
    let world = harness.app.world_mut();
    let scene = ReferenceScene::from_world(world).unwrap();
    let camera = ReferenceCamera::from_world(world, camera).unwrap();
    let truth = render_reference(&scene, &camera, &ReferenceSettings::default());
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

    let scored = truth.scored_mask(&cosine.depth, bevy_ao_lab::report::MISMATCH_TOLERANCE);
    let truth_image = AoImage::new(w, h, truth.ao.clone()).unwrap();
    let skill = |frame: &crate::harness::Frame| {
        let image = AoImage::new(w, h, frame.ao.clone()).unwrap();
        compare_surface(&image, &truth_image, &scored).unwrap()
    };
    let (ssao, ssao_plus, cosine) = (skill(&ssao), skill(&ssao_plus), skill(&cosine));
    println!("skill: ssao {ssao:?}\nssao+ {ssao_plus:?}\ncosine {cosine:?}");
    assert!(
        ssao.skill < -3.0 && ssao.false_occlusion > 0.3,
        "SSAO: {ssao:?}"
    );
    assert!(
        ssao_plus.skill > 0.55 && ssao_plus.false_occlusion < 0.01,
        "SSAO+: {ssao_plus:?}"
    );
    assert!(
        cosine.skill > 0.9 && cosine.bias_occluded.abs() < 0.03 && cosine.false_occlusion < 0.01,
        "cosine HBAO: {cosine:?}"
    );
}

/// Screen-space AO darkens the wall around a thin pole 1.5 m in front of it, although nothing
/// lies within the 0.5 m radius there: the truth is 1 on the wall. The halo is the widest run
/// of wall pixels beside the pole that are more than 0.1 darker than the algorithm's own level
/// on open wall (30+ pixels from the pole; for SSAO about 0.5 by design, for the others the
/// truth's 1), along the middle row. SSAO (no range check) and HBAO at the seed's 2 m radius
/// (its falloff still weighs a 1.5 m gap by 0.44) must show a halo, at most the width measured
/// here (lavapipe) plus one pixel; SSAO+'s range check, HBAO at 0.5 m and HBAO's cosine
/// estimator with back faces, at full and at half resolution, must show none. Bugs caught: a range check that stops working
/// (SSAO+ haloes), a radius test dropped from HBAO (HBAO at 0.5 m haloes), back faces that fill
/// the 1.5 m between the pole and the wall (the farthest back face taken at any distance: a
/// 7 px halo), back faces at half resolution read from a half-resolution layer (rasterised
/// between four pixels, it gave the pole's edge pixels the wall's back face: a slab to the
/// wall), and no AO at all (no halo where one must be).
#[test]
fn thin_object_halo_width_against_the_reference() {
    let (w, h) = crate::scenes::POLE_SIZE;
    let mut harness = Harness::new(w, h, crate::scenes::pole_scene);
    let hbao_half_metre = bevy_ao::HbaoSettings {
        radius: 0.5,
        ..bevy_ao::HbaoSettings::seed()
    };
    let cases = [
        (
            "ssao",
            AmbientOcclusion::ssao(SsaoSettings::default()),
            HALO_BOUNDS[0],
        ),
        (
            "ssao+",
            AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
            HALO_BOUNDS[1],
        ),
        (
            "hbao r=0.5",
            AmbientOcclusion::hbao(hbao_half_metre).with_resolution(bevy_ao::AoResolution::Full),
            HALO_BOUNDS[2],
        ),
        (
            "hbao r=2",
            AmbientOcclusion::hbao(bevy_ao::HbaoSettings::seed())
                .with_resolution(bevy_ao::AoResolution::Full),
            HALO_BOUNDS[3],
        ),
        (
            "hbao cosine, back faces",
            AmbientOcclusion::hbao(bevy_ao::HbaoSettings::default().with_counts(8, 12))
                .with_resolution(bevy_ao::AoResolution::Full)
                .with_thickness(bevy_ao::AoThickness::back_faces()),
            HALO_BOUNDS[4],
        ),
        (
            "hbao cosine, back faces, half resolution",
            AmbientOcclusion::hbao(bevy_ao::HbaoSettings::default().with_counts(8, 12))
                .with_thickness(bevy_ao::AoThickness::back_faces())
                .with_resolution(bevy_ao::AoResolution::Half),
            HALO_BOUNDS[5],
        ),
    ];
    harness.render(2);
    let camera = harness.camera;
    let world = harness.app.world_mut();
    let scene = ReferenceScene::from_world(world).unwrap();
    let reference_camera = ReferenceCamera::from_world(world, camera).unwrap();
    let truth = render_reference(&scene, &reference_camera, &ReferenceSettings::default());
    let row = (h / 2) as usize;
    let is_wall = |x: usize| truth.depth[row * w as usize + x].is_some_and(|d| d > 4.0);
    let pole_columns: Vec<usize> = (0..w as usize).filter(|&x| !is_wall(x)).collect();
    assert!(
        !pole_columns.is_empty() && pole_columns.len() < 10,
        "{pole_columns:?}"
    );
    let (left_edge, right_edge) = (pole_columns[0], *pole_columns.last().unwrap());
    for (name, settings, bound) in cases {
        harness
            .camera_mut()
            .insert(settings.with_blur(AoBlur::None));
        let frame = harness.render(4);
        let open: Vec<f32> = (0..w as usize)
            .filter(|&x| is_wall(x) && (x + 30 < left_edge || x > right_edge + 30))
            .map(|x| frame.ao[row * w as usize + x])
            .collect();
        let open_level = open.iter().sum::<f32>() / open.len() as f32;
        let dark = |x: usize| frame.ao[row * w as usize + x] < open_level - 0.1;
        let right = (right_edge + 1..w as usize)
            .take_while(|&x| is_wall(x) && dark(x))
            .count();
        let left = (0..left_edge)
            .rev()
            .take_while(|&x| is_wall(x) && dark(x))
            .count();
        let halo = left.max(right);
        let expected = if bound > 1 { 1..=bound } else { 0..=0 };
        assert!(
            expected.contains(&halo),
            "{name}: halo {halo} px (left {left}, right {right}, open wall {open_level}), expected {expected:?}"
        );
    }
}

/// Measured halo widths in pixels (SSAO, SSAO+, HBAO at 0.5 m, HBAO at 2 m, HBAO's cosine
/// estimator with back faces at full and at half resolution) plus one: 1 means "no halo"
/// (measured 0).
const HALO_BOUNDS: [usize; 6] = [2, 1, 1, 3, 1, 1];
