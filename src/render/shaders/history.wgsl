// The temporal history's texel (`HISTORY_FORMAT` in plan.rs): written by the temporal pass,
// read by it next frame and, for its frame counts, by the blur after it.
#define_import_path bevy_ao::history

// One history texel: accumulated visibility, the frames it averages (0: none) and the view
// depth of the surface it saw.
struct History {
    ao: f32,
    frames: u32,
    depth: f32,
}

// Bits 0-15 the depth as binary16, 16-27 the visibility as 12-bit unorm, 28-31 frames - 1
// (`HistoryTexel` in temporal.rs unpacks it on the CPU).
fn pack_history(h: History) -> u32 {
    let depth = pack2x16float(vec2(h.depth, 0.0)) & 0xffffu;
    let ao = u32(round(clamp(h.ao, 0.0, 1.0) * 4095.0));
    return depth | (ao << 16u) | ((clamp(h.frames, 1u, 16u) - 1u) << 28u);
}

// A texel never written holds 0: depth 0, which no surface has, so it reads as no history.
fn unpack_history(bits: u32) -> History {
    let depth = unpack2x16float(bits & 0xffffu).x;
    let ao = f32((bits >> 16u) & 0xfffu) / 4095.0;
    let frames = select(0u, (bits >> 28u) + 1u, depth > 0.0);
    return History(ao, frames, depth);
}

