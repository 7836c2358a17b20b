//! The plugin's user-facing behaviour: debug view, bad input, unsupported camera setups.

use bevy::anti_alias::taa::TemporalAntiAliasing;
use bevy::core_pipeline::prepass::MotionVectorPrepass;
use bevy::prelude::*;
use bevy::render::camera::TemporalJitter;
use bevy::render::render_resource::TextureFormat;
use bevy::render::renderer::{RenderAdapter, RenderDevice};
use bevy_ao::{
    AmbientOcclusion, AoBlur, AoDebugView, AoResolution, AoTemporal, HbaoSettings,
    SsaoPlusSettings, SsaoSettings,
};

use crate::harness::{Frame, Harness, HarnessOptions, PipelineCompilation};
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
            .insert((AmbientOcclusion::ssao(SsaoSettings::default()), AoDebugView));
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
        depth_bias: -1.0,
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

/// MSAA 2x, 4x and 8x (Bevy's `Camera3d` defaults to 4x): the lit ratio (AO on / AO off) in
/// the crease and on open floor is within 0.02 of the same camera's with `Msaa::Off`, for SSAO+
/// with prepass normals and HBAO with depth normals, and the AO read back equals the
/// single-sampled AO within 0.02 there too. Interior regions only: at silhouettes sample 0 may
/// be either surface. Counts the adapter cannot render (lavapipe: 2x and 8x; WebGPU guarantees
/// only 4x) are skipped and named; the shaders do not depend on the count. Bugs caught: MSAA cameras silently without AO (a ratio of 1 in the
/// crease), a multisampled prepass read at the wrong sample, or a pipeline compiled for
/// single-sampled textures (a wgpu validation error).
#[test]
fn msaa_cameras_get_the_same_ao() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let regions = scenes::crease_regions();
    let cases = [
        AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
        AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_resolution(AoResolution::Full),
    ];
    let measure = |harness: &mut Harness, msaa: Msaa, settings: AmbientOcclusion| {
        harness
            .camera_mut()
            .insert(msaa)
            .remove::<AmbientOcclusion>();
        let plain = harness.render(4);
        harness.camera_mut().insert(settings);
        let lit = harness.render(4);
        [regions.crease, regions.open_floor].map(|region| {
            (
                lit.lit_mean(region) / plain.lit_mean(region),
                lit.ao_mean(region),
            )
        })
    };
    let adapter = harness
        .render_world_mut()
        .resource::<RenderAdapter>()
        .clone();
    let supported = |msaa: Msaa| {
        [TextureFormat::Rgba8UnormSrgb, TextureFormat::Depth32Float]
            .iter()
            .all(|&format| {
                let features = adapter.get_texture_format_features(format);
                features.flags.sample_count_supported(msaa.samples())
            })
    };
    let counts: Vec<Msaa> = [Msaa::Sample2, Msaa::Sample4, Msaa::Sample8]
        .into_iter()
        .filter(|&msaa| supported(msaa))
        .collect();
    assert!(counts.contains(&Msaa::Sample4), "WebGPU guarantees 4x");
    eprintln!("MSAA sample counts tested on this adapter: {counts:?}");
    for settings in cases {
        let name = settings.algorithm.name();
        let single = measure(&mut harness, Msaa::Off, settings);
        assert!(
            single[0].0 < 0.9,
            "{name}: no AO in the crease without MSAA"
        );
        for &msaa in &counts {
            let multi = measure(&mut harness, msaa, settings);
            assert_eq!(harness.render_stats().views, 1, "{name} {msaa:?}");
            for (region, ((ratio, ao), (ratio_off, ao_off))) in ["crease", "open floor"]
                .iter()
                .zip(multi.iter().zip(&single))
            {
                assert!(
                    (ratio - ratio_off).abs() < 0.02 && (ao - ao_off).abs() < 0.02,
                    "{name} {msaa:?} {region}: lit ratio {ratio} vs {ratio_off}, AO {ao} vs {ao_off}"
                );
            }
        }
    }
}

/// As shipped (no shader checks) the AO textures are R8Unorm where the device stores it, as
/// lavapipe does, and hold 1 byte per texel; every algorithm's AO, through each blur and at half
/// resolution, equals the checked harness's R16Float AO within what the narrower format adds:
/// each pass that writes AO rounds to one of the two nearest steps of 1/255 (Vulkan does not
/// require the nearest; lavapipe is off by up to 0.0024 after one write) and the passes after it
/// are weighted means (linear in AO), so the error sums over the writing passes, plus
/// R16Float's own step (at most 1/2048 below 1) per pass on the reference's side. Bugs caught: a
/// channel or format mismatch, the fill of 1 written in another format's bytes, a pass left on
/// R16Float.
#[test]
fn shipped_ao_textures_are_r8unorm_and_match_r16float_within_rounding() {
    let hbao = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
        .with_resolution(AoResolution::Full);
    let configs = [
        // (settings, passes that write AO)
        (AmbientOcclusion::ssao(SsaoSettings::default()), 2),
        (AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()), 2),
        (hbao, 3),
        (hbao.with_blur(AoBlur::None), 1),
        (hbao.with_resolution(AoResolution::Half), 4),
        (
            AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
                .with_resolution(AoResolution::Full)
                .with_depth_pyramid(true),
            3,
        ),
    ];
    let render_all = |options: HarnessOptions| -> (TextureFormat, Vec<(Frame, u64)>) {
        let mut harness =
            Harness::with_options(CREASE_SIZE.0, CREASE_SIZE.1, options, |world, camera| {
                scenes::crease_scene(world, camera, 1500.0, 0.0)
            });
        let world = harness.app.world();
        let format = bevy_ao::inspect::ao_texture_format(
            world.resource::<RenderAdapter>(),
            world.resource::<RenderDevice>(),
            options.checks,
        );
        let frames = configs
            .iter()
            .map(|(settings, _)| {
                harness.camera_mut().insert(*settings);
                let frame = harness.render(4);
                (frame, harness.render_stats().ao_texture_bytes)
            })
            .collect();
        (format, frames)
    };
    let (checked_format, checked) = render_all(HarnessOptions::default());
    let (shipped_format, shipped) = render_all(HarnessOptions::as_shipped());
    assert_eq!(checked_format, TextureFormat::R16Float);
    assert_eq!(shipped_format, TextureFormat::R8Unorm);
    let target = UVec2::new(CREASE_SIZE.0, CREASE_SIZE.1);
    for (((settings, writes), (r16, r16_bytes)), (r8, r8_bytes)) in
        configs.iter().zip(&checked).zip(&shipped)
    {
        let name = format!("{:?}", settings.algorithm);
        assert_eq!(
            (*r16_bytes, *r8_bytes),
            (
                bevy_ao::inspect::ao_texture_bytes(settings, target, TextureFormat::R16Float),
                bevy_ao::inspect::ao_texture_bytes(settings, target, TextureFormat::R8Unorm),
            ),
            "{name}"
        );
        assert!(
            r16.ao.iter().any(|&v| v < 0.8),
            "{name}: no occlusion to compare"
        );
        let tolerance = *writes as f32 * (1.0 / 255.0 + 1.0 / 2048.0);
        let worst = crate::harness::max_abs_difference(&r16.ao, &r8.ao);
        println!("{name} ({writes} writes): worst {worst:.5}, tolerance {tolerance:.5}");
        assert!(
            worst <= tolerance,
            "{name}: R8Unorm AO off by {worst} (tolerance {tolerance})"
        );
    }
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

/// With asynchronous pipeline compilation (Bevy's default), AO switched on at run time renders
/// for a while before its new pipelines exist. In those frames every drawn pixel must be lit as
/// without AO (within 0.01), and the AO copy must read exactly 1; after, the settled AO. The
/// camera first runs without AO long enough for its old AO textures to leave Bevy's texture
/// cache, so the texture PBR reads is a new one. Bug caught: PBR reading the AO texture before
/// any pass wrote it (wgpu zero-initialises it: no ambient light on those frames).
#[test]
fn no_dark_frames_while_pipelines_compile() {
    // A specialization no other test compiles first in this app: 7 directions x 11 steps.
    let settings = AmbientOcclusion::hbao(HbaoSettings {
        directions: 7,
        steps: 11,
        ..default()
    })
    .with_resolution(AoResolution::Full);
    let scene = |world: &mut World, camera: Entity| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    };
    let settled = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scene(world, camera);
        world.entity_mut(camera).insert(settings);
    })
    .render(4);
    let mut harness = Harness::with_options(
        CREASE_SIZE.0,
        CREASE_SIZE.1,
        HarnessOptions {
            pipelines: PipelineCompilation::Asynchronous,
            ..default()
        },
        |world, camera| {
            scene(world, camera);
            world.entity_mut(camera).insert(
                AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
                    .with_resolution(AoResolution::Full),
            );
        },
    );
    let luminance = |frame: &Frame| -> Vec<f32> {
        frame
            .lit
            .iter()
            .map(|c| crate::harness::luminance(*c))
            .collect()
    };
    // Two equal readbacks in a row, lit image and AO, and AO from a pass (the fill of 1 is
    // stable too while compiling; without AO the image keeps the last copy): the pipelines in
    // use have compiled.
    let wait_until_stable = |harness: &mut Harness| -> Frame {
        let mut previous: Option<Frame> = None;
        for _ in 0..400 {
            if let Some(frame) = harness.next_readback() {
                let drawn = luminance(&frame).iter().sum::<f32>() > 0.0;
                let same = |p: &Frame| p.lit == frame.lit && p.ao == frame.ao;
                let occluded = frame.ao.iter().any(|&v| v < 0.9);
                if drawn && occluded && previous.as_ref().is_some_and(same) {
                    return frame;
                }
                previous = Some(frame);
            }
        }
        panic!("the image never settled");
    };
    wait_until_stable(&mut harness);
    harness.camera_mut().remove::<AmbientOcclusion>();
    for _ in 0..10 {
        harness.update();
    }
    let plain = wait_until_stable(&mut harness);
    // The AO image keeps this while no copy runs (the camera without AO). Taken here, not
    // before the removal: a copy of the default's AO may land after that frame was read.
    let old_ao = plain.ao.clone();
    let (plain_lit, settled_lit) = (luminance(&plain), luminance(&settled));
    harness.camera_mut().insert(settings);
    let (mut filled_frames, mut frames, mut is_settled) = (0, 0, false);
    for _ in 0..400 {
        let Some(frame) = harness.next_readback() else {
            continue;
        };
        frames += 1;
        for (i, lit) in luminance(&frame).into_iter().enumerate() {
            let as_plain = (lit - plain_lit[i]).abs() < 0.01;
            let as_settled = (lit - settled_lit[i]).abs() < 0.01;
            assert!(
                as_plain || as_settled,
                "frame {frames}, pixel {i}: lit {lit}, without AO {}, with AO {}",
                plain_lit[i],
                settled_lit[i]
            );
        }
        let copied = frame.ao != old_ao;
        is_settled = frame.ao == settled.ao;
        if copied && !is_settled {
            let differ = frame
                .ao
                .iter()
                .zip(&settled.ao)
                .filter(|(a, b)| a != b)
                .count();
            let worst = crate::harness::max_abs_difference(&frame.ao, &settled.ao);
            eprintln!(
                "frame {frames}: {differ} pixels differ from settled, worst {worst}, min {}",
                frame.ao.iter().copied().fold(1.0, f32::min)
            );
            assert!(
                frame.ao.iter().all(|&v| v == 1.0),
                "frame {frames}: AO before the first AO pass is not 1"
            );
            filled_frames += 1;
        }
        if is_settled {
            break;
        }
    }
    eprintln!("{frames} frames read back, {filled_frames} with AO 1 while compiling");
    assert!(is_settled, "the AO never settled in {frames} frames");
    assert!(
        filled_frames > 0,
        "no frame caught the AO pipelines compiling: the test proved nothing"
    );
}

/// Without TAA a still camera's frames are identical: no history runs by default
/// ([`AoTemporal::WithTaa`]) and the noise pattern stays put. With TAA the same default settings
/// keep a history (a camera's own, over 16 frames), without any motion-vector prepass of the
/// plugin's (TAA brought one), until the camera's `TemporalJitter` or its motion vectors go,
/// and without motion vectors the AO still runs. Bugs caught: a pattern that moves without a
/// history (a still image that flickers), `WithTaa` keeping a history without TAA or none with
/// it, or one that waits forever for motion vectors that are not there (no AO at all).
#[test]
fn the_default_keeps_a_history_on_taa_cameras_only() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        world.entity_mut(camera).insert(AmbientOcclusion::default());
    });
    harness.render(4);
    let mut frames = Vec::new();
    while frames.len() < 8 {
        if let Some(frame) = harness.next_readback() {
            frames.push(frame.ao);
        }
    }
    assert!(
        frames.iter().all(|frame| *frame == frames[0]),
        "the noise moves without TAA"
    );
    assert!(harness.history().is_none(), "a history without TAA");
    harness.camera_mut().insert(TemporalAntiAliasing::default());
    harness.render(20);
    let (_, _, texels) = harness.history().expect("no history with TAA");
    let longest = texels.iter().map(|t| t.frames).max();
    assert_eq!(longest, Some(AoTemporal::DEFAULT_MAX_FRAMES), "{longest:?}");
    // TAA leaves its `TemporalJitter` and motion vectors behind; without either the history
    // goes, and without motion vectors the AO still runs (a history there could not).
    harness
        .camera_mut()
        .remove::<(TemporalAntiAliasing, MotionVectorPrepass)>();
    let frame = harness.render(4);
    assert!(
        harness.history().is_none(),
        "a history without motion vectors"
    );
    let darkest = frame.ao.iter().copied().fold(1.0f32, f32::min);
    assert!(darkest < 0.9, "no AO with a jitter but no motion vectors");
    harness.camera_mut().insert(MotionVectorPrepass);
    harness.render(4);
    assert!(harness.history().is_some(), "no history with both back");
    harness.camera_mut().remove::<TemporalJitter>();
    harness.render(4);
    assert!(
        harness.history().is_none(),
        "the history outlived the jitter"
    );
}
