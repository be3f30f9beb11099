// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// alloc_guard.hpp: fails any test that allocates on the heap while a guard is
// active. The test binary replaces global operator new/delete and malloc's
// C++-visible entry points count into a thread-local counter (alloc_guard.cpp).
//
//   { sarrt_test::NoAllocGuard g;  ...rt calls...  }   // EXPECT in destructor
//
// Eigen: tests define EIGEN_RUNTIME_NO_MALLOC; the guard also calls
// Eigen::internal::set_is_malloc_allowed(false) while active.
#pragma once
#include <cstddef>

namespace sarrt_test {

/// Heap allocations (operator new, malloc, calloc, realloc) made by this
/// thread since the program started.
std::size_t allocation_count() noexcept;

class NoAllocGuard {
 public:
  NoAllocGuard() noexcept;
  ~NoAllocGuard();  ///< ADD_FAILURE() if anything was allocated in scope
  NoAllocGuard(const NoAllocGuard&) = delete;
  NoAllocGuard& operator=(const NoAllocGuard&) = delete;
  std::size_t allocations() const noexcept;  ///< so far in this scope
 private:
  std::size_t start_;
};

}  // namespace sarrt_test
