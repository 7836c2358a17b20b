// Helpers shared by every AO shader: screen/view-space conversions, normals, per-pixel noise
// and the final shaping of visibility.
#define_import_path bevy_ao::common

const PI: f32 = 3.14159265359;
const TAU: f32 = 6.28318530718;

// Normalized device coordinates to texture UV.
fn uv_from_ndc(ndc: vec2<f32>) -> vec2<f32> {
    return vec2(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
}

// True for the reversed-Z far plane (sky, cleared depth): nothing was drawn there.
fn is_sky_depth(depth: f32) -> bool {
    return depth <= 0.0;
}

// Positive linear view depth of a depth-buffer value, from the projection's depth row alone:
// Bevy's perspective maps view depth z to P32 / z - P22 (reversed, finite or infinite far),
// its orthographic projection to P32 - P22 z. A divide at most, where inverting the whole
// projection per tap costs sixteen multiplies and a divide more (every pass reads depth here).
fn linear_depth_from_buffer(clip_from_view: mat4x4<f32>, depth: f32) -> f32 {
    let p22 = clip_from_view[2][2];
    let p32 = clip_from_view[3][2];
    if is_orthographic(clip_from_view) {
        return (p32 - depth) / p22;
    }
    return p32 / (depth + p22);
}

// The view's rectangle inside the target-sized prepass and AO textures. Pixels called `local`
// count from the rectangle's corner; texture loads and stores use `origin + local`. It carries
// the inverse of Bevy's projections folded per view (no skew; the third column's x and y carry
// TAA's jitter under perspective, the fourth column's under orthographic): a local pixel's view
// xy at linear depth z is (local * unproject_scale + unproject_bias) * z under perspective and
// without the z under orthographic, one multiply-add per tap (see `view_position_of`).
struct ScreenRect {
    origin: vec2<i32>,
    size: vec2<f32>,
    unproject_scale: vec2<f32>,
    unproject_bias: vec2<f32>,
    // 1 under perspective, 0 under orthographic (a constant in a specialized AO pass).
    perspective: f32,
}

// The rectangle of a view from `View::viewport` (x, y, width, height in physical pixels) and
// its projection.
fn screen_rect(viewport: vec4<f32>, clip_from_view: mat4x4<f32>) -> ScreenRect {
    let size = viewport.zw;
    let scale = vec2(clip_from_view[0][0], clip_from_view[1][1]);
    let orthographic = is_orthographic(clip_from_view);
    // ndc = (2 (local + 0.5) / size.x - 1, 1 - 2 (local + 0.5) / size.y); xy = (ndc + shift) / scale
    // under perspective (times z), (ndc - shift) / scale under orthographic.
    let shift = select(
        vec2(clip_from_view[2][0], clip_from_view[2][1]),
        -vec2(clip_from_view[3][0], clip_from_view[3][1]),
        orthographic,
    );
    let unproject_scale = vec2(2.0, -2.0) / (size * scale);
    let unproject_bias = (vec2(1.0 / size.x - 1.0, 1.0 - 1.0 / size.y) + shift) / scale;
    return ScreenRect(
        vec2<i32>(viewport.xy),
        size,
        unproject_scale,
        unproject_bias,
        select(1.0, 0.0, orthographic),
    );
}

// View-space position at positive linear view depth `z` on the line of sight through the point
// `local` (in pixels from the view's corner; a pixel's centre is at its integer coordinates).
fn view_position_of(rect: ScreenRect, local: vec2<f32>, z: f32) -> vec3<f32> {
    let along_sight = mix(1.0, z, rect.perspective);
    return vec3((local * rect.unproject_scale + rect.unproject_bias) * along_sight, -z);
}

// True when a local pixel lies inside the view.
fn in_rect(rect: ScreenRect, local: vec2<i32>) -> bool {
    return all(local >= vec2(0)) && all(local < vec2<i32>(rect.size));
}

// Unit vector from a view-space point towards the camera: along -position under perspective,
// +z under orthographic projection.
fn view_vector(clip_from_view: mat4x4<f32>, position: vec3<f32>) -> vec3<f32> {
    if is_orthographic(clip_from_view) {
        return vec3(0.0, 0.0, 1.0);
    }
    return normalize(-position);
}

// An orthonormal frame whose z is `normal`, turned about `normal` by `rotation` full turns
// (0..1), from a tangent that depends only on the normal.
fn tangent_frame(normal: vec3<f32>, rotation: f32) -> mat3x3<f32> {
    let helper = select(vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0), abs(normal.x) > 0.9);
    let tangent0 = normalize(helper - normal * dot(helper, normal));
    let bitangent0 = cross(normal, tangent0);
    let angle = 6.28318530718 * rotation;
    let tangent = tangent0 * cos(angle) + bitangent0 * sin(angle);
    return mat3x3(tangent, cross(normal, tangent), normal);
}

// True for an orthographic projection (Bevy's convention: clip_from_view[3][3] == 1). The AO
// passes are specialized on it (PROJECTION_ORTHOGRAPHIC or PROJECTION_PERSPECTIVE), so their
// every depth read compiles one side only: lavapipe runs both sides of a branch.
fn is_orthographic(clip_from_view: mat4x4<f32>) -> bool {
#ifdef PROJECTION_ORTHOGRAPHIC
    return true;
#else ifdef PROJECTION_PERSPECTIVE
    return false;
#else
    return clip_from_view[3][3] == 1.0;
#endif
}

// Projects a view-space point; xy = UV, z = clip w (<= 0 means behind the camera).
fn project_to_uv(clip_from_view: mat4x4<f32>, position: vec3<f32>) -> vec3<f32> {
    // The entries of Bevy's projections that are not zero (as `view_position_from_linear_depth`
    // assumes): a third of the full matrix product.
    let m = clip_from_view;
    let clip_xy = vec2(m[0][0], m[1][1]) * position.xy + vec2(m[2][0], m[2][1]) * position.z
        + vec2(m[3][0], m[3][1]);
    let w = m[2][3] * position.z + m[3][3];
    return vec3(uv_from_ndc(clip_xy / w), w);
}

// True when a UV lies inside the view; samples outside carry no information and are skipped.
fn uv_on_screen(uv: vec2<f32>) -> bool {
    return all(uv >= vec2(0.0)) && all(uv < vec2(1.0));
}

// PCG hash (Jarzynski & Olano 2020): a well-mixed 32-bit value from a 32-bit input.
fn pcg_hash(input: u32) -> u32 {
    let state = input * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// A uniform value in [0, 1) from a hash.
fn unit_float(hash: u32) -> f32 {
    return f32(hash >> 8u) / 16777216.0;
}

// Index 0..15 of a pixel inside the 4x4 noise tile; the box blur averages exactly one tile.
fn noise_tile_index(pixel: vec2<u32>) -> u32 {
    return (pixel.y & 3u) * 4u + (pixel.x & 3u);
}

// A rotation in [0, 1), one of 16 evenly spaced strata per 4x4 tile (a Bayer ordering, so
// neighbours differ most): the box blur averages every rotation exactly once. The 4x4 Bayer
// matrix from its bits, the bit-reversed interleave of x ^ y and y (`bayer_4x4` in kernel.rs):
// lavapipe indexes a local array per lane through memory.
fn noise_tile_rotation(pixel: vec2<u32>) -> f32 {
    let v = pixel.x ^ pixel.y;
    let bayer = ((v & 1u) << 3u) | ((pixel.y & 1u) << 2u) | (v & 2u) | ((pixel.y >> 1u) & 1u);
    return (f32(bayer) + 0.5) / 16.0;
}

// The noise's shift this frame: zero without TEMPORAL_HISTORY, a fixed pattern, as the blurs and
// the CPU twins expect, and as TAA needs: a pattern that moved every frame would be blurred into
// patches wider than TAA's 3x3 clamp, which passes them on as flicker. Under TEMPORAL_HISTORY
// frame n of the history's cycle of HISTORY_FRAMES (`history_stratum` in kernel.rs is the CPU
// twin): x turns the rotation by the base-2 radical inverse of n, so each pixel's own frames
// spread over the whole half circle and a still pixel averages them, plus
// (n + 1/2) / (16 HISTORY_FRAMES) less the tile's 1/32, so a tile's 16 pixels over a cycle take
// 16 HISTORY_FRAMES distinct angles; y, Sobol's second dimension, moves the step offsets, so 2^k
// frames sample 2^k distinct distances per step.
fn temporal_shift(frame_count: u32) -> vec2<f32> {
#ifdef TEMPORAL_HISTORY
    let n = frame_count % #{HISTORY_FRAMES}u;
    let fine = (f32(n) + 0.5) / (16.0 * f32(#{HISTORY_FRAMES}u)) - 0.5 / 16.0;
    return vec2(radical_inverse(n) + fine, sobol_second(n));
#else
    return vec2(0.0);
#endif
}

// A pixel's slice rotation this frame (a fraction of the span between two slices): its 4x4
// tile's stratum turned by `shift`, the x of the frame's `temporal_shift`. The HBAO pass
// marches these slices; the temporal pass weighs the frame by them.
fn slice_rotation(tile: vec2<u32>, shift: f32) -> f32 {
    return fract(noise_tile_rotation(tile) + shift);
}

// The first of `count` screen directions spread over a half (slices) or the full circle, at
// `rotation` of the span between two, and the turn from one to the next as its cosine and
// sine: later directions rotate the vector rather than call cos and sin again.
fn first_direction(rotation: f32, count: u32, full_circle: bool) -> mat2x2<f32> {
    let span = select(PI, TAU, full_circle) / f32(count);
    let angle = span * rotation;
    return mat2x2(vec2(cos(angle), sin(angle)), vec2(cos(span), sin(span)));
}

// `direction` turned by the angle whose cosine and sine are `turn`.
fn rotated(direction: vec2<f32>, turn: vec2<f32>) -> vec2<f32> {
    return vec2(
        direction.x * turn.x - direction.y * turn.y,
        direction.x * turn.y + direction.y * turn.x,
    );
}

// The local pixel `distance` pixels from the centre pixel along a unit screen direction.
fn step_pixel(local: vec2<i32>, direction: vec2<f32>, distance: f32) -> vec2<i32> {
    return local + vec2<i32>(round(distance * direction));
}

// The view-space unit vector of a slice through the view vector `v` along the screen
// `direction`, perpendicular to `v`.
fn slice_axis(direction: vec2<f32>, v: vec3<f32>) -> vec3<f32> {
    // Pixel rows grow downwards, view-space y upwards.
    let axis_in_view = vec3(direction.x, -direction.y, 0.0);
    return normalize(axis_in_view - v * dot(axis_in_view, v));
}

// A slice's share of the cosine-weighted hemisphere about the normal `n` (`slice_measure` in
// kernel.rs is the CPU twin): the cosine estimator's slice weight, the projected normal's
// length times the slice's integral cos(gamma) + gamma sin(gamma), which is
// n.v + (n.o) atan2(n.o, n.v) for the slice's axis `ortho`. Its mean over slice angles is
// exactly 1 for every normal, so frames of a few slices each can be weighted as one pass.
fn slice_measure(n: vec3<f32>, v: vec3<f32>, ortho: vec3<f32>) -> f32 {
    let along_view = dot(n, v);
    let along_ortho = dot(n, ortho);
    return along_view + along_ortho * atan2(along_ortho, along_view);
}

// The base-2 radical inverse of n in [0, 1) (van der Corput), to 24 bits.
fn radical_inverse(n: u32) -> f32 {
    return f32(reverseBits(n) >> 8u) / 16777216.0;
}

// Sobol's second dimension of index n in [0, 1), to 24 bits: direction numbers v_1 = 1/2 and
// v_{k+1} = v_k xor v_k / 2 (the upper-triangular Pascal matrix mod 2).
fn sobol_second(n: u32) -> f32 {
    var direction = 1u << 31u;
    var bits = 0u;
    for (var i = n; i != 0u; i >>= 1u) {
        if (i & 1u) != 0u {
            bits ^= direction;
        }
        direction ^= direction >> 1u;
    }
    return f32(bits >> 8u) / 16777216.0;
}

// A hash salt that changes every frame under TEMPORAL_HISTORY (cycling with the history), 0
// otherwise.
fn temporal_salt(frame_count: u32) -> u32 {
#ifdef TEMPORAL_HISTORY
    return (frame_count % #{HISTORY_FRAMES}u) * 16u;
#else
    return 0u;
#endif
}

// Three uniform values in [0, 1) that repeat every 4x4 pixels (for one `salt`).
fn noise_tile_values(pixel: vec2<u32>, salt: u32) -> vec3<f32> {
    let h = pcg_hash(noise_tile_index(pixel) + salt + 0x9e3779b9u);
    return vec3(unit_float(h), unit_float(pcg_hash(h)), unit_float(pcg_hash(h ^ 0x85ebca6bu)));
}

// A unit vector, uniform on the sphere, that repeats every 4x4 pixels (for one `salt`).
fn noise_tile_direction(pixel: vec2<u32>, salt: u32) -> vec3<f32> {
    let r = noise_tile_values(pixel, salt);
    let z = r.x * 2.0 - 1.0;
    let phi = r.y * 6.28318530718;
    let s = sqrt(max(0.0, 1.0 - z * z));
    return vec3(s * cos(phi), s * sin(phi), z);
}

// True for NaN and infinities, by their exponent bits: a `v != v` test may be folded away.
fn is_non_finite(value: f32) -> bool {
    return (bitcast<u32>(value) & 0x7f800000u) == 0x7f800000u;
}

// Final shaping shared by all algorithms: exponent, kept finite and in [0, 1]. With
// FLAG_NON_FINITE (`AoShaderChecks`) a non-finite visibility is written as -1 instead, where a
// clamp would hide it as a plausible 0 or 1.
fn shape_visibility(visibility: f32, intensity: f32) -> f32 {
#ifdef FLAG_NON_FINITE
    if is_non_finite(visibility) {
        return -1.0;
    }
#endif
    let v = clamp(visibility, 0.0, 1.0);
    // pow(0, 0) is undefined in WGSL; intensity 0 means "no AO".
    if intensity <= 0.0 {
        return 1.0;
    }
    return clamp(pow(max(v, 1.0e-6), intensity), 0.0, 1.0);
}
