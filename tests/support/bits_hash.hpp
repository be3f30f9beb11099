// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bits_hash.hpp: FNV-1a over the bytes of doubles, for tests that pin a
// result's bits across targets (the same hash on x86-64, aarch64, M7).
#pragma once
#include <cstdint>
#include <cstring>
#include <vector>

namespace sarrt_test {

inline std::uint64_t fnv_doubles(const std::vector<double>& v) {
  std::uint64_t h = 1469598103934665603ull;
  for (double x : v) {
    unsigned char b[8];
    std::memcpy(b, &x, 8);
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
  }
  return h;
}

}  // namespace sarrt_test
