// The bind group every AO and blur compute pass shares (`pass_layout` in prepare/pipelines.rs). Binding 4
// holds each pass's own constants struct, declared by the pass's shader (constants.rs).
#define_import_path bevy_ao::pass_bindings

#import bevy_render::view::View
#import bevy_ao::common::{
    ScreenRect, screen_rect, in_rect, is_sky_depth, linear_depth_from_buffer, view_position_of,
}

// Depth prepass of the view (reversed Z), sized to the render target. Under MSAA it is
// multisampled and every pass reads sample 0: AO is computed once per pixel, and PBR applies
// it to all of the pixel's samples.
#ifdef MULTISAMPLED_DEPTH
@group(0) @binding(0) var depth_texture: texture_depth_multisampled_2d;
#else
@group(0) @binding(0) var depth_texture: texture_depth_2d;
#endif
// The pass's input: prepass normals (world, n * 0.5 + 0.5; multisampled under MSAA, sample 0
// read, as for depth) or a dummy for the AO passes, the AO to blur (or, for the upsample, the
// half-resolution AO) for the others.
#ifdef MULTISAMPLED_INPUT
@group(0) @binding(1) var input_texture: texture_multisampled_2d<f32>;
#else
@group(0) @binding(1) var input_texture: texture_2d<f32>;
#endif
// The pass's output, visibility in [0, 1]: sized to the render target, a view writing only its
// viewport; under HALF_RESOLUTION half the target, written from its corner (see `grid_texel`).
#ifdef AO_TEXTURE_R8UNORM
@group(0) @binding(2) var ao_output: texture_storage_2d<r8unorm, write>;
#else ifdef AO_TEXTURE_R16FLOAT
@group(0) @binding(2) var ao_output: texture_storage_2d<r16float, write>;
#else
@group(0) @binding(2) var ao_output: texture_storage_2d<r32float, write>;
#endif
// The view's matrices and viewport.
@group(0) @binding(3) var<uniform> view: View;
// Binding 4: each pass's constants, declared by its shader.
// The view's linear-depth pyramid (depth_pyramid.wgsl), bound for the passes that read far taps
// from it (HBAO): level l holds the depth buffer's mip l + 1, the positive view depth averaged
// over the surface pixels of its block, 0 where the block is all sky. Its levels share one
// texture, read at mip 0 (see `pyramid_level_origin`).
@group(0) @binding(5) var depth_pyramid: texture_2d<f32>;

// Binding 6: the depth pyramid's own pass writes its atlas there (depth_pyramid.wgsl).
#ifdef THICKNESS_BACK_FACES
// The nearest back face behind each pixel (reversed Z, 0 where none) and the reciprocal of the
// farthest (0 where none), rendered by the back-face pass (back_faces.rs) for HBAO under
// `AoThickness::BackFaces`: target pixels at full resolution; under HALF_RESOLUTION the half
// grid from the corner, texel g seen through the centre of local pixel 2g.
@group(0) @binding(7) var back_face_depth: texture_2d<f32>;

// View depths of the nearest and the farthest back face seen through a local pixel, 0 where
// there is none. Under HALF_RESOLUTION only the grid's pixels (even coordinates) have theirs:
// the AO pass's taps land on them (`tap_pixel` in hbao.wgsl).
fn load_back_face_depths(rect: ScreenRect, local: vec2<i32>) -> vec2<f32> {
#ifdef HALF_RESOLUTION
    let texel = local >> vec2(1u);
#else
    let texel = rect.origin + local;
#endif
    let layers = textureLoad(back_face_depth, texel, 0).rg;
    // None (0) stays 0; a farthest layer at infinity (1 / 0 = inf) comes back as 0, none too.
    let farthest = select(1.0 / layers.y, 0.0, layers.y == 0.0);
    let nearest = linear_depth_from_buffer(view.clip_from_view, layers.x);
    let far = linear_depth_from_buffer(view.clip_from_view, farthest);
    return vec2(
        select(nearest, 0.0, is_sky_depth(layers.x)),
        select(far, 0.0, is_sky_depth(farthest)),
    );
}
#endif

// Levels of the pyramid (`DEPTH_PYRAMID_LEVELS` in plan.rs): depth mips 1 to 4.
const DEPTH_PYRAMID_LEVELS: i32 = 4;
// XeGTAO's DepthMIPSamplingOffset: a tap D pixels away reads mip log2(D) - 3.3, a block about a
// tenth of its distance wide, so the tap's angle moves by under a twentieth of a radian.
const DEPTH_MIP_OFFSET: f32 = 3.3;

// The size of the pyramid's level 0, from its atlas's: level 0 and a column half as wide
// (`depth_pyramid_atlas_size` in plan.rs).
fn pyramid_base_size(atlas: vec2<u32>) -> vec2<i32> {
    return vec2(i32((2u * atlas.x + 1u) / 3u), i32(atlas.y));
}

// Where level `level` starts in the atlas: level 0 at the origin, levels 1 to 3 stacked in the
// column to its right (`depth_pyramid_level_rect` in plan.rs). One single-level texture because
// lavapipe loads from a per-pixel mip level of a mipmapped texture far slower than from mip 0.
fn pyramid_level_origin(base: vec2<i32>, level: i32) -> vec2<i32> {
    if level == 0 {
        return vec2(0);
    }
    let y = select(0, base.y >> 1u, level >= 2) + select(0, base.y >> 2u, level >= 3);
    return vec2(base.x, y);
}

// Taps nearer than this many pixels read the depth buffer, farther ones the pyramid's level
// tap_mip - 1: the distance at which XeGTAO's mip selection reaches mip 1.
const PYRAMID_DISTANCE: f32 = 19.70; // exp2(1 + DEPTH_MIP_OFFSET)

// The depth mip (1 to 4) a tap `distance` >= PYRAMID_DISTANCE pixels from the shaded pixel reads.
fn tap_mip(distance: f32) -> i32 {
    let mip = i32(floor(log2(max(distance, 1.0)) - DEPTH_MIP_OFFSET));
    return clamp(mip, 1, DEPTH_PYRAMID_LEVELS);
}

// What a near tap at a local pixel sees, from the depth buffer: xyz the view-space position,
// w 1, or w 0 on sky.
fn load_depth_tap(rect: ScreenRect, local: vec2<i32>) -> vec4<f32> {
    let depth = load_depth(rect.origin + local);
    let position = view_position_at(rect, local, depth);
    return select(vec4(position, 1.0), vec4(0.0), is_sky_depth(depth));
}

// View-space position of a local pixel's centre whose depth-buffer value is `depth`.
fn view_position_at(rect: ScreenRect, local: vec2<i32>, depth: f32) -> vec3<f32> {
    let z = linear_depth_from_buffer(view.clip_from_view, depth);
    return view_position_of(rect, vec2<f32>(local), z);
}

// What a far tap at a local pixel, `distance` pixels from the shaded pixel, sees, from the
// pyramid's level for that distance: the block's mean depth at the block's centre (w 1), or w
// 0 where the block is all sky. A block the level does not store (sizes round down at the
// target's right and bottom edges) reads its stored neighbour. No branch: lavapipe runs both
// sides of every branch, so the march picks near or far taps by loop, not per tap.
fn load_pyramid_tap(rect: ScreenRect, local: vec2<i32>, distance: f32) -> vec4<f32> {
    let mip = tap_mip(distance);
    let level = mip - 1;
    let base = pyramid_base_size(textureDimensions(depth_pyramid));
    let texel = min(local >> vec2(u32(mip)), (base >> vec2(u32(level))) - 1);
    let z = textureLoad(depth_pyramid, pyramid_level_origin(base, level) + texel, 0).r;
    // The block's centre, in local pixels.
    let center = (vec2<f32>(texel) + 0.5) * f32(1 << u32(mip)) - 0.5;
    let position = view_position_of(rect, center, z);
    return select(vec4(0.0), vec4(position, 1.0), z > 0.0);
}

// This view's rectangle and folded inverse projection.
fn view_rect() -> ScreenRect {
    return screen_rect(view.viewport, view.clip_from_view);
}

// The depth-buffer value of a target pixel (sample 0 under MSAA; the last argument is the
// sample index of a multisampled texture and the mip level of a plain one).
fn load_depth(pixel: vec2<i32>) -> f32 {
    return textureLoad(depth_texture, pixel, 0);
}

// The input texture at a target pixel (sample 0 under MSAA).
fn load_input(pixel: vec2<i32>) -> vec4<f32> {
    return textureLoad(input_texture, pixel, 0);
}

// Surface normal from neighbouring depths (gl_ssao's ReconstructNormal): per axis, the
// shorter of the two one-sided differences, so silhouettes do not tilt the normal; a side
// outside the view or on sky is never used. Faces the camera. `center` is the local pixel's
// own view-space position.
fn normal_from_depth(rect: ScreenRect, local: vec2<i32>, center: vec3<f32>) -> vec3<f32> {
    let dx = depth_difference(rect, local, center, vec2(1, 0));
    let dy = depth_difference(rect, local, center, vec2(0, 1));
    var n = cross(dx, dy);
    // Degenerate (no valid neighbour on an axis: one-pixel features, sky or the view border all
    // around): face the camera. A length test, not a NaN test, which some compilers fold away.
    if !(dot(n, n) > 1.0e-30) {
        return normalize(-center);
    }
    n = normalize(n);
    if dot(n, center) > 0.0 {
        n = -n;
    }
    return n;
}

// The shorter valid one-sided difference of view positions along `axis` (forward minus
// centre, or centre minus backward); zero when neither neighbour is a surface in the view.
fn depth_difference(
    rect: ScreenRect,
    local: vec2<i32>,
    center: vec3<f32>,
    axis: vec2<i32>,
) -> vec3<f32> {
    // Each neighbour's depth read once, for the surface test and its position.
    let forward_tap = load_depth_tap(rect, local + axis);
    let backward_tap = load_depth_tap(rect, local - axis);
    let forward_ok = in_rect(rect, local + axis) && forward_tap.w > 0.0;
    let backward_ok = in_rect(rect, local - axis) && backward_tap.w > 0.0;
    let forward = select(vec3(0.0), forward_tap.xyz - center, forward_ok);
    let backward = select(vec3(0.0), center - backward_tap.xyz, backward_ok);
    if forward_ok && (!backward_ok || dot(forward, forward) < dot(backward, backward)) {
        return forward;
    }
    return backward;
}

// View-space normal from Bevy's normal prepass (world normal stored as n * 0.5 + 0.5), turned
// to face the camera at view-space `position` (a double-sided surface seen from its back).
fn normal_from_prepass(pixel: vec2<i32>, position: vec3<f32>) -> vec3<f32> {
    let world_normal = load_input(pixel).xyz * 2.0 - 1.0;
    let n = normalize((view.view_from_world * vec4(world_normal, 0.0)).xyz);
    return select(n, -n, dot(n, position) > 0.0);
}

// The half-resolution grid of a view: every other pixel of the viewport in each axis, texel g
// taking the depth (and normal) of local pixel 2g (`half_size` in plan.rs on the CPU).
fn half_grid_size(rect: ScreenRect) -> vec2<i32> {
    return (vec2<i32>(rect.size) + 1) / 2;
}

// The local (full-resolution) pixel whose depth half-resolution texel g takes.
fn half_grid_local(grid: vec2<i32>) -> vec2<i32> {
    return grid * 2;
}

// The grid of AO texels a pass works on. At full resolution, the viewport's pixels, stored at
// their target pixel. Under HALF_RESOLUTION the half-resolution grid, stored at g of the view's
// own half-target-sized textures, so two viewports of one target never share a texel.
fn grid_size(rect: ScreenRect) -> vec2<i32> {
#ifdef HALF_RESOLUTION
    return half_grid_size(rect);
#else
    return vec2<i32>(rect.size);
#endif
}

// True when a grid texel lies inside the view's grid.
fn in_grid(rect: ScreenRect, grid: vec2<i32>) -> bool {
    return all(grid >= vec2(0)) && all(grid < grid_size(rect));
}

// The local (full-resolution) pixel whose depth a grid texel takes.
fn grid_local(grid: vec2<i32>) -> vec2<i32> {
#ifdef HALF_RESOLUTION
    return half_grid_local(grid);
#else
    return grid;
#endif
}

// Where a grid texel is stored in the pass's input and output textures.
fn grid_texel(rect: ScreenRect, grid: vec2<i32>) -> vec2<i32> {
#ifdef HALF_RESOLUTION
    return grid;
#else
    return rect.origin + grid;
#endif
}

// The depth-buffer value of a grid texel.
fn load_grid_depth(rect: ScreenRect, grid: vec2<i32>) -> f32 {
    return load_depth(rect.origin + grid_local(grid));
}

// The texel an invocation works on: the view's rectangle, its grid coordinates, the
// full-resolution pixel whose depth it takes (inside the view and in the target-sized prepass
// textures), where it is stored, and its depth.
struct PassPixel {
    rect: ScreenRect,
    grid: vec2<i32>,
    local: vec2<i32>,
    pixel: vec2<i32>,
    texel: vec2<i32>,
    depth: f32,
}

// Resolves an invocation to its texel; false when there is nothing to compute: outside the
// view's grid, or sky, which every pass stores as 1 (unoccluded) so no pass darkens or blurs it.
fn surface_pixel(id: vec3<u32>, here: ptr<function, PassPixel>) -> bool {
    return surface_texel(vec2<i32>(id.xy), here);
}

// Tiles per column strip in the order the AO passes take their tiles (why 8: `STRIP_TILES` in
// plan.rs's tests, which model this order and check the two agree).
const STRIP_TILES: u32 = 8u;
// Invocations per workgroup side of every pass (`WORKGROUP_SIZE` in plan.rs, checked there, as
// are the two below and every shader's `@workgroup_size`).
const WORKGROUP_SIZE: u32 = 8u;
// Texels per side of an interleaved tile (`INTERLEAVED_TILE`): 4x4 layers of 8x8 invocations.
const INTERLEAVED_TILE: u32 = 32u;
// Layers per side of an interleaved tile: texels of one layer agree modulo this, as the 4x4
// noise tile's do.
const TILE_LAYERS: u32 = INTERLEAVED_TILE / WORKGROUP_SIZE;

// `surface_pixel` for the AO passes, whose workgroups take the grid layer by layer, tile by
// tile: each 32x32-texel tile is split into the 16 interleaved layers of texels whose
// coordinates agree modulo 4, and each 8x8 workgroup takes one layer of one tile. A layer's
// texels share their 4x4-tile noise, so a workgroup's invocations march the same directions at
// the same offsets and their taps lie side by side in memory (gl_ssao's deinterleaving, without
// copying depth into layers). Workgroups start roughly in the order of their linear index
// (row-major), so the tile comes from that index: a tile's 16 layers are consecutive, and the
// tiles run down column strips `STRIP_TILES` wide (Bavoil's thread-group ID swizzle), so the
// taps of the workgroups in flight stay in a block a few tiles wide instead of rows spanning
// the view. Every texel keeps the noise, and so the AO, it has in grid order.
fn surface_pixel_by_layer(
    group: vec3<u32>,
    groups: vec3<u32>,
    lane: vec3<u32>,
    here: ptr<function, PassPixel>,
) -> bool {
    let index = group.y * groups.x + group.x;
    let layer = index % (TILE_LAYERS * TILE_LAYERS);
    let tile_index = index / (TILE_LAYERS * TILE_LAYERS);
    // Dispatches are whole tiles (`workgroups` in plan.rs); the last strip may be narrower.
    let tiles = groups.xy / TILE_LAYERS;
    let strip = tile_index / (STRIP_TILES * tiles.y);
    let in_strip = tile_index % (STRIP_TILES * tiles.y);
    let width = min(STRIP_TILES, tiles.x - strip * STRIP_TILES);
    let tile = vec2(strip * STRIP_TILES + in_strip % width, in_strip / width);
    let grid = tile * INTERLEAVED_TILE + lane.xy * TILE_LAYERS
        + vec2(layer % TILE_LAYERS, layer / TILE_LAYERS);
    return surface_texel(vec2<i32>(grid), here);
}

// `surface_pixel` of a grid texel.
fn surface_texel(grid: vec2<i32>, here: ptr<function, PassPixel>) -> bool {
    let rect = view_rect();
    if !in_grid(rect, grid) {
        return false;
    }
    let local = grid_local(grid);
    let pixel = rect.origin + local;
    let texel = grid_texel(rect, grid);
    let depth = load_depth(pixel);
    if is_sky_depth(depth) {
        textureStore(ao_output, texel, vec4(1.0));
        return false;
    }
    *here = PassPixel(rect, grid, local, pixel, texel, depth);
    return true;
}
