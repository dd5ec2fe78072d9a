#!/usr/bin/env bash
# Every test of forcenav, as the README's one test command:
#   1. the Rust workspace, in the release profile, so that it reuses every dependency the
#      main job (`cargo run --release -- paper`) built;
#   2. the Python package (python/) and its MuJoCo examples (examples/mujoco/), in a venv
#      under target/python-venv that python/test.sh creates and fills from
#      python/requirements-test.txt.
# A missing Python or a failed install fails the command: nothing is skipped.
set -euo pipefail
cd "$(dirname "$0")"
# forcenav-py (python/) has no Rust tests (its tests are pytest's, below); leaving it out keeps
# numpy's and pyo3's features out of this build, which then shares every crate the main job
# built (the feature pins in crates/forcenav-sim/Cargo.toml do the same for dev-dependencies).
cargo test --workspace --exclude forcenav-py --release "$@"
bash python/test.sh
