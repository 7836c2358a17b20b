// Joint bilateral upsample of half-resolution AO into the full-resolution texture PBR reads:
// each pixel blends the (up to four) half-resolution texels around it, bilinear weights times a
// falloff in relative view depth against the pixel's own depth, so AO does not bleed across
// depth edges. Where no texel is on the pixel's surface, the texel nearest in depth is taken.
#import bevy_ao::pass_bindings::{
    ao_output, view, PassPixel, surface_pixel, load_input, load_depth, half_grid_size,
    half_grid_local,
}
#import bevy_ao::common::{is_sky_depth, linear_depth_from_buffer}

// Weight exp2(-(sharpness * depth difference / depth)^2): half at a 5 % difference, below 1e-4
// at 20 %, so a floor's neighbouring texels blend and a silhouette's do not.
const DEPTH_SHARPNESS: f32 = 20.0;
// Below this total weight no texel is on the pixel's surface.
const MIN_WEIGHT: f32 = 1.0e-3;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var here: PassPixel;
    if !surface_pixel(id, &here) {
        return;
    }
    let rect = here.rect;
    let depth = linear_depth_from_buffer(view.clip_from_view, here.depth);
    // Texel g of the half grid took local pixel 2g: this pixel lies at local / 2 on that grid.
    let base = here.local / 2;
    let half_size = half_grid_size(rect);
    let fraction = vec2<f32>(here.local - base * 2) * 0.5;
    var sum = 0.0;
    var weight_sum = 0.0;
    var nearest_ao = 1.0;
    var nearest_difference = 3.4e38;
    for (var y = 0; y <= 1; y++) {
        for (var x = 0; x <= 1; x++) {
            let g = base + vec2(x, y);
            let bilinear = select(1.0 - fraction.x, fraction.x, x == 1)
                * select(1.0 - fraction.y, fraction.y, y == 1);
            if bilinear <= 0.0 || any(g >= half_size) {
                continue;
            }
            let local = half_grid_local(g);
            let texel_depth_value = load_depth(rect.origin + local);
            if is_sky_depth(texel_depth_value) {
                continue;
            }
            let texel_depth = linear_depth_from_buffer(view.clip_from_view, texel_depth_value);
            let difference = abs(texel_depth - depth) / depth;
            let ao = load_input(g).r;
            if difference < nearest_difference {
                nearest_difference = difference;
                nearest_ao = ao;
            }
            let d = difference * DEPTH_SHARPNESS;
            let weight = bilinear * exp2(-d * d);
            sum += ao * weight;
            weight_sum += weight;
        }
    }
    var visibility = nearest_ao;
    if weight_sum >= MIN_WEIGHT {
        visibility = sum / weight_sum;
    }
    textureStore(ao_output, here.texel, vec4(visibility));
}
