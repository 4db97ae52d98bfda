# What the Cortex-M toolchain files share: arm-none-eabi-gcc for a bare-metal ARM core. The
# file that includes this sets alsm_core_flags (the gcc flags of the core) and
# alsm_core_rust_target (the Rust target of libalsm.a for it).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_C_FLAGS_INIT "${alsm_core_flags}")
# The compiler checks cannot link an image without a startup file and a linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(ALSM_RUST_TARGET "${alsm_core_rust_target}" CACHE STRING "Rust target triple of libalsm.a")
