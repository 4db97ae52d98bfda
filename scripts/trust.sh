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
#
# Miri runs one test at a time, so the tests are split in two shards that run side by side
# on one build (cargo holds its lock while it builds, not while tests run). Each shard lists
# every test of each crate and takes every other one by name, so the two run them all; each
# checks that its run counted as many tests as it named.
echo "== miri (the core's and the C ABI's unit tests), two shards side by side [$(date +%T)]"
miri=(cargo +nightly miri test --features soft-float --lib --target-dir target/miri)
ignored=()
[ "${MIRI_ALL:-0}" = 1 ] && ignored=(--include-ignored)
mkdir -p target
cargo +nightly miri setup >/dev/null
for crate in alsm alsm-ffi; do
  "${miri[@]}" -p "$crate" --no-run
done
miri_shard() { # shard number (0 or 1)
  local k=$1 prefix="target/miri-shard-$1" crate i list out counted
  local -a tests mine
  for crate in alsm alsm-ffi; do
    list="$prefix.$crate.list"
    out="$prefix.$crate.out"
    "${miri[@]}" -p "$crate" -q -- --list --format terse >"$list" || return 1
    mapfile -t tests < <(sed -n 's/: test$//p' "$list" | sort)
    [ ${#tests[@]} -gt 1 ] || { echo "FAILED: no tests listed for $crate"; return 1; }
    mine=()
    for i in "${!tests[@]}"; do
      [ $((i % 2)) = "$k" ] && mine+=("${tests[$i]}")
    done
    echo "shard $k: ${#mine[@]} of the ${#tests[@]} tests of $crate [$(date +%T)]"
    "${miri[@]}" -p "$crate" -- --exact "${ignored[@]}" "${mine[@]}" >"$out" 2>&1 \
      || { cat "$out"; return 1; }
    cat "$out"
    # "test result: ok. P passed; 0 failed; I ignored; ...": P + I must be every test named.
    counted=$(sed -nE 's/^test result: ok\. ([0-9]+) passed; 0 failed; ([0-9]+) ignored.*/\1 \2/p' "$out" \
      | awk '{s += $1 + $2} END {print s + 0}')
    [ "$counted" = ${#mine[@]} ] || { echo "FAILED: $crate shard $k ran $counted of ${#mine[@]} tests"; return 1; }
  done
}
miri_shard 0 >target/miri-shard-0.log 2>&1 &
first=$!
status=0
miri_shard 1 >target/miri-shard-1.log 2>&1 || status=1
wait "$first" || status=1
cat target/miri-shard-0.log target/miri-shard-1.log
[ $status = 0 ] || { echo "FAILED: a Miri shard failed (logs above)"; exit 1; }

echo "== fuzz: each target for ${FUZZ_SECONDS:-60} s, side by side [$(date +%T)]"
FUZZ_PARALLEL=1 bash bench/fuzz.sh "${FUZZ_SECONDS:-60}"

echo "== soak: 10^7 steps in release [$(date +%T)]"
cargo test --release --test soak -- --ignored soak_ten --nocapture
