// Temporal accumulation (`AoTemporal`): each texel of the AO's grid finds where its surface was
// last frame with Bevy's motion vectors, reads the history there (bilinear, tap by tap only
// where the history saw the same surface), clamps it to this frame's 3x3 neighbourhood and
// blends this frame's AO into it with weight 1 / frames, up to `max_frames`. Writes the blend
// as this frame's AO and, packed with its frame count and view depth, as the next history.
#import bevy_ao::pass_bindings::{
    ao_output, view, view_rect, in_grid, grid_local, grid_texel, load_input, view_position_at,
    normal_from_depth, PassPixel, surface_pixel,
}
#import bevy_ao::common::{ScreenRect, uv_from_ndc, view_position_of}
#import bevy_ao::history::{History, pack_history, unpack_history}
#ifdef WEIGHTED_SLICES
#import bevy_ao::common::{
    view_vector, temporal_shift, slice_rotation, first_direction, rotated, slice_axis,
    slice_measure,
}
#endif

// `TemporalConstants` in constants.rs, built on the CPU per view and frame.
struct TemporalConstants {
    // A view-space point of this frame in last frame's view space (a static world).
    previous_view_from_view: mat4x4<f32>,
    // The most frames the history averages.
    max_frames: f32,
    // 0 on a camera's first frame and after a cut: every texel starts over.
    history_valid: u32,
    // How far the history may lie outside this frame's 3x3 neighbourhood.
    clamp_margin: f32,
    // The largest distance from the surface's plane, over view depth, of a kept history tap.
    plane_tolerance: f32,
}

@group(0) @binding(4) var<uniform> constants: TemporalConstants;
// Bevy's motion-vector prepass (Rg16Float, this frame's UV minus last frame's; multisampled
// under MSAA, sample 0 read as for depth).
#ifdef MULTISAMPLED_DEPTH
@group(0) @binding(8) var motion_vectors: texture_multisampled_2d<f32>;
#else
@group(0) @binding(8) var motion_vectors: texture_2d<f32>;
#endif
// Last frame's history and this frame's (`HISTORY_FORMAT` in plan.rs), on the AO's grid.
@group(0) @binding(9) var history_in: texture_2d<u32>;
@group(0) @binding(10) var history_out: texture_storage_2d<r32uint, write>;

// The visibility a blend stores: `result` on the history's 12-bit grid, rounded to nearest,
// except where that stores `kept` again while this frame lies more than half a step from it:
// then one step towards this frame. Rounding alone stalls up to max_frames / 2 steps short of
// a steady input (the blend's move rounds to nothing), so a lost shadow stayed 0.002 deep.
fn stored_visibility(result: f32, kept: f32, current: f32) -> f32 {
    let stored = round(clamp(result, 0.0, 1.0) * 4095.0);
    let towards = clamp(current, 0.0, 1.0) * 4095.0 - stored;
    if stored == round(clamp(kept, 0.0, 1.0) * 4095.0) && abs(towards) > 0.5 {
        return (stored + sign(towards)) / 4095.0;
    }
    return stored / 4095.0;
}

// Where the motion vectors and the camera's own motion disagree by more than this many pixels,
// the surface moved (an object's motion): its history is matched by view depth instead.
const MOVING_PIXELS: f32 = 1.0;
// A moving surface's history is kept where its depth is within this fraction of the current
// depth: its previous pose is unknown, and one frame moves it little in depth.
const MOVING_DEPTH_TOLERANCE: f32 = 0.05;

// The history around a point of last frame's grid, `grid` in texels (centres at integers): the
// bilinear blend of the four texels around it that saw this texel's surface. Static surfaces:
// on the plane through `previous` (this texel's point in last frame's view space, the camera's
// motion undone) with normal `normal`; a `moving` surface: within MOVING_DEPTH_TOLERANCE of
// `depth`, its current view depth. frames 0 where no tap did.
fn reprojected_history(
    rect: ScreenRect,
    grid: vec2<f32>,
    previous: vec3<f32>,
    normal: vec3<f32>,
    moving: bool,
    depth: f32,
) -> History {
    let base = vec2<i32>(floor(grid));
    let f = grid - vec2<f32>(base);
    var ao = 0.0;
    var frames = 0.0;
    var weight = 0.0;
    let tolerance = constants.plane_tolerance * -previous.z;
    for (var i = 0; i < 4; i++) {
        let tap = base + vec2(i & 1, i >> 1u);
        let bilinear = select(1.0 - f.x, f.x, (i & 1) == 1) * select(1.0 - f.y, f.y, i >= 2);
        if bilinear <= 0.0 || !in_grid(rect, tap) {
            continue;
        }
        let h = unpack_history(textureLoad(history_in, grid_texel(rect, tap), 0).r);
        if h.frames == 0u {
            continue;
        }
        // Where the tap's surface was, in last frame's view space (the projection has not
        // changed: that would be a cut).
        let seen = view_position_of(rect, vec2<f32>(grid_local(tap)), h.depth);
        let same_plane = abs(dot(normal, seen - previous)) <= tolerance;
        let same_depth = abs(h.depth - depth) <= MOVING_DEPTH_TOLERANCE * depth;
        if !select(same_plane, same_depth, moving) {
            continue;
        }
        ao += bilinear * h.ao;
        frames += bilinear * f32(h.frames);
        weight += bilinear;
    }
    if weight <= 0.0 {
        return History(1.0, 0u, 0.0);
    }
    // A partly rejected footprint keeps its surviving taps' mean and their mean frame count,
    // rounded (a division that lands just below a whole count must not lose a frame).
    return History(ao / weight, u32(round(frames / weight)), 0.0);
}

// The local position (a pixel's centre at its integer coordinates) at which the view projects
// a view-space point (the projection has not changed since last frame: that would be a cut).
fn local_of(rect: ScreenRect, position: vec3<f32>) -> vec2<f32> {
    let clip = view.clip_from_view * vec4(position, 1.0);
    return uv_from_ndc(clip.xy / clip.w) * rect.size - 0.5;
}

// The point of the AO's grid at a local position (texel g takes local pixel 2g at half
// resolution, `grid_local`).
fn grid_point(local: vec2<f32>) -> vec2<f32> {
#ifdef HALF_RESOLUTION
    return local * 0.5;
#else
    return local;
#endif
}

// This frame's AO's smallest and largest value over the 3x3 texels around `grid`.
fn neighbourhood(rect: ScreenRect, grid: vec2<i32>) -> vec2<f32> {
    var range = vec2(1.0, 0.0);
    for (var y = -1; y <= 1; y++) {
        for (var x = -1; x <= 1; x++) {
            let texel = grid + vec2(x, y);
            if in_grid(rect, texel) {
                let ao = load_input(grid_texel(rect, texel)).r;
                range = vec2(min(range.x, ao), max(range.y, ao));
            }
        }
    }
    return range;
}

#ifdef WEIGHTED_SLICES
// This frame's weight in the history: the mean `slice_measure` of the WEIGHTED_SLICES slices
// the unblurred cosine HBAO pass marched at this texel (mean 1 over frames). That pass weights
// its own slices so; a frame of one slice cannot, so without this a history of such frames is
// the plain mean of its slices, not the cosine-weighted one. The pass also weights a slice by
// its share of steps on screen; here every step counts (only borders differ).
fn frame_weight(grid: vec2<i32>, p: vec3<f32>, n: vec3<f32>) -> f32 {
    let v = view_vector(view.clip_from_view, p);
    let start = first_direction(
        slice_rotation(vec2<u32>(grid), temporal_shift(view.frame_count).x),
        #{WEIGHTED_SLICES}u,
        false,
    );
    var direction = start[0];
    var sum = 0.0;
    for (var k = 0u; k < #{WEIGHTED_SLICES}u; k++) {
        if k > 0u {
            direction = rotated(direction, start[1]);
        }
        sum += slice_measure(n, v, slice_axis(direction, v));
    }
    return sum / f32(#{WEIGHTED_SLICES}u);
}
#endif

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var here: PassPixel;
    if !surface_pixel(id, &here) {
        // Sky (stored as unoccluded by `surface_pixel`) holds no history.
        let rect = view_rect();
        let grid = vec2<i32>(id.xy);
        if in_grid(rect, grid) {
            textureStore(history_out, grid_texel(rect, grid), vec4(0u));
        }
        return;
    }
    let rect = here.rect;
    let local = here.local;
    let pixel = here.pixel;
    let texel = here.texel;
    let current = load_input(texel).r;
    let p = view_position_at(rect, local, here.depth);
    var history = History(1.0, 0u, 0.0);
    var weight = 1.0;
    if constants.history_valid != 0u {
        // Last frame's local position of this pixel's surface (motion vectors are UV offsets;
        // a pixel's centre is at its integer coordinates).
        let motion = textureLoad(motion_vectors, pixel, 0).xy;
        let uv = (vec2<f32>(local) + 0.5) / rect.size - motion;
        let previous_local = uv * rect.size - 0.5;
        let previous = (constants.previous_view_from_view * vec4(p, 1.0)).xyz;
        let n = normal_from_depth(rect, local, p);
        let previous_normal = (constants.previous_view_from_view * vec4(n, 0.0)).xyz;
#ifdef WEIGHTED_SLICES
        weight = frame_weight(here.grid, p, n);
#endif
        // Where a static surface at this point was: the camera's motion alone.
        let moving = distance(local_of(rect, previous), previous_local) > MOVING_PIXELS;
        history = reprojected_history(
            rect,
            grid_point(previous_local),
            previous,
            previous_normal,
            moving,
            -p.z,
        );
    }
    var result = current;
    var frames = 1u;
    var stored = current;
    if history.frames > 0u {
        let range = neighbourhood(rect, here.grid);
        let kept = clamp(
            history.ao,
            range.x - constants.clamp_margin,
            range.y + constants.clamp_margin,
        );
        frames = min(history.frames + 1u, u32(constants.max_frames));
        // `history_blend` in kernel.rs: the earlier frames weigh their mean, 1; a history of
        // one frame (max_frames 1) keeps none of them.
        let blend = select(weight / (f32(frames - 1u) + weight), 1.0, frames <= 1u);
        result = mix(kept, current, blend);
        stored = stored_visibility(result, kept, current);
    }
    textureStore(ao_output, texel, vec4(result));
    textureStore(history_out, texel, vec4(pack_history(History(stored, frames, -p.z))));
}
