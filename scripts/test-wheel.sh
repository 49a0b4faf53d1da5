#!/usr/bin/env bash
# The release as a user gets it. Builds the wheel and the sdist afresh
# (scripts/build-wheels.sh), then:
#   * checks what each file holds (LICENSE, stubs, both crates, Cargo.lock...)
#     and that the wheel's glibc symbol versions are within its tag
#     (auditwheel show);
#   * installs the wheel into a fresh venv (no system site-packages, so its
#     declared dependencies must suffice), away from the source tree, and runs
#     the smoke test: `encoder-ctrl --version`, `encoder-ctrl reproduce
#     --quick` from an empty directory; then installs the declared test
#     extras and runs the whole test suite against the installed package
#     (tests/test_installed.py checks that it is the installed one);
#   * builds the sdist into a wheel in another fresh venv (pip, build
#     isolation, a fresh cargo target) and runs the same checks on it, which
#     catches files missing from the sdist.
# Everything it needs is installed here, into venvs under a temporary
# directory (removed at the end unless KEEP_WHEEL_TEST=1). Fails on the first
# failure.
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$(pwd)
PY=${PYTHON:-python3}
START=$SECONDS
AUDITWHEEL=auditwheel==6.8.2
export PIP_DISABLE_PIP_VERSION_CHECK=1

step() { printf '\n==> [wheel %ss] %s\n' "$((SECONDS - START))" "$*"; }
fail() {
    echo "test-wheel: FAILED: $*" >&2
    exit 1
}

WORK=$(mktemp -d "${TMPDIR:-/tmp}/encoder_ctrl-wheel.XXXXXX")
cleanup() {
    if [ -n "${KEEP_WHEEL_TEST:-}" ]; then echo "kept $WORK"; else rm -rf "$WORK"; fi
}
trap cleanup EXIT

# The one version: [workspace.package] version in Cargo.toml.
VERSION=$(awk -F'"' '/^\[/ { s = ($0 == "[workspace.package]") } s && /^version *=/ { print $2; exit }' Cargo.toml)
[ -n "$VERSION" ] || fail "no [workspace.package] version in Cargo.toml"

step "build the wheel and the sdist afresh (scripts/build-wheels.sh, tools in a new venv)"
TOOLS_VENV="$WORK/tools" PYTHON="$PY" bash scripts/build-wheels.sh "$WORK/dist"
WHEEL=$(echo "$WORK"/dist/encoder_ctrl-"$VERSION"-*.whl)
SDIST=$WORK/dist/encoder_ctrl-$VERSION.tar.gz
[ -f "$WHEEL" ] || fail "no wheel of version $VERSION in $WORK/dist"
[ -f "$SDIST" ] || fail "no sdist of version $VERSION in $WORK/dist"
WHEEL_BYTES=$(wc -c <"$WHEEL")

step "wheel contents"
"$PY" - "$WHEEL" "$VERSION" <<'EOF' || fail "wheel contents"
import sys, zipfile
wheel, version = sys.argv[1:]
names = set(zipfile.ZipFile(wheel).namelist())
info = f"encoder_ctrl-{version}.dist-info"
need = [
    "encoder_ctrl/__init__.py", "encoder_ctrl/_core.abi3.so", "encoder_ctrl/_core.pyi",
    "encoder_ctrl/_config_types.pyi", "encoder_ctrl/py.typed", "encoder_ctrl/reproduce/__init__.py",
    f"{info}/METADATA", f"{info}/entry_points.txt", f"{info}/licenses/LICENSE",
]
missing = [n for n in need if n not in names]
if missing:
    sys.exit(f"missing from the wheel: {missing}")
print(f"{len(names)} files, LICENSE in {info}/licenses/")
EOF

step "sdist contents (tar tzf): the kernel, core and binding crates, Cargo.lock, the package, README, LICENSE"
tar tzf "$SDIST" | sed "s|^encoder_ctrl-$VERSION/||" | sort >"$WORK/sdist.txt"
{
    printf '%s\n' PKG-INFO pyproject.toml Cargo.toml Cargo.lock README.md LICENSE CHANGELOG.md \
        rust/kernel/Cargo.toml rust/core/Cargo.toml rust/bindings/Cargo.toml
    # every tracked source file of the three crates and of the Python package
    git ls-files rust/kernel/src rust/core/src rust/bindings/src python/encoder_ctrl
} | sort -u >"$WORK/sdist-need.txt"
missing=$(comm -23 "$WORK/sdist-need.txt" "$WORK/sdist.txt")
[ -z "$missing" ] || fail "missing from the sdist: $missing"
echo "$(wc -l <"$WORK/sdist.txt") files; all $(wc -l <"$WORK/sdist-need.txt") needed are there"

step "glibc symbol versions within the tag (auditwheel show)"
"$WORK/tools/bin/python" -m pip install --quiet "$AUDITWHEEL"
"$WORK/tools/bin/auditwheel" show "$WHEEL" >"$WORK/auditwheel.txt" || fail "auditwheel show"
cat "$WORK/auditwheel.txt"
AUDIT=$(tr -s ' \n' ' ' <"$WORK/auditwheel.txt")
CONSISTENT=$(grep -oE 'platform tag: "manylinux_2_[0-9]+_[a-z0-9_]+"' <<<"$AUDIT" | grep -oE 'manylinux_2_[0-9]+' | head -1)
[ -n "$CONSISTENT" ] || fail "auditwheel found no manylinux tag the wheel is consistent with"
[ "${CONSISTENT#manylinux_2_}" -le 17 ] ||
    fail "the wheel needs $CONSISTENT, newer than its tag manylinux_2_17"
NEWEST_GLIBC=$(grep -oE 'GLIBC_[0-9]+(\.[0-9]+)+' <<<"$AUDIT" | sort -uV | tail -1)
case "$WHEEL" in
    *manylinux_2_17_*) ;;
    *) fail "wheel not tagged manylinux_2_17: $WHEEL" ;;
esac
echo "tag manylinux_2_17; symbols consistent with $CONSISTENT; newest symbol version $NEWEST_GLIBC"

# install_and_check LABEL TARGET: TARGET (a wheel or an sdist) into a fresh
# venv, the smoke test from an empty directory, then the test suite.
install_and_check() {
    local label=$1 target=$2
    local venv=$WORK/venv-$label
    step "$label: fresh venv (no system site-packages), pip install $(basename "$target")"
    "$PY" -m venv "$venv"
    # A fresh cargo target for a source build; the wheel needs no compiler.
    env -u CARGO_TARGET_DIR "$venv/bin/python" -m pip install --quiet "$target"
    "$venv/bin/python" -m pip check
    local site
    site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_path("platlib"))')

    step "$label: smoke test from an empty directory"
    mkdir "$WORK/empty-$label"
    (
        cd "$WORK/empty-$label"
        "$venv/bin/python" - "$site" "$VERSION" "$REPO" <<'EOF'
import sys
from pathlib import Path
site, version, repo = Path(sys.argv[1]).resolve(), sys.argv[2], Path(sys.argv[3]).resolve()
import encoder_ctrl
from encoder_ctrl import _core
for f in (encoder_ctrl.__file__, _core.__file__):
    p = Path(f).resolve()
    assert p.is_relative_to(site) and not p.is_relative_to(repo), f"imported from {p}"
assert encoder_ctrl.__version__ == version, (encoder_ctrl.__version__, version)
print(f"encoder_ctrl {encoder_ctrl.__version__} from {Path(encoder_ctrl.__file__).parent}")
EOF
        out=$("$venv/bin/encoder-ctrl" --version)
        [ "$out" = "encoder-ctrl $VERSION" ] || fail "encoder-ctrl --version printed '$out'"
        echo "encoder-ctrl --version: $out"
        "$venv/bin/encoder-ctrl" reproduce --quick --no-progress
        for f in report.md metrics.json fig3_velocity_estimation.png; do
            [ -s "reproduction/$f" ] || fail "$label: reproduce --quick wrote no reproduction/$f"
        done
    )

    step "$label: the test suite against the installed package"
    # The declared test extra, read from the installed metadata.
    mapfile -t extras < <("$venv/bin/python" - <<'EOF'
from importlib import metadata
for req in metadata.requires("encoder_ctrl") or []:
    spec, _, marker = req.partition(";")
    if any(f"extra == {q}{x}{q}" in marker for x in ("test",) for q in "'\""):
        print(spec.strip())
EOF
    )
    [ "${#extras[@]}" -gt 0 ] || fail "$label: no test extras in the metadata"
    "$venv/bin/python" -m pip install --quiet "${extras[@]}"
    mkdir "$WORK/tests-$label"
    (
        cd "$WORK/tests-$label"
        # No bytecode written into the source tree's tests/.
        PYTHONDONTWRITEBYTECODE=1 ENCODER_CTRL_INSTALLED="$site" "$venv/bin/python" -m pytest -p no:cacheprovider \
            -c "$REPO/pyproject.toml" --rootdir "$REPO" "$REPO/tests"
    )
}

install_and_check wheel "$WHEEL"
install_and_check sdist "$SDIST"

step "done"
echo "wheel: $(basename "$WHEEL")"
echo "  size $WHEEL_BYTES bytes; tag manylinux_2_17 (symbols consistent with $CONSISTENT, newest $NEWEST_GLIBC)"
echo "sdist: $(basename "$SDIST"), $(wc -c <"$SDIST") bytes"
echo "wheel and sdist tested as installed in $((SECONDS - START)) s"
