#!/bin/sh
# Build the C references with gcc -O3 and time them (ns per 1 ms step).
# Usage: benches/c_reference/run.sh [substeps ...]              plant step (default: 3 5 10)
#        benches/c_reference/run.sh closed-loop [substeps ...]  full control step (default: 5 10)
set -e
dir=$(cd "$(dirname "$0")" && pwd)
tmp=${TMPDIR:-/tmp}
if [ "$1" = "closed-loop" ]; then
    shift
    out=$tmp/encoder_ctrl_closed_loop_c
    gcc -O3 -o "$out" "$dir/closed_loop.c" -lm
    if [ $# -eq 0 ]; then set -- 5 10; fi
else
    out=$tmp/encoder_ctrl_plant_step_c
    gcc -O3 -o "$out" "$dir/plant_step.c" -lm
    if [ $# -eq 0 ]; then set -- 3 5 10; fi
fi
"$out" "$@"
