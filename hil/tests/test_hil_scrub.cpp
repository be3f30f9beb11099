// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The HIL node scrubs its live pack between decisions (issue 14): a byte
// flipped in the pack mid-mission is found by verify_pack in the node's idle
// steps (before any update or plan reads it), the node reports kCorruptPack
// over the link (an ACK of the live session in state 2, then every decision),
// the last good belief and decision stay available, and a fresh transfer of
// the pack starts a good mission again. Single-threaded: run_node reads a
// scripted stream, so the flip happens between two loop steps, never during
// a read of the pack.
#include <gtest/gtest.h>

#include <cstring>
#include <deque>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <vector>

#include "node.hpp"
#include "sarrt/rt.hpp"

using namespace sarrt_hil;

namespace {

std::vector<std::uint8_t> read_pack(const char* name) {
  std::ifstream in(std::string(SARRT_HIL_SOURCE_DIR "/tests/data/packs/") + name, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A stream that plays a script: each step is bytes to deliver, an idle read
// (timeout), or an action run between two reads. Answers are decoded.
class ScriptStream final : public ByteStream {
 public:
  struct Step {
    std::vector<std::uint8_t> bytes;
    int idle = 0;
    std::function<void()> action;
  };
  std::deque<Step> script;
  std::vector<SarDecision> decisions;
  std::vector<SarPackAck> acks;
  int reads = 0;

  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t) noexcept override {
    ++reads;
    now_ += 50;
    while (!script.empty()) {
      Step& s = script.front();
      if (s.action) {
        auto a = std::move(s.action);
        script.pop_front();
        a();
        continue;
      }
      if (s.idle > 0) {
        if (--s.idle == 0) script.pop_front();
        return 0;
      }
      const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(max), s.bytes.size());
      std::memcpy(dst, s.bytes.data(), k);
      s.bytes.erase(s.bytes.begin(), s.bytes.begin() + static_cast<std::ptrdiff_t>(k));
      if (s.bytes.empty()) script.pop_front();
      return static_cast<std::int32_t>(k);
    }
    return -1;
  }
  std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept override {
    dec_.push(src, static_cast<std::size_t>(n));
    Frame f;
    while (dec_.poll(&f)) {
      if (f.msgid == kMsgSarDecision) decisions.push_back(unpack_sar_decision(f.payload));
      if (f.msgid == kMsgSarPackAck) acks.push_back(unpack_sar_pack_ack(f.payload));
    }
    return n;
  }
  std::uint64_t now_ms() noexcept override { return now_; }

  void frame(std::uint32_t msgid, const std::uint8_t* payload) {
    std::uint8_t f[kMaxFrame];
    const std::int32_t n = encode_frame(msgid, seq_++, 1, kCompAutopilot1, payload, f);
    script.push_back(Step{std::vector<std::uint8_t>(f, f + n), 0, nullptr});
  }
  void idle(int k) { script.push_back(Step{{}, k, nullptr}); }
  void then(std::function<void()> a) { script.push_back(Step{{}, 0, std::move(a)}); }

 private:
  Decoder dec_;
  std::uint8_t seq_ = 0;
  std::uint64_t now_ = 0;
};

void send_transfer(ScriptStream& s, const std::vector<std::uint8_t>& p, const SarPackBegin& b) {
  std::uint8_t q[kMaxPayload] = {};
  pack_sar_pack_begin(b, q);
  s.frame(kMsgSarPackBegin, q);
  for (std::uint32_t k = 0; k * kChunkData < p.size(); ++k) {
    SarPackChunk c{};
    c.crc32 = b.crc32;
    c.chunk = k;
    const std::size_t off = static_cast<std::size_t>(k) * kChunkData;
    c.len = static_cast<std::uint8_t>(std::min<std::size_t>(kChunkData, p.size() - off));
    std::memcpy(c.data, p.data() + off, c.len);
    std::uint8_t r[kMaxPayload] = {};
    pack_sar_pack_chunk(c, r);
    s.frame(kMsgSarPackChunk, r);
  }
}

void send_obs(ScriptStream& s, const SarObservation& o) {
  std::uint8_t q[kMaxPayload] = {};
  pack_sar_observation(o, q);
  s.frame(kMsgSarObservation, q);
}

}  // namespace

// Issue 14 item 2, along a mission on warm state: three decisions, then a
// byte of the live pack's model data flipped; the idle steps that follow
// must find it by the scrub's CRC (not by update's guard: no update has run
// since), and from then on the node refuses with kCorruptPack and keeps the
// last good belief and decision. Fails without the hook in run_node: the
// flip is then found only by the next update's guard (finding
// kGuardMismatch, no ACK in state 2 during the idle steps).
TEST(NodeScrub, FlippedLivePackIsFoundBetweenDecisions) {
  const std::vector<std::uint8_t> pack = read_pack("rt12x8p.sarpack");
  ASSERT_GT(pack.size(), 4096u);
  auto ws = std::make_unique<sarrt::Workspace>();
  std::vector<std::uint64_t> p1(8192), p2(8192);
  std::vector<std::uint32_t> bits(chunk_bitmap_words(p1.size() * 8));
  NodeBuffers nb{ws.get(), p1.data(), p1.size() * 8, 0, nullptr, p2.data(), bits.data()};
  ScriptStream s;
  const SarPackBegin b{5, static_cast<std::uint32_t>(pack.size()), sarrt::crc32(pack.data(), pack.size()), 200, 3,
                       static_cast<std::uint8_t>(sarrt::Strategy::kMctsJump)};
  send_transfer(s, pack, b);
  send_obs(s, SarObservation{0, 0, 0, 0, 0.f, 1.f, 2});
  send_obs(s, SarObservation{1, 1, 1, 0, 3.f, 1.f, 0});
  send_obs(s, SarObservation{2, 2, 0, 0, 6.f, 0.5f, 0});
  std::vector<double> belief_before;
  double R_before = 0;
  std::size_t acks_before = 0;
  const sarrt::Workspace& w = *ws;
  const auto* live = reinterpret_cast<std::uint8_t*>(p1.data());
  s.then([&] {
    ASSERT_EQ(s.decisions.size(), 3u);
    for (const SarDecision& d : s.decisions) EXPECT_EQ(d.status, 0);
    ASSERT_EQ(sarrt::verify_pack(*ws, 0, nullptr), sarrt::Status::kOk);
    const std::int32_t n = sarrt::num_cells(w);
    belief_before.assign(sarrt::belief(w), sarrt::belief(w) + n);
    R_before = sarrt::remaining_expected(w);
    acks_before = s.acks.size();
    // The flip: a byte in the middle of the pack (model data), in whichever
    // buffer the mission runs on.
    auto* m = reinterpret_cast<const std::uint8_t*>(sarrt::pack_view(w)->mission);
    std::uint8_t* buf = m >= live && m < live + p1.size() * 8 ? reinterpret_cast<std::uint8_t*>(p1.data())
                                                               : reinterpret_cast<std::uint8_t*>(p2.data());
    buf[pack.size() / 2] ^= 0x10;
  });
  // Two scrub passes' worth of idle steps (4096 bytes per step).
  const int steps = 2 * static_cast<int>((pack.size() + 4095) / 4096) + 2;
  s.idle(steps);
  s.then([&] {
    sarrt::ScrubReport rep{};
    EXPECT_EQ(sarrt::verify_pack(*ws, 0, &rep), sarrt::Status::kCorruptPack) << "the idle steps did not scrub";
    EXPECT_EQ(rep.finding, sarrt::ScrubFinding::kCrcMismatch);
    // Reported over the link without being asked: the live session's ACK in state 2.
    ASSERT_GT(s.acks.size(), acks_before);
    EXPECT_EQ(s.acks.back().state, 2);
    EXPECT_EQ(s.acks.back().init_status, static_cast<std::uint8_t>(sarrt::Status::kCorruptPack));
    EXPECT_EQ(s.acks.back().crc32, b.crc32);
  });
  send_obs(s, SarObservation{2, 2, 0, 0, 6.f, 0.5f, 0});  // a duplicate: the last good decision again
  send_obs(s, SarObservation{3, 3, 2, 1, 9.f, 1.f, 0});  // refused: kCorruptPack, nothing applied
  send_obs(s, SarObservation{4, 4, 0, 0, 12.f, 1.f, 1});
  s.then([&] {
    ASSERT_EQ(s.decisions.size(), 6u);
    // The last good decision stays available (answered from the store, not re-planned).
    EXPECT_EQ(std::memcmp(&s.decisions[3], &s.decisions[2], sizeof(SarDecision)), 0);
    // Then every new observation: a decision saying kCorruptPack, no action.
    for (std::size_t k : {std::size_t{4}, std::size_t{5}}) {
      EXPECT_EQ(s.decisions[k].obs_id, static_cast<std::uint32_t>(k - 1));
      EXPECT_EQ(s.decisions[k].status, static_cast<std::uint8_t>(sarrt::Status::kCorruptPack));
      EXPECT_EQ(s.decisions[k].cell, -1);
      EXPECT_EQ(s.decisions[k].remaining_expected, static_cast<float>(R_before));
    }
    // The belief is the last good one.
    const std::int32_t n = sarrt::num_cells(w);
    ASSERT_EQ(static_cast<std::size_t>(n), belief_before.size());
    EXPECT_EQ(std::memcmp(sarrt::belief(w), belief_before.data(), belief_before.size() * sizeof(double)), 0)
        << "the belief changed after the pack did";
    EXPECT_EQ(sarrt::remaining_expected(w), R_before);
    EXPECT_FALSE(sarrt::explored(w, 3)) << "observation 3 was applied on the corrupt pack";
  });
  // A retransmitted BEGIN of the same session learns the refusal and, with
  // the chunks again, the pack goes to the other buffer: a good mission again.
  send_transfer(s, pack, b);
  send_obs(s, SarObservation{0, 0, 0, 0, 0.f, 1.f, 2});
  s.then([&] {
    ASSERT_EQ(s.decisions.size(), 7u);
    EXPECT_EQ(s.decisions[6].obs_id, 0u);
    EXPECT_EQ(s.decisions[6].status, 0);
    EXPECT_EQ(sarrt::verify_pack(*ws, 0, nullptr), sarrt::Status::kOk);
  });
  NodeConfig cfg;
  cfg.heartbeat_ms = 0;
  NodeLink link(s, cfg);
  NodeStats st{};
  EXPECT_EQ(run_node(link, nb, nullptr, &st), 0);
  EXPECT_TRUE(s.script.empty());
  EXPECT_EQ(st.packs_switched, 1u);
}
