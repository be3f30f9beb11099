// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-pieces PACK [SEG0_BYTES]
// The runtime's memory pieces for one pack, as rt's memory_requirements
// (memory_requirements_split with SEG0_BYTES as factor segment 0) gives
// them: one line "<name> <bytes>" per rt.hpp Piece, in Piece order, names
// with '_' for ' ' ("factor_values_0"). Built with the Cortex-M7 capacity
// profile (targets/host), so the sizes are the firmware's; 64-bit, so the
// scratch piece may be up to 8 bytes larger than the 32-bit M7 needs (never
// smaller). tools/pack2c.py --header reads this output into the mission's
// piece macros (per-mission firmware builds, targets/cortex-m7/h743_memory.cpp).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "linux_io.hpp"
#include "sarrt/rt.hpp"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: sar-pieces PACK [SEG0_BYTES]\n");
    return 2;
  }
  const auto pack = sarrt_host_targets::read_pack(argv[1]);
  sarrt::PieceSize p[sarrt::kNumPieces];
  sarrt::Status st;
  if (argc == 3) {
    char* end = nullptr;
    const unsigned long long seg0 = std::strtoull(argv[2], &end, 10);
    if (end == argv[2] || *end != '\0') {
      std::fprintf(stderr, "sar-pieces: %s is not a byte count\n", argv[2]);
      return 2;
    }
    st = sarrt::memory_requirements_split(pack.data(), pack.len, static_cast<std::size_t>(seg0), p);
  } else {
    st = sarrt::memory_requirements(pack.data(), pack.len, p);
  }
  if (st != sarrt::Status::kOk) {
    std::fprintf(stderr, "sar-pieces: %s: %s\n", argv[1], sarrt::status_name(st));
    return 1;
  }
  for (std::int32_t k = 0; k < sarrt::kNumPieces; ++k) {
    std::string name = sarrt::piece_name(static_cast<sarrt::Piece>(k));
    for (char& c : name)
      if (c == ' ') c = '_';
    std::printf("%s %zu\n", name.c_str(), p[k].bytes);
  }
  return 0;
}
