# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Included at the end of the top-level project() call of the cross presets
# (CMAKE_PROJECT_sarrt_INCLUDE in CMakePresets.json). It defers reading
# targets/targets.cmake until the top-level CMakeLists.txt is done, so the
# target rules see the sarrt library and the test set without a change to
# the top-level file. (Deferred calls may not add_subdirectory, hence include:
# targets.cmake runs in the top directory's scope and names paths in full.)
# (Arguments of deferred calls are expanded when they run, hence the variable.)
set(SARRT_TARGETS_RULES ${CMAKE_CURRENT_LIST_DIR}/targets.cmake)
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL include ${SARRT_TARGETS_RULES})
