#!/usr/bin/env bash
# The C packages: CMake builds libalsm.a through cargo and installs it; a separate project
# finds it with find_package(alsm) and runs on the host, and so does one that adds the
# source tree with add_subdirectory; a program builds with
# `pkg-config --cflags --libs alsm` and runs; a package of one arithmetic
# (-DALSM_FEATURES=fixed) installs its own build's header; the same consumer builds for the
# Cortex-M4F and the Cortex-M0 with the toolchain files in cmake/, and with a fixed-point-only
# M0 library of the profile small, which PlatformIO's build script (run in a stand-in for
# PlatformIO) must build the same. Everything goes to a temporary directory except the CMake
# package's cargo work, which stays in capi/target (shared with a plain cargo build).
#
# Needs cmake, pkg-config (installed here if missing, on Debian), cargo with the
# thumbv7em-none-eabihf and thumbv6m-none-eabi targets, a host cc and arm-none-eabi-gcc
# (scripts/setup.sh installs those).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }
missing=()
command -v cmake >/dev/null || missing+=(cmake)
command -v pkg-config >/dev/null || missing+=(pkg-config)
if [ ${#missing[@]} -gt 0 ]; then
  as_root apt-get update -q
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
step() { echo "== $*"; }
quiet() { "$@" >"$tmp/log" 2>&1 || { cat "$tmp/log"; echo "FAILED: $*"; exit 1; }; }

# Configures, builds and installs the library into $tmp/<name>; extra arguments go to
# the configure step (a toolchain file).
install_alsm() {
  local name=$1
  shift
  quiet cmake -S "$root" -B "$tmp/build-$name" -DCMAKE_BUILD_TYPE=Release "$@"
  quiet cmake --build "$tmp/build-$name"
  quiet cmake --install "$tmp/build-$name" --prefix "$tmp/$name"
  for f in include/alsm.h lib/libalsm.a lib/cmake/alsm/alsmConfig.cmake \
           lib/cmake/alsm/alsmConfigVersion.cmake lib/pkgconfig/alsm.pc; do
    [ -f "$tmp/$name/$f" ] || { echo "FAILED: $name install lacks $f"; exit 1; }
  done
}

# Configures and builds c_examples/cmake against the package in $tmp/<name>.
build_consumer() {
  local name=$1
  shift
  quiet cmake -S "$root/c_examples/cmake" -B "$tmp/consumer-$name" \
    -DCMAKE_PREFIX_PATH="$tmp/$name" "$@"
  quiet cmake --build "$tmp/consumer-$name"
}

# The last line of learn_two_objects is "correct <c> of 20"; chance is 10.
check_learned() {
  local out=$1 correct
  correct=$(awk '/^correct /{print $2}' <<<"$out")
  if [ -z "$correct" ] || [ "$correct" -lt 18 ]; then
    echo "$out"
    echo "FAILED: the consumer predicted ${correct:-nothing} of 20"
    exit 1
  fi
}

step "host: cmake build + install"
install_alsm host
step "host: find_package(alsm) consumer, built and run"
build_consumer host
out=$("$tmp/consumer-host/learn_two_objects")
check_learned "$out"
echo "$out" | tail -1

step "host: a project that adds the source tree with add_subdirectory, built and run"
mkdir -p "$tmp/subdir"
cat >"$tmp/subdir/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.16)
project(alsm_subdir LANGUAGES C)
add_subdirectory("$root" alsm)
add_executable(learn_two_objects "$root/c_examples/host/learn_two_objects.c")
target_link_libraries(learn_two_objects PRIVATE alsm::alsm)
CMAKE
quiet cmake -S "$tmp/subdir" -B "$tmp/subdir/build"
quiet cmake --build "$tmp/subdir/build"
check_learned "$("$tmp/subdir/build/learn_two_objects")"

step "host: a program built with pkg-config --cflags --libs alsm, run"
export PKG_CONFIG_PATH="$tmp/host/lib/pkgconfig"
header_version=$(awk '/#define ALSM_VERSION_(MAJOR|MINOR|PATCH) /{printf "%s%s", sep, $3; sep="."}' include/alsm.h)
[ "$(pkg-config --modversion alsm)" = "$header_version" ] \
  || { echo "FAILED: alsm.pc version $(pkg-config --modversion alsm), header $header_version"; exit 1; }
# shellcheck disable=SC2046 # pkg-config's output is meant to be split into arguments
cc -std=c99 -Wall -Wextra -Wpedantic -Werror c_examples/host/bad_inputs.c \
  $(pkg-config --cflags --libs alsm) -o "$tmp/bad_inputs"
quiet "$tmp/bad_inputs"
unset PKG_CONFIG_PATH

step "host: a fixed-point-only package (-DALSM_FEATURES=fixed): its header and library agree"
install_alsm fixed-only -DALSM_FEATURES=fixed
grep -qx '#define ALSM_FEATURES 2' "$tmp/fixed-only/include/alsm.h" \
  || { echo "FAILED: the fixed-only install does not carry its build's header"; exit 1; }
grep -qx '#define ALSM_FEATURES 63' "$tmp/host/include/alsm.h" \
  || { echo "FAILED: the default install's header does not name every feature"; exit 1; }
# ffi/tests/builds.c checks alsm_features() == ALSM_FEATURES and that the left-out
# arithmetic is refused with ALSM_ERR_NOT_BUILT.
export PKG_CONFIG_PATH="$tmp/fixed-only/lib/pkgconfig"
# shellcheck disable=SC2046 # pkg-config's output is meant to be split into arguments
cc -std=c99 -Wall -Wextra -Werror ffi/tests/builds.c \
  $(pkg-config --cflags --libs alsm) -o "$tmp/builds-fixed-only"
quiet "$tmp/builds-fixed-only"
unset PKG_CONFIG_PATH
step "host: the default build directory reconfigured with -DALSM_FEATURES=fixed leaves the default library alone"
quiet cmake -S "$root" -B "$tmp/build-host" -DALSM_FEATURES=fixed
quiet cmake --build "$tmp/build-host"
quiet cmake --install "$tmp/build-host" --prefix "$tmp/host-refeatured"
cargo_dir=$(sed -n 's/^ALSM_CARGO_TARGET_DIR:PATH=//p' "$tmp/build-host/CMakeCache.txt")
grep -qx '#define ALSM_FEATURES 2' "$tmp/host-refeatured/include/alsm.h" \
  || { echo "FAILED: the reconfigured build did not build its features"; exit 1; }
grep -qx '#define ALSM_FEATURES 63' "$cargo_dir/release/include/alsm.h" \
  || { echo "FAILED: the reconfigured build overwrote the default library in $cargo_dir"; exit 1; }

# Each Cortex-M package, then the consumer for that core (built, not run: it links newlib's
# stubs rather than a board's startup code). The host consumer must refuse an M4F package.
declare -A core_arch=([cortex-m4f]=v7E-M [cortex-m0]=v6S-M)
for core in cortex-m4f cortex-m0; do
  step "$core: cmake build + install, consumer built with the toolchain file"
  install_alsm "$core" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/$core.cmake"
  build_consumer "$core" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/$core.cmake"
  image="$tmp/consumer-$core/learn_two_objects"
  # (grep reads whole outputs here: with pipefail, grep -q in a pipe can fail the writer)
  grep -q 'Machine: *ARM' <<<"$(arm-none-eabi-readelf -h "$image")" \
    || { echo "FAILED: $image is not an ARM image"; exit 1; }
  grep -q ' alsm_step$' <<<"$(arm-none-eabi-readelf -sW "$image")" \
    || { echo "FAILED: $image does not contain alsm_step"; exit 1; }
  # The toolchain file's core flags reached the compiler (the architecture gcc recorded).
  grep -q "Tag_CPU_arch: ${core_arch[$core]}\$" <<<"$(arm-none-eabi-readelf -A "$image")" \
    || { echo "FAILED: $image is not built for ${core_arch[$core]}"; exit 1; }
done
# The size-optimised library through the package: a fixed-point-only M0 package of the cargo
# profile small installs the library that profile built, and the consumer links it.
step "cortex-m0, profile small, fixed point only: cmake build + install, consumer built"
install_alsm m0-small -DCMAKE_TOOLCHAIN_FILE="$root/cmake/cortex-m0.cmake" \
  -DALSM_CARGO_PROFILE=small -DALSM_FEATURES=fixed
target_dir=$(sed -n 's/^ALSM_CARGO_TARGET_DIR:PATH=//p' "$tmp/build-m0-small/CMakeCache.txt")
small_lib="$target_dir/features-fixed/thumbv6m-none-eabi/small/libalsm.a"
cmp -s "$tmp/m0-small/lib/libalsm.a" "$small_lib" \
  || { echo "FAILED: the installed library is not the small profile's ($small_lib)"; exit 1; }
build_consumer m0-small -DCMAKE_TOOLCHAIN_FILE="$root/cmake/cortex-m0.cmake"
# PlatformIO cannot run here (its platforms come from its own registry), so its build script
# runs in a stand-in for PlatformIO's environments: an M0 board whose platformio.ini asks for
# a fixed-point-only library of the profile small gets that library, the same as the CMake
# package's, in its link, and the header of that build first in its include path.
step "PlatformIO build script (stand-in environment): cortex-m0, profile small, fixed point only"
# (Inside $(...), so its failure reports on stderr; set -e then stops the script.)
standin() {
  python3 "$root/scripts/platformio-standin.py" "$root" "$tmp/pio" "$@" >"$tmp/report" 2>"$tmp/log" \
    || { cat "$tmp/log" >&2; echo "FAILED: the PlatformIO stand-in itself" >&2; return 1; }
  tail -n 1 "$tmp/report"
}
# One field of the stand-in's report: a list's items joined by spaces.
field() { python3 -c 'import json, sys; v = json.loads(sys.argv[1])[sys.argv[2]]; print(v if isinstance(v, int) else " ".join(v))' "$report" "$1"; }
expect() { [ "$(field "$1")" = "$2" ] || { cat "$tmp/log"; echo "FAILED: PlatformIO's $1 is '$(field "$1")', not '$2'"; exit 1; }; }
report=$(standin cortex-m0 custom_alsm_features=fixed custom_alsm_cargo_profile=small)
pio_lib_dir="$tmp/pio/alsm-cargo/features-fixed/thumbv6m-none-eabi/small"
expect status 0
expect LIBPATH "$pio_lib_dir"
expect LIBS alsm
expect LINKFLAGS -Wl,--gc-sections
expect CPPPATH "$pio_lib_dir/include"
grep -qx '#define ALSM_FEATURES 2' "$pio_lib_dir/include/alsm.h" \
  || { echo "FAILED: the PlatformIO build's header does not say fixed point only"; exit 1; }
cmp -s "$pio_lib_dir/libalsm.a" "$small_lib" \
  || { echo "FAILED: PlatformIO's library differs from the CMake package's of the same build"; exit 1; }
# An unknown profile and an unknown core stop the build, each with a message that names
# the option to set.
report=$(standin cortex-m0 custom_alsm_cargo_profile=fast)
expect status 1
grep -q 'release or small' "$tmp/log" || { cat "$tmp/log"; echo "FAILED: no message for the profile"; exit 1; }
report=$(standin cortex-a9)
expect status 1
grep -q 'custom_alsm_rust_target' "$tmp/log" || { cat "$tmp/log"; echo "FAILED: no message for the core"; exit 1; }
step "host consumer refuses the Cortex-M4F package"
if cmake -S c_examples/cmake -B "$tmp/consumer-mismatch" -DCMAKE_PREFIX_PATH="$tmp/cortex-m4f" \
  >"$tmp/log" 2>&1; then
  echo "FAILED: a host build accepted the Cortex-M4F package"
  exit 1
fi
grep -q '(32bit)' "$tmp/log" || { cat "$tmp/log"; exit 1; }
echo "packaging: all checks passed"
