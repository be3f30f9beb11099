# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# libsarrt.a: the device runtime. No heap after init, no exceptions, no RTTI.
file(GLOB SARRT_RT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sarrt STATIC ${SARRT_RT_SOURCES})
# (Installed: the include directory of cmake/package.cmake.)
target_include_directories(sarrt PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# rt links nothing but libm (exp, log, sqrt, ...; tests/check_rt_symbols.sh):
# no Eigen, no host library. Users of sarrt.h linking with a C compiler need -lm.
target_link_libraries(sarrt INTERFACE m)
if(SARRT_PROFILE STREQUAL "cortex_m7")
  target_compile_definitions(sarrt PUBLIC SARRT_PROFILE_CORTEX_M7=1)
endif()
target_compile_options(sarrt PRIVATE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>
  -Wall -Wextra -Werror -Wconversion -Wdouble-promotion -Wshadow)
# The planner's hot loops (mcts.cpp): sqrt without the errno branch, and no SLP
# vectorization (GCC pairs the scalar plan sums into vector operations that
# cost more shuffles than they save). Results unchanged: IEEE sqrt either way,
# mcts.cpp reads no errno, and the arithmetic is the same operation by operation.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/mcts.cpp PROPERTIES
    COMPILE_OPTIONS "-fno-math-errno;-fno-tree-slp-vectorize")
else()
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/mcts.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
# No rt function's frame may take half of the Cortex-M7 images' 12 KiB stack
# (GCC, optimized builds; -Werror makes it a compile error; the largest now:
# plan_mcts, 4,944 bytes on x86-64, 4,520 on the M7 by -fstack-usage, of
# which 2,080 / 1,920 are the search's per-depth score caches). The whole depth of
# every call is checked at run time by tests/test_stack_depth.cpp.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT SARRT_SANITIZE)
  target_compile_options(sarrt PRIVATE $<$<CONFIG:Release>:-Wstack-usage=6144>)
endif()
