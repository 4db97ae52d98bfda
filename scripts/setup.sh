#!/usr/bin/env bash
# Installs what the build, the tests and CI need on a fresh Debian machine.
set -euo pipefail

# ---- BEGIN trust (issue 5): miri, cargo-fuzz, sanitizers, thumbv7em no-panic check ----
# Cross target for the no-panic image check (tests/no_panic.rs) and firmware builds.
rustup target add thumbv7em-none-eabihf thumbv6m-none-eabi
# Miri (cargo +nightly miri test --features soft-float) and cargo-fuzz (bench/fuzz.sh).
rustup toolchain install nightly --profile minimal
rustup component add miri rust-src --toolchain nightly
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --version 0.13.2 --locked
# cbindgen for the header freshness check.
command -v cbindgen >/dev/null || cargo install cbindgen --version 0.29.4 --locked
# gcc with libasan/libubsan (tests/sanitizers.rs), binutils' readelf, the ARM toolchain
# (tests/no_panic.rs) and QEMU.
apt-get update
apt-get install -y --no-install-recommends gcc libc6-dev binutils \
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
# ---- END trust ----
