#!/usr/bin/env bash
# GPU timings in one short run on a lent device machine (the `device` tool), for a task that has
# one: that machine has no network and takes the tracked tree and the carried paths, 64 MiB
# together, so the paired timing tool (pass_ab) is built here, stripped and compressed (17 MB),
# and travels with the GL loaders. The report's binary would not fit beside it.
#
#   tools/gpu_timings.sh pack    here: builds pass_ab into .gpu/, the loaders into .gl/
#   tools/gpu_timings.sh run     there: run(command="bash tools/gpu_timings.sh run",
#                                carry=[".gpu", ".gl"], timeout_s=420)
#
# What comes back: device.txt (the GPU, the commit) and pass_ab.txt: the configurations below
# taking turns on one camera at 1920x1080, Bevy's SSAO High first, so every ratio is to it (a
# history's motion-vector prepass is not in pass_ab's times: the report adds it). Commit them
# under report/gpu-<adapter>/ with the GPU named; skills are the lavapipe report's (the same
# shaders).
#
# Environment: ROUNDS (8) and RESOLUTION (1920x1080), for a quick local try on lavapipe.
set -euo pipefail
cd "$(dirname "$0")/.."

LABELS=(
    bevy_ssao/high/denoise
    hbao-cosine-back_faces-half-temporal/2x12/none
    hbao-cosine-half-temporal/2x12/none
    hbao-cosine-half-temporal/2x8/none
    hbao-cosine-back_faces-half/medium/bilateral
    hbao-cosine-half/medium/bilateral
    hbao-cosine-half/low/bilateral
    hbao-cosine-half/2x4/bilateral
)
TOOLS=(pass_ab)

pack() {
    # shellcheck source=/dev/null
    source .ci/env.sh
    cargo build -p bevy_ao_lab --all-features "${TOOLS[@]/#/--example=}"
    mkdir -p .gpu .gl
    for tool in "${TOOLS[@]}"; do
        strip -o ".gpu/$tool" "$CARGO_TARGET_DIR/debug/examples/$tool"
        xz -T0 -f ".gpu/$tool"
    done
    # The Vulkan loader and the GL libraries the device machine lacks (its README's recipe).
    local apt=(-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64)
    mkdir -p /tmp/amd64/partial
    apt-get "${apt[@]}" update -qq
    (cd .gl && apt-get "${apt[@]}" download libvulkan1 libegl1 libglvnd0 libopengl0 libgl1 libglx0 libgles2)
    du -sh .gpu .gl
}

run() {
    : "${OUT:?run this on the device machine, where OUT is set}"
    local rounds=${ROUNDS:-8} resolution=${RESOLUTION:-1920x1080}
    # The loaders only where the machine has none (they would replace a working one).
    if ! ldconfig -p | grep -q libvulkan.so.1 && compgen -G ".gl/*.deb" >/dev/null; then
        for deb in .gl/*.deb; do dpkg -x "$deb" /; done
        ldconfig
    fi
    local icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
    if [[ -f $icd ]]; then
        export VK_DRIVER_FILES=$icd
    fi
    export XDG_RUNTIME_DIR=/tmp/xdg
    mkdir -p "$XDG_RUNTIME_DIR"
    for tool in "${TOOLS[@]}"; do
        # xz, or Python's lzma where the machine has no xz.
        xz -dc ".gpu/$tool.xz" >"/tmp/$tool" 2>/dev/null ||
            python3 -c 'import lzma, shutil, sys; shutil.copyfileobj(lzma.open(sys.argv[1]), open(sys.argv[2], "wb"))' \
                ".gpu/$tool.xz" "/tmp/$tool"
        chmod +x "/tmp/$tool"
    done
    local commit
    commit=$(git log --format='%h %s' -1 2>/dev/null | cut -c1-72 || true)
    { nvidia-smi -L 2>/dev/null || echo "no nvidia-smi"; date -u; echo "commit: ${commit:-unknown}"; } >"$OUT/device.txt"
    echo "# tools/gpu_timings.sh run at ${commit%% *}: pass_ab --rounds $rounds --resolution $resolution" >"$OUT/pass_ab.txt"
    /tmp/pass_ab --rounds "$rounds" --resolution "$resolution" "${LABELS[@]}" 2>"$OUT/pass_ab.log" |
        tee -a "$OUT/pass_ab.txt" || echo "pass_ab: exit status $? (its log: pass_ab.log)" | tee -a "$OUT/pass_ab.txt"
}

case "${1:-}" in
pack) pack ;;
run) run ;;
*)
    sed -n '2,18p' "$0"
    exit 2
    ;;
esac
