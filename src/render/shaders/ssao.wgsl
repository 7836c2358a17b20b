// Kernel SSAO. Default: full-sphere SSAO (Crytek 2007; seed thesis, listing 1), the fraction of
// kernel points around the surface point that lie behind the depth buffer is the occlusion.
// With HEMISPHERE: SSAO+ (seed, listing 3), the kernel is a hemisphere around the surface
// normal and a range check fades occluders much farther away in depth than the radius.
#import bevy_ao::pass_bindings::{
    ao_output, view, PassPixel, surface_pixel_by_layer, load_depth, view_position_at,
    normal_from_depth, normal_from_prepass,
}
#import bevy_ao::common::{
    is_sky_depth, linear_depth_from_buffer, project_to_uv,
    uv_on_screen, noise_tile_direction, noise_tile_rotation, shape_visibility, temporal_shift,
    temporal_salt,
    tangent_frame,
}

// `KernelConstants` in constants.rs.
struct KernelConstants {
    // xyz: kernel point (SSAO: unit ball; SSAO+: unit hemisphere around +z); w unused.
    kernel: array<vec4<f32>, 256>,
    // Radius of the kernel in metres.
    radius: f32,
    // How far (metres) a sample must lie behind the depth buffer to count as occluded.
    depth_bias: f32,
    // Exponent applied to the visibility.
    intensity: f32,
}

// This pass's constants (binding 4 of the shared pass layout).
@group(0) @binding(4) var<uniform> constants: KernelConstants;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var here: PassPixel;
    if !surface_pixel_by_layer(id, &here) {
        return;
    }
    let rect = here.rect;
    let local = here.local;
    let pixel = here.pixel;
    let origin = view_position_at(rect, local, here.depth);
    let tile = vec2<u32>(here.grid);
#ifdef HEMISPHERE
#ifdef NORMALS_FROM_PREPASS
    let normal = normal_from_prepass(pixel, origin);
#else
    let normal = normal_from_depth(rect, local, origin);
#endif
    // A per-pixel rotation of the hemisphere about the normal, stratified over the 4x4 tile so
    // the box blur averages 16 evenly spaced rotations.
    let rotation = fract(noise_tile_rotation(tile) + temporal_shift(view.frame_count).x);
    let frame = tangent_frame(normal, rotation);
#else
    let random = noise_tile_direction(tile, temporal_salt(view.frame_count));
#endif

    var occluded = 0.0;
    var valid = 0.0;
    for (var i = 0u; i < #{KERNEL_SIZE}; i++) {
#ifdef HEMISPHERE
        let offset = frame * constants.kernel[i].xyz;
#else
        // Reflecting the kernel through a random plane per pixel is orthogonal, so the kernel
        // stays a uniform ball while banding turns into noise the 4x4 blur removes.
        let offset = reflect(constants.kernel[i].xyz, random);
#endif
        let sample_position = origin + offset * constants.radius;
        let projected = project_to_uv(view.clip_from_view, sample_position);
        if projected.z <= 0.0 || !uv_on_screen(projected.xy) {
            continue;
        }
        valid += 1.0;
        let sample_local = vec2<i32>(projected.xy * rect.size);
        let scene_depth = load_depth(rect.origin + sample_local);
        if is_sky_depth(scene_depth) {
            continue;
        }
        let scene_z = -linear_depth_from_buffer(view.clip_from_view, scene_depth);
        var occlusion = select(0.0, 1.0, scene_z >= sample_position.z + constants.depth_bias);
#ifdef HEMISPHERE
        // Range check: an occluder far in front of the surface (a foreground object) is not in
        // the hemisphere and must not darken it.
        occlusion *= smoothstep(0.0, 1.0, constants.radius / abs(origin.z - scene_z));
#endif
        occluded += occlusion;
    }
    var visibility = 1.0;
    if valid > 0.0 {
        visibility = 1.0 - occluded / valid;
    }
    textureStore(ao_output, here.texel, vec4(shape_visibility(visibility, constants.intensity)));
}
