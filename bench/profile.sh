#!/usr/bin/env bash
# Where alsm_step's and alsm_reward's instructions go on Cortex-M: an exact per-instruction
# profile of the firmware examples (c_examples/firmware, the trace of bench/embedded.sh),
# attributed to source lines of the library.
#
# QEMU logs every translated block's instructions (-d in_asm) and every block it executes
# (-d exec, nochain, so that each execution is logged); without -icount a block runs whole
# (interrupts are taken between blocks, and these images take none), so the count of an
# instruction is the count of its block. Each executed instruction of the library is
# credited to the API function whose entry was executed last (library code runs only
# inside API calls); the firmware's own C code is left out, libgcc's helpers (the soft
# 64-bit multiply, soft float) are kept and named by symbol. A line-tables build of the
# library (CARGO_PROFILE_RELEASE_DEBUG=line-tables-only, which does not change the
# generated code) lets addr2line name the innermost inlined function and line of each
# instruction.
#
# Prints, per image and API call: the instructions per call (beside bench/embedded.sh's
# committed figure, which should agree up to its SysTick resolution and the firmware's
# timing code), then the shares by source file, by function and by line; then the minimal
# application's flash by symbol. Writes <build>/<image>.profile.csv (api, file, line,
# function, instructions per call) for plotting.
#
#   bench/profile.sh [f32|fixed|m0|m0-lean|m0-small ...]
#                                         default: f32, fixed and m0 (f32 and fixed on the
#                                         M4F, fixed on the M0), each a one-arithmetic build
#                                         with the state check; m0-lean: the M0's without it;
#                                         m0-small: that one in the cargo profile small
#   TOP=20 bench/profile.sh               rows per table (default 12)
#   REPORT_ONLY=1 bench/profile.sh        the tables again from the last run's counts
#
# Needs scripts/setup.sh's toolchain. One image's log is several gigabytes, streamed
# through awk, not stored: a few minutes per image.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${BUILD:-$root/target/profile}"
top="${TOP:-12}"
export CARGO_PROFILE_RELEASE_DEBUG=line-tables-only CARGO_PROFILE_SMALL_DEBUG=line-tables-only
# shellcheck source=bench/common/minimal_app.sh
source "$root/bench/common/minimal_app.sh"

# name | cargo features | machine | image | Rust target | arithmetic [| cargo profile, release if none]
images=(
  "f32|--no-default-features --features f32,integrity|mps2-an386|mps2-an386-f32.elf|thumbv7em-none-eabihf|F32"
  "fixed|--no-default-features --features fixed,integrity|mps2-an386|mps2-an386-fixed.elf|thumbv7em-none-eabihf|FIXED"
  "m0|--no-default-features --features fixed,integrity|microbit|microbit-fixed.elf|thumbv6m-none-eabi|FIXED"
  "m0-lean|--no-default-features --features fixed|microbit|microbit-fixed.elf|thumbv6m-none-eabi|FIXED"
  "m0-small|--no-default-features --features fixed|microbit|microbit-fixed.elf|thumbv6m-none-eabi|FIXED|small"
)
wanted=("$@")
[ ${#wanted[@]} -eq 0 ] && wanted=(f32 fixed m0)

for spec in "${images[@]}"; do
  IFS='|' read -r name features machine image rust arith profile <<<"$spec"
  profile="${profile:-release}"
  [[ " ${wanted[*]} " == *" $name "* ]] || continue
  # Each build of the library has its own cargo directory: the images of one build link
  # that build's libalsm.a.
  out="$build/$name"
  mkdir -p "$out"
  counts="$out/$name.blocks"
  elf="$out/$image"
  # The build and the QEMU run (skipped with REPORT_ONLY when their counts exist).
  if [ -n "${REPORT_ONLY:-}" ] && [ -f "$counts" ]; then
    echo "[$name] reading the counts of the last run ($counts)" >&2
  else
  echo "[$name] building $image with line tables" >&2
  make -s -C "$root/c_examples/firmware" BUILD="$out" CARGO_TARGET_DIR="$build/cargo-$name" \
    CAPI_FEATURES="$features" CAPI_PROFILE="$profile" "$out/$image" >/dev/null

  # Entry addresses of the API (Thumb symbols have bit 0 set; the PC has not).
  entries="$(arm-none-eabi-nm "$elf" | python3 -c '
import sys
rows = (l.split() for l in sys.stdin)
print(",".join("%08x=%s" % (int(r[0], 16) & ~1, r[2]) for r in rows
               if len(r) == 3 and r[1] == "T" and r[2].startswith("alsm_")))')"

  echo "[$name] running $image in QEMU with the execution log" >&2
  # The log goes through a FIFO, so that the firmware's own output stays apart.
  fifo="$out/$name.log"
  rm -f "$fifo" && mkfifo "$fifo"
  mawk -v entries="$entries" '
      BEGIN {
        n = split(entries, e, ",")
        for (i = 1; i <= n; i++) { split(e[i], kv, "="); entry[kv[1]] = kv[2] }
        cur = "-"
      }
      /^IN:/ { block = ""; next }
      /^0x[0-9a-f]+:/ {
        a = substr($1, 3, 8)
        if (block == "") { block = a; fresh = !(a in insns); if (fresh) insns[a] = "" }
        if (fresh) insns[block] = insns[block] " " a
        next
      }
      /^Trace/ {
        split($4, f, "/"); pc = f[2]
        if (pc in entry) { cur = entry[pc]; calls[cur]++ }
        runs[cur " " pc]++
        next
      }
      END {
        for (k in calls) print "calls", k, calls[k]
        for (k in runs) print "runs", k, runs[k]
        for (b in insns) print "block", b, insns[b]
      }' <"$fifo" >"$counts" &
  timeout 3600 qemu-system-arm -machine "$machine" $([[ $machine == mps2* ]] && echo -cpu cortex-m4) \
    -nographic -semihosting-config enable=on,target=native -d in_asm,exec,nochain -D "$fifo" \
    -kernel "$elf" >"$out/$name.stdout" 2>&1 </dev/null
  wait
  rm -f "$fifo"
  if ! grep -q "^checksum final" "$out/$name.stdout"; then
    echo "[$name] the firmware did not finish:" >&2; tail -5 "$out/$name.stdout" >&2; exit 1
  fi
  fi # REPORT_ONLY

  python3 - "$counts" "$elf" "$out/$image.profile.csv" "$top" "$name" "$root/bench/embedded.baseline" <<'PY'
import collections, re, subprocess, sys
counts_path, elf, csv_path, top, name, baseline_path = sys.argv[1:7]
top = int(top)
calls, runs, blocks = {}, collections.Counter(), {}
for line in open(counts_path):
    f = line.split()
    if f[0] == "calls":
        calls[f[1]] = int(f[2])
    elif f[0] == "runs":
        runs[(f[1], f[2])] += int(f[3])
    elif f[0] == "block":
        blocks[f[1]] = f[2:]
# Instruction executions per (api, address).
per = collections.Counter()
for (api, pc), n in runs.items():
    if api == "-":
        continue
    for a in blocks.get(pc, []):
        per[(api, int(a, 16))] += n
addrs = sorted({a for _, a in per})
# addr2line: innermost inlined frame of each address (file, line, function); -a marks the
# start of each answer.
res = subprocess.run(["arm-none-eabi-addr2line", "-a", "-f", "-i", "-C", "-e", elf],
                     input="\n".join("%x" % a for a in addrs), capture_output=True, text=True).stdout
where, cur = {}, None
lines = res.splitlines()
i = 0
while i < len(lines):
    if re.fullmatch(r"0x[0-9a-f]+", lines[i]):
        cur = int(lines[i], 16); i += 1
        func, loc = lines[i], lines[i + 1]; i += 2
        if cur not in where:
            where[cur] = (func, loc)  # the first frame printed is the innermost
    else:
        i += 1
syms = []
for l in subprocess.run(["arm-none-eabi-nm", "-n", "-C", elf], capture_output=True, text=True).stdout.splitlines():
    f = l.split(maxsplit=2)
    if len(f) == 3 and f[1] in "tT":
        syms.append((int(f[0], 16) & ~1, f[2]))
def symbol(a):
    best = "?"
    for s, n in syms:
        if s <= a: best = n
        else: break
    return best
def short_fn(fn):
    fn = re.sub(r"::h[0-9a-f]{16}$", "", fn)
    fn = re.sub(r"<[^<>]*>", "", fn) if len(fn) > 60 else fn
    return fn
rows = collections.defaultdict(collections.Counter)  # api -> (file, line, func) -> n
for (api, a), n in per.items():
    func, loc = where.get(a, ("??", "??:0"))
    path, _, line = loc.rpartition(":")
    line = line.split()[0] if line and line[0].isdigit() else "0"
    if path.endswith(".c") or path.endswith(".h"):
        continue  # the firmware's own code
    if path in ("??", ""):
        path, func, line = "(libgcc)", symbol(a), "0"
    else:
        m = re.search(r"(?:^|/)(src/.*|library/.*|\.cargo/registry/src/[^/]+/(.*))$", path)
        if m:
            path = m.group(2) or m.group(1)
    rows[api][(path, int(line), short_fn(func))] += n
# bench/embedded.sh's committed figures for this build and image (its run uses -icount;
# this one cannot, see above, so the firmware's own SysTick figures are not comparable).
key = {"f32": "f32.mps2-an386-f32", "fixed": "fixed.mps2-an386-fixed", "m0": "fixed.microbit-fixed",
       "m0-lean": "fixed-lean.microbit-fixed", "m0-small": "fixed-small.microbit-fixed"}[name]
baseline = dict(l.strip().split("=", 1) for l in open(baseline_path) if "=" in l)
firmware = {"alsm_step": baseline.get(key + ".instr_step", "?"),
            "alsm_reward": baseline.get(key + ".instr_reward", "?")}
with open(csv_path, "w") as out:
    out.write("api,file,line,function,instructions_per_call\n")
    for api in sorted(rows):
        for (path, line, fn), n in sorted(rows[api].items(), key=lambda kv: -kv[1]):
            out.write('%s,%s,%d,"%s",%.1f\n' % (api, path, line, fn.replace('"', "'"), n / calls[api]))
for api in ("alsm_step", "alsm_reward"):
    if api not in rows:
        continue
    r, k = rows[api], calls[api]
    total = sum(r.values())
    print("\n== %s %s: %d calls, %.0f library instructions per call (bench/embedded.baseline: %s)"
          % (name, api, k, total / k, firmware.get(api, "?")))
    for title, key in (("file", lambda t: t[0]), ("function", lambda t: t[2]),
                       ("line", lambda t: "%s:%d" % (t[0], t[1]))):
        agg = collections.Counter()
        for t, n in r.items():
            agg[key(t)] += n
        print("  by %s:" % title)
        for what, n in agg.most_common(top):
            print("    %8.0f %5.1f %%  %s" % (n / k, 100 * n / total, what[:110]))
PY

  # Where the minimal application's library flash goes (bench/embedded.sh's min_flash), by
  # symbol: the API functions hold what they inline.
  link_minimal_app "$rust" "ALSM_ARITHMETIC_$arith" "$build/cargo-$name/$rust/$profile/libalsm.a" \
    "$out/min-$image"
  echo
  echo "== $name minimal application: library flash by symbol (bytes)"
  arm-none-eabi-nm -S -C --size-sort "$out/min-$image" | python3 -c '
import re, sys
top = int(sys.argv[1])
rows = []
for line in sys.stdin:
    f = line.split(maxsplit=3)
    if len(f) == 4 and f[2] in "tTrR" and f[3] not in ("entry", "sink", "sto", "net"):
        rows.append((int(f[1], 16), re.sub(r"::h[0-9a-f]{16}$", "", f[3].strip())))
total = sum(n for n, _ in rows)
for n, what in sorted(rows, reverse=True)[:top]:
    print("    %6d %5.1f %%  %s" % (n, 100 * n / total, what[:100]))
print("    %6d in %d symbols" % (total, len(rows)))' "$top"
done
