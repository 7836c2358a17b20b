//! The image over time on a still camera with TAA (Bevy's recommended camera for AO, with
//! `Msaa::Off`), lit by ambient light only so that the lit image follows the AO: the ruler of
//! flicker and grain (`metrics::temporal`) that per-frame skill cannot see. The harness's own
//! camera is measured; every row starts from the same camera (TAA's history reset, no AO and
//! no prepass left from the row before) and settles for [`SETTLE_FRAMES`].
//!
//! - Flicker is taken on the *stable* pixels, whose lit value without AO changes by under
//!   [`STABLE_LEVELS`] RMS from frame to frame (TAA's jitter alone moves the pixels along
//!   edges, which no AO setting causes): of the AO texture, and of the lit image in levels of
//!   255 of sRGB-encoded luminance, as a display shows it.
//! - Grain is taken of the frames' mean against a ray-traced reference at the row's radius, on
//!   the pixels it scores: of the AO texture, and of the lit image
//!   against the image without AO times the reference's AO. The reference is the mean of two
//!   seeds; its own noise (half the grain of one seed against the other) is taken out in
//!   quadrature.

use bevy::anti_alias::taa::TemporalAntiAliasing;
use bevy::core_pipeline::prepass::{
    DeferredPrepass, DepthPrepass, MotionVectorPrepass, NormalPrepass,
};
use bevy::pbr::ScreenSpaceAmbientOcclusion;
use bevy::prelude::*;

use super::{Frame, Harness, luminance};
use crate::ground_truth::{ReferenceCamera, ReferenceScene, ReferenceSettings, render_reference};
use crate::metrics::temporal::{flicker, grain};
use crate::metrics::{AoImage, MetricsError, SurfaceMetrics, compare_surface};
use crate::report::MISMATCH_TOLERANCE;
use bevy_ao::AmbientOcclusion;

/// Frames rendered after a row starts before measuring: TAA blends about a tenth of a frame in,
/// and the AO's own history is 16 frames long.
pub const SETTLE_FRAMES: u32 = 60;
/// Consecutive frames measured once a row settled.
pub const MEASURED_FRAMES: usize = 16;
/// A surface pixel is stable when, without AO, its lit value changes by less than this many
/// levels RMS from frame to frame.
pub const STABLE_LEVELS: f64 = 0.5;
/// The camera's ambient light (`AmbientLight::brightness`), the scenes' own.
pub const AMBIENT_BRIGHTNESS: f32 = 1500.0;

/// What one row's frames on the still TAA camera scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StillTaaScore {
    /// Flicker of the AO texture on the stable pixels; `None` without AO.
    pub ao_flicker: Option<f64>,
    /// Flicker of the lit image on the stable pixels, in levels.
    pub lit_flicker: f64,
    /// Share of surface pixel-frames whose lit value changes by more than 4 levels.
    pub lit_over_4_levels: f64,
    /// Grain of the frames' mean AO texture against the reference; `None` without AO.
    pub ao_grain: Option<f64>,
    /// Grain of the frames' mean lit image against the reference's, in levels.
    pub lit_grain: f64,
    /// The last frame's AO texture against the reference; `None` without AO.
    pub last_frame: Option<SurfaceMetrics>,
    /// The frames' mean AO texture against the reference (what TAA's history converges to at
    /// best); `None` without AO.
    pub converged: Option<SurfaceMetrics>,
}

/// What every row's grain is measured against.
struct GrainReference {
    /// The reference's AO (two seeds' mean).
    ao: AoImage,
    /// The lit image without AO (the frames' mean, linear luminance) times the reference's AO,
    /// in display levels.
    lit: AoImage,
    /// The pixels the reference scores (sky and silhouettes the rasteriser sees otherwise out).
    scored: Vec<bool>,
    /// The grain of the reference's own noise in `ao` and in `lit`: half the grain of one
    /// seed's reference against the other's (the mean of two halves each one's variance, their
    /// difference doubles it).
    noise: (f64, f64),
}

/// The ruler of one scene and camera: its stable pixels and its references.
pub struct StillTaaRuler {
    surfaces: Vec<bool>,
    stable: Vec<bool>,
    /// One per radius, with its radius.
    references: Vec<(f32, GrainReference)>,
    /// Every light's brightness before the ruler darkened it, to put back.
    lights: Vec<(Entity, f32)>,
}

fn error(e: MetricsError) -> String {
    e.to_string()
}

/// Linear luminance in levels of 255 of its sRGB encoding.
fn display_level(linear: f32) -> f32 {
    Srgba::gamma_function_inverse(linear.clamp(0.0, 1.0)) * 255.0
}

/// sRGB-encoded luminance in levels of 255.
fn display_levels(frame: &Frame) -> Vec<f32> {
    frame
        .lit
        .iter()
        .map(|c| display_level(luminance(*c)))
        .collect()
}

/// Each pixel's mean over the frames, as an image.
fn mean_image(frames: &[Frame], values: impl Fn(&Frame) -> Vec<f32>) -> Result<AoImage, String> {
    let mut sum = vec![0.0f64; frames[0].ao.len()];
    for frame in frames {
        for (s, v) in sum.iter_mut().zip(values(frame)) {
            *s += f64::from(v);
        }
    }
    let n = frames.len() as f64;
    let data = sum.into_iter().map(|s| (s / n) as f32).collect();
    AoImage::new(frames[0].width, frames[0].height, data).map_err(error)
}

/// The frames' values as images.
fn images(frames: &[Frame], values: impl Fn(&Frame) -> Vec<f32>) -> Result<Vec<AoImage>, String> {
    frames
        .iter()
        .map(|f| AoImage::new(f.width, f.height, values(f)).map_err(error))
        .collect()
}

/// Each pixel's RMS change between consecutive images.
fn pixel_flicker(images: &[AoImage]) -> Vec<f64> {
    let mut squared = vec![0.0f64; images[0].data.len()];
    for pair in images.windows(2) {
        let changes = pair[0].data.iter().zip(&pair[1].data);
        for (sum, (a, b)) in squared.iter_mut().zip(changes) {
            *sum += f64::from(b - a).powi(2);
        }
    }
    let pairs = (images.len() - 1) as f64;
    squared.into_iter().map(|s| (s / pairs).sqrt()).collect()
}

/// `measured` with the reference's noise `floor` taken out in quadrature.
fn without_noise(measured: f64, floor: f64) -> f64 {
    (measured * measured - floor * floor).max(0.0).sqrt()
}

/// Puts the still TAA camera's components on the harness camera, with `ao` (ours or Bevy's,
/// through `apply`) or none, and TAA's history reset.
fn start_row(harness: &mut Harness, apply: &dyn Fn(&mut EntityWorldMut)) {
    let mut camera = harness.camera_mut();
    camera.remove::<(
        AmbientOcclusion,
        ScreenSpaceAmbientOcclusion,
        bevy_ao::AoBudget,
        bevy_ao::inspect::AoFloorPass,
        TemporalAntiAliasing,
        NormalPrepass,
        DepthPrepass,
        MotionVectorPrepass,
        DeferredPrepass,
    )>();
    camera.insert((Msaa::Off, TemporalAntiAliasing { reset: true }));
    apply(&mut camera);
}

/// The frames of a row after it settled.
fn capture(
    harness: &mut Harness,
    frames: usize,
    apply: &dyn Fn(&mut EntityWorldMut),
) -> Result<Vec<Frame>, String> {
    start_row(harness, apply);
    for _ in 0..SETTLE_FRAMES {
        harness.update();
    }
    let mut captured = Vec::new();
    for _ in 0..frames * 4 {
        captured.extend(harness.next_readback());
        if captured.len() == frames {
            return Ok(captured);
        }
    }
    Err(format!(
        "only {} of {frames} frames read back",
        captured.len()
    ))
}

impl StillTaaRuler {
    /// The ruler for the harness camera's view of the scene in its world: darkens every light
    /// but the ambient one (put back by [`StillTaaRuler::finish`]), finds the surfaces (from a
    /// frame with AO: one without copies no depth out) and the stable pixels (from frames
    /// without AO), and traces two references of `rays_per_pixel` rays at each of `radii`
    /// (metres). The camera gets an ambient light of [`AMBIENT_BRIGHTNESS`].
    pub fn new(harness: &mut Harness, rays_per_pixel: u32, radii: &[f32]) -> Result<Self, String> {
        if radii.is_empty() {
            return Err("the still TAA ruler needs at least one radius".into());
        }
        harness.camera_mut().insert(AmbientLight {
            brightness: AMBIENT_BRIGHTNESS,
            ..default()
        });
        let world = harness.app.world_mut();
        let mut lights = Vec::new();
        let mut query = world.query::<(
            Entity,
            Option<&mut DirectionalLight>,
            Option<&mut PointLight>,
            Option<&mut SpotLight>,
        )>();
        for (entity, directional, point, spot) in query.iter_mut(world) {
            if let Some(mut light) = directional {
                lights.push((entity, light.illuminance));
                light.illuminance = 0.0;
            } else if let Some(mut light) = point {
                lights.push((entity, light.intensity));
                light.intensity = 0.0;
            } else if let Some(mut light) = spot {
                lights.push((entity, light.intensity));
                light.intensity = 0.0;
            }
        }
        let probe = capture(harness, 1, &|camera| {
            camera.insert(AmbientOcclusion::default());
        })?;
        let surfaces: Vec<bool> = probe[0].depth.iter().map(|d| *d > 0.0).collect();
        let off = capture(harness, MEASURED_FRAMES, &|_| {})?;
        let stable: Vec<bool> = pixel_flicker(&images(&off, display_levels)?)
            .iter()
            .zip(&surfaces)
            .map(|(f, s)| *s && *f < STABLE_LEVELS)
            .collect();
        let references = radii
            .iter()
            .map(|&radius| {
                let reference = grain_reference(harness, radius, rays_per_pixel, &probe[0], &off);
                Ok((radius, reference?))
            })
            .collect::<Result<_, String>>()?;
        Ok(Self {
            surfaces,
            stable,
            references,
            lights,
        })
    }

    /// Surface pixels, and those of them that are stable.
    pub fn pixel_counts(&self) -> (usize, usize) {
        let count = |mask: &[bool]| mask.iter().filter(|m| **m).count();
        (count(&self.surfaces), count(&self.stable))
    }

    /// The reference's own grain in AO and in lit levels at its first radius, taken out of
    /// every row's.
    pub fn reference_noise(&self) -> (f64, f64) {
        self.references[0].1.noise
    }

    /// Measures one row against the reference at `radius` (the nearest traced): `apply` puts
    /// its AO on the camera (nothing: no AO); `has_ao` says whether it copies an AO texture out.
    pub fn measure(
        &self,
        harness: &mut Harness,
        radius: f32,
        has_ao: bool,
        apply: &dyn Fn(&mut EntityWorldMut),
    ) -> Result<StillTaaScore, String> {
        let frames = capture(harness, MEASURED_FRAMES, apply)?;
        let (_, reference) = self
            .references
            .iter()
            .min_by(|a, b| (a.0 - radius).abs().total_cmp(&(b.0 - radius).abs()))
            .expect("the ruler has a reference");
        let lit = images(&frames, display_levels)?;
        let over: usize = lit
            .windows(2)
            .map(|pair| {
                (pair[0].data.iter().zip(&pair[1].data).zip(&self.surfaces))
                    .filter(|((a, b), s)| **s && (*a - *b).abs() > 4.0)
                    .count()
            })
            .sum();
        let surface_frames = (lit.len() - 1) * self.pixel_counts().0.max(1);
        let lit_mean = mean_image(&frames, display_levels)?;
        let lit_grain = grain(&lit_mean, &reference.lit, &reference.scored).map_err(error)?;
        let mut score = StillTaaScore {
            ao_flicker: None,
            lit_flicker: flicker(&lit, &self.stable).map_err(error)?,
            lit_over_4_levels: over as f64 / surface_frames as f64,
            ao_grain: None,
            lit_grain: without_noise(lit_grain, reference.noise.1),
            last_frame: None,
            converged: None,
        };
        if has_ao {
            let ao = images(&frames, |f| f.ao.clone())?;
            let ao_mean = mean_image(&frames, |f| f.ao.clone())?;
            let ao_grain = grain(&ao_mean, &reference.ao, &reference.scored).map_err(error)?;
            let compare = |image: &AoImage| {
                compare_surface(image, &reference.ao, &reference.scored).map_err(error)
            };
            score.ao_flicker = Some(flicker(&ao, &self.stable).map_err(error)?);
            score.ao_grain = Some(without_noise(ao_grain, reference.noise.0));
            score.last_frame = Some(compare(ao.last().expect("frames were captured"))?);
            score.converged = Some(compare(&ao_mean)?);
        }
        Ok(score)
    }

    /// Puts the lights back and takes TAA off the camera.
    pub fn finish(self, harness: &mut Harness) {
        start_row(harness, &|_| {});
        harness.camera_mut().remove::<TemporalAntiAliasing>();
        let world = harness.app.world_mut();
        for (entity, brightness) in self.lights {
            let Ok(mut light) = world.get_entity_mut(entity) else {
                continue;
            };
            if let Some(mut directional) = light.get_mut::<DirectionalLight>() {
                directional.illuminance = brightness;
            } else if let Some(mut point) = light.get_mut::<PointLight>() {
                point.intensity = brightness;
            } else if let Some(mut spot) = light.get_mut::<SpotLight>() {
                spot.intensity = brightness;
            }
        }
    }
}

/// The reference of the camera's view at `radius` (two seeds), and the lit image it implies.
fn grain_reference(
    harness: &mut Harness,
    radius: f32,
    rays_per_pixel: u32,
    probe: &Frame,
    off: &[Frame],
) -> Result<GrainReference, String> {
    let scene = ReferenceScene::from_world(harness.app.world_mut()).map_err(|e| e.to_string())?;
    let view = ReferenceCamera::from_world(harness.app.world(), harness.camera)
        .map_err(|e| e.to_string())?;
    let trace = |seed| {
        let settings = ReferenceSettings {
            radius,
            rays_per_pixel,
            seed,
        };
        render_reference(&scene, &view, &settings)
    };
    let (first, second) = (trace(1), trace(2));
    let scored = first.scored_mask(&probe.depth, MISMATCH_TOLERANCE);
    let unoccluded = mean_image(off, |f| f.lit.iter().map(|c| luminance(*c)).collect())?;
    let image = |data| AoImage::new(view.width, view.height, data).map_err(error);
    let lit = |ao: &[f32]| {
        let levels = (unoccluded.data.iter().zip(ao)).map(|(l, ao)| display_level(l * ao));
        image(levels.collect())
    };
    let (first_ao, second_ao) = (image(first.ao.clone())?, image(second.ao.clone())?);
    let noise = (
        grain(&first_ao, &second_ao, &scored).map_err(error)? / 2.0,
        grain(&lit(&first.ao)?, &lit(&second.ao)?, &scored).map_err(error)? / 2.0,
    );
    let mean: Vec<f32> = (first.ao.iter().zip(&second.ao))
        .map(|(a, b)| (a + b) / 2.0)
        .collect();
    Ok(GrainReference {
        lit: lit(&mean)?,
        ao: image(mean)?,
        scored,
        noise,
    })
}
