// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// libFuzzer target: the MAVLink v2 stream decoder of the device
// (hil/device/mavlink.*). Input: byte 0 seeds the split sizes, the rest is
// the byte stream, pushed in pieces of 1 .. 600 bytes (some larger than the
// decoder's free room: push must take at most its room, issue 14 finding 4)
// with poll() drained between pushes. Invariants (abort = finding):
//  - every decoded frame is a frame of the input: its bytes, re-encoded
//    (STX, len, incompat 0, compat, seq, ids, msgid, payload, CRC), occur in
//    the stream in order, after the previous frame;
//  - a frame with canonical truncation and compat 0 re-encodes through
//    encode_frame to exactly those bytes, and every frame re-decodes to itself;
//  - the payload is zero-extended to the message's full length (len <= it);
//  - counters: frames_ok = frames returned; after every push and poll,
//    exactly: bytes taken by push = bytes_skipped + bytes of the decoded
//    frames + Decoder::buffered() (so a byte dropped without its
//    bytes_skipped increment is found at the poll that drops it), and at the
//    end buffered() < 2 * kMaxFrame;
//  - the split does not matter: one byte per push gives the same frames and
//    the same counters.
// Host test code (device headers).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "fuzz_check.hpp"
#include "mavlink.hpp"

namespace {

#define MAV_CHECK(cond) SARRT_FUZZ_REQUIRE("fuzz_mavlink", "invariant", cond)

using namespace sarrt_hil;

constexpr std::size_t kMaxInput = 1 << 16;

struct Result {
  std::uint32_t n_frames;
  std::uint16_t digest;  // CRC-16 chain over every decoded frame's bytes
  std::size_t decoded_bytes;
  Decoder end;  // the decoder at the end (its counters)
};

// The wire bytes of a decoded frame (what the sender must have sent).
std::int32_t wire_bytes(const Frame& f, std::uint8_t* out) {
  const MsgInfo* info = msg_info(f.msgid);
  MAV_CHECK(info != nullptr);
  MAV_CHECK(f.len >= 1 && f.len <= info->len);
  for (std::int32_t i = f.len; i < kMaxPayload; ++i) MAV_CHECK(f.payload[i] == 0);
  out[0] = kStx;
  out[1] = f.len;
  out[2] = 0;
  out[3] = f.compat;
  out[4] = f.seq;
  out[5] = f.sysid;
  out[6] = f.compid;
  out[7] = static_cast<std::uint8_t>(f.msgid);
  out[8] = static_cast<std::uint8_t>(f.msgid >> 8);
  out[9] = static_cast<std::uint8_t>(f.msgid >> 16);
  std::memcpy(out + kHeaderLen, f.payload, f.len);
  std::uint16_t crc = crc_accumulate(out + 1, static_cast<std::size_t>(kHeaderLen - 1 + f.len), 0xFFFF);
  crc = crc_accumulate(info->crc_extra, crc);
  out[kHeaderLen + f.len] = static_cast<std::uint8_t>(crc);
  out[kHeaderLen + f.len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return kHeaderLen + f.len + 2;
}

const std::uint8_t* find(const std::uint8_t* hay, std::size_t n, const std::uint8_t* needle, std::size_t k) {
  if (k > n) return nullptr;
  for (std::size_t i = 0; i + k <= n; ++i)
    if (hay[i] == needle[0] && std::memcmp(hay + i, needle, k) == 0) return hay + i;
  return nullptr;
}

void check_frame(const Frame& f, const std::uint8_t* s, std::size_t n, std::size_t* pos, Result* r) {
  std::uint8_t w[kMaxFrame];
  const std::int32_t k = wire_bytes(f, w);
  // In the stream, in order, not overlapping the previous frame.
  const std::uint8_t* at = find(s + *pos, n - *pos, w, static_cast<std::size_t>(k));
  MAV_CHECK(at != nullptr);
  *pos = static_cast<std::size_t>(at - s) + static_cast<std::size_t>(k);
  r->decoded_bytes += static_cast<std::size_t>(k);
  r->digest = crc_accumulate(w, static_cast<std::size_t>(k), r->digest);
  // encode_frame gives the same bytes for a canonically truncated frame.
  const MsgInfo* info = msg_info(f.msgid);
  std::int32_t canon = info->len;
  while (canon > 1 && f.payload[canon - 1] == 0) --canon;
  std::uint8_t e[kMaxFrame];
  const std::int32_t ke = encode_frame(f.msgid, f.seq, f.sysid, f.compid, f.payload, e);
  MAV_CHECK(ke == kHeaderLen + canon + 2);
  if (canon == f.len && f.compat == 0) MAV_CHECK(ke == k && std::memcmp(e, w, static_cast<std::size_t>(k)) == 0);
  // And re-decodes to itself.
  Decoder d2;
  MAV_CHECK(d2.push(e, static_cast<std::size_t>(ke)) == static_cast<std::size_t>(ke));
  Frame g;
  MAV_CHECK(d2.poll(&g));
  MAV_CHECK(g.msgid == f.msgid && g.seq == f.seq && g.sysid == f.sysid && g.compid == f.compid && g.compat == 0);
  MAV_CHECK(std::memcmp(g.payload, f.payload, kMaxPayload) == 0);
  MAV_CHECK(!d2.poll(&g) && d2.frames_ok == 1 && d2.bytes_skipped == 0 && d2.crc_errors == 0);
}

// Decodes s[0, n) pushed in pieces from the split generator (seed 0: one byte at a time).
Result decode(const std::uint8_t* s, std::size_t n, std::uint32_t seed) {
  Result r{};
  Decoder d;
  Frame f;
  std::size_t off = 0, pos = 0;
  int zero_takes = 0;
  std::uint32_t x = seed * 2654435761u + 12345u;
  while (off < n) {
    std::size_t piece = 1;
    if (seed != 0) {
      x = x * 1103515245u + 12345u;
      const std::uint32_t r8 = (x >> 16) & 0xFFu;
      piece = r8 < 200 ? 1 + (r8 % 16) : r8 < 250 ? 1 + ((x >> 8) % 300) : 600;  // 600 > the room
    }
    if (piece > n - off) piece = n - off;
    const std::size_t took = d.push(s + off, piece);
    MAV_CHECK(took <= piece);
    off += took;
    MAV_CHECK(off == d.bytes_skipped + r.decoded_bytes + static_cast<std::size_t>(d.buffered()));
    while (d.poll(&f)) {
      ++r.n_frames;
      check_frame(f, s, n, &pos, &r);
      MAV_CHECK(off == d.bytes_skipped + r.decoded_bytes + static_cast<std::size_t>(d.buffered()));
    }
    MAV_CHECK(off == d.bytes_skipped + r.decoded_bytes + static_cast<std::size_t>(d.buffered()));
    // No progress only if the buffer was full, and then poll made room.
    zero_takes = took == 0 ? zero_takes + 1 : 0;
    MAV_CHECK(zero_takes < 2);
  }
  while (d.poll(&f)) {
    ++r.n_frames;
    check_frame(f, s, n, &pos, &r);
  }
  r.end = d;
  MAV_CHECK(d.frames_ok == r.n_frames);
  MAV_CHECK(n == d.bytes_skipped + r.decoded_bytes + static_cast<std::size_t>(d.buffered()));
  MAV_CHECK(d.buffered() >= 0 && d.buffered() < 2 * kMaxFrame);
  MAV_CHECK(d.crc_errors + d.unknown_msgs <= d.bytes_skipped);
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > kMaxInput) return 0;
  const std::uint32_t seed = 1u + data[0];
  const Result a = decode(data + 1, size - 1, seed);
  const Result b = decode(data + 1, size - 1, 0);
  MAV_CHECK(a.n_frames == b.n_frames && a.digest == b.digest && a.decoded_bytes == b.decoded_bytes);
  const Decoder &x = a.end, &y = b.end;
  MAV_CHECK(x.crc_errors == y.crc_errors && x.unknown_msgs == y.unknown_msgs && x.bytes_skipped == y.bytes_skipped);
  MAV_CHECK(x.v1_frames == y.v1_frames && x.signed_frames == y.signed_frames);
  return 0;
}

// For replay_main.cpp: every input runs to the end (3), as the pack targets report.
extern "C" int sarrt_fuzz_last_depth() { return 3; }
