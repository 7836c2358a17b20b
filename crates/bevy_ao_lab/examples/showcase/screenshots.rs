//! P's screenshots: the lit image, then the AO-only view, of the view image.

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy_egui::EguiContexts;

use crate::menu::{MenuState, ViewMode};
use crate::scene::{ViewImage, shortcut_pressed};

/// P's screenshot sequence, of the view image: lit, AO only, then lit with AO off (the same
/// view without AO, for a side-by-side comparison).
#[derive(Resource, Default)]
pub struct ScreenshotJob {
    pub name: Option<String>,
    pub frame: u32,
}

impl ScreenshotJob {
    /// The view the sequence needs on screen right now.
    pub fn view_override(&self) -> Option<ViewMode> {
        self.name.as_ref()?;
        Some(match self.frame {
            0..4 => ViewMode::Lit,
            4..8 => ViewMode::AoOnly,
            _ => ViewMode::Lit,
        })
    }

    /// Whether the sequence needs AO off right now (its last image).
    pub fn ao_off_override(&self) -> bool {
        self.name.is_some() && self.frame >= 8
    }
}

pub fn take_screenshots(
    mut commands: Commands,
    keys: Res<ButtonInput<KeyCode>>,
    menu: Res<MenuState>,
    mut contexts: EguiContexts,
    mut job: ResMut<ScreenshotJob>,
    view: Res<ViewImage>,
) {
    if job.name.is_none() && shortcut_pressed(&keys, &mut contexts, KeyCode::KeyP) {
        job.name = Some(menu.screenshot_name.clone());
        job.frame = 0;
    }
    let Some(name) = job.name.clone() else {
        return;
    };
    // Three frames for each view change to reach the image before it is captured.
    match job.frame {
        3 => {
            commands
                .spawn(Screenshot::image(view.handle.clone()))
                .observe(save_to_disk(format!("{name}_lit.png")));
        }
        7 => {
            commands
                .spawn(Screenshot::image(view.handle.clone()))
                .observe(save_to_disk(format!("{name}_ao.png")));
        }
        11 => {
            commands
                .spawn(Screenshot::image(view.handle.clone()))
                .observe(save_to_disk(format!("{name}_lit_without_ao.png")));
        }
        12 => {
            info!("showcase: saved {name}_lit.png, {name}_ao.png and {name}_lit_without_ao.png");
            job.name = None;
            return;
        }
        _ => {}
    }
    job.frame += 1;
}
