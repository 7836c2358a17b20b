//! The egui menu: the view image behind it, the two windows, and live GPU times.

use std::time::Duration;

use bevy::prelude::*;
use bevy_ao::diagnostics::AoPass;
use bevy_ao::{
    AoBudgetState, AoBudgetStatus, AoQuality, AoResolution, AoTemporal, AoThickness, AoTimings,
    HbaoEstimator, NormalSource,
};
use bevy_ao_lab::harness::gltf;
use bevy_ao_lab::report::{SEED_RESOLUTIONS, Sweep};
use bevy_egui::EguiContexts;
use bevy_egui::egui::{self, Color32, Pos2, Rect};

use crate::menu::{self, AoSource, Count, MenuState, Slider, ViewMode};
use crate::scene::{GltfScene, MainView, MenuRect, ViewImage};
use crate::sweep::{SweepJob, sweep_controls};

/// Draws the view image behind everything, scaled to fit the window.
pub fn draw_view(mut contexts: EguiContexts, view: Res<ViewImage>) -> Result {
    let ctx = contexts.ctx_mut()?;
    let screen = ctx.content_rect();
    let aspect = view.size.x as f32 / view.size.y as f32;
    let (w, h) = if screen.width() / screen.height() > aspect {
        (screen.height() * aspect, screen.height())
    } else {
        (screen.width(), screen.width() / aspect)
    };
    let rect = Rect::from_center_size(screen.center(), egui::vec2(w, h));
    ctx.layer_painter(egui::LayerId::background()).image(
        view.texture,
        rect,
        Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
        Color32::WHITE,
    );
    Ok(())
}

pub fn draw_menu(
    world_scene: Option<Res<GltfScene>>,
    assets: Res<AssetServer>,
    mut contexts: EguiContexts,
    mut menu: ResMut<MenuState>,
    mut menu_rect: ResMut<MenuRect>,
    mut sweep: ResMut<Sweep>,
    mut job: ResMut<SweepJob>,
    timings: Res<AoTimings>,
    main: Query<(Entity, &Transform, Option<&AoBudgetStatus>), With<MainView>>,
    view: Res<ViewImage>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    if !menu.open {
        egui::Area::new("hint".into())
            .anchor(egui::Align2::LEFT_TOP, egui::vec2(8.0, 8.0))
            .show(ctx, |ui| ui.label("M: menu   P: screenshot"));
        return Ok(());
    }
    let Ok((camera, transform, status)) = main.single() else {
        return Ok(());
    };
    let mut state = menu.clone();
    let first = egui::Window::new("Algorithm")
        .default_pos(Pos2::new(10.0, 10.0))
        .resizable(false)
        .show(ctx, |ui| {
            for (label, source, algorithm) in menu::algorithm_choices() {
                let chosen = state.is_chosen(source, algorithm.as_ref());
                if ui.radio(chosen, label).clicked() && !chosen {
                    state.choose(source, algorithm);
                }
            }
            ui.separator();
            let p = transform.translation;
            ui.label(format!("camera at ({:.2}, {:.2}, {:.2})", p.x, p.y, p.z));
            ui.horizontal(|ui| {
                ui.label("screenshot name");
                ui.text_edit_singleline(&mut state.screenshot_name);
            });
            egui::ComboBox::from_label("render resolution")
                .selected_text(match state.resolution {
                    None => format!("window ({}x{})", view.size.x, view.size.y),
                    Some(r) => format!("{}x{}", r.x, r.y),
                })
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut state.resolution, None, "window");
                    for r in SEED_RESOLUTIONS {
                        ui.selectable_value(
                            &mut state.resolution,
                            Some(r),
                            format!("{}x{}", r.x, r.y),
                        );
                    }
                });
            ui.separator();
            let loading = world_scene
                .as_ref()
                .map(|scene| gltf::load_status(&assets, &scene.0));
            match loading {
                Some(Err(message)) => {
                    ui.label(message);
                }
                Some(Ok(false)) => {
                    ui.label("loading the glTF scene...");
                }
                _ => sweep_controls(ui, &mut sweep, &mut job, transform),
            }
        });
    menu_rect.0 = first.map(|response| response.response.rect);

    egui::Window::new("Parameters")
        .default_pos(Pos2::new(ctx.content_rect().width() - 330.0, 10.0))
        .default_width(310.0)
        .show(ctx, |ui| {
            ui.checkbox(&mut state.ao_enabled, "ambient occlusion on");
            ui.horizontal(|ui| {
                ui.label("view");
                ui.selectable_value(&mut state.view, ViewMode::Lit, "lit");
                ui.selectable_value(&mut state.view, ViewMode::AoOnly, "AO only");
                ui.selectable_value(&mut state.view, ViewMode::Split, "split lit / AO");
            });
            ui.separator();
            ui.label(match state.source {
                AoSource::Plugin => format!("{} parameters", state.ours.algorithm.name()),
                AoSource::Bevy => "Bevy SSAO parameters".into(),
                AoSource::Off => "no AO".into(),
            });
            parameter_ui(ui, &mut state, status);
            ui.separator();
            ui.label("light");
            for control in menu::light_sliders() {
                slider_ui(ui, &mut state, &control);
            }
            ui.label("material");
            for control in menu::material_sliders() {
                slider_ui(ui, &mut state, &control);
            }
            for control in menu::colours() {
                ui.horizontal(|ui| {
                    ui.color_edit_button_rgb((control.field)(&mut state));
                    ui.label(control.label);
                });
            }
            ui.separator();
            timings_ui(ui, &timings, camera);
        });
    if state != *menu {
        *menu = state;
    }
    Ok(())
}

pub fn slider_ui(ui: &mut egui::Ui, state: &mut MenuState, control: &Slider) {
    if let Some(value) = (control.field)(state) {
        ui.add(
            egui::Slider::new(value, control.range.clone())
                .logarithmic(control.logarithmic)
                .text(control.label),
        );
    }
}

pub fn count_ui(ui: &mut egui::Ui, state: &mut MenuState, control: &Count) {
    if let Some(value) = (control.field)(state) {
        ui.add(egui::Slider::new(value, control.range.clone()).text(control.label));
    }
}

pub fn parameter_ui(ui: &mut egui::Ui, state: &mut MenuState, status: Option<&AoBudgetStatus>) {
    if state.source == AoSource::Bevy {
        egui::ComboBox::from_label("quality")
            .selected_text(format!("{:?}", state.bevy_quality))
            .show_ui(ui, |ui| {
                for level in menu::BEVY_LEVELS {
                    ui.selectable_value(&mut state.bevy_quality, level, format!("{level:?}"));
                }
            });
    }
    if state.source != AoSource::Plugin {
        return;
    }
    budget_ui(ui, state, status);
    if state.budget_ms.is_some() {
        // The budget sets every parameter below.
        return;
    }
    ui.horizontal(|ui| {
        ui.label("quality");
        let current = state.quality();
        for quality in AoQuality::ALL {
            if ui
                .selectable_label(current == Some(quality), quality.name())
                .clicked()
            {
                state.choose_quality(quality);
            }
        }
    });
    for control in menu::parameter_counts(state) {
        count_ui(ui, state, &control);
    }
    for control in menu::parameter_sliders(state) {
        slider_ui(ui, state, &control);
    }
    if let bevy_ao::AoAlgorithm::Hbao(hbao) = &mut state.ours.algorithm {
        ui.horizontal(|ui| {
            ui.label("estimator");
            for estimator in HbaoEstimator::ALL {
                ui.selectable_value(&mut hbao.estimator, estimator, estimator.name());
            }
        });
        if hbao.estimator == HbaoEstimator::Cosine {
            let thickness = &mut state.ours.thickness;
            ui.horizontal(|ui| {
                ui.label("thickness");
                let constant = AoThickness::Constant(AoThickness::DEFAULT_METRES);
                ui.selectable_value(thickness, AoThickness::Infinite, "infinite");
                ui.selectable_value(thickness, constant, "0.25 m");
                ui.selectable_value(thickness, AoThickness::back_faces(), "back faces");
            });
        }
    }
    if let Some(normals) = menu::normal_source(state) {
        ui.horizontal(|ui| {
            ui.label("normals");
            ui.selectable_value(normals, NormalSource::FromDepth, "from depth");
            ui.selectable_value(normals, NormalSource::Prepass, "prepass");
        });
    }
    ui.horizontal(|ui| {
        ui.label("blur");
        for (label, blur) in menu::blur_choices(state) {
            let chosen = std::mem::discriminant(&blur) == std::mem::discriminant(&state.ours.blur);
            if ui.selectable_label(chosen, label).clicked() && !chosen {
                state.choose_blur(blur);
            }
        }
    });
    ui.horizontal(|ui| {
        ui.label("resolution");
        ui.selectable_value(&mut state.ours.resolution, AoResolution::Full, "full");
        ui.selectable_value(&mut state.ours.resolution, AoResolution::Half, "half");
    });
    ui.checkbox(
        &mut state.ours.depth_pyramid,
        "far taps from the depth pyramid",
    );
    ui.horizontal(|ui| {
        ui.label("history over frames");
        ui.selectable_value(&mut state.ours.temporal, AoTemporal::Off, "off");
        ui.selectable_value(&mut state.ours.temporal, AoTemporal::with_taa(), "with TAA");
        ui.selectable_value(&mut state.ours.temporal, AoTemporal::accumulate(), "always");
    });
    let (radius, sharpness) = menu::bilateral_controls();
    count_ui(ui, state, &radius);
    slider_ui(ui, state, &sharpness);
    if ui.button("reset to defaults").clicked() {
        state.reset_parameters();
    }
}

/// Per-pass GPU times of the main camera: median over the last second and the last 5 s drawn.
/// The time budget: a checkbox, its milliseconds on a logarithmic slider, and the rung it runs.
fn budget_ui(ui: &mut egui::Ui, state: &mut MenuState, status: Option<&AoBudgetStatus>) {
    let mut on = state.budget_ms.is_some();
    ui.horizontal(|ui| {
        ui.checkbox(&mut on, "time budget");
        let mut ms = state
            .budget_ms
            .unwrap_or(bevy_ao::AoBudget::default().milliseconds);
        if on {
            // lavapipe takes hundreds of ms where a GPU takes one.
            ui.add(
                egui::Slider::new(&mut ms, 0.1..=2000.0)
                    .logarithmic(true)
                    .suffix(" ms"),
            );
        }
        state.budget_ms = on.then_some(ms);
    });
    let Some(status) = status.filter(|_| on) else {
        return;
    };
    let measured = status
        .measured_ms
        .map_or("not measured yet".into(), |ms| format!("{ms:.2} ms"));
    let state_text = match status.state {
        AoBudgetState::Measuring => "measuring".to_string(),
        AoBudgetState::Settled => "settled".into(),
        AoBudgetState::Compiling(next) => format!("compiling {}", next.name()),
        AoBudgetState::OverBudget => "over budget at the cheapest level".into(),
        AoBudgetState::NoTimings => "no GPU times: level held".into(),
        AoBudgetState::Unsupported => "this device runs no AO".into(),
    };
    ui.label(format!(
        "running {}: {measured} ({state_text})",
        status.rung.name()
    ));
}

pub fn timings_ui(ui: &mut egui::Ui, timings: &AoTimings, camera: Entity) {
    ui.label("GPU time per pass (median of the last second)");
    let keys: Vec<_> = timings.keys_of(camera).cloned().collect();
    if keys.is_empty() {
        ui.label("(no samples yet)");
        return;
    }
    let window = Duration::from_secs(5);
    let series: Vec<(AoPass, Vec<(f64, f64)>)> = keys
        .iter()
        .map(|key| (key.pass, timings.recent(key, window)))
        .collect();
    for key in &keys {
        if let Some(stats) = timings.recent_stats(key, Duration::from_secs(1)) {
            ui.label(format!(
                "{:>16}: {:7.3} ms  ({}x{})",
                key.pass.name(),
                stats.median_ms,
                key.width,
                key.height
            ));
        }
    }
    let (response, painter) = ui.allocate_painter(egui::vec2(290.0, 70.0), egui::Sense::hover());
    let rect = response.rect;
    painter.rect_filled(rect, 2.0, Color32::from_gray(24));
    let max_ms = series
        .iter()
        .flat_map(|(_, s)| s.iter().map(|p| p.1))
        .fold(0.0, f64::max)
        .max(1e-3);
    let palette = [
        Color32::from_rgb(80, 160, 255),
        Color32::from_rgb(120, 220, 120),
        Color32::from_rgb(255, 120, 100),
        Color32::from_rgb(230, 200, 90),
    ];
    for (i, (_, samples)) in series.iter().enumerate() {
        let points: Vec<Pos2> = samples
            .iter()
            .map(|(ago, ms)| {
                Pos2::new(
                    rect.right() - (*ago as f32 / window.as_secs_f32()) * rect.width(),
                    rect.bottom() - (*ms / max_ms) as f32 * rect.height(),
                )
            })
            .collect();
        painter.add(egui::Shape::line(
            points,
            egui::Stroke::new(1.5, palette[i % palette.len()]),
        ));
    }
    painter.text(
        rect.left_top() + egui::vec2(4.0, 2.0),
        egui::Align2::LEFT_TOP,
        format!("{max_ms:.2} ms, last 5 s"),
        egui::FontId::monospace(10.0),
        Color32::LIGHT_GRAY,
    );
}
