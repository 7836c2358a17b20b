// The view's linear-depth pyramid, built once per frame before the passes that read it (HBAO):
// level l holds the depth buffer's mip l + 1, each texel the positive view depth averaged over
// the surface pixels of its block (0 where all are sky or outside the view), each level the
// average of the non-zero texels below it. An 8x8 workgroup reduces a 16x16 block of pixels
// through all four levels in workgroup memory (XeGTAO's prefilter, without its weights).
//
// The mean, not the nearest depth: on a plane the mean of view depth lies on or behind the
// surface (1 / z is affine on screen, so z is convex), so coarse taps never lift an open floor
// into its own occluder. R32Float (`DEPTH_PYRAMID_FORMAT` in plan.rs says why not R16Float).
#import bevy_ao::pass_bindings::{
    view, load_depth, pyramid_base_size, pyramid_level_origin, DEPTH_PYRAMID_LEVELS, WORKGROUP_SIZE,
}
#import bevy_ao::common::{screen_rect, in_rect, is_sky_depth, linear_depth_from_buffer}

// The pyramid's atlas: every level in one texture (`pyramid_level_origin`).
@group(0) @binding(6) var pyramid: texture_storage_2d<r32float, write>;

// The workgroup's texels of the level being reduced.
var<workgroup> tile: array<array<f32, 8>, 8>;

// The mean of the non-zero values (surface depths), 0 when there are none.
fn mean_of_surfaces(values: vec4<f32>) -> f32 {
    let surfaces = dot(select(vec4(0.0), vec4(1.0), values > vec4(0.0)), vec4(1.0));
    if surfaces == 0.0 {
        return 0.0;
    }
    return dot(values, vec4(1.0)) / surfaces;
}

// The linear depth of a local pixel, 0 outside the view or on sky.
fn surface_depth(local: vec2<i32>) -> f32 {
    let rect = screen_rect(view.viewport, view.clip_from_view);
    if !in_rect(rect, local) {
        return 0.0;
    }
    let depth = load_depth(rect.origin + local);
    if is_sky_depth(depth) {
        return 0.0;
    }
    return linear_depth_from_buffer(view.clip_from_view, depth);
}

// Stores texel `texel` of level `level`, if the level has it (level sizes round down).
fn store_level(level: i32, texel: vec2<u32>, depth: f32) {
    let base = pyramid_base_size(textureDimensions(pyramid));
    let t = vec2<i32>(texel);
    if all(t < (base >> vec2(u32(level)))) {
        textureStore(pyramid, pyramid_level_origin(base, level) + t, vec4(depth));
    }
}

// The mean of the 2x2 tile texels under texel `t` of the next level.
fn reduce_tile(t: vec2<u32>) -> f32 {
    let c = t * 2u;
    return mean_of_surfaces(vec4(
        tile[c.y][c.x],
        tile[c.y][c.x + 1u],
        tile[c.y + 1u][c.x],
        tile[c.y + 1u][c.x + 1u],
    ));
}

@compute @workgroup_size(8, 8, 1)
fn main(
    @builtin(global_invocation_id) id: vec3<u32>,
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) group: vec3<u32>,
) {
    // Every invocation takes part in every barrier: none returns early.
    let pixel = vec2<i32>(id.xy) * 2;
    let depth_0 = mean_of_surfaces(vec4(
        surface_depth(pixel),
        surface_depth(pixel + vec2(1, 0)),
        surface_depth(pixel + vec2(0, 1)),
        surface_depth(pixel + vec2(1, 1)),
    ));
    store_level(0, id.xy, depth_0);
    tile[lid.y][lid.x] = depth_0;
    // Each next level: a quarter of the invocations reduce the tile, then keep their texel in it.
    for (var level = 1u; level < u32(DEPTH_PYRAMID_LEVELS); level++) {
        workgroupBarrier();
        let side = WORKGROUP_SIZE >> level;
        let reducing = all(lid.xy < vec2(side));
        var depth = 0.0;
        if reducing {
            depth = reduce_tile(lid.xy);
            store_level(i32(level), group.xy * side + lid.xy, depth);
        }
        workgroupBarrier();
        if reducing {
            tile[lid.y][lid.x] = depth;
        }
    }
}
