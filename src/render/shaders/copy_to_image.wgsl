// Copies the AO texture into a user-visible R32Float image (readback, display).
// AO texture of the view.
@group(0) @binding(0) var ao_texture: texture_2d<f32>;
// Destination image, same size as the AO texture.
@group(0) @binding(1) var ao_image: texture_storage_2d<r32float, write>;

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = min(textureDimensions(ao_texture), textureDimensions(ao_image));
    if any(id.xy >= size) {
        return;
    }
    let ao = textureLoad(ao_texture, vec2<i32>(id.xy), 0).r;
    textureStore(ao_image, vec2<i32>(id.xy), vec4(ao, 0.0, 0.0, 1.0));
}
