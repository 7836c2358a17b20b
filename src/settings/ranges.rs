//! The one table of valid parameter ranges: `sanitized` clamps to it and menus draw their
//! sliders from it.

use std::ops::RangeInclusive;

/// Kernel (sample) count of SSAO and SSAO+.
pub const KERNEL_SIZE: RangeInclusive<u32> = 1..=256;
/// HBAO directions per pixel.
pub const DIRECTIONS: RangeInclusive<u32> = 1..=32;
/// HBAO steps per direction.
pub const STEPS: RangeInclusive<u32> = 1..=32;
/// World-space radius of every algorithm, in metres.
pub const RADIUS: RangeInclusive<f32> = 1.0e-4..=1.0e4;
/// Intensity exponent of every algorithm (0 turns AO off).
pub const INTENSITY: RangeInclusive<f32> = 0.0..=16.0;
/// HBAO's sine bias (the sine of the smallest occluding elevation).
pub const SINE_BIAS: RangeInclusive<f32> = 0.0..=0.99;
/// HBAO's largest screen radius as a fraction of the view height.
pub const MAX_SCREEN_RADIUS: RangeInclusive<f32> = 0.001..=1.0;
/// Thickness assumed behind a visible surface, in metres (`AoThickness`).
pub const THICKNESS: RangeInclusive<f32> = 1.0e-4..=1.0e4;
/// Frames an AO history averages at most (`AoTemporal`): its texels count up to 16 frames.
pub const HISTORY_FRAMES: RangeInclusive<u32> = 1..=16;
/// Bilateral blur half-width in pixels.
pub const BLUR_RADIUS: RangeInclusive<u32> = 1..=16;
/// Bilateral blur sharpness per relative depth difference (difference / pixel depth).
pub const BLUR_SHARPNESS: RangeInclusive<f32> = 0.0..=1.0e4;

/// The range of SSAO's and SSAO+'s depth bias (metres): up to the radius, beyond which every
/// sample would be excluded.
pub fn depth_bias(radius: f32) -> RangeInclusive<f32> {
    0.0..=radius
}

/// Clamps a count into `range`, with a message when it changed.
pub(crate) fn clamp_count(
    value: u32,
    range: RangeInclusive<u32>,
    name: &str,
    messages: &mut Vec<String>,
) -> u32 {
    let (min, max) = range.into_inner();
    let clamped = value.clamp(min, max);
    if clamped != value {
        messages.push(format!(
            "{name} = {value} is outside {min}..={max}; using {clamped}"
        ));
    }
    clamped
}

/// Clamps a value into `range`, NaN becoming `default`, with a message when it changed.
pub(crate) fn clamp_value(
    value: f32,
    default: f32,
    range: RangeInclusive<f32>,
    name: &str,
    messages: &mut Vec<String>,
) -> f32 {
    let (min, max) = range.into_inner();
    if value.is_nan() {
        messages.push(format!("{name} is NaN; using the default {default}"));
        return default.clamp(min, max);
    }
    let clamped = value.clamp(min, max);
    if clamped != value {
        messages.push(format!(
            "{name} = {value} is outside {min}..={max}; using {clamped}"
        ));
    }
    clamped
}
