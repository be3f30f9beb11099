# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Standalone project: the Linux programs of targets/ (x86-64 natively, aarch64
# with targets/toolchains/aarch64-linux-gnu.cmake), built by the cortex-m7
# preset as external projects so that the three replays (x86-64, aarch64,
# Cortex-M7) come from one build with one capacity profile (cortex_m7; the
# planner's node pool size changes results once it fills up).
#   sar-replay        mission replay -> decision log on stdout
#   sar-bench-replay  per-step update / plan times over a replay
#   sar-mkref         references of the on-target tests (generated header)
#   sar-pieces        a pack's memory pieces (memory_requirements), read by
#                     tools/pack2c.py --header for the per-mission firmware
#   sar-node          the HIL node (hil/device over stdin/stdout), the reference
#                     of the Cortex-M7 node firmware's link test (same profile)
cmake_minimum_required(VERSION 3.20)
project(sarrt_targets_host LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(SARRT_PROFILE "cortex_m7" CACHE STRING "capacity profile (must match the firmware's for equal replays)")
add_compile_options(-ffp-contract=off)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
get_filename_component(SARRT_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
add_subdirectory(${SARRT_ROOT}/rt rt)

set(common ${SARRT_ROOT}/targets/common)
add_library(sarrt_targets_common STATIC ${common}/replay.cpp ${common}/replay_obs.cpp ${common}/cases.cpp)
target_include_directories(sarrt_targets_common PUBLIC ${common})
target_link_libraries(sarrt_targets_common PUBLIC sarrt)
target_compile_options(sarrt_targets_common PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror -Wconversion)

foreach(t sar-replay sar-bench-replay sar-mkref sar-pieces)
  string(REPLACE "sar-" "" src ${t})
  string(REPLACE "-" "_" src ${src})
  add_executable(${t} ${CMAKE_CURRENT_SOURCE_DIR}/${src}.cpp)
  target_link_libraries(${t} PRIVATE sarrt_targets_common)
  target_compile_options(${t} PRIVATE -Wall -Wextra -Werror)
  if(CMAKE_CROSSCOMPILING)
    target_link_options(${t} PRIVATE -static)   # qemu-aarch64 without -L
  endif()
endforeach()

set(hil_device ${SARRT_ROOT}/hil/device)
add_library(sarrt_node_device STATIC ${hil_device}/mavlink.cpp ${hil_device}/node.cpp ${hil_device}/journal.cpp ${hil_device}/geo.cpp)
target_include_directories(sarrt_node_device PUBLIC ${hil_device})
target_link_libraries(sarrt_node_device PUBLIC sarrt)
target_compile_options(sarrt_node_device PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror -Wconversion -Wshadow)
add_executable(sar-node ${common}/node_posix.cpp)
target_link_libraries(sar-node PRIVATE sarrt_node_device)
target_compile_options(sar-node PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror)
if(CMAKE_CROSSCOMPILING)
  target_link_options(sar-node PRIVATE -static)
endif()
