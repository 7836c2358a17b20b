//! The menu's state, over the crate's own types, and its controls: each a label, a range from
//! the crate's table of ranges (`bevy_ao::ranges`) and the value it edits.

use std::mem::discriminant;
use std::ops::RangeInclusive;

use bevy::pbr::{ScreenSpaceAmbientOcclusion, ScreenSpaceAmbientOcclusionQualityLevel};
use bevy::prelude::*;
use bevy_ao::{
    AmbientOcclusion, AoAlgorithm, AoBlur, AoBudget, AoQuality, AoThickness, HbaoSettings,
    NormalSource, SsaoPlusSettings, SsaoSettings, ranges,
};
use bevy_ao_lab::scenes::ALBEDO;

/// Whose AO the cameras run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AoSource {
    /// None.
    Off,
    /// This crate's [`AmbientOcclusion`], as the menu holds it.
    Plugin,
    /// Bevy's own SSAO.
    Bevy,
}

/// What the main camera shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewMode {
    Lit,
    AoOnly,
    Split,
}

/// Bevy's SSAO quality levels the menu offers.
pub const BEVY_LEVELS: [ScreenSpaceAmbientOcclusionQualityLevel; 4] = [
    ScreenSpaceAmbientOcclusionQualityLevel::Low,
    ScreenSpaceAmbientOcclusionQualityLevel::Medium,
    ScreenSpaceAmbientOcclusionQualityLevel::High,
    ScreenSpaceAmbientOcclusionQualityLevel::Ultra,
];

/// Everything the menu edits.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct MenuState {
    pub open: bool,
    pub source: AoSource,
    pub ao_enabled: bool,
    /// The plugin's component exactly as the cameras get it.
    pub ours: AmbientOcclusion,
    /// A GPU time budget in ms that picks the quality level (`None`: the settings above).
    pub budget_ms: Option<f32>,
    /// The other algorithms' last settings, restored when one is picked again.
    stashed: Vec<AoAlgorithm>,
    /// The bilateral blur's last parameters, restored when it is picked again.
    last_bilateral: AoBlur,
    pub bevy_quality: ScreenSpaceAmbientOcclusionQualityLevel,
    pub view: ViewMode,
    /// `None`: the window's size.
    pub resolution: Option<UVec2>,
    pub screenshot_name: String,
    pub sun_yaw_degrees: f32,
    pub sun_pitch_degrees: f32,
    pub sun_illuminance: f32,
    pub sun_colour: [f32; 3],
    pub ambient_brightness: f32,
    pub base_colour: [f32; 3],
    pub roughness: f32,
}

impl Default for MenuState {
    fn default() -> Self {
        Self {
            open: true,
            source: AoSource::Plugin,
            ao_enabled: true,
            // What a game gets from `AmbientOcclusion::default()` (AoQuality::Balanced).
            ours: AmbientOcclusion::default(),
            budget_ms: None,
            stashed: Vec::new(),
            last_bilateral: AoBlur::bilateral(),
            bevy_quality: ScreenSpaceAmbientOcclusionQualityLevel::High,
            view: ViewMode::Lit,
            resolution: None,
            screenshot_name: "showcase".into(),
            sun_yaw_degrees: 30.0,
            sun_pitch_degrees: -55.0,
            // A low sun and strong sky light: in the sun's shadows and in contact regions
            // ambient light dominates, which is the light AO darkens.
            sun_illuminance: 1200.0,
            sun_colour: [1.0, 0.96, 0.9],
            ambient_brightness: 4000.0,
            base_colour: [ALBEDO; 3],
            roughness: 1.0,
        }
    }
}

/// The first window's choices: a label, whose AO, and for ours the algorithm's defaults.
pub fn algorithm_choices() -> [(&'static str, AoSource, Option<AoAlgorithm>); 5] {
    [
        ("Off", AoSource::Off, None),
        (
            "SSAO",
            AoSource::Plugin,
            Some(AoAlgorithm::Ssao(SsaoSettings::default())),
        ),
        (
            "SSAO+",
            AoSource::Plugin,
            Some(AoAlgorithm::SsaoPlus(SsaoPlusSettings::default())),
        ),
        (
            "HBAO",
            AoSource::Plugin,
            Some(AoAlgorithm::Hbao(HbaoSettings::default())),
        ),
        ("Bevy SSAO", AoSource::Bevy, None),
    ]
}

/// The blur choices: a label and the blur (the bilateral one with its last parameters).
pub fn blur_choices(menu: &MenuState) -> [(&'static str, AoBlur); 3] {
    [
        ("none", AoBlur::None),
        ("4x4 box", AoBlur::Box4x4),
        ("bilateral", menu.last_bilateral),
    ]
}

/// What the cameras, the light and the materials get from a menu state.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSettings {
    pub ours: Option<AmbientOcclusion>,
    /// With ours only: the budget then sets the cameras' `AmbientOcclusion`.
    pub budget: Option<AoBudget>,
    pub bevy: Option<ScreenSpaceAmbientOcclusion>,
    pub view: ViewMode,
    pub sun_illuminance: f32,
    pub sun_colour: [f32; 3],
    pub sun_direction: Vec3,
    pub ambient_brightness: f32,
    pub base_colour: [f32; 3],
    pub roughness: f32,
}

impl MenuState {
    /// Whether a choice of [`algorithm_choices`] is the current one.
    pub fn is_chosen(&self, source: AoSource, algorithm: Option<&AoAlgorithm>) -> bool {
        self.source == source
            && algorithm.is_none_or(|a| discriminant(a) == discriminant(&self.ours.algorithm))
    }

    /// Picks a choice of [`algorithm_choices`]; an algorithm edited before comes back as it was
    /// left.
    pub fn choose(&mut self, source: AoSource, algorithm: Option<AoAlgorithm>) {
        self.source = source;
        let Some(algorithm) = algorithm else {
            return;
        };
        if discriminant(&algorithm) == discriminant(&self.ours.algorithm) {
            return;
        }
        self.stashed.push(self.ours.algorithm);
        let restored = self
            .stashed
            .iter()
            .position(|a| discriminant(a) == discriminant(&algorithm))
            .map(|i| self.stashed.swap_remove(i));
        self.stashed
            .retain(|a| discriminant(a) != discriminant(&algorithm));
        self.ours.algorithm = restored.unwrap_or(algorithm);
    }

    /// Picks a blur of [`blur_choices`], keeping the bilateral one's parameters for later.
    /// Puts a quality level's settings in place of ours, the algorithm's and blur's included.
    pub fn choose_quality(&mut self, quality: AoQuality) {
        let settings = quality.settings();
        self.source = AoSource::Plugin;
        self.choose_blur(settings.blur);
        self.ours = settings;
    }

    /// The quality level ours are exactly, if any.
    pub fn quality(&self) -> Option<AoQuality> {
        AoQuality::ALL
            .into_iter()
            .find(|q| q.settings() == self.ours)
    }

    pub fn choose_blur(&mut self, blur: AoBlur) {
        if let AoBlur::Bilateral { .. } = self.ours.blur {
            self.last_bilateral = self.ours.blur;
        }
        self.ours.blur = blur;
    }

    pub fn sun_direction(&self) -> Vec3 {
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

    pub fn scene_settings(&self) -> SceneSettings {
        let on = |source| self.ao_enabled && self.source == source;
        SceneSettings {
            ours: on(AoSource::Plugin).then_some(self.camera_settings()),
            budget: self
                .budget_ms
                .filter(|_| on(AoSource::Plugin))
                .map(AoBudget::ms),
            bevy: on(AoSource::Bevy).then(|| ScreenSpaceAmbientOcclusion {
                quality_level: self.bevy_quality,
                ..default()
            }),
            view: self.view,
            sun_illuminance: self.sun_illuminance,
            sun_colour: self.sun_colour,
            sun_direction: self.sun_direction(),
            ambient_brightness: self.ambient_brightness,
            base_colour: self.base_colour,
            roughness: self.roughness,
        }
    }

    /// The plugin's settings as the cameras get them: the thickness choice is kept while
    /// another algorithm is shown, but only the cosine estimator is given it (any other would
    /// warn that it ignores it).
    pub fn camera_settings(&self) -> AmbientOcclusion {
        match self.ours.reads_thickness() {
            true => self.ours,
            false => self.ours.with_thickness(AoThickness::Infinite),
        }
    }

    /// Puts the current algorithm's parameters and the bilateral blur's back to their defaults.
    pub fn reset_parameters(&mut self) {
        let defaults = MenuState::default();
        match self.source {
            AoSource::Plugin => {
                let blur = discriminant(&self.ours.blur);
                self.ours.algorithm = match self.ours.algorithm {
                    AoAlgorithm::Ssao(_) => AoAlgorithm::Ssao(default()),
                    AoAlgorithm::SsaoPlus(_) => AoAlgorithm::SsaoPlus(default()),
                    AoAlgorithm::Hbao(_) => AoAlgorithm::Hbao(default()),
                };
                if blur == discriminant(&AoBlur::bilateral()) {
                    self.ours.blur = AoBlur::bilateral();
                }
            }
            AoSource::Bevy => self.bevy_quality = defaults.bevy_quality,
            AoSource::Off => {}
        }
        self.last_bilateral = AoBlur::bilateral();
    }
}

/// A slider over an `f32` of the menu state; `field` is `None` where it does not apply.
pub struct Slider {
    pub label: &'static str,
    pub range: RangeInclusive<f32>,
    pub logarithmic: bool,
    pub field: fn(&mut MenuState) -> Option<&mut f32>,
}

/// A slider over a `u32`.
pub struct Count {
    pub label: &'static str,
    pub range: RangeInclusive<u32>,
    pub field: fn(&mut MenuState) -> Option<&mut u32>,
}

/// An RGB colour picker.
pub struct Colour {
    pub label: &'static str,
    pub field: fn(&mut MenuState) -> &mut [f32; 3],
}

fn slider(
    label: &'static str,
    range: RangeInclusive<f32>,
    logarithmic: bool,
    field: fn(&mut MenuState) -> Option<&mut f32>,
) -> Slider {
    Slider {
        label,
        range,
        logarithmic,
        field,
    }
}

fn radius(menu: &mut MenuState) -> &mut f32 {
    match &mut menu.ours.algorithm {
        AoAlgorithm::Ssao(s) => &mut s.radius,
        AoAlgorithm::SsaoPlus(s) => &mut s.radius,
        AoAlgorithm::Hbao(s) => &mut s.radius,
    }
}

fn intensity(menu: &mut MenuState) -> &mut f32 {
    match &mut menu.ours.algorithm {
        AoAlgorithm::Ssao(s) => &mut s.intensity,
        AoAlgorithm::SsaoPlus(s) => &mut s.intensity,
        AoAlgorithm::Hbao(s) => &mut s.intensity,
    }
}

/// The current algorithm's parameter sliders, over the ranges `sanitized` accepts.
pub fn parameter_sliders(menu: &MenuState) -> Vec<Slider> {
    if menu.source != AoSource::Plugin {
        return Vec::new();
    }
    let mut sliders = vec![slider("radius (m)", ranges::RADIUS, true, |m| {
        Some(radius(m))
    })];
    match menu.ours.algorithm {
        AoAlgorithm::Ssao(SsaoSettings { radius, .. })
        | AoAlgorithm::SsaoPlus(SsaoPlusSettings { radius, .. }) => {
            sliders.push(slider(
                "bias (m)",
                ranges::depth_bias(radius),
                false,
                |m| match &mut m.ours.algorithm {
                    AoAlgorithm::Ssao(s) => Some(&mut s.depth_bias),
                    AoAlgorithm::SsaoPlus(s) => Some(&mut s.depth_bias),
                    AoAlgorithm::Hbao(_) => None,
                },
            ));
        }
        AoAlgorithm::Hbao(_) => {
            sliders.push(slider("sine bias", ranges::SINE_BIAS, false, |m| {
                hbao(m).map(|s| &mut s.sine_bias)
            }));
            sliders.push(slider(
                "max screen radius",
                ranges::MAX_SCREEN_RADIUS,
                true,
                |m| hbao(m).map(|s| &mut s.max_screen_radius),
            ));
        }
    }
    sliders.push(slider("intensity", ranges::INTENSITY, false, |m| {
        Some(intensity(m))
    }));
    sliders
}

fn hbao(menu: &mut MenuState) -> Option<&mut HbaoSettings> {
    match &mut menu.ours.algorithm {
        AoAlgorithm::Hbao(s) => Some(s),
        _ => None,
    }
}

/// The current algorithm's sample counts.
pub fn parameter_counts(menu: &MenuState) -> Vec<Count> {
    if menu.source != AoSource::Plugin {
        return Vec::new();
    }
    match menu.ours.algorithm {
        AoAlgorithm::Ssao(_) | AoAlgorithm::SsaoPlus(_) => vec![Count {
            label: "kernel size",
            range: ranges::KERNEL_SIZE,
            field: |m| match &mut m.ours.algorithm {
                AoAlgorithm::Ssao(s) => Some(&mut s.kernel_size),
                AoAlgorithm::SsaoPlus(s) => Some(&mut s.kernel_size),
                AoAlgorithm::Hbao(_) => None,
            },
        }],
        AoAlgorithm::Hbao(_) => vec![
            Count {
                label: "directions",
                range: ranges::DIRECTIONS,
                field: |m| hbao(m).map(|s| &mut s.directions),
            },
            Count {
                label: "steps",
                range: ranges::STEPS,
                field: |m| hbao(m).map(|s| &mut s.steps),
            },
        ],
    }
}

/// The normal source of the current algorithm, if it has one.
pub fn normal_source(menu: &mut MenuState) -> Option<&mut NormalSource> {
    match &mut menu.ours.algorithm {
        AoAlgorithm::SsaoPlus(s) => Some(&mut s.normals),
        AoAlgorithm::Hbao(s) => Some(&mut s.normals),
        AoAlgorithm::Ssao(_) => None,
    }
}

/// The bilateral blur's controls (they apply while it is selected).
pub fn bilateral_controls() -> (Count, Slider) {
    (
        Count {
            label: "blur radius (px)",
            range: ranges::BLUR_RADIUS,
            field: |m| match &mut m.ours.blur {
                AoBlur::Bilateral { radius, .. } => Some(radius),
                _ => None,
            },
        },
        slider(
            "blur sharpness",
            ranges::BLUR_SHARPNESS,
            true,
            |m| match &mut m.ours.blur {
                AoBlur::Bilateral { sharpness, .. } => Some(sharpness),
                _ => None,
            },
        ),
    )
}

pub fn light_sliders() -> Vec<Slider> {
    vec![
        slider("sun yaw (deg)", -180.0..=180.0, false, |m| {
            Some(&mut m.sun_yaw_degrees)
        }),
        slider("sun pitch (deg)", -89.0..=-5.0, false, |m| {
            Some(&mut m.sun_pitch_degrees)
        }),
        slider("sun illuminance (lux)", 0.0..=20000.0, false, |m| {
            Some(&mut m.sun_illuminance)
        }),
        slider("ambient brightness", 0.0..=5000.0, false, |m| {
            Some(&mut m.ambient_brightness)
        }),
    ]
}

pub fn material_sliders() -> Vec<Slider> {
    // Bevy clamps perceptual roughness below 0.089.
    vec![slider("roughness", 0.089..=1.0, false, |m| {
        Some(&mut m.roughness)
    })]
}

pub fn colours() -> Vec<Colour> {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn choose(menu: &mut MenuState, label: &str) {
        let (_, source, algorithm) = algorithm_choices()
            .into_iter()
            .find(|(l, _, _)| *l == label)
            .unwrap();
        menu.choose(source, algorithm);
        assert!(menu.is_chosen(source, algorithm.as_ref()), "{label}");
    }

    /// Bug caught: switching algorithm throws away what the user set for the one left.
    #[test]
    fn switching_algorithm_keeps_each_ones_parameters() {
        let mut menu = MenuState::default();
        choose(&mut menu, "SSAO+");
        choose(&mut menu, "HBAO");
        *radius(&mut menu) = 2.5;
        choose(&mut menu, "SSAO");
        assert_eq!(
            menu.ours.algorithm,
            AoAlgorithm::Ssao(SsaoSettings::default())
        );
        choose(&mut menu, "Bevy SSAO");
        choose(&mut menu, "HBAO");
        assert!(matches!(menu.ours.algorithm, AoAlgorithm::Hbao(h) if h.radius == 2.5));
        assert_eq!(menu.stashed.len(), 2, "{:?}", menu.stashed);
    }

    /// Bug caught: picking the box blur and back loses the bilateral blur's radius.
    #[test]
    fn the_bilateral_blur_comes_back_as_it_was_left() {
        let mut menu = MenuState::default();
        menu.choose_blur(AoBlur::bilateral());
        let (radius, _) = bilateral_controls();
        *(radius.field)(&mut menu).unwrap() = 9;
        menu.choose_blur(AoBlur::Box4x4);
        let bilateral = blur_choices(&menu)[2].1;
        assert_eq!(
            bilateral,
            AoBlur::Bilateral {
                radius: 9,
                sharpness: 40.0
            }
        );
    }

    /// Bug caught: the menu stopping short of what the settings accept (it stopped the kernel at
    /// 128 and directions at 16 where the plugin takes 256 and 32).
    #[test]
    fn controls_span_the_crates_ranges() {
        let mut menu = MenuState::default();
        for label in ["SSAO", "SSAO+", "HBAO"] {
            choose(&mut menu, label);
            for count in parameter_counts(&menu) {
                let expected = match count.label {
                    "kernel size" => ranges::KERNEL_SIZE,
                    "directions" => ranges::DIRECTIONS,
                    _ => ranges::STEPS,
                };
                assert_eq!(count.range, expected, "{label}: {}", count.label);
            }
            let sliders = parameter_sliders(&menu);
            assert_eq!(sliders[0].range, ranges::RADIUS);
            assert_eq!(sliders.last().unwrap().range, ranges::INTENSITY);
        }
        assert_eq!(*ranges::KERNEL_SIZE.end(), 256);
        assert_eq!(*ranges::DIRECTIONS.end(), 32);
    }

    /// Bug caught: a control whose field edits another algorithm's settings (or nothing).
    #[test]
    fn every_parameter_control_edits_the_current_algorithm() {
        let mut menu = MenuState::default();
        menu.choose_blur(AoBlur::bilateral());
        for label in ["SSAO", "SSAO+", "HBAO"] {
            choose(&mut menu, label);
            let (blur_radius, blur_sharpness) = bilateral_controls();
            let mut sliders = parameter_sliders(&menu);
            sliders.push(blur_sharpness);
            for control in sliders {
                let mut edited = menu.clone();
                let value = (control.field)(&mut edited).expect(control.label);
                *value = *control.range.end();
                assert_ne!(edited.ours, menu.ours, "{label}: {}", control.label);
            }
            let mut counts = parameter_counts(&menu);
            counts.push(blur_radius);
            for control in counts {
                let mut edited = menu.clone();
                *(control.field)(&mut edited).expect(control.label) = *control.range.end();
                assert_ne!(edited.ours, menu.ours, "{label}: {}", control.label);
            }
        }
    }

    /// The menu starts from the crate's default, and each quality button puts exactly its
    /// level's settings on the camera, whatever was chosen before.
    #[test]
    fn quality_levels_apply_their_settings() {
        let mut menu = MenuState::default();
        assert_eq!(menu.quality(), Some(AoQuality::Balanced));
        choose(&mut menu, "SSAO");
        assert_eq!(menu.quality(), None);
        for quality in AoQuality::ALL {
            menu.choose_quality(quality);
            assert_eq!(menu.scene_settings().ours, Some(quality.settings()));
            assert_eq!(menu.quality(), Some(quality));
        }
    }

    /// Bug caught: reset restoring another algorithm, or leaving a parameter edited.
    #[test]
    fn reset_restores_the_current_algorithm() {
        let mut menu = MenuState::default();
        choose(&mut menu, "HBAO");
        *radius(&mut menu) = 3.0;
        menu.reset_parameters();
        assert_eq!(
            menu.ours.algorithm,
            AoAlgorithm::Hbao(HbaoSettings::default())
        );
    }

    #[test]
    fn the_sun_points_down() {
        let direction = MenuState::default().sun_direction();
        assert!(direction.y < -0.5 && (direction.length() - 1.0).abs() < 1e-5);
    }
}
