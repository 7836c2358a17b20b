//! Tests of `plan.rs`.

use super::*;
use crate::{HbaoSettings, SsaoPlusSettings, SsaoSettings};

fn plan(algorithm: AoAlgorithm, blur: AoBlur, floor_only: bool) -> PassPlan {
    let settings = AmbientOcclusion {
        algorithm,
        blur,
        resolution: AoResolution::Full,
        thickness: AoThickness::Infinite,
        depth_pyramid: false,
        temporal: AoTemporal::Off,
    };
    PassPlan::new(&settings, floor_only)
}

fn passes(plan: &PassPlan) -> Vec<AoPass> {
    plan.passes().iter().map(|p| p.pass).collect()
}

#[test]
fn every_blur_reads_what_the_pass_before_wrote() {
    for algorithm in [
        AoAlgorithm::Ssao(SsaoSettings::default()),
        AoAlgorithm::SsaoPlus(SsaoPlusSettings::default()),
        AoAlgorithm::Hbao(HbaoSettings::default().with_counts(8, 12)),
    ] {
        for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
            let plan = plan(algorithm, blur, false);
            for pair in plan.ao_passes().windows(2) {
                assert_eq!(pair[1].input, PassInput::Texture(pair[0].output));
            }
            assert_eq!(plan.uses_scratch(), blur != AoBlur::None);
            let reads_pyramid = plan.ao_passes()[0].key.reads_depth_pyramid();
            assert_eq!(plan.uses_depth_pyramid(), reads_pyramid);
            assert!(!reads_pyramid, "only when asked for");
            assert_eq!(plan.passes().len(), plan.ao_passes().len());
            let reads_normals = plan.ao_passes()[0].input == PassInput::PrepassNormals;
            assert_eq!(reads_normals, algorithm.reads_prepass_normals());
        }
    }
}

#[test]
fn output_is_where_the_last_pass_wrote() {
    let ssao = AoAlgorithm::Ssao(SsaoSettings::default());
    let box_plan = plan(ssao, AoBlur::Box4x4, false);
    assert_eq!(box_plan.output(), AoTextureSlot::Scratch);
    assert_eq!(passes(&box_plan), [AoPass::Ssao, AoPass::BlurBox]);
    let bilateral = plan(ssao, AoBlur::bilateral(), false);
    assert_eq!(bilateral.output(), AoTextureSlot::Ao);
    assert_eq!(
        passes(&bilateral),
        [AoPass::Ssao, AoPass::BlurBilateralX, AoPass::BlurBilateralY]
    );
    let floor = plan(ssao, AoBlur::Box4x4, true);
    assert_eq!(passes(&floor), [AoPass::Floor]);
    assert_eq!(floor.textures(), [(AoTextureSlot::Ao, false)]);
}

#[test]
fn half_resolution_ends_in_the_upsample_into_a_full_texture() {
    for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
        let settings = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
            .with_blur(blur)
            .with_resolution(AoResolution::Half);
        let plan = PassPlan::new(&settings, false);
        let (upsample, rest) = plan.ao_passes().split_last().unwrap();
        assert_eq!(upsample.pass, AoPass::Upsample);
        // The upsample too runs on the half grid: each texel writes its 2x2 pixels.
        assert!(plan.ao_passes().iter().all(|p| p.half_resolution));
        assert_eq!(
            upsample.input,
            PassInput::Texture(rest.last().unwrap().output)
        );
        assert_eq!(plan.output(), AoTextureSlot::Full);
        for pair in plan.ao_passes().windows(2) {
            assert_eq!(pair[1].input, PassInput::Texture(pair[0].output));
        }
    }
}

#[test]
fn texture_bytes_count_half_textures_at_a_quarter_of_the_target() {
    let half = AmbientOcclusion::ssao(SsaoSettings::default()).with_resolution(AoResolution::Half);
    let plan = PassPlan::new(&half, false);
    // Ao and Scratch 1281/2 x 721/2 rounded up (641 x 361), Full the 1281 x 721 target.
    let bytes = plan.texture_bytes(UVec2::new(1281, 721), 2);
    assert_eq!(bytes, (2 * 641 * 361 + 1281 * 721) * 2);
    let full = PassPlan::new(&AmbientOcclusion::ssao(SsaoSettings::default()), false);
    assert_eq!(
        full.texture_bytes(UVec2::new(1281, 721), 2),
        2 * 1281 * 721 * 2
    );
}

#[test]
fn the_depth_pyramid_has_four_levels_from_half_the_target() {
    // Levels 641 x 361, 320 x 180, 160 x 90, 80 x 45 in a 961 x 361 atlas of R32Float.
    let texels = 961 * 361;
    assert_eq!(depth_pyramid_bytes(UVec2::new(1281, 721)), texels * 4);
    // A 1 x 1 target still gets every level: 8 x 8 down to 1 x 1, in 12 x 8.
    assert_eq!(depth_pyramid_bytes(UVec2::ONE), 12 * 8 * 4);
    // Every algorithm reads it when asked: the pyramid pass first, then the AO pass.
    for (settings, pass) in [
        (
            AmbientOcclusion::ssao(SsaoSettings::default()),
            AoPass::Ssao,
        ),
        (
            AmbientOcclusion::ssao_plus(SsaoPlusSettings::default()),
            AoPass::SsaoPlus,
        ),
        (
            AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
                .with_resolution(AoResolution::Full),
            AoPass::Hbao,
        ),
    ] {
        let plan = PassPlan::new(&settings.with_depth_pyramid(true), false);
        assert_eq!(passes(&plan)[..2], [AoPass::DepthPyramid, pass]);
        assert!(plan.passes()[1].key.reads_depth_pyramid());
        assert_eq!(
            plan.texture_bytes(UVec2::new(1281, 721), 2),
            2 * 1281 * 721 * 2 + texels * 4
        );
    }
}

/// Back faces are planned for HBAO's cosine estimator under `BackFaces` only, and counted at
/// the AO's grid: 4 bytes (two layers) per pixel at full resolution, per half-resolution texel
/// and a border texel (`back_face_depth_size`) at half.
#[test]
fn back_faces_only_where_read_and_counted_at_the_ao_grid() {
    let target = UVec2::new(1281, 721);
    let cosine = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
        .with_resolution(AoResolution::Full)
        .with_blur(AoBlur::None);
    let plain = PassPlan::new(&cosine, false);
    for thickness in [AoThickness::Infinite, AoThickness::Constant(0.25)] {
        let plan = PassPlan::new(&cosine.with_thickness(thickness), false);
        assert!(!plan.uses_back_faces(), "{thickness:?}");
        assert_eq!(
            plan.texture_bytes(target, 2),
            plain.texture_bytes(target, 2)
        );
    }
    let back_faces = cosine.with_thickness(AoThickness::back_faces());
    let full = PassPlan::new(&back_faces, false);
    assert!(full.uses_back_faces());
    assert!(full.passes()[0].key.reads_back_faces());
    assert_eq!(
        full.texture_bytes(target, 2),
        plain.texture_bytes(target, 2) + 1281 * 721 * 4
    );
    let half = back_faces.with_resolution(AoResolution::Half);
    let half_plain = cosine.with_resolution(AoResolution::Half);
    assert_eq!(
        PassPlan::new(&half, false).texture_bytes(target, 2),
        PassPlan::new(&half_plain, false).texture_bytes(target, 2) + 642 * 362 * 4
    );
    // Sanitizing drops the thickness of the other estimators, so they plan none.
    let horizon = HbaoSettings::default()
        .with_counts(8, 12)
        .with_estimator(HbaoEstimator::Horizon);
    let horizon = AmbientOcclusion::hbao(horizon)
        .with_resolution(AoResolution::Full)
        .with_thickness(AoThickness::back_faces());
    assert!(!PassPlan::new(&horizon.sanitized().0, false).uses_back_faces());
    assert!(!PassPlan::new(&horizon, false).uses_back_faces());
    assert!(
        !PassPlan::new(&back_faces, true).uses_back_faces(),
        "floor pass"
    );
}

/// At half resolution the back-face layer's texel g is rasterised through the centre of pixel
/// 2g of the camera's viewport, the pixel whose depth the AO pass reads with it, and its viewport
/// fits the texture; at full resolution it is the camera's viewport. Bug caught: a layer
/// rasterised between four pixels (a slab from a pole's edge to the wall behind it).
#[test]
fn half_resolution_back_faces_are_rasterised_at_the_grid_pixels() {
    for (target, size) in [
        (UVec2::new(1281, 721), UVec2::new(1281, 721)),
        (UVec2::new(1920, 1080), UVec2::new(640, 360)),
        (UVec2::new(7, 5), UVec2::new(7, 5)),
    ] {
        let [x, y, width, height] = back_face_viewport(UVec2::new(3, 2), size, true);
        let texture = back_face_depth_size(target, true);
        assert!(x >= 0.0 && y >= 0.0, "{size}");
        assert!(
            x + width <= texture.x as f32 && y + height <= texture.y as f32,
            "{size}"
        );
        // The viewport maps the camera's pixel coordinate p (0 to size) to x + p * width / size.
        for g in [UVec2::ZERO, half_size(size) - 1] {
            let texel_centre = g.as_vec2() + 0.5;
            let seen = (texel_centre - bevy::math::Vec2::new(x, y)) * size.as_vec2()
                / bevy::math::Vec2::new(width, height);
            assert_eq!(seen, (2 * g).as_vec2() + 0.5, "{size} {g}");
        }
    }
    assert_eq!(
        back_face_viewport(UVec2::new(3, 2), UVec2::new(640, 360), false),
        [3.0, 2.0, 640.0, 360.0]
    );
    assert_eq!(
        back_face_depth_size(UVec2::new(1281, 721), false),
        UVec2::new(1281, 721)
    );
}

/// The temporal pass runs on the AO's grid (before the upsample at half resolution): after the
/// box blur, before the bilateral blur (which then reads the history's frame counts), right
/// after the AO pass without a blur; it reads what the pass before it wrote into the other AO
/// texture, and its two histories count at 4 bytes per AO texel.
#[test]
fn temporal_precedes_the_bilateral_blur_on_the_grid_and_counts_two_histories() {
    let target = UVec2::new(1281, 721);
    for half in [false, true] {
        for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
            let resolution = match half {
                true => AoResolution::Half,
                false => AoResolution::Full,
            };
            let plain = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
                .with_blur(blur)
                .with_resolution(resolution);
            let temporal = plain.with_temporal(AoTemporal::Accumulate { max_frames: 8 });
            let (before, after) = (
                PassPlan::new(&plain, false),
                PassPlan::new(&temporal, false),
            );
            assert_eq!(before.history_frames(), None);
            assert_eq!(after.history_frames(), Some(8));
            let names = passes(&after);
            let at = names.iter().position(|&p| p == AoPass::Temporal).unwrap();
            // The plain plan with the temporal pass inserted after the AO pass (bilateral) or
            // after the blur (box, none).
            let inserted_at = match blur {
                AoBlur::Bilateral { .. } => 1,
                AoBlur::Box4x4 => 2,
                AoBlur::None => 1,
            };
            assert_eq!(at, inserted_at, "{blur:?}: {names:?}");
            let mut expected = passes(&before);
            expected.insert(inserted_at, AoPass::Temporal);
            assert_eq!(names, expected);
            for planned in after.passes() {
                let after_history = matches!(
                    planned.key,
                    AoPassKey::BlurBilateral {
                        after_history: true,
                        ..
                    }
                );
                assert_eq!(
                    after_history,
                    matches!(
                        planned.pass,
                        AoPass::BlurBilateralX | AoPass::BlurBilateralY
                    ),
                    "{planned:?}"
                );
            }
            let temporal_pass = after.passes()[at];
            assert_eq!(temporal_pass.half_resolution, half);
            assert_eq!(
                temporal_pass.input,
                PassInput::Texture(after.passes()[at - 1].output)
            );
            assert_ne!(
                temporal_pass.input,
                PassInput::Texture(temporal_pass.output)
            );
            if half {
                assert_eq!(names.last(), Some(&AoPass::Upsample));
            } else {
                assert_eq!(after.output(), temporal_pass.output);
            }
            let grid = match half {
                true => 641 * 361,
                false => 1281 * 721,
            };
            // Blur none now needs the scratch texture as the temporal pass's output.
            let scratch = match (blur, half) {
                (AoBlur::None, true) => 641 * 361,
                (AoBlur::None, false) => 1281 * 721,
                _ => 0,
            };
            assert_eq!(
                after.texture_bytes(target, 1),
                before.texture_bytes(target, 1) + scratch + 2 * 4 * grid,
                "{blur:?} half {half}"
            );
        }
    }
}

#[test]
fn the_atlas_holds_every_level_apart() {
    for target in [
        UVec2::ONE,
        UVec2::new(17, 5),
        UVec2::new(1281, 721),
        UVec2::new(3840, 2160),
    ] {
        let (base, atlas) = (depth_pyramid_size(target), depth_pyramid_atlas_size(target));
        // The shader recovers the first level's size from the atlas's.
        assert_eq!(depth_pyramid_base_of_atlas(atlas), base);
        let rects: Vec<_> = (0..DEPTH_PYRAMID_LEVELS)
            .map(|level| depth_pyramid_level_rect(base, level))
            .collect();
        for (level, &(origin, size)) in rects.iter().enumerate() {
            assert_eq!(size, base >> level as u32);
            assert!(
                size.cmpge(UVec2::ONE).all(),
                "{target}: level {level} empty"
            );
            assert!(
                (origin + size).cmple(atlas).all(),
                "{target}: level {level} outside"
            );
            for &(other, other_size) in &rects[..level] {
                let apart =
                    (origin + size).cmple(other).any() || (other + other_size).cmple(origin).any();
                assert!(apart, "{target}: level {level} overlaps");
            }
        }
    }
}

/// Tiles per column strip in the order the AO passes take their tiles (`STRIP_TILES` in
/// pass_bindings.wgsl): the workgroups in flight read a block of depth about this many
/// tiles wide. Strips of 2, 8 and 16 tiles timed within 3 % of each other on lavapipe at
/// 1920x1080; 8 keeps a GPU's thousand-odd workgroups in flight (60-odd tiles) in a
/// near-square block.
const STRIP_TILES: u32 = 8;

/// The texel `surface_pixel_by_layer` (pass_bindings.wgsl) gives invocation `lane` of
/// workgroup `group` in a dispatch of `groups` workgroups.
fn layered_texel(group: UVec2, groups: UVec2, lane: UVec2) -> UVec2 {
    let index = group.y * groups.x + group.x;
    let (layer, tile_index) = (index % 16, index / 16);
    let tiles = groups / 4;
    let strip = tile_index / (STRIP_TILES * tiles.y);
    let in_strip = tile_index % (STRIP_TILES * tiles.y);
    let width = STRIP_TILES.min(tiles.x - strip * STRIP_TILES);
    let tile = UVec2::new(strip * STRIP_TILES + in_strip % width, in_strip / width);
    tile * INTERLEAVED_TILE + lane * 4 + UVec2::new(layer % 4, layer / 4)
}

/// The numbers the plan and the shaders share are the plan's: the strip width, the workgroup
/// and tile sizes, the pyramid's levels and mip selection, and every compute shader's
/// `@workgroup_size`. Bug caught: one side changed alone (a dispatch sized for another
/// workgroup leaves texels unwritten; a pyramid level the shader reads that the plan never
/// allocated).
#[test]
fn shared_numbers_are_the_plans() {
    let source = include_str!("../shaders/pass_bindings.wgsl");
    let lines = [
        format!("const STRIP_TILES: u32 = {STRIP_TILES}u;"),
        format!("const WORKGROUP_SIZE: u32 = {WORKGROUP_SIZE}u;"),
        format!("const INTERLEAVED_TILE: u32 = {INTERLEAVED_TILE}u;"),
        format!("const DEPTH_PYRAMID_LEVELS: i32 = {DEPTH_PYRAMID_LEVELS};"),
        format!("const DEPTH_MIP_OFFSET: f32 = {DEPTH_MIP_OFFSET};"),
        format!("const PYRAMID_DISTANCE: f32 = {PYRAMID_DISTANCE:.2};"),
    ];
    for line in lines {
        assert!(source.contains(&line), "pass_bindings.wgsl lacks `{line}`");
    }
    assert!((PYRAMID_DISTANCE - (1.0 + DEPTH_MIP_OFFSET).exp2()).abs() < 0.005);
    let shaders = [
        include_str!("../shaders/ssao.wgsl"),
        include_str!("../shaders/hbao.wgsl"),
        include_str!("../shaders/blur_box.wgsl"),
        include_str!("../shaders/blur_bilateral.wgsl"),
        include_str!("../shaders/upsample.wgsl"),
        include_str!("../shaders/temporal.wgsl"),
        include_str!("../shaders/depth_pyramid.wgsl"),
        include_str!("../shaders/floor.wgsl"),
        include_str!("../shaders/copy_to_image.wgsl"),
    ];
    let wanted = format!("@workgroup_size({WORKGROUP_SIZE}, {WORKGROUP_SIZE}, 1)");
    for shader in shaders {
        let sizes: Vec<&str> = shader
            .lines()
            .filter(|l| l.contains("@workgroup_size"))
            .collect();
        assert!(
            !sizes.is_empty() && sizes.iter().all(|l| l.contains(&wanted)),
            "{sizes:?}: not {wanted}"
        );
    }
}

#[test]
fn layered_dispatch_reaches_every_texel_once() {
    let hbao = AoPassKey::Hbao {
        estimator: crate::HbaoEstimator::Cosine,
        directions: 4,
        steps: 4,
        prepass_normals: false,
        depth_pyramid: false,
        thickness: ThicknessSource::Infinite,
    };
    // Sizes round, odd and below, at and above whole tiles, one strip and several with a
    // narrower last one (300: 10 tiles, 960: 30).
    for size in [
        (1, 1),
        (7, 3),
        (31, 33),
        (32, 32),
        (33, 65),
        (100, 17),
        (300, 100),
        (960, 540),
    ] {
        let size = UVec2::from(size);
        let groups = workgroups(hbao, size);
        let mut hits = vec![0u32; (size.x * size.y) as usize];
        for group in (0..groups.y).flat_map(|y| (0..groups.x).map(move |x| UVec2::new(x, y))) {
            for lane in (0..8).flat_map(|y| (0..8).map(move |x| UVec2::new(x, y))) {
                let texel = layered_texel(group, groups, lane);
                if texel.cmplt(size).all() {
                    hits[(texel.y * size.x + texel.x) as usize] += 1;
                }
            }
        }
        assert!(
            hits.iter().all(|&h| h == 1),
            "{size}: a texel missed or repeated"
        );
    }
    // By linear index: a tile's 16 layers in a row, then the next tile across the strip,
    // and after `STRIP_TILES` tiles the strip's next row (960x540: 120x68 workgroups).
    let groups = workgroups(hbao, UVec2::new(960, 540));
    let tile_of = |index: u32| {
        let group = UVec2::new(index % groups.x, index / groups.x);
        layered_texel(group, groups, UVec2::ZERO) / INTERLEAVED_TILE
    };
    assert!((0..16).all(|i| tile_of(i) == UVec2::ZERO));
    assert_eq!(tile_of(16), UVec2::new(1, 0));
    assert_eq!(tile_of(16 * STRIP_TILES), UVec2::new(0, 1));
    assert_eq!(tile_of(16 * STRIP_TILES * 17), UVec2::new(STRIP_TILES, 0));
    // A workgroup's invocations share a layer: their texels agree modulo 4.
    let lanes: Vec<UVec2> = (0..8)
        .map(|x| layered_texel(UVec2::new(5, 2), groups, UVec2::new(x, x / 2)))
        .collect();
    assert!(lanes.iter().all(|t| *t % 4 == lanes[0] % 4));
    assert_eq!(
        workgroups(AoPassKey::BlurBox, UVec2::new(33, 8)),
        UVec2::new(5, 1)
    );
}
