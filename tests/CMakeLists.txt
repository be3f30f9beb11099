# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# GoogleTest from Debian's sources (/usr/src/googletest), built here so cross
# builds work too. One test binary per tests/test_*.cpp; tests/support/ holds
# the allocation guard and the dense reference oracles.
if(NOT TARGET gtest)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
endif()
include(GoogleTest)

file(GLOB SARRT_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(sarrt_test_support STATIC ${SARRT_TEST_SUPPORT})
target_include_directories(sarrt_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(sarrt_test_support PUBLIC sarrt sarrt_eigen GTest::gtest)  # Eigen: dense oracles (rt has none)
target_compile_definitions(sarrt_test_support PUBLIC EIGEN_RUNTIME_NO_MALLOC)
# Committed packs, the examples, pack2c C output: tests that run on every target.
include(${CMAKE_CURRENT_SOURCE_DIR}/packs.cmake)

# Tests of host-only code (precompute, hil) are named test_host_*.cpp.
file(GLOB SARRT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${SARRT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_host_" AND NOT SARRT_HOST_TOOLS)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sarrt_test_support GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SARRT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(name MATCHES "^test_host_")
    target_link_libraries(${name} PRIVATE sarrt_host)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# test_host_pack runs sar-precompute itself (atomic outputs, issue 14).
if(SARRT_HOST_TOOLS AND TARGET test_host_pack)
  target_compile_definitions(test_host_pack PRIVATE SARRT_PRECOMPUTE_EXE="$<TARGET_FILE:sar-precompute>")
  add_dependencies(test_host_pack sar-precompute)
endif()

# The demo mission's pack, for tests that run on a real pack file.
if(SARRT_HOST_TOOLS)
  set(SARRT_DEMO_PACK ${CMAKE_BINARY_DIR}/data/demo.sarpack)
  add_custom_command(OUTPUT ${SARRT_DEMO_PACK}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/data
    COMMAND sar-precompute ${PROJECT_SOURCE_DIR}/data/missions/demo.toml -o ${SARRT_DEMO_PACK} > /dev/null
    DEPENDS sar-precompute ${PROJECT_SOURCE_DIR}/data/missions/demo.toml ${PROJECT_SOURCE_DIR}/data/missions/demo_cells.csv
    COMMENT "sar-precompute demo.toml")
  add_custom_target(demo_pack ALL DEPENDS ${SARRT_DEMO_PACK})
endif()

# C API exercised from C (needs the demo pack, so host builds only).
file(GLOB SARRT_C_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
if(NOT SARRT_HOST_TOOLS)
  set(SARRT_C_TESTS "")
endif()
foreach(src ${SARRT_C_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sarrt m)
  set_target_properties(${name} PROPERTIES LINKER_LANGUAGE CXX)
  add_dependencies(${name} demo_pack)
  add_test(NAME ${name} COMMAND ${name} ${SARRT_DEMO_PACK})
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# rt may reference only an allow-list of outside symbols (no heap, no
# exceptions, no glibc/newlib-divergent libm).
# (Not in sanitizer builds: the instrumentation adds its own __asan_* references.)
if(NOT SARRT_SANITIZE)
  # rt.hpp's threading contract: no global or static mutable state (no
  # .data/.bss symbol in libsarrt.a), so distinct workspaces run concurrently.
  add_test(NAME rt_no_mutable_globals
           COMMAND sh -c "! ${CMAKE_NM} -C $<TARGET_FILE:sarrt> | grep -E ' [bBdD] '")
  add_test(NAME rt_symbol_allowlist
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_rt_symbols.sh $<TARGET_FILE:sarrt> ${CMAKE_NM})
endif()

# SPDX headers everywhere, no citation of documents outside the repository.
add_test(NAME repo_hygiene COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_repo_hygiene.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(repo_hygiene PROPERTIES TIMEOUT 120)
