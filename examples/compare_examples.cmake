# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest examples_agree: examples/search.c (C API) and examples/search.cpp
# (C++ API) on the same pack print the same lines (every decision and its
# whole plan), and at least one decision.
#   cmake -DEMULATOR="..." -DC_EXE=... -DCXX_EXE=... -DPACK=... -P compare_examples.cmake
separate_arguments(emu UNIX_COMMAND "${EMULATOR}")
foreach(which C CXX)
  execute_process(COMMAND ${emu} ${${which}_EXE} ${PACK} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${${which}_EXE} ${PACK}: exit ${rc}\n${out}${err}")
  endif()
  set(out_${which} "${out}")
endforeach()
message("${out_CXX}")
if(NOT out_C STREQUAL out_CXX)
  message(FATAL_ERROR "the C and C++ examples differ:\n--- C\n${out_C}--- C++\n${out_CXX}")
endif()
string(FIND "${out_C}" "decision 0:" first)
if(first LESS 0)
  message(FATAL_ERROR "no decision printed")
endif()
