// One direction (BLUR_HORIZONTAL or vertical) of gl_ssao's separable cross-bilateral blur:
// Gaussian weights in screen space times a falloff in linear view depth, so AO does not bleed
// across depth discontinuities. Sky pixels stay 1 and never contribute.
#import bevy_render::view::View
#import bevy_ao::common::{AoParams, is_sky_depth, linear_depth}

// Depth prepass of the view (reversed Z).
@group(0) @binding(0) var depth_texture: texture_depth_2d;
// AO before this direction's blur.
@group(0) @binding(1) var ao_input: texture_2d<f32>;
// AO after it.
#ifdef AO_TEXTURE_R16FLOAT
@group(0) @binding(2) var ao_output: texture_storage_2d<r16float, write>;
#else
@group(0) @binding(2) var ao_output: texture_storage_2d<r32float, write>;
#endif
// The view's matrices, to linearise depth.
@group(0) @binding(3) var<uniform> view: View;
// Blur radius and sharpness.
@group(0) @binding(4) var<uniform> params: AoParams;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = vec2<i32>(textureDimensions(ao_output));
    let pixel = vec2<i32>(id.xy);
    if any(pixel >= size) {
        return;
    }
    let screen_size = vec2<f32>(size);
    let depth = textureLoad(depth_texture, pixel, 0);
    if is_sky_depth(depth) {
        textureStore(ao_output, pixel, vec4(1.0));
        return;
    }
    let uv = (vec2<f32>(pixel) + 0.5) / screen_size;
    let center_depth = linear_depth(view.view_from_clip, uv, depth);
#ifdef BLUR_HORIZONTAL
    let axis = vec2(1, 0);
#else
    let axis = vec2(0, 1);
#endif
    // gl_ssao: sigma = (radius + 1) / 2, weights exp2(-r^2 falloff - (sharpness ddepth)^2).
    let radius = i32(params.blur_radius);
    let sigma = f32(radius + 1) * 0.5;
    let falloff = 1.0 / (2.0 * sigma * sigma);
    var sum = 0.0;
    var weight_sum = 0.0;
    for (var r = -radius; r <= radius; r++) {
        let p = pixel + axis * r;
        if any(p < vec2(0)) || any(p >= size) {
            continue;
        }
        let sample_depth_value = textureLoad(depth_texture, p, 0);
        if is_sky_depth(sample_depth_value) {
            continue;
        }
        let sample_uv = (vec2<f32>(p) + 0.5) / screen_size;
        let depth_difference =
            (linear_depth(view.view_from_clip, sample_uv, sample_depth_value) - center_depth)
            * params.blur_sharpness;
        let fr = f32(r);
        let weight = exp2(-fr * fr * falloff - depth_difference * depth_difference);
        sum += textureLoad(ao_input, p, 0).r * weight;
        weight_sum += weight;
    }
    textureStore(ao_output, pixel, vec4(sum / max(weight_sum, 1.0e-6)));
}
