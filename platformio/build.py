# PlatformIO build script of the alsm library (library.json's build.extraScript).
#
# The library is Rust, so PlatformIO compiles none of its files: this script runs cargo for
# the board's core and adds the resulting libalsm.a to the program's link. It needs cargo
# and the Rust target (rustup target add ...). Options in platformio.ini:
#   custom_alsm_rust_target = thumbv7em-none-eabihf  (a board whose core it does not know)
#   custom_alsm_features = fixed        (the library's cargo features; empty for all of them)
#   custom_alsm_cargo_profile = small   (release, the default, for speed; small for flash)
import os
import re
import subprocess
import sys

Import("env")  # noqa: F821 (SCons provides it)

# Rust target per ARM core; the M4/M7 entries depend on the float ABI the build uses.
SOFT_FLOAT = {
    "cortex-m0": "thumbv6m-none-eabi",
    "cortex-m0plus": "thumbv6m-none-eabi",
    "cortex-m1": "thumbv6m-none-eabi",
    "cortex-m3": "thumbv7m-none-eabi",
    "cortex-m4": "thumbv7em-none-eabi",
    "cortex-m7": "thumbv7em-none-eabi",
    "cortex-m33": "thumbv8m.main-none-eabi",
}
HARD_FLOAT = {
    "cortex-m4": "thumbv7em-none-eabihf",
    "cortex-m7": "thumbv7em-none-eabihf",
    "cortex-m33": "thumbv8m.main-none-eabihf",
}


def rust_target(env):
    """The Rust target for this build, or None for the host (platform native)."""
    chosen = env.GetProjectOption("custom_alsm_rust_target", "")
    if chosen:
        return chosen
    if env.get("PIOPLATFORM") == "native":
        return None
    cpu = env.BoardConfig().get("build.cpu", "")
    flags = env.Flatten([env.get("CCFLAGS", []), env.get("LINKFLAGS", [])])
    hard = "-mfloat-abi=hard" in flags
    target = (hard and HARD_FLOAT.get(cpu)) or SOFT_FLOAT.get(cpu)
    if not target:
        fail("no Rust target known for core %r; set custom_alsm_rust_target" % cpu)
    return target


def fail(message):
    sys.stderr.write("alsm: %s\n" % message)
    env.Exit(1)  # noqa: F821


def cargo_profile(env):
    """The cargo profile of libalsm.a: release (speed) or small (flash)."""
    profile = env.GetProjectOption("custom_alsm_cargo_profile", "release") or "release"
    if profile not in ("release", "small"):
        fail("custom_alsm_cargo_profile is release or small, not %r" % profile)
    return profile


def cargo_features(env):
    """The cargo arguments for custom_alsm_features, and the build's subdirectory for them."""
    features = env.GetProjectOption("custom_alsm_features", "").replace(" ", "")
    if not features:
        return [], ""
    # Each feature set builds in its own directory, as the CMake package does, so that
    # switching between sets keeps each one's library and header.
    return ["--no-default-features", "--features", features], "features-" + re.sub("[^a-z0-9]+", "-", features)


root = os.getcwd()  # PlatformIO runs this script from the library's directory
target = rust_target(env)  # noqa: F821
profile = cargo_profile(env)  # noqa: F821
feature_args, feature_dir = cargo_features(env)  # noqa: F821
target_dir = os.path.join(env.subst("$BUILD_DIR"), "alsm-cargo", feature_dir)  # noqa: F821
command = ["cargo", "build", "--profile", profile, "--manifest-path", os.path.join(root, "capi", "Cargo.toml"),
           "--target-dir", target_dir] + feature_args
if target:
    command += ["--target", target]
print("alsm: " + " ".join(command))
if subprocess.call(command) != 0:
    fail("cargo build of libalsm.a failed")
lib_dir = os.path.join(target_dir, target, profile) if target else os.path.join(target_dir, profile)

# The program is linked in the global environment, not in this library's own.
program_env = DefaultEnvironment()  # noqa: F821
program_env.Append(LIBPATH=[lib_dir], LIBS=["alsm"])
# The header written beside the library says which features it holds (ALSM_FEATURES). It
# goes before the library's include directory, whose committed header describes the default
# build, in the environment of the project's own sources (projenv; the library's own compiles
# nothing).
try:
    Import("projenv")  # noqa: F821
except Exception:  # a PlatformIO that does not give it to library scripts
    projenv = program_env
projenv.Prepend(CPPPATH=[os.path.join(lib_dir, "include")])  # noqa: F821
if target:
    program_env.Append(LINKFLAGS=["-Wl,--gc-sections"])
