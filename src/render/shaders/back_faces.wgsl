// The back-face pass (back_faces.rs): each mesh's position to clip space through Bevy's mesh
// and view bindings; the fragment writes its reversed-Z depth z and 1 / z, which max blending
// keeps for the nearest and the farthest back face (BACK_FACE_DEPTH_FORMAT in plan.rs says why
// not a depth buffer).
#import bevy_pbr::mesh_functions::{get_world_from_local, mesh_position_local_to_clip}

struct Vertex {
    @builtin(instance_index) instance_index: u32,
    @location(0) position: vec3<f32>,
}

@vertex
fn vertex(vertex: Vertex) -> @builtin(position) vec4<f32> {
    let world_from_local = get_world_from_local(vertex.instance_index);
    return mesh_position_local_to_clip(world_from_local, vec4(vertex.position, 1.0));
}

@fragment
fn fragment(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    // 1 / 0 (a back face at infinity) is +inf, which the AO pass reads as no farthest layer.
    return vec4(position.z, 1.0 / position.z, 0.0, 0.0);
}
