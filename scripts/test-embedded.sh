#!/usr/bin/env bash
# The Cortex-M guard: builds the C library the seven ways of bench/embedded.sh (every
# feature; each arithmetic alone, with and without the state check; and without it in the
# size-optimised profile), links the example firmware and the minimal application against
# each, runs the firmware under QEMU, and fails when a flash size, peak stack or
# instruction count is more than 10 % above bench/embedded.baseline (bench/embedded.sh
# --check). Counts under QEMU's -icount are exact, so the guard times nothing and does not
# depend on machine load.
#
# Needs what scripts/setup.sh installs (the Cortex-M Rust targets, gcc-arm-none-eabi,
# qemu-system-arm, make, python3). Run it after the Cortex-M builds of scripts/test.sh: it
# shares their cargo target directory (capi/target), so each build adds only the C-ABI
# crates. After a change that moves a figure on purpose: bash bench/embedded.sh --update.
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in arm-none-eabi-gcc qemu-system-arm make python3; do
  command -v "$tool" >/dev/null || { echo "test-embedded: $tool is missing (scripts/setup.sh installs it)" >&2; exit 2; }
done
installed="$(rustup target list --installed 2>/dev/null || true)"
for target in thumbv7em-none-eabihf thumbv6m-none-eabi; do
  grep -qx "$target" <<<"$installed" || rustup target add "$target"
done
bash bench/embedded.sh --check
