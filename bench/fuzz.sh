#!/usr/bin/env bash
# Runs each cargo-fuzz target for a set time and prints its executions and findings.
#   bench/fuzz.sh [SECONDS_PER_TARGET]   (default 60; CI runs 60)
# Needs nightly and cargo-fuzz (scripts/setup.sh). Exits non-zero if any target found
# something; the reproducer is then in fuzz/artifacts/TARGET/.
set -euo pipefail
secs=${1:-${FUZZ_SECONDS:-60}}
cd "$(dirname "$0")/../fuzz"
mkdir -p corpus/calls corpus/load
# The load target's seeds: valid blobs, so that it starts past the magic and the CRC.
cargo +nightly run --quiet --bin make_seeds -- corpus/load
cargo +nightly fuzz build >/dev/null 2>&1 || cargo +nightly fuzz build
total_findings=0
for target in calls load; do
  rm -rf "artifacts/$target"
  log=$(mktemp)
  status=0
  cargo +nightly fuzz run "$target" "corpus/$target" -- \
    -max_total_time="$secs" -timeout=20 -print_final_stats=1 >"$log" 2>&1 || status=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  if [ -z "$execs" ]; then
    execs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  fi
  findings=$(find "artifacts/$target" -type f 2>/dev/null | wc -l)
  if [ "$status" -ne 0 ] && [ "$findings" -eq 0 ]; then
    findings=1 # a failure without an artifact is still a finding
  fi
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  echo "fuzz target $target: ${secs} s, ${execs:-0} executions, $findings findings (${cov:-cov: ?}, exit $status)"
  if [ "$findings" -ne 0 ]; then
    tail -40 "$log"
  fi
  rm -f "$log"
  total_findings=$((total_findings + findings))
done
echo "fuzz findings total: $total_findings"
[ "$total_findings" -eq 0 ]
