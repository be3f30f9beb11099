# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# aarch64 Linux preset (read by targets/targets.cmake): the HIL node for the
# target and its link test against the host harness.
#   sar-node   hil/device's node loop over stdin/stdout (targets/common/node_posix.cpp):
#              rt + hil/device + POSIX only; the pack comes over the link or --pack FILE
#   hil_link_aarch64  (CTest) the release build's sar-hil drives a short scenario
#              in-process on x86-64 and against this sar-node under qemu-aarch64;
#              the decisions must be identical (same default "host" profile on both sides)
set(SARRT_HIL_DEVICE_DIR ${PROJECT_SOURCE_DIR}/hil/device)
# Every device source (mavlink, node, journal, geo, ...): one list for the target.
file(GLOB SARRT_HIL_DEVICE_SRC CONFIGURE_DEPENDS ${SARRT_HIL_DEVICE_DIR}/*.cpp)
add_library(sarrt_node_device STATIC ${SARRT_HIL_DEVICE_SRC})
target_include_directories(sarrt_node_device PUBLIC ${SARRT_HIL_DEVICE_DIR})
target_link_libraries(sarrt_node_device PUBLIC sarrt)
target_compile_options(sarrt_node_device PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror -Wconversion -Wshadow)
add_executable(sar-node ${SARRT_TARGETS_DIR}/common/node_posix.cpp)
target_link_libraries(sar-node PRIVATE sarrt_node_device)
target_compile_options(sar-node PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror)
set_target_properties(sar-node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/targets)

set(SARRT_HOST_HIL ${PROJECT_SOURCE_DIR}/build/release/hil/sar-hil
    CACHE FILEPATH "host sar-hil (the release preset's build) for the HIL link test")
if(SARRT_TESTS AND CMAKE_CROSSCOMPILING_EMULATOR)
  if(EXISTS ${SARRT_HOST_HIL})
    string(REPLACE ";" " " SARRT_EMU_STR "${CMAKE_CROSSCOMPILING_EMULATOR}")
    add_test(NAME hil_link_aarch64
             COMMAND ${SARRT_TARGETS_DIR}/common/hil_compare.sh ${CMAKE_BINARY_DIR}/targets/hil-link
                     ${SARRT_HOST_HIL} ${PROJECT_SOURCE_DIR}/hil/scenarios/D.toml
                     x86-64-in-process -
                     aarch64-node "${SARRT_EMU_STR} $<TARGET_FILE:sar-node>")
    set_tests_properties(hil_link_aarch64 PROPERTIES TIMEOUT 600 LABELS hil)
  else()
    message(WARNING "aarch64: ${SARRT_HOST_HIL} not found (build the release preset first): no hil_link_aarch64 test")
  endif()
endif()
