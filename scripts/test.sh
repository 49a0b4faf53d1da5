#!/usr/bin/env bash
# The project's test command (README): installs the package with its test
# extras from nothing, then runs every check. Fails on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}

step() { printf '\n==> %s\n' "$*"; }

step "install encoder_ctrl[test] (builds the Rust extension)"
"$PY" -m pip install --quiet --disable-pip-version-check '.[test]'

step "cargo fmt --check"
cargo fmt --check
step "cargo clippy (workspace: kernel, its C ABI, core and binding, all targets)"
cargo clippy --workspace --all-targets -- -D warnings
step "cargo test (workspace; the kernel's C header against cbindgen)"
cargo test --workspace
step "cargo doc (workspace, warnings as errors: every intra-doc link resolves)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps
step "examples/firmware: the C static library and estimate (gcc -std=c11 -Werror)"
bash examples/firmware/build.sh target/firmware
export ENCODER_CTRL_FIRMWARE="$PWD/target/firmware"
step "the kernel for a Cortex-M4F (thumbv7em-none-eabihf: no_std build and clippy)"
rustup target add thumbv7em-none-eabihf
cargo build -p encoder_ctrl_kernel --target thumbv7em-none-eabihf --release
cargo clippy -p encoder_ctrl_kernel --target thumbv7em-none-eabihf -- -D warnings

step "ruff"
"$PY" -m ruff check python tests scripts benches docs
"$PY" -m ruff format --check python tests scripts benches docs
step "mypy (package) and stubtest (extension stubs)"
"$PY" -m mypy python/encoder_ctrl
"$PY" -m mypy.stubtest encoder_ctrl._core

# The release as a user gets it (scripts/test-wheel.sh, about 6-10 minutes):
# the manylinux2014 wheel and the sdist built afresh, each installed into a
# fresh venv away from the source tree and tested there. Before the in-tree
# pytest so that the log closes on the main suite's summary.
step "wheel and sdist, tested as installed (scripts/test-wheel.sh)"
PYTHON="$PY" bash scripts/test-wheel.sh

step "pytest"
"$PY" -m pytest

step "docs (Sphinx from a copy of docs/, warnings as errors; runs every example in docs/examples)"
PYTHON="$PY" bash scripts/docs.sh
