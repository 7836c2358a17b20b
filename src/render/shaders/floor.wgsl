// The benchmark floor (`AoFloorPass`): read each pixel's depth, write "unoccluded". What every
// AO pass costs at least on this device, since each also loads depth and stores AO per pixel.
#import bevy_ao::pass_bindings::{ao_output, PassPixel, surface_pixel}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var here: PassPixel;
    if !surface_pixel(id, &here) {
        return;
    }
    // The depth test keeps the load live; surfaces are never behind the far plane.
    textureStore(ao_output, here.texel, vec4(select(0.0, 1.0, here.depth >= 0.0)));
}
