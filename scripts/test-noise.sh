#!/usr/bin/env bash
# The background current (rule bit BACKGROUND_CURRENT, `alsm-sim --noise`): its draw, both
# networks with it, the C ABI's bit, and the simulator's flag end to end. Needs only cargo
# (and python3 for reading the JSON); safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== background current: the draw, both arithmetics, the C ABI, the flag"
cargo test --release -p alsm --lib rule::
cargo test --release -p alsm --test background
cargo test --release -p alsm-ffi --lib rule_options
cargo test --release -p alsm-sim --lib noise

# The flag end to end: the bit is recorded, and the reservoir fires at rest only with it.
sim=(cargo run --release --quiet -p alsm-sim -- run --setting A --learn-secs 5 --test-secs 3 --json)
rest() {
    "${sim[@]}" --noise "$1" | python3 -c 'import json, sys
r = json.load(sys.stdin)["run"]
print(r["rule"], r["rate_rest_hz"] > 0)'
}
[ "$(rest none)" = "0 False" ] || { echo "--noise none: expected rule 0, silent at rest"; exit 1; }
[ "$(rest thalamic)" = "128 True" ] || { echo "--noise thalamic: expected rule 128, firing at rest"; exit 1; }
echo "background current: ok"
