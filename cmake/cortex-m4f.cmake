# Toolchain file for a Cortex-M4F (hard float): arm-none-eabi-gcc, and libalsm.a built for
# the Rust target thumbv7em-none-eabihf. Also right for the Cortex-M7 with a single-precision
# FPU if -mcpu is changed. Use: cmake -DCMAKE_TOOLCHAIN_FILE=<alsm>/cmake/cortex-m4f.cmake
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
# The compiler checks cannot link an image without a startup file and a linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(ALSM_RUST_TARGET thumbv7em-none-eabihf CACHE STRING "Rust target triple of libalsm.a")
