# Toolchain file for a Cortex-M0/M0+ (no FPU): arm-none-eabi-gcc, and libalsm.a built for
# the Rust target thumbv6m-none-eabi. Use ALSM_ARITHMETIC_FIXED on this core (docs/firmware.md).
# Use: cmake -DCMAKE_TOOLCHAIN_FILE=<alsm>/cmake/cortex-m0.cmake
set(alsm_core_flags "-mcpu=cortex-m0 -mthumb -mfloat-abi=soft")
set(alsm_core_rust_target thumbv6m-none-eabi)
include("${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake")
