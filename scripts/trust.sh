#!/usr/bin/env bash
# The reliability checks of docs/reliability.md that `cargo test` does not run itself:
# Miri, each fuzz target for FUZZ_SECONDS (default 60), and the 10^7-step soak in release.
# (The sanitizer, power-loss, no-panic and short soak tests are part of `cargo test`.)
set -euo pipefail
cd "$(dirname "$0")/.."

# Miri interprets every step, so a test that runs thousands of network steps takes hours
# under it. CI runs every unit test of the core and of the C ABI crate alsm-ffi (the only
# unsafe code); the long behavioural ones are marked #[cfg_attr(miri, ignore)] with their reason
# and run natively in `cargo test`. MIRI_ALL=1 runs the ignored ones too (hours).
echo "== miri (the core's and the C ABI's unit tests)"
for crate in alsm alsm-ffi; do
  if [ "${MIRI_ALL:-0}" = 1 ]; then
    cargo +nightly miri test -p "$crate" --features soft-float --lib -- --include-ignored
  else
    cargo +nightly miri test -p "$crate" --features soft-float --lib
  fi
done

echo "== fuzz: each target for ${FUZZ_SECONDS:-60} s, side by side"
FUZZ_PARALLEL=1 bash bench/fuzz.sh "${FUZZ_SECONDS:-60}"

echo "== soak: 10^7 steps in release"
cargo test --release --test soak -- --ignored soak_ten --nocapture
