#!/usr/bin/env bash
# Footprint and speed of alsm on Cortex-M, under QEMU: per firmware image, sizeof(alsm_t),
# the library's flash (text + rodata of libalsm.a's members in the linked image, and of that
# the reservoir tables), RAM (data + bss), peak stack (painted), and instructions per
# alsm_step / alsm_reward (QEMU -icount shift=0, SysTick: 40 instructions per tick on
# mps2-an386 at 25 MHz, 62.5 on microbit at 16 MHz). The trace is the firmware examples'
# (4 objects, 150 neurons, 7200 steps, 16 rewards).
#
# Usage: bench/embedded.sh   (needs scripts/setup.sh's toolchain; python3 parses the maps)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-$root/target/embedded-bench}"
make -s -C "$root/c_examples/firmware" BUILD="$build" >/dev/null

run() { # machine image
  local cpu=()
  [[ $1 == mps2* ]] && cpu=(-cpu cortex-m4)
  timeout 600 qemu-system-arm -machine "$1" "${cpu[@]}" -nographic \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$build/$2" 2>&1 </dev/null
}

printf '%-22s %8s %12s %12s %9s %9s %10s %12s %14s\n' image alsm_t lib_flash "(tables)" ram stack "" instr/step instr/reward
for spec in mps2-an386:mps2-an386-f32.elf mps2-an386:mps2-an386-fixed.elf microbit:microbit-fixed.elf; do
  machine="${spec%%:*}"; image="${spec#*:}"
  bench_line="$(run "$machine" "$image" | grep '^bench ')"
  get() { sed -E "s/.* $1 ([0-9]+).*/\1/" <<<"$bench_line"; }
  read -r lib_flash tables < <(python3 - "$build/$image.map" "$build/$image" <<'PY'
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
)
  ram="$(arm-none-eabi-size -A "$build/$image" | awk '$1==".data"||$1==".bss"{s+=$2} END{print s}')"
  printf '%-22s %8s %12s %12s %9s %9s %10s %12s %14s\n' "$image" "$(get state_bytes)" "$lib_flash" "($tables)" "$ram" \
    "$(get stack_peak_bytes)" "" "$(get instructions_per_step)" "$(get instructions_per_reward)"
done
cat <<'TXT'

Targets: M4F f32 <= 11000 instructions/step; M4F fixed <= 20000; M0 fixed <= 25000 per
step and per reward; alsm_t <= 12 KiB (12288 B); library <= 20 KiB flash with one arithmetic. Sizes in bytes; ram = the whole image's .data + .bss
(alsm_t is in .bss); stack = peak of the whole firmware (main + library).
TXT
