# Shared build environment for CI and local work: identical flags keep one warm target dir valid.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/bevy_ao-target}"
if command -v mold >/dev/null 2>&1; then
    export CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUSTFLAGS="-C link-arg=-fuse-ld=mold"
fi
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-1}"
