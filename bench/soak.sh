#!/usr/bin/env bash
# The long soak: 10^8 steps (or $1) over every LR x CL setting of Table I, half with
# reach-like inputs and half with bursts at the input clamp, rewards of every kind at random
# moments, save/load round trips; every invariant checked throughout (tests/support/soak.rs).
# Then the fixed-point network: a tenth of the steps (at least 100,000 per setting), half at the
# paper's Cu and eta and half driven into saturation under every LR x CL setting.
#   bench/soak.sh [STEPS]        default 100000000
# The 10^7-step soak of the test suite is: cargo test --release --test soak -- --ignored soak_ten
set -euo pipefail
steps=${1:-100000000}
cd "$(dirname "$0")/.."
ALSM_SOAK_STEPS="$steps" cargo test --release --test soak -- --ignored soak_from_env --nocapture 2>&1 |
  grep -E '^soak|test result|panicked|FAILED'
