// Full-sphere SSAO (Crytek 2007; seed thesis, listing 1): the fraction of kernel points around
// the surface point that lie behind the depth buffer is the occlusion.
#import bevy_render::view::View
#import bevy_ao::common::{
    is_sky_depth, view_position_from_depth, view_z_from_depth, project_to_uv, uv_on_screen,
    noise_tile_direction, shape_visibility,
}

struct SsaoParams {
    // xyz: kernel point in the unit ball; w unused.
    kernel: array<vec4<f32>, 256>,
    radius: f32,
    bias: f32,
    intensity: f32,
}

// Depth prepass of the view (reversed Z).
@group(0) @binding(0) var depth_texture: texture_depth_2d;
// AO output, visibility in [0, 1], sized to the view.
#ifdef AO_TEXTURE_R16FLOAT
@group(0) @binding(1) var ao_output: texture_storage_2d<r16float, write>;
#else
@group(0) @binding(1) var ao_output: texture_storage_2d<r32float, write>;
#endif
// The view's matrices.
@group(0) @binding(2) var<uniform> view: View;
// Algorithm parameters and kernel.
@group(0) @binding(3) var<uniform> params: SsaoParams;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(ao_output);
    if any(id.xy >= size) {
        return;
    }
    let pixel = vec2<i32>(id.xy);
    let depth = textureLoad(depth_texture, pixel, 0);
    if is_sky_depth(depth) {
        textureStore(ao_output, pixel, vec4(1.0));
        return;
    }
    let screen_size = vec2<f32>(size);
    let uv = (vec2<f32>(id.xy) + 0.5) / screen_size;
    let origin = view_position_from_depth(view.view_from_clip, uv, depth);
    // Reflecting the kernel through a random plane per pixel is orthogonal, so the kernel stays
    // a uniform ball while banding turns into noise the 4x4 blur removes.
    let mirror = noise_tile_direction(id.xy);

    var occluded = 0.0;
    var valid = 0.0;
    for (var i = 0u; i < #{KERNEL_SIZE}; i++) {
        let sample_position = origin + reflect(params.kernel[i].xyz, mirror) * params.radius;
        let projected = project_to_uv(view.clip_from_view, sample_position);
        if projected.z <= 0.0 || !uv_on_screen(projected.xy) {
            continue;
        }
        valid += 1.0;
        let sample_pixel = vec2<i32>(projected.xy * screen_size);
        let scene_depth = textureLoad(depth_texture, sample_pixel, 0);
        if is_sky_depth(scene_depth) {
            continue;
        }
        let sample_uv = (vec2<f32>(sample_pixel) + 0.5) / screen_size;
        let scene_z = view_z_from_depth(view.view_from_clip, sample_uv, scene_depth);
        if scene_z >= sample_position.z + params.bias {
            occluded += 1.0;
        }
    }
    var visibility = 1.0;
    if valid > 0.0 {
        visibility = 1.0 - occluded / valid;
    }
    textureStore(ao_output, pixel, vec4(shape_visibility(visibility, params.intensity)));
}
