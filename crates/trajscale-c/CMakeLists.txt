# trajscale's C/C++ package: builds the C ABI with cargo and installs libtrajscale (static and
# shared), trajscale.h, trajscale.hpp and a CMake package, so that a project can write
#   find_package(trajscale CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE trajscale::trajscale)
# Build and install (or `make install PREFIX=...` at the repository root):
#   cmake -S crates/trajscale-c -B build && cmake --build build && cmake --install build --prefix PREFIX
cmake_minimum_required(VERSION 3.16)

# The version is the Cargo workspace's, written in one place.
get_filename_component(TRAJSCALE_WORKSPACE "${CMAKE_CURRENT_LIST_DIR}/../.." ABSOLUTE)
file(STRINGS "${TRAJSCALE_WORKSPACE}/Cargo.toml" _trajscale_version_line REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" _trajscale_version "${_trajscale_version_line}")
project(trajscale VERSION ${_trajscale_version} LANGUAGES C)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_program(CARGO cargo)
if(NOT CARGO)
  message(FATAL_ERROR "cargo not found: trajscale's C ABI is built by cargo (https://rustup.rs)")
endif()

# cargo's target directory: CARGO_TARGET_DIR if set, else the workspace's target/ (shared with
# `cargo build` and `make test`, so nothing is built twice).
if(DEFINED ENV{CARGO_TARGET_DIR})
  set(_trajscale_target_default "$ENV{CARGO_TARGET_DIR}")
else()
  set(_trajscale_target_default "${TRAJSCALE_WORKSPACE}/target")
endif()
set(TRAJSCALE_CARGO_TARGET_DIR "${_trajscale_target_default}" CACHE PATH "cargo's target directory")

set(_trajscale_out "${TRAJSCALE_CARGO_TARGET_DIR}/release")
set(_trajscale_static "${CMAKE_STATIC_LIBRARY_PREFIX}trajscale${CMAKE_STATIC_LIBRARY_SUFFIX}")
set(_trajscale_shared "${CMAKE_SHARED_LIBRARY_PREFIX}trajscale${CMAKE_SHARED_LIBRARY_SUFFIX}")

# Always run cargo: it knows whether the libraries are up to date.
add_custom_target(trajscale_cargo ALL
  COMMAND "${CMAKE_COMMAND}" -E env "CARGO_TARGET_DIR=${TRAJSCALE_CARGO_TARGET_DIR}"
          "${CARGO}" build --release -p trajscale-c --manifest-path "${TRAJSCALE_WORKSPACE}/Cargo.toml"
  BYPRODUCTS "${_trajscale_out}/${_trajscale_static}" "${_trajscale_out}/${_trajscale_shared}"
  WORKING_DIRECTORY "${TRAJSCALE_WORKSPACE}"
  COMMENT "cargo build --release -p trajscale-c"
  USES_TERMINAL)

install(FILES "${_trajscale_out}/${_trajscale_static}" "${_trajscale_out}/${_trajscale_shared}"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES include/trajscale.h include/trajscale.hpp DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

set(_trajscale_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/trajscale")
configure_package_config_file(cmake/trajscaleConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/trajscaleConfig.cmake"
  INSTALL_DESTINATION "${_trajscale_cmake_dir}"
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR)
# 0.x: a minor version may break the API, so only the same minor version is compatible.
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/trajscaleConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/trajscaleConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/trajscaleConfigVersion.cmake"
        DESTINATION "${_trajscale_cmake_dir}")
