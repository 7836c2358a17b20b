// HBAO's adaptive slices (HbaoSampling::Adaptive, the ADAPTIVE_SLICES shader def; the buffer
// is `ViewAoImportance` in importance.rs). Each tile's workgroups (one per layer) sum their
// texels' occlusion into this frame's part of the buffer; the next frame's take the tile's
// importance from it, the square root of its mean occlusion (a slice's variance grows with the
// occlusion it can find, and the best spread of a fixed total gives each tile slices in
// proportion to its spread), the largest of it and its 8 neighbours' (an occluder moves, the
// camera turns). A tile marches 1 + (uniform - 1) x importance / the frame's mean importance
// slices, rounded, 1 to 2 x uniform: on average the uniform pass's count, as ASSAO scales its
// extra taps by the frame's mean importance.
//
// The buffer holds IMPORTANCE_FRAMES = 3 frames of `importance_frame_words` (plan.rs) words:
// the importance sum (x IMPORTANCE_SCALE) and the number of tiles that added to it, then per
// tile its occlusion sum (x OCCLUSION_SCALE), texel count and the slices it marched. Frame f
// reads part (f + 2) % 3, adds to part f % 3 and clears part (f + 1) % 3 for frame f + 1: no
// pass has to clear it between dispatches. A frame the pass does not run leaves a part uncleared and the next adds
// to it: every sum has its count beside it, so means stay means.
#define_import_path bevy_ao::tile_importance

#import bevy_ao::pass_bindings::{view, TILE_LAYERS}

@group(0) @binding(11) var<storage, read_write> tile_importance: array<atomic<u32>>;

// Fixed-point scales of the sums (`IMPORTANCE_OCCLUSION_SCALE` and `IMPORTANCE_SCALE` in
// plan.rs, checked there).
const OCCLUSION_SCALE: f32 = 255.0;
const IMPORTANCE_SCALE: f32 = 1024.0;
// Words per tile: its occlusion sum, its texel count, and the slices it marched (what the
// frame cost; read by tests and tools only).
const TILE_WORDS: u32 = 3u;

// The offset of a tile's words in a part of the buffer.
fn tile_word(frames: ImportanceFrames, tile: vec2<u32>) -> u32 {
    return 2u + TILE_WORDS * (tile.y * frames.tiles.x + tile.x);
}

var<workgroup> group_slices: u32;
var<workgroup> group_importance: f32;
var<workgroup> group_occlusion: atomic<u32>;
var<workgroup> group_texels: atomic<u32>;

// Where this frame's parts of the buffer start, and the dispatch's tiles; `valid` false where
// the buffer is too small for them (a target that grew this frame): uniform slices then.
struct ImportanceFrames {
    read: u32,
    write: u32,
    clear: u32,
    tiles: vec2<u32>,
    valid: bool,
}

fn importance_frames(groups: vec3<u32>) -> ImportanceFrames {
    let tiles = groups.xy / TILE_LAYERS;
    let words = 2u + TILE_WORDS * tiles.x * tiles.y;
    let f = view.frame_count;
    let valid = 3u * words <= arrayLength(&tile_importance);
    return ImportanceFrames(
        ((f + 2u) % 3u) * words,
        (f % 3u) * words,
        ((f + 1u) % 3u) * words,
        tiles,
        valid,
    );
}

// A tile's slices this frame and the importance they came from (-1: none known).
struct SliceChoice {
    slices: u32,
    importance: f32,
}

fn choose_slices(frames: ImportanceFrames, tile: vec2<i32>, uniform_slices: u32) -> SliceChoice {
    if !frames.valid {
        return SliceChoice(uniform_slices, -1.0);
    }
    var importance = -1.0;
    for (var y = -1; y <= 1; y++) {
        for (var x = -1; x <= 1; x++) {
            let neighbour = tile + vec2(x, y);
            if any(neighbour < vec2(0)) || any(neighbour >= vec2<i32>(frames.tiles)) {
                continue;
            }
            let index = frames.read + tile_word(frames, vec2<u32>(neighbour));
            let texels = atomicLoad(&tile_importance[index + 1u]);
            if texels > 0u {
                let mean = f32(atomicLoad(&tile_importance[index])) / (OCCLUSION_SCALE * f32(texels));
                importance = max(importance, sqrt(mean));
            }
        }
    }
    let counted = atomicLoad(&tile_importance[frames.read + 1u]);
    let frame_mean = f32(atomicLoad(&tile_importance[frames.read])) / (IMPORTANCE_SCALE * f32(max(counted, 1u)));
    // No frame before, nothing found in it anywhere, or no surface near this tile: uniform.
    if importance < 0.0 || frame_mean <= 0.0 {
        return SliceChoice(uniform_slices, importance);
    }
    let wanted = 1.0 + f32(uniform_slices - 1u) * importance / frame_mean;
    let slices = u32(clamp(round(wanted), 1.0, f32(2u * uniform_slices)));
    return SliceChoice(slices, importance);
}

// Sets the workgroup's variables (one invocation; the barrier after it publishes them): its
// slices and their importance, and zero sums (Bevy's pipelines leave workgroup memory
// uninitialised, `zero_initialize_workgroup_memory`).
fn begin_tile(frames: ImportanceFrames, tile: vec2<i32>, uniform_slices: u32) {
    let choice = choose_slices(frames, tile, uniform_slices);
    group_slices = choice.slices;
    group_importance = choice.importance;
    atomicStore(&group_occlusion, 0u);
    atomicStore(&group_texels, 0u);
}

// Adds the workgroup's occlusion to its tile in this frame's part; the tile's first layer also
// adds the importance it marched by to the frame's sum, records its slices and clears the tile
// in the part after.
fn publish_tile(frames: ImportanceFrames, taken: vec3<u32>, importance: f32) {
    if !frames.valid {
        return;
    }
    let tile = tile_word(frames, taken.xy);
    let texels = atomicLoad(&group_texels);
    if texels > 0u {
        atomicAdd(&tile_importance[frames.write + tile], atomicLoad(&group_occlusion));
        atomicAdd(&tile_importance[frames.write + tile + 1u], texels);
    }
    if taken.z != 0u {
        return;
    }
    if texels > 0u && importance >= 0.0 {
        atomicAdd(&tile_importance[frames.write], u32(round(importance * IMPORTANCE_SCALE)));
        atomicAdd(&tile_importance[frames.write + 1u], 1u);
    }
    atomicStore(&tile_importance[frames.write + tile + 2u], group_slices);
    for (var word = 0u; word < TILE_WORDS; word++) {
        atomicStore(&tile_importance[frames.clear + tile + word], 0u);
    }
    if all(taken.xy == vec2(0u)) {
        atomicStore(&tile_importance[frames.clear], 0u);
        atomicStore(&tile_importance[frames.clear + 1u], 0u);
    }
}
