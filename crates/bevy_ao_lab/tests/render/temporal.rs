//! The temporal history (`AoTemporal`): on a still camera it is the exact mean of the frames it
//! saw, whose strata add up to a pass with sixteen times the samples (against the CPU twin and
//! the analytic crease); revealed surfaces, cuts, resizes and setting changes start over; the
//! motion-vector prepass exists only while a history needs it.

use bevy::core_pipeline::prepass::MotionVectorPrepass;
use bevy::diagnostic::FrameCount;
use bevy::prelude::*;
use bevy_ao::kernel::history_blend;
use bevy_ao::{
    AmbientOcclusion, AoBlur, AoPreset, AoResolution, AoTemporal, HbaoSettings, NormalSource,
};
use bevy_ao_lab::harness::HistoryTexel;

use crate::estimators::{RADIUS, crease_harness, twin_errors, wall_distances, wall_visibility};
use crate::harness::{Frame, Harness};
use crate::hbao_model::{Sampling, history_frame_weight, predicted_hbao};
use crate::scenes::{self, CREASE_SIZE, FLOOR_SIZE};
use crate::ssao_model::crease_solids;

/// The history length of every test here: the default.
const FRAMES: u32 = AoTemporal::DEFAULT_MAX_FRAMES;

/// The cheapest HBAO the report measures, one slice of 4 steps per side, unblurred: its noise
/// is what the history must average away.
fn cheap_hbao() -> AmbientOcclusion {
    let settings = HbaoSettings {
        radius: RADIUS,
        normals: NormalSource::FromDepth,
        ..HbaoSettings::default().with_counts(2, 4)
    };
    AmbientOcclusion::hbao(settings)
        .with_resolution(AoResolution::Full)
        .with_blur(AoBlur::None)
        .with_temporal(AoTemporal::accumulate())
}

/// `cheap_hbao` with the horizon estimator, whose slices weigh alike: its frames do too, so its
/// history is the plain mean of its frames (the cosine estimator's weighs each frame by its
/// slice's measure, checked against the twin).
fn cheap_horizon_hbao() -> AmbientOcclusion {
    let mut settings = cheap_hbao();
    if let bevy_ao::AoAlgorithm::Hbao(hbao) = &mut settings.algorithm {
        hbao.estimator = bevy_ao::HbaoEstimator::Horizon;
    }
    settings
}

/// The newest history after the last frame.
fn history(harness: &mut Harness) -> Vec<HistoryTexel> {
    harness.history().expect("the camera keeps a history").2
}

/// The frames the history of the texels with a surface averages, as (smallest, largest).
fn frame_range(texels: &[HistoryTexel]) -> (u32, u32) {
    texels
        .iter()
        .filter(|t| t.frames > 0)
        .fold((u32::MAX, 0), |(lo, hi), t| {
            (lo.min(t.frames), hi.max(t.frames))
        })
}

/// Renders frames until every surface texel's history starts over (a cut just happened), and
/// returns what the AO pass wrote in that frame.
fn until_reset(harness: &mut Harness) -> Vec<f32> {
    for _ in 0..8 {
        harness.update();
        if frame_range(&history(harness)).1 == 1 {
            return harness.ao_pass_output().unwrap().2;
        }
    }
    panic!("the history never started over");
}

/// On a still camera the history after k <= 16 frames of a pass whose frames weigh alike (the
/// horizon estimator) is the plain mean of the k frames the AO pass wrote since it started over,
/// texel by texel: weights 1 / k. The budget: each frame's
/// blend is rounded to the history's 12 bits (1/8190 at most), and the rounding of frame j still
/// weighs j / k in frame k's mean, under 0.0011 after 16 frames; the inputs are read back exactly
/// as the pass read them. The neighbourhood clamp may pull a texel off the mean where its 3x3
/// neighbours disagree by more than the margin (measured: 0.1 % of the texels, at silhouettes),
/// so at most 4 % may miss the budget and the mean |difference| stays under 0.001. Then the count stays at 16 and the blend turns exponential. At full and half
/// resolution and under 4x MSAA. Blending with 1 / 16 from the first frame (mean difference
/// 0.01 and more), a count that does not grow or a history read from the texture being written
/// fails it.
#[test]
fn still_history_is_the_mean_of_the_frames_it_saw() {
    let mut failures = Vec::new();
    for (resolution, msaa) in [
        (AoResolution::Full, Msaa::Off),
        (AoResolution::Half, Msaa::Off),
        (AoResolution::Full, Msaa::Sample4),
    ] {
        let case = format!("{resolution:?} {msaa:?}");
        let mut harness = crease_harness();
        harness
            .camera_mut()
            .insert((cheap_horizon_hbao().with_resolution(resolution), msaa));
        let first = until_reset(&mut harness);
        let mut sum: Vec<f64> = first.iter().map(|&v| f64::from(v)).collect();
        for k in 2..=FRAMES + 2 {
            harness.update();
            let texels = history(&mut harness);
            let expected_frames = k.min(FRAMES);
            if frame_range(&texels) != (expected_frames, expected_frames) {
                failures.push(format!(
                    "{case} frame {k}: counts {:?}",
                    frame_range(&texels)
                ));
                break;
            }
            let raw = harness.ao_pass_output().unwrap().2;
            if k > FRAMES {
                continue;
            }
            for (total, v) in sum.iter_mut().zip(&raw) {
                *total += f64::from(*v);
            }
            let differences: Vec<f64> = texels
                .iter()
                .zip(&sum)
                .filter(|(t, _)| t.frames > 0)
                .map(|(t, total)| (f64::from(t.ao) - total / f64::from(k)).abs())
                .collect();
            let mean = differences.iter().sum::<f64>() / differences.len() as f64;
            let outside = differences.iter().filter(|&&d| d > 0.0011).count() as f64
                / differences.len() as f64;
            if k == FRAMES || mean > 0.001 || outside > 0.04 {
                println!(
                    "{case}: after {k} frames the history is off the mean by {mean:.5}, \
                     {:.1} % of the texels by more than 0.0011",
                    outside * 100.0
                );
            }
            if mean > 0.001 || outside > 0.04 {
                failures.push(format!(
                    "{case} frame {k}: off the mean by {mean}, {outside}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Sixteen frames of the one-slice, 4-step pass are the samples of one pass with sixteen times
/// as many: the history after a whole cycle equals the CPU twin's history, its sixteen strata
/// of `history_stratum` (whose own test checks they fill the rotations and distances evenly) in
/// the order the GPU ran them, each frame weighted by its slice's measure as the temporal pass
/// does (`kernel::frame_weight`, `history_blend`), within the single-frame twin test's
/// tolerances (mean |e| 0.01, band means 0.02; measured 0.0036 and 0.0003). The plain mean of
/// the strata (a history that does not weigh its one-slice frames, as the first version did)
/// is 0.019 and 0.052 off. On the crease floor the history is far nearer the twin than a
/// single frame (RMS 0.019 against 0.117, asserted below three quarters), and against the
/// analytic visibility its RMS falls from 0.123 (one frame) to 0.031 (asserted below 0.045 and
/// half the frame's; unweighted it was 0.052). A rotation that stays in the pixel's sixteenth
/// of the circle (0.125 against the wall, the first version of this sequence), a stratum
/// sequence unlike the twin's, a history that does not average or "AO = 1" fails.
#[test]
fn sixteen_strata_match_the_twin_and_average() {
    let mut harness = crease_harness();
    harness.camera_mut().insert(cheap_hbao());
    let single = until_reset(&mut harness);
    for _ in 1..FRAMES {
        harness.update();
    }
    let texels = history(&mut harness);
    assert_eq!(frame_range(&texels), (FRAMES, FRAMES));
    let history_ao: Vec<f32> = texels.iter().map(|t| t.ao).collect();
    let camera = scenes::crease_camera();
    let boxes = crease_solids();
    let settings = match cheap_hbao().algorithm {
        bevy_ao::AoAlgorithm::Hbao(s) => s,
        _ => unreachable!(),
    };
    let frame = Frame {
        width: CREASE_SIZE.0,
        height: CREASE_SIZE.1,
        lit: Vec::new(),
        ao: history_ao.clone(),
        depth: Vec::new(),
    };
    // The view's frame count of the history's first frame: Bevy counts frames up in the main
    // world's `Last`, before extraction, so the last frame rendered has the counter's value.
    let start = harness.app.world().resource::<FrameCount>().0 + 1 - FRAMES;
    let slices = settings.directions.div_ceil(2);
    // The twin's history: its strata in the order the GPU ran them, blended as the pass does.
    let twin_history = |x: u32, y: u32, weighted: bool| {
        let mut history = 0.0;
        for k in 1..=FRAMES {
            let frame_count = start + k - 1;
            let sampling = Sampling::HistoryFrame {
                frame_count,
                frames: FRAMES,
            };
            let ao = predicted_hbao(&camera, &boxes, &settings, Vec3::Y, (x, y), sampling, None)
                .unwrap();
            let weight = match weighted {
                true => history_frame_weight(
                    &camera,
                    &boxes,
                    Vec3::Y,
                    (x, y),
                    (frame_count, FRAMES),
                    slices,
                )
                .unwrap(),
                false => 1.0,
            };
            history += history_blend(weight, k) * (ao - history);
        }
        history
    };
    let (plain_abs, plain_band) = twin_errors(&frame, |x, y| twin_history(x, y, false));
    println!(
        "the strata's plain mean against the history: mean |e| {plain_abs:.4}, worst band {plain_band:.4}"
    );
    let twin_mean = |x: u32, y: u32| twin_history(x, y, true);
    let (mean_abs, worst_band) = twin_errors(&frame, twin_mean);
    println!("16 strata against the twin: mean |e| {mean_abs:.4}, worst band {worst_band:.4}");
    assert!(
        mean_abs <= 0.01 && worst_band <= 0.02,
        "history against the twin's 16 strata: mean |e| {mean_abs}, worst band {worst_band}"
    );
    // RMS against the twin's mean on the crease floor, and against the analytic wall.
    let distances = wall_distances();
    let floor: Vec<(usize, f32)> = distances
        .iter()
        .enumerate()
        .filter_map(|(i, d)| d.filter(|&c| c <= 1.25).map(|c| (i, c)))
        .collect();
    let width = CREASE_SIZE.0 as usize;
    let expected: Vec<f32> = floor
        .iter()
        .map(|&(i, _)| twin_mean((i % width) as u32, (i / width) as u32))
        .collect();
    let rms = |ao: &[f32], target: &dyn Fn(usize, usize) -> f32| {
        let sum: f32 = floor
            .iter()
            .enumerate()
            .map(|(j, &(i, _))| (ao[i] - target(j, i)).powi(2))
            .sum();
        (sum / floor.len() as f32).sqrt()
    };
    let to_twin = |j: usize, _: usize| expected[j];
    let to_wall = |j: usize, _: usize| wall_visibility(floor[j].1);
    let (one, sixteen) = (rms(&single, &to_twin), rms(&history_ao, &to_twin));
    println!(
        "RMS against the twin's 16-strata mean: 1 frame {one:.4}, 16 frames {sixteen:.4}; \
         against the wall: 1 frame {:.4}, 16 frames {:.4}",
        rms(&single, &to_wall),
        rms(&history_ao, &to_wall),
    );
    assert!(
        sixteen < 0.75 * one,
        "16 frames {sixteen} against 1 frame {one}"
    );
    let (wall_one, wall_sixteen) = (rms(&single, &to_wall), rms(&history_ao, &to_wall));
    assert!(
        wall_sixteen < 0.045 && wall_sixteen < 0.5 * wall_one,
        "against the wall: 16 frames {wall_sixteen}, 1 frame {wall_one}"
    );
}

/// An open floor under a 0.5 m cube, seen from above with the unblurred low preset at `radius`
/// and a history: after a full history (asserted) the cube moves to `to` and one frame renders.
/// Returns the harness, the history before and after that frame, and what its AO pass wrote.
fn moved_cube(radius: f32, to: Vec3) -> (Harness, Vec<HistoryTexel>, Vec<HistoryTexel>, Vec<f32>) {
    let mut cube = Entity::PLACEHOLDER;
    let mut harness = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, |world, camera| {
        scenes::open_floor_scene(world, camera);
        cube = bevy_ao_lab::scenes::spawn_box(world, Vec3::new(-0.45, 0.25, 0.0), Vec3::splat(0.5));
        world.entity_mut(camera).insert(
            AmbientOcclusion::hbao(HbaoSettings {
                radius,
                ..HbaoSettings::default()
            })
            .with_resolution(AoResolution::Full)
            .with_preset(AoPreset::Low)
            .with_blur(AoBlur::None)
            .with_temporal(AoTemporal::accumulate()),
        );
    });
    for _ in 0..FRAMES + 2 {
        harness.update();
    }
    let before = history(&mut harness);
    assert_eq!(frame_range(&before), (FRAMES, FRAMES));
    harness
        .app
        .world_mut()
        .entity_mut(cube)
        .insert(Transform::from_translation(to));
    harness.update();
    let after = history(&mut harness);
    let raw = harness.ao_pass_output().unwrap().2;
    (harness, before, after, raw)
}

/// A cube that moves away reveals floor: in the first frame it is visible the revealed floor
/// reads the current frame's AO (its history starts over: the floor is not on the plane of the
/// cube's top, which the history saw there), while the floor away from both places keeps its
/// history, and so does the cube's top, whose motion vectors lead to where it was and whose
/// depth changed by 2 % (a moving surface is matched by depth, within 5 %). Without the plane
/// test the revealed texels keep 16 frames of the cube's AO; reprojecting by the camera's motion
/// alone (no motion vectors), or holding the moving top to its old plane, starts it over.
#[test]
fn revealed_floor_starts_over_from_the_current_frame() {
    // Across and 5 cm up: its top leaves its old plane (by 2 % of the depth), as a moving
    // object's surfaces do.
    let (_, before, after, raw) =
        moved_cube(HbaoSettings::default().radius, Vec3::new(0.45, 0.30, 0.0));
    // The camera is 3 m above the floor; the cube's top 2.5 m from it.
    let (mut revealed, mut kept, mut open, mut cube_top, mut cube_kept) = (0, 0, 0, 0, 0);
    let mut failures = Vec::new();
    for (i, (was, now)) in before.iter().zip(&after).enumerate() {
        let was_cube = was.depth < 2.75;
        let is_floor = now.depth > 2.9;
        if was_cube && is_floor {
            revealed += 1;
            if now.frames != 1 || (now.ao - raw[i]).abs() > 1.0 / 4095.0 + 1e-3 {
                failures.push(format!("texel {i}: {now:?}, this frame {}", raw[i]));
            }
        } else if !was_cube && is_floor {
            open += 1;
            kept += usize::from(now.frames == FRAMES);
        } else if !was_cube && now.frames > 0 && (now.depth - 2.45).abs() < 0.01 {
            cube_top += 1;
            cube_kept += usize::from(now.frames == FRAMES);
        }
    }
    println!("{cube_kept} of {cube_top} texels of the moved cube's top kept their history");
    assert!(
        cube_top > 500,
        "the cube's top covers only {cube_top} texels"
    );
    assert!(
        cube_kept * 10 >= cube_top * 8,
        "{cube_kept} of {cube_top} cube texels"
    );
    println!("{revealed} texels revealed; {kept} of {open} floor texels kept their history");
    assert!(revealed > 500, "the cube revealed only {revealed} texels");
    assert!(
        failures.len() <= revealed / 100,
        "{} of {revealed}: {:?}",
        failures.len(),
        &failures[..failures.len().min(8)]
    );
    assert!(
        kept * 10 >= open * 8,
        "{kept} of {open} floor texels kept their history"
    );
}

/// The ghosting that remains: a cube that moves leaves its contact shadow on floor that stays
/// in view and on its plane, so the plane test keeps that floor's history; only the clamp to
/// this frame's 3x3 neighbourhood (widened by `AoTemporal::CLAMP_MARGIN`) limits the ghost.
/// Where the old shadow is now open floor all round (this frame's 3x3 reads 1), the history is
/// at most the margin darker in the first frame after the move (the clamp's bound, plus the
/// history's 12-bit rounding), and fades with the blend, about (1 - 1/16)^k (measured at a 1 m
/// radius, a lost shadow 0.126 deep on average: 0.045 after 1 frame, 0.037 after 4, 0.029 after
/// 8, 0.017 after 16). Where the cube's new shadow falls on floor that was open, the history is
/// at most the margin brighter than this frame's 3x3 maximum. Without the clamp the lost shadow
/// lags by up to 0.42 and the new one is up to 0.32 too bright in that frame.
#[test]
fn moving_occluders_ghost_at_most_the_clamp_margin() {
    // A radius of 1 m: from above, the floor sees the cube's top edge.
    let (mut harness, before, after, raw) = moved_cube(1.0, Vec3::new(0.45, 0.25, 0.0));
    let width = FLOOR_SIZE.0 as usize;
    let height = FLOOR_SIZE.1 as usize;
    // This frame's AO over the 3x3 texels around texel i, as (smallest, largest).
    let range = |i: usize| {
        let (x, y) = ((i % width) as i64, (i / width) as i64);
        let mut range = (1.0f32, 0.0f32);
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (nx, ny) = (x + dx, y + dy);
                if nx >= 0 && ny >= 0 && (nx as usize) < width && (ny as usize) < height {
                    let v = raw[ny as usize * width + nx as usize];
                    range = (range.0.min(v), range.1.max(v));
                }
            }
        }
        range
    };
    let floor = |t: &HistoryTexel| t.depth > 2.9;
    let margin = AoTemporal::CLAMP_MARGIN + 1.0 / 4095.0 + 1e-4;
    // The lost shadow: floor both times, shadowed before, open all round now.
    let lost: Vec<usize> = (0..after.len())
        .filter(|&i| floor(&before[i]) && floor(&after[i]) && after[i].frames > 1)
        .filter(|&i| before[i].ao < 0.97 && range(i).0 >= 0.9999)
        .collect();
    // The new shadow: floor both times, open before, clearly shadowed all round now.
    let gained: Vec<usize> = (0..after.len())
        .filter(|&i| floor(&before[i]) && floor(&after[i]) && after[i].frames > 1)
        .filter(|&i| before[i].ao >= 0.999 && range(i).1 < 0.97)
        .collect();
    println!(
        "{} texels lost the cube's shadow, {} gained its new one",
        lost.len(),
        gained.len()
    );
    assert!(
        lost.len() > 100 && gained.len() > 100,
        "too few texels to measure"
    );
    let old_depth = lost.iter().map(|&i| 1.0 - before[i].ao).sum::<f32>() / lost.len() as f32;
    let darkest_lag = lost
        .iter()
        .map(|&i| 1.0 - after[i].ao)
        .fold(0.0f32, f32::max);
    let brightest = gained
        .iter()
        .map(|&i| after[i].ao - range(i).1)
        .fold(f32::MIN, f32::max);
    println!(
        "first frame: the lost shadow (mean depth {old_depth:.3} before) lags by at most \
         {darkest_lag:.4}; the new shadow is at most {brightest:.4} above its 3x3 maximum"
    );
    assert!(
        old_depth > 0.05,
        "the cube cast too little shadow: {old_depth}"
    );
    assert!(
        darkest_lag <= margin,
        "the lost shadow lags by {darkest_lag}"
    );
    assert!(
        brightest <= margin,
        "the new shadow is {brightest} too bright"
    );
    let mut lags = vec![(1, lost.iter().map(|&i| 1.0 - after[i].ao).sum::<f32>())];
    for k in 2..=FRAMES {
        harness.update();
        if [4, 8, 16].contains(&k) {
            let now = history(&mut harness);
            lags.push((k, lost.iter().map(|&i| 1.0 - now[i].ao).sum::<f32>()));
        }
    }
    let lags: Vec<String> = lags
        .iter()
        .map(|(k, sum)| format!("{k}: {:.4}", sum / lost.len() as f32))
        .collect();
    println!(
        "mean lag of the lost shadow after frames {}",
        lags.join(", ")
    );
}

/// A lost shadow fades all the way: 80 frames after the cube moved, where every one of the last
/// 16 frames' AO passes wrote 1 (open in every stratum of the cycle), the history reads 1 within
/// one step of its 12 bits. Rounding to nearest alone stalls where the blend's move rounds to
/// nothing, up to `max_frames / 2` steps short of a steady input, so the ghost stayed for good
/// (measured before the fix: 2963 texels stuck at 0.9983, 7 steps short).
#[test]
fn lost_shadows_fade_all_the_way() {
    let (mut harness, before, after, _) = moved_cube(1.0, Vec3::new(0.45, 0.25, 0.0));
    for _ in 0..4 * FRAMES {
        harness.update();
    }
    let mut open_throughout = vec![true; before.len()];
    for _ in 0..FRAMES {
        harness.update();
        let raw = harness.ao_pass_output().unwrap().2;
        for (open, ao) in open_throughout.iter_mut().zip(raw) {
            *open &= ao == 1.0;
        }
    }
    let now = history(&mut harness);
    let lost: Vec<usize> = (0..now.len())
        .filter(|&i| before[i].depth > 2.9 && after[i].depth > 2.9 && now[i].depth > 2.9)
        .filter(|&i| before[i].ao < 0.97 && open_throughout[i])
        .collect();
    assert!(lost.len() > 100, "{} texels lost the shadow", lost.len());
    let worst = lost.iter().map(|&i| 1.0 - now[i].ao).fold(0.0f32, f32::max);
    println!(
        "{} texels lost the shadow; the history lags by at most {worst}",
        lost.len()
    );
    assert!(
        worst <= 1.0 / 4095.0 + 1e-6,
        "the history stalls {worst} short"
    );
}

/// A small pan keeps the history of every texel still in view and starts over where new
/// surface enters at the screen edge; a jump past the cut distance, a changed viewport and a
/// changed setting start over everywhere.
#[test]
fn cuts_resizes_and_setting_changes_start_the_history_over() {
    let mut harness = crease_harness();
    harness.camera_mut().insert(cheap_hbao());
    for _ in 0..FRAMES + 2 {
        harness.update();
    }
    assert_eq!(frame_range(&history(&mut harness)), (FRAMES, FRAMES));
    let width = CREASE_SIZE.0 as usize;
    let pose = scenes::crease_camera().transform;
    // 3 cm to the right: the view slides left by a few pixels, the right edge is new.
    harness
        .camera_mut()
        .insert(pose.with_translation(pose.translation + pose.right() * 0.03));
    harness.update();
    let panned = history(&mut harness);
    let surface: Vec<&HistoryTexel> = panned.iter().filter(|t| t.frames > 0).collect();
    let kept = surface.iter().filter(|t| t.frames == FRAMES).count();
    let right_edge: Vec<u32> = panned
        .chunks(width)
        .map(|row| row[width - 1])
        .filter(|t| t.frames > 0)
        .map(|t| t.frames)
        .collect();
    println!("pan: {kept} of {} texels kept their history", surface.len());
    assert!(
        kept * 100 >= surface.len() * 95,
        "{kept} of {}",
        surface.len()
    );
    assert!(
        !right_edge.is_empty() && right_edge.iter().all(|&f| f == 1),
        "right edge after the pan: {right_edge:?}"
    );
    let jump = |h: &mut Harness| {
        let pose = scenes::crease_camera().transform;
        h.camera_mut()
            .insert(pose.with_translation(pose.translation + Vec3::Z * 3.0));
    };
    let preset = |h: &mut Harness| {
        h.camera_mut()
            .insert(cheap_hbao().with_preset(AoPreset::Medium));
    };
    // Texels outside a viewport keep what they held before it shrank: never read again.
    let (origin, size) = (UVec2::new(8, 8), UVec2::new(200, 160));
    let viewport = |h: &mut Harness| {
        h.camera_mut().get_mut::<Camera>().unwrap().viewport = Some(bevy::camera::Viewport {
            physical_position: UVec2::new(8, 8),
            physical_size: UVec2::new(200, 160),
            ..default()
        });
    };
    let cuts: [(&str, &dyn Fn(&mut Harness), bool); 3] = [
        ("a 3 m jump", &jump, false),
        ("a preset", &preset, false),
        ("a smaller viewport", &viewport, true),
    ];
    for (cut, apply, in_viewport) in cuts {
        for _ in 0..4 {
            harness.update();
        }
        apply(&mut harness);
        harness.update();
        let texels: Vec<HistoryTexel> = history(&mut harness)
            .into_iter()
            .enumerate()
            .filter(|(i, _)| {
                let texel = UVec2::new(*i as u32 % CREASE_SIZE.0, *i as u32 / CREASE_SIZE.0);
                !in_viewport || (texel.cmpge(origin).all() && texel.cmplt(origin + size).all())
            })
            .map(|(_, t)| t)
            .collect();
        assert_eq!(frame_range(&texels), (1, 1), "after {cut}");
    }
}

/// The plugin gives a camera Bevy's motion-vector prepass while its history is on and takes it
/// away after; one the game added itself stays.
#[test]
fn motion_vector_prepass_exists_only_while_a_history_needs_it() {
    let mut harness = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, scenes::open_floor_scene);
    let has_motion_vectors =
        |harness: &mut Harness| harness.camera_mut().contains::<MotionVectorPrepass>();
    let plain = AmbientOcclusion::hbao(HbaoSettings::default());
    harness.camera_mut().insert(plain);
    harness.update();
    assert!(!has_motion_vectors(&mut harness), "without a history");
    harness
        .camera_mut()
        .insert(plain.with_temporal(AoTemporal::accumulate()));
    harness.update();
    assert!(has_motion_vectors(&mut harness), "with a history");
    harness.camera_mut().insert(plain);
    harness.update();
    assert!(!has_motion_vectors(&mut harness), "history turned off");
    harness.camera_mut().insert((
        plain.with_temporal(AoTemporal::accumulate()),
        MotionVectorPrepass,
    ));
    harness.update();
    harness.camera_mut().insert(plain);
    harness.update();
    assert!(
        has_motion_vectors(&mut harness),
        "the game's own prepass was removed"
    );
}

/// The report's temporal rows, measured small: four still rows at exactly 1, 4, 8 and 16 frames
/// (the error falls from the first to the last: the history averages the cheap pass's noise),
/// and a path row whose per-frame mean skill lies between its minimum and 1, with disoccluded
/// pixels found (the orbit reveals floor behind the wall's edge) and scored for both the
/// history and the same pass without one; a rerun from another frame count scores the same.
#[test]
fn the_reports_temporal_rows_score_exact_frames_and_the_path() {
    use bevy_ao_lab::ground_truth::ReferenceScene;
    use bevy_ao_lab::harness::temporal::{PATH_FRAMES, STILL_FRAMES, score};
    use bevy_ao_lab::report::CameraMotion;
    use bevy_ao_lab::scenes::BenchScene;

    let mut harness = Harness::new(16, 16, |world, _| BenchScene::Showcase.spawn(world));
    harness.camera_mut().get_mut::<Camera>().unwrap().is_active = false;
    harness.update();
    let scene = ReferenceScene::from_world(harness.app.world_mut()).unwrap();
    let settings = cheap_hbao().with_resolution(AoResolution::Half);
    let mut references = None;
    let score_row = |harness: &mut Harness, references: &mut _| {
        score(
            harness,
            settings,
            BenchScene::Showcase.camera_pose(),
            UVec2::new(96, 54),
            (&scene, RADIUS, 64),
            references,
        )
        .unwrap()
    };
    let scores = score_row(&mut harness, &mut references);
    let frames: Vec<u32> = scores.still.iter().map(|(f, _)| *f).collect();
    assert_eq!(frames, STILL_FRAMES);
    let rmse: Vec<f64> = scores.still.iter().map(|(_, s)| s.rmse_surface).collect();
    println!("still RMSE after {frames:?} frames: {rmse:.4?}");
    assert!(rmse[3] < rmse[0], "{rmse:?}");
    for (surface, history) in [&scores.path, &scores.single_frame_path] {
        println!("path: skill {:.3}, {history:?}", surface.skill);
        assert_eq!(history.camera, CameraMotion::Path);
        assert_eq!(history.frames, PATH_FRAMES);
        let min = history.skill_min.unwrap();
        assert!(
            min <= surface.skill && surface.skill < 1.0,
            "{min} {}",
            surface.skill
        );
        assert!(
            history.disoccluded_error.is_some_and(f64::is_finite),
            "{history:?}"
        );
    }
    // Every scored history starts at stratum 0: five frames on (a counter no multiple of the
    // history's 16 away), the same row scores the same, frame by frame.
    for _ in 0..5 {
        harness.update();
    }
    let again = score_row(&mut harness, &mut references);
    for ((frames, first), (_, second)) in scores.still.iter().zip(&again.still) {
        assert_eq!(
            first.rmse_surface, second.rmse_surface,
            "after {frames} frames the rerun scored otherwise"
        );
    }
}

/// A moving surface keeps its own history, not that of a surface a little deeper behind it: the
/// cube's top (2.5 m from the camera, open, exactly 1 in every frame) moves across the floor
/// (3 m, darker beside the cube) and 5 cm up. Its texels find their history by depth (within
/// 5 %), so along the top's edges, where last frame's footprint straddles the floor, the floor's
/// taps (20 % deeper) are left out and every texel of the top still reads 1 (within the
/// history's 12-bit step). With the tolerance at 50 %, 13 edge texels took the floor's history,
/// up to 0.034 dark.
#[test]
fn a_moving_surface_never_takes_a_deeper_surfaces_history() {
    let (_, before, after, raw) =
        moved_cube(HbaoSettings::default().radius, Vec3::new(0.45, 0.30, 0.0));
    let on_top = |t: &&HistoryTexel, depth: f32| t.frames > 0 && (t.depth - depth).abs() < 0.01;
    let top_before: Vec<&HistoryTexel> = before.iter().filter(|t| on_top(t, 2.5)).collect();
    assert!(
        top_before.len() > 500 && top_before.iter().all(|t| t.ao == 1.0),
        "the cube's top is not open before the move"
    );
    let step = 1.0 / 4095.0 + 1e-4;
    let mut top = 0;
    let mut darkened = Vec::new();
    for (i, now) in after.iter().enumerate() {
        if now.frames > 1 && on_top(&now, 2.45) {
            top += 1;
            if now.ao < 1.0 - step {
                darkened.push(format!("texel {i}: {now:?}, this frame {}", raw[i]));
            }
        }
    }
    assert!(
        top > 500,
        "the moved top kept its history on only {top} texels"
    );
    assert!(
        darkened.is_empty(),
        "{} of {top} texels of the moved top took a darker history: {:?}",
        darkened.len(),
        &darkened[..darkened.len().min(8)]
    );
}
