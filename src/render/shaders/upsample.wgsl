// Joint bilateral upsample of half-resolution AO into the full-resolution texture PBR reads:
// each pixel blends the (up to four) half-resolution texels around it, bilinear weights times a
// falloff in relative view depth against the pixel's own depth, so AO does not bleed across
// depth edges. Where no texel is on the pixel's surface, the texel nearest in depth is taken.
// One invocation per half-resolution texel g writes the 2x2 pixels 2g + (0..1, 0..1), which
// blend only texels g to g + (1, 1): each texel's AO and depth is read once for four pixels.
#import bevy_ao::pass_bindings::{
    ao_output, view, load_input, load_depth, half_grid_size, half_grid_local,
}
#import bevy_ao::common::{
    ScreenRect, screen_rect, in_rect, is_sky_depth, linear_depth_from_buffer,
}

// Weight exp2(-(sharpness * depth difference / depth)^2): half at a 5 % difference, below 1e-4
// at 20 %, so a floor's neighbouring texels blend and a silhouette's do not.
const DEPTH_SHARPNESS: f32 = 20.0;
// Below this total weight no texel is on the pixel's surface.
const MIN_WEIGHT: f32 = 1.0e-3;

// The texels g + (i & 1, i >> 1) an invocation blends, i = 0..3 in x, y, z, w: AO, and
// linear depth (0 where the texel is sky or outside the view's half grid, so it never takes
// part).
struct Texels {
    ao: vec4<f32>,
    depth: vec4<f32>,
}

// A pixel's blend in progress: the weighted sum of AO and its weight, and the AO of the texel
// nearest in depth so far.
struct Blend {
    sum: f32,
    weight: f32,
    nearest_ao: f32,
    nearest_difference: f32,
}

fn empty_blend() -> Blend {
    return Blend(0.0, 0.0, 1.0, 3.4e38);
}

// Adds a texel of AO `ao` at linear depth `texel_depth` (0: it takes no part) with bilinear
// weight `bilinear` to the blend of a pixel at linear depth `depth`.
fn add_texel(blend: ptr<function, Blend>, ao: f32, texel_depth: f32, depth: f32, bilinear: f32) {
    if texel_depth <= 0.0 {
        return;
    }
    let difference = abs(texel_depth - depth) / depth;
    if difference < (*blend).nearest_difference {
        (*blend).nearest_difference = difference;
        (*blend).nearest_ao = ao;
    }
    let d = difference * DEPTH_SHARPNESS;
    let weight = bilinear * exp2(-d * d);
    (*blend).sum += ao * weight;
    (*blend).weight += weight;
}

// The blend's visibility: the weighted mean, or the nearest texel's where no texel is on the
// pixel's surface.
fn resolve(blend: Blend) -> f32 {
    if blend.weight >= MIN_WEIGHT {
        return blend.sum / blend.weight;
    }
    return blend.nearest_ao;
}

// The linear depth of a target pixel, 0 on sky.
fn surface_depth(pixel: vec2<i32>) -> f32 {
    let value = load_depth(pixel);
    return select(linear_depth_from_buffer(view.clip_from_view, value), 0.0, is_sky_depth(value));
}

// `surface_depth` of the pixel at offset `o` from the invocation's corner pixel 2g.
fn pixel_depth(rect: ScreenRect, corner: vec2<i32>, o: vec2<i32>) -> f32 {
    return surface_depth(rect.origin + corner + o);
}

// Stores a pixel's visibility where it lies in the view; sky (depth 0) stays unoccluded, as
// every pass stores it.
fn store_pixel(rect: ScreenRect, corner: vec2<i32>, o: vec2<i32>, depth: f32, visibility: f32) {
    if in_rect(rect, corner + o) {
        let stored = select(visibility, 1.0, depth <= 0.0);
        textureStore(ao_output, rect.origin + corner + o, vec4(stored));
    }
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
        texels.depth[i] = select(0.0, surface_depth(rect.origin + half_grid_local(stored)), inside);
        texels.ao[i] = load_input(stored).r;
    }
    let corner = half_grid_local(g);
    // Pixel 2g is texel g's own: bilinear weight 1 and depth difference 0 leave its AO as it
    // is, and its depth is the texel's, already read.
    store_pixel(rect, corner, vec2(0, 0), texels.depth.x, texels.ao.x);
    // A pixel between two texels takes half of each, the one between four a quarter: only the
    // bilinear weights that are not zero, added in the order of i.
    let right_depth = pixel_depth(rect, corner, vec2(1, 0));
    var right = empty_blend();
    add_texel(&right, texels.ao.x, texels.depth.x, right_depth, 0.5);
    add_texel(&right, texels.ao.y, texels.depth.y, right_depth, 0.5);
    store_pixel(rect, corner, vec2(1, 0), right_depth, resolve(right));
    let below_depth = pixel_depth(rect, corner, vec2(0, 1));
    var below = empty_blend();
    add_texel(&below, texels.ao.x, texels.depth.x, below_depth, 0.5);
    add_texel(&below, texels.ao.z, texels.depth.z, below_depth, 0.5);
    store_pixel(rect, corner, vec2(0, 1), below_depth, resolve(below));
    let diagonal_depth = pixel_depth(rect, corner, vec2(1, 1));
    var diagonal = empty_blend();
    add_texel(&diagonal, texels.ao.x, texels.depth.x, diagonal_depth, 0.25);
    add_texel(&diagonal, texels.ao.y, texels.depth.y, diagonal_depth, 0.25);
    add_texel(&diagonal, texels.ao.z, texels.depth.z, diagonal_depth, 0.25);
    add_texel(&diagonal, texels.ao.w, texels.depth.w, diagonal_depth, 0.25);
    store_pixel(rect, corner, vec2(1, 1), diagonal_depth, resolve(diagonal));
}
