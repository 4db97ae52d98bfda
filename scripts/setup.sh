#!/usr/bin/env bash
# Installs everything the build, the tests and the benchmarks need on a fresh Debian 12
# machine with rustup's stable toolchain. Safe to run again: each step is skipped when its
# tool is already there.
set -euo pipefail

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# Cortex-M targets: M4F with hard float (f32 step) and M0 without an FPU (fixed-point step).
rustup target add thumbv7em-none-eabihf thumbv6m-none-eabi

# rustfmt and clippy, in case the toolchain came without them.
rustup component add rustfmt clippy

# The ARM C compiler with newlib, and QEMU for the emulated boards.
missing=()
command -v arm-none-eabi-gcc >/dev/null || missing+=(gcc-arm-none-eabi libnewlib-arm-none-eabi)
command -v qemu-system-arm >/dev/null || missing+=(qemu-system-arm)
command -v nm >/dev/null || missing+=(binutils)
command -v cc >/dev/null || missing+=(gcc)
if [ ${#missing[@]} -gt 0 ]; then
  as_root apt-get update -q
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

# The firmware Makefile and bench/embedded.sh need make and python3 (map-file parsing);
# bench/icount.sh, run by scripts/test.sh, needs valgrind.
need=()
command -v make >/dev/null || need+=(make)
command -v python3 >/dev/null || need+=(python3)
command -v valgrind >/dev/null || need+=(valgrind)
# CMake and pkg-config for scripts/test-packaging.sh (the C packages).
command -v cmake >/dev/null || need+=(cmake)
command -v pkg-config >/dev/null || need+=(pkg-config)
# A one-node Slurm for scripts/test-slurm.sh (the sharded sweep as an array job).
command -v sbatch >/dev/null || need+=(slurm-wlm munge)
if [ ${#need[@]} -gt 0 ]; then
  as_root apt-get update -q
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${need[@]}"
fi
# The Python package's tests (scripts/test-python.sh) make a venv: Debian's python3 needs
# python3-venv for that.
if ! python3 -c 'import ensurepip, venv' 2>/dev/null; then
  as_root apt-get update -q
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends python3-venv
fi
# Miri (cargo +nightly miri test --features soft-float) and cargo-fuzz (bench/fuzz.sh) need
# the nightly toolchain; the sanitizer test (ffi/tests/sanitizers.rs) needs gcc's libasan and
# libubsan (pulled in by gcc) and readelf (binutils), installed above.
rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
rustup component add miri rust-src --toolchain nightly
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --version 0.13.2 --locked
