// The seed thesis's two other HBAO estimators, kept for its comparison (the report's
// `hbao-gl_ssao` and `hbao-horizon` rows); the product's estimator is the cosine one, which
// hbao.wgsl reads alone:
// - ESTIMATOR_GL_SSAO: the seed's listing 4 (NVIDIA gl_ssao's hbao.frag), the mean of each
//   sample's sine of elevation above the tangent plane less the bias, with falloff, as 1 - 2 AO;
// - ESTIMATOR_HORIZON: the seed's horizon integral (Bavoil & Sainz 2008), per direction the
//   falloff-weighted rises of the running maximum elevation above the tangent, marched by
//   hbao.wgsl's slices.
#define_import_path bevy_ao::hbao_thesis

#import bevy_ao::pass_bindings::{load_depth_tap, load_pyramid_tap, PYRAMID_DISTANCE}
#import bevy_ao::common::{ScreenRect, in_rect, first_direction, rotated, step_pixel}

// gl_ssao's share of `HbaoConstants` (constants.rs).
struct GlSsaoParameters {
    // The radius squared.
    radius_squared: f32,
    // The sine of the smallest elevation above the tangent plane that occludes (N·V bias).
    sine_bias: f32,
    // The normalisation of the biased sines, 1 / (1 - sine_bias).
    scale: f32,
}

// Occlusion of tap `tap` (as `load_depth_tap` returns it) for surface point `p` with normal `n`
// (gl_ssao's ComputeAO): the sine of the sample's elevation above the tangent plane less the
// bias, fading out quadratically to zero at the radius; none from sky, which is truly open.
fn gl_ssao_occlusion(
    p: vec3<f32>,
    n: vec3<f32>,
    tap: vec4<f32>,
    parameters: GlSsaoParameters,
) -> f32 {
    if tap.w == 0.0 {
        return 0.0;
    }
    let v = tap.xyz - p;
    let v_dot_v = dot(v, v);
    if v_dot_v <= 0.0 {
        return 0.0;
    }
    let n_dot_v = dot(n, v) * inverseSqrt(v_dot_v);
    let falloff = 1.0 - v_dot_v / parameters.radius_squared;
    return clamp(n_dot_v - parameters.sine_bias, 0.0, 1.0) * clamp(falloff, 0.0, 1.0);
}

// gl_ssao's estimator: directions over the full circle, NUM_STEPS evenly spaced samples each.
fn gl_ssao_visibility(
    p: vec3<f32>,
    n: vec3<f32>,
    rect: ScreenRect,
    local: vec2<i32>,
    radius_pixels: f32,
    rotation: f32,
    offset: f32,
    parameters: GlSsaoParameters,
) -> f32 {
    let step_pixels = radius_pixels / f32(#{NUM_STEPS} + 1u);
#ifdef DEPTH_PYRAMID
    // Steps nearer than PYRAMID_DISTANCE read the depth buffer, the rest the depth pyramid.
    let first_far = ceil((PYRAMID_DISTANCE - 1.0) / step_pixels - offset);
    let near = u32(clamp(first_far, 0.0, f32(#{NUM_STEPS})));
#else
    let near = u32(#{NUM_STEPS});
#endif
    var ao = 0.0;
    var on_screen = 0.0;
    let start = first_direction(rotation, #{NUM_DIRECTIONS}, true);
    var direction = start[0];
    for (var d = 0u; d < #{NUM_DIRECTIONS}; d++) {
        if d > 0u {
            direction = rotated(direction, start[1]);
        }
        // A per-pixel start offset so the steps of neighbouring pixels interleave.
        var s = 0u;
        for (; s < near; s++) {
            let sample_local = step_pixel(local, direction, (offset + f32(s)) * step_pixels + 1.0);
            // Samples outside the view carry no information: left out of the mean.
            if !in_rect(rect, sample_local) {
                break;
            }
            on_screen += 1.0;
            let tap = load_depth_tap(rect, sample_local);
            ao += gl_ssao_occlusion(p, n, tap, parameters);
        }
#ifdef DEPTH_PYRAMID
        // A sample that left the view ends the direction: the far loop starts past its end.
        s = select(#{NUM_STEPS}, s, s == near);
        for (; s < #{NUM_STEPS}; s++) {
            let distance = (offset + f32(s)) * step_pixels + 1.0;
            let sample_local = step_pixel(local, direction, distance);
            if !in_rect(rect, sample_local) {
                break;
            }
            on_screen += 1.0;
            let tap = load_pyramid_tap(rect, sample_local, distance);
            ao += gl_ssao_occlusion(p, n, tap, parameters);
        }
#endif
    }
    // gl_ssao: the mean over samples (here over those on screen), normalised by the bias-free
    // range, then "1 - 2 AO".
    ao *= parameters.scale / max(on_screen, 1.0);
    return clamp(1.0 - ao * 2.0, 0.0, 1.0);
}

// The horizon estimator's share of a sample that raised a side's horizon from cosine
// `old_cos` to `new_cos` at squared distance `w_squared`: the rise, with the seed's falloff.
fn horizon_rise(w_squared: f32, radius_squared: f32, new_cos: f32, old_cos: f32) -> f32 {
    return (1.0 - w_squared / radius_squared) * (new_cos - old_cos);
}

// The horizon estimator's slice: its two sides' rises, over the sides that had a sample on
// screen (occluded, unoccluded).
fn horizon_slice(forward: vec2<f32>, backward: vec2<f32>) -> vec2<f32> {
    let sides = select(0.0, 1.0, forward.y > 0.0) + select(0.0, 1.0, backward.y > 0.0);
    return vec2(forward.x + backward.x, sides);
}
