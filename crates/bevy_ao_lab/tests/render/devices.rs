//! The devices a Bevy game meets beyond a native desktop GPU, on whatever adapter exists, with
//! Bevy's own device settings: WebGPU's default limits and WebGL2's (where the plugin runs no AO
//! and the game must go on exactly as without it), and a browser's WebGPU (AO, timed through
//! timestamps on pass boundaries, since encoders there take none).

use bevy::core_pipeline::prepass::{MotionVectorPrepass, NormalPrepass};
use bevy::prelude::*;
use bevy_ao::diagnostics::camera_timing_keys;
use bevy_ao::{
    AmbientOcclusion, AoBudget, AoBudgetState, AoBudgetStatus, AoPass, AoQuality, AoSupport,
    AoTimings,
};

use crate::harness::{DeviceProfile, Harness, HarnessOptions};
use crate::scenes::{self, CREASE_SIZE};

fn harness_on(device: DeviceProfile) -> Harness {
    let options = HarnessOptions {
        device,
        ..default()
    };
    Harness::with_options(CREASE_SIZE.0, CREASE_SIZE.1, options, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 500.0);
    })
}

/// Set in the process [`webgl2_limits_render_exactly_as_without_ao`] starts for itself.
const WEBGL2_CHILD: &str = "BEVY_AO_TEST_WEBGL2_CHILD";

/// Under WebGPU's default limits (4 storage textures per stage, too few for the PBR input Bevy's
/// SSAO plugin builds), a camera that asks for every level, then a budget, keeps rendering with
/// no render error and exactly as without AO ([`renders_exactly_as_without_ao`]).
#[test]
fn webgpu_default_limits_render_exactly_as_without_ao() {
    renders_exactly_as_without_ao(DeviceProfile::WebGpuDefaults);
}

/// The same under WebGL2's limits (no compute, no storage buffers), in a process of its own:
/// Bevy 0.19.1 decides once per process, from the first device's limits, whether meshes keep
/// their data in storage buffers (`storage_buffers_are_unsupported`), so in this test binary,
/// whose first device is native, a WebGL2 device would fail Bevy's own skinning layouts.
#[test]
fn webgl2_limits_render_exactly_as_without_ao() {
    if std::env::var_os(WEBGL2_CHILD).is_some() {
        renders_exactly_as_without_ao(DeviceProfile::WebGl2);
        return;
    }
    let name = "devices::webgl2_limits_render_exactly_as_without_ao";
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args([name, "--exact", "--test-threads=1"])
        .env(WEBGL2_CHILD, "1")
        .status()
        .expect("the test binary runs again");
    assert!(status.success(), "the WebGL2 process failed: {status}");
}

/// On `device`, a camera that asks for every level, then a budget, keeps rendering with no
/// render error (the harness fails on one) and exactly as without AO (within one 8-bit step):
/// no AO, no prepass added for it, and the budget says `Unsupported`. Bug caught: the game
/// quitting on the first frame with `AmbientOcclusion` (a PBR pipeline keyed for AO against a
/// bind group without the AO binding).
fn renders_exactly_as_without_ao(device: DeviceProfile) {
    let mut harness = harness_on(device);
    let support = harness.app.world().resource::<AoSupport>().clone();
    assert!(!support.is_supported(), "{device:?}: {support:?}");
    let plain = harness.render(4);
    for level in AoQuality::ALL {
        harness.camera_mut().insert(AmbientOcclusion::from(level));
        let frame = harness.render_after_change();
        let difference = plain.max_lit_difference(&frame);
        assert!(
            difference <= 0.01,
            "{device:?} {level:?}: the image changed by {difference}"
        );
        assert_eq!(harness.render_stats().views, 0, "{device:?} {level:?}");
        let camera = harness.camera_mut();
        assert!(
            !camera.contains::<NormalPrepass>() && !camera.contains::<MotionVectorPrepass>(),
            "{device:?} {level:?}: a prepass was added for AO that cannot run"
        );
    }
    harness.camera_mut().insert(AoBudget::ms(1.0));
    harness.render(4);
    let status = *harness.camera_mut().get::<AoBudgetStatus>().unwrap();
    assert_eq!(status.state, AoBudgetState::Unsupported, "{device:?}");
    harness
        .camera_mut()
        .remove::<(AoBudget, AmbientOcclusion)>();
    let removed = harness.render_after_change();
    assert!(plain.max_lit_difference(&removed) <= 0.01, "{device:?}");
}

/// A browser's WebGPU on a desktop GPU (8 storage textures per stage, `TIMESTAMP_QUERY` but no
/// timestamps inside encoders or passes): the AO runs
/// (the crease darker than the open floor by the margin the native camera shows), every pass
/// of the default, the back-face and the history levels has a GPU time in `AoTimings` that
/// follows its work (below), and a budget
/// climbs to the top rung when every rung fits and comes down to the cheapest when none does.
/// Bugs caught: Bevy's spans left with CPU times only (no `AoTimings`, a budget stuck with
/// `NoTimings`), a pass whose timestamps were never written or read, or (CPU driver) stamps
/// taken at the wrong flush.
#[test]
fn browser_webgpu_times_every_pass_and_the_budget_moves() {
    let mut harness = harness_on(DeviceProfile::Browser);
    assert_eq!(
        *harness.app.world().resource::<AoSupport>(),
        AoSupport::Supported
    );
    let regions = scenes::crease_regions();
    for level in [AoQuality::Balanced, AoQuality::Ultra, AoQuality::Temporal] {
        let settings = AmbientOcclusion::from(level);
        harness.camera_mut().insert(settings);
        // Enough frames past the timings' warm-up for steady medians: after 12 a CI run once
        // read HBAO at 2.9x the copy, the copy's few samples still slow (1.56 ms).
        let frame = harness.render(36);
        let (crease, open) = (
            frame.ao_mean(regions.crease),
            frame.ao_mean(regions.open_floor),
        );
        assert!(
            crease < 0.75 && open > 0.9,
            "{level:?}: crease {crease}, open floor {open}"
        );
        let camera = harness.camera;
        let keys = camera_timing_keys(
            camera,
            &settings,
            (false, true, false),
            UVec2::new(CREASE_SIZE.0, CREASE_SIZE.1),
        );
        let timings = harness.app.world().resource::<AoTimings>();
        let median = |pass: AoPass| {
            let key = keys.iter().find(|k| k.pass == pass).unwrap();
            timings.stats(key).map_or(0.0, |s| s.median_ms)
        };
        for key in &keys {
            let stats = timings.stats(key);
            assert!(
                stats.is_some_and(|s| s.median_ms > 0.0 && s.median_ms.is_finite()),
                "{level:?}: no GPU time for {:?}: {stats:?}",
                key.pass
            );
        }
        // The times are the passes' work: HBAO's 32 samples per texel (4 directions x 4 steps
        // each way, the old default; Ultra's 4 x 8 has twice as many) against the copy's one
        // read per pixel measured 6.7x on lavapipe (0.06 against 0.05 ms, stamps taken at the
        // wrong flush, without the CPU driver's empty passes); the bound leaves a factor 2.
        // The one slice of 8 steps (2 x 8 each way) read 2.3x: too close to the bound.
        let (hbao, copy) = (median(AoPass::Hbao), median(AoPass::CopyToImage));
        assert!(
            level != AoQuality::Ultra || hbao > 3.0 * copy,
            "{level:?}: HBAO {hbao} ms against the copy's {copy} ms"
        );
    }
    let status = |harness: &mut Harness| *harness.camera_mut().get::<AoBudgetStatus>().unwrap();
    let settle = |harness: &mut Harness, rung: AoQuality, state: AoBudgetState| {
        for _ in 0..300 {
            harness.update();
            let now = status(harness);
            if now.rung == rung && now.state == state {
                return;
            }
        }
        panic!("not {rung:?} and {state:?}: {:?}", status(harness));
    };
    harness.camera_mut().insert(AoBudget::ms(1.0e6));
    settle(&mut harness, AoQuality::Ultra, AoBudgetState::Settled);
    harness.camera_mut().insert(AoBudget::ms(1.0e-6));
    settle(&mut harness, AoQuality::Fast, AoBudgetState::OverBudget);
}
