//! Hard cases for every algorithm: far depths, extreme parameters, screen edges, sky, grazing
//! views, narrow slots and a soak of random changes.

use bevy::camera::{RenderTarget, ScalingMode, Viewport};
use bevy::diagnostic::DiagnosticsStore;
use bevy::prelude::*;
use bevy_ao::AoPass;
use bevy_ao::diagnostics::{AoConfiguration, camera_passes, gpu_time_path};
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoResolution, AoThickness, HbaoEstimator, HbaoSettings,
    SsaoPlusSettings, SsaoSettings,
};

use crate::harness::{Frame, Harness, Region};
use crate::scenes::{self, CREASE_SIZE};

pub(crate) fn every_algorithm() -> [AmbientOcclusion; 6] {
    [
        AmbientOcclusion::ssao(SsaoSettings::default()),
        AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
        AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()).with_depth_pyramid(true),
        AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(AoResolution::Full),
        AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(AoResolution::Full)
            .with_depth_pyramid(true),
        AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(AoResolution::Full)
            .with_thickness(AoThickness::back_faces()),
    ]
}

/// A camera drawn after the harness's own into the same target, keeping what is there.
pub(crate) fn second_camera(target: RenderTarget, transform: Transform) -> impl Bundle {
    (
        Camera3d::default(),
        Camera {
            order: 1,
            clear_color: ClearColorConfig::None,
            ..default()
        },
        target,
        transform,
        Msaa::Off,
    )
}

/// AO in [0, 1]: with the harness's `AoShaderChecks`, a NaN or infinite visibility is written
/// as `NON_FINITE_SENTINEL` (-1), which this rejects (a clamp would have made it 0).
pub(crate) fn assert_valid(ao: &[f32], context: &str) {
    for (i, v) in ao.iter().enumerate() {
        assert!(
            v.is_finite() && (0.0..=1.0).contains(v),
            "{context}: pixel {i} = {v}"
        );
    }
}

/// The open floor seen from 1e2, 1e3 and 1e4 m (Bevy's reversed, infinite far plane), with a
/// radius that scales with the height (a fifth of it) so that every algorithm samples as many
/// pixels as at 1 m: HBAO marches (its radius is 10 to 20 % of the view height on screen, not
/// under a pixel), and depth precision, not an early return, is what is tested. No NaN, no
/// banding (row means within 0.02 of each other; 0.12 for SSAO, whose 50 % open-floor level
/// varies with the view angle), and SSAO+ and HBAO stay unoccluded (>= 0.95): depth rounding at
/// 1e4 m would make the floor occlude itself.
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
        let radius = 0.2 * height;
        let scaled = [
            AmbientOcclusion::ssao(SsaoSettings {
                radius,
                depth_bias: 0.05 * radius,
                ..default()
            }),
            AmbientOcclusion::ssao_plus(SsaoPlusSettings {
                radius,
                depth_bias: 0.05 * radius,
                ..default()
            }),
            AmbientOcclusion::hbao(HbaoSettings {
                radius,
                ..HbaoSettings::default().with_counts(8, 12)
            })
            .with_resolution(AoResolution::Full),
            AmbientOcclusion::hbao(HbaoSettings {
                radius,
                ..HbaoSettings::default().with_counts(8, 12)
            })
            .with_resolution(AoResolution::Full)
            .with_depth_pyramid(true),
            AmbientOcclusion::ssao(SsaoSettings {
                radius,
                depth_bias: 0.05 * radius,
                ..default()
            })
            .with_depth_pyramid(true),
        ];
        for settings in scaled {
            harness
                .camera_mut()
                .insert(settings.with_blur(AoBlur::None));
            let frame = harness.render(4);
            let name = format!("{} at {height}", AoConfiguration::of(&settings));
            assert_valid(&frame.ao, &name);
            let rows: Vec<f32> = (4..60)
                .map(|y| frame.ao_mean(Region::new(4, y, 60, y + 1)))
                .collect();
            let (lo, hi) = rows
                .iter()
                .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            let is_ssao = matches!(settings.algorithm, AoAlgorithm::Ssao(_));
            let band = if is_ssao { 0.12 } else { 0.02 };
            assert!(hi - lo < band, "{name}: row means span {lo}..{hi}");
            if !is_ssao {
                assert!(lo > 0.95, "{name}: open floor {lo}");
            }
        }
    }
}

/// Each algorithm with each blur.
fn every_algorithm_and_blur() -> Vec<AmbientOcclusion> {
    every_algorithm()
        .into_iter()
        .flat_map(|s| [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()].map(|b| s.with_blur(b)))
        .collect()
}

/// Extreme parameters (radius 0, 1e-6, 1e6, NaN, infinity; 0, 1 and the maximum number of
/// samples; intensity 0 and huge; negative bias) are clamped, and every algorithm still renders
/// finite AO in [0, 1] without a render error, and every planned pass records a GPU time (a
/// pipeline that fails to compile would leave AO at a valid-looking 1: a reserved WGSL name in
/// the depth pyramid's shader fails here). Intensity 0 means "no AO": exactly 1.
#[test]
fn extreme_parameters_render_finite_ao() {
    let mut harness = Harness::new(64, 48, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let radii = [0.0, 1.0e-6, 1.0e6, f32::NAN, f32::INFINITY];
    let counts = [0, 1, 10_000];
    let mut cases = Vec::new();
    for (i, &radius) in radii.iter().enumerate() {
        let count = counts[i % counts.len()];
        let intensity = [0.0, 1.0e9, 1.0][i % 3];
        cases.push(AoAlgorithm::Ssao(SsaoSettings {
            kernel_size: count,
            radius,
            depth_bias: -1.0,
            intensity,
        }));
        cases.push(AoAlgorithm::SsaoPlus(SsaoPlusSettings {
            kernel_size: count,
            radius,
            depth_bias: -1.0,
            intensity,
            ..default()
        }));
        cases.push(AoAlgorithm::Hbao(HbaoSettings {
            directions: count,
            steps: counts[(i + 1) % counts.len()],
            radius,
            sine_bias: -1.0,
            intensity,
            ..default()
        }));
    }
    // HBAO's cosine estimator alternates a NaN and a huge back-face fallback thickness.
    let thicknesses = [
        AoThickness::BackFaces { fallback: f32::NAN },
        AoThickness::BackFaces { fallback: 1.0e9 },
    ];
    for (i, algorithm) in cases.into_iter().enumerate() {
        for blur in [
            AoBlur::None,
            AoBlur::Bilateral {
                radius: 1000,
                sharpness: f32::NAN,
            },
        ] {
            let settings = AmbientOcclusion {
                algorithm,
                blur,
                thickness: thicknesses[i % 2],
                // Every algorithm with and without far taps from the pyramid.
                depth_pyramid: (i / 3).is_multiple_of(2),
                resolution: AoResolution::Full,
                ..Default::default()
            };
            assert!(
                !settings.sanitized().1.is_empty(),
                "{settings:?} is not extreme"
            );
            harness.camera_mut().insert(settings);
            let before = last_pass_times(&harness, &settings);
            let frame = harness.render(3);
            assert_valid(&frame.ao, &format!("{settings:?}"));
            // Every planned pass ran (a pipeline that fails to compile leaves the AO at 1, which
            // the checks above cannot tell from a valid result). GPU times arrive a few frames
            // late, and pipelines compile asynchronously: up to 20 more frames.
            let ran = |harness: &Harness| {
                let after = last_pass_times(harness, &settings);
                before
                    .iter()
                    .zip(&after)
                    .find(|((_, before), (_, after))| after.is_none() || after == before)
                    .map(|((pass, _), _)| *pass)
            };
            let mut missing = ran(&harness);
            for _ in 0..20 {
                if missing.is_none() {
                    break;
                }
                harness.update();
                missing = ran(&harness);
            }
            assert!(missing.is_none(), "{settings:?}: {missing:?} did not run");
            let (clean, _) = settings.sanitized();
            let intensity = match clean.algorithm {
                AoAlgorithm::Ssao(s) => s.intensity,
                AoAlgorithm::SsaoPlus(s) => s.intensity,
                AoAlgorithm::Hbao(s) => s.intensity,
            };
            if intensity == 0.0 {
                assert!(
                    frame.ao.iter().all(|&v| v == 1.0),
                    "intensity 0 must disable AO"
                );
            }
        }
    }
}

/// When each of the camera's planned passes last recorded a GPU time.
fn last_pass_times(
    harness: &Harness,
    settings: &AmbientOcclusion,
) -> Vec<(AoPass, Option<std::time::Instant>)> {
    let store = harness.app.world().resource::<DiagnosticsStore>();
    camera_passes(settings, false, true, false)
        .into_iter()
        .map(|pass| {
            let path = gpu_time_path(pass, harness.camera);
            (
                pass,
                store
                    .get(&path)
                    .and_then(|d| d.measurement())
                    .map(|m| m.time),
            )
        })
        .collect()
}

/// Samples that fall off screen must not darken the border: on an open floor seen straight
/// down through an orthographic camera (every pixel sees the floor at the same angle, so only
/// the screen edge differs, and off-screen samples are as likely above as below the floor),
/// the 6-pixel border band's mean equals the centre's for every algorithm and blur. Bound:
/// at the border about half of SSAO's 64 samples fall off screen and are skipped; under each
/// of the 16 noise-tile mirrors the remaining ~32 have a fixed above/below split, binomial
/// with sd 0.5 / sqrt(32) = 0.088, and a band averages the 16 mirrors: sd 0.022, 3 sigma
/// 0.066 (measured: 0.037). SSAO+ and HBAO never sample below the floor and read 1 anyway. Under
/// perspective, full-sphere SSAO's border reads 0.07 darker than its centre: not the edge, but
/// the oblique view there (its bias excludes fewer samples), see the grazing test.
#[test]
fn screen_edges_are_not_darkened() {
    let (w, h) = scenes::FLOOR_SIZE;
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::open_floor_scene(world, camera);
        world
            .entity_mut(camera)
            .insert(Projection::Orthographic(OrthographicProjection {
                scaling_mode: ScalingMode::FixedVertical {
                    viewport_height: 3.0,
                },
                ..OrthographicProjection::default_3d()
            }));
    });
    let centre = Region::new(w / 4, h / 4, w * 3 / 4, h * 3 / 4);
    let bands = [
        Region::new(0, 0, w, 6),
        Region::new(0, h - 6, w, h),
        Region::new(0, 6, 6, h - 6),
        Region::new(w - 6, 6, w, h - 6),
    ];
    for settings in every_algorithm_and_blur() {
        harness.camera_mut().insert(settings);
        let frame = harness.render(4);
        let inner = frame.ao_mean(centre);
        for band in bands {
            let edge = frame.ao_mean(band);
            assert!(
                (edge - inner).abs() < 0.066,
                "{} {}: border {edge} vs centre {inner} ({band:?})",
                settings.algorithm.name(),
                settings.blur.name()
            );
        }
    }
}

/// Sky stays exactly 1 next to geometry with every blur: no dark halo bleeds into the sky
/// above the wall's top edge (the four sky rows nearest to it are checked).
#[test]
fn no_halo_bleeds_into_the_sky() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    for settings in every_algorithm_and_blur() {
        harness.camera_mut().insert(settings);
        let frame = harness.render(4);
        let name = format!("{} {}", settings.algorithm.name(), settings.blur.name());
        let mut checked = 0;
        for x in 0..CREASE_SIZE.0 {
            // Sky pixels are the clear colour (black); find the lowest one in this column.
            let lowest_sky = (0..CREASE_SIZE.1)
                .take_while(|&y| frame.lit[(y * CREASE_SIZE.0 + x) as usize] == [0.0; 3])
                .last();
            for y in lowest_sky.into_iter().flat_map(|y| y.saturating_sub(3)..=y) {
                assert_eq!(frame.ao_at(x, y), 1.0, "{name}: sky ({x}, {y})");
                checked += 1;
            }
        }
        assert!(
            checked > 3 * CREASE_SIZE.0,
            "{name}: only {checked} sky pixels"
        );
    }
}

/// A floor seen at 2 to 6 degrees: SSAO+ and HBAO stay above 0.9 on every row (banding would
/// show as dark rows) with and without blur. Full-sphere SSAO's level is 0.5 by design and
/// drifts with the view angle (its depth bias excludes a slab whose share of the kernel shrinks
/// as the view grows oblique): measured 0.50 to 0.60 across these rows, bound 0.15.
#[test]
fn grazing_floor_shows_no_bands() {
    let (w, h) = (128, 96);
    let camera =
        scenes::Pinhole::looking_at(Vec3::new(0.0, 0.25, 3.0), Vec3::new(0.0, 0.0, -4.0), w, h);
    let mut harness = Harness::new(w, h, |world, entity| {
        scenes::spawn_floor(world, 200.0);
        world.entity_mut(entity).insert((
            camera.transform,
            AmbientLight {
                brightness: 1500.0,
                ..default()
            },
        ));
    });
    // Floor from 2.4 m to 7 m ahead: 2 to 6 degrees below the horizon.
    let floor = camera.floor_region(-0.5, 0.5, -4.0, 0.6, 0.0);
    for settings in every_algorithm_and_blur() {
        harness.camera_mut().insert(settings);
        let frame = harness.render(4);
        let rows: Vec<f32> = (floor.y0..floor.y1)
            .map(|y| frame.ao_mean(Region::new(floor.x0, y, floor.x1, y + 1)))
            .collect();
        let (lo, hi) = rows
            .iter()
            .fold((1.0f32, 0.0f32), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        let name = format!("{} {}", settings.algorithm.name(), settings.blur.name());
        if matches!(settings.algorithm, AoAlgorithm::Ssao(_)) {
            assert!(hi - lo < 0.15, "{name}: rows {lo}..{hi}");
        } else {
            assert!(lo > 0.9, "{name}: darkest row {lo}");
        }
    }
}

/// A soak: 2,000 frames of random changes (algorithm, parameters, blur, viewport size, the
/// component removed and re-added, also within one frame, a second camera spawned and despawned) with no render
/// error, and at the end no more render-world entities or AO memory than at the start, and a
/// bounded number of pipelines.
#[test]
fn soak_random_changes() {
    let (w, h) = (64, 48);
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(AmbientOcclusion::default());
    });
    harness.render(4);
    let baseline_entities = harness.render_world_mut().entities().count_spawned();
    let baseline_bytes = harness.render_stats().ao_texture_bytes;
    let pipelines = |harness: &mut Harness| {
        harness
            .render_world_mut()
            .resource::<bevy::render::render_resource::PipelineCache>()
            .pipelines()
            .count()
    };
    let baseline_pipelines = pipelines(&mut harness);
    let mut rng = bevy_ao::kernel::SplitMix64::new(99);
    let mut extra_camera: Option<Entity> = None;
    let sizes = [16, 32, 64];
    for _ in 0..2000 {
        match rng.next_u64() % 10 {
            0 => {
                let mut camera = harness.camera_mut();
                camera.remove::<AmbientOcclusion>();
                // Removed and re-added within one frame, as a sweep does between steps.
                if rng.next_u64().is_multiple_of(2) {
                    camera.insert(AmbientOcclusion::ssao_plus(default()));
                }
            }
            1 => {
                let size = UVec2::new(
                    w - (rng.next_u64() % 32) as u32,
                    h - (rng.next_u64() % 24) as u32,
                );
                harness.camera_mut().get_mut::<Camera>().unwrap().viewport = Some(Viewport {
                    physical_size: size,
                    ..default()
                });
            }
            2 => match extra_camera.take() {
                Some(entity) => harness.app.world_mut().entity_mut(entity).despawn(),
                None => {
                    let target = harness.camera_mut().get::<RenderTarget>().unwrap().clone();
                    let entity = harness
                        .app
                        .world_mut()
                        .spawn((
                            second_camera(
                                target,
                                Transform::from_xyz(1.0, 2.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
                            ),
                            AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
                                .with_resolution(AoResolution::Full),
                        ))
                        .id();
                    extra_camera = Some(entity);
                }
            },
            _ => {
                let radius = 0.05 + rng.next_f32() * 2.0;
                let count = sizes[rng.next_u64() as usize % sizes.len()];
                let algorithm = match rng.next_u64() % 3 {
                    0 => AoAlgorithm::Ssao(SsaoSettings {
                        kernel_size: count,
                        radius,
                        ..default()
                    }),
                    1 => AoAlgorithm::SsaoPlus(SsaoPlusSettings {
                        kernel_size: count,
                        radius,
                        ..default()
                    }),
                    _ => AoAlgorithm::Hbao(HbaoSettings {
                        directions: count / 8,
                        radius,
                        ..HbaoSettings::default().with_counts(8, 12)
                    }),
                };
                let blur = [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()]
                    [rng.next_u64() as usize % 3];
                harness.camera_mut().insert(AmbientOcclusion {
                    algorithm,
                    blur,
                    ..Default::default()
                });
            }
        }
        harness.update();
    }
    if let Some(entity) = extra_camera {
        harness.app.world_mut().entity_mut(entity).despawn();
    }
    harness.camera_mut().get_mut::<Camera>().unwrap().viewport = None;
    harness.camera_mut().insert(AmbientOcclusion::default());
    let frame = harness.render(6);
    assert_valid(&frame.ao, "after the soak");
    assert_eq!(
        harness.render_world_mut().entities().count_spawned(),
        baseline_entities,
        "render-world entities leaked"
    );
    assert_eq!(harness.render_stats().ao_texture_bytes, baseline_bytes);
    // Pipelines are cached per key and never rebuilt: the soak can only add the keys it used
    // (3 algorithms x 3 sample counts, 3 blur passes, the prepass/PBR variants of a normal
    // prepass and of a second camera), far below one per frame.
    let added = pipelines(&mut harness) - baseline_pipelines;
    assert!(added < 100, "{added} pipelines added during the soak");
}

/// The floor of a narrow slot, seen straight from above: two 1 m tall walls 20 cm apart. From
/// the slot's floor the wall tops rise to within 6 degrees of the view vector, where HBAO's
/// horizon cosines approach 1 and `acos` needs its clamp; at a 2 m radius every estimator sees
/// them. Every algorithm renders no NaN (the sentinel would show as -1), and HBAO's cosine
/// estimator at 2 m is within 0.1 of the ray-traced reference at 2 m (measured 0.167 against
/// 0.103; horizon 0.211, gl_ssao 0.042). The walls themselves are edge-on, invisible in the depth buffer: SSAO+ at 0.5 m
/// cannot see the slot (one depth layer; issue "Beyond one depth layer"), so it is only
/// required to be finite. Bugs caught: an unclamped `acos` of a horizon cosine (NaN), a slot
/// read as open by the cosine estimator.
#[test]
fn the_floor_of_a_narrow_slot_is_dark_and_finite() {
    use bevy_ao_lab::ground_truth::{
        ReferenceCamera, ReferenceScene, ReferenceSettings, render_reference,
    };
    let (w, h) = (128, 128);
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::spawn_floor(world, 40.0);
        for side in [-1.0, 1.0] {
            scenes::spawn_box(
                world,
                Vec3::new(side * 0.35, 0.5, 0.0),
                Vec3::new(0.5, 1.0, 6.0),
            );
        }
        world.entity_mut(camera).insert((
            Transform::from_xyz(0.0, 3.0, 0.0).looking_at(Vec3::ZERO, Vec3::NEG_Z),
            AmbientLight {
                brightness: 1500.0,
                ..default()
            },
        ));
    });
    harness.render(2);
    let world = harness.app.world_mut();
    let scene = ReferenceScene::from_world(world).unwrap();
    let camera = ReferenceCamera::from_world(world, harness.camera).unwrap();
    let truth = render_reference(
        &scene,
        &camera,
        &ReferenceSettings {
            radius: 2.0,
            ..default()
        },
    );
    // The slot floor: the middle 4 columns (a 20 cm slot at 3 m is about 10 pixels wide).
    let slot = Region::new(w / 2 - 2, h / 4, w / 2 + 2, h * 3 / 4);
    let truth_mean = Frame::mean(&truth.ao, w, slot);
    let at_two_metres = |estimator| {
        AmbientOcclusion::hbao(HbaoSettings {
            radius: 2.0,
            ..HbaoSettings::default()
                .with_counts(8, 12)
                .with_estimator(estimator)
        })
        .with_resolution(AoResolution::Full)
    };
    let cases = [
        ("hbao cosine 2 m", at_two_metres(HbaoEstimator::Cosine)),
        ("hbao horizon 2 m", at_two_metres(HbaoEstimator::Horizon)),
        (
            "hbao gl_ssao 2 m",
            AmbientOcclusion::hbao(HbaoSettings::seed()).with_resolution(AoResolution::Full),
        ),
        (
            "ssao_plus",
            AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
        ),
        ("ssao", AmbientOcclusion::ssao(SsaoSettings::default())),
    ];
    for (name, settings) in cases {
        harness
            .camera_mut()
            .insert(settings.with_blur(AoBlur::None));
        let frame = harness.render(4);
        assert_valid(&frame.ao, name);
        let mean = frame.ao_mean(slot);
        eprintln!("slot floor: {name} {mean:.3}, reference at 2 m {truth_mean:.3}");
        if name == "hbao cosine 2 m" {
            assert!(
                (mean - truth_mean).abs() < 0.1,
                "{name}: {mean} vs the reference's {truth_mean}"
            );
        }
    }
}
