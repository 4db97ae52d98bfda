# Builds libalsm.a with cargo and installs it as a CMake and pkg-config package:
#
#   cmake -S . -B build [-DCMAKE_TOOLCHAIN_FILE=cmake/cortex-m4f.cmake] [-DALSM_FEATURES=fixed]
#   cmake --build build
#   cmake --install build --prefix /opt/alsm
#
# The library is built for the toolchain's target: the host by default, the Rust target
# that a file in cmake/ names otherwise (ALSM_RUST_TARGET). An install holds one target's
# library, so install each target into a prefix of its own. docs/packaging.md has the rest.
cmake_minimum_required(VERSION 3.16)

# The version is the header's, so the package and alsm_version() cannot disagree.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/alsm.h" alsm_version_lines
     REGEX "^#define ALSM_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(line IN LISTS alsm_version_lines)
  string(REGEX MATCH "ALSM_VERSION_([A-Z]+) ([0-9]+)" _ "${line}")
  set(alsm_version_${CMAKE_MATCH_1} "${CMAKE_MATCH_2}")
endforeach()
project(alsm
        VERSION ${alsm_version_MAJOR}.${alsm_version_MINOR}.${alsm_version_PATCH}
        DESCRIPTION "Adaptive Liquid State Machine: a static C library with no allocation"
        LANGUAGES C)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(ALSM_RUST_TARGET "" CACHE STRING
    "Rust target triple of libalsm.a; empty for the host (the cmake/ toolchain files set it)")
if(CMAKE_CROSSCOMPILING AND ALSM_RUST_TARGET STREQUAL "")
  message(FATAL_ERROR "Cross-compiling: set ALSM_RUST_TARGET or use a toolchain file from cmake/")
endif()
# cargo's own target directory for capi/ by default, so a build here and a plain
# `cargo build --manifest-path capi/Cargo.toml` share their work.
if(DEFINED ENV{CARGO_TARGET_DIR})
  set(alsm_default_target_dir "$ENV{CARGO_TARGET_DIR}")
else()
  set(alsm_default_target_dir "${CMAKE_CURRENT_SOURCE_DIR}/capi/target")
endif()
set(ALSM_CARGO_TARGET_DIR "${alsm_default_target_dir}" CACHE PATH "cargo --target-dir for capi/")
# The library's cargo features (f32, fixed, persist, rules, inhibitory-ratios, integrity;
# docs/firmware.md): empty for the default build, which has them all; otherwise exactly those
# listed. A build with other features works in a subdirectory of the target directory named
# after them, so that it never overwrites the default library (a plain cargo build's, in
# capi/target) or another feature set's. The subdirectory is derived at every configure, not
# cached, so that changing ALSM_FEATURES in an existing build directory moves the library too.
set(ALSM_FEATURES "" CACHE STRING
    "Comma-separated features of libalsm.a (f32,fixed,persist,rules,inhibitory-ratios,integrity); empty for all of them")
if(ALSM_FEATURES STREQUAL "")
  set(alsm_feature_args "")
  set(alsm_cargo_dir "${ALSM_CARGO_TARGET_DIR}")
else()
  set(alsm_feature_args --no-default-features --features "${ALSM_FEATURES}")
  string(REGEX REPLACE "[^a-z0-9]+" "-" alsm_feature_dir "${ALSM_FEATURES}")
  set(alsm_cargo_dir "${ALSM_CARGO_TARGET_DIR}/features-${alsm_feature_dir}")
endif()
# The cargo profile of libalsm.a: release (speed) or small (flash: optimised for size across
# the crates, the same numbers; capi/Cargo.toml and docs/firmware.md). Each has its own
# directory under the target directory, as cargo puts it.
set(ALSM_CARGO_PROFILE "release" CACHE STRING "cargo profile of libalsm.a: release or small")
set_property(CACHE ALSM_CARGO_PROFILE PROPERTY STRINGS release small)
if(NOT ALSM_CARGO_PROFILE MATCHES "^(release|small)$")
  message(FATAL_ERROR "ALSM_CARGO_PROFILE is release or small, not '${ALSM_CARGO_PROFILE}'")
endif()
find_program(CARGO cargo HINTS "$ENV{CARGO_HOME}/bin" "$ENV{HOME}/.cargo/bin")
if(NOT CARGO)
  message(FATAL_ERROR "cargo not found (install Rust with rustup, or set -DCARGO=/path/to/cargo)")
endif()

if(ALSM_RUST_TARGET STREQUAL "")
  set(alsm_target_args "")
  set(alsm_lib_dir "${alsm_cargo_dir}/${ALSM_CARGO_PROFILE}")
else()
  set(alsm_target_args --target "${ALSM_RUST_TARGET}")
  set(alsm_lib_dir "${alsm_cargo_dir}/${ALSM_RUST_TARGET}/${ALSM_CARGO_PROFILE}")
endif()
set(alsm_lib "${alsm_lib_dir}/libalsm.a")
# The header of this build, which capi/build.rs writes beside the library: the committed
# include/alsm.h with ALSM_FEATURES set to the features built. It exists only after the
# first build; the directory is made now because an imported target's include directory
# must exist when the project is generated.
set(alsm_header "${alsm_lib_dir}/include/alsm.h")
file(MAKE_DIRECTORY "${alsm_lib_dir}/include")

# What a program that links the library needs besides it. A hosted link needs only the C
# library, which every hosted link has (abort and the mem* functions; the Rust maths is in
# the archive), so nothing is added there; a program's own maths still needs -lm. On bare
# metal the archive carries every function in a section of its own and the image should
# keep only those it calls.
if(ALSM_RUST_TARGET MATCHES "-none-")
  set(ALSM_LINK_OPTIONS "-Wl,--gc-sections")
else()
  set(ALSM_LINK_OPTIONS "")
endif()
string(REPLACE ";" " " ALSM_PC_LIBS_EXTRA "${ALSM_LINK_OPTIONS}")
if(ALSM_RUST_TARGET STREQUAL "")
  set(ALSM_TARGET_LABEL "the host")
else()
  set(ALSM_TARGET_LABEL "${ALSM_RUST_TARGET}")
endif()

# cargo decides what is up to date, so it runs on every build.
add_custom_target(alsm_cargo ALL
  COMMAND "${CARGO}" build --profile "${ALSM_CARGO_PROFILE}" --manifest-path "${CMAKE_CURRENT_SOURCE_DIR}/capi/Cargo.toml"
          ${alsm_target_args} ${alsm_feature_args} --target-dir "${alsm_cargo_dir}"
  BYPRODUCTS "${alsm_lib}" "${alsm_header}"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  COMMENT "cargo build of libalsm.a for ${ALSM_TARGET_LABEL}"
  USES_TERMINAL VERBATIM)

# The same target for a project that adds this directory (add_subdirectory, FetchContent).
add_library(alsm STATIC IMPORTED GLOBAL)
set_target_properties(alsm PROPERTIES
  IMPORTED_LOCATION "${alsm_lib}"
  INTERFACE_INCLUDE_DIRECTORIES "${alsm_lib_dir}/include"
  INTERFACE_LINK_OPTIONS "${ALSM_LINK_OPTIONS}")
add_dependencies(alsm alsm_cargo)
add_library(alsm::alsm ALIAS alsm)

install(FILES "${alsm_header}" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(FILES "${alsm_lib}" DESTINATION "${CMAKE_INSTALL_LIBDIR}")

set(alsm_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/alsm")
configure_package_config_file(cmake/alsmConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/alsmConfig.cmake"
  INSTALL_DESTINATION "${alsm_cmake_dir}"
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR)
# 0.x: a new minor version may change the API, so only the same minor version matches.
# The pointer-size check this file also makes keeps a host package from a firmware build.
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/alsmConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/alsmConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/alsmConfigVersion.cmake"
        DESTINATION "${alsm_cmake_dir}")

# The .pc file finds the prefix from its own place (pkg-config's pcfiledir), so it stays
# right under `cmake --install --prefix` and when the tree is moved.
file(RELATIVE_PATH ALSM_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
string(REGEX REPLACE "/$" "" ALSM_PC_TO_PREFIX "${ALSM_PC_TO_PREFIX}")
configure_file(cmake/alsm.pc.in "${CMAKE_CURRENT_BINARY_DIR}/alsm.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/alsm.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
