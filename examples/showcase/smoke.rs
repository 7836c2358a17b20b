//! The smoke test CI runs under Xvfb: screenshots of the window and the view, checked.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy::window::PrimaryWindow;
use bevy_egui::egui::Rect;

use crate::scene::{MainView, MenuRect};
use crate::screenshots::ScreenshotJob;

#[derive(Resource)]
pub struct SmokeTest {
    pub dir: PathBuf,
    pub frame: u32,
}

/// The most the lit image may keep of its linear brightness in the contact region with AO on.
/// There HBAO reads about 0.79 and ambient light is most of the light (low sun, strong sky), so
/// the lit image keeps about 0.85 (measured on lavapipe); a 10 % drop is plainly visible, and
/// the bound fails a showcase lit mostly by the sun (the earlier 2000 lux sun with a weak
/// ambient kept 0.96 there: AO invisible).
const CONTACT_DARKENING: f32 = 0.9;

/// Frames before the first capture: pipelines compile in the background on lavapipe.
pub const SMOKE_WARMUP_FRAMES: u32 = 60;

pub fn run_smoke_test(
    mut commands: Commands,
    mut smoke: ResMut<SmokeTest>,
    mut job: ResMut<ScreenshotJob>,
    menu_rect: Res<MenuRect>,
    windows: Query<&Window, With<PrimaryWindow>>,
    main: Query<(&Camera, &GlobalTransform), With<MainView>>,
    mut exit: MessageWriter<AppExit>,
) {
    smoke.frame += 1;
    let frame = smoke.frame;
    let dir = smoke.dir.clone();
    if frame == SMOKE_WARMUP_FRAMES {
        std::fs::create_dir_all(&dir).expect("smoke-test folder");
        commands
            .spawn(Screenshot::primary_window())
            .observe(save_to_disk(dir.join("window.png")));
        job.name = Some(dir.join("view").to_string_lossy().into_owned());
        job.frame = 0;
    }
    if frame < SMOKE_WARMUP_FRAMES + 40 {
        return;
    }
    let scale = windows.single().map_or(1.0, |w| w.scale_factor());
    let result = check_smoke_screenshots(&dir, menu_rect.0, scale, main.single().ok());
    match &result {
        Ok(summary) => println!("showcase smoke test passed: {summary}"),
        Err(message) => eprintln!("showcase smoke test FAILED: {message}"),
    }
    exit.write(if result.is_ok() {
        AppExit::Success
    } else {
        AppExit::error()
    });
}

/// The menu region of the window differs from the scene under it, and the AO-only view is dark
/// in the crease by the wall and bright on open floor.
pub fn check_smoke_screenshots(
    dir: &std::path::Path,
    menu: Option<Rect>,
    scale: f32,
    camera: Option<(&Camera, &GlobalTransform)>,
) -> Result<String, String> {
    let open = |name: &str| {
        image::open(dir.join(name))
            .map(|i| i.to_luma32f())
            .map_err(|e| format!("{name}: {e}"))
    };
    let (window, lit, ao) = (
        open("window.png")?,
        open("view_lit.png")?,
        open("view_ao.png")?,
    );
    let menu = menu.ok_or("the menu was not drawn")?;
    let (x0, y0) = ((menu.min.x * scale) as u32, (menu.min.y * scale) as u32);
    let (x1, y1) = (
        ((menu.max.x * scale) as u32).min(window.width()),
        ((menu.max.y * scale) as u32).min(window.height()),
    );
    if lit.dimensions() != window.dimensions() {
        return Err(format!(
            "view {:?} and window {:?} differ in size",
            lit.dimensions(),
            window.dimensions()
        ));
    }
    let mut difference = 0.0;
    let mut count: f32 = 0.0;
    for y in y0..y1 {
        for x in x0..x1 {
            difference += (window.get_pixel(x, y)[0] - lit.get_pixel(x, y)[0]).abs();
            count += 1.0;
        }
    }
    let menu_difference = difference / count.max(1.0);
    if count < 1000.0 || menu_difference < 0.05 {
        return Err(format!(
            "menu region {x0},{y0}..{x1},{y1}: mean difference from the scene {menu_difference:.3}"
        ));
    }
    let without_ao = open("view_lit_without_ao.png")?;
    let (camera, transform) = camera.ok_or("no camera")?;
    let mean_in = |image: &image::ImageBuffer<image::Luma<f32>, Vec<f32>>,
                   world: Vec3|
     -> Result<f32, String> {
        let p = camera
            .world_to_viewport(transform, world)
            .map_err(|e| format!("{world} is off screen: {e:?}"))?;
        let mut sum = 0.0;
        for dy in -2..=2 {
            for dx in -2..=2 {
                let x = (p.x * scale) as i32 + dx;
                let y = (p.y * scale) as i32 + dy;
                sum += image.get_pixel(
                    x.clamp(0, image.width() as i32 - 1) as u32,
                    y.clamp(0, image.height() as i32 - 1) as u32,
                )[0];
            }
        }
        Ok(sum / 25.0)
    };
    // Floor right against the wall, between the sphere and the columns; open floor near the
    // camera, more than a radius from everything.
    let (crease_point, open_point) = (Vec3::new(1.1, 0.0, -1.97), Vec3::new(0.2, 0.0, 1.8));
    let crease = mean_in(&ao, crease_point)?;
    let open_floor = mean_in(&ao, open_point)?;
    // HBAO (the default) gives about 0.75 on floor within 15 cm of a wall and 1.0 on open floor in
    // the render tests' crease scene; the 5x5 probe also catches some wall.
    if !(crease < open_floor - 0.1 && open_floor > 0.8) {
        return Err(format!(
            "AO view: crease {crease:.3}, open floor {open_floor:.3}"
        ));
    }
    // The lit image with AO against the same frame without: contact regions must be plainly
    // darker, open floor not.
    // Ratios of linear light: the screenshots are sRGB-encoded.
    let linear = |encoded: f32| bevy::color::Srgba::gamma_function(encoded);
    let contact =
        linear(mean_in(&lit, crease_point)?) / linear(mean_in(&without_ao, crease_point)?);
    let open = linear(mean_in(&lit, open_point)?) / linear(mean_in(&without_ao, open_point)?);
    if !(contact < CONTACT_DARKENING && open > 0.97) {
        return Err(format!(
            "lit with AO / without: contact {contact:.3} (must be below {CONTACT_DARKENING}), \
             open floor {open:.3}"
        ));
    }
    Ok(format!(
        "menu differs from the scene by {menu_difference:.3}; AO crease {crease:.3}, open floor \
         {open_floor:.3}; lit with AO / without: contact {contact:.3}, open floor {open:.3}"
    ))
}
