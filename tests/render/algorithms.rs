//! All three algorithms and both blurs on analytic scenes: what must hold for each.

use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, HbaoSettings, NormalSource, SsaoPlusSettings,
    SsaoSettings,
};

use bevy::prelude::Vec3;

use crate::harness::{Frame, Harness, Region};
use crate::scenes::{self, CREASE_SIZE, EDGE_SIZE, FLOOR_SIZE, GAP_SIZE, GRAZING_SIZE};
use crate::ssao_model::{Aabb, bilateral_blur, box_blur, depth_image};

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
            ..HbaoSettings::default()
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
