#!/usr/bin/env bash
# The main job: the paper's full sweep (7 LR x 7 CL x 4 settings x 3 repetitions = 588
# runs), written to results/. Extra arguments go to `alsm-sim reproduce` (see --help).
#
# The simulator is built for this machine's processor (-C target-cpu=native, into
# target/native), so that the step's loops use the widest vectors it has (AVX2 or AVX-512
# on x86_64) instead of the default target's SSE2. The results are the same bit for bit:
# the step has no FMA and no reassociation, and the test command runs tests/golden.rs in
# this build too. ALSM_PORTABLE=1 builds for the default target instead (a binary to copy
# to another machine).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${ALSM_PORTABLE:-0}" = 1 ]; then
    cargo run --release -p alsm-sim -- reproduce "$@"
else
    RUSTFLAGS="${RUSTFLAGS:-} -C target-cpu=native" \
        cargo run --release -p alsm-sim --target-dir target/native -- reproduce "$@"
fi
