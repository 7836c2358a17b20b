//! The scene side: cameras, the fly camera, the view image, and the menu's state applied to the
//! cameras, the light and the materials.

use bevy::camera::{Hdr, RenderTarget, Viewport};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::input::mouse::AccumulatedMouseMotion;
use bevy::pbr::ScreenSpaceAmbientOcclusion;
use bevy::prelude::*;
use bevy::window::{CursorGrabMode, CursorOptions, PrimaryWindow};
use bevy_ao::{AmbientOcclusion, AoBudget, AoDebugView};
use bevy_ao_lab::harness::gltf;
use bevy_ao_lab::report::target_image;
use bevy_ao_lab::scenes::BenchScene;
use bevy_egui::egui::{self, Rect};
use bevy_egui::{EguiContexts, EguiTextureHandle, PrimaryEguiContext};
use std::path::PathBuf;

use crate::menu::{MenuState, SceneSettings, ViewMode};
use crate::screenshots::ScreenshotJob;

/// The glTF file to show instead of the showcase scene.
#[derive(Resource)]
pub struct SceneSource(pub Option<PathBuf>);

/// The glTF scene being shown, while it may still be loading.
#[derive(Resource)]
pub struct GltfScene(pub Handle<WorldAsset>);

/// The camera the menu drives (lit, or the left half in split view).
#[derive(Component)]
pub struct MainView;

/// The right half of the split view (AO only); inactive otherwise.
#[derive(Component)]
pub struct SplitView;

#[derive(Component)]
pub struct Sun;

/// Yaw and pitch of the fly camera, in radians.
#[derive(Component, Default)]
pub struct FlyCamera {
    pub yaw: f32,
    pub pitch: f32,
}

/// The image the 3D cameras render into, shown behind the menu.
#[derive(Resource)]
pub struct ViewImage {
    pub handle: Handle<Image>,
    pub size: UVec2,
    pub texture: egui::TextureId,
}

/// The menu's first window on screen (egui points), for the smoke test.
#[derive(Resource, Default)]
pub struct MenuRect(pub Option<Rect>);

pub fn setup(world: &mut World) {
    let pose = match world.resource::<SceneSource>().0.clone() {
        Some(path) => {
            match gltf::spawn(world, &path) {
                Ok(handle) => {
                    world.insert_resource(GltfScene(handle));
                    bevy_ao_lab::scenes::spawn_sun(world, 2000.0, Vec3::new(0.4, -1.0, -0.5));
                }
                Err(message) => {
                    error!("showcase: {message}; showing the built-in scene");
                    BenchScene::Showcase.spawn(world);
                }
            }
            Transform::from_xyz(0.0, 2.0, 5.0).looking_at(Vec3::ZERO, Vec3::Y)
        }
        None => {
            BenchScene::Showcase.spawn(world);
            paint_showcase(world);
            BenchScene::Showcase.camera_pose()
        }
    };
    // The scene's own sun becomes the menu's light, casting shadows: in them only ambient
    // light remains, which is what AO darkens.
    let suns: Vec<Entity> = world
        .query_filtered::<Entity, With<DirectionalLight>>()
        .iter(world)
        .collect();
    for sun in suns {
        let mut sun = world.entity_mut(sun);
        sun.insert(Sun);
        if let Some(mut light) = sun.get_mut::<DirectionalLight>() {
            light.shadow_maps_enabled = true;
        }
    }
    let (yaw, pitch, _) = pose.rotation.to_euler(EulerRot::YXZ);
    let target = new_target(world, UVec2::new(16, 16));
    let ambient = AmbientLight {
        brightness: MenuState::default().ambient_brightness,
        ..default()
    };
    // HDR with Bevy's default tonemapping, as a game's camera.
    world.spawn((
        Camera3d::default(),
        Hdr,
        Tonemapping::TonyMcMapface,
        RenderTarget::Image(target.clone().into()),
        Msaa::Off,
        pose,
        FlyCamera { yaw, pitch },
        ambient.clone(),
        MainView,
    ));
    world.spawn((
        Camera3d::default(),
        Camera {
            order: 1,
            is_active: false,
            // The left half belongs to the main camera.
            clear_color: ClearColorConfig::None,
            ..default()
        },
        Hdr,
        Tonemapping::TonyMcMapface,
        RenderTarget::Image(target.clone().into()),
        Msaa::Off,
        pose,
        ambient,
        AoDebugView,
        SplitView,
    ));
    // The window's only camera draws the menu and the view image.
    world.spawn((
        Camera2d,
        Camera {
            order: 2,
            ..default()
        },
        PrimaryEguiContext,
    ));
    world.insert_resource(ViewImage {
        handle: target,
        size: UVec2::new(16, 16),
        texture: egui::TextureId::default(),
    });
}

/// Gives the built-in scene's meshes colours of their own (the shared scenes are grey, for the
/// report's metrics): floor, wall, steps, sphere, columns and cloth tell apart at a glance.
fn paint_showcase(world: &mut World) {
    const PALETTE: [[f32; 3]; 6] = [
        [0.50, 0.42, 0.32],
        [0.55, 0.22, 0.14],
        [0.18, 0.30, 0.50],
        [0.33, 0.45, 0.28],
        [0.62, 0.58, 0.50],
        [0.45, 0.30, 0.45],
    ];
    let meshes: Vec<Entity> = world
        .query_filtered::<Entity, With<MeshMaterial3d<StandardMaterial>>>()
        .iter(world)
        .collect();
    for (index, entity) in meshes.into_iter().enumerate() {
        let [r, g, b] = PALETTE[index % PALETTE.len()];
        let material = world
            .resource_mut::<Assets<StandardMaterial>>()
            .add(StandardMaterial {
                base_color: Color::linear_rgb(r, g, b),
                perceptual_roughness: 0.8,
                ..default()
            });
        world.entity_mut(entity).insert(MeshMaterial3d(material));
    }
}

pub fn new_target(world: &mut World, size: UVec2) -> Handle<Image> {
    world
        .resource_mut::<Assets<Image>>()
        .add(target_image(size))
}

/// A one-key shortcut, unless the key is typed into a menu field (the screenshot name).
pub fn shortcut_pressed(
    keys: &ButtonInput<KeyCode>,
    contexts: &mut EguiContexts,
    key: KeyCode,
) -> bool {
    keys.just_pressed(key)
        && !contexts
            .ctx_mut()
            .is_ok_and(|ctx| ctx.egui_wants_keyboard_input())
}

pub fn toggle_menu(
    keys: Res<ButtonInput<KeyCode>>,
    mut menu: ResMut<MenuState>,
    mut contexts: EguiContexts,
    mut cursor: Query<&mut CursorOptions, With<PrimaryWindow>>,
) {
    if shortcut_pressed(&keys, &mut contexts, KeyCode::KeyM) {
        menu.open = !menu.open;
    }
    if let Ok(mut cursor) = cursor.single_mut() {
        let (grab, visible) = if menu.open {
            (CursorGrabMode::None, true)
        } else {
            (CursorGrabMode::Locked, false)
        };
        if cursor.grab_mode != grab {
            cursor.grab_mode = grab;
            cursor.visible = visible;
        }
    }
}

pub fn fly_camera(
    time: Res<Time>,
    keys: Res<ButtonInput<KeyCode>>,
    motion: Res<AccumulatedMouseMotion>,
    menu: Res<MenuState>,
    mut main: Query<(&mut Transform, &mut FlyCamera), With<MainView>>,
    mut split: Query<&mut Transform, (With<SplitView>, Without<MainView>)>,
) {
    let Ok((mut transform, mut fly)) = main.single_mut() else {
        return;
    };
    if !menu.open {
        fly.yaw -= motion.delta.x * 0.003;
        fly.pitch = (fly.pitch - motion.delta.y * 0.003).clamp(-1.5, 1.5);
        transform.rotation = Quat::from_euler(EulerRot::YXZ, fly.yaw, fly.pitch, 0.0);
        let mut direction = Vec3::ZERO;
        for (key, axis) in [
            (KeyCode::KeyW, transform.forward().as_vec3()),
            (KeyCode::KeyS, -transform.forward().as_vec3()),
            (KeyCode::KeyD, transform.right().as_vec3()),
            (KeyCode::KeyA, -transform.right().as_vec3()),
            (KeyCode::KeyE, Vec3::Y),
            (KeyCode::KeyQ, -Vec3::Y),
        ] {
            if keys.pressed(key) {
                direction += axis;
            }
        }
        let fast = keys.any_pressed([KeyCode::ShiftLeft, KeyCode::ShiftRight]);
        let speed = if fast { 8.0 } else { 2.0 };
        transform.translation += direction.normalize_or_zero() * speed * time.delta_secs();
    }
    if let Ok(mut split) = split.single_mut() {
        *split = *transform;
    }
}

/// Applies what changed in the menu to the cameras, the light and the materials.
pub fn apply_menu(
    mut commands: Commands,
    menu: Res<MenuState>,
    screenshot: Res<ScreenshotJob>,
    mut applied: Local<Option<SceneSettings>>,
    cameras: Query<Entity, Or<(With<MainView>, With<SplitView>)>>,
    main: Query<Entity, With<MainView>>,
    mut split: Query<&mut Camera, With<SplitView>>,
    mut ambient: Query<&mut AmbientLight>,
    mut sun: Query<(&mut DirectionalLight, &mut Transform), With<Sun>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let mut wanted = menu.scene_settings();
    if let Some(view) = screenshot.view_override() {
        wanted.view = view;
    }
    if screenshot.ao_off_override() {
        wanted.ours = None;
        wanted.bevy = None;
    }
    let previous = applied.clone();
    let changed = |f: &dyn Fn(&SceneSettings) -> bool| previous.as_ref().is_none_or(f);
    if changed(&|p| p.ours != wanted.ours || p.bevy != wanted.bevy || p.budget != wanted.budget) {
        for camera in &cameras {
            let mut camera = commands.entity(camera);
            match wanted.ours {
                Some(settings) => camera.insert(settings),
                None => camera.remove::<AmbientOcclusion>(),
            };
            // The budget then replaces the settings with its rung's.
            match wanted.budget {
                Some(budget) => camera.insert(budget),
                None => camera.remove::<AoBudget>(),
            };
            match &wanted.bevy {
                Some(settings) => camera.insert(settings.clone()),
                // Bevy's SSAO required a normal prepass; ours adds its own when it needs one.
                None => camera.remove::<(
                    ScreenSpaceAmbientOcclusion,
                    bevy::core_pipeline::prepass::NormalPrepass,
                )>(),
            };
        }
    }
    if changed(&|p| p.view != wanted.view) {
        for camera in &main {
            match wanted.view {
                ViewMode::AoOnly => commands.entity(camera).insert(AoDebugView),
                _ => commands.entity(camera).remove::<AoDebugView>(),
            };
        }
        for mut camera in &mut split {
            camera.is_active = wanted.view == ViewMode::Split;
        }
    }
    if changed(&|p| p.ambient_brightness != wanted.ambient_brightness) {
        for mut light in &mut ambient {
            light.brightness = wanted.ambient_brightness;
        }
    }
    for (mut light, mut transform) in &mut sun {
        light.illuminance = wanted.sun_illuminance;
        let [r, g, b] = wanted.sun_colour;
        light.color = Color::linear_rgb(r, g, b);
        *transform = Transform::default().looking_to(wanted.sun_direction, Vec3::Y);
    }
    // Materials only when the user edits them, so a glTF scene keeps its own until then.
    if previous
        .as_ref()
        .is_some_and(|p| p.base_colour != wanted.base_colour || p.roughness != wanted.roughness)
    {
        let [r, g, b] = wanted.base_colour;
        for (_, material) in materials.iter_mut() {
            material.base_color = Color::linear_rgb(r, g, b);
            material.perceptual_roughness = wanted.roughness;
        }
    }
    *applied = Some(wanted);
}

/// Keeps the view image at the chosen resolution (or the window's) and the cameras' viewports
/// on it: full image, or left and right halves in split view.
pub fn fit_view_image(
    mut commands: Commands,
    menu: Res<MenuState>,
    screenshot: Res<ScreenshotJob>,
    window: Query<&Window, With<PrimaryWindow>>,
    mut view: ResMut<ViewImage>,
    mut images: ResMut<Assets<Image>>,
    mut contexts: EguiContexts,
    mut main: Query<(Entity, &mut Camera), (With<MainView>, Without<SplitView>)>,
    mut split: Query<(Entity, &mut Camera), With<SplitView>>,
) {
    let Ok(window) = window.single() else {
        return;
    };
    let size = menu
        .resolution
        .unwrap_or(UVec2::new(
            window.physical_width(),
            window.physical_height(),
        ))
        .max(UVec2::splat(2));
    if size != view.size {
        let handle = images.add(target_image(size));
        contexts.remove_image(view.handle.id());
        view.texture = contexts.add_image(EguiTextureHandle::Strong(handle.clone()));
        view.handle = handle.clone();
        view.size = size;
        for (entity, _) in main.iter().chain(split.iter()) {
            commands
                .entity(entity)
                .insert(RenderTarget::Image(handle.clone().into()));
        }
    }
    let split_view = screenshot.view_override().unwrap_or(menu.view) == ViewMode::Split;
    let half = UVec2::new(size.x / 2, size.y);
    for (_, mut camera) in &mut main {
        let viewport = split_view.then(|| Viewport {
            physical_size: half,
            ..default()
        });
        if camera.viewport.as_ref().map(|v| v.physical_size)
            != viewport.as_ref().map(|v| v.physical_size)
        {
            camera.viewport = viewport;
        }
    }
    for (_, mut camera) in &mut split {
        let viewport = Viewport {
            physical_position: UVec2::new(half.x, 0),
            physical_size: UVec2::new(size.x - half.x, size.y),
            ..default()
        };
        let current = camera
            .viewport
            .as_ref()
            .map(|v| (v.physical_position, v.physical_size));
        if current != Some((viewport.physical_position, viewport.physical_size)) {
            camera.viewport = Some(viewport);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::menu::{self, AoSource, BEVY_LEVELS};
    use bevy_ao::AoBlur;

    /// `apply_menu` in a world with the showcase's cameras, sun and one material.
    fn app() -> App {
        let mut app = App::new();
        app.init_resource::<MenuState>()
            .init_resource::<ScreenshotJob>()
            .init_resource::<Assets<StandardMaterial>>()
            .add_systems(Update, apply_menu);
        let defaults = MenuState::default();
        let [r, g, b] = defaults.base_colour;
        app.world_mut()
            .resource_mut::<Assets<StandardMaterial>>()
            .add(StandardMaterial {
                base_color: Color::linear_rgb(r, g, b),
                perceptual_roughness: defaults.roughness,
                ..default()
            });
        let world = app.world_mut();
        world.spawn((Camera::default(), AmbientLight::default(), MainView));
        world.spawn((
            Camera {
                is_active: false,
                ..default()
            },
            AmbientLight::default(),
            SplitView,
        ));
        world.spawn((DirectionalLight::default(), Transform::default(), Sun));
        app.update();
        app
    }

    /// What the world shows, in the menu's terms.
    fn observe(app: &mut App) -> SceneSettings {
        let world = app.world_mut();
        let (ours, budget, bevy, debug, ambient) = world
            .query_filtered::<(
                Option<&AmbientOcclusion>,
                Option<&AoBudget>,
                Option<&ScreenSpaceAmbientOcclusion>,
                Has<AoDebugView>,
                &AmbientLight,
            ), With<MainView>>()
            .single(world)
            .map(|(o, t, b, d, a)| (o.copied(), t.copied(), b.cloned(), d, a.brightness))
            .unwrap();
        let (split_ours, split_active) = world
            .query_filtered::<(Option<&AmbientOcclusion>, &Camera), With<SplitView>>()
            .single(world)
            .map(|(o, c)| (o.copied(), c.is_active))
            .unwrap();
        assert_eq!(split_ours, ours, "the split view runs the main view's AO");
        let (light, transform) = world
            .query_filtered::<(&DirectionalLight, &Transform), With<Sun>>()
            .single(world)
            .unwrap();
        let sun_colour = light.color.to_linear();
        let sun_direction = transform.forward().as_vec3();
        let sun_illuminance = light.illuminance;
        let materials = world.resource::<Assets<StandardMaterial>>();
        let (_, material) = materials.iter().next().unwrap();
        let base = material.base_color.to_linear();
        SceneSettings {
            ours,
            budget,
            bevy,
            view: match (debug, split_active) {
                (true, _) => ViewMode::AoOnly,
                (_, true) => ViewMode::Split,
                _ => ViewMode::Lit,
            },
            sun_illuminance,
            sun_colour: [sun_colour.red, sun_colour.green, sun_colour.blue],
            sun_direction,
            ambient_brightness: ambient,
            base_colour: [base.red, base.green, base.blue],
            roughness: material.perceptual_roughness,
        }
    }

    /// Sets the menu, runs `apply_menu`, and checks that the world shows exactly that menu and
    /// differs from what it showed before.
    fn apply_and_check(app: &mut App, edit: impl FnOnce(&mut MenuState), what: &str) {
        let before = observe(app);
        edit(&mut app.world_mut().resource_mut::<MenuState>());
        app.update();
        let mut seen = observe(app);
        let mut wanted = app.world().resource::<MenuState>().scene_settings();
        assert!(
            seen.sun_direction.distance(wanted.sun_direction) < 1e-4,
            "{what}: sun {} vs {}",
            seen.sun_direction,
            wanted.sun_direction
        );
        let sun_moved = seen.sun_direction.distance(before.sun_direction) > 1e-3;
        seen.sun_direction = Vec3::ZERO;
        wanted.sun_direction = Vec3::ZERO;
        assert_eq!(seen, wanted, "{what}: the world differs from the menu");
        let mut before = before;
        before.sun_direction = Vec3::ZERO;
        assert!(
            sun_moved || seen != before,
            "{what}: nothing changed in the world"
        );
    }

    /// A value inside `range` clearly away from `value` (not an end: yaw -180 and 180 are one
    /// direction).
    fn elsewhere(value: f32, range: &std::ops::RangeInclusive<f32>) -> f32 {
        let at = |t: f32| range.start() + t * (range.end() - range.start());
        if (value - at(0.3)).abs() < (value - at(0.7)).abs() {
            at(0.7)
        } else {
            at(0.3)
        }
    }

    /// Bug caught: a control that edits the menu but never reaches the cameras, the light or
    /// the materials (or reaches them only while something else changes too).
    #[test]
    fn every_control_reaches_the_world() {
        let mut app = app();
        for (label, source, algorithm) in menu::algorithm_choices() {
            if source != AoSource::Plugin {
                continue;
            }
            apply_and_check(&mut app, |m| m.choose(source, algorithm), label);
            let state = app.world().resource::<MenuState>().clone();
            apply_and_check(&mut app, |m| m.choose_blur(AoBlur::None), "no blur");
            apply_and_check(
                &mut app,
                |m| m.choose_blur(AoBlur::bilateral()),
                "bilateral",
            );
            let (blur_radius, blur_sharpness) = menu::bilateral_controls();
            let mut sliders = menu::parameter_sliders(&state);
            sliders.push(blur_sharpness);
            sliders.extend(menu::light_sliders());
            sliders.extend(menu::material_sliders());
            for control in sliders {
                apply_and_check(
                    &mut app,
                    |m| {
                        let value = (control.field)(m).unwrap();
                        *value = elsewhere(*value, &control.range);
                    },
                    &format!("{label}: {}", control.label),
                );
            }
            let mut counts = menu::parameter_counts(&state);
            counts.push(blur_radius);
            for control in counts {
                apply_and_check(
                    &mut app,
                    |m| {
                        let value = (control.field)(m).unwrap();
                        *value = if *value == *control.range.end() {
                            *control.range.start()
                        } else {
                            *control.range.end()
                        };
                    },
                    &format!("{label}: {}", control.label),
                );
            }
            for control in menu::colours() {
                apply_and_check(
                    &mut app,
                    |m| (control.field)(m)[1] = 1.0 - (control.field)(m)[1],
                    control.label,
                );
            }
        }
    }

    /// Bug caught: a choice (AO off, Bevy's SSAO and its levels, the views) that the cameras
    /// never see.
    #[test]
    fn every_choice_reaches_the_cameras() {
        let mut app = app();
        apply_and_check(&mut app, |m| m.ao_enabled = false, "AO off");
        apply_and_check(&mut app, |m| m.ao_enabled = true, "AO on");
        // The default runs at half resolution: full is the change.
        let full = |m: &mut MenuState| m.ours.resolution = bevy_ao::AoResolution::Full;
        apply_and_check(&mut app, full, "full resolution");
        let half = |m: &mut MenuState| m.ours.resolution = bevy_ao::AoResolution::Half;
        apply_and_check(&mut app, half, "half resolution");
        let pyramid = |m: &mut MenuState| m.ours.depth_pyramid = true;
        apply_and_check(&mut app, pyramid, "the depth pyramid");
        let temporal = |m: &mut MenuState| m.ours.temporal = bevy_ao::AoTemporal::accumulate();
        apply_and_check(&mut app, temporal, "the temporal history");
        let back_faces = |m: &mut MenuState| m.ours.thickness = bevy_ao::AoThickness::back_faces();
        apply_and_check(&mut app, back_faces, "back-face thickness");
        let fast = |m: &mut MenuState| m.choose_quality(bevy_ao::AoQuality::Fast);
        apply_and_check(&mut app, fast, "the fast quality");
        apply_and_check(&mut app, |m| m.budget_ms = Some(2.0), "a time budget");
        apply_and_check(&mut app, |m| m.budget_ms = Some(3.0), "another budget");
        apply_and_check(&mut app, |m| m.budget_ms = None, "no budget");
        apply_and_check(&mut app, |m| m.choose(AoSource::Bevy, None), "Bevy's SSAO");
        for level in BEVY_LEVELS {
            if level != app.world().resource::<MenuState>().bevy_quality {
                apply_and_check(&mut app, |m| m.bevy_quality = level, &format!("{level:?}"));
            }
        }
        apply_and_check(&mut app, |m| m.choose(AoSource::Off, None), "off");
        for view in [ViewMode::AoOnly, ViewMode::Split, ViewMode::Lit] {
            apply_and_check(&mut app, |m| m.view = view, &format!("{view:?}"));
        }
    }
}
