//! The speed-against-error report: sweeps every algorithm, preset and blur (plus Bevy's SSAO at
//! its quality levels and the floor pass) over resolutions on the project's scenes, compares the
//! AO with the ray-traced reference, and writes `results.csv`, `results.json`, `report.md` and
//! PNG charts into a folder named after the device kind and adapter, so results from a GPU and
//! from a CPU driver never mix.
//!
//! ```text
//! cargo run -p bevy_ao_lab --example report -- [--quick] [--out DIR]
//!     [--gltf FILE [--camera X,Y,Z,TX,TY,TZ]] [--rays N] [--thickness METRES]
//!     [--only TEXT[,TEXT...]] [--resolutions WxH[,WxH...]] [--scenes NAME[,NAME...]]
//! ```
//!
//! `--quick` (a few minutes on 2 cores with lavapipe): every `AoQuality` level (Temporal's
//! history scored after its still frames), the high presets, Bevy's Low and High and the floor,
//! at 320x180 and 640x360: with `--gltf`, which level for your scene. The full run times the seed's six resolutions on the showcase scene. `--gltf` adds a scene of
//! your own, seen from `--camera` (eye, then target; default 0,2,5 looking at the origin).
//! `--only` keeps the configurations whose label contains one of the texts (for example
//! `cosine-back_faces,hbao-cosine/high`), with the floor pass and Bevy's SSAO: a partial rerun
//! into its own `--out` folder. `--resolutions` times the scaling scenes at those resolutions
//! instead of the seed's six (for example `1920x1080`, the column the goals read). `--scenes`
//! keeps the built-in scenes named (`crease`, `hard_cases`, `showcase`, `hollow_props`), in
//! the order given: a partial rerun that needs only some of them.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use bevy_ao_lab::harness::still_taa::StillTaaRuler;
use bevy_ao_lab::harness::{self, gltf, temporal};

use bevy::prelude::*;
use bevy_ao::AoTemporal;
use bevy_ao_lab::ground_truth::ReferenceScene;
use bevy_ao_lab::report::{
    BEVY_SSAO_RADIUS, DeviceInfo, EvaluateOptions, HistoryScore, REPORT_RADIUS, ReportRow,
    SCREEN_LIMIT_THICKNESS, ScreenLimitRow, Sweep, SweepConfig, SweepPlan, evaluate, write_report,
};
use bevy_ao_lab::scenes::BenchScene;

struct Args {
    quick: bool,
    out: Option<PathBuf>,
    gltf: Option<PathBuf>,
    camera: Transform,
    rays: Option<u32>,
    thickness: f32,
    only: Vec<String>,
    resolutions: Option<Vec<UVec2>>,
    scenes: Vec<BenchScene>,
}

const USAGE: &str = "usage: report [--quick] [--out DIR] [--gltf FILE [--camera X,Y,Z,TX,TY,TZ]] [--rays N] \
     [--thickness METRES] [--only TEXT[,TEXT...]] [--resolutions WxH[,WxH...]] \
     [--scenes NAME[,NAME...]]";

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        quick: false,
        out: None,
        gltf: None,
        camera: Transform::from_xyz(0.0, 2.0, 5.0).looking_at(Vec3::ZERO, Vec3::Y),
        rays: None,
        thickness: SCREEN_LIMIT_THICKNESS,
        only: Vec::new(),
        resolutions: None,
        scenes: BenchScene::ALL.to_vec(),
    };
    let mut iter = std::env::args().skip(1);
    while let Some(arg) = iter.next() {
        let mut value = || iter.next().ok_or(format!("{arg} needs a value\n{USAGE}"));
        match arg.as_str() {
            "--quick" => args.quick = true,
            "--out" => args.out = Some(value()?.into()),
            "--gltf" => args.gltf = Some(value()?.into()),
            "--thickness" => {
                let thickness = value()?;
                args.thickness = thickness
                    .parse()
                    .ok()
                    .filter(|t: &f32| t.is_finite() && *t > 0.0)
                    .ok_or(format!("--thickness {thickness}: not a positive number"))?;
            }
            "--rays" => {
                let rays = value()?;
                args.rays = Some(
                    rays.parse()
                        .map_err(|_| format!("--rays {rays}: not a number"))?,
                );
            }
            "--camera" => {
                let text = value()?;
                let v: Vec<f32> = text
                    .split(',')
                    .map(|x| x.trim().parse::<f32>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("--camera {text}: expected six numbers"))?;
                let [x, y, z, tx, ty, tz] = v[..] else {
                    return Err(format!("--camera {text}: expected six numbers"));
                };
                args.camera =
                    Transform::from_xyz(x, y, z).looking_at(Vec3::new(tx, ty, tz), Vec3::Y);
            }
            "--only" => {
                let text = value()?;
                args.only = text
                    .split(',')
                    .map(|part| part.trim().to_string())
                    .collect();
                if args.only.iter().any(String::is_empty) {
                    return Err(format!("--only {text}: an empty label"));
                }
            }
            "--resolutions" => {
                let text = value()?;
                let sizes = text
                    .split(',')
                    .map(|size| {
                        let (w, h) = size.trim().split_once('x')?;
                        let size = UVec2::new(w.parse().ok()?, h.parse().ok()?);
                        (size.min_element() > 0).then_some(size)
                    })
                    .collect::<Option<Vec<_>>>()
                    .ok_or(format!("--resolutions {text}: expected WxH[,WxH...]"))?;
                args.resolutions = Some(sizes);
            }
            "--scenes" => {
                let text = value()?;
                args.scenes = text
                    .split(',')
                    .map(|name| {
                        let name = name.trim();
                        BenchScene::ALL
                            .into_iter()
                            .find(|scene| scene.name() == name)
                            .ok_or(format!(
                                "--scenes {text}: no scene {name:?} (crease, hard_cases, \
                                 showcase, hollow_props)"
                            ))
                    })
                    .collect::<Result<_, _>>()?;
            }
            "--help" | "-h" => return Err(USAGE.into()),
            other => return Err(format!("unknown argument {other}\n{USAGE}")),
        }
    }
    Ok(args)
}

/// A scene of the report: one of ours, or the user's glTF file.
enum Source {
    Bench(BenchScene),
    Gltf(PathBuf),
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("report: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let args = parse_args()?;
    if let Some(path) = args.gltf.as_ref().filter(|path| !path.is_file()) {
        return Err(format!("--gltf {}: no such file", path.display()));
    }
    let started = Instant::now();
    // The harness's own camera stays off: the sweep brings its own.
    // As shipped: the shader checks would keep the AO textures in a wider format than a game's.
    let mut harness = harness::Harness::try_with_options(
        16,
        16,
        harness::HarnessOptions::as_shipped(),
        |_, _| {},
    )?;
    harness.camera_mut().get_mut::<Camera>().unwrap().is_active = false;
    let device = DeviceInfo::from_world(harness.app.world()).ok_or("no render adapter")?;
    let out = args.out.clone().unwrap_or_else(|| {
        let mode = if args.quick { "quick" } else { "full" };
        PathBuf::from(format!("report/{}/{mode}", device.folder_name()))
    });
    let rays = args.rays.unwrap_or(if args.quick { 64 } else { 256 });
    println!(
        "report: {} run on {} ({}), {} rays per reference pixel, writing {}",
        if args.quick { "quick" } else { "full" },
        device.name,
        device.driver,
        rays,
        out.display()
    );

    // Inputs first: a typo must not cost a run.
    check_output_folder(&out)?;
    if let Some(path) = &args.gltf {
        check_gltf(&mut harness, path)?;
    }

    let mut sources: Vec<Source> = args.scenes.iter().copied().map(Source::Bench).collect();
    sources.extend(args.gltf.clone().map(Source::Gltf));
    let mut report = Report {
        rows: Vec::new(),
        screen_limits: Vec::new(),
        notes: vec![format!(
            "Reference: {rays} cosine-weighted rays per pixel (Monte Carlo sigma <= {:.3} per \
             pixel). Screen-space limit: the same rays marched against the depth buffer, \
             thickness {} m.",
            0.5 / f64::from(rays).sqrt(),
            args.thickness
        )],
        temporal_noted: false,
    };
    let mut finished: Vec<String> = Vec::new();
    for source in &sources {
        let name = match source {
            Source::Bench(scene) => scene.name().to_string(),
            Source::Gltf(path) => gltf_scene_name(path),
        };
        let measured = measure_scene(
            &mut harness,
            &args,
            source,
            &out,
            rays,
            started,
            &mut report,
        );
        if let Err(message) = measured {
            return Err(format!(
                "stopped in scene {name} after {:.0} s: {message}\n{}",
                started.elapsed().as_secs_f64(),
                match finished.is_empty() {
                    true => "no scene had finished; nothing was written".to_string(),
                    false => format!(
                        "the rows of {} are in {}",
                        finished.join(", "),
                        out.display()
                    ),
                }
            ));
        }
        finished.push(name);
        // Each finished scene's rows are on disk before the next scene starts.
        let mut notes = report.notes.clone();
        if finished.len() < sources.len() {
            notes.push(format!(
                "Partial: written after {} of {} scenes ({}).",
                finished.len(),
                sources.len(),
                finished.join(", ")
            ));
        } else {
            notes.push(format!(
                "Run took {:.0} s ({} mode).",
                started.elapsed().as_secs_f64(),
                if args.quick { "quick" } else { "full" }
            ));
        }
        write_report(&out, &device, &report.rows, &report.screen_limits, &notes)?;
    }
    println!("report: wrote {}", out.join("report.md").display());
    Ok(())
}

/// What the scenes measured so far add up to.
struct Report {
    rows: Vec<ReportRow>,
    screen_limits: Vec<ScreenLimitRow>,
    notes: Vec<String>,
    temporal_noted: bool,
}

/// The report's name for a user's glTF scene: its file name without the extension.
fn gltf_scene_name(path: &Path) -> String {
    path.file_stem()
        .map_or("gltf".into(), |s| s.to_string_lossy().into_owned())
}

/// Fails at once, not at the end of a run, when the output folder cannot be written.
fn check_output_folder(out: &Path) -> Result<(), String> {
    let probe = out.join(".report-write-check");
    std::fs::create_dir_all(out)
        .and_then(|()| std::fs::write(&probe, b"report"))
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| format!("output folder {}: not writable: {e}", out.display()))
}

/// Loads the user's glTF scene once before the sweep (with the same loader the sweep uses), so
/// a missing or unparsable file fails in seconds instead of after the built-in scenes.
fn check_gltf(harness: &mut harness::Harness, path: &Path) -> Result<(), String> {
    let loaded = load_gltf(harness, path).map_err(|e| format!("--gltf {}: {e}", path.display()));
    clear_scene(harness.app.world_mut());
    loaded
}

/// Spawns the glTF scene at `path` and updates the app until it and its dependencies loaded.
fn load_gltf(harness: &mut harness::Harness, path: &Path) -> Result<(), String> {
    let handle = gltf::spawn(harness.app.world_mut(), path)?;
    let mut frames = 0;
    while !gltf::loaded(harness.app.world(), &handle)? {
        harness.update();
        frames += 1;
        if frames > 2000 {
            return Err(format!("{} did not finish loading", path.display()));
        }
    }
    Ok(())
}

/// Sweeps one scene, scores it against its reference and adds its rows to the report.
fn measure_scene(
    harness: &mut harness::Harness,
    args: &Args,
    source: &Source,
    out: &Path,
    rays: u32,
    started: Instant,
    report: &mut Report,
) -> Result<(), String> {
    clear_scene(harness.app.world_mut());
    let (name, pose) = match source {
        Source::Bench(scene) => {
            scene.spawn(harness.app.world_mut());
            (scene.name().to_string(), scene.camera_pose())
        }
        Source::Gltf(path) => {
            load_gltf(harness, path)?;
            (gltf_scene_name(path), args.camera)
        }
    };
    // Resolution scaling is measured on the showcase (and a user's scene); the other
    // scenes are measured at the error resolution only.
    let scales = matches!(
        source,
        Source::Bench(BenchScene::Showcase) | Source::Gltf(_)
    );
    let plan = match (args.quick, scales) {
        (true, true) => SweepPlan::quick(&name, pose),
        (true, false) => SweepPlan::quick(&name, pose).error_only(),
        (false, true) => SweepPlan::full(&name, pose),
        (false, false) => SweepPlan::full(&name, pose).error_only(),
    };
    let plan = match args.only.is_empty() {
        true => plan,
        false => plan.only(&args.only),
    };
    let plan = match (&args.resolutions, scales) {
        (Some(resolutions), true) => plan.timed_at(resolutions),
        _ => plan,
    };
    if !report.temporal_noted && plan.configs.iter().any(|c| c.temporal_settings().is_some()) {
        report.temporal_noted = true;
        report.notes.push(format!(
            "Configurations with a history (`-temporal`): `camera` `still` rows are scored exactly \
             `frames` frames after the history started; the `path` row orbits {}° a frame about a \
             point {} m ahead for {} frames, each scored against its own reference (the row's \
             skill and errors are per-frame means, `skill_min` the worst frame), and \
             `disoccluded_error` is the mean |AO - reference| on the pixels whose history started \
             over in their frame (`disoccluded_pixels` of them over the path, \
             `disoccluded_error_se` its standard error); the `path` row of the same pass without a history is scored on \
             those pixels too. Their time includes the temporal pass and `motion_vectors_median_ms`, \
             the frame time of the floor with Bevy's motion-vector prepass less the floor's.",
            temporal::PATH_DEGREES_PER_FRAME,
            temporal::PATH_PIVOT_DISTANCE,
            temporal::PATH_FRAMES
        ));
    }
    let size = plan.round_resolution;
    if plan.rounds > 1 && plan.resolutions.contains(&size) {
        report.notes.push(format!(
            "{name} at {}x{}: every configuration ran in {} interleaved rounds; each time is \
             the median of the rounds' medians, its p95 the largest round's, `samples` their \
             sum.",
            size.x, size.y, plan.rounds
        ));
    }
    harness
        .app
        .world_mut()
        .resource_mut::<Sweep>()
        .start(plan.clone());
    let mut shown = usize::MAX;
    let results = loop {
        harness.update();
        let mut sweep = harness.app.world_mut().resource_mut::<Sweep>();
        if let Some(results) = sweep.take_results() {
            break results;
        }
        if let Some(progress) = sweep
            .progress()
            .filter(|p| p.done != shown && p.done < p.total)
        {
            shown = progress.done;
            println!(
                "[{:>4.0} s] {name}: step {}/{}: {}",
                started.elapsed().as_secs_f64(),
                progress.done + 1,
                progress.total,
                progress.current
            );
        }
    };
    let scene = ReferenceScene::from_world(harness.app.world_mut()).map_err(|e| e.to_string())?;
    let reference_start = Instant::now();
    let options = EvaluateOptions {
        rays_per_pixel: rays,
        thickness: args.thickness,
        maps_dir: Some(out.to_path_buf()),
    };
    let evaluated = evaluate(&results, &scene, &options)?;
    println!(
        "[{:>4.0} s] {name}: references ({} triangles) in {:.1} s",
        started.elapsed().as_secs_f64(),
        scene.triangle_count(),
        reference_start.elapsed().as_secs_f64()
    );
    let mut scene_rows = evaluated.rows;
    score_histories(harness, &plan, &scene, rays, &mut scene_rows)?;
    println!(
        "[{:>4.0} s] {name}: temporal rows done",
        started.elapsed().as_secs_f64()
    );
    score_still_taa(harness, &plan, rays, &mut scene_rows)?;
    println!(
        "[{:>4.0} s] {name}: still TAA rows done",
        started.elapsed().as_secs_f64()
    );
    report.rows.extend(scene_rows);
    report.screen_limits.extend(evaluated.screen_limits);
    Ok(())
}

/// Replaces each configuration with a history's one-frame score (the sweep caught it a few
/// frames into its history) with its exact still-camera rows after each of
/// [`temporal::STILL_FRAMES`] and its camera-path row, and adds the path row of the same
/// configuration without a history (its disoccluded error on the history's disoccluded pixels).
fn score_histories(
    harness: &mut harness::Harness,
    plan: &SweepPlan,
    scene: &ReferenceScene,
    rays: u32,
    rows: &mut Vec<ReportRow>,
) -> Result<(), String> {
    let mut references = None;
    for config in &plan.configs {
        let Some(settings) = config.temporal_settings() else {
            continue;
        };
        // Ours as the sweep's camera (no TAA) runs them: `WithTaa` is `Off` there.
        let without_taa = |config: &SweepConfig| config.ours().map(|s| s.on_camera(false));
        let scored_at = |rows: &[ReportRow], config: &SweepConfig| {
            rows.iter().position(|r| {
                (r.row.config == *config
                    || without_taa(&r.row.config).is_some_and(|s| Some(s) == without_taa(config)))
                    && r.radius.is_some()
                    && UVec2::new(r.row.width, r.row.height) == plan.error_resolution
            })
        };
        let Some(index) = scored_at(rows, config) else {
            continue;
        };
        let template = rows.remove(index);
        let scores = temporal::score(
            harness,
            settings,
            plan.camera_pose,
            plan.error_resolution,
            (scene, REPORT_RADIUS, rays),
            &mut references,
        )?;
        let row = |surface, history| ReportRow {
            surface: Some(surface),
            history: Some(history),
            metrics: None,
            rmse_vs_screen_limit: None,
            error_map: None,
            ..template.clone()
        };
        for (frames, surface) in scores.still {
            let history = HistoryScore::still(frames);
            rows.push(row(surface, history));
        }
        rows.push(row(scores.path.0, scores.path.1));
        // The same pass without a history, timed by the sweep when the plan has it.
        let single = match config {
            SweepConfig::Ao { preset, .. } => SweepConfig::Ao {
                settings: settings.with_temporal(AoTemporal::Off),
                preset: *preset,
            },
            _ => unreachable!("only ours keep a history"),
        };
        if let Some(index) = scored_at(rows, &single) {
            let mut single_row = rows[index].clone();
            single_row.surface = Some(scores.single_frame_path.0);
            single_row.history = Some(scores.single_frame_path.1);
            single_row.metrics = None;
            single_row.rmse_vs_screen_limit = None;
            single_row.error_map = None;
            rows.push(single_row);
        }
    }
    Ok(())
}

/// Adds a row for every configuration scored at its own radius, seen by the harness's
/// camera with TAA at the error resolution from the plan's pose (`harness::still_taa`): its
/// flicker and grain, and the skill of its last frame's AO texture.
fn score_still_taa(
    harness: &mut harness::Harness,
    plan: &SweepPlan,
    rays: u32,
    rows: &mut Vec<ReportRow>,
) -> Result<(), String> {
    let size = plan.error_resolution;
    harness.resize(size.x, size.y);
    let mut camera = harness.camera_mut();
    camera.insert(plan.camera_pose);
    camera.get_mut::<Camera>().unwrap().is_active = true;
    let ruler = StillTaaRuler::new(harness, rays, &[REPORT_RADIUS, BEVY_SSAO_RADIUS])?;
    // At each radius the configuration is scored at without TAA (Bevy's SSAO at its reach and
    // at ours: its grain compares with ours only against the same reference).
    let scored = plan
        .configs
        .iter()
        .flat_map(|config| config.scored_radii().into_iter().map(move |r| (config, r)));
    for (config, radius) in scored {
        let Some(template) = rows.iter().find(|r| {
            r.row.config == *config
                && r.radius == Some(radius)
                && UVec2::new(r.row.width, r.row.height) == size
        }) else {
            continue;
        };
        let template = template.clone();
        let score = ruler
            .measure(harness, radius, true, &|camera| config.apply(camera))
            .map_err(|e| format!("{} under TAA: {e}", config.label()))?;
        rows.push(ReportRow {
            surface: score.last_frame,
            taa: Some(score),
            history: None,
            metrics: None,
            rmse_vs_screen_limit: None,
            error_map: None,
            ..template
        });
    }
    ruler.finish(harness);
    harness.camera_mut().get_mut::<Camera>().unwrap().is_active = false;
    Ok(())
}

/// Despawns the previous scene's meshes, lights and glTF roots.
fn clear_scene(world: &mut World) {
    let doomed: Vec<Entity> = world
        .query_filtered::<Entity, Or<(With<Mesh3d>, With<DirectionalLight>, With<WorldAssetRoot>)>>(
        )
        .iter(world)
        .collect();
    for entity in doomed {
        if let Ok(entity) = world.get_entity_mut(entity) {
            entity.despawn();
        }
    }
}
