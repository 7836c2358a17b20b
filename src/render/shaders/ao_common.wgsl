// Helpers shared by every AO shader: screen/view-space conversions and per-pixel noise.
#define_import_path bevy_ao::common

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

// Projects a view-space point; xy = UV, z = clip w (<= 0 means behind the camera).
fn project_to_uv(clip_from_view: mat4x4<f32>, position: vec3<f32>) -> vec3<f32> {
    let clip = clip_from_view * vec4(position, 1.0);
    return vec3(uv_from_ndc(clip.xy / clip.w), clip.w);
}

// True when a UV lies on screen; off-screen samples carry no information and are skipped.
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
