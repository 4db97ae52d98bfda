#!/usr/bin/env bash
# The regression guard that times nothing: instructions per step of the 150-neuron,
# 4-object step (the peer workload, testing mode), counted by valgrind's callgrind on the
# portable release build, compared with bench/icount.baseline.
#
#   bench/icount.sh            check: fails if Ir/step exceeds the baseline by more than 25 %
#   bench/icount.sh --update   write the measured figures as the new baseline
#
# Both tables are counted: the sparse default and the host's dense rows (each has its own
# line in the baseline). A count is exact and repeatable (it does not depend on machine
# load), so a change that doubles the work per step fails here even on a noisy machine. The difference of two runs
# (STEPS steps and 1 step) cancels the set-up and the input stream.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
STEPS=${STEPS:-20000}
TOLERANCE=${TOLERANCE:-1.25}
command -v valgrind >/dev/null || { echo "icount: valgrind is not installed (apt-get install valgrind)" >&2; exit 2; }
cargo build --release --example peer_alsm -q
BIN=target/release/examples/peer_alsm
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
count() {
    valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.$1.$2" "$BIN" icount "$1" "$2" >/dev/null 2>&1
    callgrind_annotate "$TMP/cg.$1.$2" | grep -m1 "PROGRAM TOTALS" | awk '{gsub(",", "", $1); print $1}'
}
status=0
# sparse: the default tables (the C ABI's and the microcontrollers'); dense: DenseTables, the
# host's HostNetwork (src/dense.rs).
for tables in sparse dense; do
    many=$(count "$STEPS" $tables)
    one=$(count 1 $tables)
    per_step=$(( (many - one) / (STEPS - 1) ))
    key=ir_per_step; [ $tables = dense ] && key=ir_per_step_dense
    echo "alsm step (N=150, M=4, F=16, FI=32, $tables tables): $per_step instructions per step"
    if [ "${1:-}" = "--update" ]; then
        echo "$key=$per_step" >> "$TMP/baseline"
        continue
    fi
    base=$(sed -n "s/^$key=//p" bench/icount.baseline)
    limit=$(awk -v b="$base" -v t="$TOLERANCE" 'BEGIN {printf "%d", b * t}')
    echo "  baseline $base, limit $limit (x$TOLERANCE)"
    if [ "$per_step" -gt "$limit" ]; then
        echo "FAIL: the step ($tables tables) does more work than the baseline allows" >&2
        status=1
    fi
done
if [ "${1:-}" = "--update" ]; then
    cp "$TMP/baseline" bench/icount.baseline
    echo "baseline updated"
    exit 0
fi
[ $status = 0 ] && echo "ok"
exit $status
