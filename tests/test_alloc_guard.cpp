// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The allocation guard itself must be able to fail.
#include <gtest/gtest.h>
#include <gtest/gtest-spi.h>

#include <cstdlib>
#include <memory>

#include "alloc_guard.hpp"

TEST(AllocGuard, CountsOperatorNewAndMalloc) {
  const std::size_t before = sarrt_test::allocation_count();
  auto p = std::make_unique<int>(3);
  void* volatile q = std::malloc(16);
  std::free(q);
#if defined(__SANITIZE_ADDRESS__)
  EXPECT_GE(sarrt_test::allocation_count() - before, 1u);  // ASan owns malloc: operator new only
#else
  EXPECT_GE(sarrt_test::allocation_count() - before, 2u);
#endif
}

TEST(AllocGuard, FailsTheTestWhenSomethingAllocates) {
  EXPECT_NONFATAL_FAILURE(
      {
        sarrt_test::NoAllocGuard g;
        auto p = std::make_unique<double[]>(8);
        p[0] = 1.0;
      },
      "heap allocation");
}
