#!/usr/bin/env bash
# The Python package's tests: builds and installs python/ into a fresh virtual environment
# (as a user's `pip install ./python` does: maturin from PyPI, a release build of the
# extension), then runs pytest on python/tests. Needs python3 with venv and pip
# (Debian: python3-venv) and the Rust toolchain; PyPI must be reachable. Safe to run again:
# the environment is made anew each time, the cargo build under python/target is reused.
set -euo pipefail
cd "$(dirname "$0")/.."

venv="${ALSM_PY_VENV:-target/python-venv}"
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet ./python pytest numpy

# The tests compare alsm.sim.run with the alsm-sim binary of this checkout (the debug
# build that `cargo test --workspace` has made already, wherever the target dir is).
cargo build --quiet -p alsm-sim
target_dir="$(cargo metadata --format-version 1 --no-deps |
  python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"
ALSM_SIM="$target_dir/debug/alsm-sim" "$venv/bin/python" -m pytest -q python/tests
