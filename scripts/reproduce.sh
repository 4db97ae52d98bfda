#!/usr/bin/env bash
# The main job: the paper's full sweep (7 LR x 7 CL x 4 settings x 3 repetitions = 588
# runs), written to results/. Extra arguments go to `alsm-sim reproduce` (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release -p alsm-sim -- reproduce "$@"
