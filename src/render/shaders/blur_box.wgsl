// Box blur over one noise tile, centred: a 5x5 window whose outer rows and columns weigh 1/2
// (offsets -2 and +2 fall on the same tile residue), so every one of the tile's 16 texels
// counts exactly once and the tile's pattern cancels on flat surfaces without the half-texel
// shift of a 4x4 window. Sky texels stay 1 and never contribute, so AO does not bleed into it.
// Works on the AO's grid (full or half resolution), where the noise tile lies.
#import bevy_ao::pass_bindings::{
    ao_output, PassPixel, surface_pixel, load_input, load_grid_depth, in_grid, grid_texel,
}
#import bevy_ao::common::is_sky_depth

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var here: PassPixel;
    if !surface_pixel(id, &here) {
        return;
    }
    let rect = here.rect;
    var sum = 0.0;
    var weight_sum = 0.0;
    for (var y = -2; y <= 2; y++) {
        for (var x = -2; x <= 2; x++) {
            let g = here.grid + vec2(x, y);
            if !in_grid(rect, g) || is_sky_depth(load_grid_depth(rect, g)) {
                continue;
            }
            let weight = select(1.0, 0.5, abs(x) == 2) * select(1.0, 0.5, abs(y) == 2);
            sum += load_input(grid_texel(rect, g)).r * weight;
            weight_sum += weight;
        }
    }
    textureStore(ao_output, here.texel, vec4(sum / max(weight_sum, 1.0e-6)));
}
