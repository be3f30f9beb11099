# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest sarrt_version_matches_project: the release number is written in three
# places that must agree: the CMake project() version (passed as EXPECTED),
# SARRT_VERSION_MAJOR/MINOR/PATCH in rt/include/sarrt/version.h (HEADER) and
# `version:` in CITATION.cff (CFF).
#   cmake -DEXPECTED=0.2.0 -DHEADER=.../version.h -DCFF=.../CITATION.cff -P check_version.cmake
foreach(v EXPECTED HEADER CFF)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "check_version.cmake: -D${v}=... missing")
  endif()
endforeach()
set(parts "")
foreach(p MAJOR MINOR PATCH)
  file(STRINGS ${HEADER} line REGEX "^#define SARRT_VERSION_${p} +[0-9]+ *$")
  list(LENGTH line n)
  if(NOT n EQUAL 1)
    message(FATAL_ERROR "${HEADER}: expected one '#define SARRT_VERSION_${p} <number>' line, found ${n}")
  endif()
  string(REGEX REPLACE "^#define SARRT_VERSION_${p} +([0-9]+) *$" "\\1" num "${line}")
  list(APPEND parts ${num})
endforeach()
list(JOIN parts "." header_version)
if(NOT header_version STREQUAL EXPECTED)
  message(FATAL_ERROR "version.h says ${header_version}, the CMake project says ${EXPECTED}")
endif()
file(STRINGS ${CFF} cff_line REGEX "^version: ")
string(REGEX REPLACE "^version: *\"?([^\" ]*)\"? *$" "\\1" cff_version "${cff_line}")
if(NOT cff_version STREQUAL EXPECTED)
  message(FATAL_ERROR "CITATION.cff says version ${cff_version}, the CMake project says ${EXPECTED}")
endif()
message(STATUS "version ${EXPECTED}: project, version.h and CITATION.cff agree")
