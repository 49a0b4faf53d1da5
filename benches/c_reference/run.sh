#!/bin/sh
# Build the C reference plant step with gcc -O2 and time it (ns per 1 ms step).
# Usage: benches/c_reference/run.sh [substeps ...]   (default: 3 5 10)
set -e
dir=$(cd "$(dirname "$0")" && pwd)
out=${TMPDIR:-/tmp}/encoder_ctrl_plant_step_c
gcc -O2 -o "$out" "$dir/plant_step.c" -lm
if [ $# -eq 0 ]; then set -- 3 5 10; fi
"$out" "$@"
