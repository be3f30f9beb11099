// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// libFuzzer target: the node loop (hil/device/node.*, run_node) fed a
// sequence of well-formed MAVLink frames chosen by the input (structure
// aware: the bytes are operations, not wire bytes, so that pack transfers,
// swaps, observations, plan requests and restarts chain).
//
// Input: byte 0 chooses the node's memory (two buffers + chunk bitmap; one
// buffer, in-order chunks; a read-only "flash" pack; two buffers with a
// preloaded pack); then operations, one byte each plus their fields:
//   0 BEGIN   of pack A, B or M (M: A with an explore time of -1 and the
//             CRC fixed, so only init can refuse it), strategy, plan/update
//             iterations inside and beyond the node's limits, seed, address
//   1 CHUNK   one chunk of the session's pack (index, data, length, session
//             possibly wrong)
//   2 CHUNKS  the next 1..16 chunks in order (or all the rest)
//   3 OBS     an observation: the next id, a duplicate, a skipped or any id;
//             kind, cell, counts, explored fraction (edge values included)
//   4 ORIGIN  GPS_GLOBAL_ORIGIN from the vehicle's autopilot (or another)
//   5 GARBAGE raw bytes on the wire
//   6 TELEMETRY HEARTBEAT / LOCAL_POSITION_NED
//   7 RESTART the stream closes; the node restarts on the same in-memory
//             journal (optionally torn: a power cut mid-record) and the pack
//             it stored (sar-node --state-dir)
//   8 FLIP    a byte of the live pack changed in memory (a bit flip)
//   9 IDLE    reads that time out (the node's idle steps: heartbeats, scrub)
// The node runs with small limits (max_plan_iters 48, max_update_iters 3,
// a 20 ms decision deadline on a fake clock), an in-memory transport and an
// in-memory journal. Invariants (abort = finding):
//  - no crash, no sanitizer report, no hang (libFuzzer's timeout);
//  - every decision is made on a validated pack: the pack the workspace
//    reads is, byte for byte, one of A, B, M and passes validate_pack, and
//    no decision says kCorruptPack unless a FLIP happened (issue 14 finding
//    1: chunks of a new pack written over the live one); after a FLIP, once
//    the node has had enough loop steps to scrub the pack twice, no new
//    decision has status 0 (kCorruptPack);
//  - no observation is applied twice: the journal holds the ids 0, 1, 2, ...
//    of the running mission, each once, and a decision for an id already
//    answered repeats the stored one;
//  - the limits hold: iterations <= the session's plan_iters <= 48, an ACK
//    state 1 only for a BEGIN within the limits, decide_us within the
//    deadline (plus one step), decision cells in range, values finite.
// Host test code; the packs are read once (tests/fuzz/corpus_pack), nothing
// else touches a file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_check.hpp"
#include "journal.hpp"
#include "mavlink.hpp"
#include "node.hpp"
#include "sarrt/rt.hpp"

#ifndef SARRT_FUZZ_PACK_DIR
#error "SARRT_FUZZ_PACK_DIR (tests/fuzz/corpus_pack) must be defined"
#endif

namespace {

using namespace sarrt_hil;

#define NODE_CHECK(cond) SARRT_FUZZ_REQUIRE("fuzz_node", "invariant", cond)

constexpr std::size_t kCap = 16384;           // bytes of each pack buffer
constexpr std::int64_t kMaxPlan = 48;         // node limits
constexpr std::int64_t kMaxUpdate = 3;
constexpr std::uint32_t kDeadlineMs = 20;
constexpr std::uint64_t kTickNs = 20000;      // fake clock: 20 us per reading
constexpr int kMaxOps = 96;
constexpr std::size_t kMaxInput = 4096;
constexpr std::size_t kJournalCap = 48 * 256;
// The node scrubs at least this many bytes per loop step (hil/device/node.cpp).
constexpr std::size_t kScrubStepBytes = 4096;

struct Pack {
  alignas(8) std::uint8_t b[kCap];
  std::uint32_t size = 0, crc = 0;
};

std::vector<std::uint8_t> read_file(const char* name) {
  std::ifstream in(std::string(SARRT_FUZZ_PACK_DIR) + "/" + name, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A (6 cells), B (12 cells), M (A with an explore time of -1: CRC fixed, init refuses).
struct Packs {
  Pack p[3];
  Packs() {
    const std::vector<std::uint8_t> a = read_file("tiny_persons.sarpack"), b = read_file("strip.sarpack");
    NODE_CHECK(!a.empty() && a.size() <= kCap && !b.empty() && b.size() <= kCap);
    std::memcpy(p[0].b, a.data(), a.size());
    p[0].size = static_cast<std::uint32_t>(a.size());
    std::memcpy(p[1].b, b.data(), b.size());
    p[1].size = static_cast<std::uint32_t>(b.size());
    p[2] = p[0];
    static sarrt::PackScratch scratch;
    sarrt::PackView v{};
    NODE_CHECK(sarrt::validate_pack(p[2].b, p[2].size, scratch, &v) == sarrt::Status::kOk);
    const double negative = -1.0;  // an explore time validate_pack (run by init) refuses
    std::memcpy(p[2].b + (reinterpret_cast<const std::uint8_t*>(v.explore_time) - p[2].b), &negative,
                sizeof negative);
    sarrt::PackHeader h;
    std::memcpy(&h, p[2].b, sizeof h);
    h.crc32 = sarrt::crc32(p[2].b + 24, p[2].size - 24);
    std::memcpy(p[2].b, &h, sizeof h);
    for (Pack& q : p) q.crc = sarrt::crc32(q.b, q.size);
  }
};
const Packs& packs() {
  static const Packs P;
  return P;
}

struct Reader {
  const std::uint8_t* d;
  std::size_t n, i = 0;
  bool done() const { return i >= n; }
  std::uint8_t u8() { return i < n ? d[i++] : 0; }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(u8()) << (8 * k);
    return v;
  }
};

std::uint64_t g_clock_ns = 0;
std::uint64_t fake_now(void*) { return g_clock_ns += kTickNs; }

// Node memory (static: no allocation per execution).
alignas(8) std::uint64_t g_buf1[kCap / 8], g_buf2[kCap / 8], g_rom[kCap / 8];
std::uint32_t g_bits[chunk_bitmap_words(kCap)];
std::uint8_t g_journal[kJournalCap], g_journal_copy[kJournalCap];
alignas(8) std::uint8_t g_stored[kCap];  // the node's stored pack (DIR/pack)
std::size_t g_stored_len = 0;
sarrt::Workspace g_ws;
sarrt::PackScratch g_scratch;

// The in-memory journal, counting appends (a decision is new iff the node
// appended its observation first).
class CountingStorage final : public JournalStorage {
 public:
  explicit CountingStorage(MemJournalStorage& m) noexcept : m_(m) {}
  std::size_t size() const noexcept override { return m_.size(); }
  std::size_t capacity() const noexcept override { return m_.capacity(); }
  bool read(std::size_t off, void* dst, std::size_t n) noexcept override { return m_.read(off, dst, n); }
  bool append(const void* src, std::size_t n) noexcept override {
    ++appends;
    return m_.append(src, n);
  }
  bool truncate(std::size_t n) noexcept override { return m_.truncate(n); }
  bool erase() noexcept override { return m_.erase(); }
  std::uint64_t appends = 0;

 private:
  MemJournalStorage& m_;
};

// The harness side of the link: turns operations into frames, reads the
// node's answers and checks the invariants.
class Harness final : public ByteStream {
 public:
  Harness(Reader& r, MemJournalStorage& js, const CountingStorage& cs) : r_(r), js_(js), cs_(cs) {}

  // One run of the node: until RESTART or the end of the input.
  bool segment_done = false;
  int ops = 0;
  bool flipped = false;           // a FLIP happened (relaxes the strict pack check)
  bool flip_live = false;         // ... and the mission it hit goes on (no BEGIN/RESTART since)
  std::uint64_t steps_since_flip = 0;
  std::uint32_t flipped_size = 0;
  std::uint8_t* flip_buf_ = nullptr;   // the buffer the FLIP changed

  std::int32_t read(std::uint8_t* dst, std::int32_t max, std::uint32_t) noexcept override {
    now_ms_ += 50;
    if (flip_live && live_buffer() != flip_buf_) flip_live = false;  // another pack went live
    if (flip_live) ++steps_since_flip;
    if (out_n_ == out_off_) {
      out_n_ = out_off_ = 0;
      if (idle_ > 0) {
        --idle_;
        return 0;
      }
      while (out_n_ == 0 && !segment_done && idle_ == 0) next_op();
      if (out_n_ == 0) {
        if (idle_ > 0) {
          --idle_;
          return 0;
        }
        return -1;  // RESTART or end of input: the stream closes
      }
    }
    const std::size_t k = std::min(static_cast<std::size_t>(max), out_n_ - out_off_);
    std::memcpy(dst, out_ + out_off_, k);
    out_off_ += k;
    return static_cast<std::int32_t>(k);
  }

  std::int32_t write(const std::uint8_t* src, std::int32_t n) noexcept override {
    NODE_CHECK(n > 0 && n <= kMaxFrame);
    NODE_CHECK(dec_.push(src, static_cast<std::size_t>(n)) == static_cast<std::size_t>(n));
    Frame f;
    std::int32_t got = 0;
    while (dec_.poll(&f)) {
      ++got;
      on_frame(f);
    }
    NODE_CHECK(got == 1);  // one call per frame, each a valid frame
    return n;
  }
  std::uint64_t now_ms() noexcept override { return now_ms_; }

  void new_segment() {
    segment_done = false;
    dec_ = Decoder{};
    have_last_ = false;
  }

 private:
  // ---- operations -> frames ----------------------------------------------------
  void frame(std::uint32_t msgid, const std::uint8_t* payload, std::uint8_t sys = 1, std::uint8_t comp = 1) {
    if (out_n_ + kMaxFrame > sizeof(out_)) return;
    out_n_ += static_cast<std::size_t>(encode_frame(msgid, seq_++, sys, comp, payload, out_ + out_n_));
  }
  const Pack& session_pack() const { return packs().p[sess_pack_]; }

  void send_chunk(std::uint32_t k, bool corrupt, bool wrong_len, bool wrong_session) {
    const Pack& p = session_pack();
    SarPackChunk c{};
    c.crc32 = wrong_session ? packs().p[(sess_pack_ + 1) % 3].crc : p.crc;
    c.chunk = k;
    const std::size_t off = static_cast<std::size_t>(k) * kChunkData;
    const std::size_t len = off < p.size ? std::min<std::size_t>(kChunkData, p.size - off) : 0;
    c.len = static_cast<std::uint8_t>(wrong_len ? (len + 1) % 241 : len);
    if (len > 0) std::memcpy(c.data, p.b + off, len);
    if (corrupt && len > 0) c.data[r_.u8() % len] ^= static_cast<std::uint8_t>(r_.u8() | 1u);
    std::uint8_t q[kMaxPayload] = {};
    pack_sar_pack_chunk(c, q);
    frame(kMsgSarPackChunk, q);
  }

  void next_op() {
    if (r_.done() || ops >= kMaxOps) {
      segment_done = true;
      return;
    }
    ++ops;
    std::uint8_t q[kMaxPayload] = {};
    switch (r_.u8() % 10) {
      case 0: {  // BEGIN
        sess_pack_ = r_.u8() % 3u;
        const Pack& p = session_pack();
        SarPackBegin b{};
        b.seed = r_.u8();
        b.size = p.size;
        b.crc32 = p.crc;
        const std::uint8_t s = r_.u8();
        b.strategy = s < 224 ? s % 4u : s;
        const std::uint8_t pi = r_.u8();
        b.plan_iters = pi < 200 ? 1u + pi % 40u : pi < 220 ? 0u : pi < 250 ? static_cast<std::uint32_t>(kMaxPlan + 1)
                                                                         : 0xFFFFFFFFu;  // finding 5
        const std::uint8_t ui = r_.u8();
        b.update_iters = ui < 220 ? ui % 4u : ui;
        const std::uint8_t a = r_.u8();
        if (a >= 250) b.target_system = 7;   // another vehicle
        if (a == 249) b.size = p.size + 8;   // wrong size
        sess_ = b;
        chunk_next_ = 0;
        pack_sar_pack_begin(b, q);
        frame(kMsgSarPackBegin, q);
        if (std::getenv("FUZZ_NODE_TRACE") != nullptr)
          std::fprintf(stderr, "BEGIN pack %u plan %u update %u strategy %u target %u size %u (out %zu)\n", sess_pack_,
                       b.plan_iters, b.update_iters, b.strategy, b.target_system, b.size, out_n_);
        break;
      }
      case 1: {  // CHUNK
        const std::uint32_t nch = (session_pack().size + kChunkData - 1) / kChunkData;
        const std::uint8_t k = r_.u8(), m = r_.u8();
        send_chunk(k >= 250 ? k : k % nch, m < 16, m >= 16 && m < 24, m >= 24 && m < 32);
        break;
      }
      case 2: {  // CHUNKS in order
        const std::uint32_t nch = (session_pack().size + kChunkData - 1) / kChunkData;
        const std::uint8_t c = r_.u8();
        const std::uint32_t count = c >= 128 ? nch : 1u + c % 16u;
        for (std::uint32_t j = 0; j < count && chunk_next_ < nch; ++j) send_chunk(chunk_next_++, false, false, false);
        break;
      }
      case 3: {  // OBSERVATION
        SarObservation o{};
        const std::uint8_t m = r_.u8();
        o.obs_id = m < 170 ? next_obs_ : m < 200 ? next_obs_ - 1u : m < 220 ? next_obs_ + 1u : r_.u32();
        const std::uint8_t kind = r_.u8();
        o.kind = kind < 240 ? kind % 3u : kind;
        const std::int32_t ncell = sarrt::is_initialized(g_ws) ? sarrt::num_cells(g_ws) : 6;
        const std::uint8_t c = r_.u8();
        o.cell = c < 230 ? c % ncell : c < 240 ? -1 : c < 250 ? ncell : static_cast<std::int32_t>(r_.u32());
        const std::uint8_t d = r_.u8();
        o.detected = d < 240 ? d % 4u : r_.u32();
        o.injured = d % 3u == 0 ? 0u : (d >= 250 ? o.detected + 1u : o.detected / 2u);
        const std::uint8_t fr = r_.u8();
        o.explored_fraction = fr < 240 ? static_cast<float>(fr + 1) / 241.0f
                              : fr < 245 ? 0.0f : fr < 250 ? 2.0f : std::nanf("");
        o.time_min = static_cast<float>(next_obs_) * 3.0f;
        pack_sar_observation(o, q);
        frame(kMsgSarObservation, q);
        break;
      }
      case 4: {  // ORIGIN
        GpsGlobalOrigin g{static_cast<std::int32_t>(r_.u32() % 1800000000u) - 900000000,
                          static_cast<std::int32_t>(r_.u32()), 0, 0};
        pack_gps_global_origin(g, q);
        const bool ours = r_.u8() < 200;
        frame(kMsgGpsGlobalOrigin, q, 1, ours ? 1 : 2);
        break;
      }
      case 5: {  // GARBAGE
        const std::size_t k = r_.u8() % 64u;
        for (std::size_t j = 0; j < k && out_n_ < sizeof(out_); ++j) out_[out_n_++] = r_.u8();
        break;
      }
      case 6: {  // TELEMETRY
        if (r_.u8() & 1u) {
          pack_heartbeat(Heartbeat{0, kTypeQuadrotor, kAutopilotPx4, 0, 4, 3}, q);
          frame(kMsgHeartbeat, q);
        } else {
          pack_local_position_ned(LocalPositionNed{1, 1.f, 2.f, -50.f, 0, 0, 0}, q);
          frame(kMsgLocalPositionNed, q);
        }
        break;
      }
      case 7: {  // RESTART
        const std::uint8_t cut = r_.u8();
        if (cut >= 200 && js_.size() > 0) js_.cut(js_.size() - 1 - cut % 47u);  // torn last record
        segment_done = true;
        flip_live = false;
        break;
      }
      case 8: {  // FLIP a byte of the pack the workspace reads
        const std::uint16_t pos = static_cast<std::uint16_t>(r_.u8() | (r_.u8() << 8));
        const std::uint8_t x = static_cast<std::uint8_t>(r_.u8() | 1u);
        std::uint8_t* live = live_buffer();
        if (live != nullptr) {
          std::uint32_t total = 0;
          std::memcpy(&total, live + offsetof(sarrt::PackHeader, total_bytes), 4);
          if (total >= 24 && total <= kCap) {
            live[pos % total] ^= x;
            flipped = true;
            flip_live = true;
            flip_buf_ = live;
            steps_since_flip = 0;
            flipped_size = total;
          }
        }
        break;
      }
      default:  // IDLE
        idle_ = 1 + r_.u8() % 8;
        break;
    }
  }

 public:
  // The buffer holding the pack the workspace reads (nullptr if none of ours).
  static std::uint8_t* live_buffer() {
    if (!sarrt::is_initialized(g_ws)) return nullptr;
    const std::uint8_t* m = reinterpret_cast<const std::uint8_t*>(sarrt::pack_view(g_ws)->mission);
    for (std::uint64_t* b : {g_buf1, g_buf2, g_rom}) {
      std::uint8_t* p = reinterpret_cast<std::uint8_t*>(b);
      if (m >= p && m < p + kCap) return p;
    }
    return nullptr;
  }

 private:
  // ---- the node's answers ----------------------------------------------------------
  void on_frame(const Frame& f) {
    NODE_CHECK(f.sysid == 1 && f.compid == kCompOnboardComputer);
    if (f.msgid == kMsgSarPackAck) {
      const SarPackAck a = unpack_sar_pack_ack(f.payload);
      if (std::getenv("FUZZ_NODE_TRACE") != nullptr)
        std::fprintf(stderr, "ack crc %08x state %u status %u acked %u obs %u (BEGIN sent: crc %08x plan %u update %u)\n",
                     a.crc32, a.state, a.init_status, a.acked, a.observations, sess_.crc32, sess_.plan_iters,
                     sess_.update_iters);
      NODE_CHECK(a.state <= 2);
      if (a.state == 1) {
        // (Which BEGIN an ACK answers cannot be told from outside: a BEGIN may
        // sit behind a partial frame of garbage. The limits are checked on the
        // decisions: iterations <= kMaxPlan.)
        next_obs_ = a.observations;
        if (a.observations == 0) have_last_ = false;  // a new mission: its ids start again at 0
      }
    } else if (f.msgid == kMsgSarDecision) {
      const SarDecision d = unpack_sar_decision(f.payload);
      on_decision(d, f.payload);
    } else if (f.msgid == kMsgSetPositionTargetLocalNed) {
      const SetPositionTargetLocalNed t = unpack_set_position_target_local_ned(f.payload);
      NODE_CHECK(std::isfinite(t.z));
    } else {
      NODE_CHECK(f.msgid == kMsgHeartbeat);
    }
  }

  void on_decision(const SarDecision& d, const std::uint8_t* payload) {
    NODE_CHECK(sarrt::is_initialized(g_ws));
    // New iff the node journaled the observation just before answering.
    const bool applied = cs_.appends != appends_seen_;
    appends_seen_ = cs_.appends;
    if (have_last_ && d.obs_id == last_.obs_id) NODE_CHECK(!applied);  // never applied twice
    if (!applied) {
      // An id already answered: the stored decision again, never re-planned.
      if (have_last_) NODE_CHECK(std::memcmp(payload, last_payload_, kSarDecisionLen) == 0);
      last_ = d;
      std::memcpy(last_payload_, payload, kSarDecisionLen);
      have_last_ = true;
      next_obs_ = d.obs_id + 1u;
      return;
    }
    if (std::getenv("FUZZ_NODE_TRACE") != nullptr)
      std::fprintf(stderr, "decision id %u cell %d status %u cost %g R %g iters %u us %u (N %d)\n", d.obs_id, d.cell,
                   d.status, static_cast<double>(d.expected_cost), static_cast<double>(d.remaining_expected),
                   d.iterations, d.decide_us, sarrt::num_cells(g_ws));
    // The belief is finite in double (the float fields of the link may
    // overflow to inf: the synthetic packs' priors allow R ~ 1e40).
    const double R = sarrt::remaining_expected(g_ws);
    NODE_CHECK(std::isfinite(R) && d.remaining_expected == static_cast<float>(R));
    NODE_CHECK(d.iterations <= static_cast<std::uint32_t>(kMaxPlan));
    NODE_CHECK(d.decide_us <= kDeadlineMs * 1000u + 2000u);
    if (!flipped) {
      // Nothing but a FLIP may change the pack a mission runs on (finding 1:
      // chunks of a new pack written over the live one; with update/plan's
      // guard that shows as kCorruptPack instead of a crash).
      check_live_pack();
      NODE_CHECK(d.status != static_cast<std::uint8_t>(sarrt::Status::kCorruptPack));
    }
    if (d.status == 0) {
      NODE_CHECK(d.cell >= 0 && d.cell < sarrt::num_cells(g_ws));
      NODE_CHECK(!std::isnan(d.expected_cost));
      if (flip_live && live_buffer() == flip_buf_ && !intact(flip_buf_)) {
        // Two scrub passes (the node scrubs >= kScrubStepBytes per loop step)
        // and the corruption must have been found.
        const std::uint64_t steps = 2 * ((flipped_size + kScrubStepBytes - 1) / kScrubStepBytes) + 2;
        NODE_CHECK(steps_since_flip <= steps);
      }
    }
    check_journal(d.obs_id);
    last_ = d;
    std::memcpy(last_payload_, payload, kSarDecisionLen);
    have_last_ = true;
    next_obs_ = d.obs_id + 1u;
  }

  static bool intact(const std::uint8_t* live) {
    std::uint32_t total = 0;
    std::memcpy(&total, live + offsetof(sarrt::PackHeader, total_bytes), 4);
    for (const Pack& p : packs().p)
      if (total == p.size && std::memcmp(live, p.b, p.size) == 0) return true;
    return false;
  }

  // The pack the decision was planned on is one of ours, byte for byte, and valid.
  static void check_live_pack() {
    const std::uint8_t* live = live_buffer();
    NODE_CHECK(live != nullptr);
    NODE_CHECK(intact(live));
    std::uint32_t total = 0;
    std::memcpy(&total, live + offsetof(sarrt::PackHeader, total_bytes), 4);
    sarrt::PackView v{};
    NODE_CHECK(sarrt::validate_pack(live, total, g_scratch, &v) == sarrt::Status::kOk);
  }

  // The journal holds the running mission's ids 0, 1, ..., each once, and the
  // decision's id is the last of them (applied before the answer).
  void check_journal(std::uint32_t id) {
    const std::size_t n = js_.size();
    NODE_CHECK(n <= kJournalCap);
    MemJournalStorage view(g_journal_copy, kJournalCap);
    NODE_CHECK(n == 0 || view.append(g_journal, n));
    Journal j(view);
    const std::uint32_t held = j.recover();
    NODE_CHECK(j.dropped_bytes() == 0);  // the node recovered (truncated) it at its start
    if (!j.have_session()) return;  // journal full or not configured
    for (std::uint32_t i = 0; i < held; ++i) {
      SarObservation o{};
      NODE_CHECK(j.observation(i, &o));
      NODE_CHECK(o.obs_id == i);
    }
    if (n + kJournalRecord <= kJournalCap) NODE_CHECK(held == id + 1u);
  }

 private:
  Reader& r_;
  MemJournalStorage& js_;
  const CountingStorage& cs_;
  std::uint64_t appends_seen_ = 0;
  Decoder dec_;
  std::uint8_t out_[8192];
  std::size_t out_n_ = 0, out_off_ = 0;
  int idle_ = 0;
  std::uint8_t seq_ = 0;
  std::uint64_t now_ms_ = 0;
  SarPackBegin sess_{};
  unsigned sess_pack_ = 0;
  std::uint32_t chunk_next_ = 0;
  std::uint32_t next_obs_ = 0;
  bool have_last_ = false;
  SarDecision last_{};
  std::uint8_t last_payload_[kMaxPayload] = {};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > kMaxInput) return 0;
  const Packs& P = packs();
  Reader r{data, size};
  const std::uint8_t mode = r.u8() % 4u;
  std::memset(g_buf1, 0, sizeof g_buf1);
  std::memset(g_buf2, 0, sizeof g_buf2);
  std::memcpy(g_rom, P.p[0].b, P.p[0].size);
  g_stored_len = 0;
  g_clock_ns = 0;
  MemJournalStorage js(g_journal, kJournalCap);
  CountingStorage cs(js);
  Journal journal(cs);
  Harness h(r, js, cs);
  NodeConfig cfg;
  cfg.max_plan_iters = kMaxPlan;
  cfg.max_update_iters = kMaxUpdate;
  cfg.decision_deadline_ms = kDeadlineMs;
  cfg.heartbeat_ms = 1000;
  const sarrt::Clock clock{fake_now, nullptr};
  std::size_t preloaded = 0;
  if (mode == 3) {
    std::memcpy(g_buf1, P.p[0].b, P.p[0].size);
    preloaded = P.p[0].size;
  }
  for (int run = 0; run < 16; ++run) {
    NodeBuffers nb{&g_ws, g_buf1, kCap, preloaded, nullptr, mode == 1 ? nullptr : g_buf2,
                   mode == 1 ? nullptr : g_bits};
    if (mode == 2) {
      nb.pack_buf = nullptr;
      nb.rom_pack = g_rom;
      nb.preloaded_len = P.p[0].size;
    }
    nb.journal = &journal;
    nb.on_pack_ready = [](void*, const void* p, std::size_t n) {
      NODE_CHECK(n <= kCap);
      std::memcpy(g_stored, p, n);
      g_stored_len = n;
    };
    NodeLink link(h, cfg);
    NodeStats st{};
    h.new_segment();
    NODE_CHECK(run_node(link, nb, &clock, &st) == 0);
    NODE_CHECK(st.observations_applied + st.duplicates + st.out_of_order <= st.frames_in);
    NODE_CHECK(st.packs_switched <= st.frames_in);
    if (r.done() || h.ops >= kMaxOps) break;
    // Restart: the pack the node stored (DIR/pack) is preloaded, the journal kept.
    h.flipped = mode == 2 && h.flipped;  // RAM buffers are reloaded; flash keeps a flip
    if (mode != 2) {
      std::memset(g_buf1, 0, sizeof g_buf1);
      std::memset(g_buf2, 0, sizeof g_buf2);
      preloaded = g_stored_len;
      if (preloaded > 0) std::memcpy(g_buf1, g_stored, g_stored_len);
      else if (mode == 3) {
        std::memcpy(g_buf1, P.p[0].b, P.p[0].size);
        preloaded = P.p[0].size;
      }
    }
  }
  return 0;
}

// For replay_main.cpp: every input runs to the end (3), as the pack targets report.
extern "C" int sarrt_fuzz_last_depth() { return 3; }
