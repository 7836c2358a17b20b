// Helpers shared by every AO shader: parameters, screen/view-space conversions, normals and
// per-pixel noise.
#define_import_path bevy_ao::common

// Parameters of every AO and blur pass of a view; layout matches `AoParams` in prepare.rs.
struct AoParams {
    // xyz: kernel point (SSAO: unit ball; SSAO+: unit hemisphere around +z); w unused.
    kernel: array<vec4<f32>, 256>,
    // World-space radius of the algorithm.
    radius: f32,
    // SSAO/SSAO+: depth bias in world units; HBAO: angle bias.
    bias: f32,
    // Exponent applied to the final visibility.
    intensity: f32,
    // HBAO: largest screen radius as a fraction of the view height.
    max_screen_radius: f32,
    // Bilateral blur: depth sharpness per world unit.
    blur_sharpness: f32,
    // Bilateral blur: half-width in pixels.
    blur_radius: u32,
}

// Texture UV (0,0 top-left) to normalized device coordinates (y up).
fn ndc_from_uv(uv: vec2<f32>) -> vec2<f32> {
    return vec2(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
}

// Normalized device coordinates to texture UV.
fn uv_from_ndc(ndc: vec2<f32>) -> vec2<f32> {
    return vec2(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
}

// True for the reversed-Z far plane (sky, cleared depth): nothing was drawn there.
fn is_sky_depth(depth: f32) -> bool {
    return depth <= 0.0;
}

// View-space position of a pixel from its UV and depth-buffer value; works for any projection.
fn view_position_from_depth(view_from_clip: mat4x4<f32>, uv: vec2<f32>, depth: f32) -> vec3<f32> {
    let view_h = view_from_clip * vec4(ndc_from_uv(uv), depth, 1.0);
    return view_h.xyz / view_h.w;
}

// View-space z (negative in front of the camera) of a depth-buffer value at a given UV.
fn view_z_from_depth(view_from_clip: mat4x4<f32>, uv: vec2<f32>, depth: f32) -> f32 {
    return view_position_from_depth(view_from_clip, uv, depth).z;
}

// The view's rectangle inside the target-sized prepass and AO textures. Pixels called `local`
// count from the rectangle's corner; texture loads and stores use `origin + local`.
struct ScreenRect {
    origin: vec2<i32>,
    size: vec2<f32>,
}

// The rectangle of a view from `View::viewport` (x, y, width, height in physical pixels).
fn screen_rect(viewport: vec4<f32>) -> ScreenRect {
    return ScreenRect(vec2<i32>(viewport.xy), viewport.zw);
}

// True when a local pixel lies inside the view.
fn in_rect(rect: ScreenRect, local: vec2<i32>) -> bool {
    return all(local >= vec2(0)) && all(local < vec2<i32>(rect.size));
}

// UV (0..1 across the view) of a local pixel's centre.
fn uv_of(rect: ScreenRect, local: vec2<i32>) -> vec2<f32> {
    return (vec2<f32>(local) + 0.5) / rect.size;
}

// View-space position of a local pixel's centre, read from a depth texture.
fn load_view_position(
    depth_texture: texture_depth_2d,
    view_from_clip: mat4x4<f32>,
    rect: ScreenRect,
    local: vec2<i32>,
) -> vec3<f32> {
    let depth = textureLoad(depth_texture, rect.origin + local, 0);
    return view_position_from_depth(view_from_clip, uv_of(rect, local), depth);
}

// Positive linear view depth of a depth-buffer value (0 for sky is never passed here).
fn linear_depth(view_from_clip: mat4x4<f32>, uv: vec2<f32>, depth: f32) -> f32 {
    return -view_z_from_depth(view_from_clip, uv, depth);
}

// Surface normal from neighbouring depths (gl_ssao's ReconstructNormal): per axis, the
// smaller of the two one-sided differences, so silhouettes do not tilt the normal. Faces the
// camera. `center` is the local pixel's own view-space position.
fn normal_from_depth(
    depth_texture: texture_depth_2d,
    view_from_clip: mat4x4<f32>,
    rect: ScreenRect,
    local: vec2<i32>,
    center: vec3<f32>,
) -> vec3<f32> {
    let last = vec2<i32>(rect.size) - 1;
    let right = load_view_position(depth_texture, view_from_clip, rect, min(local + vec2(1, 0), last));
    let left = load_view_position(depth_texture, view_from_clip, rect, max(local - vec2(1, 0), vec2(0)));
    let down = load_view_position(depth_texture, view_from_clip, rect, min(local + vec2(0, 1), last));
    let up = load_view_position(depth_texture, view_from_clip, rect, max(local - vec2(0, 1), vec2(0)));
    let dx = shorter_difference(right - center, center - left);
    let dy = shorter_difference(down - center, center - up);
    var n = normalize(cross(dx, dy));
    if any(n != n) {
        // Degenerate neighbourhood (one-pixel features, sky all around): face the camera.
        return normalize(-center);
    }
    if dot(n, center) > 0.0 {
        n = -n;
    }
    return n;
}

// The shorter of two difference vectors; an infinite one (sky neighbour) never wins.
fn shorter_difference(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    let a_ok = all(abs(a) < vec3(1.0e30));
    let b_ok = all(abs(b) < vec3(1.0e30));
    if a_ok && (!b_ok || dot(a, a) < dot(b, b)) {
        return a;
    }
    return b;
}

// View-space normal from Bevy's normal prepass (world normal stored as n * 0.5 + 0.5).
fn normal_from_prepass(
    normal_texture: texture_2d<f32>,
    view_from_world: mat4x4<f32>,
    pixel: vec2<i32>,
) -> vec3<f32> {
    let world_normal = textureLoad(normal_texture, pixel, 0).xyz * 2.0 - 1.0;
    return normalize((view_from_world * vec4(world_normal, 0.0)).xyz);
}

// An orthonormal frame whose z is `normal`, its rotation about `normal` set by `random`
// (Gram-Schmidt, as in LearnOpenGL's SSAO).
fn tangent_frame(normal: vec3<f32>, random: vec3<f32>) -> mat3x3<f32> {
    var tangent = random - normal * dot(random, normal);
    if dot(tangent, tangent) < 1.0e-6 {
        tangent = select(vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0), abs(normal.x) > 0.9);
        tangent = tangent - normal * dot(tangent, normal);
    }
    tangent = normalize(tangent);
    return mat3x3(tangent, cross(normal, tangent), normal);
}

// Pixels per world unit at view depth 1 (perspective) or at any depth (orthographic).
fn pixels_per_unit(clip_from_view: mat4x4<f32>, height: f32) -> f32 {
    return 0.5 * height * clip_from_view[1][1];
}

// True for an orthographic projection (Bevy's convention: clip_from_view[3][3] == 1).
fn is_orthographic(clip_from_view: mat4x4<f32>) -> bool {
    return clip_from_view[3][3] == 1.0;
}

// Projects a view-space point; xy = UV, z = clip w (<= 0 means behind the camera).
fn project_to_uv(clip_from_view: mat4x4<f32>, position: vec3<f32>) -> vec3<f32> {
    let clip = clip_from_view * vec4(position, 1.0);
    return vec3(uv_from_ndc(clip.xy / clip.w), clip.w);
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

// Three uniform values in [0, 1) that repeat every 4x4 pixels.
fn noise_tile_values(pixel: vec2<u32>) -> vec3<f32> {
    let h = pcg_hash(noise_tile_index(pixel) + 0x9e3779b9u);
    return vec3(unit_float(h), unit_float(pcg_hash(h)), unit_float(pcg_hash(h ^ 0x85ebca6bu)));
}

// A unit vector, uniform on the sphere, that repeats every 4x4 pixels.
fn noise_tile_direction(pixel: vec2<u32>) -> vec3<f32> {
    let r = noise_tile_values(pixel);
    let z = r.x * 2.0 - 1.0;
    let phi = r.y * 6.28318530718;
    let s = sqrt(max(0.0, 1.0 - z * z));
    return vec3(s * cos(phi), s * sin(phi), z);
}

// Final shaping shared by all algorithms: exponent, kept finite and in [0, 1].
fn shape_visibility(visibility: f32, intensity: f32) -> f32 {
    let v = clamp(visibility, 0.0, 1.0);
    // pow(0, 0) is undefined in WGSL; intensity 0 means "no AO".
    if intensity <= 0.0 {
        return 1.0;
    }
    return clamp(pow(max(v, 1.0e-6), intensity), 0.0, 1.0);
}
