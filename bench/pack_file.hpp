// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bench/pack_file.hpp: reads a pack file into an 8-byte aligned buffer for
// the callgrind benches (bench_scrub, bench_bounds). Returns the length, or
// 0 with a message on stderr.
#pragma once
#include <cstdint>
#include <cstdio>
#include <vector>

inline std::size_t read_pack_file(const char* path, std::vector<std::uint64_t>& buf) {
  buf.assign(1 << 20, 0);
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) {
    std::perror(path);
    return 0;
  }
  const std::size_t len = std::fread(buf.data(), 1, buf.size() * 8, f);
  std::fclose(f);
  return len;
}
