# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Cortex-M7 firmware images (QEMU mps2-an500) and the cross-target checks.
# Read by targets/targets.cmake in the cortex-m7 preset (top directory scope).
#
# Host inputs (the release preset's build, which tools/test runs first):
#   SARRT_HOST_PRECOMPUTE  sar-precompute, to make the packs of the demo and
#                          the paper's 50 x 33 (Bayreuth) missions.
# External projects built here from targets/host (one capacity profile):
#   x86-64  sar-mkref (references of the on-target tests), sar-replay, sar-bench-replay
#   aarch64 sar-replay, sar-bench-replay (static, run under qemu-aarch64)
include(ExternalProject)
set(M7_DIR ${SARRT_TARGETS_DIR}/cortex-m7)
set(M7_COMMON ${SARRT_TARGETS_DIR}/common)
set(M7_GEN ${CMAKE_BINARY_DIR}/targets/generated)
file(MAKE_DIRECTORY ${M7_GEN} ${CMAKE_BINARY_DIR}/targets/data)

set(SARRT_HOST_PRECOMPUTE ${PROJECT_SOURCE_DIR}/build/release/precompute/sar-precompute
    CACHE FILEPATH "host sar-precompute (build the release preset first)")
if(NOT EXISTS ${SARRT_HOST_PRECOMPUTE})
  message(FATAL_ERROR "cortex-m7: ${SARRT_HOST_PRECOMPUTE} not found; build the release preset first "
                      "(cmake --preset release && cmake --build --preset release) or set SARRT_HOST_PRECOMPUTE")
endif()
find_program(SARRT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)  # Debian python3
find_program(QEMU_AARCH64 qemu-aarch64 REQUIRED)
find_program(QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)

# --- Host (x86-64) and aarch64 builds of targets/host ----------------------
set(M7_HOST_BIN ${CMAKE_BINARY_DIR}/targets/host-x86_64)
set(M7_A64_BIN ${CMAKE_BINARY_DIR}/targets/host-aarch64)
ExternalProject_Add(targets_host_x86_64
  SOURCE_DIR ${SARRT_TARGETS_DIR}/host
  BINARY_DIR ${M7_HOST_BIN}
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ -DSARRT_PROFILE=cortex_m7
  INSTALL_COMMAND "" BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${M7_HOST_BIN}/sar-mkref ${M7_HOST_BIN}/sar-replay ${M7_HOST_BIN}/sar-bench-replay ${M7_HOST_BIN}/sar-node)
ExternalProject_Add(targets_host_aarch64
  SOURCE_DIR ${SARRT_TARGETS_DIR}/host
  BINARY_DIR ${M7_A64_BIN}
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DSARRT_PROFILE=cortex_m7
             -DCMAKE_TOOLCHAIN_FILE=${SARRT_TARGETS_DIR}/toolchains/aarch64-linux-gnu.cmake
  INSTALL_COMMAND "" BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${M7_A64_BIN}/sar-replay ${M7_A64_BIN}/sar-bench-replay)

# --- Packs, their const arrays, the references ------------------------------
set(M7_MISSIONS demo bayreuth)
foreach(mission ${M7_MISSIONS})
  set(pack ${CMAKE_BINARY_DIR}/targets/data/${mission}.sarpack)
  add_custom_command(OUTPUT ${pack}
    COMMAND ${SARRT_HOST_PRECOMPUTE} ${PROJECT_SOURCE_DIR}/data/missions/${mission}.toml -o ${pack} > ${pack}.txt
    DEPENDS ${SARRT_HOST_PRECOMPUTE} ${PROJECT_SOURCE_DIR}/data/missions/${mission}.toml
    COMMENT "sar-precompute ${mission}.toml (host)")
  add_custom_command(OUTPUT ${M7_GEN}/pack_${mission}.cpp
    COMMAND ${SARRT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/pack2c.py ${pack} ${M7_GEN}/pack_${mission}.cpp sarrt_pack
    DEPENDS ${pack} ${PROJECT_SOURCE_DIR}/tools/pack2c.py
    COMMENT "pack2c ${mission}.sarpack")
  add_custom_command(OUTPUT ${M7_GEN}/ref_${mission}.hpp
    COMMAND ${M7_HOST_BIN}/sar-mkref ${pack} ${M7_GEN}/ref_${mission}.hpp ref
    DEPENDS ${pack} targets_host_x86_64 ${M7_HOST_BIN}/sar-mkref
    COMMENT "sar-mkref ${mission} (host references)")
  add_custom_target(m7_ref_${mission} DEPENDS ${M7_GEN}/ref_${mission}.hpp)
  add_library(m7_pack_${mission} OBJECT ${M7_GEN}/pack_${mission}.cpp)
endforeach()

# --- Firmware ----------------------------------------------------------------
# Stack depth report for tools/footprint: every object of the image.
set(M7_SU_FLAGS -fstack-usage -fcallgraph-info=su)
target_compile_options(sarrt PRIVATE ${M7_SU_FLAGS})
add_library(m7_support STATIC ${M7_DIR}/startup.cpp ${M7_DIR}/semihost.cpp
            ${M7_COMMON}/replay.cpp ${M7_COMMON}/replay_obs.cpp ${M7_COMMON}/cases.cpp)
target_include_directories(m7_support PUBLIC ${M7_DIR} ${M7_COMMON})
target_link_libraries(m7_support PUBLIC sarrt)
target_compile_options(m7_support PRIVATE ${M7_SU_FLAGS} -Wall -Wextra -Werror -Wconversion)

# No heap: any reference to these becomes an undefined __wrap_ symbol.
set(M7_HEAP_TRAP -Wl,--wrap=malloc,--wrap=free,--wrap=calloc,--wrap=realloc,--wrap=_malloc_r,--wrap=_free_r,--wrap=_calloc_r,--wrap=_realloc_r)
function(m7_firmware name)
  cmake_parse_arguments(F "" "PACK" "SOURCES;DEFINES" ${ARGN})
  add_executable(${name} ${F_SOURCES} $<TARGET_OBJECTS:m7_pack_${F_PACK}>)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE m7_support)
  target_compile_definitions(${name} PRIVATE ${F_DEFINES})
  target_compile_options(${name} PRIVATE ${M7_SU_FLAGS} -Wall -Wextra -Werror)
  target_link_options(${name} PRIVATE -T${M7_DIR}/m7.ld -nostartfiles --specs=nano.specs ${M7_HEAP_TRAP}
                      -Wl,-Map=$<TARGET_FILE:${name}>.map -Wl,--print-memory-usage)
  set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS ${M7_DIR}/m7.ld)
endfunction()

foreach(mission ${M7_MISSIONS})
  m7_firmware(sarrt-m7-tests-${mission} PACK ${mission} SOURCES ${M7_DIR}/ontarget.cpp
              DEFINES SARRT_M7_REF_HEADER="${M7_GEN}/ref_${mission}.hpp")
  add_dependencies(sarrt-m7-tests-${mission} m7_ref_${mission})
  set_source_files_properties(${M7_DIR}/ontarget.cpp PROPERTIES OBJECT_DEPENDS ${M7_GEN}/ref_${mission}.hpp)
endforeach()
# Replays: the CI one (demo, kCiSteps, CI budgets) and the full one (50 x 33,
# every observation, full budgets; label slow).
m7_firmware(sarrt-m7-replay-ci PACK demo SOURCES ${M7_DIR}/replay_main.cpp
            DEFINES SARRT_M7_REPLAY_STEPS=sarrt_targets::kCiSteps
                    SARRT_M7_REPLAY_UPDATE_ITERS=sarrt_targets::kCiUpdateIterations
                    SARRT_M7_REPLAY_PLAN_ITERS=sarrt_targets::kCiPlanIterations)
m7_firmware(sarrt-m7-replay-full PACK bayreuth SOURCES ${M7_DIR}/replay_main.cpp
            DEFINES SARRT_M7_REPLAY_STEPS=sarrt_targets::kReplayObsBayreuthCount
                    SARRT_M7_REPLAY_UPDATE_ITERS=sarrt_targets::kFullUpdateIterations
                    SARRT_M7_REPLAY_PLAN_ITERS=sarrt_targets::kFullPlanIterations)

# Link traps, built only by their tests: a malloc reference and a RAM overflow
# must fail the link.
add_executable(m7-trap-malloc EXCLUDE_FROM_ALL ${M7_DIR}/trap_malloc.cpp)
add_executable(m7-trap-ram EXCLUDE_FROM_ALL ${M7_DIR}/trap_ram.cpp)
foreach(t m7-trap-malloc m7-trap-ram)
  target_link_libraries(${t} PRIVATE m7_support)
  target_link_options(${t} PRIVATE -T${M7_DIR}/m7.ld -nostartfiles --specs=nano.specs ${M7_HEAP_TRAP})
endforeach()

# --- Tests ---------------------------------------------------------------------
enable_testing()
add_test(NAME m7_ontarget_demo COMMAND sarrt-m7-tests-demo)
add_test(NAME m7_ontarget_bayreuth COMMAND sarrt-m7-tests-bayreuth)
set_tests_properties(m7_ontarget_demo m7_ontarget_bayreuth PROPERTIES
  PASS_REGULAR_EXPRESSION " 0 failed" FAIL_REGULAR_EXPRESSION "FAIL " TIMEOUT 600)
add_test(NAME m7_link_trap_malloc COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target m7-trap-malloc)
set_tests_properties(m7_link_trap_malloc PROPERTIES PASS_REGULAR_EXPRESSION "undefined reference to `__wrap_malloc'")
add_test(NAME m7_link_trap_ram COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target m7-trap-ram)
set_tests_properties(m7_link_trap_ram PROPERTIES PASS_REGULAR_EXPRESSION "will not fit in region `RAM'|RAM budget")
set_tests_properties(m7_link_trap_malloc m7_link_trap_ram PROPERTIES RUN_SERIAL TRUE)
add_test(NAME rt_symbol_allowlist_m7
         COMMAND ${M7_COMMON}/check_cross_symbols.sh ${PROJECT_SOURCE_DIR}/tests/check_rt_symbols.sh
                 $<TARGET_FILE:sarrt> ${CMAKE_NM})
add_test(NAME rt_symbol_allowlist_aarch64
         COMMAND ${M7_COMMON}/check_cross_symbols.sh ${PROJECT_SOURCE_DIR}/tests/check_rt_symbols.sh
                 ${M7_A64_BIN}/rt/libsarrt.a aarch64-linux-gnu-nm)

set(M7_QEMU ${CMAKE_CROSSCOMPILING_EMULATOR})
string(REPLACE ";" " " M7_QEMU_STR "${M7_QEMU}")
add_test(NAME replay_cross_ci
         COMMAND ${M7_COMMON}/compare_replays.sh ${CMAKE_BINARY_DIR}/targets/replay-ci
                 ${CMAKE_BINARY_DIR}/targets/data/demo.sarpack ci
                 ${M7_HOST_BIN}/sar-replay ${M7_A64_BIN}/sar-replay $<TARGET_FILE:sarrt-m7-replay-ci> "${M7_QEMU_STR}")
add_test(NAME replay_cross_full
         COMMAND ${M7_COMMON}/compare_replays.sh ${CMAKE_BINARY_DIR}/targets/replay-full
                 ${CMAKE_BINARY_DIR}/targets/data/bayreuth.sarpack full
                 ${M7_HOST_BIN}/sar-replay ${M7_A64_BIN}/sar-replay $<TARGET_FILE:sarrt-m7-replay-full> "${M7_QEMU_STR}")
set_tests_properties(replay_cross_ci replay_cross_full PROPERTIES TIMEOUT 1500)
set_tests_properties(replay_cross_full m7_ontarget_bayreuth PROPERTIES LABELS slow)

# --- HIL node on the UART (sarrt-m7-node) ------------------------------------
# The scenario's model pack (hil/scenarios/D.toml on the default map, written
# by the release build's sar-hil --write-pack) in flash; hil/device's node loop
# on UART0. Test hil_link_m7: the host harness drives the same short scenario
# against an x86-64 sar-node built with the cortex_m7 profile (targets/host),
# against this firmware under qemu-system-arm (UART0 on QEMU's stdio), and
# in-process (host profile); every decision must be identical.
set(SARRT_HOST_HIL ${PROJECT_SOURCE_DIR}/build/release/hil/sar-hil
    CACHE FILEPATH "host sar-hil (the release preset's build) for the HIL node pack and test")
if(EXISTS ${SARRT_HOST_HIL})
  set(hil_pack ${CMAKE_BINARY_DIR}/targets/data/hil_D.sarpack)
  add_custom_command(OUTPUT ${hil_pack}
    COMMAND ${SARRT_HOST_HIL} --scenario ${PROJECT_SOURCE_DIR}/hil/scenarios/D.toml --write-pack ${hil_pack} > ${hil_pack}.txt
    DEPENDS ${SARRT_HOST_HIL} ${PROJECT_SOURCE_DIR}/hil/scenarios/D.toml
    COMMENT "sar-hil --write-pack (scenario D, host)")
  add_custom_command(OUTPUT ${M7_GEN}/pack_hil_D.cpp
    COMMAND ${SARRT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/pack2c.py ${hil_pack} ${M7_GEN}/pack_hil_D.cpp sarrt_pack
    DEPENDS ${hil_pack} ${PROJECT_SOURCE_DIR}/tools/pack2c.py
    COMMENT "pack2c hil_D.sarpack")
  add_library(m7_pack_hil_D OBJECT ${M7_GEN}/pack_hil_D.cpp)
  set(HIL_DEVICE_DIR ${PROJECT_SOURCE_DIR}/hil/device)
  add_library(m7_hil_device STATIC ${HIL_DEVICE_DIR}/mavlink.cpp ${HIL_DEVICE_DIR}/node.cpp ${HIL_DEVICE_DIR}/journal.cpp ${HIL_DEVICE_DIR}/geo.cpp)
  target_include_directories(m7_hil_device PUBLIC ${HIL_DEVICE_DIR})
  target_link_libraries(m7_hil_device PUBLIC sarrt)
  target_compile_options(m7_hil_device PRIVATE ${M7_SU_FLAGS} -Wall -Wextra -Werror -Wconversion -Wshadow)
  m7_firmware(sarrt-m7-node PACK hil_D SOURCES ${M7_DIR}/node_main.cpp ${M7_DIR}/flash_journal.cpp)
  target_link_libraries(sarrt-m7-node PRIVATE m7_hil_device)
  # Test build: a power cut (SYSRESETREQ) 20 bytes into the record of
  # observation 3 on the cold start: 32 header + 64 session + 3 x 64 + 20.
  m7_firmware(sarrt-m7-node-powercut PACK hil_D SOURCES ${M7_DIR}/node_main.cpp ${M7_DIR}/flash_journal.cpp
              DEFINES SARRT_M7_POWER_CUT_AT=308)
  target_link_libraries(sarrt-m7-node-powercut PRIVATE m7_hil_device)

  set(M7_NODE_QEMU "${QEMU_SYSTEM_ARM} -M mps2-an500 -display none -monitor none -serial stdio -semihosting-config enable=on,target=native -kernel")
  add_test(NAME hil_link_m7
           COMMAND ${M7_COMMON}/hil_compare.sh ${CMAKE_BINARY_DIR}/targets/hil-link
                   ${SARRT_HOST_HIL} ${PROJECT_SOURCE_DIR}/hil/scenarios/D.toml
                   x86-64-node-m7-profile ${M7_HOST_BIN}/sar-node
                   cortex-m7-node "${M7_NODE_QEMU} $<TARGET_FILE:sarrt-m7-node>"
                   x86-64-in-process -)
  set_tests_properties(hil_link_m7 PROPERTIES TIMEOUT 900 LABELS hil)
  # The M7 node's UART RX interrupt took the bytes that arrived while the loop
  # computed (the harness's retransmissions and heartbeats during update and
  # plan), and its ring buffer dropped none (the node's semihosting log).
  add_test(NAME hil_m7_rx_interrupt
           COMMAND sh -c "f=${CMAKE_BINARY_DIR}/targets/hil-link/cortex-m7-node.txt; grep 'rx interrupt' $f | tail -n 1; grep -q 'rx interrupt took [1-9][0-9]* bytes while the loop computed' $f && ! grep -q 'ring drops [1-9]' $f")
  set_tests_properties(hil_m7_rx_interrupt PROPERTIES DEPENDS hil_link_m7 LABELS hil TIMEOUT 30)
  # The flash journal across resets (QEMU monitor system_reset at 5 points of
  # a 12-decision mission, one of them during a replay): decisions equal the
  # uninterrupted run's (targets/common/hil_reset.sh; about 35 s).
  set(M7_NODE_QEMU_MON "${QEMU_SYSTEM_ARM} -M mps2-an500 -display none -serial stdio -semihosting-config enable=on,target=native")
  add_test(NAME hil_m7_journal_resets
           COMMAND ${M7_COMMON}/hil_reset.sh ${CMAKE_BINARY_DIR}/targets/hil-resets ${SARRT_HOST_HIL}
                   ${PROJECT_SOURCE_DIR}/hil/scenarios/D.toml "${M7_NODE_QEMU_MON}" $<TARGET_FILE:sarrt-m7-node>
                   ${CMAKE_NM} 1,3,3,6,9)
  set_tests_properties(hil_m7_journal_resets PROPERTIES TIMEOUT 300 LABELS hil)
  # A power cut in the middle of a journal record (the powercut build resets
  # itself by SYSRESETREQ while programming observation 3's record): the
  # node drops the torn record, replays 0-2, the harness's retransmission of
  # observation 3 is applied once, and every decision equals the in-process run's.
  add_test(NAME hil_m7_journal_power_cut
           COMMAND sh -c "HIL_ARGS='--strategies mctsjump --plan-iters 300 --update-iters 3 --max-decisions 8 --maps-after 0' ${M7_COMMON}/hil_compare.sh ${CMAKE_BINARY_DIR}/targets/hil-power-cut ${SARRT_HOST_HIL} ${PROJECT_SOURCE_DIR}/hil/scenarios/D.toml in-process - cortex-m7-powercut '${M7_NODE_QEMU} $<TARGET_FILE:sarrt-m7-node-powercut>' && grep -q 'journal holds 1 session, 3 observations; dropped 48 torn bytes' ${CMAKE_BINARY_DIR}/targets/hil-power-cut/cortex-m7-powercut.txt && grep 'torn bytes' ${CMAKE_BINARY_DIR}/targets/hil-power-cut/cortex-m7-powercut.txt")
  set_tests_properties(hil_m7_journal_power_cut PROPERTIES TIMEOUT 300 LABELS hil)
  # Heartbeats at 1 Hz from the SysTick interrupt while the node computes
  # decisions of several seconds (100,000 plans; targets/common/hil_heartbeat.sh; about 20 s).
  add_test(NAME hil_m7_heartbeat_during_decisions
           COMMAND ${M7_COMMON}/hil_heartbeat.sh ${CMAKE_BINARY_DIR}/targets/hil-heartbeat ${SARRT_HOST_HIL}
                   ${PROJECT_SOURCE_DIR}/hil/scenarios/D.toml "${M7_NODE_QEMU} $<TARGET_FILE:sarrt-m7-node>")
  set_tests_properties(hil_m7_heartbeat_during_decisions PROPERTIES TIMEOUT 300 LABELS hil)
else()
  message(WARNING "cortex-m7: ${SARRT_HOST_HIL} not found (build the release preset first): no sarrt-m7-node")
endif()
