# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# targets/: cross-target rules, read after the top-level CMakeLists.txt.
set(SARRT_TARGETS_DIR ${PROJECT_SOURCE_DIR}/targets)
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  include(${SARRT_TARGETS_DIR}/cortex-m7/firmware.cmake)
  include(${SARRT_TARGETS_DIR}/cortex-m7/calls.cmake)
else()
  include(${SARRT_TARGETS_DIR}/common/linux.cmake)
endif()
