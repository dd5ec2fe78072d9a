"""Shared fixtures: the repository root and forcenav's command-line binary."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def forcenav_bin() -> pathlib.Path:
    """target/release/forcenav (FORCENAV_BIN overrides), built by python/test.sh.

    Missing is a failure, not a skip: the equality tests are what ties the package to the CLI.
    """
    p = pathlib.Path(os.environ.get("FORCENAV_BIN", ROOT / "target" / "release" / "forcenav"))
    if not p.exists():
        pytest.fail(f"{p} does not exist: build it with `cargo build --release` (python/test.sh does)")
    subprocess.run([str(p), "--version"], check=True, capture_output=True)
    return p
