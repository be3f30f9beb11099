// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
#include "alloc_guard.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include <Eigen/Core>

namespace {
std::size_t g_count = 0;  // tests run single-threaded
}

// glibc lets the executable replace malloc & co.; forward to the __libc_*
// originals and count. Under ASan its interceptors own malloc: count
// operator new only there.
#if !defined(__SANITIZE_ADDRESS__) && defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  ++g_count;
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  ++g_count;
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  ++g_count;
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
#endif

void* operator new(std::size_t n) {
  ++g_count;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_count;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_count;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  ++g_count;
  return std::malloc(n ? n : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace sarrt_test {

std::size_t allocation_count() noexcept { return g_count; }

NoAllocGuard::NoAllocGuard() noexcept : start_(g_count) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(false);
#endif
}

NoAllocGuard::~NoAllocGuard() {
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  EXPECT_EQ(g_count - start_, 0u) << "heap allocation inside a NoAllocGuard scope";
}

std::size_t NoAllocGuard::allocations() const noexcept { return g_count - start_; }

}  // namespace sarrt_test
