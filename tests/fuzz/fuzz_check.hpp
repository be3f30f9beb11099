// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// fuzz_check.hpp: a broken contract or invariant in a fuzz target aborts, so
// that libFuzzer (and the CTest replay) report it with the line and the
// condition. Host test code.
#pragma once
#include <cstdio>
#include <cstdlib>

#define SARRT_FUZZ_REQUIRE(target, what, cond)                                             \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      std::fprintf(stderr, "%s: %s broken at line %d: %s\n", target, what, __LINE__, #cond); \
      std::abort();                                                                        \
    }                                                                                      \
  } while (0)
