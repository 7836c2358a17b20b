// 4x4 box blur: the average over exactly one noise tile, so the tile's pattern cancels on flat
// surfaces. Sky pixels stay 1 and never contribute, so AO does not bleed into the sky.
#import bevy_ao::pass_bindings::{
    depth_texture, input_texture, ao_output, view, params, PassPixel, surface_pixel,
}
#import bevy_ao::common::{in_rect, is_sky_depth}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var here: PassPixel;
    if !surface_pixel(id, &here) {
        return;
    }
    let rect = here.rect;
    let local = here.local;
    let pixel = here.pixel;
    var sum = 0.0;
    var count = 0.0;
    for (var y = -2; y < 2; y++) {
        for (var x = -2; x < 2; x++) {
            let p = pixel + vec2(x, y);
            if !in_rect(rect, local + vec2(x, y)) || is_sky_depth(textureLoad(depth_texture, p, 0)) {
                continue;
            }
            sum += textureLoad(input_texture, p, 0).r;
            count += 1.0;
        }
    }
    textureStore(ao_output, pixel, vec4(sum / max(count, 1.0)));
}
