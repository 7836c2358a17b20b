//! GPU timings of the AO passes: span names, and [`AoDiagnosticsPlugin`], which collects them
//! per (camera, algorithm, pass, resolution) into the [`AoTimings`] resource.
//!
//! Every pass of every camera records its own span, `bevy_ao/<camera>/<pass>`, so two cameras
//! running the same algorithm never share a number. With Bevy's `RenderDiagnosticsPlugin` (which
//! [`AoDiagnosticsPlugin`] adds) each span's GPU time shows up in `DiagnosticsStore` under
//! [`gpu_time_path`], a few frames late.

use std::collections::{BTreeMap, HashMap, VecDeque};
use std::time::{Duration, Instant};

use bevy::diagnostic::{DiagnosticPath, DiagnosticsStore};
use bevy::pbr::ScreenSpaceAmbientOcclusion;
use bevy::prelude::*;
use bevy::render::diagnostic::RenderDiagnosticsPlugin;

use crate::inspect::AoOutputImage;
pub use crate::pass::{AoFloorPass, AoPass, BEVY_SSAO_SPAN, gpu_time_path};
use crate::render::plan::PassPlan;
use crate::{AmbientOcclusion, AoDebugView};
pub use configuration::AoConfiguration;

mod configuration;

/// The passes a camera with these components runs in a frame, in order.
pub fn camera_passes(
    settings: &AmbientOcclusion,
    floor_only: bool,
    has_output_image: bool,
    has_debug_view: bool,
) -> Vec<AoPass> {
    let settings = settings.sanitized().0;
    let plan = PassPlan::new(&settings, floor_only);
    let back_faces = plan.uses_back_faces().then_some(AoPass::BackFaces);
    let mut passes: Vec<AoPass> = back_faces.into_iter().collect();
    passes.extend(plan.passes().iter().map(|p| p.pass));
    passes.extend(has_output_image.then_some(AoPass::CopyToImage));
    passes.extend(has_debug_view.then_some(AoPass::DebugView));
    passes
}

/// The keys under which a camera with `settings` at a viewport of `size` files the GPU times of
/// its AO work (no floor pass, copy or debug view), one per pass in frame order: what a budget
/// counts.
pub fn ao_work_keys(camera: Entity, settings: &AmbientOcclusion, size: UVec2) -> Vec<TimingKey> {
    camera_timing_keys(camera, settings, (false, false, false), size)
}

/// The keys of every pass a camera with these components runs at a viewport of `size`
/// ([`camera_passes`] with its flags: the floor pass alone, an output image, a debug view),
/// in frame order: what [`AoDiagnosticsPlugin`] files its GPU times under.
pub fn camera_timing_keys(
    camera: Entity,
    settings: &AmbientOcclusion,
    (floor_only, has_output_image, has_debug_view): (bool, bool, bool),
    size: UVec2,
) -> Vec<TimingKey> {
    let configuration = match floor_only {
        true => AoConfiguration::floor(),
        false => AoConfiguration::of(settings),
    };
    camera_passes(settings, floor_only, has_output_image, has_debug_view)
        .into_iter()
        .map(|pass| TimingKey::new(camera, configuration.clone(), pass, size))
        .collect()
}

/// What a camera's timings are filed under.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serialize", derive(serde::Serialize))]
pub struct TimingKey {
    /// The main-world camera entity (serialized as its `index v generation` name).
    #[cfg_attr(feature = "serialize", serde(serialize_with = "serialize_entity"))]
    pub camera: Entity,
    /// What the camera ran: one of this crate's configurations, Bevy's SSAO or the floor.
    #[cfg_attr(feature = "serialize", serde(flatten))]
    pub configuration: AoConfiguration,
    /// The timed pass.
    pub pass: AoPass,
    /// Physical viewport width in pixels.
    pub width: u32,
    /// Physical viewport height in pixels.
    pub height: u32,
}

impl TimingKey {
    /// The key of `pass` of `camera` running `configuration` at a viewport of `size`.
    pub fn new(camera: Entity, configuration: AoConfiguration, pass: AoPass, size: UVec2) -> Self {
        Self {
            camera,
            configuration,
            pass,
            width: size.x,
            height: size.y,
        }
    }
}

#[cfg(feature = "serialize")]
fn serialize_entity<S: serde::Serializer>(
    camera: &Entity,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.collect_str(camera)
}

/// One series of [`AoTimings`]: its key and its statistics (serialized flat, one object per
/// series).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serialize", derive(serde::Serialize))]
pub struct TimingSummary {
    /// What the series is filed under.
    #[cfg_attr(feature = "serialize", serde(flatten))]
    pub key: TimingKey,
    /// Its samples' statistics.
    #[cfg_attr(feature = "serialize", serde(flatten))]
    pub stats: TimingStats,
}

/// Summary of one series of GPU times.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serialize", derive(serde::Serialize))]
pub struct TimingStats {
    /// Median GPU time in ms.
    pub median_ms: f64,
    /// 95th percentile GPU time in ms (nearest rank).
    pub p95_ms: f64,
    /// Samples the statistics cover (after warm-up).
    pub count: usize,
}

impl TimingStats {
    /// Statistics of a set of samples; `None` when it is empty.
    pub fn of(samples: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut sorted: Vec<f64> = samples.into_iter().filter(|v| v.is_finite()).collect();
        if sorted.is_empty() {
            return None;
        }
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median_ms = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
        };
        // Nearest rank: the smallest sample with at least 95 % of samples at or below it.
        let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
        Some(Self {
            median_ms,
            p95_ms: sorted[rank - 1],
            count: n,
        })
    }
}

/// One series: the samples of one [`TimingKey`], newest last.
#[derive(Clone, Debug, Default)]
struct Series {
    /// Samples still to drop as warm-up.
    skip: usize,
    samples: VecDeque<(Instant, f64)>,
}

/// GPU times per (camera, algorithm, pass, resolution), collected by [`AoDiagnosticsPlugin`].
///
/// One series per (camera, algorithm, configuration, pass, resolution): switching settings
/// keeps what was measured under the old ones. After every change of a camera's settings its
/// series drop their next [`warmup_samples`](Self::warmup_samples) (the first frames after a
/// change pay for texture allocation, and Bevy delivers GPU times a few frames late, so the
/// first samples under a key may still belong to the previous one). At most
/// [`max_series`](Self::max_series) series are kept (the least recently fed goes first);
/// [`clear`](Self::clear) and [`clear_camera`](Self::clear_camera) forget on request.
#[derive(Resource, Debug, Clone)]
pub struct AoTimings {
    /// Samples dropped at the start of every series.
    pub warmup_samples: usize,
    /// Samples kept per series (the oldest fall out).
    pub window: usize,
    /// Series kept in all (the one fed least recently falls out).
    pub max_series: usize,
    series: BTreeMap<TimingKey, Series>,
    /// Newest measurement already taken per diagnostic path.
    seen: HashMap<DiagnosticPath, Instant>,
}

impl Default for AoTimings {
    fn default() -> Self {
        Self {
            warmup_samples: 6,
            window: 240,
            max_series: 256,
            series: BTreeMap::new(),
            seen: HashMap::new(),
        }
    }
}

impl AoTimings {
    /// Statistics of one series, `None` until it has a sample past warm-up.
    pub fn stats(&self, key: &TimingKey) -> Option<TimingStats> {
        let series = self.series.get(key)?;
        TimingStats::of(series.samples.iter().map(|(_, v)| *v))
    }

    /// Every series with at least one sample, in key order.
    pub fn iter(&self) -> impl Iterator<Item = (&TimingKey, TimingStats)> {
        self.series.iter().filter_map(|(key, series)| {
            Some((key, TimingStats::of(series.samples.iter().map(|s| s.1))?))
        })
    }

    /// Statistics over the samples of the last `duration` only (for live displays).
    pub fn recent_stats(&self, key: &TimingKey, duration: Duration) -> Option<TimingStats> {
        TimingStats::of(self.recent(key, duration).into_iter().map(|(_, v)| v))
    }

    /// The samples of the last `duration`, as (seconds before now, ms), oldest first.
    pub fn recent(&self, key: &TimingKey, duration: Duration) -> Vec<(f64, f64)> {
        let now = Instant::now();
        self.series
            .get(key)
            .map(|series| {
                series
                    .samples
                    .iter()
                    .filter(|(time, _)| now.duration_since(*time) <= duration)
                    .map(|(time, v)| (now.duration_since(*time).as_secs_f64(), *v))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The keys of a camera's series.
    pub fn keys_of(&self, camera: Entity) -> impl Iterator<Item = &TimingKey> {
        self.series.keys().filter(move |key| key.camera == camera)
    }

    /// Forgets a camera's series (its next samples start a new warm-up).
    pub fn clear_camera(&mut self, camera: Entity) {
        self.series.retain(|key, _| key.camera != camera);
    }

    /// Makes a camera's series drop their next warm-up samples again (its settings changed).
    pub fn rewarm_camera(&mut self, camera: Entity) {
        let warmup = self.warmup_samples;
        for (_, series) in self.series.iter_mut().filter(|(k, _)| k.camera == camera) {
            series.skip = warmup;
        }
    }

    /// Forgets every series.
    pub fn clear(&mut self) {
        self.series.clear();
    }

    /// Adds one sample (dropped while its series warms up).
    pub fn record(&mut self, key: TimingKey, time: Instant, ms: f64) {
        let (warmup, window) = (self.warmup_samples, self.window.max(1));
        if !self.series.contains_key(&key) && self.series.len() >= self.max_series.max(1) {
            let stalest = self
                .series
                .iter()
                .min_by_key(|(_, s)| s.samples.back().map(|(time, _)| *time))
                .map(|(k, _)| k.clone());
            if let Some(stalest) = stalest {
                self.series.remove(&stalest);
            }
        }
        let series = self.series.entry(key).or_insert_with(|| Series {
            skip: warmup,
            samples: VecDeque::new(),
        });
        if series.skip > 0 {
            series.skip -= 1;
            return;
        }
        if series.samples.len() == window {
            series.samples.pop_front();
        }
        series.samples.push_back((time, ms));
    }

    /// Every series with at least one sample, in key order, with its statistics: what
    /// [`to_csv`](Self::to_csv) writes, and (with the `serialize` feature) what a game hands to
    /// serde for JSON or any other format.
    pub fn summary(&self) -> Vec<TimingSummary> {
        self.iter()
            .map(|(key, stats)| TimingSummary {
                key: key.clone(),
                stats,
            })
            .collect()
    }

    /// One line per series: camera, algorithm, configuration (its `series/preset/blur` name),
    /// pass, width, height, median_ms, p95_ms, count.
    pub fn to_csv(&self) -> String {
        let mut csv = String::from(
            "camera,algorithm,configuration,pass,width,height,median_ms,p95_ms,count\n",
        );
        for TimingSummary { key, stats } in self.summary() {
            csv += &format!(
                "{},{},{},{},{},{},{:.4},{:.4},{}\n",
                key.camera,
                key.configuration.algorithm,
                key.configuration,
                key.pass.name(),
                key.width,
                key.height,
                stats.median_ms,
                stats.p95_ms,
                stats.count
            );
        }
        csv
    }

    /// Takes the measurements of `path` newer than the last ones taken.
    fn take_new(&mut self, store: &DiagnosticsStore, path: &DiagnosticPath) -> Vec<(Instant, f64)> {
        let Some(diagnostic) = store.get(path) else {
            return Vec::new();
        };
        let seen = self.seen.get(path).copied();
        let new: Vec<(Instant, f64)> = diagnostic
            .measurements()
            .filter(|m| seen.is_none_or(|seen| m.time > seen))
            .map(|m| (m.time, m.value))
            .collect();
        if let Some((time, _)) = new.last() {
            self.seen.insert(path.clone(), *time);
        }
        new
    }
}

/// Collects the AO passes' GPU times into [`AoTimings`] every frame (and adds Bevy's
/// `RenderDiagnosticsPlugin`, which records them, if the app lacks it).
#[derive(Default)]
pub struct AoDiagnosticsPlugin;

impl Plugin for AoDiagnosticsPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<RenderDiagnosticsPlugin>() {
            app.add_plugins(RenderDiagnosticsPlugin);
        }
        app.init_resource::<AoTimings>()
            .add_systems(Last, collect_ao_timings);
    }
}

/// Files each camera's new GPU times under its current algorithm, configuration, pass and
/// resolution.
pub(crate) fn collect_ao_timings(
    store: Option<Res<DiagnosticsStore>>,
    mut timings: ResMut<AoTimings>,
    ours: Query<(
        Entity,
        &Camera,
        Ref<AmbientOcclusion>,
        Has<AoFloorPass>,
        Has<AoOutputImage>,
        Has<AoDebugView>,
        crate::settings::TaaCamera,
    )>,
    bevy_ssao: Query<
        (Entity, &Camera, Ref<ScreenSpaceAmbientOcclusion>),
        Without<AmbientOcclusion>,
    >,
    mut warned_shared_span: Local<bool>,
    mut viewport_sizes: Local<HashMap<Entity, Option<UVec2>>>,
) {
    let Some(store) = store else {
        return;
    };
    viewport_sizes.retain(|camera, _| ours.contains(*camera) || bevy_ssao.contains(*camera));
    // Whether a camera's viewport size differs from the last frame's (not any change to its
    // `Camera`, which a game may touch every frame).
    let mut resized = |camera: Entity, view: &Camera| {
        let size = view.physical_viewport_size();
        viewport_sizes
            .insert(camera, size)
            .is_some_and(|old| old != size)
    };
    let mut wanted: Vec<TimingKey> = Vec::new();
    for (camera, view, settings, floor, output, debug, taa) in &ours {
        // Late samples of the old settings (or viewport) must not land in a series.
        if settings.is_changed() || resized(camera, view) {
            timings.rewarm_camera(camera);
        }
        let (Some(size), true) = (view.physical_viewport_size(), view.is_active) else {
            continue;
        };
        wanted.extend(camera_timing_keys(
            camera,
            &settings.on_camera(taa.keeps_history()),
            (floor, output, debug),
            size,
        ));
    }
    // Bevy's span is global: it can be attributed only while one camera uses Bevy's SSAO.
    let active: Vec<_> = bevy_ssao.iter().filter(|(_, c, _)| c.is_active).collect();
    for (camera, view, settings) in &active {
        if settings.is_changed() || resized(*camera, view) {
            timings.rewarm_camera(*camera);
        }
    }
    match active.as_slice() {
        [(camera, view, settings)] => {
            if let Some(size) = view.physical_viewport_size() {
                let configuration = AoConfiguration::bevy_ssao(settings);
                wanted.push(TimingKey::new(
                    *camera,
                    configuration,
                    AoPass::BevySsao,
                    size,
                ));
            }
        }
        [] => {}
        _ if !*warned_shared_span => {
            *warned_shared_span = true;
            warn!(
                "bevy_ao: several cameras use Bevy's SSAO; its GPU time is one global span, so \
                 AoTimings does not attribute it"
            );
        }
        _ => {}
    }
    for key in wanted {
        let path = gpu_time_path(key.pass, key.camera);
        for (time, ms) in timings.take_new(&store, &path) {
            timings.record(key.clone(), time, ms);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AoAlgorithm, AoBlur, AoThickness};

    #[test]
    fn span_names_are_per_camera_and_distinct() {
        let (a, b) = (
            Entity::from_raw_u32(3).unwrap(),
            Entity::from_raw_u32(4).unwrap(),
        );
        let names: Vec<String> = AoPass::ALL
            .iter()
            .filter(|p| **p != AoPass::BevySsao)
            .flat_map(|p| [p.span_name(a), p.span_name(b)])
            .collect();
        let unique: std::collections::HashSet<_> = names.iter().collect();
        assert_eq!(unique.len(), names.len());
        assert!(names.iter().all(|n| n.starts_with("bevy_ao/")));
        assert_eq!(AoPass::BevySsao.span_name(a), "ssao");
    }

    #[test]
    fn median_and_p95_by_nearest_rank() {
        let stats = TimingStats::of((1..=100).map(f64::from)).unwrap();
        assert_eq!(stats.median_ms, 50.5);
        assert_eq!(stats.p95_ms, 95.0);
        assert_eq!(stats.count, 100);
        let one = TimingStats::of([2.0]).unwrap();
        assert_eq!((one.median_ms, one.p95_ms), (2.0, 2.0));
        assert!(TimingStats::of([f64::NAN]).is_none());
    }

    /// Bugs caught: a switch of settings throwing away what was measured, late samples of the
    /// old settings filed under the new ones, or memory growing with every configuration tried.
    #[test]
    fn series_survive_switches_rewarm_and_stay_bounded() {
        let mut timings = AoTimings {
            warmup_samples: 1,
            max_series: 3,
            ..default()
        };
        let camera = Entity::from_raw_u32(1).unwrap();
        let key = |preset: &str| TimingKey {
            camera,
            configuration: AoConfiguration {
                preset: preset.into(),
                ..AoConfiguration::floor()
            },
            pass: AoPass::Hbao,
            width: 8,
            height: 8,
        };
        let start = Instant::now();
        let at = |ms: u64| start + Duration::from_millis(ms);
        for (i, name) in ["a", "b", "c"].into_iter().enumerate() {
            let t = 10 * i as u64;
            timings.record(key(name), at(t), 100.0);
            timings.record(key(name), at(t + 1), i as f64);
        }
        assert_eq!(timings.iter().count(), 3);
        timings.rewarm_camera(camera);
        timings.record(key("a"), at(40), 100.0);
        timings.record(key("a"), at(41), 7.0);
        assert_eq!(timings.recent(&key("a"), Duration::from_secs(60)).len(), 2);
        assert_eq!(timings.stats(&key("a")).unwrap().median_ms, 3.5);
        // A fourth series evicts the least recently fed one ("b").
        timings.record(key("d"), at(50), 1.0);
        let names: Vec<String> = timings
            .iter()
            .map(|(k, _)| k.configuration.preset.clone())
            .collect();
        assert_eq!(names, ["a", "c"], "d is still warming up");
        assert!(timings.series.contains_key(&key("d")));
    }

    /// Bugs caught: two configurations under one name (a blur, a resolution, a thickness or a
    /// pyramid left out), or a preset's counts shown as counts.
    #[test]
    fn configurations_are_named_by_series_preset_and_blur() {
        let name = |settings: &AmbientOcclusion| AoConfiguration::of(settings).to_string();
        let hbao = AmbientOcclusion::hbao(crate::HbaoSettings::default().with_counts(8, 12))
            .with_resolution(crate::AoResolution::Full);
        assert_eq!(name(&hbao), "hbao-cosine/high/bilateral");
        let low = AmbientOcclusion::ssao(default())
            .with_preset(crate::AoPreset::Low)
            .with_blur(AoBlur::None);
        assert_eq!(name(&low), "ssao/low/none");
        let half = low.with_resolution(crate::AoResolution::Half);
        assert_eq!(name(&half), "ssao-half/low/none");
        assert_eq!(
            name(&half.with_depth_pyramid(true)),
            "ssao-pyramid-half/low/none"
        );
        assert_eq!(
            name(&hbao.with_depth_pyramid(true)),
            "hbao-cosine-pyramid/high/bilateral"
        );
        let temporal = half.with_temporal(crate::AoTemporal::accumulate());
        assert_eq!(name(&temporal), "ssao-half-temporal/low/none");
        let mut counts = AmbientOcclusion::hbao(crate::HbaoSettings {
            directions: 2,
            steps: 4,
            ..default()
        })
        .with_resolution(crate::AoResolution::Full);
        assert_eq!(name(&counts), "hbao-cosine/2x4/bilateral");
        counts.algorithm = AoAlgorithm::Ssao(crate::SsaoSettings {
            kernel_size: 24,
            ..default()
        });
        assert_eq!(name(&counts), "ssao/24/bilateral");
        let constant = hbao.with_thickness(AoThickness::Constant(0.25));
        assert_eq!(name(&constant), "hbao-cosine-constant/high/bilateral");
        let bevy = ScreenSpaceAmbientOcclusion::default();
        assert_eq!(
            AoConfiguration::bevy_ssao(&bevy).to_string(),
            "bevy_ssao/high/denoise"
        );
        assert_eq!(AoConfiguration::floor().to_string(), "floor/-/none");
    }

    #[test]
    fn warm_up_is_dropped_and_the_window_slides() {
        let mut timings = AoTimings {
            warmup_samples: 3,
            window: 4,
            ..default()
        };
        let ssao = AmbientOcclusion::ssao(default()).with_blur(AoBlur::Box4x4);
        let key = TimingKey {
            camera: Entity::from_raw_u32(1).unwrap(),
            configuration: AoConfiguration::of(&ssao),
            pass: AoPass::Ssao,
            width: 8,
            height: 8,
        };
        let now = Instant::now();
        for v in [100.0, 100.0, 100.0, 1.0, 2.0, 3.0, 4.0, 5.0] {
            timings.record(key.clone(), now, v);
        }
        let stats = timings.stats(&key).unwrap();
        assert_eq!(stats.count, 4);
        assert_eq!(stats.median_ms, 3.5);
        assert!(
            timings
                .to_csv()
                .lines()
                .nth(1)
                .unwrap()
                .ends_with(",ssao,ssao/high/box,ssao,8,8,3.5000,5.0000,4")
        );
        let other = TimingKey {
            camera: Entity::from_raw_u32(2).unwrap(),
            ..key.clone()
        };
        for v in [1.0, 1.0, 1.0, 7.0] {
            timings.record(other.clone(), now, v);
        }
        timings.clear_camera(key.camera);
        assert!(timings.stats(&key).is_none());
        assert_eq!(timings.stats(&other).map(|s| s.median_ms), Some(7.0));
        timings.clear();
        assert_eq!(timings.iter().count(), 0);
        // A cleared series warms up again.
        timings.record(other.clone(), now, 9.0);
        assert!(timings.stats(&other).is_none());
    }

    #[test]
    fn camera_passes_follow_the_settings() {
        let hbao = AmbientOcclusion::hbao(crate::HbaoSettings::default().with_counts(8, 12))
            .with_resolution(crate::AoResolution::Full);
        assert_eq!(
            camera_passes(&hbao, false, true, false),
            [
                AoPass::Hbao,
                AoPass::BlurBilateralX,
                AoPass::BlurBilateralY,
                AoPass::CopyToImage
            ]
        );
        assert_eq!(
            camera_passes(&hbao, true, false, true),
            [AoPass::Floor, AoPass::DebugView]
        );
        let plain = AmbientOcclusion::ssao(default()).with_blur(AoBlur::None);
        assert_eq!(camera_passes(&plain, false, false, false), [AoPass::Ssao]);
        let back_faces = hbao
            .with_blur(AoBlur::None)
            .with_thickness(AoThickness::back_faces());
        assert_eq!(
            camera_passes(&back_faces, false, false, false),
            [AoPass::BackFaces, AoPass::Hbao]
        );
        assert_eq!(
            AoConfiguration::of(&back_faces).to_string(),
            "hbao-cosine-back_faces/high/none"
        );
    }
}
