// Shows the AO texture as the camera's image: grey, white = unoccluded.
#import bevy_core_pipeline::fullscreen_vertex_shader::FullscreenVertexOutput

// AO texture of the view.
@group(0) @binding(0) var ao_texture: texture_2d<f32>;

@fragment
fn fragment(in: FullscreenVertexOutput) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(ao_texture));
    let pixel = clamp(vec2<i32>(in.position.xy), vec2(0), size - 1);
    let ao = textureLoad(ao_texture, pixel, 0).r;
    return vec4(vec3(ao), 1.0);
}
