#!/usr/bin/env bash
# The reliability checks of docs/reliability.md that `cargo test` does not run itself:
# Miri, each fuzz target for FUZZ_SECONDS (default 60), and the 10^7-step soak in release.
# (The sanitizer, power-loss, no-panic and short soak tests are part of `cargo test`.)
set -euo pipefail
cd "$(dirname "$0")/.."

# Miri interprets every step; the integration tests take hours under it, so CI runs the core
# and FFI unit tests only (--lib). MIRI_ALL=1 adds the integration tests.
echo "== miri (core and FFI unit tests)"
if [ "${MIRI_ALL:-0}" = 1 ]; then
  cargo +nightly miri test --features soft-float --lib --tests
else
  cargo +nightly miri test --features soft-float --lib
fi

echo "== fuzz: each target for ${FUZZ_SECONDS:-60} s"
bash bench/fuzz.sh "${FUZZ_SECONDS:-60}"

echo "== soak: 10^7 steps in release"
cargo test --release --test soak -- --ignored soak_ten --nocapture
