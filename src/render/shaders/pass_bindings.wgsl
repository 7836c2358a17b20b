// The bind group every AO and blur compute pass shares (`pass_layout` in prepare.rs).
#define_import_path bevy_ao::pass_bindings

#import bevy_render::view::View
#import bevy_ao::common::AoParams

// Depth prepass of the view (reversed Z), sized to the render target.
@group(0) @binding(0) var depth_texture: texture_depth_2d;
// The pass's input: prepass normals (world, n * 0.5 + 0.5) or a dummy for the AO passes, the
// AO to blur for the blur passes.
@group(0) @binding(1) var input_texture: texture_2d<f32>;
// The pass's output, visibility in [0, 1], sized to the render target; a view writes only its
// viewport.
#ifdef AO_TEXTURE_R16FLOAT
@group(0) @binding(2) var ao_output: texture_storage_2d<r16float, write>;
#else
@group(0) @binding(2) var ao_output: texture_storage_2d<r32float, write>;
#endif
// The view's matrices and viewport.
@group(0) @binding(3) var<uniform> view: View;
// Algorithm and blur parameters, kernel included.
@group(0) @binding(4) var<uniform> params: AoParams;
