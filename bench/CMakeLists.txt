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
