//! TAA and the AO's own history on one camera: both run, TAA's on the lit image after the
//! AO's. What the two together leave of a moved occluder's shadow, measured on the lit image,
//! and what the default's history (`AoTemporal::WithTaa`) shows in the first frame after a cut.

use bevy::anti_alias::taa::TemporalAntiAliasing;
use bevy::prelude::*;
use bevy_ao::{AmbientOcclusion, AoBlur, AoPreset, AoQuality, AoTemporal, HbaoSettings};
use bevy_ao_lab::ground_truth::{
    ReferenceCamera, ReferenceScene, ReferenceSettings, render_reference,
};
use bevy_ao_lab::harness::temporal::path_pose;
use bevy_ao_lab::metrics::{AoImage, compare_surface};
use bevy_ao_lab::report::{MISMATCH_TOLERANCE, REPORT_RADIUS};
use bevy_ao_lab::scenes::BenchScene;

use crate::harness::{Frame, Harness, luminance};
use crate::scenes::{self, FLOOR_SIZE, bench_scene};

/// Frames measured after the move.
const AFTER: usize = 16;

/// The lost shadow's lag on the lit image in each of the `AFTER` frames after a 0.5 m cube on an
/// open floor (seen from 3 m above, ambient light only, so a floor pixel's lit value is its
/// albedo times the AO PBR applied) moves 0.9 m: the mean, over the floor pixels it shadowed
/// before and that are open now, of how much darker each frame is than the settled image
/// (relative). HBAO at the Low preset, 1 m radius, unblurred, with the AO history or without,
/// with TAA or without.
fn lost_shadow_lag(taa: bool, history: bool) -> Vec<f32> {
    let mut cube = Entity::PLACEHOLDER;
    let settings = AmbientOcclusion::hbao(HbaoSettings {
        radius: 0.5,
        ..HbaoSettings::default().with_counts(8, 12)
    })
    .with_resolution(bevy_ao::AoResolution::Full)
    .with_preset(AoPreset::Low)
    .with_blur(AoBlur::None);
    let settings = match history {
        true => settings.with_temporal(AoTemporal::accumulate()),
        false => settings.with_temporal(AoTemporal::Off),
    };
    let mut harness = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, |world, camera| {
        scenes::open_floor_scene(world, camera);
        cube = bevy_ao_lab::scenes::spawn_box(world, Vec3::new(-0.6, 0.25, 0.0), Vec3::splat(0.5));
        world.entity_mut(camera).insert(settings);
        if taa {
            world
                .entity_mut(camera)
                .insert(TemporalAntiAliasing::default());
        }
    });
    // Both histories full (the AO's 16 frames, TAA's blend of about a tenth a frame).
    let before = harness.render(AoTemporal::DEFAULT_MAX_FRAMES + 48);
    let moved_to = Vec3::new(0.6, 0.25, 0.0);
    harness
        .app
        .world_mut()
        .entity_mut(cube)
        .insert(Transform::from_translation(moved_to));
    // The first frame read back with the cube at its new place (its depth changed), then the
    // next ones.
    let moved = |frame: &Frame| {
        let changed = (frame.depth.iter().zip(&before.depth))
            .filter(|(now, was)| (*now - *was).abs() > 0.1)
            .count();
        changed > 100
    };
    let mut frames: Vec<Frame> = Vec::new();
    for _ in 0..(AFTER + 20) {
        let Some(frame) = harness.next_readback() else {
            continue;
        };
        if !frames.is_empty() || moved(&frame) {
            frames.push(frame);
        }
        if frames.len() == AFTER {
            break;
        }
    }
    assert_eq!(frames.len(), AFTER, "the moved cube never showed");
    let settled = harness.render(AoTemporal::DEFAULT_MAX_FRAMES + 48);
    let lost: Vec<usize> = (0..settled.ao.len())
        .filter(|&i| before.depth[i] > 2.9 && settled.depth[i] > 2.9)
        .filter(|&i| before.ao[i] < 0.97 && settled.ao[i] > 0.999)
        .collect();
    assert!(lost.len() > 100, "{} pixels lost the shadow", lost.len());
    frames
        .iter()
        .map(|frame| {
            let lag: f32 = lost
                .iter()
                .map(|&i| {
                    let open = luminance(settled.lit[i]);
                    (open - luminance(frame.lit[i])) / open
                })
                .sum();
            lag / lost.len() as f32
        })
        .collect()
}

/// TAA on top of the AO history ghosts no more than the two apart: in each of the 16 frames
/// after the move, the lost shadow's lag with both is at most TAA's own lag (TAA alone, the AO
/// computed afresh every frame) plus the largest lag the AO history alone had up to that frame,
/// plus 0.01 (the lit image's 8 bits and the noise). Why that bound: TAA's output is a convex
/// blend of its clamped history and this frame's input, so it cannot lag its input's worst
/// frame by more than it lags a fresh input. And the ghost fades: after 16 frames it is at most
/// half of the first frame's (the AO history alone keeps (15/16)^15 = 0.38 of it). Measured
/// (lavapipe), lag after 1, 4 and 16 frames: AO history 0.033, 0.027, 0.013; TAA 0.0005, 0,
/// 0; both 0.037, 0.030, 0.015; neither 0. Bugs caught: the two histories compounding (an AO
/// history that reads TAA's output, or TAA fed a history that never converges).
#[test]
fn taa_over_the_ao_history_ghosts_no_more_than_the_two_apart() {
    let fresh = lost_shadow_lag(false, false);
    let history = lost_shadow_lag(false, true);
    let taa = lost_shadow_lag(true, false);
    let both = lost_shadow_lag(true, true);
    let show = |lags: &[f32]| {
        [1, 2, 4, 8, 16]
            .map(|k| format!("{k}: {:.4}", lags[k - 1]))
            .join(", ")
    };
    println!("lost shadow's lag on the lit image after frames");
    println!("  neither history: {}", show(&fresh));
    println!("  AO history:      {}", show(&history));
    println!("  TAA:             {}", show(&taa));
    println!("  both:            {}", show(&both));
    // Without either history the first frame after the move already shows the open floor.
    assert!(fresh[0].abs() <= 0.01, "{fresh:?}");
    for k in 0..AFTER {
        let worst_history = history[..=k].iter().copied().fold(0.0f32, f32::max);
        let bound = taa[k].max(0.0) + worst_history + 0.01;
        assert!(
            both[k] <= bound,
            "frame {}: both histories lag {} > TAA {} + the AO history's worst {}",
            k + 1,
            both[k],
            taa[k],
            worst_history
        );
    }
    assert!(
        both[AFTER - 1] <= 0.5 * both[0].max(0.02),
        "the ghost did not fade: {both:?}"
    );
}

/// The skill against the ray-traced reference at the report's radius of AO read on the
/// showcase at 320x180, on the scored pixels (no sky, no silhouette mismatch).
struct ShowcaseSkill {
    truth: AoImage,
    scored: Vec<bool>,
}

impl ShowcaseSkill {
    fn new(harness: &mut Harness, depth: &[f32]) -> Self {
        let camera = harness.camera;
        let world = harness.app.world_mut();
        let reference_scene = ReferenceScene::from_world(world).unwrap();
        let view = ReferenceCamera::from_world(world, camera).unwrap();
        let settings = ReferenceSettings {
            radius: REPORT_RADIUS,
            ..ReferenceSettings::default()
        };
        let reference = render_reference(&reference_scene, &view, &settings);
        Self {
            scored: reference.scored_mask(depth, MISMATCH_TOLERANCE),
            truth: AoImage::new(320, 180, reference.ao).unwrap(),
        }
    }

    fn of(&self, ao: Vec<f32>) -> f64 {
        let image = AoImage::new(320, 180, ao).unwrap();
        compare_surface(&image, &self.truth, &self.scored)
            .unwrap()
            .skill
    }
}

/// Cuts on a TAA camera: the default and `AoQuality::Temporal` keep a history there, and the
/// first frame after a cut (a 40 degree turn, past `AoTemporal::CUT_ANGLE`, after 40 to 45
/// frames elsewhere, so six cuts land on six of the history's noise strata) has the whole
/// bilateral blur, which runs after the history and narrows only as the history grows. On the
/// showcase at 320x180 the skill of each first frame against the reference is pinned to the
/// single frame without a history on the same camera (its fixed noise pattern): the six cuts'
/// mean within 0.015 below it and each within 0.03. Measured (one slice of 8 steps, both
/// levels): single 0.772; first frames 0.749 to 0.776, means 0.762 and 0.763: a cut penalty of
/// 0.01 on average (a frame of the history's strata scores below the fixed pattern), which
/// issue #48 asks to remove; the bounds leave 0.005 and 0.008 over it. Bugs caught: a cut that
/// keeps the old view's history (a ghost of the other pose), the blur not at its widest where
/// the history starts over (an unblurred first frame reads 0.45 there).
#[test]
fn after_a_cut_a_taa_camera_shows_a_whole_blurred_frame_at_once() {
    let scene = BenchScene::Showcase;
    let mut harness = Harness::new(320, 180, bench_scene(scene));
    let pose = scene.camera_pose();
    let elsewhere = path_pose(pose, 80);
    let camera = harness.camera;
    harness
        .camera_mut()
        .insert((TemporalAntiAliasing::default(), pose));
    harness
        .camera_mut()
        .insert(AmbientOcclusion::default().with_temporal(AoTemporal::Off));
    harness.render(8);
    let (single, depth) = harness.output_now(camera).expect("the AO output");
    let skill = ShowcaseSkill::new(&mut harness, &depth);
    let single = skill.of(single);
    assert!(
        single > 0.7,
        "skill {single:.3} without a history: is the AO on?"
    );
    for (name, settings) in [
        ("the default", AmbientOcclusion::default()),
        ("Temporal", AoQuality::Temporal.settings()),
    ] {
        let after_cuts: Vec<f64> = (0..6)
            .map(|extra| {
                harness.camera_mut().insert((settings, elsewhere));
                harness.render(40 + extra);
                harness.camera_mut().insert(pose);
                harness.update();
                let (first, _) = harness.output_now(camera).expect("the AO output");
                let (_, _, texels) = harness.history().expect("a history under TAA");
                let longest = texels.iter().map(|t| t.frames).max();
                assert_eq!(longest, Some(1), "{name}: the history did not start over");
                skill.of(first)
            })
            .collect();
        let mean = after_cuts.iter().sum::<f64>() / after_cuts.len() as f64;
        println!(
            "{name}: first frames after cuts: skill {after_cuts:.3?}, mean {mean:.3}; single {single:.3}"
        );
        assert!(
            mean >= single - 0.015 && after_cuts.iter().all(|&s| s >= single - 0.03),
            "{name}: the first frames after cuts score {after_cuts:.3?}, a single frame {single:.3}"
        );
    }
}

/// The bilateral blur after a long history is a light one: after 40 still frames on a TAA
/// camera, `AoQuality::Temporal` (its blur narrowed where the history is full, to
/// `AoBlur::HISTORY_MIN_SIGMA`) scores at least 0.005 above the same level without a blur on
/// the showcase at 320x180: the light blur evens out the per-texel error the history's strata
/// leave, which the whole blur does too but at the cost of the detail a converged history
/// resolves. Measured: narrowed 0.808, unblurred 0.797, the whole blur after the history 0.793
/// (the bound is about half the narrowed blur's gain). Bugs caught: a blur that does not narrow
/// with the history's frames (`history-blur-never-narrows`), no blur after the history.
#[test]
fn a_long_history_narrows_the_blur_after_it() {
    let scene = BenchScene::Showcase;
    let mut harness = Harness::new(320, 180, bench_scene(scene));
    let camera = harness.camera;
    harness
        .camera_mut()
        .insert((TemporalAntiAliasing::default(), scene.camera_pose()));
    let converged = |harness: &mut Harness, settings: AmbientOcclusion| {
        harness.camera_mut().insert(settings);
        harness.render(40);
        harness.output_now(camera).expect("the AO output")
    };
    let narrowed = AoQuality::Temporal.settings();
    let (narrowed_ao, depth) = converged(&mut harness, narrowed);
    let (unblurred_ao, _) = converged(&mut harness, narrowed.with_blur(AoBlur::None));
    let skill = ShowcaseSkill::new(&mut harness, &depth);
    let (narrowed, unblurred) = (skill.of(narrowed_ao), skill.of(unblurred_ao));
    println!("converged: narrowed blur {narrowed:.3}, unblurred {unblurred:.3}");
    assert!(unblurred > 0.7, "skill {unblurred:.3}: is the AO on?");
    assert!(
        narrowed >= unblurred + 0.005,
        "the blur after a converged history: {narrowed:.3}, unblurred {unblurred:.3}"
    );
}
