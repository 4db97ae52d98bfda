#!/usr/bin/env bash
# Runs each cargo-fuzz target for a set time, or to a stated total of executions, and prints
# its executions and findings.
#   bench/fuzz.sh [SECONDS_PER_TARGET]   (default 60; CI runs 60)
#   FUZZ_TOTAL=10000000 bench/fuzz.sh    (that many executions over all targets, split evenly)
#   FUZZ_TOTAL=10000000 FUZZ_SHARES=calls:10,state:20,load:70 FUZZ_PARALLEL=1 bench/fuzz.sh
#     (the total split by per-cent shares, which must add up to 100, the targets run side by
#     side: a target's speed differs by a factor of five, so an even split waits on the slowest)
# Needs nightly and cargo-fuzz (scripts/setup.sh). Exits 1 if any target found something
# (the reproducer is then in fuzz/artifacts/TARGET/), 3 if a target was interrupted by a
# signal before its limit without a finding.
set -euo pipefail
secs=${1:-${FUZZ_SECONDS:-60}}
targets=(calls state load)
total=${FUZZ_TOTAL:-}
# The limit libFuzzer gets for a target: -runs counts executions (inputs run), so with a total
# each target runs its share however long it takes.
limit_of() {
  if [ -z "$total" ]; then
    echo "-max_total_time=$secs"
  elif [ -n "${FUZZ_SHARES:-}" ]; then
    local percent
    percent=$(tr ',' '\n' <<<"$FUZZ_SHARES" | sed -n "s/^$1://p")
    echo "-runs=$(( (total * ${percent:?no share for $1 in FUZZ_SHARES} + 99) / 100 ))"
  else
    echo "-runs=$(( (total + ${#targets[@]} - 1) / ${#targets[@]} ))"
  fi
}
if [ -n "${FUZZ_SHARES:-}" ]; then
  sum=0
  for share in $(tr ',' ' ' <<<"$FUZZ_SHARES"); do sum=$((sum + ${share#*:})); done
  [ "$sum" -eq 100 ] || { echo "FUZZ_SHARES must add up to 100, not $sum" >&2; exit 2; }
fi
cd "$(dirname "$0")/../fuzz"
mkdir -p corpus/calls corpus/state corpus/load
# The load target's seeds: valid blobs, so that it starts past the magic and the CRC.
cargo +nightly run --quiet --bin make_seeds -- corpus/load
cargo +nightly fuzz build >/dev/null 2>&1 || cargo +nightly fuzz build
total_findings=0
total_execs=0
interrupted=0
run_target() { # TARGET LOG: runs one target, its libFuzzer output into LOG, and answers its exit code
  rm -rf "artifacts/$1"
  local status=0
  cargo +nightly fuzz run "$1" "corpus/$1" -- \
    "$(limit_of "$1")" -timeout=20 -print_final_stats=1 >"$2" 2>&1 || status=$?
  echo "$status" >"$2.status"
}
logs=$(mktemp -d)
if [ -n "${FUZZ_PARALLEL:-}" ]; then
  for target in "${targets[@]}"; do run_target "$target" "$logs/$target" & done
  wait
else
  for target in "${targets[@]}"; do run_target "$target" "$logs/$target"; done
fi
for target in "${targets[@]}"; do
  log="$logs/$target"
  status=$(cat "$log.status")
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  if [ -z "$execs" ]; then
    execs=$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  fi
  findings=$(find "artifacts/$target" -type f 2>/dev/null | wc -l)
  stopped=""
  if [ "$status" -ne 0 ] && [ "$findings" -eq 0 ]; then
    if grep -q 'libFuzzer: run interrupted' "$log"; then
      # Stopped by a signal (Ctrl-C, a CI timeout): not a finding, but not a whole run.
      stopped=", interrupted before its limit"
      interrupted=$((interrupted + 1))
    else
      findings=1 # a failure without an artifact is still a finding
    fi
  fi
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  echo "fuzz target $target: $(limit_of "$target"), ${execs:-0} executions, $findings findings (${cov:-cov: ?}, exit $status$stopped)"
  if [ "$findings" -ne 0 ]; then
    tail -40 "$log"
  fi
  total_findings=$((total_findings + findings))
  total_execs=$((total_execs + ${execs:-0}))
done
rm -rf "$logs"
echo "fuzz executions total: $total_execs, findings total: $total_findings"
[ "$total_findings" -eq 0 ] || exit 1
if [ "$interrupted" -ne 0 ]; then
  echo "$interrupted target(s) interrupted: the run is incomplete" >&2
  exit 3
fi
