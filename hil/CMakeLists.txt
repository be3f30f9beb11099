# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# hil/: hardware-in-the-loop harness (issue 5).
#  sarrt_hil_device  the on-board side (MAVLink framing, node loop): rt rules,
#                    -fno-exceptions -fno-rtti, no heap; reusable by targets/.
#  sarrt_hil         host library: world truth, scenarios, UAV emulator,
#                    link client, experiment runner.
#  sar-node, sar-hil, sar-experiment; tests under hil/tests/.
add_library(sarrt_hil_device STATIC device/mavlink.cpp device/node.cpp device/journal.cpp device/geo.cpp)
target_include_directories(sarrt_hil_device PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/device)
target_link_libraries(sarrt_hil_device PUBLIC sarrt)
target_compile_options(sarrt_hil_device PRIVATE -fno-exceptions -fno-rtti
  -Wall -Wextra -Werror -Wconversion -Wshadow)

file(GLOB SARRT_HIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sarrt_hil STATIC ${SARRT_HIL_SOURCES})
target_include_directories(sarrt_hil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sarrt_hil PUBLIC sarrt_hil_device sarrt_host sarrt_eigen)  # Eigen: world truth draws
target_compile_options(sarrt_hil PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(sarrt_hil PUBLIC SARRT_HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(name sar-node sar-hil sar-experiment)
  add_executable(${name} cli/${name}.cpp)
  target_link_libraries(${name} PRIVATE sarrt_hil)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
endforeach()
# sar-hil and sar-experiment find sar-node next to themselves.

if(SARRT_TESTS)
  if(NOT TARGET gtest)
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  endif()
  include(GoogleTest)
  file(GLOB SARRT_HIL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_hil_*.cpp)
  foreach(src ${SARRT_HIL_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE sarrt_hil GTest::gtest_main)
    add_dependencies(${name} sar-node)
    target_compile_definitions(${name} PRIVATE SAR_NODE_PATH="$<TARGET_FILE:sar-node>")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS hil)
  endforeach()
  # The Cortex-M7 node's flash journal, its rules tested on the host.
  target_sources(test_hil_link PRIVATE ${PROJECT_SOURCE_DIR}/targets/cortex-m7/flash_journal.cpp)
  target_include_directories(test_hil_link PRIVATE ${PROJECT_SOURCE_DIR}/targets/cortex-m7)
  # The reduced experiment (CI): 1 replicate of A-D, all strategies, small
  # budgets (sar-experiment --reduced); in release it fails unless
  # mctsjump < greedy < lawnmower (geometric mean scores) and no strategy beats
  # the oracle (--check-ordering; docs/planner.md). Under the sanitizers (about 10 x
  # slower) one scenario and two strategies of it, no ordering check, so that
  # the run stays under a minute there. TIMEOUTs: at least 3 x the run's time
  # on a loaded machine (release: 312 s wall at load 23-26 on 2 cores, 28 s CPU).
  if(SARRT_SANITIZE)
    set(SARRT_REDUCED_ARGS --reduced --scenarios A --strategies lawnmower,mctsjump)
    set(SARRT_REDUCED_TIMEOUT 600)
  else()
    set(SARRT_REDUCED_ARGS --reduced --check-ordering)
    set(SARRT_REDUCED_TIMEOUT 1000)
  endif()
  add_test(NAME hil_experiment_reduced
    COMMAND sar-experiment ${SARRT_REDUCED_ARGS} --out ${CMAKE_BINARY_DIR}/hil_experiment_reduced -j 2)
  set_tests_properties(hil_experiment_reduced PROPERTIES TIMEOUT ${SARRT_REDUCED_TIMEOUT} LABELS hil)
  if(NOT SARRT_SANITIZE)
    # The check can fail: doctored copies of the reduced run's summary (weak mctsjump, beaten oracle).
    add_test(NAME hil_experiment_check_fails
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_ordering_fails.sh $<TARGET_FILE:sar-experiment>
              ${CMAKE_BINARY_DIR}/hil_experiment_reduced ${CMAKE_BINARY_DIR}/hil_experiment_check_fails)
    set_tests_properties(hil_experiment_check_fails PROPERTIES TIMEOUT 120 LABELS hil DEPENDS hil_experiment_reduced)
    # --diagnose reads the state the planner planned on; the lower bound holds (docs/planner.md 7).
    add_test(NAME hil_experiment_diagnose
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_diagnose.sh $<TARGET_FILE:sar-experiment>
              ${PROJECT_SOURCE_DIR}/tools/decision_diag.py ${CMAKE_BINARY_DIR}/hil_experiment_diagnose)
    set_tests_properties(hil_experiment_diagnose PROPERTIES TIMEOUT 180 LABELS hil)
    # The oracle's give-up changes nothing it writes (harness.hpp, run_oracle).
    add_test(NAME hil_oracle_give_up
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_oracle_give_up.sh $<TARGET_FILE:sar-experiment>
              ${CMAKE_BINARY_DIR}/hil_oracle_give_up)
    set_tests_properties(hil_oracle_give_up PROPERTIES TIMEOUT 300 LABELS hil)
    # tools/issue12_targets.py judges each target by its rule (a synthetic summary with known answers).
    add_test(NAME tools_issue12_targets
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_issue12_targets.sh ${PROJECT_SOURCE_DIR}/tools
              ${CMAKE_BINARY_DIR}/tools_issue12_targets)
    set_tests_properties(tools_issue12_targets PROPERTIES TIMEOUT 60 LABELS hil)
    # Sharding by replicate + --merge equals one invocation byte for byte.
    add_test(NAME hil_experiment_merge
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_experiment_merge.sh $<TARGET_FILE:sar-experiment>
              ${CMAKE_BINARY_DIR}/hil_experiment_merge)
    set_tests_properties(hil_experiment_merge PROPERTIES TIMEOUT 600 LABELS hil)
  endif()
  # One world per (scenario, replicate, seed): sar-hil --replicate k = sar-experiment's run k (docs/scenarios.md).
  add_test(NAME hil_replicate_reproduces_experiment
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/replicate_check.sh $<TARGET_FILE_DIR:sar-hil>
            ${CMAKE_CURRENT_SOURCE_DIR}/scenarios ${CMAKE_BINARY_DIR}/hil_replicate_check)
  set_tests_properties(hil_replicate_reproduces_experiment PROPERTIES TIMEOUT 240 LABELS hil)
  # CLI conventions and option validation of the host tools (docs/cli.md), one CTest per item.
  # cli_precompute_report builds three packs (the 50 x 33 one among them): 36 s in release and
  # over 120 s under ASan + UBSan at load 10 on 2 cores, so the sanitizer pass gets 5x the room.
  if(SARRT_SANITIZE)
    set(SARRT_CLI_TIMEOUT 600)
  else()
    set(SARRT_CLI_TIMEOUT 240)
  endif()
  foreach(case version help_defaults plan_iters stop_fraction t_max not_a_number scenario_values fit_options
          fit_binary fit_file_name osm_truncated node_cannot_start mavlink_ids not_reached progress_plain precompute_report)
    add_test(NAME cli_${case} COMMAND sh ${PROJECT_SOURCE_DIR}/tests/cli/cli_check.sh ${case} ${CMAKE_BINARY_DIR}
             ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli_${case} PROPERTIES TIMEOUT ${SARRT_CLI_TIMEOUT} LABELS cli)
  endforeach()
endif()

# The pack-transfer benchmark (not a CTest: minutes): bench/link_transfer.cpp.
add_executable(link_transfer ${PROJECT_SOURCE_DIR}/bench/link_transfer.cpp)
target_link_libraries(link_transfer PRIVATE sarrt_hil)
target_compile_options(link_transfer PRIVATE -Wall -Wextra -Werror)
