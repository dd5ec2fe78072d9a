#!/usr/bin/env bash
# Times the README's two set-up commands from a fresh clone, downloads included: a new clone
# of REPO (default: this repository), an empty CARGO_HOME (every crate is downloaded) and no
# pip cache. Run it on an otherwise idle machine; it prints one line per stage.
#
#   .ci/fresh-clone-time.sh [REPO] [WORKDIR]      # WORKDIR default: a new /tmp directory
set -euo pipefail
repo=${1:-$(cd "$(dirname "$0")/.." && pwd)}
work=${2:-$(mktemp -d /tmp/forcenav-fresh.XXXXXX)}
git clone -q "$repo" "$work/clone"
export CARGO_HOME="$work/cargo-home" PIP_NO_CACHE_DIR=1
export PATH="${HOME}/.cargo/bin:$PATH"
cd "$work/clone"
t0=$(date +%s)
cargo run --release -- paper >"$work/paper.log" 2>&1
t1=$(date +%s)
./test.sh >"$work/test.log" 2>&1
t2=$(date +%s)
py=$(grep -m1 -o '^== python/test.sh: creating .* (\([0-9:]*\))' "$work/test.log" | grep -o '[0-9:]*)$' | tr -d ')' || true)
echo "main job (cargo run --release -- paper): $((t1 - t0)) s"
echo "./test.sh: $((t2 - t1)) s"
if [ -n "$py" ]; then
  tp=$(date -d "$(date -d @"$t1" +%F) $py" +%s)
  echo "  Rust tests: $((tp - t1)) s; Python (python/test.sh): $((t2 - tp)) s"
fi
grep '^== python/test.sh' "$work/test.log" | sed 's/^/  /'
echo "logs in $work"
