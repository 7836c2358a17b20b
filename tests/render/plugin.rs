//! The plugin's user-facing behaviour: debug view, bad input, unsupported camera setups.

use bevy::prelude::*;
use bevy_ao::{AmbientOcclusion, AoDebugView, SsaoSettings};

use crate::harness::Harness;
use crate::scenes::{self, CREASE_SIZE};

/// The debug view replaces the camera's image with the AO texture: every pixel's grey level is
/// its AO value, up to 8-bit sRGB quantisation (under 0.01 in linear terms for values above
/// 0.2, the darkest this scene gets).
#[test]
fn debug_view_shows_the_ao_texture() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 2000.0);
        world
            .entity_mut(camera)
            .insert((AmbientOcclusion::default(), AoDebugView));
    });
    let frame = harness.render(4);
    let worst = frame
        .lit
        .iter()
        .zip(&frame.ao)
        .flat_map(|(rgb, ao)| rgb.iter().map(move |c| (c - ao).abs()))
        .fold(0.0, f32::max);
    assert!(
        worst < 0.01,
        "debug view differs from the AO texture by {worst}"
    );

    harness.camera_mut().remove::<AoDebugView>();
    let lit = harness.render(4);
    let sky = scenes::crease_regions().sky;
    assert_eq!(
        lit.lit_mean(sky),
        0.0,
        "the lit image is back: sky is the clear colour"
    );
}

/// NaN, infinite, negative and zero parameters render like their documented clamps: identical
/// to the sanitized settings (which darken the crease: kernel 1, the default radius, bias 0 and
/// intensity 16), no NaN (the harness's sentinel would show as -1) and no panic.
#[test]
fn invalid_parameters_render_as_their_clamped_values() {
    let bad = SsaoSettings {
        kernel_size: 0,
        radius: f32::NAN,
        bias: -1.0,
        intensity: f32::INFINITY,
    };
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(AmbientOcclusion::ssao(bad));
    });
    let with_bad = harness.render(4);
    assert!(
        with_bad.ao.iter().all(|v| (0.0..=1.0).contains(v)),
        "non-finite or out-of-range AO"
    );
    // Bug caught: NaN settings reaching the shader (a NaN radius makes every pixel NaN, which
    // the sentinel shows as -1) or clamped to something that no longer occludes.
    let crease = with_bad.ao_mean(scenes::crease_regions().crease);
    assert!(
        crease < 0.5,
        "clamped settings do not occlude the crease: {crease}"
    );
    let (clamped, messages) = AmbientOcclusion::ssao(bad).sanitized();
    assert_eq!(messages.len(), 4);
    harness.camera_mut().insert(clamped);
    let with_clamped = harness.render(4);
    assert_eq!(with_bad.ao, with_clamped.ao);

    // Radius zero, clamped to MIN_RADIUS (0.1 mm, a hundredth of a pixel here) with the bias
    // clamped to the radius: every sample reads its own pixel's depth, so it is occluded only
    // if its offset is below -radius, which no kernel point is. Exactly 1 everywhere. Bug
    // caught: a radius of 0 reaching the shader (0 / 0 in the range check) or a bias not
    // clamped to the radius (the default 2.5 cm bias would be a different clamp).
    harness
        .camera_mut()
        .insert(AmbientOcclusion::ssao(SsaoSettings {
            radius: 0.0,
            ..default()
        }));
    let tiny = harness.render(4);
    let darkest = tiny.ao.iter().copied().fold(1.0, f32::min);
    assert_eq!(darkest, 1.0, "radius 0 occludes something");
}

/// MSAA is refused with a warning: the camera renders without AO, nothing is allocated, and
/// switching MSAA off brings the AO back.
#[test]
fn msaa_cameras_render_without_ao() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world
            .entity_mut(camera)
            .insert((AmbientOcclusion::default(), Msaa::Sample4));
    });
    harness.render(4);
    assert_eq!(harness.render_stats().views, 0);
    harness.camera_mut().insert(Msaa::Off);
    let frame = harness.render(4);
    assert_eq!(harness.render_stats().views, 1);
    assert!(frame.ao_mean(scenes::crease_regions().crease) < 0.55);
}

/// An inactive camera does no AO work; reactivating it resumes.
#[test]
fn inactive_cameras_do_no_ao_work() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(AmbientOcclusion::default());
    });
    harness.render(4);
    assert_eq!(harness.render_stats().views, 1);
    harness.camera_mut().get_mut::<Camera>().unwrap().is_active = false;
    harness.update();
    harness.update();
    assert_eq!(harness.render_stats().views, 0);
    harness.camera_mut().get_mut::<Camera>().unwrap().is_active = true;
    harness.render(4);
    assert_eq!(harness.render_stats().views, 1);
}
