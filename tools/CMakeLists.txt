# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Host tools written in C++: tools/<name>.cpp -> executable <name>.
file(GLOB SARRT_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${SARRT_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sarrt_host)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
endforeach()
