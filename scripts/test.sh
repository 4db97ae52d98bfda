#!/usr/bin/env bash
# The whole test suite, from a fresh Debian machine: installs what it needs, then checks
# formatting and lints, runs every test, and builds the library for both Cortex-M targets.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh

# Each crate is built once here, so incremental caches would only take disk (more than a
# gigabyte in the debug build alone). A full run writes several gigabytes of build products:
# the free space is printed first, so that a full disk shows as the cause and not as a
# compile error.
export CARGO_INCREMENTAL=0
echo "== free disk where the build goes: $(df -h --output=avail . | tail -n 1 | tr -d ' ') [$(date +%T)]"

echo "== format and lints [$(date +%T)]"
cargo fmt --all -- --check
cargo fmt --manifest-path capi/Cargo.toml -- --check
cargo clippy --workspace --all-targets -- -D warnings
cargo clippy --manifest-path capi/Cargo.toml -- -D warnings
cargo fmt --manifest-path python/Cargo.toml -- --check
cargo clippy --manifest-path python/Cargo.toml -- -D warnings

echo "== tests [$(date +%T)]"
cargo test --workspace
# The C ABI's unit tests again without the features they can do without (the inhibitory
# ratios, the state check): each test asserts what such a build does instead.
cargo test -p alsm-ffi --lib --no-default-features --features f32,fixed,persist,rules

bash scripts/integrity.sh

echo "== the Python package: a fresh venv, pip install ./python, pytest [$(date +%T)]"
bash scripts/test-python.sh

echo "== the sharded sweep as a Slurm array job on a one-node cluster [$(date +%T)]"
bash scripts/test-slurm.sh

echo "== the same bits with the widest vectors: golden tests built for this CPU (as scripts/reproduce.sh is) [$(date +%T)]"
RUSTFLAGS="-C target-cpu=native" cargo test --release --test golden --target-dir target/native

echo "== Cortex-M builds (the rlibs, and libalsm.a) [$(date +%T)]"
for target in thumbv7em-none-eabihf thumbv6m-none-eabi; do
  cargo build --release -p alsm -p alsm-ffi --target "$target"
  cargo build --release --manifest-path capi/Cargo.toml --target "$target"
done

echo "== the Cortex-M guard: footprint and instructions of each build against bench/embedded.baseline [$(date +%T)]"
bash scripts/test-embedded.sh

echo "== the C packages: CMake, pkg-config, the Cortex-M toolchain files [$(date +%T)]"
bash scripts/test-packaging.sh

echo "== the work per step: instructions under callgrind against bench/icount.baseline [$(date +%T)]"
bash bench/icount.sh

# Miri, fuzzing and the 10^7-step soak (docs/reliability.md).
bash scripts/trust.sh

echo "== all passed, $(du -sh . | cut -f1) on disk after the run [$(date +%T)]"
