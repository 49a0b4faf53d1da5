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
step "cargo clippy (workspace: core and binding, all targets)"
cargo clippy --workspace --all-targets -- -D warnings
step "cargo test (workspace)"
cargo test --workspace

step "ruff"
"$PY" -m ruff check python tests scripts benches docs
"$PY" -m ruff format --check python tests scripts benches docs
step "mypy (package) and stubtest (extension stubs)"
"$PY" -m mypy python/encoder_ctrl
"$PY" -m mypy.stubtest encoder_ctrl._core

step "pytest"
"$PY" -m pytest

step "docs (Sphinx, warnings as errors; runs every example in docs/examples)"
"$PY" -m sphinx -W --keep-going -q -b html docs docs/_build/html
