// HBAO's adaptive slices (HbaoSampling::Adaptive, the ADAPTIVE_SLICES shader def; the buffer
// is `ViewAoImportance` in importance.rs). Each tile's texels (16 workgroups, one per layer) add
// their occlusion into this frame's part of the buffer; the next frame's take the tile's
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

// A tile's slices this frame, the importance they came from (-1: none known), and whether the
// tile itself held a surface in the frame before (it then counts in the frame's mean).
struct SliceChoice {
    slices: u32,
    importance: f32,
    counted: bool,
}

fn choose_slices(frames: ImportanceFrames, tile: vec2<i32>, uniform_slices: u32) -> SliceChoice {
    if !frames.valid {
        return SliceChoice(uniform_slices, -1.0, false);
    }
    let own_texels = atomicLoad(&tile_importance[frames.read + tile_word(frames, vec2<u32>(tile)) + 1u]);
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
    let tiles_counted = atomicLoad(&tile_importance[frames.read + 1u]);
    let frame_sum = f32(atomicLoad(&tile_importance[frames.read]));
    let frame_mean = frame_sum / (IMPORTANCE_SCALE * f32(max(tiles_counted, 1u)));
    // No frame before, nothing found in it anywhere, or no surface near this tile: uniform.
    let counted = own_texels > 0u && importance >= 0.0;
    if importance < 0.0 || frame_mean <= 0.0 {
        return SliceChoice(uniform_slices, importance, counted);
    }
    let wanted = 1.0 + f32(uniform_slices - 1u) * importance / frame_mean;
    let slices = u32(clamp(round(wanted), 1.0, f32(2u * uniform_slices)));
    return SliceChoice(slices, importance, counted);
}

// Adds an invocation's occlusion (-1: no surface) to its tile in this frame's part. The first
// invocation of the tile's first layer also adds the importance the tile marched by to the
// frame's sum, records its slices and clears the tile in the part after. Every invocation adds
// its own texel: no workgroup barrier, which lavapipe pays for dearly (its compute shaders run a
// workgroup's invocations as coroutines; a reduction in workgroup memory with two barriers made
// the pass 45 % slower there), and GPUs merge a workgroup's atomics to one address.
fn publish_texel(
    frames: ImportanceFrames,
    taken: vec3<u32>,
    first_invocation: bool,
    choice: SliceChoice,
    occlusion: f32,
) {
    if !frames.valid {
        return;
    }
    let tile = tile_word(frames, taken.xy);
    if occlusion >= 0.0 {
        atomicAdd(&tile_importance[frames.write + tile], u32(round(occlusion * OCCLUSION_SCALE)));
        atomicAdd(&tile_importance[frames.write + tile + 1u], 1u);
    }
    if taken.z != 0u || !first_invocation {
        return;
    }
    if choice.counted {
        atomicAdd(&tile_importance[frames.write], u32(round(choice.importance * IMPORTANCE_SCALE)));
        atomicAdd(&tile_importance[frames.write + 1u], 1u);
    }
    atomicStore(&tile_importance[frames.write + tile + 2u], choice.slices);
    for (var word = 0u; word < TILE_WORDS; word++) {
        atomicStore(&tile_importance[frames.clear + tile + word], 0u);
    }
    if all(taken.xy == vec2(0u)) {
        atomicStore(&tile_importance[frames.clear], 0u);
        atomicStore(&tile_importance[frames.clear + 1u], 0u);
    }
}
