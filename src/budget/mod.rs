//! A GPU time budget per camera: [`AoBudget`] picks, frame after frame, the most accurate
//! rung of [`AO_LADDER`] whose measured time fits, and [`AoBudgetStatus`] says which.

mod controller;

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bevy::prelude::*;
use bevy::render::extract_component::ExtractComponent;

use crate::diagnostics::{TimingStats, ao_work_keys};
use crate::{AmbientOcclusion, AoQuality, AoTimings};
use controller::{Controller, MEDIAN_OF, Observation};

/// The budget's ladder, cheapest first: the single-frame [`AoQuality`] levels (not
/// [`AoQuality::Temporal`]: each change of rung would start its history over) with their cost
/// as a multiple of Bevy's SSAO High at 1920x1080 on a camera without TAA, all four from the
/// run the README's table names (a lab test checks them against its `results.csv`). Only the
/// ratios are used, to predict a rung not yet measured from the one running; a rung's own
/// measurement replaces them once it ran.
pub const AO_LADDER: [(AoQuality, f64); 4] = [
    (AoQuality::Fast, 0.211),
    (AoQuality::Balanced, 0.251),
    (AoQuality::High, 0.411),
    (AoQuality::Ultra, 0.634),
];

/// Seconds without a single GPU time before the budget says it has none to go by.
const NO_TIMINGS_SECONDS: f64 = 3.0;

/// A GPU time budget for a camera's AO: everything this crate runs for the camera, in ms per
/// frame. The camera's [`AmbientOcclusion`] is then the budget's to set: it starts at the
/// cheapest rung of [`AO_LADDER`], steps down within a few frames when the median of its
/// measured time exceeds the budget by 5 %, and steps up (at most once a second) to the most
/// accurate rung predicted to take at most 90 % of it (95 % for a rung the camera has not run
/// yet, whose prediction is only the ladder's ratio). A new rung runs only once its pipelines
/// are compiled; until then the current one keeps running. A viewport change re-plans at once.
///
/// Needs [`AoDiagnosticsPlugin`](crate::AoDiagnosticsPlugin) for the measured times, and a GPU
/// with timestamp queries: without either the camera holds its rung and
/// [`AoBudgetStatus::state`] says [`AoBudgetState::NoTimings`] (with one warning).
///
/// ```no_run
/// use bevy::prelude::*;
/// use bevy_ao::prelude::*;
///
/// fn main() {
///     App::new()
///         .add_plugins((DefaultPlugins, AmbientOcclusionPlugin, AoDiagnosticsPlugin))
///         .add_systems(Startup, setup)
///         .add_systems(Update, show_level)
///         .run();
/// }
///
/// fn setup(mut commands: Commands) {
///     commands.spawn((Camera3d::default(), AoBudget::ms(1.5)));
/// }
///
/// fn show_level(cameras: Query<&AoBudgetStatus>) {
///     for status in &cameras {
///         info!("AO {} at {:?} ms ({:?})", status.rung.name(), status.measured_ms, status.state);
///     }
/// }
/// ```
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
#[require(AmbientOcclusion, AoBudgetStatus, BudgetControl)]
pub struct AoBudget {
    /// GPU milliseconds per frame for the camera's AO. Not finite or not positive: the camera
    /// holds the cheapest rung (with one warning).
    pub milliseconds: f32,
}

impl Default for AoBudget {
    /// 1.5 ms: a tenth of a 60 Hz frame.
    fn default() -> Self {
        Self { milliseconds: 1.5 }
    }
}

impl AoBudget {
    /// A budget of `milliseconds` per frame.
    pub fn ms(milliseconds: f32) -> Self {
        Self { milliseconds }
    }
}

/// What a camera's [`AoBudget`] chose, for the game to read (the budget writes it).
#[derive(Component, Reflect, Clone, Copy, Debug, PartialEq, Default)]
#[reflect(Component, Default, Debug, PartialEq, Clone)]
pub struct AoBudgetStatus {
    /// The rung the camera runs.
    pub rung: AoQuality,
    /// The median GPU time of the rung as measured now, in ms; `None` until measured (never a
    /// prediction).
    pub measured_ms: Option<f32>,
    /// Where the controller stands.
    pub state: AoBudgetState,
}

/// Where a camera's budget stands.
#[derive(Reflect, Clone, Copy, Debug, PartialEq, Eq, Default)]
#[reflect(Default, Debug, PartialEq, Clone)]
pub enum AoBudgetState {
    /// The current rung has too few samples since it started.
    #[default]
    Measuring,
    /// The rung fits, and no more accurate one is predicted to.
    Settled,
    /// A rung was chosen; its pipelines compile while the current one runs.
    Compiling(AoQuality),
    /// Even the cheapest rung takes more than the budget.
    OverBudget,
    /// No GPU times arrive (no `AoDiagnosticsPlugin`, or no timestamp queries on this GPU):
    /// the camera holds its rung.
    NoTimings,
    /// The device runs no AO ([`AoSupport`](crate::AoSupport)): the camera renders without it.
    Unsupported,
}

/// The controller of one camera (from its first frame under the budget), and when its current
/// rung started.
#[derive(Component, Clone, Debug, Default)]
pub(crate) struct BudgetControl {
    controller: Option<Controller>,
    rung_since: Option<Instant>,
    first_seen: Option<Instant>,
    /// The invalid-budget warning was given (once per camera).
    warned_invalid: bool,
    /// The no-timings warning was given (once per camera): a separate flag, so that a budget
    /// that was invalid once does not silence it.
    warned_no_timings: bool,
}

/// The ladder's relative costs.
fn ladder_costs() -> Vec<f64> {
    AO_LADDER.iter().map(|(_, ms)| *ms).collect()
}

/// The rung whose settings these are, if any.
fn rung_of(settings: &AmbientOcclusion) -> Option<usize> {
    AO_LADDER
        .iter()
        .position(|(quality, _)| quality.settings() == *settings)
}

/// On a camera whose budget wants another rung: the render world compiles that rung's
/// pipelines (beside the running ones) and reports in [`AoWarmUps`] when they are ready.
#[derive(Component, ExtractComponent, Clone, Copy, Debug, PartialEq)]
pub(crate) struct AoWarmUp(pub AmbientOcclusion);

/// The render world's answer to [`AoWarmUp`]: per main-world camera, the settings whose
/// pipelines are all compiled. Shared by both worlds.
#[derive(Resource, Clone, Default)]
pub(crate) struct AoWarmUps(pub Arc<Mutex<HashMap<Entity, AmbientOcclusion>>>);

impl AoWarmUps {
    fn is_ready(&self, camera: Entity, settings: &AmbientOcclusion) -> bool {
        self.0
            .lock()
            .is_ok_and(|ready| ready.get(&camera) == Some(settings))
    }

    fn forget(&self, camera: Entity) {
        if let Ok(mut ready) = self.0.lock() {
            ready.remove(&camera);
        }
    }
}

pub(crate) fn build(app: &mut App) {
    app.register_type::<AoBudget>()
        .register_type::<AoBudgetStatus>()
        .init_resource::<AoWarmUps>()
        .add_plugins(bevy::render::extract_component::ExtractComponentPlugin::<
            AoWarmUp,
        >::default())
        .add_systems(
            Last,
            (
                drive_ao_budgets.after(crate::diagnostics::collect_ao_timings),
                forget_removed_budgets,
            ),
        );
}

/// A camera whose budget went keeps its last rung's settings and loses the budget's state (a
/// new budget starts afresh, also one inserted in the frame the old one went).
fn forget_removed_budgets(
    mut commands: Commands,
    mut removed: RemovedComponents<AoBudget>,
    warm_ups: Res<AoWarmUps>,
    budgeted: Query<(), With<AoBudget>>,
) {
    for camera in removed.read() {
        warm_ups.forget(camera);
        let again = budgeted.contains(camera);
        if let Ok(mut camera) = commands.get_entity(camera) {
            camera.try_remove::<AoWarmUp>();
            match again {
                true => {
                    camera.try_insert((BudgetControl::default(), AoBudgetStatus::default()));
                }
                false => {
                    camera.try_remove::<(BudgetControl, AoBudgetStatus)>();
                }
            }
        }
    }
}

/// The camera's median AO time in ms at `size` since `since`, summed over its passes, and the
/// fewest samples of any pass; `None` until every pass has one.
fn measured_ms(
    timings: &AoTimings,
    camera: Entity,
    settings: &AmbientOcclusion,
    size: UVec2,
    since: Instant,
) -> Option<(f64, usize)> {
    let window = Instant::now().saturating_duration_since(since);
    let mut total = 0.0;
    let mut fewest = usize::MAX;
    for key in ao_work_keys(camera, settings, size) {
        let recent = timings.recent(&key, window);
        let stats = TimingStats::of(recent.iter().rev().take(MEDIAN_OF).map(|s| s.1))?;
        total += stats.median_ms;
        fewest = fewest.min(stats.count);
    }
    Some((total, fewest))
}

/// Runs each budgeted camera's controller on its measured time and applies the rung it picks.
fn drive_ao_budgets(
    mut commands: Commands,
    timings: Option<Res<AoTimings>>,
    warm_ups: Res<AoWarmUps>,
    support: Option<Res<crate::AoSupport>>,
    mut cameras: Query<(
        Entity,
        &Camera,
        &AoBudget,
        &mut AmbientOcclusion,
        &mut AoBudgetStatus,
        &mut BudgetControl,
        Option<&AoWarmUp>,
        crate::settings::TaaCamera,
    )>,
) {
    let now = Instant::now();
    if !crate::support::ao_supported(support) {
        for (_, _, _, settings, mut status, _, _, _) in &mut cameras {
            let rung = rung_of(&settings).map_or(AO_LADDER[0].0, |rung| AO_LADDER[rung].0);
            status.set_if_neq(AoBudgetStatus {
                rung,
                measured_ms: None,
                state: AoBudgetState::Unsupported,
            });
        }
        return;
    }
    for (camera, view, budget, mut settings, mut status, mut control, warm_up, taa) in &mut cameras
    {
        let Some(size) = view.physical_viewport_size().filter(|_| view.is_active) else {
            continue;
        };
        let control = &mut *control;
        let rung_settings = |rung: usize| AO_LADDER[rung].0.settings();
        let budget_ms = match budget.milliseconds {
            ms if ms.is_finite() && ms > 0.0 => f64::from(ms),
            ms => {
                if !control.warned_invalid {
                    control.warned_invalid = true;
                    warn!(
                        "bevy_ao: camera {camera}: AoBudget of {ms} ms; holding the cheapest rung"
                    );
                }
                0.0
            }
        };
        let first_seen = *control.first_seen.get_or_insert(now);
        // A camera already on a rung starts there; any other starts at the cheapest, whose
        // pipelines compile while its own settings keep running.
        let Some(controller) = control.controller.as_mut() else {
            match rung_of(&settings) {
                Some(rung) => {
                    control.controller = Some(Controller::starting_at(&ladder_costs(), rung));
                    control.rung_since = Some(now);
                }
                None if warm_ups.is_ready(camera, &rung_settings(0)) => {
                    *settings = rung_settings(0);
                    control.controller = Some(Controller::new(&ladder_costs()));
                    control.rung_since = Some(now);
                    commands.entity(camera).remove::<AoWarmUp>();
                    warm_ups.forget(camera);
                }
                None => {
                    commands.entity(camera).insert(AoWarmUp(rung_settings(0)));
                    status.set_if_neq(AoBudgetStatus {
                        rung: AO_LADDER[0].0,
                        measured_ms: None,
                        state: AoBudgetState::Compiling(AO_LADDER[0].0),
                    });
                }
            }
            continue;
        };
        let since = control.rung_since.unwrap_or(now);
        // The budget owns the settings: an edit by anyone else is undone.
        let running = rung_settings(controller.rung());
        if *settings != running {
            *settings = running;
        }
        let measured = timings.as_deref().and_then(|t| {
            let running = running.on_camera(taa.keeps_history());
            measured_ms(t, camera, &running, size, since)
        });
        let no_timings = measured.is_none()
            && timings
                .as_deref()
                .is_none_or(|t| t.keys_of(camera).next().is_none())
            && now.duration_since(first_seen) >= Duration::from_secs_f64(NO_TIMINGS_SECONDS);
        if no_timings {
            if !control.warned_no_timings {
                control.warned_no_timings = true;
                warn!(
                    "bevy_ao: camera {camera}: no GPU times for its AoBudget (add \
                     AoDiagnosticsPlugin; the GPU needs timestamp queries); it holds the {} rung",
                    AO_LADDER[controller.rung()].0.name()
                );
            }
            status.set_if_neq(AoBudgetStatus {
                rung: AO_LADDER[controller.rung()].0,
                measured_ms: None,
                state: AoBudgetState::NoTimings,
            });
            continue;
        }
        let before = controller.rung();
        let rung = controller.step(
            Observation {
                // One clock for the controller and the timings' samples.
                now: now.duration_since(first_seen).as_secs_f64(),
                pixels: u64::from(size.x) * u64::from(size.y),
                budget_ms,
                measured,
            },
            |r| warm_ups.is_ready(camera, &rung_settings(r)),
        );
        if rung != before {
            *settings = rung_settings(rung);
            control.rung_since = Some(now);
            warm_ups.forget(camera);
        }
        let pending = controller.pending();
        match pending {
            Some(next) => {
                let wanted = AoWarmUp(rung_settings(next));
                if warm_up != Some(&wanted) {
                    commands.entity(camera).insert(wanted);
                }
            }
            None if warm_up.is_some() => {
                commands.entity(camera).remove::<AoWarmUp>();
                warm_ups.forget(camera);
            }
            None => {}
        }
        let measured_now =
            measured.filter(|(_, n)| rung == before && *n >= controller::MIN_SAMPLES);
        let state = match (pending, measured_now) {
            (Some(next), _) => AoBudgetState::Compiling(AO_LADDER[next].0),
            (None, None) => AoBudgetState::Measuring,
            (None, Some((ms, _))) if rung == 0 && ms > budget_ms => AoBudgetState::OverBudget,
            (None, Some(_)) => AoBudgetState::Settled,
        };
        status.set_if_neq(AoBudgetStatus {
            rung: AO_LADDER[rung].0,
            measured_ms: measured_now.map(|(ms, _)| ms as f32),
            state,
        });
    }
}
