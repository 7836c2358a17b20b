//! `AoThickness`: the back-face depth pass against analytic geometry, the fallback where no back
//! face exists, and HBAO's cosine estimator with back faces against the ray-traced reference
//! where a constant thickness is measurably wrong.

use bevy::prelude::*;
use bevy_ao::{AmbientOcclusion, AoBlur, AoResolution, AoThickness, HbaoSettings};
use bevy_ao_lab::ground_truth::{
    ReferenceAo, ReferenceCamera, ReferenceScene, ReferenceSettings, render_reference,
};

use crate::harness::{Frame, Harness};
use crate::scenes::{self, Pinhole};
use crate::ssao_model::Aabb;

/// HBAO's cosine estimator at its defaults (radius 0.5 m), unblurred, with a thickness.
fn hbao(thickness: AoThickness) -> AmbientOcclusion {
    AmbientOcclusion::hbao(HbaoSettings::default().with_counts(8, 12))
        .with_resolution(AoResolution::Full)
        .with_blur(AoBlur::None)
        .with_thickness(thickness)
}

/// The reference (radius 0.5 m, 256 rays per pixel: sigma 0.031 per pixel) of the harness's
/// scene and camera.
fn truth(harness: &mut Harness) -> ReferenceAo {
    harness.render(2);
    let camera = harness.camera;
    let world = harness.app.world_mut();
    let scene = ReferenceScene::from_world(world).unwrap();
    let camera = ReferenceCamera::from_world(world, camera).unwrap();
    render_reference(&scene, &camera, &ReferenceSettings::default())
}

fn mean(values: &[f32], pixels: &[usize]) -> f32 {
    pixels.iter().map(|&i| values[i]).sum::<f32>() / pixels.len() as f32
}

/// Pixels whose rasterised depth is that of the plane `plane(ray) -> distance` at a point
/// `inside(hit)` accepts: the visible part of a known surface.
fn plane_pixels(
    camera: &Pinhole,
    frame: &Frame,
    distance: impl Fn(Vec3, Vec3) -> f32,
    inside: impl Fn(Vec3) -> bool,
) -> Vec<usize> {
    let eye = camera.transform.translation;
    let forward = camera.transform.forward().as_vec3();
    (0..camera.height)
        .flat_map(|py| (0..camera.width).map(move |px| (px, py)))
        .filter_map(|(px, py)| {
            let ray = camera.pixel_ray(px, py);
            let t = distance(eye, ray);
            let depth = t * ray.dot(forward);
            let i = (py * camera.width + px) as usize;
            let seen = t > 0.0 && (frame.depth[i] - depth).abs() < 1e-3 * depth;
            (seen && inside(eye + ray * t)).then_some(i)
        })
        .collect()
}

/// A 0.4 m cube 10 cm in front of the crease wall, seen head-on at 40 cm from the floor.
fn cube_camera() -> Pinhole {
    Pinhole::looking_at(
        Vec3::new(0.0, 0.3, 0.5),
        Vec3::new(0.0, 0.2, -2.0),
        240,
        180,
    )
}

/// The chair of the showcase without its back: four 4 cm legs and a 4 cm seat at 0.5 m.
fn chair_boxes() -> Vec<(Vec3, Vec3)> {
    let mut boxes: Vec<(Vec3, Vec3)> = [(-0.9, 0.5), (-0.5, 0.5), (-0.9, 0.9), (-0.5, 0.9)]
        .map(|(x, z)| (Vec3::new(x, 0.25, z), Vec3::new(0.04, 0.5, 0.04)))
        .to_vec();
    boxes.push((Vec3::new(-0.7, 0.52, 0.7), Vec3::new(0.5, 0.04, 0.5)));
    boxes
}

/// Looking at the chair from the front and above, under its seat.
fn chair_camera() -> Pinhole {
    Pinhole::looking_at(
        Vec3::new(0.3, 1.3, 2.6),
        Vec3::new(-0.7, 0.2, 0.7),
        240,
        180,
    )
}

/// Low and to the side of the crease wall, so that rays leaving a box before it enter the wall.
fn low_view_of_the_wall() -> Pinhole {
    Pinhole::looking_at(
        Vec3::new(0.5, 0.45, 0.3),
        Vec3::new(0.0, 0.2, -2.0),
        200,
        150,
    )
}

/// The back-face pass stores, per pixel, the nearest and the farthest back face: for a cube
/// before the 1 m deep crease wall, seen low enough that rays leaving the cube's back enter the
/// wall, the exit from the first box a ray meets (the cube's) and from the last (the wall's);
/// nothing (0) on the floor plane, which has no back face, and on sky. Analytic exits through
/// pixel centres, within 1e-4 of the view depth plus the storage's step (half-float reversed
/// Z or its reciprocal: one step of 10 stored significand bits, at most 2^-10 of the depth,
/// since the conversion may round either way), on every pixel whose four neighbours meet the
/// same boxes (silhouette pixels are the rasteriser's coverage rule, not the pass). Caught:
/// culling back faces (the front depth, off by the box's depth), the layers swapped (the
/// wall's exit behind the cube), the reciprocal dropped, a viewport at the wrong offset.
#[test]
fn back_faces_of_closed_boxes_are_their_far_sides() {
    let camera = low_view_of_the_wall();
    let (w, h) = (camera.width, camera.height);
    let solids = [
        (Vec3::new(0.0, 0.2, -1.7), Vec3::splat(0.4)),
        (scenes::CREASE_WALL.0, scenes::CREASE_WALL.1),
    ];
    let mut harness = Harness::new(w, h, |world, entity| {
        scenes::spawn_floor_patch(world, scenes::CREASE_FLOOR.0, scenes::CREASE_FLOOR.1);
        for (centre, size) in solids {
            scenes::spawn_box(world, centre, size);
        }
        world
            .entity_mut(entity)
            .insert((camera.transform, hbao(AoThickness::back_faces())));
    });
    harness.render(3);
    let layers = harness.back_face_layers().expect("a back-face texture");
    assert_eq!((layers.width, layers.height), (w, h));
    let boxes: Vec<Aabb> = solids
        .iter()
        .map(|&(c, s)| Aabb::from_center_size(c, s))
        .collect();
    let eye = camera.transform.translation;
    let forward = camera.transform.forward().as_vec3();
    // Per pixel: the nearest and the farthest exit, each as its box and view depth, or none
    // (floor, sky). The pass has no depth test, so exits behind the floor count too.
    let exits = |x: u32, y: u32| -> Option<[(usize, f32); 2]> {
        let ray = camera.pixel_ray(x, y);
        let exits: Vec<(usize, f32)> = boxes
            .iter()
            .enumerate()
            .filter_map(|(i, b)| b.exit(eye, ray).map(|t| (i, t * ray.dot(forward))))
            .collect();
        let nearest = *exits.iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
        let farthest = *exits.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
        Some([nearest, farthest])
    };
    let boxes_of = |e: Option<[(usize, f32); 2]>| e.map(|[n, f]| (n.0, f.0));
    let (mut checked, mut two_boxes, mut empty, mut failures) = (0, 0, 0, Vec::new());
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let here = exits(x, y);
            let neighbours = [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)];
            if neighbours
                .iter()
                .any(|&(nx, ny)| boxes_of(exits(nx, ny)) != boxes_of(here))
            {
                continue;
            }
            let i = (y * w + x) as usize;
            let stored = [layers.nearest[i], layers.farthest[i]];
            let expected = here.map_or([0.0; 2], |[n, f]| [n.1, f.1]);
            match here {
                Some([n, f]) => {
                    checked += 1;
                    two_boxes += usize::from(n.0 != f.0);
                }
                None => empty += 1,
            }
            for (layer, (stored, expected)) in ["nearest", "farthest"]
                .iter()
                .zip(stored.into_iter().zip(expected))
            {
                if (stored - expected).abs() > 1e-4 * expected.max(1.0) + expected / 1024.0 {
                    failures.push(format!("({x}, {y}) {layer}: {stored} vs {expected}"));
                }
            }
        }
    }
    println!("{checked} box pixels ({two_boxes} through both), {empty} without a back face");
    assert!(
        checked > 5000 && two_boxes > 1000 && empty > 5000,
        "{checked} / {two_boxes} / {empty}"
    );
    assert!(
        failures.is_empty(),
        "{} off: {:?}",
        failures.len(),
        &failures[..failures.len().min(8)]
    );
}

/// Where nothing has a back face (a floor plane and a wall plane, both single-sided),
/// `BackFaces` is its fallback constant exactly, on every pixel, at 0.1 m and at 0.4 m; and
/// the two constants differ on the floor near the 0.3 m wall (seen over it from above), so
/// the fallback's value is read. Caught: a missing back face read as a zero-thick or
/// infinitely thick solid instead of the fallback, or a fallback that is not the one asked for.
#[test]
fn back_faces_fall_back_to_the_constant_where_surfaces_have_none() {
    let camera = Pinhole::looking_at(
        Vec3::new(0.0, 3.0, 0.0),
        Vec3::new(0.0, 0.0, -2.3),
        200,
        150,
    );
    let (w, h) = (camera.width, camera.height);
    let mut harness = Harness::new(w, h, |world, entity| {
        scenes::spawn_floor(world, 20.0);
        let wall = Plane3d::new(Vec3::Z, Vec2::new(10.0, 0.15)).mesh().build();
        scenes::spawn_mesh(world, wall, Transform::from_xyz(0.0, 0.15, -2.0));
        world.entity_mut(entity).insert((
            camera.transform,
            AmbientLight {
                brightness: 1500.0,
                ..default()
            },
        ));
    });
    let mut render = |thickness| {
        harness.camera_mut().insert(hbao(thickness));
        let frame = harness.render(4);
        (frame, harness.back_face_layers())
    };
    let (thin, _) = render(AoThickness::Constant(0.1));
    let (thick, _) = render(AoThickness::Constant(0.4));
    let differing = |a: &Frame, b: &Frame| (0..a.ao.len()).filter(|&i| a.ao[i] != b.ao[i]).count();
    for (constant, metres) in [(&thin, 0.1), (&thick, 0.4)] {
        let (fallback, layers) = render(AoThickness::BackFaces { fallback: metres });
        let layers = layers.expect("a back-face texture");
        assert!(
            layers
                .nearest
                .iter()
                .chain(&layers.farthest)
                .all(|&d| d == 0.0),
            "a back face where none is"
        );
        let off = differing(constant, &fallback);
        assert_eq!(
            off, 0,
            "{off} pixels where the {metres} m fallback is not the constant"
        );
    }
    let floor = |eye: Vec3, ray: Vec3| -eye.y / ray.y;
    let near_the_wall = |p: Vec3| p.x.abs() < 0.6 && (-2.5..-1.5).contains(&p.z);
    let near = plane_pixels(&camera, &thin, floor, near_the_wall);
    let apart = near.iter().filter(|&&i| thin.ao[i] != thick.ao[i]).count();
    println!(
        "{apart} of {} floor pixels near the wall differ between 0.1 m and 0.4 m",
        near.len()
    );
    assert!(apart > 100, "0.1 m and 0.4 m differ on {apart} pixels");
}

/// What each thickness gives against the truth on the visible part of a region: mean AO of
/// `BackFaces`, of `Constant(0.25)`, and the truth's.
fn region_errors(
    harness: &mut Harness,
    region: impl Fn(&Frame) -> Vec<usize>,
    resolution: AoResolution,
) -> (f32, f32, f32, usize) {
    let truth = truth(harness).ao;
    let mut render = |thickness| {
        let settings = hbao(thickness).with_resolution(resolution);
        harness.camera_mut().insert(settings);
        harness.render(4)
    };
    let back_faces = render(AoThickness::back_faces());
    let constant = render(AoThickness::Constant(0.25));
    let pixels = region(&back_faces);
    assert_eq!(pixels, region(&constant));
    (
        mean(&back_faces.ao, &pixels),
        mean(&constant.ao, &pixels),
        mean(&truth, &pixels),
        pixels.len(),
    )
}

/// The tolerance of a region's mean AO against the truth, for the cosine estimator with back
/// faces: its own budget on the analytic wall (0.03: slice angles, a horizon up to a step short,
/// pixelation), the bitmask's rounding of arc ends to 1/32 of a slice (unbiased; under 0.005 on
/// a mean of hundreds of pixels), the reference's noise (sigma 0.031 per pixel, under 0.005 on
/// the mean) and what one depth layer with its back cannot see (the sides of objects between
/// front and back: 0.01 allowed). "Measurably off" is beyond this by more than 0.03.
const BACK_FACE_TOLERANCE: f32 = 0.05;

/// A region's two claims: back faces within [`BACK_FACE_TOLERANCE`] of the truth, the constant
/// off by more than the tolerance plus 0.03 (measurably wrong).
fn assert_back_faces_beat_the_constant(case: &str, (back_faces, constant, truth): (f32, f32, f32)) {
    assert!(
        (back_faces - truth).abs() < BACK_FACE_TOLERANCE,
        "{case}: back faces {back_faces} vs {truth}"
    );
    assert!(
        (constant - truth).abs() > BACK_FACE_TOLERANCE + 0.03,
        "{case}: 0.25 m {constant} vs {truth}"
    );
}

/// Around a cube 10 cm before a wall, seen head-on, the wall is dark from the cube's back
/// (0.4 m behind its visible face, 0.1 m from the wall): one depth layer sees only the front,
/// 0.5 m away, beyond the radius. With back faces the wall's mean AO is within
/// [`BACK_FACE_TOLERANCE`] of the truth; a constant 0.25 m cuts the cube short and is too
/// bright by more than the tolerance plus 0.03.
#[test]
fn back_faces_darken_the_wall_behind_a_cube_as_the_truth_does() {
    let camera = cube_camera();
    let mut harness = Harness::new(camera.width, camera.height, |world, entity| {
        scenes::box_near_wall_scene(world, entity, 0.1);
        world.entity_mut(entity).insert(camera.transform);
    });
    let around_the_cube = |frame: &Frame| {
        let wall = |eye: Vec3, ray: Vec3| (-2.0 - eye.z) / ray.z;
        let near_cube = |p: Vec3| p.x.abs() < 0.35 && p.y > 0.02 && p.y < 0.55;
        plane_pixels(&camera, frame, wall, near_cube)
    };
    let (back_faces, constant, truth, pixels) =
        region_errors(&mut harness, around_the_cube, AoResolution::Full);
    println!(
        "wall around the cube ({pixels} px): back faces {back_faces}, 0.25 m {constant}, truth {truth}"
    );
    assert!(pixels > 800, "{pixels} wall pixels");
    assert_back_faces_beat_the_constant("wall", (back_faces, constant, truth));
}

/// Under the 4 cm seat of a chair, the floor sees the seat above it and open space between:
/// with back faces the seat is 4 cm thick and the floor's mean AO is within
/// [`BACK_FACE_TOLERANCE`] of the truth, at full and at half resolution (back faces rendered at
/// half resolution too); a constant 0.25 m fills the space under the seat and is too dark by
/// far more. This region bounds `RESOLVED_GAP_SPACINGS` (the sparse march's minimum slab): at
/// 1.5 it reads 0.867 against the truth's 0.890, without it 0.916, at 2 spacings 0.837 (fails).
#[test]
fn back_faces_keep_the_space_under_a_chair_seat_open() {
    let camera = chair_camera();
    let mut harness = Harness::new(camera.width, camera.height, |world, entity| {
        scenes::spawn_floor(world, 20.0);
        for (centre, size) in chair_boxes() {
            scenes::spawn_box(world, centre, size);
        }
        world.entity_mut(entity).insert((
            camera.transform,
            AmbientLight {
                brightness: 1500.0,
                ..default()
            },
        ));
    });
    let under_the_seat = |frame: &Frame| {
        let floor = |eye: Vec3, ray: Vec3| -eye.y / ray.y;
        let seat = |p: Vec3| (-0.93..-0.47).contains(&p.x) && (0.47..0.93).contains(&p.z);
        plane_pixels(&camera, frame, floor, seat)
    };
    for resolution in [AoResolution::Full, AoResolution::Half] {
        let (back_faces, constant, truth, pixels) =
            region_errors(&mut harness, under_the_seat, resolution);
        println!(
            "under the seat, {resolution:?} ({pixels} px): back faces {back_faces}, 0.25 m {constant}, truth {truth}"
        );
        assert!(pixels > 500, "{pixels} floor pixels");
        let case = format!("{resolution:?}");
        assert_back_faces_beat_the_constant(&case, (back_faces, constant, truth));
    }
}

/// On hollow props of thin closed planks (`BenchScene::HollowProps`: an open cart on posts,
/// a table with an apron, a closed crate), the nearest back face behind a visible plank is
/// 2 to 3 cm away while more of the prop, hidden behind it, stops the rays that pass behind it.
/// Back faces with the solid running to the farthest back face where that lies within the
/// radius score at least the better one-layer thickness (`Infinite` or `Constant(0.25)`) minus
/// 0.01, as issue #33 asks, against the ray-traced reference with the report's masks and skill
/// at 240x135: at the high preset unblurred (measured 0.885 against 0.835 and 0.720) and at the
/// sparse low preset with the bilateral blur at half resolution (0.802 against `Infinite`'s
/// 0.798). Caught: the nearest back face alone (0.553 against 0.828 in the report's quick run
/// at 320x180); at the low preset, slabs thinner than the march's resolved gap
/// (`RESOLVED_GAP_SPACINGS` at 0: 0.708). The farthest back face at any distance scores 0.844
/// there but drops the hard cases from 0.970 to 0.763 (a pole before a wall becomes a slab),
/// which `thin_object_halo_width_against_the_reference` catches (a 7 px halo). What stays out of
/// reach is pinned too: the floor deep under the cart reads 0.2 to 0.4 too open.
#[test]
fn back_faces_on_hollow_props_are_no_worse_than_one_layer() {
    use bevy_ao::AoPreset;
    use bevy_ao_lab::metrics::{AoImage, compare_surface};
    use bevy_ao_lab::report::MISMATCH_TOLERANCE;
    use bevy_ao_lab::scenes::BenchScene;

    let scene = BenchScene::HollowProps;
    let camera = Pinhole {
        transform: scene.camera_pose(),
        ..Pinhole::looking_at(Vec3::Z, Vec3::ZERO, 240, 135)
    };
    let (w, h) = (camera.width, camera.height);
    let mut harness = Harness::new(w, h, scenes::bench_scene(scene));
    let reference = truth(&mut harness);
    let truth = AoImage::new(w, h, reference.ao.clone()).unwrap();
    // Masked by the first frame's depth (every frame rasterises the same surfaces).
    let mut mask = None;
    let high = |settings: AmbientOcclusion| settings.with_preset(AoPreset::High);
    let sparse = |settings: AmbientOcclusion| {
        settings
            .with_preset(AoPreset::Low)
            .with_blur(AoBlur::bilateral())
            .with_resolution(AoResolution::Half)
    };
    let mut back_faces = None;
    let cases: [(&str, fn(AmbientOcclusion) -> AmbientOcclusion); 2] =
        [("high", high), ("low, bilateral, half", sparse)];
    for (case, configure) in cases {
        let mut skill = |name: &str, thickness| {
            harness.camera_mut().insert(configure(hbao(thickness)));
            let frame = harness.render(4);
            let mask =
                mask.get_or_insert_with(|| reference.scored_mask(&frame.depth, MISMATCH_TOLERANCE));
            let image = AoImage::new(w, h, frame.ao.clone()).unwrap();
            let surface = compare_surface(&image, &truth, mask).unwrap();
            println!(
                "{case}, {name}: skill {:.3}, bias where occluded {:+.3}",
                surface.skill, surface.bias_occluded
            );
            (surface.skill, frame)
        };
        let infinite = skill("infinite", AoThickness::Infinite).0;
        let constant = skill("0.25 m", AoThickness::Constant(0.25)).0;
        let (ours, frame) = skill("back faces", AoThickness::back_faces());
        let one_layer = infinite.max(constant);
        assert!(
            ours >= one_layer - 0.01,
            "{case}: back faces {ours:.3} against one layer's best {one_layer:.3}"
        );
        back_faces.get_or_insert(frame);
    }
    // The limit that stays: the floor deep under the cart's body, whose rays meet the hidden
    // underside of its bottom more than the radius behind the visible near wall.
    let floor = |eye: Vec3, ray: Vec3| -eye.y / ray.y;
    let deep_under_the_cart = |p: Vec3| (-1.2..0.0).contains(&p.x) && (-1.15..-0.8).contains(&p.z);
    let back_faces = &back_faces.expect("the high preset's frame");
    let pixels = plane_pixels(&camera, back_faces, floor, deep_under_the_cart);
    let (ours, truth) = (mean(&back_faces.ao, &pixels), mean(&reference.ao, &pixels));
    println!(
        "deep under the cart ({} px): back faces {ours}, truth {truth}",
        pixels.len()
    );
    assert!(pixels.len() > 150, "{} floor pixels", pixels.len());
    assert!(
        (0.2..0.4).contains(&(ours - truth)),
        "deep under the cart: back faces {ours} vs {truth} (docs/limitations.md says 0.3 too open)"
    );
}

/// Bevy's GPU occlusion culling (`OcclusionCulling` on the camera) also culls the back-face
/// pass's draws: the crease wall with a visible 0.4 m cube before it and a hidden one behind
/// it, rendered with and without culling. With it, the nearest layer is the same on every
/// pixel, and the farthest differs only on pixels whose ray crosses the hidden cube (its back
/// faces culled, as its front ones are), on at least 100 of them (so culling ran); the AO is the
/// same (the hidden cube lies more than the radius behind the wall's front). Bugs caught: a
/// back-face phase that loses its visible meshes under the two-phase culling (an empty or
/// partial layer), or one that culls what is visible.
#[test]
fn occlusion_culling_drops_only_hidden_meshes_from_the_back_faces() {
    use bevy::render::occlusion_culling::OcclusionCulling;
    let camera = low_view_of_the_wall();
    let hidden = (Vec3::new(0.0, 0.2, -3.4), Vec3::splat(0.4));
    let render = |culling: bool| {
        let mut harness = Harness::new(camera.width, camera.height, |world, entity| {
            scenes::spawn_floor_patch(world, scenes::CREASE_FLOOR.0, scenes::CREASE_FLOOR.1);
            scenes::spawn_box(world, Vec3::new(0.0, 0.2, -1.7), Vec3::splat(0.4));
            scenes::spawn_box(world, scenes::CREASE_WALL.0, scenes::CREASE_WALL.1);
            scenes::spawn_box(world, hidden.0, hidden.1);
            let mut camera_entity = world.entity_mut(entity);
            camera_entity.insert((camera.transform, hbao(AoThickness::back_faces())));
            if culling {
                camera_entity.insert(OcclusionCulling);
            }
        });
        // Culling tests against last frame's depth: a few frames for it to settle.
        let frame = harness.render(8);
        let layers = harness.back_face_layers().expect("a back-face texture");
        (frame.ao, layers)
    };
    let (ao, layers) = render(false);
    let (culled_ao, culled) = render(true);
    let hidden_box = Aabb::from_center_size(hidden.0, hidden.1);
    let eye = camera.transform.translation;
    let mut through_hidden = 0;
    for y in 0..camera.height {
        for x in 0..camera.width {
            let i = (y * camera.width + x) as usize;
            assert!(
                (layers.nearest[i] - culled.nearest[i]).abs() <= 1e-6,
                "({x}, {y}): nearest {} without culling, {} with",
                layers.nearest[i],
                culled.nearest[i]
            );
            let crosses = hidden_box.exit(eye, camera.pixel_ray(x, y)).is_some();
            let differs = (layers.farthest[i] - culled.farthest[i]).abs() > 1e-6;
            assert!(
                crosses || !differs,
                "({x}, {y}): farthest {} without culling, {} with, off the hidden cube",
                layers.farthest[i],
                culled.farthest[i]
            );
            through_hidden += usize::from(crosses && differs);
        }
    }
    assert!(
        through_hidden >= 100,
        "{through_hidden} pixels lost the hidden cube"
    );
    let worst = crate::harness::max_abs_difference(&ao, &culled_ao);
    assert!(worst <= 1e-6, "AO differs by {worst} with culling");
}

/// The visibility bitmask, pixel by pixel against the CPU twin (`hbao_model`), where sparse
/// samples meet solids of finite depth: the crease with a 0.3 m crate on the floor and a 0.5 m
/// plank floating 0.25 m above it, 4 directions of 4 steps (the low preset, where samples are
/// sparsest), a constant 0.1 m thickness, on the floor within the radius of either. The two
/// differ by float rounding alone (exact depth at pixel centres, the same arithmetic), which
/// flips one of 32 sectors of one of 2 slices (0.016) on few pixels: mean |error| 0.0003
/// measured, and the bound 0.002 lets one pixel in eight flip; flips go either way, so each
/// region's mean stays within 0.001. Caught: the arc up to where a solid leaves the radius
/// dropped from the shader (mutation `bitmask-exit-crossing-dropped`).
#[test]
fn bitmask_matches_its_cpu_twin_beside_a_crate_and_under_a_plank() {
    use crate::hbao_model::{Sampling, predicted_hbao};
    use crate::ssao_model::crease_solids;

    let camera = scenes::crease_camera();
    let crate_box = Aabb::from_center_size(Vec3::new(-0.45, 0.15, -1.1), Vec3::splat(0.3));
    let plank = Aabb::from_center_size(Vec3::new(0.45, 0.25, -1.1), Vec3::new(0.5, 0.04, 0.5));
    let mut boxes = crease_solids();
    boxes.extend([crate_box, plank]);
    let mut harness = Harness::new(camera.width, camera.height, move |world, entity| {
        scenes::crease_scene(world, entity, 1500.0, 0.0);
        for solid in [crate_box, plank] {
            scenes::spawn_box(world, (solid.min + solid.max) / 2.0, solid.max - solid.min);
        }
    });
    let settings = HbaoSettings {
        directions: 4,
        steps: 4,
        ..HbaoSettings::default().with_counts(8, 12)
    };
    harness.camera_mut().insert(
        AmbientOcclusion::hbao(settings)
            .with_resolution(AoResolution::Full)
            .with_blur(AoBlur::None)
            .with_thickness(AoThickness::Constant(0.1)),
    );
    let frame = harness.render(4);
    let eye = camera.transform.translation;
    // Visible floor pixels within the radius (horizontally) of the crate or the plank.
    let near = |solid: &Aabb, p: Vec3| {
        let closest = p.clamp(solid.min, solid.max);
        Vec2::new(p.x - closest.x, p.z - closest.z).length() < settings.radius
    };
    let floor = |eye: Vec3, ray: Vec3| -eye.y / ray.y;
    let pixels = plane_pixels(&camera, &frame, floor, |p| {
        near(&crate_box, p) || near(&plank, p)
    });
    let (mut by_crate, mut by_plank) = (Vec::new(), Vec::new());
    let mut errors = Vec::new();
    for i in pixels {
        let (x, y) = (i as u32 % camera.width, i as u32 / camera.width);
        let sampling = Sampling::Shader(None);
        let Some(twin) = predicted_hbao(
            &camera,
            &boxes,
            &settings,
            Vec3::Y,
            (x, y),
            sampling,
            Some(0.1),
        ) else {
            continue;
        };
        let gpu = frame.ao[i];
        errors.push((gpu - twin).abs());
        let ray = camera.pixel_ray(x, y);
        match near(&crate_box, eye + ray * floor(eye, ray)) {
            true => by_crate.push((gpu, twin)),
            false => by_plank.push((gpu, twin)),
        }
    }
    let mean_abs = errors.iter().sum::<f32>() / errors.len() as f32;
    println!(
        "{} floor pixels: mean |gpu - twin| {mean_abs:.4}",
        errors.len()
    );
    assert!(mean_abs < 0.002, "mean |gpu - twin| {mean_abs}");
    for (name, region) in [("by the crate", &by_crate), ("by the plank", &by_plank)] {
        let count = region.len() as f32;
        let gpu = region.iter().map(|r| r.0).sum::<f32>() / count;
        let twin = region.iter().map(|r| r.1).sum::<f32>() / count;
        println!("{name} ({count} px): gpu {gpu:.4}, twin {twin:.4}");
        assert!(region.len() > 300, "{name}: {} pixels", region.len());
        assert!(
            (gpu - twin).abs() < 0.001,
            "{name}: gpu {gpu} vs twin {twin}"
        );
    }
}
