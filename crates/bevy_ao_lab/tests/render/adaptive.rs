//! HBAO's adaptive slices ([`HbaoSampling::Adaptive`]): each 32x32 tile marches the count that
//! last frame's occlusion around it asks for, and that count's AO is exactly a uniform pass's.

use bevy::prelude::*;
use bevy_ao::inspect::{
    IMPORTANCE_FRAMES, IMPORTANCE_OCCLUSION_SCALE, IMPORTANCE_SCALE, IMPORTANCE_TILE_WORDS,
};
use bevy_ao::{AmbientOcclusion, AoBlur, AoPreset, HbaoSampling, HbaoSettings};

use crate::harness::Harness;
use crate::scenes::{self, FLOOR_SIZE};

/// Texels per side of a tile (`INTERLEAVED_TILE` in the plugin's plan).
const TILE: u32 = 32;

/// The uniform pass's slices (6 directions, at the low preset's steps).
const UNIFORM_SLICES: u32 = 3;

/// The first word of tile `t` in a part of the buffer: after the frame's two.
fn tile_word(t: u32) -> usize {
    (2 + IMPORTANCE_TILE_WORDS * t) as usize
}

/// The tile-importance spec, written from its documentation (`HbaoSampling::Adaptive`), not
/// from the shader: a tile's importance is the largest square root of the mean occlusion of it
/// and its 8 neighbours, and it marches `1 + (uniform - 1) x importance / the frame's mean
/// importance` slices, rounded, 1 to twice uniform (uniform where nothing is known).
fn expected_slices(part: &[u32], tiles: UVec2) -> Vec<u32> {
    let tile = |x: i32, y: i32| -> Option<f32> {
        if x < 0 || y < 0 || x >= tiles.x as i32 || y >= tiles.y as i32 {
            return None;
        }
        let index = tile_word(y as u32 * tiles.x + x as u32);
        let texels = part[index + 1];
        (texels > 0)
            .then(|| (part[index] as f32 / (IMPORTANCE_OCCLUSION_SCALE * texels as f32)).sqrt())
    };
    let frame_mean = part[0] as f32 / (IMPORTANCE_SCALE * part[1].max(1) as f32);
    (0..tiles.y as i32)
        .flat_map(|y| (0..tiles.x as i32).map(move |x| (x, y)))
        .map(|(x, y)| {
            let importance = (-1..=1)
                .flat_map(|dy| (-1..=1).map(move |dx| (dx, dy)))
                .filter_map(|(dx, dy)| tile(x + dx, y + dy))
                .reduce(f32::max);
            match importance {
                Some(importance) if frame_mean > 0.0 => {
                    let wanted = 1.0 + (UNIFORM_SLICES - 1) as f32 * importance / frame_mean;
                    // WGSL's round() takes ties to even.
                    wanted
                        .round_ties_even()
                        .clamp(1.0, (2 * UNIFORM_SLICES) as f32) as u32
                }
                _ => UNIFORM_SLICES,
            }
        })
        .collect()
}

/// A 0.5 m cube on an open floor seen from 3 m above (4x4 tiles at full resolution), HBAO's
/// cosine estimator at the low preset's counts, unblurred, adaptive; then uniform passes of 1 to
/// 4 slices on the same frame. Pinned: (1) what the pass adds up per tile is its AO: each tile's
/// texel count and occlusion sum in this frame's part of the buffer; (2) every tile's AO is,
/// texel for texel, the uniform pass's at the count the spec gives from last frame's part; (3)
/// the tiles beside the cube march more than the uniform count and change the AO by it, the
/// open ones fewer; (4) the frame spends at most the uniform count on average. Bugs caught: the
/// importance read from the wrong part or tile, a dropped `1 +` or mean (a count far from the
/// spec), occlusion added per invocation instead of per texel, a missed clear (sums doubling).
#[test]
fn each_tile_marches_the_slices_its_occlusion_asks_for() {
    let base = HbaoSettings {
        radius: 0.5,
        ..HbaoSettings::default()
    };
    let (_, low_steps) = HbaoSettings::counts_for(base.estimator, AoPreset::Low);
    let settings = |sampling, directions| {
        AmbientOcclusion::hbao(HbaoSettings {
            directions,
            steps: low_steps,
            sampling,
            ..base
        })
        .with_blur(AoBlur::None)
    };
    let mut harness = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, |world, camera| {
        scenes::open_floor_scene(world, camera);
        bevy_ao_lab::scenes::spawn_box(world, Vec3::new(-0.6, 0.25, 0.3), Vec3::splat(0.5));
        world
            .entity_mut(camera)
            .insert(settings(HbaoSampling::Adaptive, 2 * UNIFORM_SLICES));
    });
    harness.render(8);
    let (width, height, adaptive) = harness.ao_pass_output().expect("the AO pass's output");
    let camera = harness.camera;
    let words = bevy_ao::inspect::read_tile_importance(harness.render_world_mut(), camera)
        .expect("an adaptive camera keeps the tiles' importance");
    let tiles = UVec2::new(width.div_ceil(TILE), height.div_ceil(TILE));
    let part_words = tile_word(tiles.x * tiles.y);
    assert_eq!(words.len(), IMPORTANCE_FRAMES as usize * part_words);
    let parts: Vec<&[u32]> = words.chunks(part_words).collect();
    // Frame f clears part (f + 1) % 3 for the next: the one all zero; it read (f + 2) % 3.
    let cleared: Vec<usize> = (0..3)
        .filter(|&p| parts[p].iter().all(|&w| w == 0))
        .collect();
    assert_eq!(cleared.len(), 1, "parts all zero: {cleared:?}");
    let read = parts[(cleared[0] + 1) % 3];
    let written = parts[(cleared[0] + 2) % 3];

    // (1) This frame's sums are its AO's.
    let tile_texels = |t: usize| {
        let (tx, ty) = (t as u32 % tiles.x, t as u32 / tiles.x);
        (ty * TILE..((ty + 1) * TILE).min(height))
            .flat_map(move |y| (tx * TILE..((tx + 1) * TILE).min(width)).map(move |x| (x, y)))
            .map(move |(x, y)| (y * width + x) as usize)
    };
    let tile_count = (tiles.x * tiles.y) as usize;
    // The shader sums the unrounded visibility; the AO texture (R16Float under the harness's
    // checks) holds it within one step, 2^-11 below 1 (a conversion may truncate): a texel's
    // fixed-point occlusion can differ by 1 only where the AO lies that close to a boundary.
    let stored_error = IMPORTANCE_OCCLUSION_SCALE * 2f32.powi(-11);
    for t in 0..tile_count {
        let scaled = |i: usize| (1.0 - adaptive[i]) * IMPORTANCE_OCCLUSION_SCALE;
        let occlusion: u32 = tile_texels(t).map(|i| scaled(i).round() as u32).sum();
        let near_a_half = tile_texels(t)
            .filter(|&i| (scaled(i).fract() - 0.5).abs() <= stored_error)
            .count() as u32;
        let tile = &written[tile_word(t as u32)..];
        assert_eq!(tile[1], 1024, "tile {t}: texels");
        assert!(
            tile[0].abs_diff(occlusion) <= near_a_half,
            "tile {t}: occlusion sum {} against the AO's {occlusion} ({near_a_half} texels \
             could round either way)",
            tile[0]
        );
    }
    assert_eq!(
        written[1] as usize, tile_count,
        "tiles in the frame's importance"
    );

    // (2) Each tile marched the spec's count, and its AO is the uniform pass's at that count.
    let slices = expected_slices(read, tiles);
    let marched: Vec<u32> = (0..tile_count as u32)
        .map(|t| written[tile_word(t) + 2])
        .collect();
    assert_eq!(
        marched, slices,
        "slices marched, against the spec's from last frame's part"
    );
    let uniform: Vec<Vec<f32>> = (1..=2 * UNIFORM_SLICES)
        .map(|k| {
            harness
                .app
                .world_mut()
                .entity_mut(camera)
                .insert(settings(HbaoSampling::Uniform, 2 * k));
            harness.render(3);
            harness
                .ao_pass_output()
                .expect("the uniform pass's output")
                .2
        })
        .collect();
    let differs = |a: &[f32], t: usize| {
        tile_texels(t).any(|i| (a[i] - uniform[UNIFORM_SLICES as usize - 1][i]).abs() > 1e-3)
    };
    for t in 0..tile_count {
        let k = slices[t] as usize;
        let worst = tile_texels(t)
            .map(|i| (adaptive[i] - uniform[k - 1][i]).abs())
            .fold(0.0f32, f32::max);
        assert!(
            worst <= 1e-5,
            "tile {t}: {worst} from the uniform pass of {k} slices ({slices:?})"
        );
    }
    // (3) More slices beside the cube, and they changed its AO; fewer on the open floor.
    assert!(
        (0..tile_count)
            .any(|t| slices[t] > UNIFORM_SLICES && differs(&uniform[slices[t] as usize - 1], t)),
        "no tile marched more slices where it mattered: {slices:?}"
    );
    assert!(
        slices.contains(&1),
        "no open tile marched fewer: {slices:?}"
    );
    // (4) The frame-wide limit: rounding and the cap can only leave it at or below uniform.
    let mean = slices.iter().sum::<u32>() as f32 / tile_count as f32;
    assert!(
        mean <= UNIFORM_SLICES as f32 + 0.5,
        "{mean} slices on average: {slices:?}"
    );
}

/// Adaptive slices on the crease scene at 1x1, 2x3 and 31x17 (one tile), 33x40 (four) and
/// 1023x767 (32x24 tiles), then with the viewport changing size every frame for 60 frames (the
/// buffer is sized for the target, the tiles follow the viewport): no render error, no NaN, AO
/// within [0, 1]. With one tile the frame's mean importance is that tile's, so it marches
/// exactly the uniform count: its AO equals the uniform pass's. Bugs caught: a tile index past
/// the buffer, a mean over no tiles (a division by zero), a count of 0 slices (black) where a
/// frame holds no occlusion.
#[test]
fn adaptive_slices_hold_on_tiny_odd_and_resizing_viewports() {
    let uniform = AmbientOcclusion::hbao(HbaoSettings::default())
        .with_preset(AoPreset::Low)
        .with_blur(AoBlur::None);
    let adaptive =
        AmbientOcclusion::hbao(HbaoSettings::default().with_sampling(HbaoSampling::Adaptive))
            .with_preset(AoPreset::Low)
            .with_blur(AoBlur::None);
    for (w, h) in [(1, 1), (2, 3), (31, 17), (33, 40), (1023, 767)] {
        let mut harness = Harness::new(w, h, |world, camera| {
            scenes::crease_scene(world, camera, 1500.0, 0.0);
        });
        harness.camera_mut().insert(adaptive);
        let adaptive_frame = harness.render(6);
        crate::hard_cases::assert_valid(&adaptive_frame.ao, &format!("{w}x{h} adaptive"));
        if w <= TILE && h <= TILE {
            harness.camera_mut().insert(uniform);
            let uniform_frame = harness.render(3);
            let worst = crate::harness::max_abs_difference(&adaptive_frame.ao, &uniform_frame.ao);
            assert!(
                worst <= 1e-5,
                "{w}x{h}: one tile, {worst} from the uniform pass"
            );
        }
    }
    let (w, h) = (96, 64);
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(adaptive);
    });
    for frame in 0..60u32 {
        let size = UVec2::new(8 + (frame * 13) % (w - 8), 4 + (frame * 7) % (h - 4));
        harness.camera_mut().get_mut::<Camera>().unwrap().viewport = Some(bevy::camera::Viewport {
            physical_position: UVec2::ZERO,
            physical_size: size,
            ..default()
        });
        harness.update();
    }
    let frame = harness.render(2);
    crate::hard_cases::assert_valid(&frame.ao, "resizing adaptive");
}
