// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Pack header checks that need no real pack (round trips with real packs are
// in test_host_pack.cpp and test_host_runtime.cpp).
#include <gtest/gtest.h>

#include <cstring>

#include "alloc_guard.hpp"
#include "sarrt/pack.hpp"

namespace {

alignas(8) unsigned char g_buf[4096];
sarrt::PackScratch g_scratch;

// Bitwise reference CRC-32 (the textbook shift-register form).
std::uint32_t crc_reference(const unsigned char* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t k = 0; k < n; ++k) {
    c ^= p[k];
    for (int b = 0; b < 8; ++b) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

}  // namespace

TEST(Crc32, CheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(sarrt::crc32(s, 9), 0xCBF43926u);  // CRC-32/ISO-HDLC check value
}

TEST(Crc32, MatchesBitwiseReferenceAndChains) {
  for (std::size_t k = 0; k < sizeof(g_buf); ++k) g_buf[k] = static_cast<unsigned char>((k * 131u + 7u) ^ (k >> 3));
  EXPECT_EQ(sarrt::crc32(g_buf, sizeof(g_buf)), crc_reference(g_buf, sizeof(g_buf)));
  const std::uint32_t a = sarrt::crc32(g_buf, 1000);
  EXPECT_EQ(sarrt::crc32(g_buf + 1000, sizeof(g_buf) - 1000, a), crc_reference(g_buf, sizeof(g_buf)));
}

TEST(Pack, RejectsNullTooShortAndMisaligned) {
  sarrt::PackView v{};
  std::memset(g_buf, 0, sizeof(g_buf));
  sarrt_test::NoAllocGuard guard;
  EXPECT_EQ(sarrt::validate_pack(nullptr, 100, g_scratch, &v), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(sarrt::validate_pack(g_buf, 10, g_scratch, &v), sarrt::Status::kCorruptPack);
  EXPECT_EQ(sarrt::validate_pack(g_buf + 4, 100, g_scratch, &v), sarrt::Status::kMisaligned);
  EXPECT_EQ(sarrt::validate_pack(g_buf, sizeof(g_buf), g_scratch, &v), sarrt::Status::kBadMagic);
}

TEST(Pack, RejectsVersionAndChecksum) {
  sarrt::PackView v{};
  std::memset(g_buf, 0, sizeof(g_buf));
  auto* h = reinterpret_cast<sarrt::PackHeader*>(g_buf);
  std::memcpy(h->magic, sarrt::kPackMagic, 8);
  h->header_bytes = sizeof(sarrt::PackHeader);
  h->total_bytes = 256;
  // Version 1 (with the kParent and kTerrain sections) and any future one.
  for (std::uint32_t version : {0u, 1u, sarrt::kPackVersion + 1u}) {
    h->version = version;
    EXPECT_EQ(sarrt::validate_pack(g_buf, sizeof(g_buf), g_scratch, &v), sarrt::Status::kBadVersion);
  }
  h->version = sarrt::kPackVersion;
  h->crc32 = sarrt::crc32(g_buf + 24, 256 - 24) ^ 1u;
  EXPECT_EQ(sarrt::validate_pack(g_buf, sizeof(g_buf), g_scratch, &v), sarrt::Status::kBadChecksum);
  // A consistent CRC over an empty section table is still refused, and `v` untouched.
  h->crc32 = sarrt::crc32(g_buf + 24, 256 - 24);
  v.n_cells = 1234;
  EXPECT_EQ(sarrt::validate_pack(g_buf, sizeof(g_buf), g_scratch, &v), sarrt::Status::kCorruptPack);
  EXPECT_EQ(v.n_cells, 1234);
}
