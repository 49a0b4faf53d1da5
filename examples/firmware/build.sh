#!/usr/bin/env bash
# Build the kernel's C static library and OUTDIR/estimate from estimate.c:
#     bash examples/firmware/build.sh OUTDIR
# OUTDIR then holds libencoder_ctrl_kernel_c.a, encoder_ctrl_kernel.h and
# estimate (see estimate.c). Needs cargo and gcc.
set -euo pipefail
if [ $# -ne 1 ]; then
    echo "usage: $0 OUTDIR" >&2
    exit 2
fi
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
mkdir -p "$1"
OUT=$(cd "$1" && pwd)
cd "$ROOT"
cargo build --release --quiet -p encoder_ctrl_kernel_c
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
cp "$TARGET/release/libencoder_ctrl_kernel_c.a" "$OUT/"
cp "$ROOT/rust/kernel-c/include/encoder_ctrl_kernel.h" "$OUT/"
# The library is built for the host with std (its unwinding and thread
# support need these system libraries); the kernel inside it uses none.
gcc -std=c11 -Wall -Wextra -Werror -O2 -I "$OUT" "$HERE/estimate.c" \
    "$OUT/libencoder_ctrl_kernel_c.a" -lpthread -ldl -lm -o "$OUT/estimate"
