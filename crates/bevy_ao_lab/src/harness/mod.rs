//! A headless Bevy app that renders a procedural scene into an image on whatever Vulkan adapter
//! exists (lavapipe in CI) and reads back the lit image and the AO texture,
//! with the scenes of known geometry the tests, the examples and the report share.

pub mod fixtures;
/// A texel of a camera's AO history as [`Harness::history`] reads it back.
pub use bevy_ao::inspect::HistoryTexel;
pub mod gltf;
pub mod still_taa;
pub mod temporal;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use crate::report::{decode_ao_readback, unpadded_rows};
use bevy::app::PluginsState;
use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::diagnostic::DiagnosticsStore;
use bevy::log::{Level, LogPlugin};
use bevy::prelude::*;
use bevy::render::diagnostic::RenderDiagnosticsPlugin;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::pipelined_rendering::PipelinedRenderingPlugin;
use bevy::render::render_resource::{TextureFormat, TextureUsages};
use bevy::render::settings::{
    Backends, RenderCreation, WgpuFeatures, WgpuLimits, WgpuSettings, WgpuSettingsPriority,
};
use bevy::render::{RenderApp, RenderPlugin};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_ao::inspect::AoOutputImage;
use bevy_ao::{AmbientOcclusionPlugin, AoDiagnosticsPlugin};

/// Renders run one at a time: each app drives the whole (CPU) GPU, and parallel apps would
/// only contend for the same two cores.
static GPU: Mutex<()> = Mutex::new(());
/// Whether an earlier app in this process installed the global logger.
static LOGGER_INSTALLED: AtomicBool = AtomicBool::new(false);

fn gpu_lock() -> MutexGuard<'static, ()> {
    GPU.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// What the last completed readbacks held.
#[derive(Default)]
struct Captured {
    lit: Option<Vec<u8>>,
    ao: Option<Vec<u8>>,
}

/// One rendered frame: the lit image (linear RGB) and the AO texture, row-major, top row first.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear-light RGB of the camera's image.
    pub lit: Vec<[f32; 3]>,
    /// AO visibility per pixel (1 = unoccluded), as PBR reads it.
    pub ao: Vec<f32>,
    /// View depth per pixel from the depth prepass (0 on sky).
    pub depth: Vec<f32>,
}

impl Frame {
    /// Mean of `values` over the pixels of `region`.
    pub fn mean(values: &[f32], width: u32, region: Region) -> f32 {
        let pixels = region.pixels();
        let sum: f64 = pixels
            .iter()
            .map(|&(x, y)| values[(y * width + x) as usize] as f64)
            .sum();
        (sum / pixels.len() as f64) as f32
    }

    /// Mean AO over a region.
    pub fn ao_mean(&self, region: Region) -> f32 {
        Self::mean(&self.ao, self.width, region)
    }

    /// Mean linear luminance of the lit image over a region.
    pub fn lit_mean(&self, region: Region) -> f32 {
        let luminance: Vec<f32> = self.lit.iter().map(|c| luminance(*c)).collect();
        Self::mean(&luminance, self.width, region)
    }

    /// AO of one pixel.
    pub fn ao_at(&self, x: u32, y: u32) -> f32 {
        self.ao[(y * self.width + x) as usize]
    }

    /// The largest difference of any colour channel between this lit image and `other`'s.
    pub fn max_lit_difference(&self, other: &Frame) -> f32 {
        self.lit
            .iter()
            .zip(&other.lit)
            .flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]).abs()))
            .fold(0.0, f32::max)
    }

    /// The region covering the whole frame.
    pub fn full(&self) -> Region {
        Region::new(0, 0, self.width, self.height)
    }
}

/// The largest |a - b| over paired values (0 for empty slices).
pub fn max_abs_difference(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

/// Rec. 709 luminance of linear RGB.
pub fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// A rectangle of pixels, `[x0, x1) x [y0, y1)`.
#[derive(Clone, Copy, Debug)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// `[x0, x1) x [y0, y1)`; panics when empty (a test's mistake).
    pub fn new(x0: u32, y0: u32, x1: u32, y1: u32) -> Self {
        assert!(x0 < x1 && y0 < y1, "empty region");
        Self { x0, y0, x1, y1 }
    }

    /// Every pixel, row by row.
    pub fn pixels(&self) -> Vec<(u32, u32)> {
        (self.y0..self.y1)
            .flat_map(|y| (self.x0..self.x1).map(move |x| (x, y)))
            .collect()
    }
}

/// How the harness's app compiles render pipelines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PipelineCompilation {
    /// Before the frame that needs them: every frame is complete (the tests' default).
    Synchronous,
    /// In the background, as Bevy does by default: early frames lack what is still compiling.
    Asynchronous,
}

/// The features and limits the harness's device is created with, on whatever adapter exists:
/// the devices a Bevy game meets beyond a native desktop GPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DeviceProfile {
    /// Everything the adapter offers (Bevy's default on native backends).
    #[default]
    Native,
    /// WebGPU's default limits and no optional feature beyond Bevy's default request, as
    /// `WGPU_SETTINGS_PRIO=webgpu` gives: 4 storage textures per shader stage.
    WebGpuDefaults,
    /// WebGL2's limits, as `WGPU_SETTINGS_PRIO=webgl2` gives: no compute work, no storage
    /// textures.
    WebGl2,
    /// A browser's WebGPU on a desktop GPU: WebGPU's default limits but 8 storage textures per
    /// stage, and of the optional features only `TIMESTAMP_QUERY` (timestamps on pass
    /// boundaries, none inside encoders or passes) beside Bevy's default request for the
    /// adapter's own format table (a browser's adapter reports WebGPU's; without it here,
    /// Bevy 0.19.1's SSAO picks R16Float storage from lavapipe's table and fails validation).
    Browser,
}

impl DeviceProfile {
    /// Bevy's device settings for this profile, on the Vulkan backend (probing the GL backend
    /// through EGL only prints noise on headless hosts).
    pub fn wgpu_settings(self) -> WgpuSettings {
        let backends = Some(Backends::VULKAN);
        match self {
            DeviceProfile::Native => WgpuSettings {
                backends,
                priority: WgpuSettingsPriority::Functionality,
                ..default()
            },
            DeviceProfile::WebGpuDefaults => WgpuSettings {
                backends,
                priority: WgpuSettingsPriority::WebGPU,
                limits: WgpuLimits::default(),
                ..default()
            },
            DeviceProfile::WebGl2 => WgpuSettings {
                backends,
                priority: WgpuSettingsPriority::WebGL2,
                limits: WgpuLimits::downlevel_webgl2_defaults(),
                ..default()
            },
            DeviceProfile::Browser => WgpuSettings {
                backends,
                priority: WgpuSettingsPriority::WebGPU,
                features: WgpuFeatures::TIMESTAMP_QUERY
                    | WgpuFeatures::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES,
                limits: WgpuLimits {
                    max_storage_textures_per_shader_stage: 8,
                    ..WgpuLimits::default()
                },
                ..default()
            },
        }
    }
}

/// How a harness's app is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HarnessOptions {
    /// When pipelines compile.
    pub pipelines: PipelineCompilation,
    /// The device's features and limits.
    pub device: DeviceProfile,
    /// The AO shaders' debug checks. The default flags NaN and infinite AO (tests), which keeps
    /// the AO textures in a float format; [`HarnessOptions::as_shipped`] has none, like a game.
    pub checks: bevy_ao::inspect::AoShaderChecks,
}

impl Default for HarnessOptions {
    fn default() -> Self {
        Self {
            pipelines: PipelineCompilation::Synchronous,
            device: DeviceProfile::Native,
            // NaN or infinite AO shows as NON_FINITE_SENTINEL in readbacks, not a clamped 0.
            checks: bevy_ao::inspect::AoShaderChecks {
                flag_non_finite: true,
            },
        }
    }
}

impl HarnessOptions {
    /// What a game runs: no shader checks, so AO textures take the device's narrowest format
    /// (the report measures this).
    pub fn as_shipped() -> Self {
        Self {
            checks: bevy_ao::inspect::AoShaderChecks::default(),
            ..default()
        }
    }
}

/// A headless app with one camera that renders into an image.
pub struct Harness {
    /// The app; `update` through [`Harness::update`] to catch render errors.
    pub app: App,
    /// The camera (rendering into an image, with an [`AoOutputImage`]).
    pub camera: Entity,
    width: u32,
    height: u32,
    captured: Arc<Mutex<Captured>>,
    /// The readbacks of the lit image and of the AO image, in that order.
    readbacks: [Entity; 2],
    _gpu: MutexGuard<'static, ()>,
}

/// A lit target and an AO output image of one size.
fn camera_images(world: &mut World, width: u32, height: u32) -> (Handle<Image>, Handle<Image>) {
    let mut image = Image::new_target_texture(width, height, TextureFormat::Rgba8UnormSrgb, None);
    image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    let mut images = world.resource_mut::<Assets<Image>>();
    (
        images.add(image),
        images.add(AoOutputImage::new_image(width, height)),
    )
}

impl Harness {
    /// An app rendering `width` x `height` pixels; `scene` spawns meshes and lights, and gets the
    /// camera entity to add components to (its transform is up to the scene).
    pub fn new(width: u32, height: u32, scene: impl FnOnce(&mut World, Entity)) -> Self {
        Self::with_options(width, height, HarnessOptions::default(), scene)
    }

    /// Like [`Harness::new`], built as `options` say.
    pub fn with_options(
        width: u32,
        height: u32,
        options: HarnessOptions,
        scene: impl FnOnce(&mut World, Entity),
    ) -> Self {
        let compilation = options.pipelines;
        let gpu = gpu_lock();
        let mut app = App::new();
        let plugins = DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                close_when_requested: false,
                ..default()
            })
            .set(RenderPlugin {
                render_creation: RenderCreation::Automatic(Box::new(
                    options.device.wgpu_settings(),
                )),
                synchronous_pipeline_compilation: compilation == PipelineCompilation::Synchronous,
                ..default()
            })
            // The user's glTF files live anywhere (examples/support/gltf.rs loads them).
            .set(AssetPlugin {
                unapproved_path_mode: bevy::asset::UnapprovedPathMode::Deny,
                ..default()
            })
            .disable::<WinitPlugin>()
            // Render in step with `update` so the render world can be inspected.
            .disable::<PipelinedRenderingPlugin>();
        // Warnings and errors only (wgpu validation errors among them); the logger is global,
        // so only the first app in the process installs it.
        let plugins = if LOGGER_INSTALLED.swap(true, Ordering::SeqCst) {
            plugins.disable::<LogPlugin>()
        } else {
            plugins.set(LogPlugin {
                level: Level::WARN,
                // Dropped apps' readbacks and the software-adapter notice are expected here.
                filter: "wgpu=error,bevy_render::gpu_readback=error,bevy_render::renderer=error"
                    .into(),
                ..default()
            })
        };
        app.insert_resource(options.checks);
        app.add_plugins((
            plugins,
            RenderDiagnosticsPlugin,
            AmbientOcclusionPlugin,
            AoDiagnosticsPlugin,
            // Idle unless a report or a test starts a sweep.
            crate::report::SweepPlugin,
        ));
        // Plugins may finish building asynchronously (the render device is created on a task).
        while app.plugins_state() == PluginsState::Adding {
            bevy::tasks::tick_global_task_pools_on_main_thread();
        }
        app.finish();
        app.cleanup();

        let captured = Arc::new(Mutex::new(Captured::default()));
        let world = app.world_mut();
        let (target, ao_image) = camera_images(world, width, height);
        let camera = world
            .spawn((
                Camera3d::default(),
                Camera {
                    clear_color: ClearColorConfig::Custom(Color::BLACK),
                    ..default()
                },
                RenderTarget::Image(target.clone().into()),
                Msaa::Off,
                Tonemapping::None,
                AoOutputImage(ao_image.clone()),
            ))
            .id();
        let readbacks = [(target, false), (ao_image, true)].map(|(handle, is_ao)| {
            let sink = captured.clone();
            world
                .spawn(Readback::texture(handle))
                .observe(move |event: On<ReadbackComplete>| {
                    let mut captured = sink.lock().unwrap();
                    let slot = if is_ao {
                        &mut captured.ao
                    } else {
                        &mut captured.lit
                    };
                    *slot = Some(event.data.clone());
                })
                .id()
        });
        scene(world, camera);
        Self {
            app,
            camera,
            width,
            height,
            captured,
            readbacks,
            _gpu: gpu,
        }
    }

    /// Renders `width` x `height` pixels from the next frame on: the camera gets new images of
    /// that size, and the readbacks follow them.
    pub fn resize(&mut self, width: u32, height: u32) {
        let world = self.app.world_mut();
        let (target, ao_image) = camera_images(world, width, height);
        world.entity_mut(self.camera).insert((
            RenderTarget::Image(target.clone().into()),
            AoOutputImage(ao_image.clone()),
        ));
        for (readback, handle) in self.readbacks.into_iter().zip([target, ao_image]) {
            world.entity_mut(readback).insert(Readback::texture(handle));
        }
        (self.width, self.height) = (width, height);
        *self.captured.lock().unwrap() = Captured::default();
    }

    /// Like [`Harness::new`], but a machine without a usable GPU adapter (Bevy panics while
    /// building its render plugin) gives an error that says what to install.
    pub fn try_new(
        width: u32,
        height: u32,
        scene: impl FnOnce(&mut World, Entity),
    ) -> Result<Self, String> {
        Self::try_with_options(width, height, HarnessOptions::default(), scene)
    }

    /// Like [`Harness::try_new`], built as `options` say.
    pub fn try_with_options(
        width: u32,
        height: u32,
        options: HarnessOptions,
        scene: impl FnOnce(&mut World, Entity),
    ) -> Result<Self, String> {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            Self::with_options(width, height, options, scene)
        }))
        .map_err(|_| {
            "no usable GPU adapter: install a Vulkan driver (without a GPU, Debian's \
             `mesa-vulkan-drivers` provides lavapipe, the CPU driver)"
                .to_string()
        })
    }

    /// Mutable access to the camera entity, to change its components between renders.
    pub fn camera_mut(&mut self) -> EntityWorldMut<'_> {
        self.app.world_mut().entity_mut(self.camera)
    }

    /// One frame; a render error (e.g. wgpu validation) makes Bevy request an exit, which
    /// fails the test here instead of leaving stale images behind.
    pub fn update(&mut self) {
        self.app.update();
        if let Some(exit) = self.app.should_exit() {
            panic!("the app asked to exit ({exit:?}): a render error, see the log above");
        }
    }

    /// The first frame that is certain to show a change just made: two frames render with it
    /// (readbacks lag at most that much), then the next readback is taken.
    pub fn render_after_change(&mut self) -> Frame {
        self.update();
        self.update();
        *self.captured.lock().unwrap() = Captured::default();
        self.render(0)
    }

    /// One update, and the frame whose readbacks arrived during it, if both did.
    pub fn next_readback(&mut self) -> Option<Frame> {
        *self.captured.lock().unwrap() = Captured::default();
        self.update();
        self.captured_frame()
    }

    /// The frame the last completed readbacks hold, once both the lit image and the AO arrived.
    fn captured_frame(&self) -> Option<Frame> {
        let captured = self.captured.lock().unwrap();
        let (ao, depth) = decode_ao_readback(captured.ao.as_ref()?, self.width, self.height);
        Some(Frame {
            width: self.width,
            height: self.height,
            lit: decode_srgba8(captured.lit.as_ref()?, self.width, self.height),
            ao,
            depth,
        })
    }

    /// Runs `frames` updates and returns the last frame read back. Readbacks lag a frame or two
    /// behind, so callers that just changed something should pass at least 4.
    pub fn render(&mut self, frames: u32) -> Frame {
        for _ in 0..frames {
            self.update();
        }
        // Make sure readbacks from the last submitted frame have landed.
        let mut extra = 0;
        loop {
            let captured = self.captured.lock().unwrap();
            if captured.lit.is_some() && captured.ao.is_some() {
                break;
            }
            drop(captured);
            extra += 1;
            assert!(
                extra < 20,
                "no readback arrived after {} frames",
                frames + extra
            );
            self.app.update();
        }
        self.captured_frame()
            .expect("the loop above waited for both readbacks")
    }

    /// What the plugin prepared in the render world in the last frame.
    pub fn render_stats(&self) -> bevy_ao::inspect::AoRenderStats {
        *self
            .app
            .sub_app(RenderApp)
            .world()
            .resource::<bevy_ao::inspect::AoRenderStats>()
    }

    /// Every level of the camera's depth pyramid after the last frame (width, height, linear
    /// view depth per texel, 0 where no surface), or `None` when its plan has none.
    pub fn depth_pyramid(&mut self) -> Option<Vec<bevy_ao::inspect::DepthPyramidLevel>> {
        let camera = self.camera;
        bevy_ao::inspect::read_depth_pyramid(self.render_world_mut(), camera)
    }

    /// The camera's back-face layers after the last frame, or `None` when its plan renders none.
    pub fn back_face_layers(&mut self) -> Option<bevy_ao::inspect::BackFaceLayers> {
        let camera = self.camera;
        bevy_ao::inspect::read_back_face_layers(self.render_world_mut(), camera)
    }

    /// The camera's newest AO history after the last frame (width, height, texels row-major on
    /// the AO's grid), or `None` when its settings keep none.
    pub fn history(&mut self) -> Option<(u32, u32, Vec<bevy_ao::inspect::HistoryTexel>)> {
        self.history_of(self.camera)
    }

    /// [`Harness::history`] of any camera.
    pub fn history_of(
        &mut self,
        camera: Entity,
    ) -> Option<(u32, u32, Vec<bevy_ao::inspect::HistoryTexel>)> {
        bevy_ao::inspect::read_history(self.render_world_mut(), camera)
    }

    /// The final AO and view depth (0 on sky) that camera `camera` (any camera with an
    /// [`AoOutputImage`]) copied out in the last frame, exactly that frame's, row-major.
    pub fn output_now(&mut self, camera: Entity) -> Option<(Vec<f32>, Vec<f32>)> {
        bevy_ao::inspect::read_output_image(self.render_world_mut(), camera)
    }

    /// What the camera's AO pass itself wrote in the last frame, before any blur or history
    /// (width, height, texels row-major on the AO's grid).
    pub fn ao_pass_output(&mut self) -> Option<(u32, u32, Vec<f32>)> {
        let camera = self.camera;
        bevy_ao::inspect::read_ao_pass_output(self.render_world_mut(), camera)
    }

    /// The render world, to inspect what the render app holds.
    pub fn render_world_mut(&mut self) -> &mut World {
        self.app.sub_app_mut(RenderApp).world_mut()
    }

    /// The latest GPU time in ms of one of the camera's passes, if it was recorded.
    pub fn gpu_time(&self, pass: bevy_ao::AoPass) -> Option<f64> {
        let store = self.app.world().resource::<DiagnosticsStore>();
        store
            .get(&bevy_ao::diagnostics::gpu_time_path(pass, self.camera))
            .and_then(|d| d.measurement())
            .map(|m| m.value)
    }
}

fn decode_srgba8(data: &[u8], width: u32, height: u32) -> Vec<[f32; 3]> {
    let linear = |c: u8| Srgba::gamma_function(f32::from(c) / 255.0);
    unpadded_rows(data, width, height, 4)
        .flat_map(|row| {
            row.chunks_exact(4)
                .map(move |p| [linear(p[0]), linear(p[1]), linear(p[2])])
        })
        .collect()
}
