//! Run-time changes: switching algorithms and blurs, and which prepass textures each needs.

use bevy::core_pipeline::prepass::{NormalPrepass, ViewPrepassTextures};
use bevy::pbr::ScreenSpaceAmbientOcclusion;
use bevy::prelude::*;
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoResolution, HbaoSettings, NormalSource,
    SsaoPlusSettings, SsaoSettings,
};

use crate::harness::Harness;
use crate::scenes;

/// Every algorithm with every blur.
fn combinations() -> Vec<AmbientOcclusion> {
    let algorithms = [
        AoAlgorithm::Ssao(SsaoSettings::default()),
        AoAlgorithm::SsaoPlus(SsaoPlusSettings::default()),
        AoAlgorithm::Hbao(HbaoSettings::default().with_counts(8, 12)),
    ];
    let blurs = [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()];
    algorithms
        .iter()
        .flat_map(|&algorithm| {
            blurs.map(|blur| AmbientOcclusion {
                algorithm,
                blur,
                resolution: AoResolution::Full,
                ..Default::default()
            })
        })
        .collect()
}

/// Switching algorithm and blur every frame for 300 frames: no render error (the harness fails
/// on one), AO memory bounded by two textures, no leaked render-world entities, and every
/// probe right after a switch shows exactly the selected combination's image (rendering is
/// deterministic, so a reference frame of each combination must be matched to rounding).
#[test]
fn switching_every_frame_stays_correct_and_bounded() {
    let (w, h) = (96, 64);
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let combinations = combinations();
    let references: Vec<Vec<f32>> = combinations
        .iter()
        .map(|&settings| {
            harness.camera_mut().insert(settings);
            harness.render(4).ao
        })
        .collect();
    for (i, a) in references.iter().enumerate() {
        for b in &references[..i] {
            assert_ne!(a, b, "two combinations render the same AO");
        }
    }
    let entities_before = harness.render_world_mut().entities().count_spawned();

    let max_bytes = 2 * u64::from(w * h) * 4;
    let mut frames = 0;
    for step in 0..300 {
        let index = (step * 7 + step / 9) % combinations.len();
        harness.camera_mut().insert(combinations[index]);
        if step % 25 == 24 {
            let frame = harness.render_after_change();
            frames += 3;
            let difference = crate::harness::max_abs_difference(&frame.ao, &references[index]);
            assert!(
                difference < 1e-3,
                "step {step}: {:?} differs from its reference by {difference}",
                combinations[index]
            );
        } else {
            harness.update();
            frames += 1;
        }
        let stats = harness.render_stats();
        assert!(
            stats.views <= 1 && stats.ao_texture_bytes <= max_bytes,
            "{stats:?}"
        );
    }
    assert!(frames >= 300);
    harness.render(4);
    let entities_after = harness.render_world_mut().entities().count_spawned();
    assert_eq!(
        entities_before, entities_after,
        "render-world entities leaked"
    );
}

/// Which prepass textures a camera gets: normals only while the algorithm reads prepass
/// normals, and a normal prepass the user added is never taken away.
#[test]
fn each_algorithm_gets_only_the_prepass_it_reads() {
    let mut harness = Harness::new(64, 48, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let normals_of = |harness: &mut Harness, algorithm: AoAlgorithm| {
        harness
            .camera_mut()
            .insert(AmbientOcclusion::ssao(default()).with_blur(AoBlur::None))
            .get_mut::<AmbientOcclusion>()
            .unwrap()
            .algorithm = algorithm;
        harness.render(4);
        let world = harness.render_world_mut();
        let render_world_normals: Vec<bool> = world
            .query::<&ViewPrepassTextures>()
            .iter(world)
            .map(|textures| textures.normal.is_some())
            .collect();
        let main_world = harness.camera_mut().contains::<NormalPrepass>();
        assert_eq!(render_world_normals, [main_world], "{algorithm:?}");
        main_world
    };
    let ssao_plus = |normals| {
        AoAlgorithm::SsaoPlus(SsaoPlusSettings {
            normals,
            ..default()
        })
    };
    let hbao = |normals| {
        AoAlgorithm::Hbao(HbaoSettings {
            normals,
            ..HbaoSettings::default().with_counts(8, 12)
        })
    };
    let expectations = [
        (AoAlgorithm::Ssao(default()), false),
        (ssao_plus(NormalSource::Prepass), true),
        (ssao_plus(NormalSource::FromDepth), false),
        (hbao(NormalSource::FromDepth), false),
        (hbao(NormalSource::Prepass), true),
        (AoAlgorithm::Ssao(default()), false),
    ];
    for (algorithm, expected) in expectations {
        assert_eq!(
            normals_of(&mut harness, algorithm),
            expected,
            "{algorithm:?}"
        );
    }
    // Removing the component takes the plugin's normal prepass with it.
    normals_of(&mut harness, ssao_plus(NormalSource::Prepass));
    harness.camera_mut().remove::<AmbientOcclusion>();
    harness.render(4);
    assert!(!harness.camera_mut().contains::<NormalPrepass>());
    // A user's own normal prepass stays.
    harness.camera_mut().insert(NormalPrepass);
    assert!(normals_of(&mut harness, ssao_plus(NormalSource::Prepass)));
    assert!(normals_of(&mut harness, AoAlgorithm::Ssao(default())));
    // In the render world only the slot's donor carries Bevy's SSAO component.
    let world = harness.render_world_mut();
    let carriers = world
        .query_filtered::<(), With<ScreenSpaceAmbientOcclusion>>()
        .iter(world)
        .count();
    assert_eq!(carriers, 1);
}
