// Copies the AO texture and the view depth into a user-visible Rg32Float image (readback,
// display, comparison with a reference): r = AO, g = view depth (0 on sky).
#import bevy_render::view::View
#import bevy_ao::common::{screen_rect, in_rect, is_sky_depth, linear_depth_from_buffer}

// Depth prepass of the view (reversed Z); sample 0 under MSAA, as the AO passes read.
#ifdef MULTISAMPLED_DEPTH
@group(0) @binding(0) var depth_texture: texture_depth_multisampled_2d;
#else
@group(0) @binding(0) var depth_texture: texture_depth_2d;
#endif
// AO texture of the view.
@group(0) @binding(1) var ao_texture: texture_2d<f32>;
// Destination image, the size of the view's viewport.
@group(0) @binding(2) var ao_image: texture_storage_2d<rg32float, write>;
// The view's matrices, to linearise depth.
@group(0) @binding(3) var<uniform> view: View;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let rect = screen_rect(view.viewport, view.clip_from_view);
    let local = vec2<i32>(id.xy);
    if !in_rect(rect, local) || any(id.xy >= textureDimensions(ao_image)) {
        return;
    }
    let pixel = rect.origin + local;
    let ao = textureLoad(ao_texture, pixel, 0).r;
    let depth = textureLoad(depth_texture, pixel, 0);
    var view_depth = 0.0;
    if !is_sky_depth(depth) {
        view_depth = linear_depth_from_buffer(view.clip_from_view, depth);
    }
    textureStore(ao_image, local, vec4(ao, view_depth, 0.0, 1.0));
}
