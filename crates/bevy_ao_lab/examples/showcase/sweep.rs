//! The resolution sweep from the menu: the report written on a worker thread.

use std::path::PathBuf;
use std::thread::JoinHandle;

use bevy::prelude::*;
use bevy_ao_lab::ground_truth::ReferenceScene;
use bevy_ao_lab::report::{DeviceInfo, EvaluateOptions, Sweep, SweepPlan, evaluate, write_report};
use bevy_egui::egui;

use crate::scene::MainView;

/// The menu's sweep: running, then the report written on a worker thread.
#[derive(Resource, Default)]
pub struct SweepJob {
    pub writing: Option<JoinHandle<Result<PathBuf, String>>>,
    pub status: String,
}

pub fn sweep_controls(ui: &mut egui::Ui, sweep: &mut Sweep, job: &mut SweepJob, pose: &Transform) {
    if let Some(progress) = sweep.progress() {
        ui.add(
            egui::ProgressBar::new(progress.done as f32 / progress.total.max(1) as f32).text(
                format!("{}/{}: {}", progress.done, progress.total, progress.current),
            ),
        );
    } else if job.writing.is_some() {
        ui.label("sweep done; ray-tracing the reference and writing the report...");
    } else if ui
        .button("run resolution sweep (quick report)")
        .on_hover_text("all algorithms and Bevy's SSAO at 320x180 and 640x360 from this viewpoint")
        .clicked()
    {
        sweep.start(SweepPlan::quick("showcase_menu", *pose));
        job.status.clear();
    }
    if !job.status.is_empty() {
        ui.label(&job.status);
    }
}

/// Once the sweep finishes: reference and report on a worker thread, so the app keeps running.
pub fn finish_sweep(world: &mut World) {
    let finished = world
        .resource::<SweepJob>()
        .writing
        .as_ref()
        .is_some_and(|handle| handle.is_finished());
    if finished {
        let handle = world.resource_mut::<SweepJob>().writing.take().unwrap();
        let status = match handle.join() {
            Ok(Ok(path)) => format!("wrote {}", path.display()),
            Ok(Err(message)) => format!("report failed: {message}"),
            Err(_) => "report failed (panic)".into(),
        };
        info!("showcase: {status}");
        world.resource_mut::<SweepJob>().status = status;
    }
    let Some(results) = world.resource_mut::<Sweep>().take_results() else {
        return;
    };
    let (scene, device) = match (
        ReferenceScene::from_world(world),
        DeviceInfo::from_world(world),
    ) {
        (Ok(scene), Some(device)) => (scene, device),
        (Err(e), _) => {
            world.resource_mut::<SweepJob>().status = format!("no reference: {e}");
            return;
        }
        (_, None) => return,
    };
    let handle = std::thread::spawn(move || {
        let dir = PathBuf::from(format!("report/{}/showcase-menu", device.folder_name()));
        let options = EvaluateOptions {
            maps_dir: Some(dir.clone()),
            ..EvaluateOptions::new(64)
        };
        let evaluation = evaluate(&results, &scene, &options)?;
        write_report(
            &dir,
            &device,
            &evaluation.rows,
            &evaluation.screen_limits,
            &["Run from the showcase menu.".into()],
        )?;
        Ok(dir)
    });
    world.resource_mut::<SweepJob>().writing = Some(handle);
}

/// `--run-sweep`: what the sweep button does, from the start; exits once the report is written.
pub fn press_sweep_button_and_exit(
    mut started: Local<bool>,
    mut sweep: ResMut<Sweep>,
    job: Res<SweepJob>,
    main: Query<&Transform, With<MainView>>,
    mut exit: MessageWriter<AppExit>,
) {
    if !*started {
        if let Ok(pose) = main.single() {
            sweep.start(SweepPlan::quick("showcase_menu", *pose));
            *started = true;
        }
        return;
    }
    if !sweep.is_running() && job.writing.is_none() && !job.status.is_empty() {
        println!("showcase: {}", job.status);
        exit.write(if job.status.starts_with("wrote") {
            AppExit::Success
        } else {
            AppExit::error()
        });
    }
}
