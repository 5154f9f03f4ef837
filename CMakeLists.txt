cmake_minimum_required(VERSION 3.25)
project(jointsynth VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the optimiser runs millions of voxel visits.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Warnings are errors in CI (the CI environment sets CI=true) and wherever -DJOINTSYNTH_WERROR=ON.
if(DEFINED ENV{CI} AND NOT "$ENV{CI}" STREQUAL "" AND NOT "$ENV{CI}" STREQUAL "false")
  set(_jointsynth_werror_default ON)
else()
  set(_jointsynth_werror_default OFF)
endif()
option(JOINTSYNTH_WERROR "Treat warnings as errors (ON in CI)" ${_jointsynth_werror_default})
option(JOINTSYNTH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(JOINTSYNTH_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
set(JOINTSYNTH_SANITIZE "" CACHE STRING "Sanitizers to instrument everything with, e.g. address,undefined")
# libFuzzer targets (tests/fuzz): clang only; everything is built with coverage instrumentation and
# AddressSanitizer + UndefinedBehaviorSanitizer (unless JOINTSYNTH_SANITIZE names others). Off by
# default: the normal build does not change.
option(JOINTSYNTH_FUZZ "Build the libFuzzer targets in tests/fuzz (needs CMAKE_CXX_COMPILER=clang++)" OFF)
if(JOINTSYNTH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "JOINTSYNTH_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  if(NOT JOINTSYNTH_SANITIZE)
    set(JOINTSYNTH_SANITIZE address,undefined)
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# What JOINTSYNTH_SANITIZE instruments. "libraries" (the default): the libraries (voxel/, bridge/,
# sim/, the studio) with every sanitizer named; the command-line front ends (tools/*_command.cc:
# CLI11 parsing) and the test files without UndefinedBehaviorSanitizer (they keep the others, so
# that every file sees the same __SANITIZE_ADDRESS__: Eigen allocates differently under ASan, and a
# test file without it freed the libraries' Eigen vectors wrongly). UBSan's checks double a
# template-heavy file's compile time (a test file at -O1 -g1: 19.6 s of CPU plain, 34.4 s with ASan,
# 65.9 s with ASan + UBSan), and the front ends and tests were two thirds of that build. "all":
# every file with every sanitizer named.
set(JOINTSYNTH_SANITIZE_SCOPE "libraries" CACHE STRING "With JOINTSYNTH_SANITIZE: libraries or all")
set_property(CACHE JOINTSYNTH_SANITIZE_SCOPE PROPERTY STRINGS libraries all)
if(NOT JOINTSYNTH_SANITIZE_SCOPE MATCHES "^(libraries|all)$")
  message(FATAL_ERROR "JOINTSYNTH_SANITIZE_SCOPE must be libraries or all, not '${JOINTSYNTH_SANITIZE_SCOPE}'")
endif()
# jointsynth_front_end_options: what the front ends and the test files leave out. The libraries keep
# it all; in a fuzz build (one clang build serves the sanitizer tests and the fuzz targets, see
# .ci/run) only the libraries and the fuzz targets carry libFuzzer's coverage instrumentation.
set(jointsynth_front_end_options "")
if(JOINTSYNTH_SANITIZE MATCHES "undefined" AND JOINTSYNTH_SANITIZE_SCOPE STREQUAL "libraries")
  list(APPEND jointsynth_front_end_options -fno-sanitize=undefined)
endif()
if(JOINTSYNTH_FUZZ)
  list(APPEND jointsynth_front_end_options -fno-sanitize=fuzzer-no-link)
endif()

# Warnings for our own code only (linked PRIVATE).
add_library(jointsynth_warnings INTERFACE)
target_compile_options(jointsynth_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  $<$<BOOL:${JOINTSYNTH_WERROR}>:-Werror>)

if(JOINTSYNTH_SANITIZE)
  add_compile_options(-fsanitize=${JOINTSYNTH_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${JOINTSYNTH_SANITIZE})
endif()

include(cmake/Dependencies.cmake)
include(cmake/Rooms.cmake)
include(cmake/PythonModule.cmake)

add_subdirectory(voxel)
add_subdirectory(bridge)
add_subdirectory(sim)
add_subdirectory(tools)

if(JOINTSYNTH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
include(cmake/Install.cmake)
if(JOINTSYNTH_FUZZ)
  add_subdirectory(tests/fuzz)
  # Coverage instrumentation only where a fuzz target reads its input (the scene, mesh, script, state,
  # kinematics and request readers, and voxel/base and voxel/support under them): the numeric
  # libraries below are not reached by any target, and comparison tracing in their inner loops slowed
  # the instrumented unit tests of the same build (.ci/run's asan-test) by about 60%.
  foreach(numeric IN ITEMS jointsynth_voxel_contact jointsynth_voxel_imaging jointsynth_bridge_collision
                           jointsynth_bridge_render jointsynth_sim_search jointsynth_sim_validation
                           jointsynth_sim_rom)
    target_compile_options(${numeric} PRIVATE -fno-sanitize=fuzzer-no-link)
  endforeach()
endif()
