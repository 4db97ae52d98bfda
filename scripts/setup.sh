#!/usr/bin/env bash
# Installs what CI needs on a fresh Debian 12 machine (see TOOLCHAIN.md).
set -euo pipefail

# ---- BEGIN firmware (issue 4): Cortex-M targets, arm-none-eabi-gcc + newlib, QEMU, cbindgen ----
rustup target add thumbv7em-none-eabihf thumbv6m-none-eabi
apt-get update
apt-get install -y --no-install-recommends gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm make python3
command -v cbindgen >/dev/null || cargo install cbindgen --version 0.29.4 --locked
# ---- END firmware ----
