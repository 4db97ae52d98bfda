# PlatformIO build script of the alsm library (library.json's build.extraScript).
#
# The library is Rust, so PlatformIO compiles none of its files: this script runs cargo for
# the board's core and adds the resulting libalsm.a to the program's link. It needs cargo
# and the Rust target (rustup target add ...). A board whose core it does not know can name
# the target in platformio.ini:  custom_alsm_rust_target = thumbv7em-none-eabihf
import os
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


root = os.getcwd()  # PlatformIO runs this script from the library's directory
target = rust_target(env)  # noqa: F821
target_dir = os.path.join(env.subst("$BUILD_DIR"), "alsm-cargo")  # noqa: F821
command = ["cargo", "build", "--release", "--manifest-path", os.path.join(root, "capi", "Cargo.toml"),
           "--target-dir", target_dir]
if target:
    command += ["--target", target]
print("alsm: " + " ".join(command))
if subprocess.call(command) != 0:
    fail("cargo build of libalsm.a failed")
lib_dir = os.path.join(target_dir, target, "release") if target else os.path.join(target_dir, "release")

# The program is linked in the global environment, not in this library's own.
program_env = DefaultEnvironment()  # noqa: F821
program_env.Append(LIBPATH=[lib_dir], LIBS=["alsm"])
if target:
    program_env.Append(LINKFLAGS=["-Wl,--gc-sections"])
