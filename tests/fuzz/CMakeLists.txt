# Fuzzing the mission pack loader (rt/src/pack.cpp) and what init/update/plan
# do with any pack that validates. Two libFuzzer targets:
#   fuzz_pack        raw bytes (the CRC rejects nearly every mutation)
#   fuzz_pack_nocrc  total_bytes and CRC-32 recomputed first (structural checks)
# Seed corpus: corpus_pack/ (small packs from sar-precompute; tests/fuzz/make_corpus).
#
# Every build (any compiler) gets <target>_replay: the same target function
# driven by replay_main.cpp over the corpus, run by CTest, so the corpus is
# exercised in every CI run (and under ASan/UBSan with SARRT_SANITIZE=ON).
#
# The libFuzzer binaries need clang and -DSARRT_FUZZ=ON:
#   CXX=clang++ CC=clang cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#       -DSARRT_FUZZ=ON -DSARRT_HOST_TOOLS=OFF -DSARRT_BENCH=OFF
#   cmake --build build/fuzz --target fuzz_pack fuzz_pack_nocrc
#   build/fuzz/tests/fuzz/fuzz_pack_nocrc -max_total_time=300 tests/fuzz/corpus_pack
# or simply: tools/fuzz [seconds]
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
  set(SARRT_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g
    ${SARRT_FUZZ_EXTRA_FLAGS})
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
endif()
