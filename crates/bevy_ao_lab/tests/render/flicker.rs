//! The image over time on a still camera with TAA (`harness::still_taa`), what per-frame skill
//! cannot see: a noise pattern that changes every frame, blurred into patches wider than TAA's
//! 3x3 clamp, boils on screen however unbiased it is.

use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;
use bevy_ao::{AmbientOcclusion, AoQuality};
use bevy_ao_lab::harness::still_taa::StillTaaRuler;
use bevy_ao_lab::report::{BEVY_SSAO_RADIUS, REPORT_RADIUS};
use bevy_ao_lab::scenes::BenchScene;

use crate::harness::{Harness, HarnessOptions};
use crate::scenes::bench_scene;

/// Rays per pixel of each of the ruler's references: enough for skill to tell AO from none
/// (their noise is taken out of grain, which this test does not read).
const RAYS: u32 = 64;

/// On the showcase at 320x180 with TAA, ambient light only, still: the default and Fast (its
/// cheapest level, whose one slice is the noisiest) change the lit image from frame to frame by
/// no more than Bevy's SSAO High on the same camera, the peer a player compares, and the
/// default is still AO (its last frame's skill at least 0.7: no AO scores 0 and flickers 0,
/// the default scores 0.77 without TAA). The bound is the peer's, measured in the same run, so
/// it moves with the device as ours does. Measured (lavapipe), lit flicker in levels of 255:
/// Bevy High 0.335; before (a pattern moved by the R2 sequence every frame) default 0.471 and
/// Fast 0.756; a fixed pattern 0.262 and 0.373; the history `WithTaa` keeps, 0.072 and 0.081.
/// Bugs caught: the noise moving every frame under TAA, the history off under TAA, AO off.
#[test]
fn under_taa_the_default_and_fast_flicker_no_more_than_bevy_ssao_high() {
    let mut harness = Harness::with_options(
        320,
        180,
        HarnessOptions::as_shipped(),
        bench_scene(BenchScene::Showcase),
    );
    let ruler = StillTaaRuler::new(&mut harness, RAYS, &[REPORT_RADIUS, BEVY_SSAO_RADIUS])
        .expect("the ruler");
    let bevy = ruler
        .measure(&mut harness, BEVY_SSAO_RADIUS, true, &|camera| {
            camera.insert(ScreenSpaceAmbientOcclusion {
                quality_level: ScreenSpaceAmbientOcclusionQualityLevel::High,
                ..default()
            });
        })
        .expect("Bevy's SSAO High");
    for (name, settings) in [
        ("the default", AmbientOcclusion::default()),
        ("Fast", AoQuality::Fast.settings()),
    ] {
        let ours = ruler
            .measure(&mut harness, REPORT_RADIUS, true, &|camera| {
                camera.insert(settings);
            })
            .expect("ours");
        let skill = ours.last_frame.expect("an AO texture").skill;
        println!(
            "{name}: lit flicker {:.3} levels (Bevy High {:.3}), skill {skill:.3}",
            ours.lit_flicker, bevy.lit_flicker
        );
        assert!(
            ours.lit_flicker <= bevy.lit_flicker,
            "{name} flickers {:.3} levels, Bevy's SSAO High {:.3}",
            ours.lit_flicker,
            bevy.lit_flicker
        );
        assert!(skill >= 0.7, "{name}: skill {skill:.3}: is the AO on?");
    }
    ruler.finish(&mut harness);
}
