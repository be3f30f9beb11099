# Benchmarks: bench/bench_<name>.cpp -> executable bench_<name> (Google Benchmark).
# Run them from tools/bench (they are not part of the test suite).
find_package(benchmark REQUIRED)
file(GLOB SARRT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${SARRT_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sarrt_host benchmark::benchmark)
endforeach()
