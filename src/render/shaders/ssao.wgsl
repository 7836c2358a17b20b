// Kernel SSAO. Default: full-sphere SSAO (Crytek 2007; seed thesis, listing 1), the fraction of
// kernel points around the surface point that lie behind the depth buffer is the occlusion.
// With HEMISPHERE: SSAO+ (seed, listing 3), the kernel is a hemisphere around the surface
// normal and a range check fades occluders much farther away in depth than the radius.
// With DEPTH_PYRAMID: kernel points nominally PYRAMID_DISTANCE pixels away or more read the
// depth pyramid instead of the depth buffer.
#import bevy_ao::pass_bindings::{
    ao_output, view, PassPixel, surface_pixel_by_layer, load_depth, view_position_at,
    normal_from_depth, normal_from_prepass, load_pyramid_tap, PYRAMID_DISTANCE,
}
#import bevy_ao::common::{
    ScreenRect, is_sky_depth, linear_depth_from_buffer, project_to_uv, uv_on_screen,
    noise_tile_direction, noise_tile_rotation, shape_visibility, temporal_shift, temporal_salt,
    tangent_frame,
}

// `KernelConstants` in constants.rs.
struct KernelConstants {
    // xyz: kernel point (SSAO: unit ball; SSAO+: unit hemisphere around +z); w: its length,
    // which never decreases with the index.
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

// Where one kernel sample lands: its view position and the local pixel it projects to, or
// `on_screen` false where it leaves the view (or passes behind the camera).
struct KernelTap {
    position: vec3<f32>,
    local: vec2<i32>,
    on_screen: bool,
}

// Kernel point i around `origin`, turned by this pixel's `orientation` and scaled to the radius.
fn kernel_tap(rect: ScreenRect, origin: vec3<f32>, orientation: mat3x3<f32>, i: u32) -> KernelTap {
    let position = origin + orientation * constants.kernel[i].xyz * constants.radius;
    let projected = project_to_uv(view.clip_from_view, position);
    let on_screen = projected.z > 0.0 && uv_on_screen(projected.xy);
    return KernelTap(position, vec2<i32>(projected.xy * rect.size), on_screen);
}

// What a sample at view z `sample_z` adds to the occlusion of the surface at `origin_z` where
// the scene's surface at its pixel lies at view z `scene_z`.
fn sample_occlusion(origin_z: f32, sample_z: f32, scene_z: f32) -> f32 {
    var occlusion = select(0.0, 1.0, scene_z >= sample_z + constants.depth_bias);
#ifdef HEMISPHERE
    // Range check: an occluder far in front of the surface (a foreground object) is not in
    // the hemisphere and must not darken it.
    occlusion *= smoothstep(0.0, 1.0, constants.radius / abs(origin_z - scene_z));
#endif
    return occlusion;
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
    let orientation = tangent_frame(normal, rotation);
#else
    // A reflection through a random plane per pixel (I - 2 r r^T): orthogonal, so the kernel
    // stays a uniform ball while banding turns into noise the 4x4 blur removes.
    let r = noise_tile_direction(tile, temporal_salt(view.frame_count));
    let orientation = mat3x3(
        vec3(1.0, 0.0, 0.0) - 2.0 * r.x * r,
        vec3(0.0, 1.0, 0.0) - 2.0 * r.y * r,
        vec3(0.0, 0.0, 1.0) - 2.0 * r.z * r,
    );
#endif

    var occluded = 0.0;
    var valid = 0.0;
#ifdef DEPTH_PYRAMID
    // The kernel's screen radius at this depth: a point of length l lies about l times it away,
    // and the kernel is ordered by length, so the near loop stops at the first point nominally
    // PYRAMID_DISTANCE pixels away and the rest read the pyramid (one loop each: lavapipe runs
    // both sides of a per-sample branch).
    let centre_uv = project_to_uv(view.clip_from_view, origin).x;
    let edge_uv = project_to_uv(view.clip_from_view, origin + vec3(constants.radius, 0.0, 0.0)).x;
    let radius_pixels = abs(edge_uv - centre_uv) * rect.size.x;
#endif
    var i = 0u;
    for (; i < #{KERNEL_SIZE}; i++) {
#ifdef DEPTH_PYRAMID
        if constants.kernel[i].w * radius_pixels >= PYRAMID_DISTANCE {
            break;
        }
#endif
        let tap = kernel_tap(rect, origin, orientation, i);
        if !tap.on_screen {
            continue;
        }
        valid += 1.0;
        let scene_depth = load_depth(rect.origin + tap.local);
        if is_sky_depth(scene_depth) {
            continue;
        }
        let scene_z = -linear_depth_from_buffer(view.clip_from_view, scene_depth);
        occluded += sample_occlusion(origin.z, tap.position.z, scene_z);
    }
#ifdef DEPTH_PYRAMID
    for (; i < #{KERNEL_SIZE}; i++) {
        let tap = kernel_tap(rect, origin, orientation, i);
        if !tap.on_screen {
            continue;
        }
        valid += 1.0;
        // The mip from the tap's actual distance (at least mip 1 in this loop).
        let scene = load_pyramid_tap(rect, tap.local, length(vec2<f32>(tap.local - local)));
        if scene.w == 0.0 {
            continue;
        }
        occluded += sample_occlusion(origin.z, tap.position.z, scene.z);
    }
#endif
    var visibility = 1.0;
    if valid > 0.0 {
        visibility = 1.0 - occluded / valid;
    }
    textureStore(ao_output, here.texel, vec4(shape_visibility(visibility, constants.intensity)));
}
