// Horizon-based AO. Per pixel, NUM_DIRECTIONS screen-space directions of NUM_STEPS samples each
// look for the horizon around the surface point, and an estimator turns it into visibility. The
// product's is ESTIMATOR_COSINE, the one this file reads as; the seed thesis's gl_ssao and
// horizon estimators, kept for its comparison, live in hbao_thesis.wgsl.
// - ESTIMATOR_COSINE: GTAO's slice integral (Jimenez et al. 2016): per slice through the view
//   vector the two horizon angles within the radius and the projected normal, integrated in
//   closed form with the cosine weight, the quantity the ray-traced reference defines. Under
//   THICKNESS (a constant or back-face thickness instead of solid all the way back) each
//   sample occludes only the arc between its front and back points: a visibility bitmask of 32
//   sectors per slice (Therrien, Levesque and Gilet 2023, "Screen Space Indirect Lighting with
//   Visibility Bitmask"), here each of equal cosine-weighted measure.
#import bevy_ao::pass_bindings::{
    ao_output, view, PassPixel, surface_pixel_by_layer, load_depth_tap, view_position_at,
    load_pyramid_tap, normal_from_depth, normal_from_prepass, PYRAMID_DISTANCE,
}
#ifdef THICKNESS_BACK_FACES
#import bevy_ao::pass_bindings::load_back_face_depths
#endif
#import bevy_ao::common::{
    ScreenRect, in_rect, noise_tile_values,
    shape_visibility, view_vector, temporal_shift, is_orthographic, slice_rotation,
    first_direction, rotated, slice_axis, step_pixel, PI, TAU,
}
#ifdef ESTIMATOR_GL_SSAO
#import bevy_ao::hbao_thesis::{GlSsaoParameters, gl_ssao_visibility}
#endif
#ifdef ESTIMATOR_HORIZON
#import bevy_ao::hbao_thesis::{horizon_rise, horizon_slice}
#endif

// `HbaoConstants` in constants.rs, built on the CPU per view.
struct HbaoConstants {
    // Radius in metres, and its square.
    radius: f32,
    radius_squared: f32,
    // The sine of the smallest elevation above the tangent plane that occludes (N·V bias).
    sine_bias: f32,
    // gl_ssao's normalisation of the biased sines, 1 / (1 - sine_bias).
    gl_ssao_scale: f32,
    // Exponent applied to the visibility.
    intensity: f32,
    // Pixels per metre at view depth 1 (perspective) or at any depth (orthographic).
    pixels_per_metre: f32,
    // Largest screen radius in pixels.
    max_radius_pixels: f32,
    // View depth of solid behind a sample's front (THICKNESS; the fallback under back faces).
    thickness: f32,
}

// This pass's constants (binding 4 of the shared pass layout).
@group(0) @binding(4) var<uniform> constants: HbaoConstants;


// The shaded point in view space: position, unit normal and unit vector towards the camera.
struct Surface {
    p: vec3<f32>,
    n: vec3<f32>,
    v: vec3<f32>,
}

// What one direction of a slice found.
struct Side {
    // Cosine of the horizon's angle from the view vector: the sine of its elevation above the
    // plane facing the camera. Starts at the tangent plane's.
    horizon_cos: f32,
    // The horizon estimator's falloff-weighted rises of `horizon_cos`.
    rise: f32,
    // Samples that fell inside the view (the rest carry no information).
    on_screen: f32,
    // THICKNESS: the slice's occluded sectors (see `sector_bits`).
    bits: u32,
}

// How a slice's angles map to bitmask sectors: the cosine-weighted measure from the backward
// tangent, as a fraction of the slice's whole measure.
struct SliceFrame {
    // The projected normal's angle from the view vector, its cosine and sine.
    gamma: f32,
    cos_gamma: f32,
    sin_gamma: f32,
    // The measure from the backward tangent to the view vector, cosine_arc(gamma - pi/2).
    lower: f32,
    // 1 / the slice's whole measure, cos(gamma) + gamma sin(gamma).
    inverse_total: f32,
    // +1 marching forward (angles towards the slice's `ortho` axis), -1 backward.
    sign: f32,
}

// A march in progress: what the direction found so far, and the last sample, relative to the
// surface point, while it lies inside the radius.
struct March {
    side: Side,
    inside: vec3<f32>,
    has_inside: bool,
    // THICKNESS: the view depth where the last inside sample's solid ends.
    inside_back: f32,
}

// The first of NUM_STEPS quadratically spaced steps (distance 1 + ((k + offset) / NUM_STEPS)^2
// reach) at or beyond PYRAMID_DISTANCE: the steps before it read the depth buffer.
fn near_steps(reach: f32, offset: f32) -> u32 {
    let n = f32(#{NUM_STEPS});
    let first = ceil(n * sqrt((PYRAMID_DISTANCE - 1.0) / max(reach, 1.0e-6)) - offset);
    return u32(clamp(first, 0.0, n));
}

// The local pixel a tap `distance` pixels along `direction` from the surface's pixel reads.
// Under half-resolution back faces it is a pixel of the half grid (even coordinates, at least
// one grid step away), the only pixels whose back faces the layer holds: a tap's front and
// back then lie on one line of sight.
fn tap_pixel(local: vec2<i32>, direction: vec2<f32>, distance: f32) -> vec2<i32> {
#ifdef HALF_RESOLUTION
#ifdef THICKNESS_BACK_FACES
    return local + 2 * vec2<i32>(round(max(distance, 2.0) * 0.5 * direction));
#else
    return step_pixel(local, direction, distance);
#endif
#else
    return step_pixel(local, direction, distance);
#endif
}

// Marches one screen direction from the surface point: samples at quadratically growing
// distances (denser near the point, where contact occluders are), within the radius in 3D. Under
// DEPTH_PYRAMID near samples come from the depth buffer and far ones from the pyramid, each in
// its own loop (lavapipe runs both sides of a per-sample branch; without the pyramid the far
// loop is compiled out, since even an empty second loop slowed the march by 20 % there).
fn march(
    surface: Surface,
    rect: ScreenRect,
    local: vec2<i32>,
    direction: vec2<f32>,
    radius_pixels: f32,
    offset: f32,
    tangent_cos: f32,
    frame: SliceFrame,
) -> Side {
    var state = March(Side(tangent_cos, 0.0, 0.0, 0u), vec3(0.0), false, 0.0);
    let reach = max(radius_pixels - 1.0, 0.0);
#ifdef DEPTH_PYRAMID
    let near = near_steps(reach, offset);
#else
    let near = u32(#{NUM_STEPS});
#endif
    var k = 0u;
    for (; k < near; k++) {
        let t = (f32(k) + offset) / f32(#{NUM_STEPS});
        let sample_local = tap_pixel(local, direction, 1.0 + t * t * reach);
        if !in_rect(rect, sample_local) {
            return state.side;
        }
        let tap = load_depth_tap(rect, sample_local);
#ifdef THICKNESS
        let back = back_depth(rect, sample_local, tap, step_spacing(k, offset, reach));
        visit_slab(&state, surface, frame, tap, back);
#else
        visit(&state, surface, tap);
#endif
    }
#ifdef DEPTH_PYRAMID
    for (; k < #{NUM_STEPS}; k++) {
        let t = (f32(k) + offset) / f32(#{NUM_STEPS});
        let distance = 1.0 + t * t * reach;
        let sample_local = tap_pixel(local, direction, distance);
        if !in_rect(rect, sample_local) {
            return state.side;
        }
        let tap = load_pyramid_tap(rect, sample_local, distance);
#ifdef THICKNESS
        let back = back_depth(rect, sample_local, tap, step_spacing(k, offset, reach));
        visit_slab(&state, surface, frame, tap, back);
#else
        visit(&state, surface, tap);
#endif
    }
#endif
    return state.side;
}

// One sample of a march: `tap` as `load_depth_tap` returns it.
fn visit(state: ptr<function, March>, surface: Surface, tap: vec4<f32>) {
    (*state).side.on_screen += 1.0;
    // Sky: nothing lies anywhere along that line of sight, so the sample is truly open.
    if tap.w == 0.0 {
        (*state).has_inside = false;
        return;
    }
    let radius_squared = constants.radius_squared;
    var w = tap.xyz - surface.p;
    var w_squared = dot(w, w);
    if w_squared <= 0.0 {
        return;
    }
    // Only occluders within the radius count, as for the reference's rays of that length.
    if w_squared >= radius_squared {
#ifdef ESTIMATOR_COSINE
        // The surface left the radius between the last inside sample and this one: where the
        // segment joining them (the surface, if they are close enough to be one) crosses the
        // radius is the horizon a continuous march would find. Without it a wall's horizon is
        // found up to a step short: systematically too bright.
        let inside = (*state).inside;
        let d = w - inside;
        let had_inside = (*state).has_inside;
        (*state).has_inside = false;
        if !(had_inside && dot(d, d) < radius_squared) {
            return;
        }
        w = clip_to_radius(inside, w).far;
        w_squared = radius_squared;
#else
        return;
#endif
    } else {
        (*state).inside = w;
        (*state).has_inside = true;
    }
    let w_unit = w * inverseSqrt(w_squared);
    if dot(surface.n, w_unit) < constants.sine_bias {
        return;
    }
    let c = dot(w_unit, surface.v);
    if c > (*state).side.horizon_cos {
#ifdef ESTIMATOR_HORIZON
        (*state).side.rise += horizon_rise(w_squared, radius_squared, c, (*state).side.horizon_cos);
#endif
        (*state).side.horizon_cos = c;
    }
}

// Pixels from the march's sample `k` to the next, (2 (k + offset) + 1) / NUM_STEPS^2 reach
// (the steps are quadratically spaced, see `march`; `step_spacing` in kernel.rs is its twin).
fn step_spacing(k: u32, offset: f32, reach: f32) -> f32 {
    let n = f32(#{NUM_STEPS});
    return (2.0 * (f32(k) + offset) + 1.0) / (n * n) * reach;
}

// A march cannot tell a gap between its samples narrower than about their spacing from solid:
// a sample's solid is taken to run at least this many spacings deep, else the space between two
// thin slabs of sparse samples (a prop's planks, the rest of it hidden behind them) reads as
// open. Measured, not derived (docs/benchmarks.md; twin in kernel.rs): 2 scores higher at the
// low preset but darkens the floor under a thin chair seat past the truth.
const RESOLVED_GAP_SPACINGS: f32 = 1.5;

// The view depth at which the solid seen by `tap` (as `load_depth_tap` returns it) ends: under
// back faces the farthest back face where it lies within the radius behind the visible surface
// (what lies between, a closed prop's hollow or its hidden parts, stops every ray from outside
// that reaches it), else the nearest; the constant thickness where no back face lies behind;
// never shallower than the gap the march resolves at `spacing` pixels.
fn back_depth(rect: ScreenRect, local: vec2<i32>, tap: vec4<f32>, spacing: f32) -> f32 {
    let front = -tap.z;
    var metres_per_pixel = 1.0 / constants.pixels_per_metre;
    if !is_orthographic(view.clip_from_view) {
        metres_per_pixel *= front;
    }
    let resolved = front + RESOLVED_GAP_SPACINGS * spacing * metres_per_pixel;
#ifdef THICKNESS_BACK_FACES
    let layers = load_back_face_depths(rect, local);
    // Farther than the radius, the space between is as likely open (a pole before a wall); a
    // farthest layer past half-float range (1 / z overflowed) reads 0 and leaves the nearest.
    let use_farthest = layers.y > 0.0 && layers.y - front <= constants.radius;
    let back = select(layers.x, layers.y, use_farthest);
    // None behind the surface (a single plane, an open mesh): the fallback constant.
    return max(select(front + constants.thickness, back, back >= front), resolved);
#else
    return max(front + constants.thickness, resolved);
#endif
}

// The point at view depth `depth` on the line of sight through view-space point `q`.
fn along_sight(q: vec3<f32>, depth: f32) -> vec3<f32> {
    if is_orthographic(view.clip_from_view) {
        return vec3(q.xy, -depth);
    }
    return q * (depth / -q.z);
}

// The part of the segment from `a` to `b` (relative to the surface point) inside the radius:
// its ends in xyz of `near` and `far`, `near.w` 1 where some of it is inside, else 0.
struct Clipped {
    near: vec4<f32>,
    far: vec3<f32>,
}

fn clip_to_radius(a: vec3<f32>, b: vec3<f32>) -> Clipped {
    let d = b - a;
    let d_squared = dot(d, d);
    let c = dot(a, a) - constants.radius_squared;
    if d_squared <= 0.0 {
        return Clipped(vec4(a, select(0.0, 1.0, c < 0.0)), a);
    }
    let half_b = dot(a, d);
    let discriminant = half_b * half_b - d_squared * c;
    let root = sqrt(max(discriminant, 0.0));
    let inverse_d_squared = 1.0 / d_squared;
    let enter = max((-half_b - root) * inverse_d_squared, 0.0);
    let leave = min((-half_b + root) * inverse_d_squared, 1.0);
    let inside = discriminant > 0.0 && enter < leave;
    return Clipped(vec4(a + d * enter, select(0.0, 1.0, inside)), a + d * leave);
}

// The fraction of a slice's cosine-weighted measure from its backward tangent to a direction
// marched on side `frame.sign` whose cosine from the view vector is `c`: 0 at the backward
// tangent, 1 at the forward one (directions below the tangent plane map to it), so that equal
// steps of it are sectors of equal weight.
fn slice_fraction(frame: SliceFrame, c: f32) -> f32 {
    let measure = frame.lower + frame.sign * cosine_arc(frame, c);
    return clamp(measure * frame.inverse_total, 0.0, 1.0);
}

// The sectors of 32 covering the fractions from `a` to `b` (either order), each end rounded to
// the nearest sector boundary: an arc under half a sector sets none, so the quantisation does
// not bias.
fn sector_bits(a: f32, b: f32) -> u32 {
    let first = u32(round(min(a, b) * 32.0));
    let end = u32(round(max(a, b) * 32.0));
    // WGSL takes shift amounts modulo 32: a full mask needs its own case.
    let below_end = select((1u << end) - 1u, 0xffffffffu, end >= 32u);
    let below_first = select((1u << first) - 1u, 0xffffffffu, first >= 32u);
    return below_end & ~below_first;
}

// One sample of a march under THICKNESS: the solid it sees runs from its front point to the
// point `back` deep on the same line of sight; the arc between them, where it lies inside the
// radius, is occluded (even when the front is beyond it: a thick object's back can be near).
fn visit_slab(
    state: ptr<function, March>,
    surface: Surface,
    frame: SliceFrame,
    tap: vec4<f32>,
    back: f32,
) {
    (*state).side.on_screen += 1.0;
    if tap.w == 0.0 {
        (*state).has_inside = false;
        return;
    }
    let w = tap.xyz - surface.p;
    if dot(w, w) <= 0.0 {
        return;
    }
    var solid_near = w;
    var solid_far = along_sight(tap.xyz, back) - surface.p;
    if dot(w, w) >= constants.radius_squared {
        // As for the horizon: the solid of the last inside sample continued out of the radius
        // (this sample lies in front of where that solid ends): the arc up to the crossing is
        // occluded, in place of this sample's own slab, which starts beyond the radius (one
        // occlusion per sample: lavapipe runs a branch's body whenever one lane of 8 takes it).
        let inside = (*state).inside;
        let d = w - inside;
        let continues = (*state).has_inside && dot(d, d) < constants.radius_squared
            && -tap.z <= (*state).inside_back;
        (*state).has_inside = false;
        solid_near = select(solid_near, inside, continues);
        solid_far = select(solid_far, w, continues);
    } else {
        (*state).inside = w;
        (*state).has_inside = true;
        (*state).inside_back = back;
    }
    occlude(state, surface, frame, clip_to_radius(solid_near, solid_far));
}

// Sets the sectors of a solid segment's part inside the radius, unless it lies below the
// biased tangent plane (its nearer end is its highest point seen from the surface).
fn occlude(state: ptr<function, March>, surface: Surface, frame: SliceFrame, solid: Clipped) {
    let near = solid.near.xyz;
    let inverse_near = inverseSqrt(dot(near, near));
    if solid.near.w == 0.0 || dot(surface.n, near) * inverse_near < constants.sine_bias {
        return;
    }
    let arc = sector_bits(
        slice_fraction(frame, dot(near, surface.v) * inverse_near),
        slice_fraction(frame, dot(solid.far, surface.v) * inverseSqrt(dot(solid.far, solid.far))),
    );
    (*state).side.bits |= arc;
}

// acos(c) within 7e-5 radians (FAST_ACOS_MAX_ERROR in kernel.rs, its twin and test) from a
// square root and a cubic (Abramowitz and Stegun 4.4.45), mirrored for c < 0: the bitmask maps
// two angles per sample to sectors, and the built-in's cost and error are the driver's (Mesa
// lowers it to the same form; the error of this one is bounded and tested here).
const FAST_ACOS_COEFFICIENTS = array<f32, 4>(1.5707288, -0.2121144, 0.074261, -0.0187293);

fn fast_acos(c: f32) -> f32 {
    let x = min(abs(c), 1.0);
    // Constant indices: the driver folds them to literals (a `let` copy would be a local
    // array, which lavapipe indexes through memory).
    let cubic = FAST_ACOS_COEFFICIENTS[0] + x * (FAST_ACOS_COEFFICIENTS[1]
        + x * (FAST_ACOS_COEFFICIENTS[2] + x * FAST_ACOS_COEFFICIENTS[3]));
    let r = sqrt(1.0 - x) * cubic;
    return select(r, PI - r, c < 0.0);
}

// GTAO's inner integral of the cosine-weighted arc from the view vector to the angle
// theta = frame.sign * fast_acos(c) within the slice, (cos(gamma) + 2 theta sin(gamma)
// - cos(2 theta - gamma)) / 4, with cos(2 theta - gamma) from theta's cosine c and sine and the
// slice's cos and sin of gamma: no trigonometry but the polynomial acos. Past the tangent
// plane the integral would shrink again: angles below it count as the tangent
// (cos(2 theta - gamma) is -cos(gamma) there).
fn cosine_arc(frame: SliceFrame, c_unclamped: f32) -> f32 {
    let c = clamp(c_unclamped, -1.0, 1.0);
    let angle = frame.sign * fast_acos(c);
    let theta = clamp(angle, frame.gamma - 0.5 * PI, frame.gamma + 0.5 * PI);
    let s = frame.sign * sqrt(max(1.0 - c * c, 0.0));
    let unclamped = (2.0 * c * c - 1.0) * frame.cos_gamma + 2.0 * s * c * frame.sin_gamma;
    let cos_double = select(-frame.cos_gamma, unclamped, theta == angle);
    return (frame.cos_gamma + 2.0 * theta * frame.sin_gamma - cos_double) * 0.25;
}

// `cosine_arc` at the tangent plane on the frame's side, theta = gamma + sign pi / 2.
fn tangent_arc(frame: SliceFrame) -> f32 {
    return (2.0 * frame.cos_gamma + (2.0 * frame.gamma + frame.sign * PI) * frame.sin_gamma)
        * 0.25;
}

// The horizon and cosine estimators: ceil(NUM_DIRECTIONS / 2) slices through the view vector,
// each marched in both directions. Every slice is weighted by its share of samples on screen,
// and the cosine estimator divides by the weighted unoccluded integral, so samples outside the
// view are renormalised away and an open surface is exactly 1 whatever the slices' angles.
fn slice_visibility(
    surface: Surface,
    rect: ScreenRect,
    local: vec2<i32>,
    radius_pixels: f32,
    rotation: f32,
    offset: f32,
) -> f32 {
    let slices = (#{NUM_DIRECTIONS} + 1u) / 2u;
    var occluded = 0.0;
    var unoccluded = 0.0;
    let start = first_direction(rotation, slices, false);
    var direction = start[0];
    for (var k = 0u; k < slices; k++) {
        if k > 0u {
            direction = rotated(direction, start[1]);
        }
        let ortho = slice_axis(direction, surface.v);
        let slice_normal = cross(surface.v, ortho);
        let projected = surface.n - slice_normal * dot(surface.n, slice_normal);
        let projected_length = length(projected);
        // The projected normal's angle from the view vector; its cosine and sine from the
        // projection itself (it lies in the plane of the view vector and `ortho`).
        let along_view = dot(projected, surface.v);
        let along_ortho = dot(projected, ortho);
        let gamma = atan2(along_ortho, along_view);
        let inverse_length = 1.0 / max(projected_length, 1.0e-12);
        let cos_gamma = along_view * inverse_length;
        // The tangent plane bounds each side: angle gamma +- pi/2 from the view vector, whose
        // cosines are -sin(gamma) forward and sin(gamma) backward.
        let tangent_sin = along_ortho * inverse_length;
        let total = cos_gamma + gamma * tangent_sin;
        // `lower` is the backward side's tangent arc: computed with the sign set to backward.
        var frame = SliceFrame(gamma, cos_gamma, tangent_sin, 0.0, 1.0 / max(total, 1.0e-6), -1.0);
        frame.lower = tangent_arc(frame);
        frame.sign = 1.0;
        let forward =
            march(surface, rect, local, direction, radius_pixels, offset, -tangent_sin, frame);
        var backward_frame = frame;
        backward_frame.sign = -1.0;
        let backward = march(
            surface,
            rect,
            local,
            -direction,
            radius_pixels,
            offset,
            tangent_sin,
            backward_frame,
        );
#ifdef ESTIMATOR_HORIZON
        let slice = horizon_slice(
            vec2(forward.rise, forward.on_screen),
            vec2(backward.rise, backward.on_screen),
        );
        occluded += slice.x;
        unoccluded += slice.y;
#else
        let weight = projected_length * (forward.on_screen + backward.on_screen)
            / f32(2u * #{NUM_STEPS});
#ifdef THICKNESS
        let sectors = f32(countOneBits(forward.bits | backward.bits));
        occluded += weight * total * sectors / 32.0;
        unoccluded += weight * total;
#else
        // Occluded arcs: from the horizon down to the tangent, zero where nothing rose.
        var arcs = 0.0;
        if forward.horizon_cos > -tangent_sin {
            arcs += tangent_arc(frame) - cosine_arc(frame, forward.horizon_cos);
        }
        if backward.horizon_cos > tangent_sin {
            arcs += tangent_arc(backward_frame) - cosine_arc(backward_frame, backward.horizon_cos);
        }
        occluded += weight * max(arcs, 0.0);
        unoccluded += weight * total;
#endif
#endif
    }
    if unoccluded <= 0.0 {
        return 1.0;
    }
    return clamp(1.0 - occluded / unoccluded, 0.0, 1.0);
}

@compute @workgroup_size(8, 8, 1)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_id) lane: vec3<u32>,
) {
    var here: PassPixel;
    if !surface_pixel_by_layer(group, groups, lane, &here) {
        return;
    }
    let rect = here.rect;
    let local = here.local;
    let pixel = here.pixel;
    let texel = here.texel;
    let p = view_position_at(rect, local, here.depth);
#ifdef NORMALS_FROM_PREPASS
    let n = normal_from_prepass(pixel, p);
#else
    let n = normal_from_depth(rect, local, p);
#endif
    let surface = Surface(p, n, view_vector(view.clip_from_view, p));

    // World radius to pixels: divided by depth under perspective, constant under orthographic.
    var radius_pixels = constants.radius * constants.pixels_per_metre;
    if !is_orthographic(view.clip_from_view) {
#ifdef ESTIMATOR_GL_SSAO
        radius_pixels /= -p.z;
#else
        // The sphere of the radius reaches closer to the camera than the point itself, where it
        // looks larger: march far enough to see all of it (up to twice the point's footprint).
        radius_pixels /= max(-p.z - constants.radius, -0.5 * p.z);
#endif
    }
    radius_pixels = min(radius_pixels, constants.max_radius_pixels);
    // Less than a pixel: nothing to sample but the pixel itself.
    if radius_pixels < 1.0 {
        textureStore(ao_output, texel, vec4(1.0));
        return;
    }
    // Rotations stratified over the 4x4 tile (the box blur averages all 16); offsets hashed.
    let shift = temporal_shift(view.frame_count);
    let tile = vec2<u32>(here.grid);
    let rotation = slice_rotation(tile, shift.x);
    let offset = fract(noise_tile_values(tile, 0u).y + shift.y);
#ifdef ESTIMATOR_GL_SSAO
    let parameters =
        GlSsaoParameters(constants.radius_squared, constants.sine_bias, constants.gl_ssao_scale);
    let visibility =
        gl_ssao_visibility(p, n, rect, local, radius_pixels, rotation, offset, parameters);
#else
    let visibility = slice_visibility(surface, rect, local, radius_pixels, rotation, offset);
#endif
    textureStore(ao_output, texel, vec4(shape_visibility(visibility, constants.intensity)));
}
