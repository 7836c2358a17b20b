// The bind group every AO and blur compute pass shares (`pass_layout` in prepare.rs). Binding 4
// holds each pass's own constants struct, declared by the pass's shader (constants.rs).
#define_import_path bevy_ao::pass_bindings

#import bevy_render::view::View
#import bevy_ao::common::{ScreenRect, screen_rect, in_rect, is_sky_depth}

// Depth prepass of the view (reversed Z), sized to the render target.
@group(0) @binding(0) var depth_texture: texture_depth_2d;
// The pass's input: prepass normals (world, n * 0.5 + 0.5) or a dummy for the AO passes, the
// AO to blur for the blur passes.
@group(0) @binding(1) var input_texture: texture_2d<f32>;
// The pass's output, visibility in [0, 1], sized to the render target; a view writes only its
// viewport.
#ifdef AO_TEXTURE_R16FLOAT
@group(0) @binding(2) var ao_output: texture_storage_2d<r16float, write>;
#else
@group(0) @binding(2) var ao_output: texture_storage_2d<r32float, write>;
#endif
// The view's matrices and viewport.
@group(0) @binding(3) var<uniform> view: View;

// The pixel an invocation works on: the view's rectangle, the pixel inside it and in the
// target-sized textures, and its depth.
struct PassPixel {
    rect: ScreenRect,
    local: vec2<i32>,
    pixel: vec2<i32>,
    depth: f32,
}

// Resolves an invocation to its pixel; false when there is nothing to compute: outside the
// viewport, or sky, which every pass stores as 1 (unoccluded) so no pass darkens or blurs it.
fn surface_pixel(id: vec3<u32>, here: ptr<function, PassPixel>) -> bool {
    let rect = screen_rect(view.viewport);
    let local = vec2<i32>(id.xy);
    if !in_rect(rect, local) {
        return false;
    }
    let pixel = rect.origin + local;
    let depth = textureLoad(depth_texture, pixel, 0);
    if is_sky_depth(depth) {
        textureStore(ao_output, pixel, vec4(1.0));
        return false;
    }
    *here = PassPixel(rect, local, pixel, depth);
    return true;
}
