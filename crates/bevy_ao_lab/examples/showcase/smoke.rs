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
    /// Whether the view shows the built-in scene, whose crease and open floor the test probes;
    /// a user's glTF scene is checked for AO somewhere instead.
    pub built_in_scene: bool,
}

/// Linear light from a screenshot's sRGB-encoded value.
fn linear(encoded: f32) -> f32 {
    bevy::color::Srgba::gamma_function(encoded)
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
    let camera = main.single().ok().filter(|_| smoke.built_in_scene);
    let result = check_smoke_screenshots(&dir, menu_rect.0, scale, camera);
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

/// The menu region of the window differs from the scene under it, and, given the built-in
/// scene's camera, the AO-only view is dark in the crease by the wall and bright on open floor;
/// without it (a user's scene), AO darkens some of the view and not all of it.
pub fn check_smoke_screenshots(
    dir: &std::path::Path,
    menu: Option<Rect>,
    scale: f32,
    built_in_camera: Option<(&Camera, &GlobalTransform)>,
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
    let Some((camera, transform)) = built_in_camera else {
        let ao_summary = check_ao_somewhere(&ao, &lit, &without_ao)?;
        return Ok(format!(
            "menu differs from the scene by {menu_difference:.3}; {ao_summary}"
        ));
    };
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

type LumaImage = image::ImageBuffer<image::Luma<f32>, Vec<f32>>;

/// Smallest share of the view that AO must darken below [`AO_PRESENT`] in a user's scene: any
/// object standing on anything has contact regions (the tests' small box on a floor,
/// `tests/data/box_on_floor.gltf`, seen from the default camera: 0.3 %; no AO: 0).
const AO_PRESENT_SHARE: f32 = 0.001;
/// An AO value plainly below an open surface's 1.
const AO_PRESENT: f32 = 0.8;

/// For a scene whose geometry the test does not know: the AO view is darker than
/// [`AO_PRESENT`] on some of its pixels and not black on most, and the lit image with AO is
/// darker than without it somewhere.
fn check_ao_somewhere(
    ao: &LumaImage,
    lit: &LumaImage,
    without: &LumaImage,
) -> Result<String, String> {
    let pixels = ao.pixels().count().max(1) as f32;
    let share =
        |test: &dyn Fn(f32) -> bool| ao.pixels().filter(|p| test(p[0])).count() as f32 / pixels;
    let darkened = share(&|v| v < AO_PRESENT);
    let black = share(&|v| v < 0.05);
    let lit_darker = lit
        .pixels()
        .zip(without.pixels())
        .filter(|(a, b)| linear(a[0]) < 0.97 * linear(b[0]))
        .count() as f32
        / pixels;
    if darkened < AO_PRESENT_SHARE || black > 0.5 || lit_darker < AO_PRESENT_SHARE {
        return Err(format!(
            "AO view: {:.2} % of pixels below {AO_PRESENT}, {:.2} % black; lit with AO darker \
             than without on {:.2} % (at least {:.1} %, {:.1} % and at most 50 % black)",
            100.0 * darkened,
            100.0 * black,
            100.0 * lit_darker,
            100.0 * AO_PRESENT_SHARE,
            100.0 * AO_PRESENT_SHARE
        ));
    }
    Ok(format!(
        "user's scene: AO below {AO_PRESENT} on {:.1} % of the view, lit with AO darker than \
         without on {:.1} %",
        100.0 * darkened,
        100.0 * lit_darker
    ))
}
