//! All three algorithms and both blurs on analytic scenes: what must hold for each.

use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoResolution, HbaoSettings, NormalSource,
    SsaoPlusSettings, SsaoSettings,
};

use bevy::prelude::Vec3;

use crate::harness::{Frame, Harness, Region};
use crate::scenes::{self, CREASE_SIZE, EDGE_SIZE, FLOOR_SIZE, GAP_SIZE, GRAZING_SIZE};
use crate::ssao_model::{Aabb, bilateral_blur, box_blur, depth_image, half_grid, upsample};

/// SSAO+ and HBAO with each normal source: the algorithms that must leave open floor alone.
fn hemisphere_algorithms() -> Vec<(&'static str, AoAlgorithm)> {
    let ssao_plus = |normals| {
        AoAlgorithm::SsaoPlus(SsaoPlusSettings {
            normals,
            ..SsaoPlusSettings::default()
        })
    };
    let hbao = |normals| {
        AoAlgorithm::Hbao(HbaoSettings {
            normals,
            ..HbaoSettings::default().with_counts(8, 12)
        })
    };
    vec![
        ("ssao+ prepass normals", ssao_plus(NormalSource::Prepass)),
        (
            "ssao+ normals from depth",
            ssao_plus(NormalSource::FromDepth),
        ),
        ("hbao normals from depth", hbao(NormalSource::FromDepth)),
        ("hbao prepass normals", hbao(NormalSource::Prepass)),
    ]
}

fn all_algorithms() -> Vec<(&'static str, AoAlgorithm)> {
    let mut all = vec![("ssao", AoAlgorithm::Ssao(SsaoSettings::default()))];
    all.extend(hemisphere_algorithms());
    all
}

fn unblurred(algorithm: AoAlgorithm) -> AmbientOcclusion {
    AmbientOcclusion {
        algorithm,
        blur: AoBlur::None,
        resolution: AoResolution::Full,
        ..Default::default()
    }
}

fn variance(frame: &Frame, region: Region) -> f32 {
    let mean = frame.ao_mean(region);
    let pixels = region.pixels();
    pixels
        .iter()
        .map(|&(x, y)| (frame.ao_at(x, y) - mean).powi(2))
        .sum::<f32>()
        / pixels.len() as f32
}

/// Every SSAO+ sample lies above a flat open floor and every HBAO horizon is level with it, so
/// both must read 1 there; only depth-buffer pixelation can occlude (a sample is compared with
/// the depth at the centre of the pixel it lands in). The bound 0.95 allows one sample in
/// twenty to be lost to that, seen head-on and at 5 to 10 degrees, where it is worst.
#[test]
fn open_floor_is_unoccluded_for_ssao_plus_and_hbao_head_on_and_grazing() {
    let mut head_on = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, scenes::open_floor_scene);
    let centre = Region::new(8, 8, FLOOR_SIZE.0 - 8, FLOOR_SIZE.1 - 8);
    let mut failures = Vec::new();
    for (name, algorithm) in hemisphere_algorithms() {
        head_on.camera_mut().insert(unblurred(algorithm));
        let mean = head_on.render(4).ao_mean(centre);
        if mean <= 0.95 {
            failures.push(format!("{name} head-on: {mean}"));
        }
    }
    drop(head_on);
    let mut grazing = Harness::new(GRAZING_SIZE.0, GRAZING_SIZE.1, scenes::grazing_floor_scene);
    let floor = scenes::grazing_floor_region();
    for (name, algorithm) in hemisphere_algorithms() {
        grazing.camera_mut().insert(unblurred(algorithm));
        let frame = grazing.render(4);
        let mean = frame.ao_mean(floor);
        // Banding shows as rows darker than the rest: check the worst row too.
        let worst_row = (floor.y0..floor.y1)
            .map(|y| frame.ao_mean(Region::new(floor.x0, y, floor.x1, y + 1)))
            .fold(1.0, f32::min);
        if mean <= 0.95 || worst_row <= 0.9 {
            failures.push(format!(
                "{name} grazing: mean {mean}, worst row {worst_row}"
            ));
        }
    }
    assert!(failures.is_empty(), "occluded open floor: {failures:#?}");
}

/// A crease is darker than open floor for every algorithm. For SSAO+ and HBAO open floor is
/// about 1 and the foot of a wall has a quarter of its hemisphere blocked, so the margin is
/// large; SSAO's centre-weighted kernel gives a smaller one (see the SSAO tests).
#[test]
fn crease_is_darker_than_open_floor_for_every_algorithm() {
    let mut harness = Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let regions = scenes::crease_regions();
    for (name, algorithm) in all_algorithms() {
        harness.camera_mut().insert(unblurred(algorithm));
        let frame = harness.render(4);
        let (crease, open) = (
            frame.ao_mean(regions.crease),
            frame.ao_mean(regions.open_floor),
        );
        let margin = if name == "ssao" { 0.08 } else { 0.15 };
        assert!(
            crease < open - margin,
            "{name}: crease {crease} vs open floor {open}"
        );
        assert!(
            frame
                .ao
                .iter()
                .all(|v| v.is_finite() && (0.0..=1.0).contains(v))
        );
        for (x, y) in regions.sky.pixels() {
            assert_eq!(frame.ao_at(x, y), 1.0, "{name}: sky pixel ({x}, {y})");
        }
    }
}

/// The narrower the gap between a cube and a wall, the darker the floor in it, for every
/// algorithm (the same algorithm, scene and camera each time; only the gap changes).
#[test]
fn ao_in_the_gap_decreases_as_a_box_approaches_a_wall() {
    const GAPS: [f32; 4] = [0.8, 0.4, 0.2, 0.1];
    let mut means: Vec<(&str, Vec<f32>)> = all_algorithms()
        .into_iter()
        .map(|(n, _)| (n, Vec::new()))
        .collect();
    for gap in GAPS {
        let mut harness = Harness::new(GAP_SIZE.0, GAP_SIZE.1, |world, camera| {
            scenes::box_near_wall_scene(world, camera, gap);
        });
        for ((_, algorithm), (_, series)) in all_algorithms().into_iter().zip(&mut means) {
            harness.camera_mut().insert(unblurred(algorithm));
            series.push(harness.render(4).ao_mean(scenes::gap_region(gap)));
        }
    }
    for (name, series) in &means {
        assert!(
            series.windows(2).all(|w| w[1] < w[0]),
            "{name}: AO in gaps {GAPS:?} = {series:?} is not decreasing"
        );
    }
}

/// On a flat floor the raw AO is the 4x4 noise tile; the box blur averages exactly one tile,
/// so its variance must collapse (below a tenth), and the bilateral blur, which is Gaussian
/// over a 9-pixel window on a surface of nearly equal depth, must at least halve it.
#[test]
fn blurs_reduce_the_variance_of_ao_on_a_flat_floor() {
    let mut harness = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, |world, camera| {
        scenes::open_floor_scene(world, camera);
    });
    let centre = Region::new(8, 8, FLOOR_SIZE.0 - 8, FLOOR_SIZE.1 - 8);
    let ssao = AmbientOcclusion::ssao(SsaoSettings {
        kernel_size: 16,
        ..SsaoSettings::default()
    });
    let mut variances = Vec::new();
    for blur in [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()] {
        harness.camera_mut().insert(ssao.with_blur(blur));
        variances.push(variance(&harness.render(4), centre));
    }
    let [raw, boxed, bilateral] = variances[..] else {
        unreachable!()
    };
    assert!(raw > 1.0e-3, "the raw AO has no noise to remove: {raw}");
    assert!(boxed < 0.1 * raw, "box blur variance {boxed} vs raw {raw}");
    assert!(
        bilateral < 0.5 * raw,
        "bilateral variance {bilateral} vs raw {raw}"
    );
}

/// Both blurs equal their CPU twins applied to the GPU's own unblurred AO, and the bilateral
/// blur does not carry AO across a 7.5 m depth edge: within 6 pixels of the edge it equals a
/// blur that only ever sees one side. The box blur, which is not depth-aware, must show the
/// bleed there (so the measurement can see one). Tolerances: half-float storage of AO (about
/// 5e-4 per value) accumulated over one or two passes. Pixels straddling a silhouette, where
/// the CPU's ray casts and the GPU's rasteriser may pick different surfaces, are left out.
#[test]
fn blurs_match_their_cpu_twins_and_the_bilateral_blur_keeps_depth_edges() {
    let (w, h) = EDGE_SIZE;
    let mut harness = Harness::new(w, h, scenes::edge_scene);
    let ssao = AmbientOcclusion::ssao(SsaoSettings::default());
    let mut render = |blur| {
        harness.camera_mut().insert(ssao.with_blur(blur));
        harness.render(4).ao
    };
    let raw = render(AoBlur::None);
    let boxed = render(AoBlur::Box4x4);
    let bilateral = render(AoBlur::bilateral());

    let camera = scenes::edge_camera();
    let solids: Vec<Aabb> = scenes::EDGE_BOXES
        .iter()
        .map(|&(c, s)| Aabb::from_center_size(c, s))
        .collect();
    let depth = depth_image(&camera, &solids);
    // Ray casts and rasterisation may disagree on pixels that straddle a silhouette; compare
    // the rest: pixels whose blur footprint (4 pixels each way for the bilateral blur's two
    // passes) lies on one surface.
    const FOOTPRINT: i32 = 4;
    // Pillar (4.5 to 5.5 m) or wall (12 m).
    let near = |d: Option<f32>| d.is_some_and(|d| d < 8.0);
    let interior: Vec<usize> = (0..depth.len())
        .filter(|&i| {
            let (x, y) = ((i % w as usize) as i32, (i / w as usize) as i32);
            let d = depth[i];
            (-FOOTPRINT..=FOOTPRINT).all(|dy| {
                (-FOOTPRINT..=FOOTPRINT).all(|dx| {
                    let (px, py) = (x + dx, y + dy);
                    px < 0 || py < 0 || px >= w as i32 || py >= h as i32 || {
                        near(depth[(py * w as i32 + px) as usize]) == near(d)
                    }
                })
            })
        })
        .collect();
    assert!(
        interior.len() > depth.len() * 3 / 4,
        "too few interior pixels: {} of {}",
        interior.len(),
        depth.len()
    );
    let max_error = |a: &[f32], b: &[f32]| {
        interior
            .iter()
            .map(|&i| (a[i] - b[i]).abs())
            .fold(0.0, f32::max)
    };
    let cpu_box = box_blur(&raw, &depth, w, h);
    let cpu_bilateral = bilateral_blur(&raw, &depth, w, h, 4, 40.0);
    assert!(
        max_error(&boxed, &cpu_box) < 2e-3,
        "box blur differs from its twin"
    );
    assert!(
        max_error(&bilateral, &cpu_bilateral) < 3e-3,
        "bilateral blur differs from its twin"
    );

    // The same blurs, fed only with the pixels on the pixel's own side of the edge.
    let one_sided = |blur: &dyn Fn(&[f32]) -> Vec<f32>, pixel: usize| -> f32 {
        let side = near(depth[pixel]);
        // Replace the other side by this side's mean, then blur: any difference to the real
        // blur at `pixel` is what crossed the edge.
        let same: Vec<f32> = raw
            .iter()
            .zip(&depth)
            .filter(|&(_, &d)| near(d) == side)
            .map(|(&v, _)| v)
            .collect();
        let mean = same.iter().sum::<f32>() / same.len() as f32;
        let masked: Vec<f32> = raw
            .iter()
            .zip(&depth)
            .map(|(&v, &d)| if near(d) == side { v } else { mean })
            .collect();
        blur(&masked)[pixel]
    };
    let edge_x = camera.project(Vec3::new(0.0, 1.5, -2.5)).x.round() as i32;
    let row = (h / 2) as usize;
    let bleed = |gpu: &[f32], blur: &dyn Fn(&[f32]) -> Vec<f32>| -> f32 {
        (-6..6)
            .map(|dx| row * w as usize + (edge_x + dx) as usize)
            .map(|pixel| (gpu[pixel] - one_sided(blur, pixel)).abs())
            .fold(0.0, f32::max)
    };
    let bilateral_bleed = bleed(&bilateral, &|ao| bilateral_blur(ao, &depth, w, h, 4, 40.0));
    let box_bleed = bleed(&boxed, &|ao| box_blur(ao, &depth, w, h));
    assert!(
        bilateral_bleed < 3e-3,
        "bilateral blur bleeds {bilateral_bleed} across the edge"
    );
    assert!(
        box_bleed > 0.02,
        "box blur shows no bleed ({box_bleed}): the test is blind"
    );
}

/// Half resolution. Texel g of the half grid takes pixel 2g, and the upsample passes it through
/// unchanged there (bilinear weight 1, depth difference 0), so the half-resolution AO and its
/// blurs are read back at the even pixels. Every blur must equal its CPU twin on the half grid,
/// and every pixel the CPU twin of the upsample of those texels (depths from the GPU's own
/// prepass, so silhouettes agree). SSAO with 4 samples takes one of five values per texel, so a
/// depth-blind upsample or blur visibly mixes the pillar's (5 m) and the wall's (12 m) noise:
/// checked, so the twins' agreement is not that of two functions that ignore depth.
#[test]
fn half_resolution_blurs_and_upsample_match_their_cpu_twins_and_keep_depth_edges() {
    let (w, h) = EDGE_SIZE;
    let (gw, gh) = (w.div_ceil(2), h.div_ceil(2));
    let mut harness = Harness::new(w, h, scenes::edge_scene);
    let ssao = AmbientOcclusion::ssao(SsaoSettings {
        kernel_size: 4,
        ..SsaoSettings::default()
    })
    .with_resolution(AoResolution::Half);
    let mut render = |blur| {
        harness.camera_mut().insert(ssao.with_blur(blur));
        harness.render(4)
    };
    let frames = [
        render(AoBlur::None),
        render(AoBlur::Box4x4),
        render(AoBlur::bilateral()),
    ];
    let depth: Vec<Option<f32>> = frames[0]
        .depth
        .iter()
        .map(|&d| (d > 0.0).then_some(d))
        .collect();
    let half_depth = half_grid(&depth, w, h);
    let texels: Vec<Vec<f32>> = frames.iter().map(|f| half_grid(&f.ao, w, h)).collect();
    let max_error = crate::harness::max_abs_difference;
    // R16Float AO: 2^-11 relative per stored value, through up to three passes.
    const TOLERANCE: f32 = 3e-3;
    for (frame, half) in frames.iter().zip(&texels) {
        let cpu = upsample(half, &depth, w, h, 20.0);
        let error = max_error(&frame.ao, &cpu);
        assert!(
            error < TOLERANCE,
            "upsample differs from its twin by {error}"
        );
    }
    let blind = max_error(&frames[0].ao, &upsample(&texels[0], &depth, w, h, 0.0));
    println!("raw AO: a depth-blind upsample differs by {blind:.4}");
    assert!(
        blind > 0.05,
        "a depth-blind upsample agrees ({blind}): the test is blind"
    );
    let cpu_box = box_blur(&texels[0], &half_depth, gw, gh);
    let error = max_error(&texels[1], &cpu_box);
    assert!(
        error < TOLERANCE,
        "half-resolution box blur differs by {error}"
    );
    // The default radius of 4 pixels is 2 half-resolution texels.
    let cpu_bilateral = bilateral_blur(&texels[0], &half_depth, gw, gh, 2, 40.0);
    let error = max_error(&texels[2], &cpu_bilateral);
    assert!(
        error < TOLERANCE,
        "half-resolution bilateral blur differs by {error}"
    );
    println!("half-resolution bilateral blur: twin {error:.4}");
    let blind = max_error(
        &texels[2],
        &bilateral_blur(&texels[0], &half_depth, gw, gh, 2, 0.0),
    );
    assert!(
        blind > 0.05,
        "a depth-blind blur agrees ({blind}): the test is blind"
    );
}

/// Half resolution against full on the crease, HBAO's cosine estimator with the bilateral blur
/// at 0.5 m. The open floor (beyond the radius of the wall) must stay exactly 1: the upsample
/// blends only ones there. In the crease the half-resolution texel a pixel reads lies at most
/// one pixel away in each axis, so the crease's mean may differ from full resolution's by at
/// most the mean change of the full-resolution AO over one pixel in each axis, plus 0.01 for
/// the different noise residue (the same 4x4 tile spread over twice the pixels).
#[test]
fn half_resolution_keeps_the_crease_and_the_open_floor() {
    let (w, h) = CREASE_SIZE;
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    });
    let regions = scenes::crease_regions();
    let hbao = AmbientOcclusion::hbao(HbaoSettings {
        radius: 0.5,
        ..HbaoSettings::default().with_counts(8, 12)
    })
    .with_resolution(AoResolution::Full);
    harness.camera_mut().insert(hbao);
    let full = harness.render(4);
    harness
        .camera_mut()
        .insert(hbao.with_resolution(AoResolution::Half));
    let half = harness.render(4);

    let open: Vec<f32> = regions
        .open_floor
        .pixels()
        .iter()
        .map(|&(x, y)| half.ao_at(x, y))
        .filter(|&v| v != 1.0)
        .collect();
    assert!(
        open.is_empty(),
        "open floor below 1 at half resolution: {open:?}"
    );

    let crease = regions.crease.pixels();
    let slope: f32 = crease
        .iter()
        .map(|&(x, y)| {
            (full.ao_at(x + 1, y) - full.ao_at(x, y)).abs()
                + (full.ao_at(x, y + 1) - full.ao_at(x, y)).abs()
        })
        .sum::<f32>()
        / crease.len() as f32;
    let tolerance = slope + 0.01;
    let (full_mean, half_mean) = (full.ao_mean(regions.crease), half.ao_mean(regions.crease));
    println!("crease: full {full_mean:.4}, half {half_mean:.4}, tolerance {tolerance:.4}");
    assert!(full_mean < 0.8, "no crease to compare ({full_mean})");
    assert!(
        (half_mean - full_mean).abs() <= tolerance,
        "crease at half resolution {half_mean} against {full_mean} at full (tolerance {tolerance})"
    );
}

/// The bilateral blur's depth weights are relative to the pixel's depth, so a floor seen at one
/// angle is blurred alike near and far. The grazing floor (3 to 9 m away, seen at 3 to 10
/// degrees) changes depth by 3.5 % to 11 % per pixel: at the default sharpness 40 a
/// neighbouring row 3.5 % away weighs exp2(-1.96) = 0.26, where a per-metre 40 (10 cm at 3 m)
/// gave 1e-5. Along a row the floor's depth is constant, so only the vertical pass tells the
/// two apart: the blur of 4-sample SSAO's noise (one of five values per pixel) must match its
/// relative CPU twin there (the per-metre weights differed from it by 0.047) and cut the
/// noise's variance by a third at least.
#[test]
fn bilateral_blur_smooths_a_slanted_floor_far_from_the_camera() {
    let (w, h) = GRAZING_SIZE;
    let mut harness = Harness::new(w, h, scenes::grazing_floor_scene);
    let region = scenes::grazing_floor_region();
    let ssao = AmbientOcclusion::ssao(SsaoSettings {
        kernel_size: 4,
        ..SsaoSettings::default()
    });
    harness.camera_mut().insert(ssao.with_blur(AoBlur::None));
    let raw = harness.render(4);
    harness
        .camera_mut()
        .insert(ssao.with_blur(AoBlur::bilateral()));
    let blurred = harness.render(4);
    let depth: Vec<Option<f32>> = raw.depth.iter().map(|&d| (d > 0.0).then_some(d)).collect();
    let cpu = bilateral_blur(&raw.ao, &depth, w, h, 4, 40.0);
    let twin_error = region
        .pixels()
        .iter()
        .map(|&(x, y)| (blurred.ao_at(x, y) - cpu[(y * w + x) as usize]).abs())
        .fold(0.0, f32::max);
    let (before, after) = (variance(&raw, region), variance(&blurred, region));
    println!("grazing floor: variance {before:.5} raw, {after:.5} blurred, twin {twin_error:.4}");
    assert!(
        twin_error < 3e-3,
        "bilateral blur differs from its twin by {twin_error}"
    );
    assert!(before > 1e-2, "no noise to blur ({before})");
    assert!(
        after * 1.5 < before,
        "the blur left the noise of a slanted floor: variance {before} to {after}"
    );
}

/// The mean of the non-zero values (surface depths), 0 when there are none: the pyramid's
/// reduction, as `depth_pyramid.wgsl` defines it.
fn mean_of_surfaces(values: impl IntoIterator<Item = f32>) -> f32 {
    let (sum, count) = values
        .into_iter()
        .filter(|&v| v > 0.0)
        .fold((0.0, 0), |(sum, count), v| (sum + v, count + 1));
    if count == 0 { 0.0 } else { sum / count as f32 }
}

/// The depth pyramid HBAO reads, read back after a frame of the crease scene, rolled, at an odd
/// size (203 x 117: blocks cut by the image's edges and by sky silhouettes):
/// level 0 holds, per 2x2 block, the mean linear depth of its surface pixels (the frame's depth
/// copy), every next level the mean of the non-zero texels below it, 0 where no surface is, to
/// float rounding (relative 1e-5 for the sums and the two linearisations of depth, the copy's
/// through the inverse projection, the pyramid's through the depth row). The levels have the sizes the plan
/// allocates (half the target, halved per level). The nearest depth instead of the mean, a block
/// shifted by a pixel, or sky counted as depth 0 in the mean all fail. Cameras without
/// `depth_pyramid` build none.
#[test]
fn depth_pyramid_levels_are_the_means_of_the_level_below() {
    let (w, h) = (203u32, 117u32);
    let mut harness = Harness::new(w, h, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
        // Rolled by 10 degrees: the floor's far edge and the wall's top cut blocks diagonally.
        let mut transform = scenes::crease_camera().transform;
        transform.rotate_local_z(10f32.to_radians());
        world.entity_mut(camera).insert(transform);
    });
    let hbao = AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
        .with_resolution(AoResolution::Full)
        .with_depth_pyramid(true);
    harness.camera_mut().insert(hbao.with_blur(AoBlur::None));
    let frame = harness.render(4);
    let levels = harness
        .depth_pyramid()
        .expect("HBAO with the pyramid builds it");
    let sizes: Vec<(u32, u32)> = levels.iter().map(|&(lw, lh, _)| (lw, lh)).collect();
    assert_eq!(sizes, [(102, 59), (51, 29), (25, 14), (12, 7)]);
    let close = |gpu: f32, cpu: f32| (gpu - cpu).abs() <= cpu * 1.0e-5;
    let mut failures = Vec::new();
    let (mut mixed, mut sky) = (0, 0);
    let (lw, lh, level_0) = &levels[0];
    for ty in 0..*lh {
        for tx in 0..*lw {
            let block: Vec<f32> = [(0, 0), (1, 0), (0, 1), (1, 1)]
                .iter()
                .map(|&(dx, dy)| (2 * tx + dx, 2 * ty + dy))
                .filter(|&(x, y)| x < w && y < h)
                .map(|(x, y)| frame.depth[(y * w + x) as usize])
                .collect();
            let surfaces = block.iter().filter(|&&d| d > 0.0).count();
            mixed += usize::from(surfaces > 0 && surfaces < block.len());
            sky += usize::from(surfaces == 0);
            let (gpu, cpu) = (level_0[(ty * lw + tx) as usize], mean_of_surfaces(block));
            if !close(gpu, cpu) {
                failures.push(format!("level 0 ({tx}, {ty}): {gpu} vs {cpu}"));
            }
        }
    }
    for pair in levels.windows(2) {
        let ((bw, _, below), (lw, lh, level)) = (&pair[0], &pair[1]);
        for ty in 0..*lh {
            for tx in 0..*lw {
                let children = [(0, 0), (1, 0), (0, 1), (1, 1)]
                    .map(|(dx, dy)| below[((2 * ty + dy) * bw + 2 * tx + dx) as usize]);
                let (gpu, cpu) = (level[(ty * lw + tx) as usize], mean_of_surfaces(children));
                if !close(gpu, cpu) {
                    failures.push(format!("{lw}x{lh} ({tx}, {ty}): {gpu} vs {cpu}"));
                }
            }
        }
    }
    println!("level-0 blocks: {mixed} half sky, {sky} all sky");
    assert!(mixed >= 20 && sky >= 100, "{mixed} mixed, {sky} sky blocks");
    let shown = &failures[..failures.len().min(12)];
    assert!(
        failures.is_empty(),
        "{} texels off: {shown:#?}",
        failures.len()
    );

    for (name, settings) in [
        ("ssao", AmbientOcclusion::ssao(SsaoSettings::default())),
        (
            "hbao",
            AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
                .with_resolution(AoResolution::Full),
        ),
    ] {
        harness.camera_mut().insert(settings);
        harness.render(2);
        assert!(
            harness.depth_pyramid().is_none(),
            "{name} builds no pyramid"
        );
    }
}
