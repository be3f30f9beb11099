# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
cmake_minimum_required(VERSION 3.20)
project(sarrt VERSION 0.2.0 LANGUAGES C CXX)  # = rt/include/sarrt/version.h (CTest sarrt_version_matches_project)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SARRT_HOST_TOOLS "Build host tools (precompute, hil, sar-fit; need SuiteSparse etc.)" ON)
option(SARRT_TESTS "Build the GoogleTest suite" ON)
option(SARRT_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(SARRT_SANITIZE "Build everything with ASan+UBSan" OFF)
set(SARRT_PROFILE "host" CACHE STRING "Capacity profile of rt/config.hpp: host, cortex_m7")

# Bit-exact across targets (see docs/targets.md): no fused multiply-add contraction.
add_compile_options(-ffp-contract=off)
if(SARRT_SANITIZE)
  # No vptr check: rt and hil/device are built without RTTI (no typeinfo to
  # check against), so UBSan's vptr check cannot link across them.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Eigen: only for the host tools and the tests' dense oracles (rt uses none and
# links none). sarrt_eigen: never vectorize (bit-exact across targets), never allocate.
if(SARRT_HOST_TOOLS OR SARRT_TESTS)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  add_library(sarrt_eigen INTERFACE)
  target_link_libraries(sarrt_eigen INTERFACE Eigen3::Eigen)
  target_compile_definitions(sarrt_eigen INTERFACE EIGEN_DONT_VECTORIZE EIGEN_MPL2_ONLY)
endif()
if(SARRT_TESTS)
  enable_testing()  # before any subdirectory that adds tests (hil/ does)
endif()

add_subdirectory(rt)
if(SARRT_HOST_TOOLS)
  add_subdirectory(precompute)
  add_subdirectory(tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hil/CMakeLists.txt)
    add_subdirectory(hil)
  endif()
endif()
if(SARRT_TESTS)
  add_subdirectory(tests)
endif()
if(SARRT_BENCH AND SARRT_HOST_TOOLS)
  add_subdirectory(bench)
endif()

# cmake --install: libsarrt.a, headers, sarrtConfig.cmake, sarrt.pc (component rt); host tools (component host).
include(cmake/package.cmake)
