# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest readme_quickstart_is_example: the code block under the marker
# "<!-- quickstart: examples/search.c -->" in README.md equals the region of
# examples/search.c between "/* [quickstart] */" and "/* [quickstart-end] */",
# less its two-space indent, so the README's quick start compiles as written.
#   cmake -DREADME=README.md -DEXAMPLE=examples/search.c -P check_readme.cmake
file(READ ${EXAMPLE} ex)
set(open_mark "  /* [quickstart] */\n")
set(close_mark "  /* [quickstart-end] */")
string(FIND "${ex}" "${open_mark}" a)
string(FIND "${ex}" "${close_mark}" b)
if(a LESS 0 OR b LESS a)
  message(FATAL_ERROR "${EXAMPLE}: no [quickstart] ... [quickstart-end] region")
endif()
string(LENGTH "${open_mark}" len)
math(EXPR a "${a} + ${len}")
math(EXPR len "${b} - ${a}")
string(SUBSTRING "${ex}" ${a} ${len} region)
string(REPLACE "\n  " "\n" region "\n${region}")
string(SUBSTRING "${region}" 1 -1 region)

file(READ ${README} md)
set(md_mark "<!-- quickstart: examples/search.c -->\n```c\n")
string(FIND "${md}" "${md_mark}" c)
if(c LESS 0)
  message(FATAL_ERROR "${README}: no '<!-- quickstart: examples/search.c -->' followed by a ```c block")
endif()
string(LENGTH "${md_mark}" len)
math(EXPR c "${c} + ${len}")
string(SUBSTRING "${md}" ${c} -1 rest)
string(FIND "${rest}" "\n```" d)
math(EXPR d "${d} + 1")
string(SUBSTRING "${rest}" 0 ${d} block)
if(NOT block STREQUAL region)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/quickstart_expected.c "${region}")
  message(FATAL_ERROR "README.md's quick start differs from ${EXAMPLE}'s [quickstart] region "
                      "(expected text written to ${CMAKE_CURRENT_BINARY_DIR}/quickstart_expected.c)")
endif()
message(STATUS "README quick start = ${EXAMPLE} [quickstart] region")
