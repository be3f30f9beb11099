// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// libFuzzer target: like fuzz_pack.cpp, but total_bytes and the CRC-32 of
// the mutated input are recomputed before validation, so mutations reach the
// section table, capacity, index, permutation, elimination-tree and slot-map
// checks and, when they pass, init/update/plan on a structurally odd pack.
#include "fuzz_pack_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sarrt_fuzz::fuzz_pack_one(data, size, /*fix_crc=*/true);
}
