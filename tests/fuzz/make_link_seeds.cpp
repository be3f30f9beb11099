// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// make_link_seeds DIR: writes the seed corpora of the link targets,
// DIR/corpus_mavlink/*.bin (wire bytes after a split byte, fuzz_mavlink.cpp)
// and DIR/corpus_node/*.bin (operation sequences, fuzz_node.cpp), including
// the crash sequences of issue 14's findings 1, 4 and 5. Deterministic:
// rerunning reproduces the committed files
// (build/release/tests/fuzz/make_link_seeds tests/fuzz).
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "mavlink.hpp"

using namespace sarrt_hil;
using Bytes = std::vector<std::uint8_t>;

namespace {

void write(const std::string& path, const Bytes& b) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  std::printf("%s: %zu bytes\n", path.c_str(), b.size());
}

void add_frame(Bytes& s, std::uint32_t msgid, const std::uint8_t* payload, std::uint8_t seq) {
  std::uint8_t f[kMaxFrame];
  const std::int32_t n = encode_frame(msgid, seq, 1, kCompAutopilot1, payload, f);
  s.insert(s.end(), f, f + n);
}

Bytes mixed_frames() {
  Bytes s;
  std::uint8_t p[kMaxPayload] = {};
  pack_heartbeat(Heartbeat{0, kTypeQuadrotor, kAutopilotPx4, 0, 4, 3}, p);
  add_frame(s, kMsgHeartbeat, p, 0);
  std::uint8_t q[kMaxPayload] = {};
  pack_sar_pack_begin(SarPackBegin{3, 1216, 0x12345678u, 10, 1, 1}, q);
  add_frame(s, kMsgSarPackBegin, q, 1);
  SarPackChunk c{};
  c.crc32 = 0x12345678u;
  c.chunk = 2;
  c.len = kChunkData;
  for (int i = 0; i < kChunkData; ++i) c.data[i] = static_cast<std::uint8_t>(i * 7 + 1);
  std::uint8_t r[kMaxPayload] = {};
  pack_sar_pack_chunk(c, r);
  add_frame(s, kMsgSarPackChunk, r, 2);
  std::uint8_t o[kMaxPayload] = {};
  pack_sar_observation(SarObservation{1, 4, 1, 0, 3.f, 1.f, 0}, o);
  add_frame(s, kMsgSarObservation, o, 3);
  std::uint8_t g[kMaxPayload] = {};
  pack_gps_global_origin(GpsGlobalOrigin{499000000, 115000000, 300000, 0}, g);
  add_frame(s, kMsgGpsGlobalOrigin, g, 4);
  std::uint8_t l[kMaxPayload] = {};
  pack_local_position_ned(LocalPositionNed{5, 1.f, 2.f, -50.f, 0.f, 0.f, 0.f}, l);
  add_frame(s, kMsgLocalPositionNed, l, 5);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_link_seeds DIR (tests/fuzz)\n");
    return 2;
  }
  const std::string dir = argv[1];
  // ---- fuzz_mavlink: split byte, then the wire -------------------------------------
  {
    Bytes s{17};
    const Bytes m = mixed_frames();
    s.insert(s.end(), m.begin(), m.end());
    write(dir + "/corpus_mavlink/frames.bin", s);
  }
  {
    // A v1 frame, a signed v2 frame, a frame with a bad CRC and a truncated
    // one, each followed by a valid frame.
    Bytes s{200};
    const Bytes m = mixed_frames();
    std::uint8_t p[kMaxPayload] = {};
    pack_heartbeat(Heartbeat{0, 2, 12, 0, 4, 3}, p);
    std::uint8_t f[kMaxFrame];
    const std::int32_t n = encode_frame(kMsgHeartbeat, 9, 1, 1, p, f);
    // v1: FE len seq sys comp msgid(1) payload crc(CRC over len..payload + extra)
    Bytes v1{kStxV1, 9, 9, 1, 1, 0};
    v1.insert(v1.end(), p, p + 9);
    std::uint16_t c1 = crc_accumulate(v1.data() + 1, v1.size() - 1, 0xFFFF);
    c1 = crc_accumulate(50, c1);
    v1.push_back(static_cast<std::uint8_t>(c1));
    v1.push_back(static_cast<std::uint8_t>(c1 >> 8));
    s.insert(s.end(), v1.begin(), v1.end());
    s.insert(s.end(), f, f + n);
    Bytes sg(f, f + n);  // signed: incompat 0x01, CRC recomputed, 13 signature bytes
    sg[2] = 0x01;
    std::uint16_t c2 = crc_accumulate(sg.data() + 1, static_cast<std::size_t>(kHeaderLen - 1 + sg[1]), 0xFFFF);
    c2 = crc_accumulate(50, c2);
    sg[static_cast<std::size_t>(kHeaderLen + sg[1])] = static_cast<std::uint8_t>(c2);
    sg[static_cast<std::size_t>(kHeaderLen + sg[1] + 1)] = static_cast<std::uint8_t>(c2 >> 8);
    sg.insert(sg.end(), 13, 0xAB);
    s.insert(s.end(), sg.begin(), sg.end());
    s.insert(s.end(), f, f + n);
    Bytes bad(f, f + n);
    bad[static_cast<std::size_t>(n - 1)] ^= 0x5A;
    s.insert(s.end(), bad.begin(), bad.end());
    s.insert(s.end(), f, f + n);
    s.insert(s.end(), m.begin(), m.begin() + 20);  // truncated
    s.insert(s.end(), m.begin(), m.end());
    write(dir + "/corpus_mavlink/resync.bin", s);
  }
  {
    // Finding 4 (Decoder::push with a length beyond its room): 700 bytes of
    // noise, then frames, pushed in pieces larger than the free room.
    Bytes s{255};
    for (int i = 0; i < 700; ++i) s.push_back(static_cast<std::uint8_t>(i * 37 + 11));
    const Bytes m = mixed_frames();
    s.insert(s.end(), m.begin(), m.end());
    write(dir + "/corpus_mavlink/finding4_push_beyond_room.bin", s);
    write(dir + "/repro_mavlink/finding4_push_beyond_room.bin", s);
  }
  // ---- fuzz_node: operations (see fuzz_node.cpp for the encoding) ----------------
  // BEGIN [0 pack seed strategy plan update addr]  CHUNKS [2 n]  OBS [3 id kind cell det frac]
  const Bytes beginA{0, 0, 3, 1, 9, 1, 0}, beginB{0, 1, 5, 2, 9, 1, 0}, all{2, 200};
  const Bytes start{3, 0, 2, 0, 0, 239}, explore1{3, 0, 0, 1, 1, 239}, explore4{3, 0, 0, 4, 0, 120},
      fly2{3, 0, 1, 2, 0, 239};
  auto cat = [](std::initializer_list<Bytes> parts) {
    Bytes s;
    for (const Bytes& p : parts) s.insert(s.end(), p.begin(), p.end());
    return s;
  };
  write(dir + "/corpus_node/mission.bin", cat({{0}, beginA, all, start, explore1, fly2, explore4, {9, 3}}));
  // Finding 1: a running mission, the BEGIN of another pack, six in-order
  // chunks (they used to be written over the live pack), an observation;
  // then the rest of the transfer and the new mission. Two buffers, and one.
  const Bytes f1 = cat({beginA, all, start, explore1, beginB, {2, 5}, explore4, {3, 1, 0, 3, 2, 239}, all, start,
                        explore1});
  for (const char* d : {"/corpus_node/", "/repro_node/"}) {
    write(dir + d + "finding1_new_pack_over_live.bin", cat({{0}, f1}));
    write(dir + d + "finding1_one_buffer.bin", cat({{1}, f1}));
  }
  // Finding 5: plan_iters 0xFFFFFFFF and max + 1 from the link, then a good BEGIN.
  for (const char* d : {"/corpus_node/", "/repro_node/"})
    write(dir + d + "finding5_plan_iters.bin",
          cat({{0}, {0, 0, 3, 1, 255, 1, 0}, all, start, {0, 0, 3, 1, 240, 1, 0}, start, {0, 0, 3, 1, 9, 250, 0}, start,
               beginA, all, start, explore1}));
  // Issue 14 item 2 (the node scrubs between decisions): no posterior update
  // (update_iters 0), so update's guard never runs, and a byte near the end
  // of the pack (model data plan() does not read) flipped: only the scrub
  // finds it. Without it the node kept planning on the changed pack (this
  // input tripped fuzz_node's scrub invariant before the hook).
  for (const char* d : {"/corpus_node/", "/repro_node/"})
    write(dir + d + "scrub_finds_flip_without_update.bin",
          cat({{0}, {0, 0, 3, 2, 9, 0, 0}, all, start, explore1, {8, 0xB0, 0x04, 0x10}, {9, 7}, explore4, fly2, explore1,
               {9, 7}, explore4}));
  // Restarts: clean and torn (power cut mid-record), then duplicates and the next id.
  write(dir + "/corpus_node/restart.bin",
        cat({{0}, beginA, all, start, explore1, {7, 0}, {3, 180, 0, 1, 1, 239}, explore4, {7, 210}, explore4, fly2}));
  // A bit flip in the live pack, idle steps (the node scrubs), then an observation.
  write(dir + "/corpus_node/flip_then_scrub.bin",
        cat({{0}, beginA, all, start, explore1, {8, 0x40, 0x02, 0x10}, {9, 7}, {9, 7}, explore4, fly2}));
  // The pack that only init refuses (M), a flash pack with a BEGIN of another, a preloaded pack.
  write(dir + "/corpus_node/refused_pack.bin", cat({{0}, {0, 2, 3, 1, 9, 1, 0}, all, start, beginA, all, start}));
  write(dir + "/corpus_node/flash_pack.bin", cat({{2}, beginA, start, explore1, beginB, all, explore4}));
  write(dir + "/corpus_node/preloaded.bin", cat({{3}, beginA, start, explore1, {4, 1, 2, 3, 4, 5, 6, 7, 8, 0}, fly2}));
  return 0;
}
