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
  BUILD_BYPRODUCTS ${M7_HOST_BIN}/sar-mkref ${M7_HOST_BIN}/sar-replay ${M7_HOST_BIN}/sar-bench-replay ${M7_HOST_BIN}/sar-node
                   ${M7_HOST_BIN}/sar-pieces)
ExternalProject_Add(targets_host_aarch64
  SOURCE_DIR ${SARRT_TARGETS_DIR}/host
  BINARY_DIR ${M7_A64_BIN}
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DSARRT_PROFILE=cortex_m7
             -DCMAKE_TOOLCHAIN_FILE=${SARRT_TARGETS_DIR}/toolchains/aarch64-linux-gnu.cmake
  INSTALL_COMMAND "" BUILD_ALWAYS ON
  BUILD_BYPRODUCTS ${M7_A64_BIN}/sar-replay ${M7_A64_BIN}/sar-bench-replay)

# --- Packs, their const arrays, the references ------------------------------
# pack2c writes each pack's const array and the header of its memory pieces
# (pack_<mission>_pieces.h: sar-pieces = rt's memory_requirements_split with
# factor segment 0 = M7_SEG0_BYTES = 460 KiB, which leaves 10.2 % of the
# 512 KiB AXI SRAM free; the rest of the values, segment 1, goes to DTCM),
# which the per-mission images compile h743_memory.cpp with.
set(M7_SEG0_BYTES 471040)
function(m7_pack2c mission pack)
  add_custom_command(OUTPUT ${M7_GEN}/pack_${mission}.cpp ${M7_GEN}/pack_${mission}_pieces.h
    COMMAND ${SARRT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/pack2c.py --header ${M7_GEN}/pack_${mission}_pieces.h
            --pieces "${M7_HOST_BIN}/sar-pieces {pack} ${M7_SEG0_BYTES}" ${pack} ${M7_GEN}/pack_${mission}.cpp sarrt_pack
    DEPENDS ${pack} ${PROJECT_SOURCE_DIR}/tools/pack2c.py targets_host_x86_64 ${M7_HOST_BIN}/sar-pieces
    COMMENT "pack2c ${mission}.sarpack (and its memory pieces)")
endfunction()
set(M7_MISSIONS demo bayreuth)
foreach(mission ${M7_MISSIONS})
  set(pack ${CMAKE_BINARY_DIR}/targets/data/${mission}.sarpack)
  add_custom_command(OUTPUT ${pack}
    COMMAND ${SARRT_HOST_PRECOMPUTE} ${PROJECT_SOURCE_DIR}/data/missions/${mission}.toml -o ${pack} > ${pack}.txt
    DEPENDS ${SARRT_HOST_PRECOMPUTE} ${PROJECT_SOURCE_DIR}/data/missions/${mission}.toml
    COMMENT "sar-precompute ${mission}.toml (host)")
  m7_pack2c(${mission} ${pack})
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
# ccache restores .su but not .ci (-fcallgraph-info) files, so objects from
# its cache would leave holes in the call graph: these targets compile
# without it (tools/footprint --stack-check also names objects without .ci).
set_property(TARGET sarrt m7_support PROPERTY CXX_COMPILER_LAUNCHER "")

# No heap: any reference to these becomes an undefined __wrap_ symbol.
set(M7_HEAP_TRAP -Wl,--wrap=malloc,--wrap=free,--wrap=calloc,--wrap=realloc,--wrap=_malloc_r,--wrap=_free_r,--wrap=_calloc_r,--wrap=_realloc_r)
# Linker scripts: h743.ld (the STM32H743 blocks) and m7.ld (one flat 1 MiB
# RAM). SARRT_M7_LAYOUT picks the images' script (default h743; flat for a
# profile whose pieces do not fit the blocks); the traps, the fit image and
# the probe always use h743.ld. sarrt-m7-node gives hil/device the pieces as
# a Memory (NodeBuffers::mem).
set(M7_H743_LD ${M7_DIR}/h743.ld)
set(SARRT_M7_LAYOUT h743 CACHE STRING "linker layout of the Cortex-M7 images: h743 (h743.ld) or flat (m7.ld)")
set_property(CACHE SARRT_M7_LAYOUT PROPERTY STRINGS h743 flat)
if(SARRT_M7_LAYOUT STREQUAL "h743")
  set(M7_IMAGE_LD ${M7_H743_LD})
else()
  set(M7_IMAGE_LD ${M7_DIR}/m7.ld)
endif()
# Each image compiles h743_memory.cpp itself: with SIZED (per mission) its
# pieces are the sizes its pack needs (pack_<PACK>_pieces.h) and the image
# runs only that pack; without, the cortex_m7 profile's capacity (any pack).
function(m7_firmware name)
  cmake_parse_arguments(F "SIZED" "PACK;LD" "SOURCES;DEFINES" ${ARGN})
  if(NOT F_LD)
    set(F_LD ${M7_IMAGE_LD})
  endif()
  add_executable(${name} ${F_SOURCES} ${M7_DIR}/h743_memory.cpp $<TARGET_OBJECTS:m7_pack_${F_PACK}>)
  if(F_SIZED)
    target_sources(${name} PRIVATE ${M7_GEN}/pack_${F_PACK}_pieces.h)  # generated before the image compiles
    target_compile_definitions(${name} PRIVATE SARRT_M7_PIECES_HEADER="${M7_GEN}/pack_${F_PACK}_pieces.h")
  endif()
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE m7_support)
  target_compile_definitions(${name} PRIVATE ${F_DEFINES})
  target_compile_options(${name} PRIVATE ${M7_SU_FLAGS} -Wall -Wextra -Werror)
  target_link_options(${name} PRIVATE -T${F_LD} -nostartfiles --specs=nano.specs ${M7_HEAP_TRAP}
                      -Wl,-Map=$<TARGET_FILE:${name}>.map -Wl,--print-memory-usage)
  set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS ${F_LD})
  set_property(TARGET ${name} PROPERTY CXX_COMPILER_LAUNCHER "")  # .ci files (see m7_support)
endfunction()

# The H743 probe: the 50 x 33 replay image linked with h743.ld whatever
# SARRT_M7_LAYOUT says, with --noinhibit-exec so that a block overflow is
# reported (ld's warnings in the build log) and the ELF still written:
# tools/footprint --memory reads the block table from it while the images
# are on the flat layout. Never run.
m7_firmware(sarrt-m7-h743-probe SIZED LD ${M7_H743_LD} PACK bayreuth SOURCES ${M7_DIR}/replay_main.cpp
            DEFINES SARRT_M7_REPLAY_STEPS=sarrt_targets::kReplayObsBayreuthCount
                    SARRT_M7_REPLAY_UPDATE_ITERS=sarrt_targets::kFullUpdateIterations
                    SARRT_M7_REPLAY_PLAN_ITERS=sarrt_targets::kFullPlanIterations)
target_link_options(sarrt-m7-h743-probe PRIVATE -Wl,--noinhibit-exec)

foreach(mission ${M7_MISSIONS})
  if(mission STREQUAL "bayreuth")
    set(sized SIZED)  # the 50 x 33 images: pieces sized for the mission (targets/README.md block table)
  else()
    set(sized)        # the demo images: the profile's capacity (the generic sizes)
  endif()
  m7_firmware(sarrt-m7-tests-${mission} ${sized} PACK ${mission} SOURCES ${M7_DIR}/ontarget.cpp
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
m7_firmware(sarrt-m7-replay-full SIZED PACK bayreuth SOURCES ${M7_DIR}/replay_main.cpp
            DEFINES SARRT_M7_REPLAY_STEPS=sarrt_targets::kReplayObsBayreuthCount
                    SARRT_M7_REPLAY_UPDATE_ITERS=sarrt_targets::kFullUpdateIterations
                    SARRT_M7_REPLAY_PLAN_ITERS=sarrt_targets::kFullPlanIterations)

# Link traps, built only by their tests: a malloc reference and an overflow of
# any block of the H743 layout must fail the link. Block sizes as in h743.ld
# (name, input section attribute of h743.hpp, bytes the trap array adds
# beyond what the block can hold). DTCM also holds the 12 KiB stack; FLASH
# ends where the journal sector starts.
add_executable(m7-trap-malloc EXCLUDE_FROM_ALL ${M7_DIR}/trap_malloc.cpp)
set(M7_TRAPS m7-trap-malloc)
set(M7_STACK_BYTES 12288)
set(M7_BLOCKS "DTCM:SARRT_M7_IN_DTCM:131072" "AXI:SARRT_M7_IN_AXI:524288"
              "SRAM123:SARRT_M7_IN_SRAM123:294912" "SRAM4:SARRT_M7_IN_SRAM4:65536" "FLASH::1966080")
set(M7_FIT_DEFS SARRT_FIT)
set(M7_BLOCK_NAMES DTCM AXI SRAM123 SRAM4 FLASH)
foreach(b ${M7_BLOCKS})
  string(REPLACE ":" ";" b "${b}")
  list(GET b 0 block)
  list(GET b 1 attr)
  list(GET b 2 bytes)
  string(TOLOWER ${block} lower)
  if(block STREQUAL "DTCM")
    math(EXPR trap "${bytes} - ${M7_STACK_BYTES} + 8")     # cannot fit beside the stack
    math(EXPR fit "${bytes} - ${M7_STACK_BYTES} - 1024")    # fits beside the stack, .data and .bss
  elseif(block STREQUAL "FLASH")
    math(EXPR trap "${bytes} + 8")
    math(EXPR fit "${bytes} - 65536")                       # code of the image: < 64 KiB
  else()
    math(EXPR trap "${bytes} + 8")
    set(fit ${bytes})                                        # nothing else lives there
  endif()
  add_executable(m7-trap-${lower} EXCLUDE_FROM_ALL ${M7_DIR}/trap_block.cpp)
  if(block STREQUAL "FLASH")
    target_compile_definitions(m7-trap-${lower} PRIVATE SARRT_TRAP_FLASH SARRT_TRAP_BYTES=${trap})
  else()
    target_compile_definitions(m7-trap-${lower} PRIVATE SARRT_TRAP_IN=${attr} SARRT_TRAP_BYTES=${trap})
  endif()
  list(APPEND M7_TRAPS m7-trap-${lower})
  list(APPEND M7_FIT_DEFS SARRT_FIT_${block}=${fit})
  add_test(NAME m7_link_trap_${lower} COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target m7-trap-${lower})
  set(others ${M7_BLOCK_NAMES})
  list(REMOVE_ITEM others ${block})
  string(REPLACE ";" "|" others "${others}")
  set_tests_properties(m7_link_trap_${lower} PROPERTIES
    PASS_REGULAR_EXPRESSION "will not fit in region `${block}'"
    FAIL_REGULAR_EXPRESSION "region `(${others})'")
  set(M7_TRAP_TESTS ${M7_TRAP_TESTS} m7_link_trap_${lower})
endforeach()
add_executable(m7-fit-blocks ${M7_DIR}/trap_block.cpp)
target_compile_definitions(m7-fit-blocks PRIVATE ${M7_FIT_DEFS})
list(APPEND M7_TRAPS m7-fit-blocks)
foreach(t ${M7_TRAPS})
  target_link_libraries(${t} PRIVATE m7_support)
  target_link_options(${t} PRIVATE -T${M7_H743_LD} -nostartfiles --specs=nano.specs ${M7_HEAP_TRAP})
  set_property(TARGET ${t} APPEND PROPERTY LINK_DEPENDS ${M7_H743_LD})
endforeach()

# --- Tests ---------------------------------------------------------------------
enable_testing()
add_test(NAME m7_ontarget_demo COMMAND sarrt-m7-tests-demo)
add_test(NAME m7_ontarget_bayreuth COMMAND sarrt-m7-tests-bayreuth)
set_tests_properties(m7_ontarget_demo m7_ontarget_bayreuth PROPERTIES
  PASS_REGULAR_EXPRESSION " 0 failed" FAIL_REGULAR_EXPRESSION "FAIL " TIMEOUT 600)
add_test(NAME m7_link_trap_malloc COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target m7-trap-malloc)
set_tests_properties(m7_link_trap_malloc PROPERTIES PASS_REGULAR_EXPRESSION "undefined reference to `__wrap_malloc'")
add_test(NAME m7_link_fit_blocks COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target m7-fit-blocks)
# Startup zeroes every block: QEMU first fills each RAM block with 0xA5 (a
# loader device per block), then the fit image checks its nearly block-sized
# arrays are all zero (exit code = arrays not cleared).
set(M7_FILL ${CMAKE_BINARY_DIR}/targets/data/fill_a5.bin)
add_custom_command(OUTPUT ${M7_FILL}
  COMMAND ${SARRT_PYTHON3} -c "import sys; open(sys.argv[1], 'wb').write(bytes([0xA5]) * 524288)" ${M7_FILL}
  COMMENT "0xA5 fill for m7_zero_blocks" VERBATIM)
add_custom_target(m7_fill ALL DEPENDS ${M7_FILL})
set(M7_FILL_ARGS)
foreach(base 0x20000000 0x20100000 0x20200000 0x20300000)  # h743.ld: DTCM, AXI, SRAM123, SRAM4
  list(APPEND M7_FILL_ARGS -device loader,file=${M7_FILL},addr=${base})
endforeach()
add_test(NAME m7_zero_blocks COMMAND ${QEMU_SYSTEM_ARM} -M mps2-an500 -nographic -monitor none -serial none
                                     -semihosting-config enable=on,target=native ${M7_FILL_ARGS}
                                     -kernel $<TARGET_FILE:m7-fit-blocks>)
set_tests_properties(m7_zero_blocks PROPERTIES TIMEOUT 120)
set_tests_properties(m7_link_trap_malloc ${M7_TRAP_TESTS} m7_link_fit_blocks PROPERTIES RUN_SERIAL TRUE)
# The static worst-case stack (GCC's call graph, -fcallgraph-info=su) of the
# 50 x 33 images and the node fits their reserved stack, and no single frame
# is larger (a frame of 166 KB overran the 12 KiB stack silently).
add_test(NAME m7_stack_fits COMMAND ${SARRT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/footprint --stack-check
                                    --build ${CMAKE_BINARY_DIR})
set_tests_properties(m7_stack_fits PROPERTIES TIMEOUT 120)
# targets/README.md's H743 block table is the one the linked images give.
add_test(NAME m7_block_table_up_to_date COMMAND ${SARRT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/footprint --memory-check
                                                --build ${CMAKE_BINARY_DIR})
set_tests_properties(m7_block_table_up_to_date PROPERTIES TIMEOUT 120)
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
  m7_pack2c(hil_D ${hil_pack})
  add_library(m7_pack_hil_D OBJECT ${M7_GEN}/pack_hil_D.cpp)
  set(HIL_DEVICE_DIR ${PROJECT_SOURCE_DIR}/hil/device)
  add_library(m7_hil_device STATIC ${HIL_DEVICE_DIR}/mavlink.cpp ${HIL_DEVICE_DIR}/node.cpp ${HIL_DEVICE_DIR}/journal.cpp ${HIL_DEVICE_DIR}/geo.cpp)
  target_include_directories(m7_hil_device PUBLIC ${HIL_DEVICE_DIR})
  target_link_libraries(m7_hil_device PUBLIC sarrt)
  target_compile_options(m7_hil_device PRIVATE ${M7_SU_FLAGS} -Wall -Wextra -Werror -Wconversion -Wshadow)
  set_property(TARGET m7_hil_device PROPERTY CXX_COMPILER_LAUNCHER "")
  m7_firmware(sarrt-m7-node SIZED PACK hil_D SOURCES ${M7_DIR}/node_main.cpp ${M7_DIR}/flash_journal.cpp)
  target_link_libraries(sarrt-m7-node PRIVATE m7_hil_device)
  # Test build: a power cut (SYSRESETREQ) 20 bytes into the record of
  # observation 3 on the cold start: 32 header + 64 session + 3 x 64 + 20.
  m7_firmware(sarrt-m7-node-powercut SIZED PACK hil_D SOURCES ${M7_DIR}/node_main.cpp ${M7_DIR}/flash_journal.cpp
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
