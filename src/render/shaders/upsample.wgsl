// Joint bilateral upsample of half-resolution AO into the full-resolution texture PBR reads:
// each pixel blends the (up to four) half-resolution texels around it, bilinear weights times a
// falloff in relative view depth against the pixel's own depth, so AO does not bleed across
// depth edges. Where no texel is on the pixel's surface, the texel nearest in depth is taken.
// One invocation per half-resolution texel g writes the 2x2 pixels 2g + (0..1, 0..1), which
// blend only texels g to g + (1, 1): each texel's AO and depth is read once for four pixels.
#import bevy_ao::pass_bindings::{
    ao_output, view, load_input, load_depth, half_grid_size, half_grid_local,
}
#import bevy_ao::common::{screen_rect, in_rect, is_sky_depth, linear_depth_from_buffer}

// Weight exp2(-(sharpness * depth difference / depth)^2): half at a 5 % difference, below 1e-4
// at 20 %, so a floor's neighbouring texels blend and a silhouette's do not.
const DEPTH_SHARPNESS: f32 = 20.0;
// Below this total weight no texel is on the pixel's surface.
const MIN_WEIGHT: f32 = 1.0e-3;

// The texels g + (i & 1, i >> 1) an invocation blends: AO, and linear depth (0 where the
// texel is sky or outside the view's half grid, so it never takes part).
struct Texels {
    ao: array<f32, 4>,
    depth: array<f32, 4>,
}

// The visibility of a pixel at linear depth `depth` and offset `o` (0 or 1 per axis) from the
// invocation's texel g: texel g alone at o = 0, half of g and of its neighbour per axis at 1.
fn blend(texels: Texels, depth: f32, o: vec2<i32>) -> f32 {
    let fraction = vec2<f32>(o) * 0.5;
    var sum = 0.0;
    var weight_sum = 0.0;
    var nearest_ao = 1.0;
    var nearest_difference = 3.4e38;
    for (var i = 0; i < 4; i++) {
        let x = i & 1;
        let y = i >> 1u;
        let bilinear = select(1.0 - fraction.x, fraction.x, x == 1)
            * select(1.0 - fraction.y, fraction.y, y == 1);
        let texel_depth = texels.depth[i];
        if bilinear <= 0.0 || texel_depth <= 0.0 {
            continue;
        }
        let difference = abs(texel_depth - depth) / depth;
        let ao = texels.ao[i];
        if difference < nearest_difference {
            nearest_difference = difference;
            nearest_ao = ao;
        }
        let d = difference * DEPTH_SHARPNESS;
        let weight = bilinear * exp2(-d * d);
        sum += ao * weight;
        weight_sum += weight;
    }
    if weight_sum >= MIN_WEIGHT {
        return sum / weight_sum;
    }
    return nearest_ao;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let rect = screen_rect(view.viewport, view.clip_from_view);
    let half_size = half_grid_size(rect);
    let g = vec2<i32>(id.xy);
    if any(g >= half_size) {
        return;
    }
    var texels: Texels;
    for (var i = 0; i < 4; i++) {
        let t = g + vec2(i & 1, i >> 1u);
        let inside = all(t < half_size);
        // Outside the half grid: read texel g instead and leave it out.
        let stored = select(g, t, inside);
        let value = load_depth(rect.origin + half_grid_local(stored));
        let on_surface = inside && !is_sky_depth(value);
        texels.depth[i] = select(0.0, linear_depth_from_buffer(view.clip_from_view, value), on_surface);
        texels.ao[i] = load_input(stored).r;
    }
    for (var i = 0; i < 4; i++) {
        let o = vec2(i & 1, i >> 1u);
        let local = half_grid_local(g) + o;
        if !in_rect(rect, local) {
            continue;
        }
        let pixel = rect.origin + local;
        let value = load_depth(pixel);
        // Sky stays unoccluded, as every pass stores it.
        var visibility = 1.0;
        if !is_sky_depth(value) {
            visibility = blend(texels, linear_depth_from_buffer(view.clip_from_view, value), o);
        }
        textureStore(ao_output, pixel, vec4(visibility));
    }
}
