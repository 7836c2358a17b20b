//! Absolute values of every hemisphere estimator: HBAO's cosine estimator against the analytic
//! visibility of a floor beside a wall, its horizon estimator against its own integral, gl_ssao
//! HBAO and SSAO+ against CPU twins of their shaders, and open floors exactly 1. "AO = 1
//! everywhere" fails every test here but the last, and the last fails any darkening at all.

use bevy::prelude::*;
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoResolution, AoThickness, HbaoEstimator, HbaoSettings,
    NormalSource, SsaoPlusSettings,
};

use crate::harness::{Frame, Harness};
use crate::hbao_model::{DepthPyramid, Sampling, predicted_hbao};
use crate::scenes::{self, CREASE_SIZE, FLOOR_SIZE, GRAZING_SIZE};
use crate::ssao_model::{box_blur, crease_solids, depth_image, first_hit, predicted_ssao_plus};

/// The radius of every test here (the report's).
pub(crate) const RADIUS: f32 = 0.5;
/// Distances from the wall as fractions c = d / R of the radius, 0.1 to 1.2 (beyond 1 nothing
/// occludes).
const WALL_DISTANCES: [f32; 5] = [0.1, 0.3, 0.6, 0.9, 1.2];
/// Half-width of the band of floor pixels around each distance, as a fraction of R.
const BAND: f32 = 0.03;

/// Cosine-weighted visibility within R of a floor point at c = d / R from an infinite wall.
pub(crate) fn wall_visibility(c: f32) -> f32 {
    let c = c.min(1.0);
    1.0 - (c.acos() - c * (1.0 - c * c).sqrt()) / std::f32::consts::PI
}

/// Per crease-scene pixel with |x| < 0.6 (away from the wall's ends and the screen edges):
/// its distance from the other plane of the crease as c = d / R, and whether it is floor. The
/// wall's face sees the floor as the floor sees the wall, so both have the same analytic value.
fn crease_distances() -> Vec<Option<(f32, bool)>> {
    let camera = scenes::crease_camera();
    let boxes = crease_solids();
    let eye = camera.transform.translation;
    (0..camera.height)
        .flat_map(|y| (0..camera.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let ray = camera.pixel_ray(x, y);
            let p = eye + ray * first_hit(&boxes, eye, ray)?;
            if p.x.abs() >= 0.6 {
                return None;
            }
            if p.y.abs() < 1e-3 {
                Some(((p.z + 2.0) / RADIUS, true))
            } else if (p.z + 2.0).abs() < 1e-3 {
                Some((p.y / RADIUS, false))
            } else {
                None
            }
        })
        .collect()
}

/// Per crease-scene pixel: its distance from the wall as c = d / R, where it is floor with
/// |x| < 0.6, else `None`.
pub(crate) fn wall_distances() -> Vec<Option<f32>> {
    crease_distances()
        .into_iter()
        .map(|d| d.filter(|(_, floor)| *floor).map(|(c, _)| c))
        .collect()
}

/// The pixels of the band around each of [`WALL_DISTANCES`].
fn bands(distances: &[Option<f32>]) -> Vec<(f32, Vec<usize>)> {
    WALL_DISTANCES
        .iter()
        .map(|&c| {
            let pixels: Vec<usize> = (0..distances.len())
                .filter(|&i| distances[i].is_some_and(|d| (d - c).abs() <= BAND))
                .collect();
            assert!(pixels.len() >= 40, "band c = {c}: {} pixels", pixels.len());
            (c, pixels)
        })
        .collect()
}

fn mean(values: &[f32], pixels: &[usize]) -> f32 {
    pixels.iter().map(|&i| values[i]).sum::<f32>() / pixels.len() as f32
}

pub(crate) fn crease_harness() -> Harness {
    Harness::new(CREASE_SIZE.0, CREASE_SIZE.1, |world, camera| {
        scenes::crease_scene(world, camera, 1500.0, 0.0);
    })
}

fn dense_hbao(estimator: HbaoEstimator) -> HbaoSettings {
    HbaoSettings {
        estimator,
        directions: 16,
        steps: 16,
        radius: RADIUS,
        ..HbaoSettings::default().with_counts(8, 12)
    }
}

/// The mean of the CPU model's continuum (64 slices, 400 steps, exact sub-pixel positions) over
/// some crease-floor pixels.
fn continuum_mean(settings: &HbaoSettings, pixels: &[usize]) -> f32 {
    let camera = scenes::crease_camera();
    let boxes = crease_solids();
    let sampling = Sampling::Continuum {
        slices: 64,
        steps: 400,
    };
    pixels
        .iter()
        .map(|&i| {
            let (x, y) = (i as u32 % camera.width, i as u32 / camera.width);
            predicted_hbao(&camera, &boxes, settings, Vec3::Y, (x, y), sampling, None).unwrap()
        })
        .sum::<f32>()
        / pixels.len() as f32
}

/// The cosine estimator computes the reference's quantity: on the crease floor, at five
/// distances from the wall, its box-blurred output equals the analytic visibility box-blurred
/// the same way (the blur averages the tile's 16 slice rotations and is linear, so blurring both
/// keeps the comparison exact), within 0.03. The budget: 8 slices x 16 rotations leave a slice-
/// angle error under 0.005; 16 quadratically spaced steps find the horizon short of R by up to
/// one step (about 0.1 R near R), an arc error up to 0.02 at the band nearest the wall's reach;
/// depth-buffer pixelation adds under 0.005. A missing factor in the arc integral, the wrong
/// sign of the projected normal's angle, or "AO = 1" (off by 0.37 at c = 0.1) all fail.
///
/// The visibility bitmask of a finite thickness must give the same here, within the same
/// budget plus its quantisation (each arc's ends rounded to 1/32 of a slice, unbiased, 0.002
/// after the blur's 16 pixels): the 1 m deep wall is thicker than the radius, and the floor has
/// no back face, so 0.25 m, back faces and infinite thickness all see the same solid. Caught:
/// directions below the tangent plane mapped back into the hemisphere (c = 0.1 at 0.466).
#[test]
fn cosine_hbao_matches_the_analytic_visibility_beside_a_wall() {
    let mut harness = crease_harness();
    let distances = wall_distances();
    // Floor and wall pixels both enter the blur windows near the crease.
    let analytic: Vec<f32> = crease_distances()
        .iter()
        .map(|d| d.map_or(1.0, |(c, _)| wall_visibility(c)))
        .collect();
    let depth = depth_image(&scenes::crease_camera(), &crease_solids());
    let analytic = box_blur(&analytic, &depth, CREASE_SIZE.0, CREASE_SIZE.1);
    let mut failures = Vec::new();
    let cases = [
        (NormalSource::FromDepth, AoThickness::Infinite),
        (NormalSource::Prepass, AoThickness::Infinite),
        (NormalSource::FromDepth, AoThickness::Constant(0.25)),
        (NormalSource::Prepass, AoThickness::back_faces()),
    ];
    for (normals, thickness) in cases {
        let settings = HbaoSettings {
            normals,
            ..dense_hbao(HbaoEstimator::Cosine)
        };
        let settings = AmbientOcclusion::hbao(settings)
            .with_resolution(AoResolution::Full)
            .with_blur(AoBlur::Box4x4)
            .with_thickness(thickness);
        harness.camera_mut().insert(settings);
        let frame = harness.render(4);
        let case = format!("{normals:?} {}", thickness.name());
        for (c, pixels) in bands(&distances) {
            let (gpu, expected) = (mean(&frame.ao, &pixels), mean(&analytic, &pixels));
            println!("cosine {case} c = {c}: gpu {gpu:.4}, analytic {expected:.4}");
            if (gpu - expected).abs() > 0.03 {
                failures.push(format!("{case} c = {c}: {gpu} vs {expected}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The CPU model's continuum limit of the cosine estimator is the analytic formula (within
/// 0.01: 64 slices and 400 steps, sub-pixel positions): checks the model that the other tests
/// trust, with no GPU involved.
#[test]
fn hbao_model_continuum_of_the_cosine_estimator_is_the_analytic_formula() {
    let distances = wall_distances();
    let settings = dense_hbao(HbaoEstimator::Cosine);
    for (c, pixels) in bands(&distances) {
        let some: Vec<usize> = pixels.iter().copied().step_by(pixels.len() / 8).collect();
        let model = continuum_mean(&settings, &some);
        let expected = some
            .iter()
            .map(|&i| wall_visibility(distances[i].unwrap()))
            .sum::<f32>()
            / some.len() as f32;
        assert!(
            (model - expected).abs() < 0.01,
            "c = {c}: model {model}, analytic {expected}"
        );
    }
}

/// The horizon estimator (the seed's formula) against its own integral on exact geometry (the
/// model's continuum: 64 slices, 400 steps), within 0.03 at five distances from the wall; the
/// budget as for the cosine estimator. Dropping the falloff weight, or accumulating the
/// elevation instead of its rises, fails.
#[test]
fn horizon_hbao_matches_its_own_integral_beside_a_wall() {
    let mut harness = crease_harness();
    let distances = wall_distances();
    let settings = dense_hbao(HbaoEstimator::Horizon);
    harness.camera_mut().insert(
        AmbientOcclusion::hbao(settings)
            .with_resolution(AoResolution::Full)
            .with_blur(AoBlur::Box4x4),
    );
    let frame = harness.render(4);
    let mut failures = Vec::new();
    for (c, pixels) in bands(&distances) {
        let some: Vec<usize> = pixels.iter().copied().step_by(pixels.len() / 12).collect();
        let model = continuum_mean(&settings, &some);
        let gpu = mean(&frame.ao, &pixels);
        println!("horizon c = {c}: gpu {gpu:.4}, integral {model:.4}");
        if (gpu - model).abs() > 0.03 {
            failures.push(format!("c = {c}: {gpu} vs {model}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Mean |GPU - twin| over the crease floor (|x| < 0.6, up to 1.2 R from the wall) and the
/// largest band-mean difference.
pub(crate) fn twin_errors(frame: &Frame, twin: impl Fn(u32, u32) -> f32) -> (f32, f32) {
    let distances = wall_distances();
    let floor: Vec<usize> = (0..distances.len())
        .filter(|&i| distances[i].is_some_and(|d| d <= 1.25))
        .collect();
    let width = frame.width;
    let predicted: Vec<f32> = (0..distances.len())
        .map(|i| {
            if distances[i].is_some() {
                twin(i as u32 % width, i as u32 / width)
            } else {
                1.0
            }
        })
        .collect();
    let mean_abs = floor
        .iter()
        .map(|&i| (frame.ao[i] - predicted[i]).abs())
        .sum::<f32>()
        / floor.len() as f32;
    let worst_band = bands(&distances)
        .iter()
        .map(|(_, pixels)| (mean(&frame.ao, pixels) - mean(&predicted, pixels)).abs())
        .fold(0.0, f32::max);
    (mean_abs, worst_band)
}

/// HBAO (each estimator, gl_ssao with the seed's bias and intensity) and SSAO+, unblurred, pixel
/// by pixel against CPU twins of their shaders with exact depth at pixel centres: the same
/// noise, samples and arithmetic, so only float rounding and the reconstructed normal (exact on
/// these planes) differ. HBAO's band means within 0.02 (a sample flipping across the depth test
/// changes one pixel by about 0.02, and a band holds over 40 pixels), SSAO+'s within 0.001
/// (a flip changes a pixel by 1/64); mean |error| under 0.01. Dropping gl_ssao's factor 2 or
/// its 1 / (1 - bias), SSAO+'s range check, the cosine estimator's crossing of the radius, or
/// shifting the noise by a pixel fails. The cosine estimator also runs with a constant
/// thickness (its visibility bitmask), with and without the pyramid. SSAO+ runs plain and with
/// the pyramid (at 0.5 and 1.5 m): reading two mips too coarse (bands off by 0.002 to 0.004) or
/// splitting near from far taps at half the distance (0.0019) fails.
#[test]
fn hbao_estimators_and_ssao_plus_match_their_cpu_twins() {
    let mut harness = crease_harness();
    let camera = scenes::crease_camera();
    let boxes = crease_solids();
    let pyramid = DepthPyramid::new(&camera, &boxes);
    let hbao = HbaoSettings {
        radius: RADIUS,
        ..HbaoSettings::seed()
    };
    let ssao_plus = SsaoPlusSettings {
        normals: NormalSource::FromDepth,
        ..SsaoPlusSettings::default()
    };
    let mut failures = Vec::new();
    // The last two read the depth pyramid; the last reaches 150 pixels, its far taps reading
    // the pyramid's levels 1 to 3.
    let wide = HbaoSettings {
        radius: 3.0 * RADIUS,
        ..HbaoSettings::default().with_counts(8, 12)
    };
    // The cosine estimator's bitmask with a constant thickness, thinner than the wall: the
    // space the wall's 0.1 m slab leaves open behind it counts as open.
    let slab = AoThickness::Constant(0.1);
    let horizon = HbaoSettings::default()
        .with_counts(8, 12)
        .with_estimator(HbaoEstimator::Horizon);
    for (hbao, depth_pyramid, thickness) in [
        (hbao, false, AoThickness::Infinite),
        (horizon, false, AoThickness::Infinite),
        (
            HbaoSettings::default().with_counts(8, 12),
            false,
            AoThickness::Infinite,
        ),
        (hbao, true, AoThickness::Infinite),
        (wide, true, AoThickness::Infinite),
        (HbaoSettings::default().with_counts(8, 12), false, slab),
        (wide, true, slab),
    ] {
        harness.camera_mut().insert(AmbientOcclusion {
            algorithm: AoAlgorithm::Hbao(hbao),
            blur: AoBlur::None,
            thickness,
            depth_pyramid,
            resolution: AoResolution::Full,
            ..Default::default()
        });
        let frame = harness.render(4);
        let sampling = Sampling::Shader(depth_pyramid.then_some(&pyramid));
        let metres = match thickness {
            AoThickness::Infinite => None,
            finite => Some(finite.metres()),
        };
        let (mean_abs, worst_band) = twin_errors(&frame, |x, y| {
            predicted_hbao(&camera, &boxes, &hbao, Vec3::Y, (x, y), sampling, metres).unwrap()
        });
        let name = format!(
            "{} radius {} pyramid {} thickness {metres:?}",
            hbao.estimator.name(),
            hbao.radius,
            depth_pyramid
        );
        println!("{name} twin: mean |e| {mean_abs:.4}, worst band {worst_band:.4}");
        if mean_abs > 0.01 || worst_band > 0.02 {
            failures.push(format!("{name}: {mean_abs}, {worst_band}"));
        }
    }
    // SSAO+ plain and with the pyramid: at the radius its points 0.4 or more long read it, at
    // three times the radius all but the shortest sixth.
    let wide_ssao_plus = SsaoPlusSettings {
        radius: 3.0 * RADIUS,
        ..ssao_plus
    };
    for (settings, depth_pyramid) in [
        (ssao_plus, false),
        (ssao_plus, true),
        (wide_ssao_plus, true),
    ] {
        harness.camera_mut().insert(AmbientOcclusion {
            algorithm: AoAlgorithm::SsaoPlus(settings),
            blur: AoBlur::None,
            depth_pyramid,
            resolution: AoResolution::Full,
            ..Default::default()
        });
        let frame = harness.render(4);
        let sampling = depth_pyramid.then_some(&pyramid);
        let (mean_abs, worst_band) = twin_errors(&frame, |x, y| {
            predicted_ssao_plus(&camera, &boxes, &settings, sampling, Vec3::Y, x, y).unwrap()
        });
        let name = format!("ssao+ radius {} pyramid {depth_pyramid}", settings.radius);
        println!("{name} twin: mean |e| {mean_abs:.4}, worst band {worst_band:.4}");
        // Flips across the depth test have either sign: a band's mean moves by 1/64 / 40
        // (0.0004) per net flip; two net flips are allowed.
        if mean_abs > 0.01 || worst_band > 0.001 {
            failures.push(format!("{name}: {mean_abs}, {worst_band}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Every hemisphere algorithm with each normal source, unblurred.
fn hemisphere_algorithms() -> Vec<(String, AoAlgorithm)> {
    let mut all = Vec::new();
    for normals in [NormalSource::FromDepth, NormalSource::Prepass] {
        all.push((
            format!("ssao+ {normals:?}"),
            AoAlgorithm::SsaoPlus(SsaoPlusSettings {
                normals,
                ..default()
            }),
        ));
        for estimator in HbaoEstimator::ALL {
            let base = match estimator {
                HbaoEstimator::GlSsao => HbaoSettings::seed(),
                _ => HbaoSettings::default()
                    .with_counts(8, 12)
                    .with_estimator(estimator),
            };
            all.push((
                format!("hbao {estimator:?} {normals:?}"),
                AoAlgorithm::Hbao(HbaoSettings { normals, ..base }),
            ));
        }
    }
    all
}

/// On an open floor seen head-on every hemisphere algorithm writes exactly 1 on every pixel,
/// the border rows and columns included (off-screen samples are renormalised away, not counted
/// as occluders), and so do HBAO's estimators on a floor seen at 5 to 10 degrees (its angle
/// bias covers depth rounding). A stray sample below the tangent plane, a flipped normal, or an
/// estimator whose open value is not exactly 1 (GTAO's slice integral without renormalisation
/// reads 0.7 to 1.3 per slice on a tilted surface) fails.
#[test]
fn open_floor_is_exactly_one_on_every_pixel() {
    let mut failures = Vec::new();
    let mut head_on = Harness::new(FLOOR_SIZE.0, FLOOR_SIZE.1, scenes::open_floor_scene);
    for (name, algorithm) in hemisphere_algorithms() {
        head_on.camera_mut().insert(AmbientOcclusion {
            algorithm,
            blur: AoBlur::None,
            resolution: AoResolution::Full,
            ..Default::default()
        });
        let frame = head_on.render(4);
        let darker = frame.ao.iter().filter(|v| **v != 1.0).count();
        let min = frame.ao.iter().copied().fold(1.0, f32::min);
        if darker > 0 {
            failures.push(format!(
                "{name} head-on: {darker} pixels below 1, min {min}"
            ));
        }
    }
    drop(head_on);
    let mut grazing = Harness::new(GRAZING_SIZE.0, GRAZING_SIZE.1, scenes::grazing_floor_scene);
    let floor = scenes::grazing_floor_region();
    for (name, algorithm) in hemisphere_algorithms() {
        if !matches!(algorithm, AoAlgorithm::Hbao(_)) {
            continue;
        }
        grazing.camera_mut().insert(AmbientOcclusion {
            algorithm,
            blur: AoBlur::None,
            resolution: AoResolution::Full,
            ..Default::default()
        });
        let frame = grazing.render(4);
        let min = floor
            .pixels()
            .iter()
            .map(|&(x, y)| frame.ao_at(x, y))
            .fold(1.0, f32::min);
        if min != 1.0 {
            failures.push(format!("{name} grazing: min {min}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
