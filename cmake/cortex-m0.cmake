# Toolchain file for a Cortex-M0/M0+ (no FPU): arm-none-eabi-gcc, and libalsm.a built for
# the Rust target thumbv6m-none-eabi. Use ALSM_ARITHMETIC_FIXED on this core (docs/firmware.md).
# Use: cmake -DCMAKE_TOOLCHAIN_FILE=<alsm>/cmake/cortex-m0.cmake
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-m0 -mthumb -mfloat-abi=soft")
# The compiler checks cannot link an image without a startup file and a linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(ALSM_RUST_TARGET thumbv6m-none-eabi CACHE STRING "Rust target triple of libalsm.a")
