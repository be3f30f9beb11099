# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Benchmarks: bench/bench_<name>.cpp -> executable bench_<name> (Google Benchmark).
# Run them from tools/bench (they are not part of the test suite).
find_package(benchmark REQUIRED)
file(GLOB SARRT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${SARRT_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sarrt_host benchmark::benchmark)
endforeach()

# bench_calls replays the cross-target observation sequence (targets/common).
target_sources(bench_calls PRIVATE ${PROJECT_SOURCE_DIR}/targets/common/replay_obs.cpp)
target_include_directories(bench_calls PRIVATE ${PROJECT_SOURCE_DIR}/targets/common)

# Worst-case instructions per call against the bounds published in
# targets/README.md and bench/call_bounds.json (tools/footprint --icount
# writes both; --icount-check measures again under callgrind and fails on a
# maximum above its bound). The demo case is fast; the 50 x 33 one is slow.
add_test(NAME icount_bounds_demo
         COMMAND ${PROJECT_SOURCE_DIR}/tools/footprint --release ${CMAKE_BINARY_DIR} --icount-check demo)
add_test(NAME icount_bounds_bayreuth
         COMMAND ${PROJECT_SOURCE_DIR}/tools/footprint --release ${CMAKE_BINARY_DIR} --icount-check bayreuth)
set_tests_properties(icount_bounds_demo PROPERTIES TIMEOUT 600)
set_tests_properties(icount_bounds_bayreuth PROPERTIES TIMEOUT 14400 LABELS slow)
