//! GPU timings per camera and pass, the floor benchmark pass, and Bevy's SSAO as a peer.

use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;
use std::time::Duration;

use bevy::camera::Viewport;
use bevy::diagnostic::DiagnosticsStore;
use bevy_ao::AoPreset;
use bevy_ao::diagnostics::{AoConfiguration, TimingKey, TimingStats, gpu_time_path};
use bevy_ao::inspect::AoFloorPass;
use bevy_ao::{
    AmbientOcclusion, AoBlur, AoPass, AoResolution, AoTimings, HbaoSettings, SsaoSettings,
};

use crate::harness::Harness;
use crate::scenes::{self, CREASE_SIZE};

/// The key of one of the harness camera's passes at the crease scene's size.
fn key(harness: &Harness, configuration: &AoConfiguration, pass: AoPass) -> TimingKey {
    let size = UVec2::new(CREASE_SIZE.0, CREASE_SIZE.1);
    TimingKey::new(harness.camera, configuration.clone(), pass, size)
}

fn timings(harness: &Harness) -> &AoTimings {
    harness.app.world().resource::<AoTimings>()
}

/// Each pass the camera runs gets its own series, under the camera's algorithm, configuration
/// and viewport size, past the warm-up; a change of algorithm adds series and keeps the old.
#[test]
fn timings_are_filed_per_camera_algorithm_pass_and_resolution() {
    let ssao = AmbientOcclusion::ssao(SsaoSettings::default()).with_blur(AoBlur::Box4x4);
    let ssao_configuration = AoConfiguration::of(&ssao);
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(ssao);
    });
    let warmup = timings(&harness).warmup_samples as u32;
    harness.render(warmup + 6);
    // Timestamps arrive a few frames late, later still on a loaded machine: wait for them.
    let passes = [AoPass::Ssao, AoPass::BlurBox, AoPass::CopyToImage];
    for _ in 0..30 {
        let counted = |pass| {
            timings(&harness)
                .stats(&key(&harness, &ssao_configuration, pass))
                .is_some_and(|s| s.count >= 2)
        };
        if passes.into_iter().all(counted) {
            break;
        }
        harness.render(1);
    }
    // Each series is exactly the newest GPU times Bevy measured for its own span. Bugs caught:
    // a measurement filed twice (or never), a pass filed under another pass's span.
    let store = harness.app.world().resource::<DiagnosticsStore>();
    let mut series_of = Vec::new();
    for pass in passes {
        let key = key(&harness, &ssao_configuration, pass);
        let series: Vec<f64> = timings(&harness)
            .recent(&key, Duration::from_secs(3600))
            .into_iter()
            .map(|(_, ms)| ms)
            .collect();
        let measured: Vec<f64> = store
            .get(&gpu_time_path(pass, harness.camera))
            .map(|d| d.values().copied().collect())
            .unwrap_or_default();
        assert!(
            series.len() >= 2 && measured.ends_with(&series),
            "{pass:?}: series {series:?} is not the newest of Bevy's {measured:?}"
        );
        assert_eq!(
            timings(&harness).stats(&key),
            TimingStats::of(series.iter().copied())
        );
        series_of.push(series);
    }
    assert_ne!(
        series_of[0], series_of[2],
        "SSAO and the copy share one span"
    );
    let csv = timings(&harness).to_csv();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    // The summary serialized by serde: one flat object per series, passes by their names.
    let json = serde_json::to_value(timings(&harness).summary()).unwrap();
    let blur = &json[1];
    assert_eq!(
        (
            &blur["pass"],
            &blur["algorithm"],
            &blur["preset"],
            &blur["blur"]
        ),
        (
            &"blur_box".into(),
            &"ssao".into(),
            &"high".into(),
            &"box".into()
        ),
        "{json}"
    );
    assert_eq!(blur["count"], series_of[1].len(), "{json}");

    let hbao = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
        .with_resolution(AoResolution::Full)
        .with_blur(AoBlur::None);
    harness.camera_mut().insert(hbao);
    let hbao_key = key(&harness, &AoConfiguration::of(&hbao), AoPass::Hbao);
    for _ in 0..(warmup + 30) {
        if timings(&harness).stats(&hbao_key).is_some() {
            break;
        }
        harness.render(1);
    }
    assert!(timings(&harness).stats(&hbao_key).is_some());
    let ssao_key = key(&harness, &ssao_configuration, AoPass::Ssao);
    assert!(
        timings(&harness).stats(&ssao_key).is_some(),
        "the change threw away what was measured before it"
    );
}

/// A game that writes to its camera's `Camera` every frame (here: `is_active = true`) still gets
/// timings. Bug caught: re-warming a camera's series on any change to `Camera` instead of on a
/// change of its viewport size, so that its series never leave warm-up.
#[test]
fn a_camera_touched_every_frame_still_gets_timings() {
    let settings = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
        .with_resolution(AoResolution::Full);
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(settings);
    });
    let wanted = key(&harness, &AoConfiguration::of(&settings), AoPass::Hbao);
    let warmup = timings(&harness).warmup_samples as u32;
    for _ in 0..(warmup + 40) {
        harness.camera_mut().get_mut::<Camera>().unwrap().is_active = true;
        harness.render(1);
        if timings(&harness).stats(&wanted).is_some() {
            break;
        }
    }
    assert!(
        timings(&harness).stats(&wanted).is_some(),
        "{wanted:?} never left warm-up"
    );
}

/// Three configurations at two viewport sizes, each run in turn: `AoTimings` then holds six
/// series of the AO pass, one per (configuration, resolution). Bug caught: a switch of
/// settings or viewport forgetting the series just measured.
#[test]
fn timings_keep_every_configuration_and_resolution() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let warmup = timings(&harness).warmup_samples as u32;
    let configurations = [
        AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(AoResolution::Full),
        AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(AoResolution::Full)
            .with_preset(AoPreset::Low),
        AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(AoResolution::Full)
            .with_blur(AoBlur::None),
    ];
    let sizes = [
        UVec2::new(CREASE_SIZE.0, CREASE_SIZE.1),
        UVec2::new(160, 120),
    ];
    for size in sizes {
        harness.camera_mut().get_mut::<Camera>().unwrap().viewport = Some(Viewport {
            physical_size: size,
            ..default()
        });
        for settings in configurations {
            harness.camera_mut().insert(settings);
            let wanted = TimingKey::new(
                harness.camera,
                AoConfiguration::of(&settings),
                AoPass::Hbao,
                size,
            );
            for _ in 0..(warmup + 40) {
                harness.render(1);
                if timings(&harness).stats(&wanted).is_some() {
                    break;
                }
            }
            assert!(timings(&harness).stats(&wanted).is_some(), "{wanted:?}");
        }
    }
    let series: Vec<_> = timings(&harness)
        .iter()
        .filter(|(k, _)| k.pass == AoPass::Hbao)
        .map(|(k, _)| (k.configuration.to_string(), k.width))
        .collect();
    assert_eq!(series.len(), 6, "{series:?}");
}

/// The floor pass replaces the algorithm: AO is exactly 1 on every pixel (its image is "no
/// AO"), and only the floor pass is timed.
#[test]
fn floor_pass_writes_unoccluded_and_is_timed_alone() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world
            .entity_mut(camera)
            .insert((AmbientOcclusion::ssao(SsaoSettings::default()), AoFloorPass));
    });
    let warmup = timings(&harness).warmup_samples as u32;
    let frame = harness.render(warmup + 6);
    assert!(frame.ao.iter().all(|&ao| ao == 1.0));
    let passes: Vec<_> = timings(&harness)
        .keys_of(harness.camera)
        .map(|k| (k.configuration.to_string(), k.pass))
        .collect();
    assert_eq!(
        passes,
        [
            ("floor/-/none".to_string(), AoPass::Floor),
            ("floor/-/none".to_string(), AoPass::CopyToImage)
        ]
    );
}

/// A camera with Bevy's own SSAO instead of ours: its AO reaches the `AoOutputImage` (dark in
/// the crease, bright on the open floor) and its one span is filed under its quality level.
#[test]
fn bevy_ssao_is_read_back_and_timed_as_the_peer() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world
            .entity_mut(camera)
            .insert(ScreenSpaceAmbientOcclusion {
                quality_level: ScreenSpaceAmbientOcclusionQualityLevel::Medium,
                ..default()
            });
    });
    let warmup = timings(&harness).warmup_samples as u32;
    let frame = harness.render(warmup + 6);
    let regions = scenes::crease_regions();
    let (crease, open) = (
        frame.ao_mean(regions.crease),
        frame.ao_mean(regions.open_floor),
    );
    // Bevy's visibility-bitmask AO darkens open floor too (0.75 measured), the crease more (0.64).
    assert!(
        crease < open - 0.05 && open > 0.6,
        "crease {crease}, open {open}"
    );
    // Timestamps arrive a few frames late, later still on a loaded machine: wait for them.
    let medium = AoConfiguration {
        preset: "medium".into(),
        ..AoConfiguration::bevy_ssao(&default())
    };
    let bevy_key = key(&harness, &medium, AoPass::BevySsao);
    for _ in 0..30 {
        if timings(&harness).stats(&bevy_key).is_some() {
            break;
        }
        harness.render(1);
    }
    let stats = timings(&harness).stats(&bevy_key);
    assert!(stats.is_some_and(|s| s.median_ms > 0.0), "{stats:?}");
}

/// A sweep steps through every configuration and resolution on a camera of its own: every row
/// has every pass timed, rows at the error resolution carry an AO image that is "no AO" (1)
/// exactly for the floor pass, and the camera is gone afterwards.
#[test]
fn sweep_measures_every_configuration() {
    use bevy::pbr::ScreenSpaceAmbientOcclusionQualityLevel as Quality;
    use bevy_ao::AoPreset;
    use bevy_ao_lab::report::{Sweep, SweepConfig, SweepPlan};
    use bevy_ao_lab::scenes::BenchScene;

    let mut harness = Harness::new(16, 16, |world, _| BenchScene::Crease.spawn(world));
    harness.camera_mut().get_mut::<Camera>().unwrap().is_active = false;
    let plan = SweepPlan {
        scene: "crease".into(),
        camera_pose: BenchScene::Crease.camera_pose(),
        configs: SweepConfig::all(&[AoPreset::Low], &[Quality::Low]),
        resolutions: vec![UVec2::new(96, 64)],
        error_resolution: UVec2::new(64, 48),
        samples: 2,
        all_presets_up_to_pixels: u64::MAX,
        // The timed resolution in two interleaved rounds, merged into one row per step.
        round_resolution: UVec2::new(96, 64),
        rounds: 2,
    };
    let steps = plan.steps().len();
    let plan_samples = plan.samples;
    // SSAO, SSAO+, HBAO's three estimators, the cosine one with the depth pyramid, with a
    // constant and a back-face thickness, at half resolution, at half resolution with the
    // constant, with back faces and with one slice, and the last two with a history, each with
    // and without blur;
    // one slice of 8 and one of 12 steps, unblurred, with one layer and back faces, each with
    // and without a history; one slice of 8 blurred, with and without a history; SSAO and SSAO+
    // with the pyramid; the default; Bevy; the floor, and the floor with motion vectors: once at
    // the error resolution, twice at the timed one.
    let configs = 14 * 2 + 2 * 4 + 2 + 2 + 1 + 1 + 2;
    assert_eq!(steps, 3 * configs);
    harness.app.world_mut().resource_mut::<Sweep>().start(plan);
    let mut frames = 0;
    let results = loop {
        harness.update();
        frames += 1;
        assert!(
            frames < 60 * steps,
            "sweep stalled at {:?}",
            harness.app.world().resource::<Sweep>().progress()
        );
        if let Some(results) = harness
            .app
            .world_mut()
            .resource_mut::<Sweep>()
            .take_results()
        {
            break results;
        }
    };
    assert_eq!(results.rows.len(), 2 * configs);
    for row in &results.rows {
        let label = format!("{} {}x{}", row.config.label(), row.width, row.height);
        // The floor, the ruler of the report's "times the floor" goals, takes 8 times the
        // samples; the two rounds' samples add up.
        let samples = plan_samples
            * if row.config == SweepConfig::Floor {
                8
            } else {
                1
            }
            * if row.width == 96 { 2 } else { 1 };
        assert!(
            row.passes
                .iter()
                .all(|(_, s)| s.is_some_and(|s| s.count >= samples)),
            "{label}: {:?}",
            row.passes
        );
        assert_eq!(row.ao.is_some(), row.width == 64, "{label}");
        // This crate's textures: the AO texture, the blur's second one, and at half resolution
        // both at a quarter of the pixels (both sizes are even) plus the full-resolution output;
        // with the depth pyramid its R32Float atlas: level 0 half the target (at least 8 a side)
        // beside a column half as wide; with back faces their Rg16Float texture (the AO's grid).
        let (base_w, base_h) = (row.width.div_ceil(2).max(8), row.height.div_ceil(2).max(8));
        let atlas_texels = (base_w + base_w / 2) * base_h;
        let pyramid = 4.0 * f64::from(atlas_texels) / f64::from(row.width * row.height);
        if let Some(settings) = row.config.ours() {
            let texel = f64::from(row.ao_format.unwrap().block_copy_size(None).unwrap());
            // A history needs the blur's second texture even without a blur, and two R32Uint
            // histories on the AO's grid.
            // (The sweep's camera has no TAA: `WithTaa` keeps none there.)
            let history = settings.reads_motion_vectors();
            let working = if settings.blur == AoBlur::None && !history {
                1.0
            } else {
                2.0
            };
            let histories = match (history, settings.resolution) {
                (false, _) => 0.0,
                (true, AoResolution::Full) => 8.0,
                (true, AoResolution::Half) => 2.0,
            };
            let expected = match settings.resolution {
                AoResolution::Full => working * texel,
                AoResolution::Half => (working / 4.0 + 1.0) * texel,
            } + match settings.depth_pyramid {
                true => pyramid,
                false => 0.0,
            } + match (settings.renders_back_faces(), settings.resolution) {
                // One Rg16Float texel (two layers) per AO texel, at half resolution with a
                // border texel each way (`back_face_depth_size`).
                (true, AoResolution::Full) => 4.0,
                (true, AoResolution::Half) => {
                    let texels = (row.width.div_ceil(2) + 1) * (row.height.div_ceil(2) + 1);
                    4.0 * f64::from(texels) / f64::from(row.width * row.height)
                }
                (false, _) => 0.0,
            } + histories;
            // A sum of per-pixel fractions against the bytes' total over the pixels: rounding.
            let measured = row.bytes_per_pixel.unwrap_or(f64::NAN);
            assert!(
                (measured - expected).abs() < 1e-9,
                "{label}: {measured} {expected}"
            );
        } else {
            let floor = matches!(
                row.config,
                SweepConfig::Floor | SweepConfig::FloorMotionVectors
            );
            assert_eq!(row.bytes_per_pixel.is_some(), floor, "{label}");
        }
        if let Some(ao) = &row.ao {
            let all_one = ao.iter().all(|&v| v == 1.0);
            let floor = matches!(
                row.config,
                SweepConfig::Floor | SweepConfig::FloorMotionVectors
            );
            assert_eq!(all_one, floor, "{label}");
        }
    }
    assert!(
        results
            .reference_camera
            .is_some_and(|c| (c.width, c.height) == (64, 48))
    );
    // The rasterised depth at the error resolution, for the screen-space limit: floor and wall
    // in view, sky above them.
    let depth = results.depth.expect("no depth captured");
    assert_eq!(depth.len(), 64 * 48);
    assert!(depth.contains(&0.0) && depth.iter().any(|d| *d > 1.0));
    let cameras = harness
        .app
        .world_mut()
        .query::<&Camera>()
        .iter(harness.app.world())
        .count();
    assert_eq!(cameras, 1, "the sweep camera outlived the sweep");
}

/// Bevy's SSAO on a viewport smaller than its target (the right half): Bevy 0.19.1 computes it
/// from the wrong depth there, so its `AoOutputImage` is refused (one warning) rather than
/// filled with AO of the wrong place: the image keeps its initial content (AO 1, depth 0),
/// while the same camera on the whole target gets Bevy's AO. Bug caught: a readback that
/// silently copies misplaced AO into the report.
#[test]
fn bevy_ssao_on_a_partial_viewport_is_not_read_back() {
    use std::sync::{Arc, Mutex};

    use bevy::camera::Viewport;
    use bevy::render::gpu_readback::{Readback, ReadbackComplete};
    use bevy_ao::inspect::AoOutputImage;

    let (w, h) = CREASE_SIZE;
    let half = UVec2::new(w / 2, h);
    let captured: Arc<Mutex<Option<Vec<u8>>>> = Arc::default();
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        let image = world
            .resource_mut::<Assets<Image>>()
            .add(AoOutputImage::new_image(half.x, half.y));
        world.entity_mut(camera).insert((
            ScreenSpaceAmbientOcclusion::default(),
            AoOutputImage(image.clone()),
        ));
        world.get_mut::<Camera>(camera).unwrap().viewport = Some(Viewport {
            physical_position: UVec2::new(half.x, 0),
            physical_size: half,
            ..default()
        });
        let sink = captured.clone();
        world
            .spawn(Readback::texture(image))
            .observe(move |event: On<ReadbackComplete>| {
                *sink.lock().unwrap() = Some(event.data.clone());
            });
    });
    harness.render(8);
    let bytes = captured.lock().unwrap().clone().expect("no readback");
    let (ao, depth) = bevy_ao_lab::report::decode_ao_readback(&bytes, half.x, half.y);
    assert!(
        ao.iter().all(|&v| v == 1.0) && depth.iter().all(|&d| d == 0.0),
        "Bevy's misplaced AO was copied"
    );
    // The same camera on the whole target, with an image of that size, is read back.
    let full = harness
        .app
        .world_mut()
        .resource_mut::<Assets<Image>>()
        .add(AoOutputImage::new_image(w, h));
    harness.camera_mut().get_mut::<Camera>().unwrap().viewport = None;
    harness.camera_mut().insert(AoOutputImage(full.clone()));
    let whole: Arc<Mutex<Option<Vec<u8>>>> = Arc::default();
    let sink = whole.clone();
    harness
        .app
        .world_mut()
        .spawn(Readback::texture(full))
        .observe(move |event: On<ReadbackComplete>| {
            *sink.lock().unwrap() = Some(event.data.clone());
        });
    harness.render(8);
    let bytes = whole.lock().unwrap().clone().expect("no readback");
    let (_, depth) = bevy_ao_lab::report::decode_ao_readback(&bytes, w, h);
    assert!(
        depth.iter().any(|&d| d > 0.0),
        "no copy on the whole target"
    );
}
