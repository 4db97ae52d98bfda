# A project that uses the installed alsm package, as a firmware or host project would:
#
#   cmake -S c_examples/cmake -B build-consumer -DCMAKE_PREFIX_PATH=/opt/alsm
#       [-DCMAKE_TOOLCHAIN_FILE=cmake/cortex-m4f.cmake, with a prefix holding the M4F build]
#   cmake --build build-consumer
#
# It builds the host example that learns a two-object task (c_examples/host).
cmake_minimum_required(VERSION 3.16)
project(alsm_consumer LANGUAGES C)

find_package(alsm 0.1 CONFIG REQUIRED)

add_executable(learn_two_objects ../host/learn_two_objects.c)
set_target_properties(learn_two_objects PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(learn_two_objects PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(learn_two_objects PRIVATE alsm::alsm)

if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  # The example prints with printf, so on bare metal it takes newlib with stub system
  # calls: enough to show that the package's library, header and flags link for the core.
  # A real firmware links its own startup code and linker script instead (see
  # c_examples/firmware for one that runs under QEMU).
  target_link_options(learn_two_objects PRIVATE --specs=nosys.specs -Wl,-z,noexecstack)
endif()
