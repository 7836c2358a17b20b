//! How the AO reaches Bevy's lit image: the borrowed PBR slot (`render::pbr_slot`), direct light
//! untouched, removal, and "no work for cameras without the component". These tests are the
//! alarm for a Bevy upgrade that changes the internals the slot relies on.

use bevy::core_pipeline::prepass::{DeferredPrepass, ViewPrepassTextures};
use bevy::pbr::{DefaultOpaqueRendererMethod, ScreenSpaceAmbientOcclusion};
use bevy::prelude::*;
use bevy_ao::AoPass;
use bevy_ao::{AmbientOcclusion, SsaoSettings};

use crate::harness::{Frame, Harness};
use crate::scenes::{self, ALBEDO, CREASE_SIZE};

/// Bevy 0.19's `ssao_multibounce` (`bevy_pbr/src/ssao/ssao_utils.wgsl`): the factor PBR
/// multiplies ambient light by, for a visibility and an albedo channel.
fn bevy_multibounce(visibility: f32, albedo: f32) -> f32 {
    let a = 2.0404 * albedo - 0.3324;
    let b = -4.7951 * albedo + 0.6417;
    let c = 2.7552 * albedo + 0.6903;
    let x = visibility;
    x.max(((x * a + b) * x + c) * x)
}

/// Render-world entities carrying Bevy's SSAO component: our views hide it after the PBR key
/// is set, so in steady state only the slot's donors carry it.
fn bevy_ssao_components(harness: &mut Harness) -> usize {
    let world = harness.render_world_mut();
    world
        .query_filtered::<(), With<ScreenSpaceAmbientOcclusion>>()
        .iter(world)
        .count()
}

/// Under ambient light only, every lit pixel with AO equals the plain pixel times Bevy's
/// multibounce of *our* AO value at that pixel. The tolerance is the 8-bit sRGB quantisation
/// of both images: half a code step is at most 1.4 % of a linear value above 0.05, so a ratio
/// of two such values is within 3 %; the mean error must be far smaller still.
#[test]
fn bevy_pbr_multiplies_ambient_light_by_our_ao() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let plain = harness.render(4);
    harness.camera_mut().insert(AmbientOcclusion::default());
    let with_ao = harness.render(4);
    assert_lit_is_plain_times_multibounce(&plain, &with_ao, "forward");
}

/// Every measurable pixel of `with_ao` is `plain` times Bevy's multibounce of its AO (the
/// tolerance derived above), and the crease is visibly darker.
fn assert_lit_is_plain_times_multibounce(plain: &Frame, with_ao: &Frame, context: &str) {
    let mut errors = Vec::new();
    for (i, (lit, base)) in with_ao.lit.iter().zip(&plain.lit).enumerate() {
        if base[1] < 0.05 {
            continue; // sky or too dark to measure a ratio
        }
        let expected = bevy_multibounce(with_ao.ao[i], ALBEDO);
        errors.push((lit[1] / base[1] - expected).abs());
    }
    assert!(
        errors.len() > 1000,
        "{context}: only {} measurable pixels",
        errors.len()
    );
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    let max = errors.iter().copied().fold(0.0, f32::max);
    assert!(
        mean < 0.01,
        "{context}: mean |ratio - multibounce(ao)| = {mean}"
    );
    assert!(
        max < 0.04,
        "{context}: max |ratio - multibounce(ao)| = {max}"
    );

    let regions = scenes::crease_regions();
    assert!(
        with_ao.lit_mean(regions.crease) < 0.9 * plain.lit_mean(regions.crease),
        "{context}: the crease is not darker with AO"
    );
}

/// A deferred camera (Bevy's `DeferredPrepass`, every material deferred) gets AO in the crease
/// (below 0.9: SSAO+ reads 0.82 there, HBAO under 0.75), none on the open floor (above 0.95, as
/// SSAO+ and HBAO read there forward) and
/// the forward camera's AO within 0.02 in both, for an algorithm that reads depth only (the
/// default) and one that reads the prepass normals (SSAO+), and Bevy's deferred lighting
/// applies it as forward PBR does (the ratios of the test above). Bugs caught: the
/// slot's texture missing from the deferred lighting pass (the ratio stays 1), or normals read
/// from a prepass texture the deferred path leaves empty.
#[test]
fn deferred_cameras_get_the_forward_cameras_ao() {
    for settings in [
        AmbientOcclusion::default(),
        AmbientOcclusion::ssao_plus(default()),
    ] {
        let forward = {
            let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
                scenes::crease_scene(world, camera, 1500.0, 0.0);
                world.entity_mut(camera).insert(settings);
            });
            harness.render(4)
        };
        let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
            world.insert_resource(DefaultOpaqueRendererMethod::deferred());
            scenes::crease_scene(world, camera, 1500.0, 0.0);
            world.entity_mut(camera).insert(DeferredPrepass);
        });
        let plain = harness.render(4);
        harness.camera_mut().insert(settings);
        let deferred = harness.render(4);
        let context = format!("deferred {}", settings.algorithm.name());
        let world = harness.render_world_mut();
        let gbuffers: Vec<bool> = world
            .query::<&ViewPrepassTextures>()
            .iter(world)
            .map(|textures| textures.deferred.is_some())
            .collect();
        assert_eq!(gbuffers, [true], "{context}: the camera is not deferred");
        let regions = scenes::crease_regions();
        let (crease, open) = (
            deferred.ao_mean(regions.crease),
            deferred.ao_mean(regions.open_floor),
        );
        assert!(
            crease < 0.9 && open > 0.95,
            "{context}: crease {crease}, open floor {open}"
        );
        for (name, region) in [
            ("crease", regions.crease),
            ("open floor", regions.open_floor),
        ] {
            let (ours, theirs) = (deferred.ao_mean(region), forward.ao_mean(region));
            assert!(
                (ours - theirs).abs() <= 0.02,
                "{context}: {name} AO {ours} against the forward camera's {theirs}"
            );
        }
        assert_lit_is_plain_times_multibounce(&plain, &deferred, &context);
    }
}

/// AO attenuates indirect light only: with no ambient light, a sun-lit scene is the same
/// image with and without AO (a post-process multiply would darken it).
#[test]
fn direct_light_is_not_occluded() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 0.0, 3000.0);
    });
    let plain = harness.render(4);
    assert!(
        plain.lit_mean(scenes::crease_regions().open_floor) > 0.05,
        "the sun does not light the floor"
    );
    harness
        .camera_mut()
        .insert(AmbientOcclusion::ssao(SsaoSettings::default()));
    let with_ao = harness.render(4);
    let regions = scenes::crease_regions();
    assert!(with_ao.ao_mean(regions.crease) < 0.5, "AO did not run");
    // Identical rendering up to one 8-bit code step.
    let difference = plain.max_lit_difference(&with_ao);
    assert!(difference <= 0.01, "direct light changed by {difference}");
}

/// A camera without the component costs nothing: no AO texture, no AO pass, no span. Adding
/// the component starts exactly our pass (never Bevy's SSAO); removing it returns the image to
/// Bevy's plain output and frees the view's AO state.
#[test]
fn ao_runs_only_while_the_component_is_present() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 500.0);
    });
    let plain = harness.render(8);
    let stats = harness.render_stats();
    assert_eq!((stats.views, stats.ao_texture_bytes), (0, 0));
    assert_eq!(harness.gpu_time(AoPass::Ssao), None);

    harness
        .camera_mut()
        .insert(AmbientOcclusion::ssao(SsaoSettings::default()));
    let with_ao = harness.render(8);
    let stats = harness.render_stats();
    assert_eq!(stats.views, 1);
    assert!(stats.ao_texture_bytes >= u64::from(CREASE_SIZE.0 * CREASE_SIZE.1) * 2);
    let gpu_ms = harness.gpu_time(AoPass::Ssao);
    assert!(
        gpu_ms.is_some_and(|ms| ms > 0.0),
        "no GPU time for the SSAO pass: {gpu_ms:?}"
    );
    assert_eq!(
        harness.gpu_time(AoPass::BevySsao),
        None,
        "Bevy's own SSAO ran on our camera"
    );
    assert!(
        plain.max_lit_difference(&with_ao) > 0.02,
        "AO changed nothing"
    );

    // The slot's donor exists while AO runs; SSAO reads depth only, so no normal prepass.
    assert_eq!(bevy_ssao_components(&mut harness), 1);
    let normals = harness
        .render_world_mut()
        .query::<&ViewPrepassTextures>()
        .iter(harness.render_world_mut())
        .map(|textures| textures.normal.is_some())
        .collect::<Vec<_>>();
    assert_eq!(normals, [false], "SSAO forced a normal prepass");

    harness.camera_mut().remove::<AmbientOcclusion>();
    let removed = harness.render(4);
    assert_eq!(harness.render_stats().views, 0);
    assert_eq!(
        bevy_ssao_components(&mut harness),
        0,
        "the donor outlived its view"
    );
    let difference = plain.max_lit_difference(&removed);
    assert!(
        difference <= 0.01,
        "image after removal differs by {difference}"
    );
}
