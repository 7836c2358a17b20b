// One direction (BLUR_HORIZONTAL or vertical) of gl_ssao's separable cross-bilateral blur:
// Gaussian weights in screen space times a falloff in the relative view-depth difference, so AO
// does not bleed across depth discontinuities at any distance. Sky texels stay 1 and never
// contribute. Works on the AO's grid (full or half resolution). After the history
// (AFTER_HISTORY) it narrows with each texel's frames: see `narrowed`.
#import bevy_ao::pass_bindings::{
    ao_output, view, PassPixel, surface_pixel, load_input, load_grid_depth, in_grid, grid_texel,
    grid_local,
}
#import bevy_ao::common::{is_sky_depth, linear_depth_from_buffer}
#ifdef AFTER_HISTORY
#import bevy_ao::history::unpack_history
#endif

// `BilateralConstants` in constants.rs.
struct BilateralConstants {
    // Half-width in texels.
    radius: i32,
    // gl_ssao's Gaussian: weight exp2(-r^2 falloff), sigma (radius + 1) / 2.
    falloff: f32,
    // Weight exp2(-(sharpness * depth difference / centre depth)^2).
    sharpness: f32,
    // After the history: the largest falloff a long history narrows the Gaussian to.
    max_falloff: f32,
}

// This pass's constants (binding 4 of the shared pass layout).
@group(0) @binding(4) var<uniform> constants: BilateralConstants;

#ifdef AFTER_HISTORY
// This frame's history (written by the temporal pass just before), for its frame counts.
@group(0) @binding(11) var history_frames: texture_2d<u32>;

// The blur at a texel whose history averages `frames` frames: the Gaussian's variance over
// `frames`. A mean of n frames has 1/n of a frame's noise variance, and a 2D Gaussian of 1/n
// the variance keeps n times as much of it, so every texel is left the noise the whole blur
// leaves one frame, with less of its blur: a texel just started over gets the whole blur, a
// converged one a light one. Up to a falloff of `max_falloff`, and only the taps weighing above
// 2^-6 (radius up to the constants'; lighter ones move a texel by under 2 %): x the radius,
// y the falloff.
fn narrowed(frames: u32) -> vec2<f32> {
    let falloff = min(constants.falloff * f32(max(frames, 1u)), constants.max_falloff);
    let reach = min(f32(constants.radius), floor(sqrt(6.0 / falloff)));
    return vec2(reach, falloff);
}
#endif

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var here: PassPixel;
    if !surface_pixel(id, &here) {
        return;
    }
    let rect = here.rect;
    let center_depth = linear_depth_from_buffer(view.clip_from_view, here.depth);
    // Relative, not per metre: a slanted floor far away differs by more metres per texel than
    // one nearby, and an absolute scale would switch the blur off there.
    let sharpness = constants.sharpness / center_depth;
#ifdef BLUR_HORIZONTAL
    let axis = vec2(1, 0);
#else
    let axis = vec2(0, 1);
#endif
#ifdef AFTER_HISTORY
    let blur = narrowed(unpack_history(textureLoad(history_frames, here.texel, 0).r).frames);
    let radius = i32(blur.x);
    let falloff = blur.y;
#else
    let radius = constants.radius;
    let falloff = constants.falloff;
#endif
    var sum = 0.0;
    var weight_sum = 0.0;
    for (var r = -radius; r <= radius; r++) {
        let g = here.grid + axis * r;
        if !in_grid(rect, g) {
            continue;
        }
        let sample_depth_value = load_grid_depth(rect, g);
        if is_sky_depth(sample_depth_value) {
            continue;
        }
        let sample_depth = linear_depth_from_buffer(view.clip_from_view, sample_depth_value);
        let depth_difference = (sample_depth - center_depth) * sharpness;
        let fr = f32(r);
        let weight = exp2(-fr * fr * falloff - depth_difference * depth_difference);
        sum += load_input(grid_texel(rect, g)).r * weight;
        weight_sum += weight;
    }
    textureStore(ao_output, here.texel, vec4(sum / max(weight_sum, 1.0e-6)));
}
