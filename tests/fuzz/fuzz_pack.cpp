// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// libFuzzer target: raw bytes as a mission pack (the CRC rejects almost every
// mutation, so this mostly exercises the header and checksum path; see
// fuzz_pack_nocrc.cpp for the structural checks). See fuzz_pack_common.hpp.
#include "fuzz_pack_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sarrt_fuzz::fuzz_pack_one(data, size, /*fix_crc=*/false);
}
