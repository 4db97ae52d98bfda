#!/usr/bin/env bash
# The state-integrity checks of docs/reliability.md that want a release build: the corruption
# sweep over every byte of four trained states (it prints its figures), and the glitch,
# alignment and aliasing tests again in release (`cargo test` runs them in debug, the sweep
# sampled). Needs only cargo; the short run of the `state` fuzz target is in bench/fuzz.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== integrity: corruption sweep over every byte, glitches, misaligned pointers (release) [$(date +%T)]"
cargo test --release -p alsm-ffi --test integrity -- --nocapture

echo "== integrity: pointers into the state (release) [$(date +%T)]"
cargo test --release -p alsm-ffi --lib arguments_inside_the_state
