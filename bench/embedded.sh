#!/usr/bin/env bash
# Footprint and speed of alsm on Cortex-M, under QEMU, for each build of the C library:
# `default` (every feature), `f32` (--no-default-features --features f32,integrity) and
# `fixed` (the same with fixed), and `f32-lean` and `fixed-lean`, the same without the state
# check (--features f32, --features fixed), and `f32-small` and `fixed-small`, the lean ones
# in the size-optimised cargo profile `small` (capi/Cargo.toml). Per build and firmware
# image: sizeof(alsm_t), the library's flash in the example firmware (text + rodata of
# libalsm.a's members in the linked image, and of that the reservoir tables), the
# library's flash in the minimal application (bench/minimal_app.c: config, init,
# set_target, step, reward, predict; --gc-sections), RAM (data + bss), peak stack
# (painted), and instructions per alsm_step / alsm_reward (QEMU -icount shift=0, SysTick:
# 40 instructions per tick on mps2-an386 at 25 MHz, 62.5 on microbit at 16 MHz). The trace
# is the firmware examples' (4 objects, 150 neurons, 7200 steps, 16 rewards). Every figure
# is exact and repeatable.
#
#   bench/embedded.sh            print the table
#   bench/embedded.sh --check    and fail if a figure is more than 10 % above
#                                bench/embedded.baseline (TOLERANCE=1.10)
#   bench/embedded.sh --update   and write the figures as the new baseline
#
# Needs scripts/setup.sh's toolchain (the Cortex-M Rust targets, gcc-arm-none-eabi,
# qemu-system-arm); python3 parses the link maps. The three builds share one cargo target
# directory, capi/target (that of a plain `cargo build --manifest-path capi/Cargo.toml`;
# CAPI_TARGET_DIR sets another), so the core is compiled once per Cortex-M target and each
# build adds only the two small C-ABI crates. The default build comes last, so the
# libalsm.a left in that directory is the default one.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-$root/target/embedded-bench}"
mode="${1:-}"
tolerance="${TOLERANCE:-1.10}"
baseline="$root/bench/embedded.baseline"
cargo_dir="${CAPI_TARGET_DIR:-$root/capi/target}"
# shellcheck source=bench/common/minimal_app.sh
source "$root/bench/common/minimal_app.sh"

# build name, cargo feature flags, cargo profile, and its images (machine:image)
builds=(
  "f32|--no-default-features --features f32,integrity|release|mps2-an386:mps2-an386-f32.elf"
  "fixed|--no-default-features --features fixed,integrity|release|mps2-an386:mps2-an386-fixed.elf microbit:microbit-fixed.elf"
  "f32-lean|--no-default-features --features f32|release|mps2-an386:mps2-an386-f32.elf"
  "fixed-lean|--no-default-features --features fixed|release|mps2-an386:mps2-an386-fixed.elf microbit:microbit-fixed.elf"
  "f32-small|--no-default-features --features f32|small|mps2-an386:mps2-an386-f32.elf"
  "fixed-small|--no-default-features --features fixed|small|mps2-an386:mps2-an386-fixed.elf microbit:microbit-fixed.elf"
  "default||release|mps2-an386:mps2-an386-f32.elf mps2-an386:mps2-an386-fixed.elf microbit:microbit-fixed.elf"
)

lib_flash() { # map elf -> "library flash, of which tables"
  python3 - "$1" "$2" <<'PY'
import re, subprocess, sys
text = open(sys.argv[1]).read()
# Input sections of libalsm.a members placed in the image: ".text.x 0xADDR 0xSIZE path/libalsm.a(member.o)"
total = 0
for m in re.finditer(r'^ (\.(?:text|rodata)[^\s]*)\s*\n?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S*libalsm\.a\(\S+\))', text, re.M):
    if int(m.group(2), 16) != 0:
        total += int(m.group(3), 16)
syms = subprocess.run(['arm-none-eabi-readelf', '-sW', sys.argv[2]], capture_output=True, text=True).stdout
tables = 0
for line in syms.splitlines():
    f = line.split()
    if len(f) >= 8 and re.search(r'flash9generated\d+(TARGETS|WEIGHTS|INPUT_TARGETS|INPUT_WEIGHTS)', f[7]):
        tables += int(f[2], 0) if f[2].startswith('0x') else int(f[2])
print(total, tables)
PY
}

run() { # machine elf
  local cpu=()
  [[ $1 == mps2* ]] && cpu=(-cpu cortex-m4)
  timeout 600 qemu-system-arm -machine "$1" "${cpu[@]}" -nographic \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$2" 2>&1 </dev/null
}

# Build everything first (each build overwrites the libalsm.a of the shared target dir, so
# its images and minimal applications are linked before the next build starts).
trace="$build/f32/trace.h" # made by the first build's make, used by the others
n_builds=${#builds[@]}
i=0
for spec in "${builds[@]}"; do
  IFS='|' read -r name features profile images <<<"$spec"
  i=$((i + 1))
  echo "[$i/$n_builds] building the $name library and its images" >&2
  out="$build/$name"
  mkdir -p "$out"
  targets=()
  for im in $images; do targets+=("$out/${im#*:}"); done
  [ -f "$trace" ] && targets+=("TRACE=$trace")
  make -s -C "$root/c_examples/firmware" BUILD="$out" CARGO_TARGET_DIR="$cargo_dir" \
    CAPI_FEATURES="$features" CAPI_PROFILE="$profile" "${targets[@]}" >/dev/null
  for im in $images; do
    image="${im#*:}"
    rust=thumbv7em-none-eabihf; [[ $image == microbit* ]] && rust=thumbv6m-none-eabi
    arith=ALSM_ARITHMETIC_F32; [[ $image == *fixed* ]] && arith=ALSM_ARITHMETIC_FIXED
    link_minimal_app "$rust" "$arith" "$cargo_dir/$rust/$profile/libalsm.a" "$out/min-$image" \
      -Wl,-Map="$out/min-$image.map"
  done
done

measured="$(mktemp)"
trap 'rm -f "$measured"' EXIT
printf '%-10s %-22s %7s %10s %9s %9s %7s %7s %11s %13s\n' build image alsm_t lib_flash "(tables)" min_flash ram stack instr/step instr/reward
for spec in "${builds[@]}"; do
  IFS='|' read -r name _ _ images <<<"$spec"
  out="$build/$name"
  for im in $images; do
    machine="${im%%:*}"; image="${im#*:}"
    echo "running $name/$image in QEMU" >&2
    bench_line="$(run "$machine" "$out/$image" | grep '^bench ')"
    get() { sed -E "s/.* $1 ([0-9]+).*/\1/" <<<"$bench_line"; }
    read -r flash tables < <(lib_flash "$out/$image.map" "$out/$image")
    read -r min_flash _ < <(lib_flash "$out/min-$image.map" "$out/min-$image")
    ram="$(arm-none-eabi-size -A "$out/$image" | awk '$1==".data"||$1==".bss"{s+=$2} END{print s}')"
    stack="$(get stack_peak_bytes)"; step="$(get instructions_per_step)"; reward="$(get instructions_per_reward)"
    printf '%-10s %-22s %7s %10s %9s %9s %7s %7s %11s %13s\n' "$name" "$image" "$(get state_bytes)" \
      "$flash" "($tables)" "$min_flash" "$ram" "$stack" "$step" "$reward"
    key="$name.${image%.elf}"
    printf '%s.lib_flash=%s\n%s.min_flash=%s\n%s.stack=%s\n%s.instr_step=%s\n%s.instr_reward=%s\n' \
      "$key" "$flash" "$key" "$min_flash" "$key" "$stack" "$key" "$step" "$key" "$reward" >>"$measured"
  done
done
cat <<'TXT'

Targets: M4F f32 <= 11000 instructions/step; M4F fixed <= 20000; M0 fixed <= 25000 per
step and per reward; alsm_t <= 12 KiB (12288 B); library <= 20 KiB flash with one
arithmetic. Sizes in bytes; lib_flash = the library in the example firmware, min_flash = in
the minimal application; ram = the whole image's .data + .bss (alsm_t is in .bss); stack =
peak of the whole firmware (main + library).
TXT

case "$mode" in
  --update)
    { echo "# bench/embedded.sh --update: the figures --check compares with (x$tolerance)"; cat "$measured"; } >"$baseline"
    echo "baseline updated: $baseline"
    ;;
  --check)
    status=0
    while IFS='=' read -r key value; do
      base="$(sed -n "s/^${key//./\\.}=//p" "$baseline")"
      if [ -z "$base" ]; then
        echo "FAIL: $key has no baseline (run bench/embedded.sh --update)" >&2; status=1; continue
      fi
      if awk -v v="$value" -v b="$base" -v t="$tolerance" 'BEGIN {exit !(v > b * t)}'; then
        echo "FAIL: $key = $value, more than x$tolerance its baseline $base" >&2; status=1
      fi
    done <"$measured"
    [ $status = 0 ] && echo "embedded: every figure within x$tolerance of bench/embedded.baseline"
    exit $status
    ;;
  "") ;;
  *) echo "usage: bench/embedded.sh [--check | --update]" >&2; exit 2 ;;
esac
