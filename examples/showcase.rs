//! The showcase: fly through a scene and compare SSAO, SSAO+, HBAO and Bevy's own SSAO live.
//!
//! ```text
//! cargo run --release --example showcase --features tools -- [--gltf FILE] [--smoke-test DIR]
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

#[path = "support/gltf.rs"]
mod gltf;

use std::ops::RangeInclusive;
use std::path::PathBuf;
use std::process::ExitCode;
use std::thread::JoinHandle;
use std::time::Duration;

use bevy::camera::{RenderTarget, Viewport};
use bevy::input::mouse::AccumulatedMouseMotion;
use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy::window::{CursorGrabMode, CursorOptions, PrimaryWindow, WindowResolution};
use bevy_ao::diagnostics::AoPass;
use bevy_ao::ground_truth::ReferenceScene;
use bevy_ao::report::{
    DeviceInfo, EvaluateOptions, SEED_RESOLUTIONS, Sweep, SweepPlan, SweepPlugin, evaluate,
    target_image, write_report,
};
use bevy_ao::scenes::{ALBEDO, BenchScene};
use bevy_ao::{
    AmbientOcclusion, AmbientOcclusionPlugin, AoBlur, AoDebugView, AoTimings, HbaoEstimator,
    HbaoSettings, NormalSource, SsaoPlusSettings, SsaoSettings,
};
use bevy_egui::egui::{self, Color32, Pos2, Rect};
use bevy_egui::{
    EguiContexts, EguiGlobalSettings, EguiPlugin, EguiPrimaryContextPass, EguiTextureHandle,
    PrimaryEguiContext,
};

// ---------------------------------------------------------------------------------------------
// The menu's state and what it maps to (pure data, unit-tested below).

/// The algorithm choice of the first window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Algorithm {
    Off,
    Ssao,
    SsaoPlus,
    Hbao,
    BevySsao,
}

impl Algorithm {
    const ALL: [Algorithm; 5] = [
        Algorithm::Off,
        Algorithm::Ssao,
        Algorithm::SsaoPlus,
        Algorithm::Hbao,
        Algorithm::BevySsao,
    ];

    fn label(self) -> &'static str {
        match self {
            Algorithm::Off => "Off",
            Algorithm::Ssao => "SSAO",
            Algorithm::SsaoPlus => "SSAO+",
            Algorithm::Hbao => "HBAO",
            Algorithm::BevySsao => "Bevy SSAO",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum BlurChoice {
    None,
    Box4x4,
    Bilateral,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ViewMode {
    Lit,
    AoOnly,
    Split,
}

const BEVY_LEVELS: [ScreenSpaceAmbientOcclusionQualityLevel; 4] = [
    ScreenSpaceAmbientOcclusionQualityLevel::Low,
    ScreenSpaceAmbientOcclusionQualityLevel::Medium,
    ScreenSpaceAmbientOcclusionQualityLevel::High,
    ScreenSpaceAmbientOcclusionQualityLevel::Ultra,
];

/// Everything the menu edits.
#[derive(Resource, Clone, Debug, PartialEq)]
struct MenuState {
    open: bool,
    algorithm: Algorithm,
    ao_enabled: bool,
    ssao: SsaoSettings,
    ssao_plus: SsaoPlusSettings,
    hbao: HbaoSettings,
    blur: BlurChoice,
    bilateral_radius: u32,
    bilateral_sharpness: f32,
    bevy_level: usize,
    view: ViewMode,
    /// `None`: the window's size.
    resolution: Option<UVec2>,
    screenshot_name: String,
    sun_yaw_degrees: f32,
    sun_pitch_degrees: f32,
    sun_illuminance: f32,
    sun_colour: [f32; 3],
    ambient_brightness: f32,
    base_colour: [f32; 3],
    roughness: f32,
}

impl Default for MenuState {
    fn default() -> Self {
        let (radius, sharpness) = match AoBlur::bilateral() {
            AoBlur::Bilateral { radius, sharpness } => (radius, sharpness),
            _ => (4, 40.0),
        };
        Self {
            open: true,
            algorithm: Algorithm::SsaoPlus,
            ao_enabled: true,
            ssao: default(),
            ssao_plus: default(),
            hbao: HbaoSettings::default(),
            blur: BlurChoice::Box4x4,
            bilateral_radius: radius,
            bilateral_sharpness: sharpness,
            bevy_level: 2,
            view: ViewMode::Lit,
            resolution: None,
            screenshot_name: "showcase".into(),
            sun_yaw_degrees: 30.0,
            sun_pitch_degrees: -55.0,
            sun_illuminance: 2000.0,
            sun_colour: [1.0, 0.96, 0.9],
            ambient_brightness: 1500.0,
            base_colour: [ALBEDO; 3],
            roughness: 1.0,
        }
    }
}

/// What the scene looks like for a menu state: compared with the last applied value, so only
/// what changed is touched.
#[derive(Clone, Debug, PartialEq)]
struct SceneSettings {
    ours: Option<AmbientOcclusion>,
    bevy: Option<ScreenSpaceAmbientOcclusion>,
    view: ViewMode,
    resolution: Option<UVec2>,
    sun_illuminance: f32,
    sun_colour: [f32; 3],
    sun_direction: Vec3,
    ambient_brightness: f32,
    base_colour: [f32; 3],
    roughness: f32,
}

impl MenuState {
    fn blur(&self) -> AoBlur {
        match self.blur {
            BlurChoice::None => AoBlur::None,
            BlurChoice::Box4x4 => AoBlur::Box4x4,
            BlurChoice::Bilateral => AoBlur::Bilateral {
                radius: self.bilateral_radius,
                sharpness: self.bilateral_sharpness,
            },
        }
    }

    fn sun_direction(&self) -> Vec3 {
        let (yaw, pitch) = (
            self.sun_yaw_degrees.to_radians(),
            self.sun_pitch_degrees.to_radians(),
        );
        Vec3::new(
            yaw.sin() * pitch.cos(),
            pitch.sin(),
            -yaw.cos() * pitch.cos(),
        )
    }

    fn scene_settings(&self) -> SceneSettings {
        let ours = match (self.ao_enabled, self.algorithm) {
            (true, Algorithm::Ssao) => Some(AmbientOcclusion::ssao(self.ssao)),
            (true, Algorithm::SsaoPlus) => Some(AmbientOcclusion::ssao_plus(self.ssao_plus)),
            (true, Algorithm::Hbao) => Some(AmbientOcclusion::hbao(self.hbao)),
            _ => None,
        }
        .map(|settings| settings.with_blur(self.blur()));
        let bevy = (self.ao_enabled && self.algorithm == Algorithm::BevySsao).then(|| {
            ScreenSpaceAmbientOcclusion {
                quality_level: BEVY_LEVELS[self.bevy_level.min(BEVY_LEVELS.len() - 1)],
                ..default()
            }
        });
        SceneSettings {
            ours,
            bevy,
            view: self.view,
            resolution: self.resolution,
            sun_illuminance: self.sun_illuminance,
            sun_colour: self.sun_colour,
            sun_direction: self.sun_direction(),
            ambient_brightness: self.ambient_brightness,
            base_colour: self.base_colour,
            roughness: self.roughness,
        }
    }

    /// Puts the selected algorithm's parameters back to their defaults.
    fn reset_parameters(&mut self) {
        let defaults = MenuState::default();
        match self.algorithm {
            Algorithm::Ssao => self.ssao = defaults.ssao,
            Algorithm::SsaoPlus => self.ssao_plus = defaults.ssao_plus,
            Algorithm::Hbao => self.hbao = defaults.hbao,
            Algorithm::BevySsao => self.bevy_level = defaults.bevy_level,
            Algorithm::Off => {}
        }
        self.bilateral_radius = defaults.bilateral_radius;
        self.bilateral_sharpness = defaults.bilateral_sharpness;
    }
}

/// A slider over an `f32` field of the menu state.
struct Slider {
    label: &'static str,
    range: RangeInclusive<f32>,
    logarithmic: bool,
    field: fn(&mut MenuState) -> &mut f32,
}

/// A slider over a `u32` field.
struct Count {
    label: &'static str,
    range: RangeInclusive<u32>,
    field: fn(&mut MenuState) -> &mut u32,
}

/// An RGB colour picker.
struct Colour {
    label: &'static str,
    field: fn(&mut MenuState) -> &mut [f32; 3],
}

fn slider(
    label: &'static str,
    range: RangeInclusive<f32>,
    logarithmic: bool,
    field: fn(&mut MenuState) -> &mut f32,
) -> Slider {
    Slider {
        label,
        range,
        logarithmic,
        field,
    }
}

/// The parameter sliders of an algorithm (ranges inside the plugin's valid ranges).
fn parameter_sliders(algorithm: Algorithm) -> Vec<Slider> {
    match algorithm {
        Algorithm::Ssao => vec![
            slider("radius (m)", 0.05..=4.0, true, |m| &mut m.ssao.radius),
            slider("bias (m)", 0.0..=0.05, false, |m| &mut m.ssao.bias),
            slider("intensity", 0.0..=4.0, false, |m| &mut m.ssao.intensity),
        ],
        Algorithm::SsaoPlus => vec![
            slider("radius (m)", 0.05..=4.0, true, |m| &mut m.ssao_plus.radius),
            slider("bias (m)", 0.0..=0.05, false, |m| &mut m.ssao_plus.bias),
            slider("intensity", 0.0..=4.0, false, |m| {
                &mut m.ssao_plus.intensity
            }),
        ],
        Algorithm::Hbao => vec![
            slider("radius (m)", 0.05..=4.0, true, |m| &mut m.hbao.radius),
            slider("angle bias", 0.0..=0.5, false, |m| &mut m.hbao.bias),
            slider("intensity", 0.0..=4.0, false, |m| &mut m.hbao.intensity),
            slider("max screen radius", 0.02..=1.0, false, |m| {
                &mut m.hbao.max_screen_radius
            }),
        ],
        Algorithm::Off | Algorithm::BevySsao => Vec::new(),
    }
}

/// The sample-count sliders of an algorithm.
fn parameter_counts(algorithm: Algorithm) -> Vec<Count> {
    match algorithm {
        Algorithm::Ssao => vec![Count {
            label: "kernel size",
            range: 1..=128,
            field: |m| &mut m.ssao.kernel_size,
        }],
        Algorithm::SsaoPlus => vec![Count {
            label: "kernel size",
            range: 1..=128,
            field: |m| &mut m.ssao_plus.kernel_size,
        }],
        Algorithm::Hbao => vec![
            Count {
                label: "directions",
                range: 1..=16,
                field: |m| &mut m.hbao.directions,
            },
            Count {
                label: "steps",
                range: 1..=16,
                field: |m| &mut m.hbao.steps,
            },
        ],
        Algorithm::Off | Algorithm::BevySsao => Vec::new(),
    }
}

/// The normal source of an algorithm that has one.
fn normal_source(menu: &mut MenuState) -> Option<&mut NormalSource> {
    match menu.algorithm {
        Algorithm::SsaoPlus => Some(&mut menu.ssao_plus.normals),
        Algorithm::Hbao => Some(&mut menu.hbao.normals),
        _ => None,
    }
}

/// The bilateral blur's sliders (shown while it is selected).
fn bilateral_controls() -> (Count, Slider) {
    (
        Count {
            label: "blur radius (px)",
            range: 1..=16,
            field: |m| &mut m.bilateral_radius,
        },
        slider("blur sharpness", 0.0..=100.0, false, |m| {
            &mut m.bilateral_sharpness
        }),
    )
}

fn light_sliders() -> Vec<Slider> {
    vec![
        slider("sun yaw (deg)", -180.0..=180.0, false, |m| {
            &mut m.sun_yaw_degrees
        }),
        slider("sun pitch (deg)", -89.0..=-5.0, false, |m| {
            &mut m.sun_pitch_degrees
        }),
        slider("sun illuminance (lux)", 0.0..=20000.0, false, |m| {
            &mut m.sun_illuminance
        }),
        slider("ambient brightness", 0.0..=5000.0, false, |m| {
            &mut m.ambient_brightness
        }),
    ]
}

fn material_sliders() -> Vec<Slider> {
    vec![slider("roughness", 0.089..=1.0, false, |m| {
        &mut m.roughness
    })]
}

fn colours() -> Vec<Colour> {
    vec![
        Colour {
            label: "sun colour",
            field: |m| &mut m.sun_colour,
        },
        Colour {
            label: "base colour",
            field: |m| &mut m.base_colour,
        },
    ]
}

// ---------------------------------------------------------------------------------------------
// The app.

struct Args {
    gltf: Option<PathBuf>,
    smoke_test: Option<PathBuf>,
    run_sweep: bool,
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
    .insert_resource(SceneSource(args.gltf))
    .add_systems(Startup, setup)
    .add_systems(
        Update,
        (
            toggle_menu,
            fly_camera,
            apply_menu,
            fit_view_image,
            take_screenshots,
            finish_sweep,
        )
            .chain(),
    )
    .add_systems(EguiPrimaryContextPass, (draw_view, draw_menu).chain());
    app.world_mut()
        .resource_mut::<EguiGlobalSettings>()
        .auto_create_primary_context = false;
    if args.run_sweep {
        app.add_systems(Update, press_sweep_button_and_exit.after(finish_sweep));
    }
    if let Some(dir) = args.smoke_test {
        app.insert_resource(SmokeTest { dir, frame: 0 })
            .add_systems(Update, run_smoke_test.after(take_screenshots));
    }
    app
}

/// The glTF file to show instead of the showcase scene.
#[derive(Resource)]
struct SceneSource(Option<PathBuf>);

/// The glTF scene being shown, while it may still be loading.
#[derive(Resource)]
struct GltfScene(Handle<WorldAsset>);

/// The camera the menu drives (lit, or the left half in split view).
#[derive(Component)]
struct MainView;

/// The right half of the split view (AO only); inactive otherwise.
#[derive(Component)]
struct SplitView;

#[derive(Component)]
struct Sun;

/// Yaw and pitch of the fly camera, in radians.
#[derive(Component, Default)]
struct FlyCamera {
    yaw: f32,
    pitch: f32,
}

/// The image the 3D cameras render into, shown behind the menu.
#[derive(Resource)]
struct ViewImage {
    handle: Handle<Image>,
    size: UVec2,
    texture: egui::TextureId,
}

/// The menu's first window on screen (egui points), for the smoke test.
#[derive(Resource, Default)]
struct MenuRect(Option<Rect>);

fn setup(world: &mut World) {
    let pose = match world.resource::<SceneSource>().0.clone() {
        Some(path) => {
            match gltf::spawn(world, &path) {
                Ok(handle) => {
                    world.insert_resource(GltfScene(handle));
                    bevy_ao::scenes::spawn_sun(world, 2000.0, Vec3::new(0.4, -1.0, -0.5));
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
            BenchScene::Showcase.camera_pose()
        }
    };
    // The scene's own sun becomes the menu's light.
    let suns: Vec<Entity> = world
        .query_filtered::<Entity, With<DirectionalLight>>()
        .iter(world)
        .collect();
    for sun in suns {
        world.entity_mut(sun).insert(Sun);
    }
    let (yaw, pitch, _) = pose.rotation.to_euler(EulerRot::YXZ);
    let target = new_target(world, UVec2::new(16, 16));
    let ambient = AmbientLight {
        brightness: MenuState::default().ambient_brightness,
        ..default()
    };
    world.spawn((
        Camera3d::default(),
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

fn new_target(world: &mut World, size: UVec2) -> Handle<Image> {
    world
        .resource_mut::<Assets<Image>>()
        .add(target_image(size))
}

/// A one-key shortcut, unless the key is typed into a menu field (the screenshot name).
fn shortcut_pressed(
    keys: &ButtonInput<KeyCode>,
    contexts: &mut EguiContexts,
    key: KeyCode,
) -> bool {
    keys.just_pressed(key)
        && !contexts
            .ctx_mut()
            .is_ok_and(|ctx| ctx.egui_wants_keyboard_input())
}

fn toggle_menu(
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

fn fly_camera(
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
fn apply_menu(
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
    let previous = applied.clone();
    let changed = |f: &dyn Fn(&SceneSettings) -> bool| previous.as_ref().is_none_or(f);
    if changed(&|p| p.ours != wanted.ours || p.bevy != wanted.bevy) {
        for camera in &cameras {
            let mut camera = commands.entity(camera);
            match wanted.ours {
                Some(settings) => camera.insert(settings),
                None => camera.remove::<AmbientOcclusion>(),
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
fn fit_view_image(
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

/// Draws the view image behind everything, scaled to fit the window.
fn draw_view(mut contexts: EguiContexts, view: Res<ViewImage>) -> Result {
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

fn draw_menu(
    world_scene: Option<Res<GltfScene>>,
    assets: Res<AssetServer>,
    mut contexts: EguiContexts,
    mut menu: ResMut<MenuState>,
    mut menu_rect: ResMut<MenuRect>,
    mut sweep: ResMut<Sweep>,
    mut job: ResMut<SweepJob>,
    timings: Res<AoTimings>,
    main: Query<(Entity, &Transform), With<MainView>>,
    view: Res<ViewImage>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    if !menu.open {
        egui::Area::new("hint".into())
            .anchor(egui::Align2::LEFT_TOP, egui::vec2(8.0, 8.0))
            .show(ctx, |ui| ui.label("M: menu   P: screenshot"));
        return Ok(());
    }
    let Ok((camera, transform)) = main.single() else {
        return Ok(());
    };
    let mut state = menu.clone();
    let first = egui::Window::new("Algorithm")
        .default_pos(Pos2::new(10.0, 10.0))
        .resizable(false)
        .show(ctx, |ui| {
            for algorithm in Algorithm::ALL {
                ui.radio_value(&mut state.algorithm, algorithm, algorithm.label());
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
            ui.label(format!("{} parameters", state.algorithm.label()));
            parameter_ui(ui, &mut state);
            ui.separator();
            ui.label("light");
            for control in light_sliders() {
                slider_ui(ui, &mut state, &control);
            }
            ui.label("material");
            for control in material_sliders() {
                slider_ui(ui, &mut state, &control);
            }
            for control in colours() {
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

fn slider_ui(ui: &mut egui::Ui, state: &mut MenuState, control: &Slider) {
    ui.add(
        egui::Slider::new((control.field)(state), control.range.clone())
            .logarithmic(control.logarithmic)
            .text(control.label),
    );
}

fn count_ui(ui: &mut egui::Ui, state: &mut MenuState, control: &Count) {
    ui.add(egui::Slider::new((control.field)(state), control.range.clone()).text(control.label));
}

fn parameter_ui(ui: &mut egui::Ui, state: &mut MenuState) {
    if state.algorithm == Algorithm::BevySsao {
        egui::ComboBox::from_label("quality")
            .selected_text(format!("{:?}", BEVY_LEVELS[state.bevy_level]))
            .show_ui(ui, |ui| {
                for (i, level) in BEVY_LEVELS.iter().enumerate() {
                    ui.selectable_value(&mut state.bevy_level, i, format!("{level:?}"));
                }
            });
    }
    for control in parameter_counts(state.algorithm) {
        count_ui(ui, state, &control);
    }
    for control in parameter_sliders(state.algorithm) {
        slider_ui(ui, state, &control);
    }
    if state.algorithm == Algorithm::Hbao {
        ui.horizontal(|ui| {
            ui.label("estimator");
            for estimator in HbaoEstimator::ALL {
                ui.selectable_value(&mut state.hbao.estimator, estimator, estimator.name());
            }
        });
    }
    if let Some(normals) = normal_source(state) {
        ui.horizontal(|ui| {
            ui.label("normals");
            ui.selectable_value(normals, NormalSource::FromDepth, "from depth");
            ui.selectable_value(normals, NormalSource::Prepass, "prepass");
        });
    }
    if !matches!(state.algorithm, Algorithm::Off | Algorithm::BevySsao) {
        ui.horizontal(|ui| {
            ui.label("blur");
            ui.selectable_value(&mut state.blur, BlurChoice::None, "none");
            ui.selectable_value(&mut state.blur, BlurChoice::Box4x4, "4x4 box");
            ui.selectable_value(&mut state.blur, BlurChoice::Bilateral, "bilateral");
        });
        if state.blur == BlurChoice::Bilateral {
            let (radius, sharpness) = bilateral_controls();
            count_ui(ui, state, &radius);
            slider_ui(ui, state, &sharpness);
        }
    }
    if ui.button("reset to defaults").clicked() {
        state.reset_parameters();
    }
}

/// Per-pass GPU times of the main camera: median over the last second and the last 5 s drawn.
fn timings_ui(ui: &mut egui::Ui, timings: &AoTimings, camera: Entity) {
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

// ---------------------------------------------------------------------------------------------
// The sweep from the menu.

/// The menu's sweep: running, then the report written on a worker thread.
#[derive(Resource, Default)]
struct SweepJob {
    writing: Option<JoinHandle<Result<PathBuf, String>>>,
    status: String,
}

fn sweep_controls(ui: &mut egui::Ui, sweep: &mut Sweep, job: &mut SweepJob, pose: &Transform) {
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
fn finish_sweep(world: &mut World) {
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
fn press_sweep_button_and_exit(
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

// ---------------------------------------------------------------------------------------------
// Screenshots.

/// P's screenshot sequence: lit image, then AO only, both of the view image.
#[derive(Resource, Default)]
struct ScreenshotJob {
    name: Option<String>,
    frame: u32,
}

impl ScreenshotJob {
    /// The view the sequence needs on screen right now.
    fn view_override(&self) -> Option<ViewMode> {
        self.name.as_ref()?;
        Some(if self.frame < 4 {
            ViewMode::Lit
        } else {
            ViewMode::AoOnly
        })
    }
}

fn take_screenshots(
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
        8 => {
            info!("showcase: saved {name}_lit.png and {name}_ao.png");
            job.name = None;
            return;
        }
        _ => {}
    }
    job.frame += 1;
}

// ---------------------------------------------------------------------------------------------
// The smoke test CI runs under Xvfb.

#[derive(Resource)]
struct SmokeTest {
    dir: PathBuf,
    frame: u32,
}

/// Frames before the first capture: pipelines compile in the background on lavapipe.
const SMOKE_WARMUP_FRAMES: u32 = 60;

fn run_smoke_test(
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
fn check_smoke_screenshots(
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
    let (camera, transform) = camera.ok_or("no camera")?;
    let mean_around = |world: Vec3| -> Result<f32, String> {
        let p = camera
            .world_to_viewport(transform, world)
            .map_err(|e| format!("{world} is off screen: {e:?}"))?;
        let mut sum = 0.0;
        for dy in -2..=2 {
            for dx in -2..=2 {
                let x = (p.x * scale) as i32 + dx;
                let y = (p.y * scale) as i32 + dy;
                sum += ao.get_pixel(
                    x.clamp(0, ao.width() as i32 - 1) as u32,
                    y.clamp(0, ao.height() as i32 - 1) as u32,
                )[0];
            }
        }
        Ok(sum / 25.0)
    };
    // Floor right against the wall, between the sphere and the columns; open floor near the
    // camera, more than a radius from everything.
    let crease = mean_around(Vec3::new(1.1, 0.0, -1.97))?;
    let open_floor = mean_around(Vec3::new(0.2, 0.0, 1.8))?;
    // SSAO+ (the default) gives 0.81 on floor within 15 cm of a wall and 1.0 on open floor in
    // the render tests' crease scene; the 5x5 probe also catches some wall.
    if !(crease < open_floor - 0.1 && open_floor > 0.8) {
        return Err(format!(
            "AO view: crease {crease:.3}, open floor {open_floor:.3}"
        ));
    }
    Ok(format!(
        "menu differs from the scene by {menu_difference:.3}; AO crease {crease:.3}, open floor {open_floor:.3}"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Moves a control to another value in its range.
    fn other_end(value: f32, range: &RangeInclusive<f32>) -> f32 {
        if value == *range.end() {
            *range.start()
        } else {
            *range.end()
        }
    }

    /// Every slider, count and colour of every algorithm's menu changes what the scene gets.
    #[test]
    fn every_control_changes_the_scene() {
        for algorithm in Algorithm::ALL {
            let base = MenuState {
                algorithm,
                blur: BlurChoice::Bilateral,
                ..default()
            };
            let before = base.scene_settings();
            let mut sliders = parameter_sliders(algorithm);
            sliders.extend(light_sliders());
            sliders.extend(material_sliders());
            let (blur_radius, blur_sharpness) = bilateral_controls();
            if algorithm != Algorithm::Off && algorithm != Algorithm::BevySsao {
                sliders.push(blur_sharpness);
            }
            for control in &sliders {
                let mut state = base.clone();
                let value = (control.field)(&mut state);
                *value = other_end(*value, &control.range);
                assert_ne!(
                    state.scene_settings(),
                    before,
                    "{algorithm:?}: {}",
                    control.label
                );
            }
            let mut counts = parameter_counts(algorithm);
            if algorithm != Algorithm::Off && algorithm != Algorithm::BevySsao {
                counts.push(blur_radius);
            }
            for control in &counts {
                let mut state = base.clone();
                let value = (control.field)(&mut state);
                *value = if *value == *control.range.end() {
                    *control.range.start()
                } else {
                    *control.range.end()
                };
                assert_ne!(
                    state.scene_settings(),
                    before,
                    "{algorithm:?}: {}",
                    control.label
                );
            }
            for control in colours() {
                let mut state = base.clone();
                (control.field)(&mut state)[1] = 0.0;
                assert_ne!(
                    state.scene_settings(),
                    before,
                    "{algorithm:?}: {}",
                    control.label
                );
            }
            let mut state = base.clone();
            if let Some(normals) = normal_source(&mut state) {
                *normals = match *normals {
                    NormalSource::Prepass => NormalSource::FromDepth,
                    NormalSource::FromDepth => NormalSource::Prepass,
                };
                assert_ne!(state.scene_settings(), before, "{algorithm:?}: normals");
            }
            if algorithm == Algorithm::Hbao {
                for estimator in HbaoEstimator::ALL {
                    let mut state = base.clone();
                    state.hbao.estimator = estimator;
                    assert_eq!(
                        state.scene_settings() == before,
                        estimator == base.hbao.estimator,
                        "estimator {estimator:?}"
                    );
                }
            }
        }
    }

    /// The choices: algorithm, AO on/off, blur, Bevy's quality, view and resolution.
    #[test]
    fn every_choice_changes_the_scene() {
        let settings: Vec<SceneSettings> = Algorithm::ALL
            .iter()
            .map(|&algorithm| {
                MenuState {
                    algorithm,
                    ..default()
                }
                .scene_settings()
            })
            .collect();
        for (i, a) in settings.iter().enumerate() {
            for b in &settings[i + 1..] {
                assert_ne!(a, b);
            }
        }
        let on = MenuState::default();
        let off = MenuState {
            ao_enabled: false,
            ..default()
        };
        assert!(on.scene_settings().ours.is_some() && off.scene_settings().ours.is_none());
        let blurs: Vec<_> = [BlurChoice::None, BlurChoice::Box4x4, BlurChoice::Bilateral]
            .map(|blur| {
                MenuState { blur, ..default() }
                    .scene_settings()
                    .ours
                    .unwrap()
                    .blur
            })
            .to_vec();
        assert_eq!(blurs, [AoBlur::None, AoBlur::Box4x4, AoBlur::bilateral()]);
        let levels: Vec<_> = (0..BEVY_LEVELS.len())
            .map(|bevy_level| {
                MenuState {
                    algorithm: Algorithm::BevySsao,
                    bevy_level,
                    ..default()
                }
                .scene_settings()
                .bevy
                .unwrap()
                .quality_level
            })
            .collect();
        assert_eq!(levels, BEVY_LEVELS);
        for view in [ViewMode::AoOnly, ViewMode::Split] {
            assert_ne!(
                MenuState { view, ..default() }.scene_settings(),
                on.scene_settings()
            );
        }
        let fixed = MenuState {
            resolution: Some(SEED_RESOLUTIONS[0]),
            ..default()
        };
        assert_eq!(
            fixed.scene_settings().resolution,
            Some(UVec2::new(360, 800))
        );
    }

    /// Reset puts the selected algorithm's parameters back, and only those.
    #[test]
    fn reset_restores_the_selected_algorithm() {
        let mut state = MenuState {
            algorithm: Algorithm::Hbao,
            ..default()
        };
        state.hbao.radius = 3.0;
        state.ssao.radius = 3.0;
        state.reset_parameters();
        assert_eq!(state.hbao, MenuState::default().hbao);
        assert_eq!(state.ssao.radius, 3.0);
    }

    #[test]
    fn the_sun_points_down() {
        let direction = MenuState::default().sun_direction();
        assert!(direction.y < -0.5 && (direction.length() - 1.0).abs() < 1e-5);
    }
}
