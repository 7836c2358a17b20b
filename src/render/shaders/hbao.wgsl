// Horizon-based AO (Bavoil & Sainz 2008; seed thesis, listing 4; after NVIDIA gl_ssao's
// hbao.frag): march NUM_DIRECTIONS screen-space directions, NUM_STEPS samples each, and
// accumulate how far each sample rises above the tangent plane, with distance falloff.
#import bevy_ao::pass_bindings::{
    depth_texture, input_texture, ao_output, view, params, PassPixel, surface_pixel,
}
#import bevy_ao::common::{
    in_rect, uv_of, is_sky_depth, view_position_from_depth, load_view_position,
    noise_tile_values, shape_visibility, normal_from_depth, normal_from_prepass,
    pixels_per_unit, is_orthographic,
}

const TAU: f32 = 6.28318530718;

// Occlusion of sample `s` for surface point `p` with normal `n` (gl_ssao's ComputeAO): the
// cosine of the sample's elevation above the tangent plane, less the bias, fading out
// quadratically to zero at the radius.
fn sample_occlusion(p: vec3<f32>, n: vec3<f32>, s: vec3<f32>, neg_inv_r2: f32) -> f32 {
    let v = s - p;
    let v_dot_v = dot(v, v);
    if v_dot_v <= 0.0 {
        return 0.0;
    }
    let n_dot_v = dot(n, v) * inverseSqrt(v_dot_v);
    return clamp(n_dot_v - params.bias, 0.0, 1.0) * clamp(v_dot_v * neg_inv_r2 + 1.0, 0.0, 1.0);
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var here: PassPixel;
    if !surface_pixel(id, &here) {
        return;
    }
    let rect = here.rect;
    let local = here.local;
    let pixel = here.pixel;
    let depth = here.depth;
    let p = view_position_from_depth(view.view_from_clip, uv_of(rect, local), depth);
#ifdef NORMALS_FROM_PREPASS
    let n = normal_from_prepass(input_texture, view.view_from_world, pixel);
#else
    let n = normal_from_depth(depth_texture, view.view_from_clip, rect, local, p);
#endif

    // World radius to pixels: divided by depth under perspective, constant under orthographic.
    var radius_pixels = params.radius * pixels_per_unit(view.clip_from_view, rect.size.y);
    if !is_orthographic(view.clip_from_view) {
        radius_pixels /= -p.z;
    }
    radius_pixels = min(radius_pixels, params.max_screen_radius * rect.size.y);
    // Less than a pixel: nothing to sample but the pixel itself.
    if radius_pixels < 1.0 {
        textureStore(ao_output, pixel, vec4(1.0));
        return;
    }

    let step_pixels = radius_pixels / f32(#{NUM_STEPS} + 1u);
    let neg_inv_r2 = -1.0 / (params.radius * params.radius);
    let jitter = noise_tile_values(id.xy);
    let alpha = TAU / f32(#{NUM_DIRECTIONS});
    let center = vec2<f32>(id.xy) + 0.5;

    var ao = 0.0;
    for (var d = 0u; d < #{NUM_DIRECTIONS}; d++) {
        let angle = alpha * (f32(d) + jitter.x);
        let direction = vec2(cos(angle), sin(angle));
        // A per-pixel start offset so the steps of neighbouring pixels interleave.
        var ray_pixels = jitter.y * step_pixels + 1.0;
        for (var s = 0u; s < #{NUM_STEPS}; s++) {
            let sample_local = vec2<i32>(floor(center + round(ray_pixels * direction)));
            ray_pixels += step_pixels;
            // Samples outside the view carry no occluder; sky samples neither.
            if !in_rect(rect, sample_local) {
                break;
            }
            if is_sky_depth(textureLoad(depth_texture, rect.origin + sample_local, 0)) {
                continue;
            }
            let sample_position =
                load_view_position(depth_texture, view.view_from_clip, rect, sample_local);
            ao += sample_occlusion(p, n, sample_position, neg_inv_r2);
        }
    }
    // gl_ssao: normalise by the bias-free range, then "1 - 2 AO" and the exponent.
    ao *= 1.0 / (1.0 - params.bias) / f32(#{NUM_DIRECTIONS} * #{NUM_STEPS});
    let visibility = clamp(1.0 - ao * 2.0, 0.0, 1.0);
    textureStore(ao_output, pixel, vec4(shape_visibility(visibility, params.intensity)));
}
