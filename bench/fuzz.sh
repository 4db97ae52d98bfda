#!/usr/bin/env bash
# Runs each cargo-fuzz target for a set time, or to a stated total of executions, and prints
# its executions and findings.
#   bench/fuzz.sh [SECONDS_PER_TARGET]   (default 60; CI runs 60)
#   FUZZ_TOTAL=10000000 bench/fuzz.sh    (that many executions over all targets, split evenly)
# Needs nightly and cargo-fuzz (scripts/setup.sh). Exits non-zero if any target found
# something; the reproducer is then in fuzz/artifacts/TARGET/.
set -euo pipefail
secs=${1:-${FUZZ_SECONDS:-60}}
targets=(calls state load)
total=${FUZZ_TOTAL:-}
if [ -n "$total" ]; then
  # -runs counts executions (inputs run), so each target runs its share however long it takes.
  share=$(( (total + ${#targets[@]} - 1) / ${#targets[@]} ))
  limit="-runs=$share"
  what="$share runs"
else
  limit="-max_total_time=$secs"
  what="$secs s"
fi
cd "$(dirname "$0")/../fuzz"
mkdir -p corpus/calls corpus/state corpus/load
# The load target's seeds: valid blobs, so that it starts past the magic and the CRC.
cargo +nightly run --quiet --bin make_seeds -- corpus/load
cargo +nightly fuzz build >/dev/null 2>&1 || cargo +nightly fuzz build
total_findings=0
total_execs=0
for target in "${targets[@]}"; do
  rm -rf "artifacts/$target"
  log=$(mktemp)
  status=0
  cargo +nightly fuzz run "$target" "corpus/$target" -- \
    "$limit" -timeout=20 -print_final_stats=1 >"$log" 2>&1 || status=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  if [ -z "$execs" ]; then
    execs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  fi
  findings=$(find "artifacts/$target" -type f 2>/dev/null | wc -l)
  if [ "$status" -ne 0 ] && [ "$findings" -eq 0 ]; then
    findings=1 # a failure without an artifact is still a finding
  fi
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  echo "fuzz target $target: $what, ${execs:-0} executions, $findings findings (${cov:-cov: ?}, exit $status)"
  if [ "$findings" -ne 0 ]; then
    tail -40 "$log"
  fi
  rm -f "$log"
  total_findings=$((total_findings + findings))
  total_execs=$((total_execs + ${execs:-0}))
done
echo "fuzz executions total: $total_execs, findings total: $total_findings"
[ "$total_findings" -eq 0 ]
