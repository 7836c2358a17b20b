//! Tests of the reference tracer and the screen-space limit.

use super::*;

fn camera(eye: Vec3, target: Vec3, up: Vec3, fov: f32, width: u32, height: u32) -> ReferenceCamera {
    ReferenceCamera {
        world_from_view: Transform::from_translation(eye)
            .looking_at(target, up)
            .to_matrix(),
        clip_from_view: Mat4::perspective_infinite_reverse_rh(
            fov,
            width as f32 / height as f32,
            0.1,
        ),
        width,
        height,
    }
}

fn quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> [[Vec3; 3]; 2] {
    [[a, b, c], [a, c, d]]
}

fn sphere_triangles(radius: f32) -> Vec<[Vec3; 3]> {
    let mesh = Sphere::new(radius).mesh().ico(5).unwrap();
    let mut triangles = Vec::new();
    mesh_triangles(&mesh, &bevy::math::Affine3A::IDENTITY, &mut triangles);
    triangles
}

/// Mean of reference values and of the analytic prediction over a set of pixels, and the
/// 4-sigma Monte Carlo bound of the difference of means.
fn region_check(
    reference: &ReferenceAo,
    settings: &ReferenceSettings,
    pixels: &[usize],
    analytic: impl Fn(usize) -> f32,
) -> (f32, f32, f32) {
    let n = pixels.len() as f32;
    let measured = pixels.iter().map(|&i| reference.ao[i]).sum::<f32>() / n;
    let expected = pixels.iter().map(|&i| analytic(i)).sum::<f32>() / n;
    (measured, expected, 4.0 * settings.pixel_sigma() / n.sqrt())
}

#[test]
fn an_open_plane_is_fully_visible() {
    let scene = open_plane();
    let camera = camera(
        Vec3::new(0.0, 3.0, 0.0),
        Vec3::ZERO,
        Vec3::NEG_Z,
        0.8,
        32,
        32,
    );
    let settings = ReferenceSettings {
        rays_per_pixel: 64,
        ..default()
    };
    let reference = render_reference(&scene, &camera, &settings);
    assert!(reference.depth.iter().all(Option::is_some));
    assert!(reference.ao.iter().all(|&a| a == 1.0));
}

/// A 100 m square plane at y = 0.
fn open_plane() -> ReferenceScene {
    ReferenceScene::from_triangles(quad(
        Vec3::new(-50.0, 0.0, -50.0),
        Vec3::new(-50.0, 0.0, 50.0),
        Vec3::new(50.0, 0.0, 50.0),
        Vec3::new(50.0, 0.0, -50.0),
    ))
    .unwrap()
}

/// A floor (z >= 0, y = 0) meeting a wall (z = 0, y >= 0), both 50 m across.
fn floor_and_wall() -> ReferenceScene {
    let mut triangles = quad(
        Vec3::new(-50.0, 0.0, 0.0),
        Vec3::new(-50.0, 0.0, 50.0),
        Vec3::new(50.0, 0.0, 50.0),
        Vec3::new(50.0, 0.0, 0.0),
    )
    .to_vec();
    triangles.extend(quad(
        Vec3::new(-50.0, 0.0, 0.0),
        Vec3::new(50.0, 0.0, 0.0),
        Vec3::new(50.0, 50.0, 0.0),
        Vec3::new(-50.0, 50.0, 0.0),
    ));
    ReferenceScene::from_triangles(triangles).unwrap()
}

/// Floor points at distance d from an infinite wall: with c = min(d / R, 1),
/// A = 1 - (acos c - c sqrt(1 - c^2)) / pi, checked in bands of equal d.
#[test]
fn floor_next_to_a_wall_matches_the_analytic_value() {
    let scene = floor_and_wall();
    let radius = 0.5;
    let camera = camera(
        Vec3::new(0.0, 2.0, 0.35),
        Vec3::new(0.0, 0.0, 0.35),
        Vec3::NEG_Z,
        0.6,
        64,
        64,
    );
    let settings = ReferenceSettings {
        radius,
        rays_per_pixel: 64,
        seed: 11,
    };
    let reference = render_reference(&scene, &camera, &settings);
    let analytic = |d: f32| {
        let c = (d / radius).min(1.0);
        1.0 - (c.acos() - c * (1.0 - c * c).sqrt()) / std::f32::consts::PI
    };
    // The floor point of each pixel (the camera looks straight down at y = 0).
    let distance_to_wall = |i: usize| {
        let (origin, direction) = camera.primary_ray(i as u32 % 64, i as u32 / 64);
        (origin + direction * (-origin.y / direction.y)).z
    };
    let floor: Vec<usize> = (0..64 * 64)
        .filter(|&i| distance_to_wall(i) > 0.01)
        .collect();
    for band in [(0.02, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.45), (0.5, 0.7)] {
        let pixels: Vec<usize> = floor
            .iter()
            .copied()
            .filter(|&i| (band.0..band.1).contains(&distance_to_wall(i)))
            .collect();
        assert!(pixels.len() > 50, "band {band:?}: {} pixels", pixels.len());
        let (measured, expected, bound) = region_check(&reference, &settings, &pixels, |i| {
            analytic(distance_to_wall(i))
        });
        assert!(
            (measured - expected).abs() < bound,
            "band {band:?}: {measured} vs {expected} (bound {bound})"
        );
    }
}

/// The rasterised view depth of a reference (0 on sky), as the screen limit reads it.
fn view_depth(reference: &ReferenceAo) -> Vec<f32> {
    reference.depth.iter().map(|d| d.unwrap_or(0.0)).collect()
}

/// On an open plane no marched point should lie behind a visible surface. Only rays within
/// a degree or so of the plane can land in a pixel whose centre depth differs from the
/// plane's at the point by more than the margin: at most a few of 256 rays at a few
/// pixels (measured: 1 ray at 11 of 1,536 pixels). A sign error in "behind" or a missing
/// margin darkens every pixel by a quarter or more.
#[test]
fn screen_limit_of_an_open_plane_is_one() {
    let scene = open_plane();
    let camera = camera(Vec3::new(0.0, 3.0, 1.0), Vec3::ZERO, Vec3::Y, 0.8, 48, 32);
    let reference = render_reference(&scene, &camera, &ReferenceSettings::default());
    let limit = screen_space_limit(
        &reference,
        &camera,
        &view_depth(&reference),
        &ScreenLimitSettings::default(),
    );
    let mean = limit.iter().sum::<f32>() / limit.len() as f32;
    let min = limit.iter().copied().fold(1.0, f32::min);
    assert!(
        mean > 0.999 && min >= 1.0 - 4.0 / 256.0,
        "mean {mean}, min {min}"
    );
}

/// In front of a visible wall thicker than the limit's thickness, one depth layer knows
/// everything: the screen limit equals the reference in bands of equal distance from the
/// wall, within 0.03 (24 steps along each ray place the hit up to 2 cm late, about 0.02 of
/// visibility next to the wall) plus 4 sigma of the two images' independent Monte Carlo
/// noise. "No occlusion" is off by 0.37 at the nearest band.
#[test]
fn screen_limit_beside_a_visible_wall_matches_the_reference() {
    let scene = floor_and_wall();
    let camera = camera(
        Vec3::new(0.0, 1.5, 2.0),
        Vec3::new(0.0, 0.2, 0.0),
        Vec3::Y,
        0.9,
        64,
        64,
    );
    let settings = ReferenceSettings {
        radius: 0.5,
        rays_per_pixel: 64,
        seed: 3,
    };
    let reference = render_reference(&scene, &camera, &settings);
    let limit = screen_space_limit(
        &reference,
        &camera,
        &view_depth(&reference),
        &ScreenLimitSettings {
            radius: 0.5,
            rays_per_pixel: 64,
            ..default()
        },
    );
    let distance_to_wall = |i: usize| {
        let (origin, direction) = camera.primary_ray(i as u32 % 64, i as u32 / 64);
        let t = -origin.y / direction.y;
        (t > 0.0)
            .then(|| (origin + direction * t).z)
            .filter(|z| *z > 0.0)
    };
    for band in [(0.02, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.45)] {
        let pixels: Vec<usize> = (0..64 * 64)
            .filter(|&i| distance_to_wall(i).is_some_and(|d| (band.0..band.1).contains(&d)))
            .collect();
        assert!(pixels.len() > 30, "band {band:?}: {} pixels", pixels.len());
        let n = pixels.len() as f32;
        let truth = pixels.iter().map(|&i| reference.ao[i]).sum::<f32>() / n;
        let screen = pixels.iter().map(|&i| limit[i]).sum::<f32>() / n;
        let bound = 0.03 + 4.0 * settings.pixel_sigma() * (2.0 / n).sqrt();
        assert!(
            (truth - screen).abs() < bound && truth < 0.97,
            "band {band:?}: reference {truth}, screen limit {screen} (bound {bound})"
        );
    }
}

/// Inside a closed sphere of radius r, every point sees A = max(0, 1 - R^2 / (4 r^2)).
#[test]
fn inside_a_closed_sphere_matches_the_analytic_value() {
    let scene = ReferenceScene::from_triangles(sphere_triangles(1.0)).unwrap();
    let camera = camera(
        Vec3::new(0.2, 0.1, 0.0),
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Y,
        1.2,
        32,
        32,
    );
    for radius in [0.6, 1.0, 1.5, 2.5] {
        let settings = ReferenceSettings {
            radius,
            rays_per_pixel: 64,
            seed: 5,
        };
        let reference = render_reference(&scene, &camera, &settings);
        let pixels: Vec<usize> = (0..32 * 32).collect();
        let expected = (1.0 - radius * radius / 4.0).max(0.0);
        // The icosphere's flat faces sit up to 1e-4 inside the sphere: far below the noise.
        let (measured, _, bound) = region_check(&reference, &settings, &pixels, |_| expected);
        assert!(
            (measured - expected).abs() < bound + 2e-3,
            "R = {radius}: {measured} vs {expected}"
        );
    }
}

/// At the bottom of a hemispherical bowl of radius r, A = 1 - R^2 / (4 r^2) for
/// R <= sqrt(2) r. A 4-degree camera sees only the bottom 5 cm, where the value changes by
/// less than 1e-3. R stays at or below 1.2 r: near sqrt(2) r the rays that graze the rim
/// decide, and the icosphere's jagged rim (faces cut at the equator) shifts the value.
#[test]
fn bottom_of_a_bowl_matches_the_analytic_value() {
    let bowl: Vec<[Vec3; 3]> = sphere_triangles(1.0)
        .into_iter()
        .filter(|t| t.iter().all(|v| v.y <= 1e-6))
        .collect();
    let scene = ReferenceScene::from_triangles(bowl).unwrap();
    let camera = camera(
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::new(0.0, -1.0, 0.0),
        Vec3::NEG_Z,
        0.07,
        24,
        24,
    );
    for radius in [0.5, 1.0, 1.2] {
        let settings = ReferenceSettings {
            radius,
            rays_per_pixel: 64,
            seed: 9,
        };
        let reference = render_reference(&scene, &camera, &settings);
        let expected = 1.0 - radius * radius / 4.0;
        let pixels: Vec<usize> = (0..24 * 24).collect();
        let (measured, _, bound) = region_check(&reference, &settings, &pixels, |_| expected);
        assert!(
            (measured - expected).abs() < bound + 2e-3,
            "R = {radius}: {measured} vs {expected}"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_image() {
    let scene = ReferenceScene::from_triangles(sphere_triangles(1.0)).unwrap();
    let camera = camera(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y, 1.0, 16, 16);
    let settings = ReferenceSettings {
        rays_per_pixel: 16,
        radius: 1.0,
        seed: 3,
    };
    let a = render_reference(&scene, &camera, &settings);
    let b = render_reference(&scene, &camera, &settings);
    assert_eq!(a.ao, b.ao);
    let c = render_reference(
        &scene,
        &camera,
        &ReferenceSettings {
            seed: 4,
            ..settings
        },
    );
    assert_ne!(a.ao, c.ao);
    assert_eq!(a.rays, 16 * 16 * 17);
}

#[test]
fn empty_scenes_are_an_error() {
    assert_eq!(
        ReferenceScene::from_triangles(Vec::new()).err(),
        Some(ReferenceError::NoGeometry)
    );
}
