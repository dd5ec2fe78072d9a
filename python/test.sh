#!/usr/bin/env bash
# The Python package's tests, from nothing: a venv under target/python-venv made with the
# machine's python3 (PYTHON overrides), the pinned test requirements pip-installed into it
# (only when python/requirements-test.txt changed since the last install), the package built
# and installed by `maturin develop --release` (into the workspace's target/, so the
# dependencies `cargo build --release` built are reused), the CLI built (the equality tests
# compare with target/release/forcenav), then pytest on python/tests — which includes running
# both examples/mujoco scripts. Any failure fails the script; nothing is skipped.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PY="${PYTHON:-python3}"
VENV="$ROOT/target/python-venv"
REQ="$ROOT/python/requirements-test.txt"

if ! command -v "$PY" >/dev/null 2>&1; then
    echo "python/test.sh: '$PY' not found: the Python tests need CPython >= 3.9 (set PYTHON=...)" >&2
    exit 1
fi
"$PY" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 9) else 1)' || {
    echo "python/test.sh: $("$PY" --version 2>&1) is older than 3.9" >&2
    exit 1
}

stamp() { echo "== python/test.sh: $* ($(date +%T))"; }

if [ ! -x "$VENV/bin/python" ]; then
    stamp "creating $VENV"
    "$PY" -m venv "$VENV"
fi
want="$(sha256sum "$REQ" | cut -d' ' -f1)"
if [ "$(cat "$VENV/.requirements-test.sha256" 2>/dev/null || true)" != "$want" ]; then
    stamp "pip install -r python/requirements-test.txt"
    "$VENV/bin/python" -m pip install --disable-pip-version-check -q -r "$REQ"
    echo "$want" >"$VENV/.requirements-test.sha256"
fi

stamp "maturin develop --release"
(
    cd "$ROOT/python"
    export VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH"
    unset CONDA_PREFIX
    maturin develop --release --quiet
)

stamp "cargo build --release (the CLI the equality tests compare with)"
(cd "$ROOT" && cargo build --release --quiet)

stamp "pytest python/tests"
cd "$ROOT"
FORCENAV_BIN="$ROOT/target/release/forcenav" "$VENV/bin/python" -m pytest -q python/tests
