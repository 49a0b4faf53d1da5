#!/usr/bin/env bash
# Release build: the portable abi3 wheel and the sdist, into OUT (default dist/).
#
#   bash scripts/build-wheels.sh [OUT]
#
# The wheel is built by maturin with zig (both from PyPI) as the linker
# against glibc 2.17's symbols, so it is tagged manylinux2014 (=
# manylinux_2_17) whatever glibc this machine has; maturin refuses the build
# if the extension needs a newer symbol. manylinux2014 is the oldest tag that
# works: Rust's standard library supports no older glibc (maturin warns
# "manylinux_2_12 is unsupported by the Rust compiler" for manylinux2010), and
# numpy and matplotlib publish no wheels for older systems either.
#
# The tools go into their own venv ($TOOLS_VENV, default target/release-tools),
# never into the Python that runs this. Fails on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
OUT=${1:-dist}
TOOLS=${TOOLS_VENV:-target/release-tools}
# The build tools of a release, pinned so that a release is reproducible.
TOOL_PINS=(maturin==1.16.0 ziglang==0.17.1)

step() { printf '\n==> %s\n' "$*"; }

step "build tools (${TOOL_PINS[*]}) in $TOOLS"
[ -x "$TOOLS/bin/python" ] || "$PY" -m venv "$TOOLS"
"$TOOLS/bin/python" -m pip install --quiet --disable-pip-version-check "${TOOL_PINS[@]}"
# maturin finds zig as `python -m ziglang` of the python on PATH.
TOOLS_BIN=$(cd "$TOOLS/bin" && pwd)
export PATH="$TOOLS_BIN:$PATH"

mkdir -p "$OUT"
rm -f "$OUT"/encoder_ctrl-*.whl "$OUT"/encoder_ctrl-*.tar.gz

step "wheel: maturin build --release --locked --zig --compatibility manylinux2014"
maturin build --release --locked --zig --compatibility manylinux2014 --out "$OUT"

step "sdist: maturin sdist"
maturin sdist --out "$OUT"

step "built"
shopt -s nullglob
wheels=("$OUT"/encoder_ctrl-*.whl)
sdists=("$OUT"/encoder_ctrl-*.tar.gz)
if [ "${#wheels[@]}" -ne 1 ] || [ "${#sdists[@]}" -ne 1 ]; then
    echo "error: expected one wheel and one sdist in $OUT, got: ${wheels[*]} ${sdists[*]}" >&2
    exit 1
fi
arch=$(uname -m)
case "${wheels[0]}" in
    *-cp39-abi3-manylinux2014_"$arch".manylinux_2_17_"$arch".whl) ;;
    *)
        echo "error: not an abi3 manylinux2014 wheel: ${wheels[0]}" >&2
        exit 1
        ;;
esac
ls -l "${wheels[0]}" "${sdists[0]}"
