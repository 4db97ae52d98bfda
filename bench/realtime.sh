#!/usr/bin/env bash
# alsm in real time on Cortex-M, under QEMU: the firmware examples' trace (4 objects, 150
# neurons, 7200 steps, 16 rewards, 8 test reaches) with one alsm_step per 1 ms SysTick tick
# (c_examples/firmware/realtime.c), at 64 MHz on mps2-an386 (Cortex-M4F) and 48 MHz on
# microbit (Cortex-M0). A cycle is an executed instruction: under -icount shift=0 a tick of
# 64,000 (48,000) cycles is 64,000 (48,000) instructions, as on a core that runs one
# instruction per cycle; SysTick counts 40 instructions at a time on mps2-an386, 62.5 on
# microbit, the resolution of every figure. Per image it prints the step's worst and mean
# instructions and their share of the tick, the reward's (run by the main loop between
# reaches, while no step is due), the microseconds at the stated clock, the steps that
# overran their tick (and of those, the ones that started after it), the deepest backlog of
# released steps, and the test score (correct predictions of the test reaches).
#
# Usage: bench/realtime.sh [image...]   (needs scripts/setup.sh's toolchain)
#   With no image, all three. The library is the firmware Makefile's, which takes
#   CAPI_FEATURES and CAPI_PROFILE from the environment: e.g. the size-optimised M0 library,
#     CAPI_PROFILE=small CAPI_FEATURES='--no-default-features --features fixed' \
#       BUILD=target/realtime-small bash bench/realtime.sh realtime-microbit-fixed.elf
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-$root/target/realtime-bench}"
# Each library has its own cargo directory under the build directory, so that a run of
# other features or another profile does not rebuild the default one's.
make -s -C "$root/c_examples/firmware" BUILD="$build" CARGO_TARGET_DIR="$build/cargo" realtime >/dev/null
images=("$@")
[ ${#images[@]} -eq 0 ] && images=(realtime-mps2-an386-f32.elf realtime-mps2-an386-fixed.elf \
  realtime-microbit-fixed.elf)

run() { # machine image
  local cpu=()
  [[ $1 == mps2* ]] && cpu=(-cpu cortex-m4)
  timeout 900 qemu-system-arm -machine "$1" "${cpu[@]}" -nographic \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$build/$2" 2>&1 </dev/null
}

fmt='%-30s %3s %6s | %7s %7s %6s %6s %6s | %7s %7s %6s %6s | %9s %5s %8s %7s %5s\n'
printf "$fmt" image MHz budget step_max mean "max%" "mean%" us rew_max mean "mean%" us overruns late latency backlog score
for image in "${images[@]}"; do
  case "$image" in
    *microbit*) machine=microbit ;;
    *mps2-an386*) machine=mps2-an386 ;;
    *) echo "realtime.sh: no QEMU machine for $image" >&2; exit 1 ;;
  esac
  out="$(run "$machine" "$image")"
  bench="$(grep '^bench ' <<<"$out" | tr '\n' ' ')"
  get() { sed -E "s/.* $1 ([0-9]+).*/\1/" <<<" $bench"; }
  tests="$(grep -c '^test ' <<<"$out" || true)"
  correct="$(awk '$1=="test" && $4==$6' <<<"$out" | wc -l)"
  mhz=$(( $(get core_hz) / 1000000 ))
  budget="$(get tick_instructions)"
  pct() { awk -v a="$1" -v b="$budget" 'BEGIN{printf "%.1f", 100*a/b}'; }
  us() { awk -v a="$1" -v m="$mhz" 'BEGIN{printf "%.1f", a/m}'; }
  printf "$fmt" "$image" "$mhz" "$budget" "$(get step_max)" "$(get step_mean)" "$(pct "$(get step_max)")" \
    "$(pct "$(get step_mean)")" "$(us "$(get step_mean)")" "$(get reward_max)" "$(get reward_mean)" \
    "$(pct "$(get reward_mean)")" "$(us "$(get reward_mean)")" "$(get overruns)/$(get steps)" \
    "$(get late_starts)" "$(get latency_max)" "$(get backlog_max)" "$correct/$tests"
done
cat <<'TXT'

Instructions per call (a cycle = an instruction, see c_examples/firmware/realtime.c); budget =
one 1 ms tick at the stated clock; max% and mean% = share of that budget; us = microseconds at
the stated clock. Steps run in PendSV, released by SysTick; a step overruns when it ends after
the next tick, "late" counts those that started after it, latency = the longest a step waited
from its tick to its start (instructions), backlog = the most released steps waiting at once
(1 = none waiting). Rewards run in the main loop between reaches; no step is
due meanwhile, so a reward longer than a tick delays the next reach but is not an overrun.
TXT
