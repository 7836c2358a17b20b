//! The sweep as a state machine in the app's `Update`: one step per (configuration,
//! resolution), on a camera the sweep spawns and despawns itself.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::pbr::ScreenSpaceAmbientOcclusionQualityLevel;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::render_resource::TextureFormat;
use bevy::render::renderer::{RenderAdapter, RenderDevice};

use super::{BUDGET_FRAMES, SweepConfig, SweepPlan};
use crate::ground_truth::ReferenceCamera;
use bevy_ao::diagnostics::{AoPass, AoTimings, TimingStats};
use bevy_ao::inspect::AoOutputImage;
use bevy_ao::{AoBudget, AoBudgetState, AoBudgetStatus, AoDiagnosticsPlugin, AoQuality};

/// Frames after a step's change before an AO readback counts (the readback lags the change).
const CAPTURE_AFTER_FRAMES: u32 = 4;
/// Camera order of the sweep camera, after any camera a game is likely to have.
const SWEEP_CAMERA_ORDER: isize = 1000;
/// Frames a budget step may take to settle and be timed before the sweep records what it has
/// (each rung needs the timings' warm-up and the controller's samples; a climb takes a few).
const BUDGET_FRAME_LIMIT: u32 = 600;

/// Runs [`Sweep`]s (adds [`AoDiagnosticsPlugin`] if missing).
#[derive(Default)]
pub struct SweepPlugin;

impl Plugin for SweepPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<AoDiagnosticsPlugin>() {
            app.add_plugins(AoDiagnosticsPlugin);
        }
        app.init_resource::<Sweep>()
            .add_systems(Update, drive_sweep);
    }
}

/// One measured step.
#[derive(Clone, Debug)]
pub struct SweepRow {
    /// What the camera ran.
    pub config: SweepConfig,
    /// Viewport width in pixels.
    pub width: u32,
    /// Viewport height in pixels.
    pub height: u32,
    /// GPU time statistics per AO pass (in the configuration's pass order).
    pub passes: Vec<(AoPass, Option<TimingStats>)>,
    /// Median wall-clock time between frames while sampling, in ms (every camera's work; on a
    /// CPU driver an independent check of the GPU spans).
    pub frame_ms: f64,
    /// AO per pixel at the error resolution, row-major, top row first.
    pub ao: Option<Vec<f32>>,
    /// Bytes of this crate's AO textures per pixel ([`SweepConfig::bytes_per_pixel`]).
    pub bytes_per_pixel: Option<f64>,
    /// The format of this crate's AO textures on the device (`None` for Bevy's SSAO).
    pub ao_format: Option<TextureFormat>,
    /// What a [`SweepConfig::Budget`] step's budget did (`None` for every other step).
    pub budget: Option<BudgetOutcome>,
}

/// Where a budget step's [`AoBudget`] went: the row's passes are its rung's, timed over
/// [`BUDGET_FRAMES`] frames once it settled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BudgetOutcome {
    /// The budget in ms: the multiple of Bevy's SSAO High's median time at the step's
    /// resolution in the same run.
    pub budget_ms: f64,
    /// The rung it settled on (the last it ran, if it never settled).
    pub rung: AoQuality,
    /// Frames from the step's start until the budget last settled; `None`: it did not stand
    /// settled when the row was recorded.
    pub settled_after_frames: Option<u32>,
    /// Times the rung changed or the budget left its settled state after first settling.
    pub changes_after_settling: u32,
}

impl SweepRow {
    /// Sum of the passes' medians (ms), `None` if a pass has no samples.
    pub fn total_median_ms(&self) -> Option<f64> {
        self.passes
            .iter()
            .map(|(_, s)| s.map(|s| s.median_ms))
            .sum()
    }

    /// Sum of the passes' 95th percentiles (ms): an upper bound of the total's.
    pub fn total_p95_ms(&self) -> Option<f64> {
        self.passes.iter().map(|(_, s)| s.map(|s| s.p95_ms)).sum()
    }

    /// Total median GPU time per pixel in nanoseconds.
    pub fn ns_per_pixel(&self) -> Option<f64> {
        self.total_median_ms()
            .map(|ms| ms * 1e6 / (f64::from(self.width) * f64::from(self.height)))
    }
}

/// A finished sweep.
#[derive(Clone, Debug, Default)]
pub struct SweepResults {
    /// The plan's scene name.
    pub scene: String,
    /// One row per step.
    pub rows: Vec<SweepRow>,
    /// The sweep camera at the error resolution, for the reference.
    pub reference_camera: Option<ReferenceCamera>,
    /// The rasterised view depth at the error resolution (0 on sky), from the first capture:
    /// what the screen-space limit marches against and the reference is checked against.
    pub depth: Option<Vec<f32>>,
}

/// Where a running sweep is.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepProgress {
    /// Steps finished.
    pub done: usize,
    /// Steps in the plan.
    pub total: usize,
    /// The step being measured.
    pub current: String,
}

/// A step in flight.
struct Step {
    index: usize,
    frames: u32,
    frame_times: Vec<f64>,
    last_frame: Instant,
    readback: Option<Entity>,
    /// A budget step's progress.
    budget: Option<BudgetProgress>,
}

impl Step {
    /// The median wall-clock time between the step's sampled frames, in ms.
    fn median_frame_ms(&self) -> f64 {
        TimingStats::of(self.frame_times.iter().copied()).map_or(f64::NAN, |s| s.median_ms)
    }
}

/// How far a budget step is.
struct BudgetProgress {
    budget_ms: f64,
    /// The rung, since when and from which frame the budget has stood settled on it.
    settled: Option<(AoQuality, Instant, u32)>,
    changes_after_settling: u32,
}

/// The sweep in progress, if any: start one with [`Sweep::start`], poll
/// [`Sweep::progress`], collect it with [`Sweep::take_results`].
#[derive(Resource, Default)]
pub struct Sweep {
    plan: Option<SweepPlan>,
    steps: Vec<(usize, UVec2)>,
    step: Option<Step>,
    camera: Option<Entity>,
    captured: Arc<Mutex<Option<Vec<u8>>>>,
    results: SweepResults,
    finished: Option<SweepResults>,
}

impl Sweep {
    /// Starts a plan (replacing any sweep in progress); the next `Update` spawns its camera.
    pub fn start(&mut self, plan: SweepPlan) {
        self.steps = plan.steps();
        self.results = SweepResults {
            scene: plan.scene.clone(),
            ..default()
        };
        self.plan = Some(plan);
        self.step = None;
        self.finished = None;
    }

    /// Whether a sweep is running.
    pub fn is_running(&self) -> bool {
        self.plan.is_some()
    }

    /// How far the running sweep is, `None` when none runs.
    pub fn progress(&self) -> Option<SweepProgress> {
        let plan = self.plan.as_ref()?;
        let done = self.results.rows.len();
        let current = self
            .steps
            .get(done)
            .map(|(c, r)| format!("{} at {}x{}", plan.configs[*c].label(), r.x, r.y))
            .unwrap_or_default();
        Some(SweepProgress {
            done,
            total: self.steps.len(),
            current,
        })
    }

    /// The results of the last finished sweep (once).
    pub fn take_results(&mut self) -> Option<SweepResults> {
        self.finished.take()
    }
}

/// A camera target of the given size (sRGB 8-bit, sampleable, so a UI can show it).
pub fn target_image(size: UVec2) -> Image {
    Image::new_target_texture(size.x, size.y, TextureFormat::Rgba8UnormSrgb, None)
}

/// The rows of a texture readback, without their padding: rows of a readback are padded to
/// 256 bytes (a single row is not).
pub fn unpadded_rows(
    data: &[u8],
    width: u32,
    height: u32,
    bytes_per_pixel: u32,
) -> impl Iterator<Item = &[u8]> {
    let row_bytes = (width * bytes_per_pixel) as usize;
    let stride = if height > 1 {
        row_bytes.div_ceil(256) * 256
    } else {
        row_bytes
    };
    (0..height as usize).map(move |y| &data[y * stride..y * stride + row_bytes])
}

/// Decodes an `Rg32Float` [`AoOutputImage`] readback into (AO, view depth).
pub fn decode_ao_readback(data: &[u8], width: u32, height: u32) -> (Vec<f32>, Vec<f32>) {
    let texels: Vec<[f32; 2]> = unpadded_rows(data, width, height, 8)
        .flat_map(|row| row.chunks_exact(8))
        .map(|t| {
            let value = |i: usize| f32::from_le_bytes([t[i], t[i + 1], t[i + 2], t[i + 3]]);
            [value(0), value(4)]
        })
        .collect();
    texels.iter().map(|&[ao, depth]| (ao, depth)).unzip()
}

fn drive_sweep(world: &mut World) {
    let Some(plan) = world.resource::<Sweep>().plan.clone() else {
        return;
    };
    let camera = match world.resource::<Sweep>().camera {
        Some(camera) if world.get_entity(camera).is_ok() => camera,
        _ => {
            let camera = world
                .spawn((
                    Camera3d::default(),
                    Camera {
                        order: SWEEP_CAMERA_ORDER,
                        clear_color: ClearColorConfig::Custom(Color::BLACK),
                        ..default()
                    },
                    Msaa::Off,
                    Tonemapping::None,
                    plan.camera_pose,
                    Name::new("bevy_ao sweep camera"),
                ))
                .id();
            world.resource_mut::<Sweep>().camera = Some(camera);
            camera
        }
    };
    let index = world.resource::<Sweep>().results.rows.len();
    let Some(&(config_index, size)) = world.resource::<Sweep>().steps.get(index) else {
        finish(world, camera);
        return;
    };
    let config = &plan.configs[config_index];
    let capture = size == plan.error_resolution;
    let started = world
        .resource::<Sweep>()
        .step
        .as_ref()
        .is_some_and(|s| s.index == index);
    if !started {
        begin_step(world, camera, config, size, capture, index);
        return;
    }

    let mut sweep = world.resource_mut::<Sweep>();
    let step = sweep.step.as_mut().unwrap();
    step.frames += 1;
    let now = Instant::now();
    let frames = step.frames;
    if frames > CAPTURE_AFTER_FRAMES {
        step.frame_times
            .push(now.duration_since(step.last_frame).as_secs_f64() * 1000.0);
    }
    step.last_frame = now;
    let budget_step = step.budget.is_some();
    if frames == CAPTURE_AFTER_FRAMES {
        *sweep.captured.lock().unwrap() = None;
    }
    if budget_step {
        drive_budget_step(world, camera, config, size, index);
        return;
    }

    let timings = world.resource::<AoTimings>();
    let passes: Vec<(AoPass, Option<TimingStats>)> = config
        .passes()
        .into_iter()
        .map(|pass| {
            let stats = timings
                .keys_of(camera)
                .find(|k| k.pass == pass && k.width == size.x && k.height == size.y)
                .and_then(|k| timings.stats(k));
            (pass, stats)
        })
        .collect();
    let samples = plan.samples_for(config);
    let timed = passes
        .iter()
        .all(|(_, s)| s.is_some_and(|s| s.count >= samples));
    let sweep = world.resource::<Sweep>();
    let captured = sweep.captured.lock().unwrap().clone();
    let have_capture = !capture || (frames > CAPTURE_AFTER_FRAMES && captured.is_some());
    let limit = timings.warmup_samples as u32 + 3 * samples as u32 + 40;
    if !(timed && have_capture) && frames < limit {
        return;
    }
    if frames >= limit {
        warn!(
            "bevy_ao sweep: {} at {}x{} gave {} of {} samples (timestamps unsupported?)",
            config.label(),
            size.x,
            size.y,
            passes
                .iter()
                .map(|(_, s)| s.map_or(0, |s| s.count))
                .min()
                .unwrap_or(0),
            samples
        );
    }
    let step = sweep.step.as_ref().unwrap();
    let frame_ms = step.median_frame_ms();
    let readback = step.readback;
    let decoded = captured
        .filter(|_| capture)
        .map(|data| decode_ao_readback(&data, size.x, size.y));
    let (ao, depth) = match decoded {
        Some((ao, depth)) => (Some(ao), Some(depth)),
        None => (None, None),
    };
    let ao_format = ao_format(world).filter(|_| !matches!(config, SweepConfig::BevySsao(_)));
    let row = SweepRow {
        config: config.clone(),
        width: size.x,
        height: size.y,
        passes,
        frame_ms,
        ao,
        bytes_per_pixel: ao_format.and_then(|f| config.bytes_per_pixel(size, f)),
        ao_format,
        budget: None,
    };
    let total = row.total_median_ms().unwrap_or(f64::NAN);
    let step_count = sweep.steps.len();
    info!(
        "bevy_ao sweep [{}/{}] {} {} {}x{}: {:.3} ms AO, {:.1} ms frame",
        index + 1,
        step_count,
        plan.scene,
        config.label(),
        size.x,
        size.y,
        total,
        frame_ms
    );
    if capture && world.resource::<Sweep>().results.reference_camera.is_none() {
        let reference = ReferenceCamera::from_world(world, camera).ok();
        let mut sweep = world.resource_mut::<Sweep>();
        sweep.results.reference_camera = reference;
        sweep.results.depth = depth;
    }
    if let Some(readback) = readback {
        world.despawn(readback);
    }
    world.entity_mut(camera).remove::<AoOutputImage>();
    world.resource_mut::<Sweep>().results.rows.push(row);
}

/// The format the plugin chose for its AO textures: it depends on the device and on the
/// shader checks.
fn ao_format(world: &World) -> Option<TextureFormat> {
    let checks = world
        .get_resource::<bevy_ao::inspect::AoShaderChecks>()
        .copied()
        .unwrap_or_default();
    world
        .get_resource::<RenderAdapter>()
        .zip(world.get_resource::<RenderDevice>())
        .map(|(adapter, device)| bevy_ao::inspect::ao_texture_format(adapter, device, checks))
}

/// The median of Bevy's SSAO High's rows at `size` so far (one per round).
fn bevy_high_ms(rows: &[SweepRow], size: UVec2) -> Option<f64> {
    let high = SweepConfig::BevySsao(ScreenSpaceAmbientOcclusionQualityLevel::High);
    let times = rows
        .iter()
        .filter(|r| r.config == high && UVec2::new(r.width, r.height) == size)
        .filter_map(SweepRow::total_median_ms);
    TimingStats::of(times).map(|s| s.median_ms)
}

/// Each pass of `rung` on `camera` at `size`, with the statistics of its GPU times of the last
/// `window`.
fn rung_passes(
    timings: &AoTimings,
    camera: Entity,
    rung: AoQuality,
    size: UVec2,
    window: std::time::Duration,
) -> Vec<(AoPass, Option<TimingStats>)> {
    bevy_ao::diagnostics::ao_work_keys(camera, &rung.settings(), size)
        .into_iter()
        .map(|key| (key.pass, timings.recent_stats(&key, window)))
        .collect()
}

/// One frame of a budget step: follows the budget until it stands settled on one rung, times
/// that rung over [`BUDGET_FRAMES`] frames, and records the row (or, past
/// [`BUDGET_FRAME_LIMIT`] frames, what it has, with a warning).
fn drive_budget_step(
    world: &mut World,
    camera: Entity,
    config: &SweepConfig,
    size: UVec2,
    index: usize,
) {
    let status = world
        .get::<AoBudgetStatus>(camera)
        .copied()
        .unwrap_or_default();
    let now = Instant::now();
    let mut sweep = world.resource_mut::<Sweep>();
    let step = sweep.step.as_mut().unwrap();
    let frames = step.frames;
    let progress = step.budget.as_mut().unwrap();
    let settled = matches!(
        status.state,
        AoBudgetState::Settled | AoBudgetState::OverBudget
    );
    match (settled, progress.settled) {
        (true, Some((rung, _, _))) if rung == status.rung => {}
        (true, _) => {
            if progress.settled.is_some() {
                progress.changes_after_settling += 1;
            }
            progress.settled = Some((status.rung, now, frames));
        }
        (false, Some(_)) => {
            progress.changes_after_settling += 1;
            progress.settled = None;
        }
        (false, None) => {}
    }
    let (rung, since, settled_frame) = progress.settled.unwrap_or((status.rung, now, frames));
    let budget_ms = progress.budget_ms;
    let changes = progress.changes_after_settling;
    let stands = progress.settled.is_some();
    let window = now.saturating_duration_since(since);
    let passes = rung_passes(world.resource::<AoTimings>(), camera, rung, size, window);
    let timed = passes
        .iter()
        .all(|(_, s)| s.is_some_and(|s| s.count >= BUDGET_FRAMES));
    if !(timed && stands) && frames < BUDGET_FRAME_LIMIT {
        return;
    }
    if !(timed && stands) {
        warn!(
            "bevy_ao sweep: {} at {}x{}: the budget of {budget_ms:.1} ms did not settle and time \
             a rung within {BUDGET_FRAME_LIMIT} frames (state {:?} on {})",
            config.label(),
            size.x,
            size.y,
            status.state,
            rung.name()
        );
    }
    let sweep = world.resource::<Sweep>();
    let frame_ms = sweep.step.as_ref().unwrap().median_frame_ms();
    let ao_format = ao_format(world);
    let row = SweepRow {
        config: config.clone(),
        width: size.x,
        height: size.y,
        passes,
        frame_ms,
        ao: None,
        bytes_per_pixel: ao_format
            .map(|f| super::config::ao_bytes_per_pixel(&rung.settings(), size, f)),
        ao_format,
        budget: Some(BudgetOutcome {
            budget_ms,
            rung,
            settled_after_frames: stands.then_some(settled_frame),
            changes_after_settling: changes,
        }),
    };
    info!(
        "bevy_ao sweep [{}/{}] {} {} {}x{}: budget {budget_ms:.1} ms settled on {} after {} \
         frames, {:.3} ms AO, {changes} changes after settling",
        index + 1,
        sweep.steps.len(),
        sweep.plan.as_ref().map_or("", |p| p.scene.as_str()),
        config.label(),
        size.x,
        size.y,
        rung.name(),
        settled_frame,
        row.total_median_ms().unwrap_or(f64::NAN),
    );
    // The next step starts next frame, after the budget's removal was seen.
    world.entity_mut(camera).remove::<AoBudget>();
    world.resource_mut::<Sweep>().results.rows.push(row);
}

/// Points the camera at a fresh target of the step's size with the step's configuration.
fn begin_step(
    world: &mut World,
    camera: Entity,
    config: &SweepConfig,
    size: UVec2,
    capture: bool,
    index: usize,
) {
    let target = world
        .resource_mut::<Assets<Image>>()
        .add(target_image(size));
    let budget = match config {
        SweepConfig::Budget { times_bevy_high } => {
            let bevy_high = bevy_high_ms(&world.resource::<Sweep>().results.rows, size);
            if bevy_high.is_none() {
                warn!(
                    "bevy_ao sweep: {} at {}x{}: no time of Bevy's SSAO High to set it from",
                    config.label(),
                    size.x,
                    size.y
                );
            }
            Some(BudgetProgress {
                budget_ms: bevy_high.map_or(f64::NAN, |ms| ms * f64::from(*times_bevy_high)),
                settled: None,
                changes_after_settling: 0,
            })
        }
        _ => None,
    };
    let mut entity = world.entity_mut(camera);
    entity.insert(RenderTarget::Image(target.into()));
    config.apply(&mut entity);
    if let Some(progress) = &budget {
        // Not finite (no Bevy time): the budget warns and holds its cheapest rung.
        entity.insert(AoBudget::ms(progress.budget_ms as f32));
    }
    let readback = capture.then(|| {
        let image = world
            .resource_mut::<Assets<Image>>()
            .add(AoOutputImage::new_image(size.x, size.y));
        world
            .entity_mut(camera)
            .insert(AoOutputImage(image.clone()));
        let sink = world.resource::<Sweep>().captured.clone();
        world
            .spawn(Readback::texture(image))
            .observe(move |event: On<ReadbackComplete>| {
                *sink.lock().unwrap() = Some(event.data.clone());
            })
            .id()
    });
    world.resource_mut::<AoTimings>().clear_camera(camera);
    let mut sweep = world.resource_mut::<Sweep>();
    *sweep.captured.lock().unwrap() = None;
    sweep.step = Some(Step {
        index,
        frames: 0,
        frame_times: Vec::new(),
        last_frame: Instant::now(),
        readback,
        budget,
    });
}

fn finish(world: &mut World, camera: Entity) {
    world.despawn(camera);
    let mut sweep = world.resource_mut::<Sweep>();
    sweep.camera = None;
    sweep.plan = None;
    sweep.step = None;
    let mut results = std::mem::take(&mut sweep.results);
    results.rows = merge_rounds(&sweep.steps, std::mem::take(&mut results.rows));
    sweep.finished = Some(results);
}

/// One row per distinct step of `steps` (`rows[i]` measured `steps[i]`), in the order each
/// first ran: a step run in several rounds ([`SweepPlan::rounds`]) gets per pass the median of
/// the rounds' medians (the mean of the middle two for an even count), the largest of their
/// 95th percentiles and the sum of their samples; its frame time is the rounds' median, its AO
/// image the first round's that has one.
pub fn merge_rounds(steps: &[(usize, UVec2)], rows: Vec<SweepRow>) -> Vec<SweepRow> {
    let mut rounds: Vec<((usize, UVec2), Vec<SweepRow>)> = Vec::new();
    for (step, row) in steps.iter().zip(rows) {
        match rounds.iter_mut().find(|(s, _)| s == step) {
            Some((_, of_step)) => of_step.push(row),
            None => rounds.push((*step, vec![row])),
        }
    }
    rounds
        .into_iter()
        .map(|(_, of_step)| merge_step(of_step))
        .collect()
}

/// The rows of one step's rounds as one row (see [`merge_rounds`]).
fn merge_step(mut rounds: Vec<SweepRow>) -> SweepRow {
    if rounds.len() == 1 {
        return rounds.remove(0);
    }
    let median = |values: Vec<f64>| TimingStats::of(values).map_or(f64::NAN, |s| s.median_ms);
    let mut merged = rounds[0].clone();
    for (index, (_, stats)) in merged.passes.iter_mut().enumerate() {
        let of_pass: Option<Vec<TimingStats>> =
            rounds.iter().map(|row| row.passes[index].1).collect();
        // A pass some round did not time stays untimed, as in that round.
        *stats = of_pass.map(|all| TimingStats {
            median_ms: median(all.iter().map(|s| s.median_ms).collect()),
            p95_ms: all
                .iter()
                .map(|s| s.p95_ms)
                .fold(f64::NEG_INFINITY, f64::max),
            count: all.iter().map(|s| s.count).sum(),
        });
    }
    merged.frame_ms = median(rounds.iter().map(|row| row.frame_ms).collect());
    merged.ao = rounds.iter_mut().find_map(|row| row.ao.take());
    merged
}

#[cfg(test)]
mod tests;
