//! The report's temporal rows: a configuration with a history ([`AoTemporal`]) scored against
//! the ray-traced reference after exact numbers of frames on a still camera, and frame by frame
//! along a scripted orbit, each frame against its own reference, beside the same configuration
//! without a history on the same path. Values are read from the GPU the frame they are made
//! (no readback lag), so "after 4 frames" means exactly 4.

use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::diagnostic::FrameCount;
use bevy::prelude::*;

use super::Harness;
use crate::ground_truth::{
    ReferenceAo, ReferenceCamera, ReferenceScene, ReferenceSettings, render_reference,
};
use crate::metrics::{AoImage, SurfaceMetrics, compare_surface};
use crate::report::{CameraMotion, HistoryScore, MISMATCH_TOLERANCE, target_image};
use bevy_ao::inspect::AoOutputImage;
use bevy_ao::{AmbientOcclusion, AoTemporal};

/// The history lengths a still camera is scored at.
pub const STILL_FRAMES: [u32; 4] = [1, 4, 8, 16];
/// Frames along the camera path (each scored against its own reference).
pub const PATH_FRAMES: u32 = 24;
/// The path orbits a point this far ahead of the camera (metres) about the vertical...
pub const PATH_PIVOT_DISTANCE: f32 = 4.0;
/// ... by this many degrees a frame: about 2 pixels a frame near the pivot at 320x180 (12 at
/// 1920x1080), the motion of a slowly walking player.
pub const PATH_DEGREES_PER_FRAME: f32 = 0.5;

/// The camera pose `frame` frames along the orbit that starts at `start`.
pub fn path_pose(start: Transform, frame: u32) -> Transform {
    let pivot = start.translation + start.forward() * PATH_PIVOT_DISTANCE;
    let turn = Quat::from_rotation_y((PATH_DEGREES_PER_FRAME * frame as f32).to_radians());
    let mut pose = start;
    pose.rotate_around(pivot, turn);
    pose
}

/// One scored frame: its metrics and the sum and sum of squares of |AO - reference| on the
/// pixels where the history started over in that frame, with the count of those pixels.
#[derive(Clone, Copy, Debug)]
struct FrameScore {
    surface: SurfaceMetrics,
    disoccluded: (f64, f64, usize),
}

/// A reference as the scores read it: the traced AO and the pixels scored against it (sky and
/// surfaces the rasteriser sees otherwise masked), computed once.
struct Scored {
    truth: AoImage,
    mask: Vec<bool>,
}

/// The references of a scene's still camera and path, traced once per scene and shared by
/// every configuration.
pub struct PathReferences {
    /// The still camera's.
    still: Scored,
    /// One per path frame.
    frames: Vec<Scored>,
}

/// A temporal configuration's rows: the still camera after each of [`STILL_FRAMES`], the
/// path, and the same configuration without a history on the path.
#[derive(Clone, Debug)]
pub struct TemporalScores {
    /// `(frames, metrics)` on the still camera.
    pub still: Vec<(u32, SurfaceMetrics)>,
    /// The path: the per-frame means of every metric, and what [`HistoryScore`] holds.
    pub path: (SurfaceMetrics, HistoryScore),
    /// The configuration without a history on the same path, its disoccluded error taken on
    /// the history's disoccluded pixels.
    pub single_frame_path: (SurfaceMetrics, HistoryScore),
}

/// Scores `settings` (with a history) on the scene in `harness`'s world, seen from `pose`, at
/// `size`, against references of `rays_per_pixel` rays at `radius`. `references` caches the
/// still camera's and the path's references across configurations of one scene (pass `None`
/// at a new scene).
pub fn score(
    harness: &mut Harness,
    settings: AmbientOcclusion,
    pose: Transform,
    size: UVec2,
    reference: (&ReferenceScene, f32, u32),
    references: &mut Option<PathReferences>,
) -> Result<TemporalScores, String> {
    if !settings.reads_motion_vectors() {
        return Err("score: the settings keep no history".into());
    }
    // The path's references first, from a camera of their own, so that the measured camera
    // starts with no history.
    if references.is_none() {
        let camera = spawn_camera(harness, settings, pose, size);
        // A frame for the camera's image and projection, another for its copy to hold it.
        harness.update();
        harness.update();
        let still = trace(harness, camera, reference)?;
        let mut frames = Vec::new();
        for frame in 1..=PATH_FRAMES {
            move_camera(harness, camera, path_pose(pose, frame));
            harness.update();
            frames.push(trace(harness, camera, reference)?);
        }
        harness.app.world_mut().despawn(camera);
        *references = Some(PathReferences { still, frames });
    }
    let references = references.as_ref().unwrap();
    // Still: from the first frame of the camera's history.
    let camera = spawn_camera(harness, settings, pose, size);
    let max_frames = settings
        .temporal
        .max_frames()
        .ok_or("score: the settings keep no history")?;
    start_history(harness, camera, max_frames)?;
    let mut still = Vec::new();
    for frame in 1..=*STILL_FRAMES.last().unwrap() {
        if frame > 1 {
            harness.update();
        }
        if STILL_FRAMES.contains(&frame) {
            let (ao, _) = output(harness, camera)?;
            still.push((frame, surface(&ao, &references.still)?));
        }
    }
    // The path, continuing from the still camera's converged history.
    let mut path = Vec::new();
    let mut disoccluded_masks = Vec::new();
    for (frame, scored) in (1..=PATH_FRAMES).zip(&references.frames) {
        move_camera(harness, camera, path_pose(pose, frame));
        harness.update();
        let (ao, _) = output(harness, camera)?;
        let mask = disoccluded_pixels(harness, camera, size)?;
        path.push(frame_score(&ao, scored, &mask)?);
        disoccluded_masks.push(mask);
    }
    // The same settings without a history, on the same path.
    harness
        .app
        .world_mut()
        .entity_mut(camera)
        .insert(settings.with_temporal(AoTemporal::Off));
    move_camera(harness, camera, pose);
    for _ in 0..4 {
        harness.update();
    }
    let mut single = Vec::new();
    for ((frame, scored), mask) in (1..=PATH_FRAMES)
        .zip(&references.frames)
        .zip(&disoccluded_masks)
    {
        move_camera(harness, camera, path_pose(pose, frame));
        harness.update();
        let (ao, _) = output(harness, camera)?;
        single.push(frame_score(&ao, scored, mask)?);
    }
    harness.app.world_mut().despawn(camera);
    Ok(TemporalScores {
        still,
        path: summarise(&path),
        single_frame_path: summarise(&single),
    })
}

/// A camera of its own rendering `size` pixels into an image, with an [`AoOutputImage`].
fn spawn_camera(
    harness: &mut Harness,
    settings: AmbientOcclusion,
    pose: Transform,
    size: UVec2,
) -> Entity {
    let world = harness.app.world_mut();
    let target = world
        .resource_mut::<Assets<Image>>()
        .add(target_image(size));
    let ao_image = world
        .resource_mut::<Assets<Image>>()
        .add(AoOutputImage::new_image(size.x, size.y));
    world
        .spawn((
            Camera3d::default(),
            Camera {
                order: 2000,
                clear_color: ClearColorConfig::Custom(Color::BLACK),
                ..default()
            },
            RenderTarget::Image(target.into()),
            Msaa::Off,
            Tonemapping::None,
            AoOutputImage(ao_image),
            pose,
            settings,
        ))
        .id()
}

fn move_camera(harness: &mut Harness, camera: Entity, pose: Transform) {
    harness.app.world_mut().entity_mut(camera).insert(pose);
}

/// Renders until the camera's history runs, then starts it over at stratum 0 of its sample
/// sequence: the frame counter jumps to the frame before a multiple of the history's length, and
/// the history, which continues only over consecutive frames, begins again there. Without this a
/// history's first frame takes stratum `frame_count % max_frames`, whatever the counter was when
/// its row came up, so first frames of different rows (or runs) sampled different slices.
fn start_history(harness: &mut Harness, camera: Entity, max_frames: u32) -> Result<(), String> {
    let started = (0..8).any(|_| {
        harness.update();
        history_just_started(harness, camera)
    });
    if !started {
        return Err("the camera's history never started".into());
    }
    let now = harness.app.world().resource::<FrameCount>().0;
    // The next multiple of `max_frames` that is not the very next frame, so the count jumps.
    let first = (now / max_frames + 1) * max_frames;
    let first = if first == now + 1 {
        first + max_frames
    } else {
        first
    };
    // Bevy counts up in the main world's `Last`, before extraction: the next frame is `first`.
    harness.app.world_mut().resource_mut::<FrameCount>().0 = first - 1;
    harness.update();
    match history_just_started(harness, camera) {
        true => Ok(()),
        false => Err(format!("the history did not start over at frame {first}")),
    }
}

/// Whether the camera's history is in its first frame: every surface texel's count is 1.
fn history_just_started(harness: &mut Harness, camera: Entity) -> bool {
    harness
        .history_of(camera)
        .is_some_and(|(_, _, texels)| texels.iter().map(|t| t.frames).max() == Some(1))
}

/// The reference for the camera's pose in the last frame, masked by that frame's rasterised
/// depth.
fn trace(
    harness: &mut Harness,
    camera: Entity,
    (scene, radius, rays_per_pixel): (&ReferenceScene, f32, u32),
) -> Result<Scored, String> {
    let view =
        ReferenceCamera::from_world(harness.app.world(), camera).map_err(|e| e.to_string())?;
    let (_, depth) = output(harness, camera)?;
    let settings = ReferenceSettings {
        radius,
        rays_per_pixel,
        seed: 1,
    };
    let reference: ReferenceAo = render_reference(scene, &view, &settings);
    Ok(Scored {
        mask: reference.scored_mask(&depth, MISMATCH_TOLERANCE),
        truth: AoImage::new(reference.width, reference.height, reference.ao)
            .map_err(|e| e.to_string())?,
    })
}

fn output(harness: &mut Harness, camera: Entity) -> Result<(Vec<f32>, Vec<f32>), String> {
    harness
        .output_now(camera)
        .ok_or_else(|| "the AO output image is not on the GPU yet".to_string())
}

/// Per pixel of the viewport: whether its history started over this frame (a surface texel of
/// the AO's grid whose count is 1; at half resolution a pixel takes its texel's).
fn disoccluded_pixels(
    harness: &mut Harness,
    camera: Entity,
    size: UVec2,
) -> Result<Vec<bool>, String> {
    let (width, _, texels) = harness
        .history_of(camera)
        .ok_or("the camera keeps no history")?;
    let half = width < size.x;
    Ok((0..size.x * size.y)
        .map(|i| {
            let (x, y) = (i % size.x, i / size.x);
            let (tx, ty) = match half {
                true => (x / 2, y / 2),
                false => (x, y),
            };
            texels[(ty * width + tx) as usize].frames == 1
        })
        .collect())
}

fn surface(ao: &[f32], reference: &Scored) -> Result<SurfaceMetrics, String> {
    let (width, height) = (reference.truth.width, reference.truth.height);
    let image = AoImage::new(width, height, ao.to_vec()).map_err(|e| e.to_string())?;
    compare_surface(&image, &reference.truth, &reference.mask).map_err(|e| e.to_string())
}

fn frame_score(ao: &[f32], reference: &Scored, disoccluded: &[bool]) -> Result<FrameScore, String> {
    let errors: Vec<f64> = (0..ao.len())
        .filter(|&i| reference.mask[i] && disoccluded[i])
        .map(|i| f64::from((ao[i] - reference.truth.data[i]).abs()))
        .collect();
    Ok(FrameScore {
        surface: surface(ao, reference)?,
        disoccluded: (
            errors.iter().sum(),
            errors.iter().map(|e| e * e).sum(),
            errors.len(),
        ),
    })
}

/// The per-frame mean of every metric, the lowest skill, and the mean error over every
/// disoccluded pixel of the path.
fn summarise(frames: &[FrameScore]) -> (SurfaceMetrics, HistoryScore) {
    let n = frames.len() as f64;
    let mean = |field: fn(&SurfaceMetrics) -> f64| {
        frames.iter().map(|f| field(&f.surface)).sum::<f64>() / n
    };
    let surface = SurfaceMetrics {
        pixels: (frames.iter().map(|f| f.surface.pixels).sum::<usize>() as f64 / n) as usize,
        rmse_surface: mean(|s| s.rmse_surface),
        rmse_occluded: mean(|s| s.rmse_occluded),
        bias_occluded: mean(|s| s.bias_occluded),
        occluded_share: mean(|s| s.occluded_share),
        false_occlusion: mean(|s| s.false_occlusion),
        skill: mean(|s| s.skill),
    };
    let (sum, squares, count) = frames.iter().fold((0.0, 0.0, 0), |(s, q, c), f| {
        (
            s + f.disoccluded.0,
            q + f.disoccluded.1,
            c + f.disoccluded.2,
        )
    });
    let n = count as f64;
    // The standard error of the mean error: its noise, for comparing two rows' errors.
    let standard_error = (count > 1).then(|| {
        let mean = sum / n;
        ((squares / n - mean * mean).max(0.0) / (n - 1.0)).sqrt()
    });
    let score = HistoryScore {
        camera: CameraMotion::Path,
        frames: frames.len() as u32,
        skill_min: frames.iter().map(|f| f.surface.skill).reduce(f64::min),
        disoccluded_error: (count > 0).then(|| sum / n),
        disoccluded_pixels: Some(count as u64),
        disoccluded_error_se: standard_error,
    };
    (surface, score)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bug guarded: the disoccluded error or its noise taken per frame instead of per pixel
    /// (a frame of 1 pixel would weigh as much as one of 3), or a population deviation where
    /// the mean's standard error is meant. Frames of errors {0.1} and {0.2, 0.3, 0.4}: mean
    /// 0.25 over 4 pixels, sample deviation 0.1291, standard error 0.0645.
    #[test]
    fn the_disoccluded_error_is_a_mean_over_pixels_with_its_standard_error() {
        let surface = SurfaceMetrics {
            pixels: 10,
            rmse_surface: 0.1,
            rmse_occluded: 0.1,
            bias_occluded: 0.0,
            occluded_share: 0.5,
            false_occlusion: 0.0,
            skill: 0.8,
        };
        let frame = |errors: &[f64]| FrameScore {
            surface,
            disoccluded: (
                errors.iter().sum(),
                errors.iter().map(|e| e * e).sum(),
                errors.len(),
            ),
        };
        let (_, history) = summarise(&[frame(&[0.1]), frame(&[0.2, 0.3, 0.4])]);
        assert_eq!(history.disoccluded_pixels, Some(4));
        assert!((history.disoccluded_error.unwrap() - 0.25).abs() < 1e-12);
        let se = history.disoccluded_error_se.unwrap();
        assert!((se - 0.129_099 / 2.0).abs() < 1e-5, "{se}");
        // One pixel has no spread to speak of.
        let (_, one) = summarise(&[frame(&[0.1])]);
        assert_eq!(one.disoccluded_error_se, None);
    }
}
