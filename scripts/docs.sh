#!/usr/bin/env bash
# Build the documentation (Sphinx, warnings as errors, every cross-reference
# resolved: nitpicky) from a copy of docs/, so that nothing is written into
# the source tree: the examples' outputs and figures go next to the copy.
#   bash scripts/docs.sh [OUTDIR]     (default: $TMPDIR/encoder_ctrl-docs)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
OUT=${1:-${TMPDIR:-/tmp}/encoder_ctrl-docs}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
stamp="$work/stamp"
touch "$stamp"
cp -r docs "$work/src"
rm -rf "$work/src/_build" "$work/src/_generated"
"$PY" -m sphinx -W --keep-going -q -b html "$work/src" "$OUT/html"
# The build must not have written into the source tree.
written=$(find docs -newer "$stamp" -print)
if [ -n "$written" ]; then
    echo "docs: the build wrote into the source tree:" >&2
    echo "$written" >&2
    exit 1
fi
echo "docs: $OUT/html/index.html"
