# Toolchain file for a Cortex-M4F (hard float): arm-none-eabi-gcc, and libalsm.a built for
# the Rust target thumbv7em-none-eabihf. A Cortex-M7 with a single-precision FPU can use the
# same target with its own -mcpu. Use: cmake -DCMAKE_TOOLCHAIN_FILE=<alsm>/cmake/cortex-m4f.cmake
set(alsm_core_flags "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(alsm_core_rust_target thumbv7em-none-eabihf)
include("${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake")
