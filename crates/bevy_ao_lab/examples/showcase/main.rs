//! The showcase: fly through a scene and compare SSAO, SSAO+, HBAO and Bevy's own SSAO live.
//!
//! ```text
//! cargo run -p bevy_ao_lab --example showcase -- [--gltf FILE] [--smoke-test DIR]
//!     [--run-sweep]
//! ```
//!
//! - **M** opens and closes the menu. While it is closed, **WASD** moves, **E**/**Q** go up and
//!   down, **Shift** is faster and the mouse looks around; while it is open the camera stands
//!   still and the mouse drives the menu.
//! - **P** saves `<name>_lit.png` and `<name>_ao.png` (the lit image and the AO-only view, at the
//!   render resolution) under the name typed in the menu.
//! - The menu's first window picks the algorithm, shows the camera position, the screenshot name
//!   and the render resolution (the seed's six or the window's) and runs the resolution sweep of
//!   the report; the second holds AO on/off, the blur, every parameter of the algorithm, the
//!   light and the material, the view (lit, AO only, split lit/AO) and live per-pass GPU times.
//!
//! Without a GPU it runs on lavapipe, slowly. `--smoke-test DIR` renders a few frames with the
//! menu open, saves screenshots into DIR, checks that the menu and the AO are visible, and exits
//! (CI runs it under Xvfb). `--run-sweep` presses the sweep button at start and exits once its
//! report is written.

mod menu;
mod scene;
mod screenshots;
mod smoke;
mod sweep;
mod ui;

use std::path::PathBuf;
use std::process::ExitCode;

use bevy::prelude::*;
use bevy::window::WindowResolution;
use bevy_ao::AmbientOcclusionPlugin;
use bevy_ao_lab::harness::gltf;
use bevy_ao_lab::report::SweepPlugin;
use bevy_egui::{EguiGlobalSettings, EguiPlugin, EguiPrimaryContextPass};

use menu::MenuState;
use scene::{MenuRect, SceneSource};
use screenshots::ScreenshotJob;
use smoke::SmokeTest;
use sweep::SweepJob;

struct Args {
    pub gltf: Option<PathBuf>,
    pub smoke_test: Option<PathBuf>,
    pub run_sweep: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        gltf: None,
        smoke_test: None,
        run_sweep: false,
    };
    let mut iter = std::env::args().skip(1);
    while let Some(arg) = iter.next() {
        let mut value = || iter.next().ok_or(format!("{arg} needs a value"));
        match arg.as_str() {
            "--gltf" => args.gltf = Some(value()?.into()),
            "--smoke-test" => args.smoke_test = Some(value()?.into()),
            "--run-sweep" => args.run_sweep = true,
            other => {
                return Err(format!(
                    "unknown argument {other}; usage: showcase [--gltf FILE] [--smoke-test DIR] \
                     [--run-sweep]"
                ));
            }
        }
    }
    Ok(args)
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(args) => args,
        Err(message) => {
            eprintln!("showcase: {message}");
            return ExitCode::FAILURE;
        }
    };
    // Bevy panics while building its renderer when no adapter exists.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| app(args).run())) {
        Ok(AppExit::Success) => ExitCode::SUCCESS,
        Ok(AppExit::Error(code)) => ExitCode::from(code.get()),
        Err(_) => {
            eprintln!(
                "showcase: no usable GPU adapter or window: install a Vulkan driver (without a \
                 GPU, Debian's `mesa-vulkan-drivers` provides lavapipe, the CPU driver) and run \
                 it on a desktop (or under `xvfb-run`)"
            );
            ExitCode::FAILURE
        }
    }
}

fn app(args: Args) -> App {
    let mut app = App::new();
    let smoke = args.smoke_test.is_some();
    app.add_plugins(DefaultPlugins.set(gltf::asset_plugin()).set(WindowPlugin {
        primary_window: Some(Window {
            title: "bevy_ao showcase".into(),
            resolution: if smoke {
                WindowResolution::new(960, 540)
            } else {
                WindowResolution::new(1280, 720)
            },
            ..default()
        }),
        ..default()
    }))
    .add_plugins((EguiPlugin::default(), AmbientOcclusionPlugin, SweepPlugin))
    .init_resource::<MenuState>()
    .init_resource::<SweepJob>()
    .init_resource::<ScreenshotJob>()
    .init_resource::<MenuRect>()
    .insert_resource(SceneSource(args.gltf.clone()))
    .add_systems(Startup, scene::setup)
    .add_systems(
        Update,
        (
            scene::toggle_menu,
            scene::fly_camera,
            scene::apply_menu,
            scene::fit_view_image,
            screenshots::take_screenshots,
            sweep::finish_sweep,
        )
            .chain(),
    )
    .add_systems(
        EguiPrimaryContextPass,
        (ui::draw_view, ui::draw_menu).chain(),
    );
    app.world_mut()
        .resource_mut::<EguiGlobalSettings>()
        .auto_create_primary_context = false;
    if args.run_sweep {
        app.add_systems(
            Update,
            sweep::press_sweep_button_and_exit.after(sweep::finish_sweep),
        );
    }
    if let Some(dir) = args.smoke_test {
        app.insert_resource(SmokeTest {
            dir,
            frame: 0,
            built_in_scene: args.gltf.is_none(),
        })
        .add_systems(
            Update,
            smoke::run_smoke_test.after(screenshots::take_screenshots),
        );
    }
    app
}
