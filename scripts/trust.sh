#!/usr/bin/env bash
# The reliability checks of docs/reliability.md that `cargo test` does not run itself:
# Miri, each fuzz target for FUZZ_SECONDS (default 60), and the 10^7-step soak in release.
# (The sanitizer, power-loss, no-panic and short soak tests are part of `cargo test`.)
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== miri (core and FFI unit tests, integration tests that spawn nothing)"
cargo +nightly miri test --features soft-float --lib --tests

echo "== fuzz: each target for ${FUZZ_SECONDS:-60} s"
bash bench/fuzz.sh "${FUZZ_SECONDS:-60}"

echo "== soak: 10^7 steps in release"
cargo test --release --test soak -- --ignored soak_ten --nocapture
