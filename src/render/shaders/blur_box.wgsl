// 4x4 box blur: the average over exactly one noise tile, so the tile's pattern cancels on flat
// surfaces. Sky pixels stay 1 and never contribute, so AO does not bleed into the sky.
#import bevy_render::view::View
#import bevy_ao::common::{AoParams, screen_rect, in_rect, is_sky_depth}

// Depth prepass of the view (reversed Z), to keep the sky out.
@group(0) @binding(0) var depth_texture: texture_depth_2d;
// Unblurred AO.
@group(0) @binding(1) var ao_input: texture_2d<f32>;
// Blurred AO.
#ifdef AO_TEXTURE_R16FLOAT
@group(0) @binding(2) var ao_output: texture_storage_2d<r16float, write>;
#else
@group(0) @binding(2) var ao_output: texture_storage_2d<r32float, write>;
#endif
// The view, for its viewport.
@group(0) @binding(3) var<uniform> view: View;
// Parameters (unused here; shared layout).
@group(0) @binding(4) var<uniform> params: AoParams;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let rect = screen_rect(view.viewport);
    let local = vec2<i32>(id.xy);
    if !in_rect(rect, local) {
        return;
    }
    let pixel = rect.origin + local;
    if is_sky_depth(textureLoad(depth_texture, pixel, 0)) {
        textureStore(ao_output, pixel, vec4(1.0));
        return;
    }
    var sum = 0.0;
    var count = 0.0;
    for (var y = -2; y < 2; y++) {
        for (var x = -2; x < 2; x++) {
            let p = pixel + vec2(x, y);
            if !in_rect(rect, local + vec2(x, y)) || is_sky_depth(textureLoad(depth_texture, p, 0)) {
                continue;
            }
            sum += textureLoad(ao_input, p, 0).r;
            count += 1.0;
        }
    }
    textureStore(ao_output, pixel, vec4(sum / max(count, 1.0)));
}
