#!/usr/bin/env bash
# Mutation testing of the core crate with cargo-mutants, as a habit.
#
#   scripts/mutants.sh                   mutants on the lines changed since origin/main
#   scripts/mutants.sh --base REV        ... since REV (e.g. HEAD~3)
#   scripts/mutants.sh --file PATH ...   every mutant of these files (globs allowed)
#   scripts/mutants.sh --scope           every mutant of the modules the score is
#                                        kept for: estimators, encoder, friction,
#                                        plant, controllers, references, simulation
#   scripts/mutants.sh --all             every mutant of the core crate
#   scripts/mutants.sh --survivors DIR   only the mutants DIR's run missed, e.g.
#                                        again after writing tests that kill them
#   scripts/mutants.sh --names FILE      only the mutants named in FILE, one per
#                                        line (e.g. mutants_score.py --pending)
#   ... --kernel                         mutate the kernel crate (rust/kernel) instead,
#                                        killed by its own and the core's unit tests
#                                        (the core's estimators and law run on it)
#   ... --shard K/N                      only shard K of N (round-robin), so a full
#                                        run can be split across sessions
#   ... --jobs J                         J builds in parallel (default 1)
#   ... --out DIR                        results (default target/mutants/<mode>)
#
# Each mutant is one source change (an operator swapped, a return value
# replaced, a match arm deleted...). The crate is rebuilt and its unit tests
# run (`cargo test --lib`, see .cargo/mutants.toml); a mutant the tests do not
# catch is "missed". Mutants argued equivalent (no behaviour changes) are
# listed with the argument in scripts/mutants-equivalent.txt and are not
# counted against the score. The summary prints the score over the others:
#   killed / (killed + missed - equivalent), timeouts counted as killed.
#
# Cost on the 2-core machines: about 3 s per mutant of the core with --jobs 1
# when it was measured (1 s build, 1 s tests, the rest cargo; the core's unit
# tests have grown since: 10-14 s a mutant in December 2026), so a full run is
# split into shards and kept out of .ci/run. The kernel with --kernel: 463
# mutants, about 2 s each against its own tests, 14 s against the core's.
set -euo pipefail
cd "$(dirname "$0")/.."

mode=diff base=origin/main jobs=1 shard="" out="" files=() kernel=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --base) base="$2"; shift 2 ;;
    --file) mode=files; shift; while [[ $# -gt 0 && "$1" != --* ]]; do files+=("$1"); shift; done ;;
    --scope) mode=scope; shift ;;
    --all) mode=all; shift ;;
    --survivors) mode=survivors; missed="$2/mutants.out/missed.txt"; shift 2 ;;
    --names) mode=survivors; missed="$2"; shift 2 ;;
    --kernel) kernel=1; shift ;;
    --shard) shard="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,35p' "$0"; exit 0 ;;
    *) echo "mutants.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done

if ! cargo mutants --version >/dev/null 2>&1; then
  echo "mutants.sh: cargo-mutants is not installed; run: cargo install --locked cargo-mutants" >&2
  exit 2
fi

src=rust/core/src
args=(-p encoder_ctrl --jobs "$jobs" --no-shuffle)
if [[ $kernel -eq 1 ]]; then
  src=rust/kernel/src
  args=(-p encoder_ctrl_kernel --test-package encoder_ctrl_kernel --test-package encoder_ctrl
        --jobs "$jobs" --no-shuffle)
fi
case "$mode" in
  diff)
    if ! git rev-parse --verify -q "$base" >/dev/null; then
      echo "mutants.sh: no revision '$base' to diff against (use --base REV)" >&2
      exit 2
    fi
    diff_file="$(mktemp)"
    trap 'rm -f "$diff_file"' EXIT
    git diff "$base" -- "$src" >"$diff_file"
    if [[ ! -s "$diff_file" ]]; then
      echo "mutants.sh: no change to $src since $base: nothing to mutate"
      exit 0
    fi
    args+=(--in-diff "$diff_file")
    ;;
  files) for f in "${files[@]}"; do args+=(--file "$f"); done ;;
  scope)
    for f in estimators/*.rs encoder.rs friction.rs plant/*.rs controllers.rs references.rs simulation.rs; do
      args+=(--file "rust/core/src/$f")
    done
    ;;
  all) ;;
  survivors)
    if [[ ! -s "$missed" ]]; then
      echo "mutants.sh: no mutant names in $missed (a missing or empty file)" >&2
      exit 2
    fi
    # Each name exactly (cargo-mutants matches --re against the names it lists).
    while IFS= read -r name; do
      args+=(--re "^$(printf '%s' "$name" | sed 's/[][\\.^$*+?(){}|]/\\&/g')\$")
    done <"$missed"
    ;;
esac
[[ -n "$shard" ]] && args+=(--shard "$shard" --sharding round-robin)
out="${out:-target/mutants/$mode${shard:+-${shard/\//of}}}"
mkdir -p "$out"
args+=(--output "$out")

start=$(date +%s)
status=0
cargo mutants "${args[@]}" || status=$?
# cargo-mutants exits 2 when mutants were missed, 3 on timeouts: the summary
# below is the verdict; other codes (1: bad usage, 4: the tree does not build
# or its tests fail unmutated) are errors.
if [[ $status -ne 0 && $status -ne 2 && $status -ne 3 ]]; then
  echo "mutants.sh: cargo mutants failed (exit $status)" >&2
  exit "$status"
fi
python3 scripts/mutants_score.py "$out/mutants.out" --seconds "$(($(date +%s) - start))"
