# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Fuzzing. libFuzzer targets (fuzz_<name>.cpp; tools/fuzz discovers them by
# that pattern):
#   fuzz_pack           rt: raw bytes as a pack (the CRC rejects nearly every mutation)
#   fuzz_pack_nocrc     rt: total_bytes and CRC-32 recomputed first (structural checks)
#   fuzz_mission_toml   host: mission.toml -> spec -> pack -> check_pack (TOML-aware mutator)
#   fuzz_covariate_csv  host: the mission's covariate CSV (row/field-aware mutator)
#   fuzz_fit_csv        host: sar-fit's cells.csv (row/field-aware mutator)
#   fuzz_mavlink        hil/device: the MAVLink decoder, bytes pushed in random splits
#   fuzz_node           hil/device: run_node fed frame sequences chosen by the input
#                       (transfers, swaps, observations, restarts, bit flips)
# Seed corpora: corpus_<name>/ (corpus_pack for both pack targets: small
# packs from sar-precompute, tests/fuzz/make_corpus); reproducers of past
# findings: repro/ (packs) and repro_<name>/.
#
# Every build (any compiler) gets <target>_replay: the same target function
# driven by replay_main.cpp over the corpus and the reproducers, run by
# CTest, so they are exercised in every CI run (and under ASan/UBSan with
# SARRT_SANITIZE=ON). Host targets need SARRT_HOST_TOOLS.
#
# The libFuzzer binaries need clang and -DSARRT_FUZZ=ON:
#   CXX=clang++ CC=clang cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#       -DSARRT_FUZZ=ON -DSARRT_BENCH=OFF
#   cmake --build build/fuzz --target fuzz_mission_toml
#   build/fuzz/tests/fuzz/fuzz_mission_toml -max_total_time=300 tests/fuzz/corpus_mission_toml
# or simply: tools/fuzz --minutes N [TARGET...]
option(SARRT_FUZZ "Build the libFuzzer targets (clang only)" OFF)
# Extra compile flags of the fuzz build, e.g. -fno-sanitize=float-cast-overflow
# to fuzz past a known, reported finding (tools/fuzz: env SARRT_FUZZ_EXTRA_FLAGS).
set(SARRT_FUZZ_EXTRA_FLAGS "" CACHE STRING "Extra flags for the libFuzzer build (;-separated)")

set(SARRT_FUZZ_TARGETS fuzz_pack fuzz_pack_nocrc)
set(SARRT_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus_pack)

foreach(t ${SARRT_FUZZ_TARGETS})
  add_executable(${t}_replay ${t}.cpp replay_main.cpp)
  target_link_libraries(${t}_replay PRIVATE sarrt)
  target_compile_options(${t}_replay PRIVATE -Wall -Wextra -Werror)
  add_test(NAME ${t}_replay_corpus COMMAND ${t}_replay --expect-valid ${SARRT_FUZZ_CORPUS})
  # Reproducers of past findings (repro/): must run without crashing or tripping a sanitizer.
  add_test(NAME ${t}_replay_repro COMMAND ${t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/repro)
endforeach()

# Host-input targets: corpus_<name>/ must parse (--expect-valid), repro_<name>/ must not crash.
set(SARRT_FUZZ_HOST_TARGETS fuzz_mission_toml fuzz_covariate_csv fuzz_fit_csv)
if(SARRT_HOST_TOOLS)
  foreach(t ${SARRT_FUZZ_HOST_TARGETS})
    string(REGEX REPLACE "^fuzz_" "" name ${t})
    add_executable(${t}_replay ${t}.cpp replay_main.cpp)
    target_link_libraries(${t}_replay PRIVATE sarrt_host)
    target_compile_options(${t}_replay PRIVATE -Wall -Wextra -Werror)
    add_test(NAME ${t}_replay_corpus COMMAND ${t}_replay --expect-valid ${CMAKE_CURRENT_SOURCE_DIR}/corpus_${name})
    add_test(NAME ${t}_replay_repro COMMAND ${t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/repro_${name})
  endforeach()
endif()

# Link targets (the device side of hil/): corpus_<name>/ and repro_<name>/ replayed the same way.
set(SARRT_FUZZ_LINK_TARGETS fuzz_mavlink fuzz_node)
if(TARGET sarrt_hil_device)
  # Writes corpus_mavlink/ and corpus_node/ (make_link_seeds tests/fuzz).
  add_executable(make_link_seeds make_link_seeds.cpp)
  target_link_libraries(make_link_seeds PRIVATE sarrt_hil_device)
  foreach(t ${SARRT_FUZZ_LINK_TARGETS})
    string(REGEX REPLACE "^fuzz_" "" name ${t})
    add_executable(${t}_replay ${t}.cpp replay_main.cpp)
    target_link_libraries(${t}_replay PRIVATE sarrt_hil_device)
    target_compile_definitions(${t}_replay PRIVATE SARRT_FUZZ_PACK_DIR="${SARRT_FUZZ_CORPUS}")
    target_compile_options(${t}_replay PRIVATE -Wall -Wextra -Werror)
    add_test(NAME ${t}_replay_corpus COMMAND ${t}_replay --expect-valid ${CMAKE_CURRENT_SOURCE_DIR}/corpus_${name})
    add_test(NAME ${t}_replay_repro COMMAND ${t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/repro_${name})
  endforeach()
endif()

if(SARRT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SARRT_FUZZ=ON needs clang (libFuzzer): CXX=clang++ CC=clang cmake ...")
  endif()
  # The rt sources again, instrumented for coverage and sanitizers (the
  # plain sarrt library stays as it is for the other targets).
  get_target_property(SARRT_RT_SRCS sarrt SOURCES)
  get_target_property(SARRT_RT_DIR sarrt SOURCE_DIR)
  set(SARRT_RT_FUZZ_SRCS "")
  foreach(s ${SARRT_RT_SRCS})
    if(IS_ABSOLUTE ${s})
      list(APPEND SARRT_RT_FUZZ_SRCS ${s})
    else()
      list(APPEND SARRT_RT_FUZZ_SRCS ${SARRT_RT_DIR}/${s})
    endif()
  endforeach()
  # No vptr check: rt and hil/device have no RTTI (as in the asan preset).
  # Checksum loops carry no coverage hooks (coverage_ignore.txt; still under ASan/UBSan).
  set(SARRT_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g
    -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignore.txt ${SARRT_FUZZ_EXTRA_FLAGS})
  add_library(sarrt_fuzz_rt STATIC ${SARRT_RT_FUZZ_SRCS})
  target_include_directories(sarrt_fuzz_rt PUBLIC ${SARRT_RT_DIR}/include)
  target_link_libraries(sarrt_fuzz_rt PUBLIC Eigen3::Eigen)
  target_compile_definitions(sarrt_fuzz_rt PUBLIC EIGEN_DONT_VECTORIZE EIGEN_MPL2_ONLY)
  target_compile_options(sarrt_fuzz_rt PRIVATE -fno-exceptions -fno-rtti -fsanitize=fuzzer-no-link ${SARRT_FUZZ_FLAGS})
  foreach(t ${SARRT_FUZZ_TARGETS})
    add_executable(${t} ${t}.cpp)
    target_link_libraries(${t} PRIVATE sarrt_fuzz_rt)
    target_compile_options(${t} PRIVATE -fsanitize=fuzzer ${SARRT_FUZZ_FLAGS})
    target_link_options(${t} PRIVATE -fsanitize=fuzzer ${SARRT_FUZZ_FLAGS})
  endforeach()
  if(TARGET sarrt_hil_device)
    # rt once more for the link targets: edge coverage only (no compare
    # tracing: the hooks took ~45 % of fuzz_node's time in rt's numeric
    # loops, whose compares the operations do not steer), ASan + UBSan as above.
    add_library(sarrt_fuzz_rt_edges STATIC ${SARRT_RT_FUZZ_SRCS})
    target_include_directories(sarrt_fuzz_rt_edges PUBLIC ${SARRT_RT_DIR}/include)
    target_link_libraries(sarrt_fuzz_rt_edges PUBLIC Eigen3::Eigen)
    target_compile_definitions(sarrt_fuzz_rt_edges PUBLIC EIGEN_DONT_VECTORIZE EIGEN_MPL2_ONLY)
    target_compile_options(sarrt_fuzz_rt_edges PRIVATE -fno-exceptions -fno-rtti
      -fsanitize-coverage=inline-8bit-counters,pc-table ${SARRT_FUZZ_FLAGS})
    # The device side of hil/ again, fully instrumented, over that rt.
    get_target_property(SARRT_DEV_SRCS sarrt_hil_device SOURCES)
    get_target_property(SARRT_DEV_DIR sarrt_hil_device SOURCE_DIR)
    list(TRANSFORM SARRT_DEV_SRCS PREPEND ${SARRT_DEV_DIR}/ REGEX "^[^/]")
    add_library(sarrt_fuzz_hil_device STATIC ${SARRT_DEV_SRCS})
    target_include_directories(sarrt_fuzz_hil_device PUBLIC ${SARRT_DEV_DIR}/device)
    target_link_libraries(sarrt_fuzz_hil_device PUBLIC sarrt_fuzz_rt_edges)
    target_compile_options(sarrt_fuzz_hil_device PRIVATE -fno-exceptions -fno-rtti -fsanitize=fuzzer-no-link
      ${SARRT_FUZZ_FLAGS})
    foreach(t ${SARRT_FUZZ_LINK_TARGETS})
      add_executable(${t} ${t}.cpp)
      target_link_libraries(${t} PRIVATE sarrt_fuzz_hil_device)
      target_compile_definitions(${t} PRIVATE SARRT_FUZZ_PACK_DIR="${SARRT_FUZZ_CORPUS}")
      target_compile_options(${t} PRIVATE -fsanitize=fuzzer ${SARRT_FUZZ_FLAGS})
      target_link_options(${t} PRIVATE -fsanitize=fuzzer ${SARRT_FUZZ_FLAGS})
    endforeach()
  endif()
  if(SARRT_HOST_TOOLS)
    # The host library again, instrumented, over the instrumented rt (its
    # imported dependencies are directory-scoped: found here again).
    find_package(tomlplusplus REQUIRED)
    find_package(CLI11 REQUIRED)
    find_package(nlohmann_json REQUIRED)
    find_package(fmt REQUIRED)
    find_package(GDAL CONFIG REQUIRED)
    get_target_property(SARRT_HOST_SRCS sarrt_host SOURCES)
    get_target_property(SARRT_HOST_DIR sarrt_host SOURCE_DIR)
    get_target_property(SARRT_HOST_LIBS sarrt_host LINK_LIBRARIES)
    list(TRANSFORM SARRT_HOST_SRCS PREPEND ${SARRT_HOST_DIR}/ REGEX "^[^/]")
    list(TRANSFORM SARRT_HOST_LIBS REPLACE "^sarrt$" sarrt_fuzz_rt)
    add_library(sarrt_fuzz_host STATIC ${SARRT_HOST_SRCS})
    target_include_directories(sarrt_fuzz_host PUBLIC ${SARRT_HOST_DIR}/include)
    target_link_libraries(sarrt_fuzz_host PUBLIC ${SARRT_HOST_LIBS})
    target_compile_options(sarrt_fuzz_host PRIVATE -fsanitize=fuzzer-no-link ${SARRT_FUZZ_FLAGS})
    foreach(t ${SARRT_FUZZ_HOST_TARGETS})
      add_executable(${t} ${t}.cpp)
      target_link_libraries(${t} PRIVATE sarrt_fuzz_host)
      target_compile_options(${t} PRIVATE -fsanitize=fuzzer ${SARRT_FUZZ_FLAGS})
      target_link_options(${t} PRIVATE -fsanitize=fuzzer ${SARRT_FUZZ_FLAGS})
    endforeach()
  endif()
endif()
