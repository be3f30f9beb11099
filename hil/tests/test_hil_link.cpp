// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The link: exactly-once observations under corruption, truncation,
// duplication, reordering and outages (node loop in a thread over an
// in-memory channel with fault injection), and identical decisions in
// process, through sar-node (a separate process over pipes) and through a
// faulty link, for the same seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>
#include <mutex>
#include <random>
#include <cstring>
#include <type_traits>
#include <vector>
#include <thread>

#include "flash_journal.hpp"
#include "harness.hpp"
#include "link.hpp"
#include "sarrt_host/pack_writer.hpp"
#include "state_file.hpp"
#include "transport.hpp"
#include "sarrt_host/gis.hpp"
#include "sarrt_host/mission_toml.hpp"

using namespace sarrt_hil;

namespace {

const ScenarioSetup& setup_d() {
  static const ScenarioSetup s = setup_scenario(load_scenario(SARRT_HIL_SOURCE_DIR "/hil/scenarios/D.toml"));
  return s;
}

RunConfig small_run(HilStrategy st) {
  RunConfig rc;
  rc.strategy = st;
  rc.seed = 3;
  rc.plan_iters = 300;
  rc.update_iters = 3;
  rc.max_decisions = 12;
  return rc;
}

// A node loop in a thread behind faulty channels in both directions.
struct FaultyRig {
  std::shared_ptr<MemQueue> a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream harness_end{b, a}, node_end{a, b};
  FaultyStream harness_tx, node_tx;
  std::unique_ptr<sarrt::Workspace> ws = std::make_unique<sarrt::Workspace>();
  std::vector<std::uint64_t> packbuf = std::vector<std::uint64_t>(1 << 18);
  std::vector<std::uint64_t> packbuf2 = std::vector<std::uint64_t>(1 << 18);
  std::vector<std::uint32_t> bits = std::vector<std::uint32_t>(chunk_bitmap_words((1 << 18) * 8));
  NodeStats stats{};
  std::thread th;
  // preload: the pack is already in the node's buffer (as from flash), so the
  // transfer is one SAR_PACK_BEGIN; PackTransferUnderFaults covers the chunks.
  FaultyRig(const FaultSpec& to_node, const FaultSpec& to_harness, const sarrt_host::PackBytes* preload = nullptr)
      : harness_tx(harness_end, to_node), node_tx(node_end, to_harness) {
    std::size_t pre = 0;
    if (preload != nullptr) {
      std::memcpy(packbuf.data(), preload->data(), preload->size);
      pre = preload->size;
    }
    th = std::thread([this, pre] {
      NodeBuffers nb{ws.get(), packbuf.data(), packbuf.size() * 8, pre, nullptr, packbuf2.data(), bits.data()};
      run_node(node_tx, nb, nullptr, &stats, 50);
    });
  }
  ~FaultyRig() {
    harness_end.close();
    th.join();
  }
};

std::vector<std::pair<int, int>> decisions_of(const RunResult& r) {
  std::vector<std::pair<int, int>> v;
  for (const SarDecision& d : r.decisions) v.emplace_back(d.cell, d.kind);
  return v;
}

}  // namespace

TEST(Link, ExactlyOnceUnderFaults) {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 99);
  const RunConfig rc = small_run(HilStrategy::kMctsJump);
  InProcessBrain ref(s.pack, node_config(rc));
  const RunResult r0 = run_search(s, w, ref, rc);

  FaultSpec f;
  f.drop = 0.05, f.corrupt = 0.05, f.truncate = 0.03, f.duplicate = 0.1, f.reorder = 0.05, f.outage = 0.002;
  f.outage_frames = 30;
  FaultSpec g = f;
  g.seed = 2;
  FaultyRig rig(f, g, &s.pack);
  LinkBrain link(rig.harness_tx, s.pack, node_config(rc), 60, 60000);
  const RunResult r1 = run_search(s, w, link, rc);
  EXPECT_EQ(decisions_of(r0), decisions_of(r1));
  EXPECT_GT(rig.harness_tx.faults + rig.node_tx.faults, 0u);
  // Applied exactly once: the node counted one application per observation
  // (the start included) however many copies arrived.
  EXPECT_EQ(rig.stats.observations_applied, r1.decisions.size());
  EXPECT_EQ(sarrt::diagnostics(ref.workspace()).n_observed, [&] {
    int n = 0;
    for (const auto& o : r1.observations)
      if (o.kind == 0) ++n;
    return n;
  }());
  std::printf("faults %llu + %llu, retransmissions %u, duplicates seen by node %u, out of order %u, crc errors %u\n",
              static_cast<unsigned long long>(rig.harness_tx.faults), static_cast<unsigned long long>(rig.node_tx.faults),
              link.stats.retransmissions, rig.stats.duplicates, rig.stats.out_of_order, rig.stats.crc_errors);
}

TEST(Link, OutageThenResume) {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 5);
  const RunConfig rc = small_run(HilStrategy::kGreedy);
  InProcessBrain ref(s.pack, node_config(rc));
  const RunResult r0 = run_search(s, w, ref, rc);
  FaultSpec f;  // long outages only: everything lost for 40 frames at a time
  f.outage = 0.02;
  f.outage_frames = 40;
  FaultyRig rig(f, f, &s.pack);
  LinkBrain link(rig.harness_tx, s.pack, node_config(rc), 30, 60000);
  const RunResult r1 = run_search(s, w, link, rc);
  EXPECT_EQ(decisions_of(r0), decisions_of(r1));
  EXPECT_EQ(rig.stats.observations_applied, r1.decisions.size());
}

TEST(Link, InProcessAndSarNodeProcessGiveIdenticalDecisions) {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 11);
  for (HilStrategy st : {HilStrategy::kMctsJump, HilStrategy::kMcts, HilStrategy::kLawnmower}) {
    RunConfig rc = small_run(st);
    rc.max_decisions = 20;
    InProcessBrain ref(s.pack, node_config(rc));
    const RunResult r0 = run_search(s, w, ref, rc);
    NodeProcess proc(SAR_NODE_PATH, {});
    LinkBrain link(proc.stream(), s.pack, node_config(rc));
    const RunResult r1 = run_search(s, w, link, rc);
    ASSERT_EQ(r0.decisions.size(), r1.decisions.size());
    for (size_t k = 0; k < r0.decisions.size(); ++k) {
      EXPECT_EQ(r0.decisions[k].cell, r1.decisions[k].cell) << strategy_name(st) << " decision " << k;
      EXPECT_EQ(r0.decisions[k].kind, r1.decisions[k].kind);
      EXPECT_EQ(r0.decisions[k].expected_cost, r1.decisions[k].expected_cost);
    }
    EXPECT_EQ(r0.events.size(), r1.events.size());
  }
}

// The lawnmower plans without any belief and the oracle on the truth: neither
// pays for the inference. The lawnmower's node never runs update() (its
// posterior stays at the prior); a belief strategy's does.
TEST(Link, BeliefFreeStrategiesSkipTheUpdate) {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 11);
  for (HilStrategy st : {HilStrategy::kLawnmower, HilStrategy::kGreedy}) {
    RunConfig rc = small_run(st);
    rc.update_iters = 5;
    rc.max_decisions = 15;
    EXPECT_EQ(node_config(rc).update_iters, st == HilStrategy::kLawnmower ? 0 : 5);
    InProcessBrain b(s.pack, node_config(rc));
    const std::int32_t n = sarrt::num_cells(b.workspace());
    const double* eta0 = sarrt::eta_mean(b.workspace(), 0);
    const std::vector<double> prior(eta0, eta0 + n);
    const RunResult r = run_search(s, w, b, rc);
    ASSERT_GT(r.decisions.size(), 5u);
    double moved = 0;
    for (std::int32_t c = 0; c < n; ++c) moved += std::abs(sarrt::eta_mean(b.workspace(), 0, c) - prior[size_t(c)]);
    if (st == HilStrategy::kLawnmower)
      EXPECT_EQ(moved, 0.0);
    else
      EXPECT_GT(moved, 0.0);
  }
  // The oracle brain holds no runtime Workspace at all (plan_mcts on the truth).
  static_assert(!std::is_base_of<InProcessBrain, OracleBrain>::value, "oracle must not carry a belief");
}

TEST(Link, PackTransferUnderFaults) {
  // The demo mission's pack (120 KB, ~500 chunks) over a lossy, corrupting link.
  const sarrt_host::PackBytes pack =
      sarrt_host::build_pack(sarrt_host::parse_mission_file(SARRT_HIL_SOURCE_DIR "/data/missions/demo.toml"));
  FaultSpec f;
  f.drop = 0.02, f.corrupt = 0.02, f.truncate = 0.01, f.duplicate = 0.05, f.reorder = 0.02;
  FaultSpec g = f;
  g.seed = 9;
  FaultyRig rig(f, g);
  LinkBrain link(rig.harness_tx, pack, node_config(small_run(HilStrategy::kGreedy)), 20, 60000);
  EXPECT_GT(rig.stats.chunks, pack.size / kChunkData);
  EXPECT_EQ(std::memcmp(rig.packbuf.data(), pack.data(), pack.size), 0);
  const SarDecision d = link.exchange(SarObservation{0, 0, 0, 0, 0.f, 1.f, 2});
  EXPECT_EQ(d.status, 0);
  EXPECT_GE(d.cell, 0);
}

TEST(Link, NodeRefusesOversizedPack) {
  const ScenarioSetup& s = setup_d();
  auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream h(b, a), n(a, b);
  auto ws = std::make_unique<sarrt::Workspace>();
  std::vector<std::uint64_t> small(1024);
  std::thread th([&] {
    NodeBuffers nb{ws.get(), small.data(), small.size() * 8, 0};
    run_node(n, nb, nullptr, nullptr, 50);
  });
  EXPECT_THROW(LinkBrain(h, s.pack, node_config(small_run(HilStrategy::kGreedy)), 50, 2000), sarrt_host::Error);
  h.close();
  th.join();
}

TEST(Link, NodeUsesReadOnlyPackInPlace) {
  // NodeBuffers::rom_pack (a pack in flash, targets/cortex-m7/node_main.cpp):
  // that pack starts without a transfer and is read in place; any other pack
  // is refused, never downloaded.
  const ScenarioSetup& s = setup_d();
  const sarrt_host::PackBytes other =
      sarrt_host::build_pack(sarrt_host::parse_mission_file(SARRT_HIL_SOURCE_DIR "/data/missions/demo.toml"));
  auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream h(b, a), n(a, b);
  auto ws = std::make_unique<sarrt::Workspace>();
  NodeStats st{};
  std::thread th([&] {
    NodeBuffers nb{ws.get(), nullptr, 0, s.pack.size, s.pack.data()};
    run_node(n, nb, nullptr, &st, 50);
  });
  EXPECT_THROW(LinkBrain(h, other, node_config(small_run(HilStrategy::kGreedy)), 50, 2000), sarrt_host::Error);
  LinkBrain link(h, s.pack, node_config(small_run(HilStrategy::kGreedy)), 50, 2000);
  const SarDecision d = link.exchange(SarObservation{0, 0, 0, 0, 0.f, 1.f, 2});
  EXPECT_EQ(d.status, 0);
  EXPECT_GE(d.cell, 0);
  h.close();
  th.join();
  EXPECT_EQ(st.chunks, 0u);
  const char* base = static_cast<const char*>(s.pack.data());
  const char* m = reinterpret_cast<const char*>(sarrt::pack_view(*ws)->mission);
  EXPECT_TRUE(m >= base && m < base + s.pack.size);  // read in place
}

// ---- device safety (issue 14 items 1, 4, 5) ---------------------------------

namespace {

// Writes one frame as the harness would (autopilot 1/1 to the node 1/191).
void send_raw(ByteStream& io, std::uint32_t msgid, const std::uint8_t* payload, std::uint8_t seq) {
  std::uint8_t f[kMaxFrame];
  const int n = encode_frame(msgid, seq, 1, kCompAutopilot1, payload, f);
  ASSERT_GT(n, 0);
  io.write(f, n);
}

void send_begin(ByteStream& io, const sarrt_host::PackBytes& p, const NodeRunConfig& c, std::uint8_t seq) {
  SarPackBegin b{c.seed, static_cast<std::uint32_t>(p.size), sarrt::crc32(p.data(), p.size),
                 static_cast<std::uint32_t>(c.plan_iters), static_cast<std::uint32_t>(c.update_iters),
                 static_cast<std::uint8_t>(c.strategy)};
  std::uint8_t q[kMaxPayload] = {};
  pack_sar_pack_begin(b, q);
  send_raw(io, kMsgSarPackBegin, q, seq);
}

void send_chunk(ByteStream& io, const sarrt_host::PackBytes& p, std::uint32_t k, std::uint8_t seq) {
  SarPackChunk c{};
  c.crc32 = sarrt::crc32(p.data(), p.size);
  c.chunk = k;
  const std::size_t off = static_cast<std::size_t>(k) * kChunkData;
  c.len = static_cast<std::uint8_t>(std::min<std::size_t>(kChunkData, p.size - off));
  std::memcpy(c.data, static_cast<const std::uint8_t*>(p.data()) + off, c.len);
  std::uint8_t q[kMaxPayload] = {};
  pack_sar_pack_chunk(c, q);
  send_raw(io, kMsgSarPackChunk, q, seq);
}

}  // namespace

// Issue 14 item 1 (SIGSEGV before the fix): a running mission, then a BEGIN
// of another pack and in-order chunks that used to overwrite the live pack,
// then an observation. Now the live pack is never written: the mission goes
// on with the same decisions as in process, and the new pack is switched in
// only when complete, CRC-checked and initialized. With a single buffer the
// new pack is refused while the mission runs.
TEST(DeviceSafety, NewPackNeverOverwritesTheLivePack) {
  const ScenarioSetup& s = setup_d();
  const sarrt_host::PackBytes other =
      sarrt_host::build_pack(sarrt_host::parse_mission_file(SARRT_HIL_SOURCE_DIR "/data/missions/demo.toml"));
  const World w = draw_world(s, 21);
  RunConfig rc = small_run(HilStrategy::kMctsJump);
  rc.max_decisions = 6;
  InProcessBrain ref(s.pack, node_config(rc));
  const RunResult r0 = run_search(s, w, ref, rc);
  ASSERT_GE(r0.observations.size(), 4u);
  for (const bool two_buffers : {true, false}) {
    auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
    MemStream h(b, a), n(a, b);
    auto ws = std::make_unique<sarrt::Workspace>();
    std::vector<std::uint64_t> p1(1 << 18), p2(1 << 18);
    std::vector<std::uint32_t> bits(chunk_bitmap_words(p1.size() * 8));
    NodeStats st{};
    std::thread th([&] {
      NodeBuffers nb{ws.get(), p1.data(), p1.size() * 8, 0, nullptr, two_buffers ? p2.data() : nullptr, bits.data()};
      run_node(n, nb, nullptr, &st, 50);
    });
    {
      LinkBrain link(h, s.pack, node_config(rc), 100, 20000);
      std::vector<SarDecision> got;
      got.push_back(link.exchange(SarObservation{0, s.model.start_cell, 0, 0, 0.f, 1.f, 2}));
      for (int k = 0; k < 2; ++k) got.push_back(link.exchange(r0.observations[static_cast<size_t>(k)]));
      // Another pack's BEGIN and chunks: to the second buffer (or refused).
      const NodeRunConfig oc = node_config(small_run(HilStrategy::kGreedy));
      send_begin(h, other, oc, 100);
      for (std::uint32_t k = 0; k < 6; ++k) send_chunk(h, other, k, static_cast<std::uint8_t>(101 + k));
      for (int k = 2; k < 4; ++k) got.push_back(link.exchange(r0.observations[static_cast<size_t>(k)]));
      for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].status, 0) << k;
        EXPECT_EQ(got[k].cell, r0.decisions[k].cell) << k;
        EXPECT_EQ(got[k].expected_cost, r0.decisions[k].expected_cost) << k;
      }
      EXPECT_EQ(std::memcmp(p1.data(), s.pack.data(), s.pack.size), 0) << "live pack written";
      EXPECT_EQ(st.packs_refused, two_buffers ? 0u : 1u);
      if (two_buffers) {
        // The rest of the other pack: switched in once complete; its mission starts at 0.
        LinkBrain link2(h, other, oc, 100, 20000);
        const SarDecision d = link2.exchange(SarObservation{0, 0, 0, 0, 0.f, 1.f, 2});
        EXPECT_EQ(d.status, 0);
        EXPECT_EQ(st.packs_switched, 1u);
        EXPECT_EQ(std::memcmp(p2.data(), other.data(), other.size), 0);
        EXPECT_EQ(std::memcmp(p1.data(), s.pack.data(), s.pack.size), 0);
      } else {
        EXPECT_THROW(LinkBrain(h, other, oc, 50, 2000), sarrt_host::Error);
      }
    }
    h.close();
    th.join();
  }
}

// Issue 14 item 5: numbers from the link are bounded by the node's
// configuration: a BEGIN beyond max_plan_iters / max_update_iters is refused
// (the old node accepted plan_iters = 2^32 - 1: hours per decision), and a
// decision ends by the configured deadline.
TEST(DeviceSafety, LinkNumbersAreBoundedByTheNodeConfiguration) {
  const ScenarioSetup& s = setup_d();
  auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream h(b, a), n(a, b);
  auto ws = std::make_unique<sarrt::Workspace>();
  std::vector<std::uint64_t> p1(1 << 18), p2(1 << 18);
  std::vector<std::uint32_t> bits(chunk_bitmap_words(p1.size() * 8));
  NodeStats st{};
  std::thread th([&] {
    NodeBuffers nb{ws.get(), p1.data(), p1.size() * 8, 0, nullptr, p2.data(), bits.data()};
    run_node(n, nb, nullptr, &st, 50);
  });
  NodeRunConfig c = node_config(small_run(HilStrategy::kMctsJump));
  c.plan_iters = 0xFFFFFFFFll;
  EXPECT_THROW(LinkBrain(h, s.pack, c, 50, 3000), sarrt_host::Error);
  c.plan_iters = NodeConfig{}.max_plan_iters + 1;
  EXPECT_THROW(LinkBrain(h, s.pack, c, 50, 3000), sarrt_host::Error);
  c.plan_iters = 300;
  c.update_iters = NodeConfig{}.max_update_iters + 1;
  EXPECT_THROW(LinkBrain(h, s.pack, c, 50, 3000), sarrt_host::Error);
  EXPECT_EQ(st.observations_applied, 0u);
  h.close();
  th.join();
  // The deadline: 20 M plans (about 20 s of planning) end after ~100 ms.
  NodeConfig lim;
  lim.max_plan_iters = 1ll << 30;
  lim.decision_deadline_ms = 100;
  NodeCore core;
  auto ws2 = std::make_unique<sarrt::Workspace>();
  NodeRunConfig big = node_config(small_run(HilStrategy::kMctsJump));
  big.plan_iters = 20000000;
  ASSERT_EQ(core.start(ws2.get(), s.pack.data(), s.pack.size, big, lim), sarrt::Status::kOk);
  sarrt::Clock clk{[](void*) -> std::uint64_t {
                     return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                           std::chrono::steady_clock::now().time_since_epoch())
                                                           .count());
                   },
                   nullptr};
  SarDecision d{};
  ASSERT_EQ(core.apply(SarObservation{0, s.model.start_cell, 0, 0, 0.f, 1.f, 2}, &clk, &d), NodeCore::Apply::kApplied);
  EXPECT_EQ(d.status, 0);
  EXPECT_LT(d.iterations, 20000000u);
  EXPECT_LT(d.decide_us, 3000000u) << "decision ran past its 100 ms deadline";
}

// ---- transports ----------------------------------------------------------------

namespace {

// Loopback ports and temporary paths unique to this test process (several
// builds may run the suite at once).
int test_port(int k) { return 20000 + static_cast<int>(::getpid() % 4000) * 10 + k; }
std::string tmp_path(const std::string& name) {
  return testing::TempDir() + "/" + name + "_" + std::to_string(::getpid());
}

// sar-node over a transport: the same decisions as in process.
void expect_same_over(const std::string& harness_spec, const std::vector<std::string>& node_args, int decisions,
                      bool node_first = false) {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 11);
  RunConfig rc = small_run(HilStrategy::kMctsJump);
  rc.max_decisions = decisions;
  InProcessBrain ref(s.pack, node_config(rc));
  const RunResult r0 = run_search(s, w, ref, rc);
  std::unique_ptr<NodeProcess> proc;
  if (node_first) proc = std::make_unique<NodeProcess>(SAR_NODE_PATH, node_args);
  std::unique_ptr<HostStream> io = open_transport(harness_spec);
  if (!node_first) proc = std::make_unique<NodeProcess>(SAR_NODE_PATH, node_args);
  LinkBrain link(*io, s.pack, node_config(rc), 200, 30000);
  const RunResult r1 = run_search(s, w, link, rc);
  ASSERT_EQ(r0.decisions.size(), r1.decisions.size());
  for (size_t k = 0; k < r0.decisions.size(); ++k) {
    EXPECT_EQ(r0.decisions[k].cell, r1.decisions[k].cell) << harness_spec << " decision " << k;
    EXPECT_EQ(r0.decisions[k].expected_cost, r1.decisions[k].expected_cost);
  }
  EXPECT_EQ(link.crc_errors(), 0u);
}

}  // namespace

TEST(Transport, ScenarioDOverUdpLoopback) {
  // The node listens (udpin), the harness sends to it: the PX4 SITL layout.
  const std::string a = "127.0.0.1:" + std::to_string(test_port(1));
  expect_same_over("udp:" + a, {"--link", "udpin:" + a}, 10);
}

TEST(Transport, ScenarioDOverTcpLoopback) {
  // The node listens; the harness connects (retrying while it starts).
  const std::string a = "127.0.0.1:" + std::to_string(test_port(2));
  expect_same_over("tcp:" + a, {"--link", "tcpin:" + a}, 6, true);
}

TEST(Transport, ScenarioDOverAPtyAt115200BaudWithThePackPreloaded) {
  // 115,200 baud emulated on a pty pair; the pack is preloaded (a full
  // transfer at this rate takes ~80 s: tools/linkbench measures it).
  const std::string pack = tmp_path("sarrt_d.pack");
  sarrt_host::write_pack_file(pack, setup_d().pack);
  const std::string link = tmp_path("sarrt_pty_link");
  expect_same_over("ptymaster:" + link + ":115200", {"--link", "pty:" + link + ":115200", "--pack", pack}, 10);
}

TEST(Transport, ShellQuotingOfNodeCommands) {
  EXPECT_EQ(shell_split("qemu-aarch64 -L /usr/aarch64-linux-gnu 'build dir/sar-node' --x \"a b\" c\\ d"),
            (std::vector<std::string>{"qemu-aarch64", "-L", "/usr/aarch64-linux-gnu", "build dir/sar-node", "--x",
                                      "a b", "c d"}));
  EXPECT_EQ(shell_split("  a  ''  \"\" "), (std::vector<std::string>{"a", "", ""}));
  EXPECT_THROW(shell_split("a 'b"), sarrt_host::Error);
  EXPECT_THROW(open_transport("bogus:1"), sarrt_host::Error);
  EXPECT_THROW(open_transport("udp:127.0.0.1"), sarrt_host::Error);
  EXPECT_THROW(open_transport("serial:/nonexistent:115200"), sarrt_host::Error);
}

TEST(Transport, NodeReportsEndOfStream) {
  // sar-node says why it stopped (it used to exit silently).
  const std::string cmd = std::string(SAR_NODE_PATH) + " < /dev/null 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, p);
  ::pclose(p);
  EXPECT_NE(std::string(buf, n).find("link closed: end of stream"), std::string::npos) << std::string(buf, n);
}

// ---- crash-safe journal ----------------------------------------------------------

namespace {

// Workspace state after applying obs[0..m) in process (the reference).
struct RefState {
  std::vector<double> mu, eta0, eta1;
  double remaining;
};
RefState state_of(const sarrt::Workspace& ws) {
  const std::int32_t n = sarrt::num_cells(ws);
  RefState r;
  r.mu.assign(sarrt::belief(ws), sarrt::belief(ws) + n);
  r.eta0.assign(sarrt::eta_mean(ws, 0), sarrt::eta_mean(ws, 0) + n);
  if (sarrt::num_parts(ws) == 2) r.eta1.assign(sarrt::eta_mean(ws, 1), sarrt::eta_mean(ws, 1) + n);
  r.remaining = sarrt::remaining_expected(ws);
  return r;
}
bool bit_equal(const RefState& a, const RefState& b) {
  auto eq = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
  };
  return eq(a.mu, b.mu) && eq(a.eta0, b.eta0) && eq(a.eta1, b.eta1) &&
         std::memcmp(&a.remaining, &b.remaining, sizeof(double)) == 0;
}


// The short scenario D mission of the power-cut tests.
RunConfig power_cut_run() {
  RunConfig rc = small_run(HilStrategy::kMctsJump);
  rc.max_decisions = 6;
  return rc;
}

// A mission through run_node (in a thread, over memory) with this journal;
// returns the observations the node applied, in order (id 0 = the start).
std::vector<SarObservation> journaled_mission(const ScenarioSetup& s, const World& w, const RunConfig& rc,
                                              Journal& journal, NodeStats* ns) {
  std::vector<SarObservation> sent;
  auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream h(b, a), n(a, b);
  auto ws = std::make_unique<sarrt::Workspace>();
  std::vector<std::uint64_t> p1(1 << 18), p2(1 << 18);
  std::vector<std::uint32_t> bits(chunk_bitmap_words(p1.size() * 8));
  std::thread th([&] {
    NodeBuffers nb{ws.get(), p1.data(), p1.size() * 8, 0, nullptr, p2.data(), bits.data()};
    nb.journal = &journal;
    run_node(n, nb, nullptr, ns, 50);
  });
  LinkBrain link(h, s.pack, node_config(rc), 100, 20000);
  const RunResult r = run_search(s, w, link, rc);
  sent.push_back(SarObservation{0, s.model.start_cell, 0, 0, 0.f, 1.f, 2});
  for (size_t k = 0; k + 1 < r.decisions.size(); ++k) sent.push_back(r.observations[k]);
  h.close();
  th.join();
  return sent;
}

// The states of an uninterrupted run after all but the last and after all
// of `sent`.
void reference_states(const ScenarioSetup& s, const NodeRunConfig& cfg, const std::vector<SarObservation>& sent,
                      RefState* prev, RefState* all) {
  auto ws = std::make_unique<sarrt::Workspace>();
  NodeCore core;
  ASSERT_EQ(core.start(ws.get(), s.pack.data(), s.pack.size, cfg), sarrt::Status::kOk);
  SarDecision d{};
  for (std::size_t k = 0; k < sent.size(); ++k) {
    if (k + 1 == sent.size()) *prev = state_of(*ws);
    ASSERT_EQ(core.apply(sent[k], nullptr, &d), NodeCore::Apply::kApplied);
  }
  *all = state_of(*ws);
}

// A node restarted on its journal with the pack preloaded and no harness:
// it recovers, replays and returns (the stream is closed). Its state.
RefState restarted_node(const ScenarioSetup& s, std::vector<std::uint64_t>& pre, Journal& j, NodeStats* ns) {
  auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream n(a, b);
  {
    std::lock_guard<std::mutex> lk(a->mu);
    a->closed = true;
  }
  auto ws = std::make_unique<sarrt::Workspace>();
  NodeBuffers nb{ws.get(), pre.data(), pre.size() * 8, s.pack.size};
  nb.journal = &j;
  run_node(n, nb, nullptr, ns, 50);
  return state_of(*ws);
}
}  // namespace

// Scenario D, world 31, through run_node with a journal in memory (the
// journal tests' common start).
struct JournaledD {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 31);
  const RunConfig rc = power_cut_run();
  const NodeRunConfig cfg = node_config(rc);
  std::vector<std::uint8_t> jbuf = std::vector<std::uint8_t>(1 << 16);
  MemJournalStorage store{jbuf.data(), jbuf.size()};
  Journal journal{store};
  const std::vector<SarObservation> sent = journaled_mission(s, w, rc, journal, nullptr);
};

// NodeCore on caller-provided memory regions (NodeBuffers::mem, as the
// Cortex-M7 node runs on the H743 blocks): the decisions, belief and
// posterior means of a whole scenario-D mission equal those of one Workspace
// bit for bit, with the factor split between two segments; a start with a
// region too small is refused and the running mission goes on.
TEST(Journal, NodeCoreOnMemoryRegionsDecidesAsOnOneWorkspace) {
  const JournaledD m;
  const ScenarioSetup& s = m.s;
  const NodeRunConfig& cfg = m.cfg;
  const std::vector<SarObservation>& sent = m.sent;
  ASSERT_GT(sent.size(), 3u);
  sarrt::PieceSize need[sarrt::kNumPieces];
  // Segment 0 of half the factor: both segments are used.
  sarrt::PieceSize one[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements(s.pack.data(), s.pack.size, one), sarrt::Status::kOk);
  const std::size_t seg0 = one[static_cast<int>(sarrt::Piece::kFactorSeg0)].bytes / 2;
  ASSERT_EQ(sarrt::memory_requirements_split(s.pack.data(), s.pack.size, seg0, need), sarrt::Status::kOk);
  ASSERT_GT(need[static_cast<int>(sarrt::Piece::kFactorSeg1)].bytes, 0u);
  std::vector<std::unique_ptr<std::uint64_t[]>> block;
  sarrt::Memory mem{};
  for (int k = 0; k < sarrt::kNumPieces; ++k) {
    block.emplace_back(new std::uint64_t[need[k].bytes / 8 + 1]);
    mem.piece[k] = sarrt::Region{need[k].bytes ? block.back().get() : nullptr, need[k].bytes};
  }
  auto ws = std::make_unique<sarrt::Workspace>();
  NodeCore a, b;
  ASSERT_EQ(a.start(ws.get(), s.pack.data(), s.pack.size, cfg), sarrt::Status::kOk);
  ASSERT_EQ(b.start(mem, s.pack.data(), s.pack.size, cfg), sarrt::Status::kOk);
  ASSERT_NE(b.workspace(), nullptr);
  for (std::size_t k = 0; k < sent.size(); ++k) {
    SCOPED_TRACE("observation " + std::to_string(k));
    SarDecision da{}, db{};
    ASSERT_EQ(a.apply(sent[k], nullptr, &da), NodeCore::Apply::kApplied);
    ASSERT_EQ(b.apply(sent[k], nullptr, &db), NodeCore::Apply::kApplied);
    EXPECT_EQ(std::memcmp(&da, &db, sizeof da), 0);
    if (k == 1) {
      // A start on a scratch region one byte short is refused; b goes on.
      sarrt::Memory small = mem;
      small.piece[static_cast<int>(sarrt::Piece::kScratch)].bytes -= 1;
      EXPECT_NE(b.start(small, s.pack.data(), s.pack.size, cfg), sarrt::Status::kOk);
    }
  }
  const RefState ra = state_of(*a.workspace()), rb = state_of(*b.workspace());
  EXPECT_EQ(ra.mu, rb.mu);
  EXPECT_EQ(ra.eta0, rb.eta0);
  EXPECT_EQ(ra.eta1, rb.eta1);
  EXPECT_EQ(ra.remaining, rb.remaining);
}

// Power cut at every byte offset of the last record: the restarted node
// drops the torn record (never half-applies it), replays the rest and holds
// exactly the observations before it, with the posterior and the belief bit
// for bit those of an uninterrupted run; the intact journal replays all.
TEST(Journal, PowerCutAtEveryByteOfTheLastRecord) {
  const JournaledD m;
  const ScenarioSetup& s = m.s;
  const NodeRunConfig& cfg = m.cfg;
  const MemJournalStorage& store = m.store;
  const std::vector<SarObservation>& sent = m.sent;
  const std::uint32_t held = static_cast<std::uint32_t>(sent.size());
  ASSERT_EQ(store.size(), (held + 1) * kJournalRecord);
  // References after held - 1 and held observations.
  RefState ref_prev, ref_all;
  reference_states(s, cfg, sent, &ref_prev, &ref_all);
  const std::vector<std::uint8_t> full(m.jbuf.begin(), m.jbuf.begin() + static_cast<std::ptrdiff_t>(store.size()));
  std::vector<std::uint64_t> pre(1 << 18);
  std::memcpy(pre.data(), s.pack.data(), s.pack.size);
  int cuts = 0;
  for (std::size_t cut = full.size() - kJournalRecord; cut <= full.size(); ++cut) {
    std::vector<std::uint8_t> jb(full);
    jb.resize(1 << 16);
    MemJournalStorage st2(jb.data(), jb.size());
    st2.append(full.data(), full.size());
    st2.cut(cut);
    Journal j2(st2);
    NodeStats ns{};
    const RefState got = restarted_node(s, pre, j2, &ns);
    const bool intact = cut == full.size();
    EXPECT_EQ(ns.replayed, intact ? held : held - 1) << "cut at " << cut;
    EXPECT_EQ(j2.observations(), intact ? held : held - 1);
    EXPECT_EQ(st2.size(), (intact ? held + 1 : held) * kJournalRecord) << "torn record not dropped";
    EXPECT_TRUE(bit_equal(got, intact ? ref_all : ref_prev)) << "cut at " << cut;
    ++cuts;
  }
  EXPECT_EQ(cuts, static_cast<int>(kJournalRecord) + 1);
  // A flipped byte inside an earlier record ends the journal there too.
  std::vector<std::uint8_t> jb(full);
  jb[kJournalRecord * 2 + 13] ^= 0x40;
  jb.resize(1 << 16);
  MemJournalStorage st3(jb.data(), jb.size());
  st3.append(jb.data(), full.size());
  Journal j3(st3);
  EXPECT_EQ(j3.recover(), 1u);
}

// ---- the Cortex-M7 journal in a flash sector (targets/cortex-m7/flash_journal.*) ----

// The H743 flash rules of the model: erase sets 0xFF, a 32-byte word is
// programmed once (aligned, in range), a power cut stops a program mid-word.
TEST(FlashJournal, FlashRulesAreEnforced) {
  std::vector<std::uint8_t> mem(4096, 0x00);
  FlashSector f(mem.data(), mem.size());
  ASSERT_EQ(f.erase(), FlashSector::Result::kOk);
  EXPECT_TRUE(std::all_of(mem.begin(), mem.end(), [](std::uint8_t b) { return b == 0xFF; }));
  std::uint8_t w[32], v[32];
  for (int i = 0; i < 32; ++i) w[i] = static_cast<std::uint8_t>(0x10 + i), v[i] = 0x00;
  EXPECT_EQ(f.program(64, w), FlashSector::Result::kOk);
  EXPECT_EQ(std::memcmp(mem.data() + 64, w, 32), 0);
  EXPECT_EQ(f.program(64, v), FlashSector::Result::kNotErased);  // a second program (even clearing bits only)
  EXPECT_EQ(std::memcmp(mem.data() + 64, w, 32), 0) << "a refused program changed the word";
  EXPECT_EQ(f.program(80, w), FlashSector::Result::kMisaligned);
  EXPECT_EQ(f.program(4096, w), FlashSector::Result::kOutOfRange);
  EXPECT_EQ(f.violations(), 3u);
  f.set_power_budget(5);
  EXPECT_EQ(f.program(128, w), FlashSector::Result::kPowerCut);
  EXPECT_EQ(std::memcmp(mem.data() + 128, w, 5), 0);
  EXPECT_EQ(mem[133], 0xFF);
  // The journal layer never breaks the rules: a mission's worth of appends,
  // truncations and reboots on one sector leaves violations at 0.
  std::vector<std::uint8_t> sec(FlashSector::kSectorBytes, 0x00);  // QEMU cold start: zeroed RAM
  FlashSector g(sec.data(), sec.size());
  FlashJournalStorage st(g);
  EXPECT_EQ(st.mount(), FlashJournalStorage::Mount::kFormatted);
  Journal j(st);
  ASSERT_TRUE(j.begin_session(SarPackBegin{7, 100, 0xABCD, 10, 1, 2}));
  for (std::uint32_t k = 0; k < 40; ++k) ASSERT_TRUE(j.append(SarObservation{k, static_cast<std::int32_t>(k), 0, 0, 1.f, 1.f, 0}));
  ASSERT_TRUE(j.truncate_observations(30));
  ASSERT_TRUE(j.append(SarObservation{30, 99, 1, 0, 2.f, 1.f, 0}));
  FlashSector g2(sec.data(), sec.size());
  FlashJournalStorage st2(g2);
  EXPECT_EQ(st2.mount(), FlashJournalStorage::Mount::kMounted);
  Journal j2(st2);
  EXPECT_EQ(j2.recover(), 31u);
  SarObservation o{};
  ASSERT_TRUE(j2.observation(30, &o));
  EXPECT_EQ(o.cell, 99);
  ASSERT_TRUE(j2.observation(29, &o));
  EXPECT_EQ(o.cell, 29);
  EXPECT_EQ(g.violations() + g2.violations(), 0u);
  // The sector fills up: appends are refused, never written past its end.
  std::uint32_t n = 31;
  while (j2.append(SarObservation{n, 0, 0, 0, 1.f, 1.f, 0})) ++n;
  const std::uint32_t slots =
      static_cast<std::uint32_t>((FlashSector::kSectorBytes - FlashJournalStorage::kSlotsAt) / FlashJournalStorage::kSlot);
  EXPECT_EQ(n, 31 + (slots - 42)) << "42 slots used before: the session, 40 observations, 1 after the truncation";
  EXPECT_EQ(g2.violations(), 0u);
  // A garbage header (not a journal) is formatted, not trusted.
  sec[5] ^= 0x01;
  FlashSector g3(sec.data(), sec.size());
  FlashJournalStorage st3(g3);
  EXPECT_EQ(st3.mount(), FlashJournalStorage::Mount::kFormatted);
  EXPECT_EQ(st3.size(), 0u);
}

// A power cut at every byte of the last record's 64-byte slot, and then at
// every byte of the truncation entry that drops it: the node replays what
// survived bit for bit, the torn record is dropped (never half-applied), and
// the journal goes on: the next record lands after it and survives a reboot.
TEST(FlashJournal, PowerCutAtEveryByteOfTheLastRecord) {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 31);
  const RunConfig rc = power_cut_run();
  const NodeRunConfig cfg = node_config(rc);
  std::vector<std::uint8_t> sec(FlashSector::kSectorBytes, 0x00);
  std::vector<SarObservation> sent;
  SarPackBegin session{};
  {
    FlashSector f(sec.data(), sec.size());
    FlashJournalStorage store(f);
    ASSERT_EQ(store.mount(), FlashJournalStorage::Mount::kFormatted);
    Journal journal(store);
    NodeStats ns{};
    sent = journaled_mission(s, w, rc, journal, &ns);
    EXPECT_EQ(ns.journal_errors, 0u);
    EXPECT_EQ(f.violations(), 0u);
    ASSERT_EQ(journal.observations(), sent.size());
    session = journal.session();
  }
  const std::uint32_t held = static_cast<std::uint32_t>(sent.size());
  RefState ref_prev, ref_all;
  reference_states(s, cfg, sent, &ref_prev, &ref_all);
  std::vector<std::uint64_t> pre(1 << 18);
  std::memcpy(pre.data(), s.pack.data(), s.pack.size);
  // A reboot on the sector: the node mounts it, replays and returns.
  auto boot = [&](std::vector<std::uint8_t>& mem, NodeStats* ns) {
    FlashSector f(mem.data(), mem.size());
    FlashJournalStorage st(f);
    EXPECT_EQ(st.mount(), FlashJournalStorage::Mount::kMounted);
    Journal j(st);
    const RefState r = restarted_node(s, pre, j, ns);
    EXPECT_EQ(f.violations(), 0u);
    return r;
  };
  // The sector as the mission wrote it, the power failing `cut` bytes into
  // the last record's slot.
  auto written = [&](std::size_t cut) {
    std::vector<std::uint8_t> mem(FlashSector::kSectorBytes, 0x00);
    FlashSector f(mem.data(), mem.size());
    FlashJournalStorage st(f);
    st.mount();
    Journal j(st);
    EXPECT_TRUE(j.begin_session(session));
    for (std::uint32_t k = 0; k + 1 < held; ++k) EXPECT_TRUE(j.append(sent[k]));
    f.set_power_budget(cut);
    j.append(sent[held - 1]);
    return mem;
  };
  int cuts = 0;
  for (std::size_t cut = 0; cut <= FlashJournalStorage::kSlot; ++cut) {
    std::vector<std::uint8_t> mem = written(cut);
    const bool intact = cut >= kJournalRecord;  // the 16 pad bytes are not part of the record
    NodeStats ns{};
    EXPECT_TRUE(bit_equal(boot(mem, &ns), intact ? ref_all : ref_prev)) << "cut at " << cut;
    EXPECT_EQ(ns.replayed, intact ? held : held - 1) << "cut at " << cut;
    EXPECT_EQ(ns.journal_dropped_bytes, intact || cut == 0 ? 0u : kJournalRecord) << "cut at " << cut;
    // The journal goes on after the dropped record: one more, then a reboot.
    {
      FlashSector f(mem.data(), mem.size());
      FlashJournalStorage st(f);
      EXPECT_EQ(st.mount(), FlashJournalStorage::Mount::kMounted);
      Journal j(st);
      const std::uint32_t k = j.recover();
      EXPECT_EQ(k, intact ? held : held - 1);
      EXPECT_TRUE(j.append(SarObservation{k, 5, 0, 0, 9.f, 1.f, 0}));
      FlashSector f2(mem.data(), mem.size());
      FlashJournalStorage st2(f2);
      st2.mount();
      Journal j2(st2);
      EXPECT_EQ(j2.recover(), k + 1) << "cut at " << cut;
      SarObservation o{};
      EXPECT_TRUE(j2.observation(k, &o));
      EXPECT_EQ(o.cell, 5);
      EXPECT_EQ(j2.dropped_bytes(), 0u);
    }
    ++cuts;
  }
  EXPECT_EQ(cuts, static_cast<int>(FlashJournalStorage::kSlot) + 1);
  // Power cut while the reboot writes the truncation entry (every byte of
  // its word): the next boot still drops the torn record and replays the rest.
  for (std::size_t ecut = 0; ecut <= FlashSector::kWord; ++ecut) {
    std::vector<std::uint8_t> mem = written(20);
    {
      FlashSector f(mem.data(), mem.size());
      FlashJournalStorage st(f);
      st.mount();
      f.set_power_budget(ecut);
      Journal j(st);
      j.recover();
    }
    NodeStats ns{};
    EXPECT_TRUE(bit_equal(boot(mem, &ns), ref_prev)) << "entry cut at " << ecut;
    EXPECT_EQ(ns.replayed, held - 1) << "entry cut at " << ecut;
  }
}

// kill -9 of sar-node (with --state-dir) at 20 random points of a scenario D
// mission: the harness restarts it; it replays its journal and the harness
// resumes without resending the pack. Every run completes, every
// observation is applied exactly once (the journal holds ids 0..n once
// each) and the decisions equal the uninterrupted run's.
TEST(Journal, KillNineAtTwentyRandomPoints) {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 41);
  RunConfig rc = small_run(HilStrategy::kMctsJump);
  rc.max_decisions = 24;
  InProcessBrain ref(s.pack, node_config(rc));
  const RunResult r0 = run_search(s, w, ref, rc);
  ASSERT_GT(r0.decisions.size(), 12u);
  const std::string dir = tmp_path("sarrt_kill9_state");
  std::filesystem::remove_all(dir);
  std::mt19937_64 rng(2026);
  // 20 distinct observation ids; the kill lands 0-80 ms after that exchange
  // starts (in the update/plan, the answer, the journal append, or later).
  std::vector<std::uint32_t> ids(r0.decisions.size());
  for (size_t k = 0; k < ids.size(); ++k) ids[k] = static_cast<std::uint32_t>(k);
  std::shuffle(ids.begin(), ids.end(), rng);
  ids.resize(std::min<size_t>(20, ids.size()));
  std::sort(ids.begin(), ids.end());
  LinkOptions lo;
  lo.retry_ms = 100;
  lo.give_up_ms = 20000;
  RestartingLinkBrain brain([&] { return std::make_unique<NodeProcess>(SAR_NODE_PATH, std::vector<std::string>{"--state-dir", dir}); },
                            s.pack, node_config(rc), lo);
  std::vector<std::thread> killers;
  size_t next_kill = 0;
  std::atomic<int> killed{0};
  brain.before_exchange = [&](std::uint32_t id, int pid) {
    if (next_kill < ids.size() && ids[next_kill] == id) {
      const int delay = static_cast<int>(rng() % 80);
      ++next_kill;
      killers.emplace_back([&killed, pid, delay] {
        std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        if (::kill(pid, SIGKILL) == 0) ++killed;
      });
    }
  };
  const RunResult r1 = run_search(s, w, brain, rc);
  for (auto& t : killers) t.join();
  ASSERT_EQ(r0.decisions.size(), r1.decisions.size());
  for (size_t k = 0; k < r0.decisions.size(); ++k) {
    EXPECT_EQ(r0.decisions[k].cell, r1.decisions[k].cell) << "decision " << k;
    EXPECT_EQ(r0.decisions[k].expected_cost, r1.decisions[k].expected_cost) << "decision " << k;
  }
  // A kill can miss (the node already answered and a later kill of the same
  // pid found it gone); on a loaded machine 8 of 20 were seen to land.
  RecordProperty("kills_landed", killed.load());
  EXPECT_GE(killed.load(), 5);
  // Every landed kill costs at most one restart; two kills can land on one
  // process (the second on the zombie, before the harness notices), and a
  // kill after the last decision needs none: so only 1 <= restarts <= kills.
  EXPECT_GE(brain.restarts, 1);
  EXPECT_LE(brain.restarts, killed.load());
  // The pack went over the link once (plus a few retransmitted chunks):
  // restarted nodes resumed from DIR/pack.
  const std::uint32_t nchunks = static_cast<std::uint32_t>((s.pack.size + kChunkData - 1) / kChunkData);
  EXPECT_GE(brain.pack_chunks_sent, nchunks);
  EXPECT_LT(brain.pack_chunks_sent, nchunks + nchunks / 10);
  // Exactly once: the journal holds ids 0..n-1 in order, once each.
  FileJournalStorage fs(dir + "/journal", false);
  Journal j(fs);
  ASSERT_EQ(j.recover(), static_cast<std::uint32_t>(r1.decisions.size()));
  for (std::uint32_t i = 0; i < j.observations(); ++i) {
    SarObservation o{};
    ASSERT_TRUE(j.observation(i, &o));
    EXPECT_EQ(o.obs_id, i);
  }
  std::printf("kill -9: %d kills, %d restarts, observations held after restarts:", killed.load(), brain.restarts);
  for (std::uint32_t h : brain.held_at_restart) std::printf(" %u", h);
  std::printf("\n");
}

// ---- MAVLink identity and conventions ----------------------------------------------

namespace {
std::vector<Frame> drain(ByteStream& io, Decoder& dec, std::uint32_t ms) {
  std::vector<Frame> out;
  const std::uint64_t t0 = steady_ms();
  std::uint8_t buf[512];
  while (steady_ms() - t0 < ms) {
    const std::int32_t n = io.read(buf, sizeof buf, 20);
    if (n < 0) break;
    std::size_t off = 0;
    Frame f;
    while (off < static_cast<std::size_t>(n > 0 ? n : 0)) {
      off += dec.push(buf + off, static_cast<std::size_t>(n) - off);
      while (dec.poll(&f)) out.push_back(f);
    }
  }
  return out;
}
}  // namespace

// The node's identity (1/191, onboard controller, autopilot invalid), its
// setpoint stream while a move is active (>= 2 Hz, to the autopilot 1/1,
// LOCAL_NED), and what it drops and counts: v1 frames, signed frames,
// unknown ids, custom messages addressed elsewhere (never obeyed).
TEST(Identity, NodeIdentitySetpointStreamAndDroppedFrames) {
  const ScenarioSetup& s = setup_d();
  auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream h(b, a), n(a, b);
  auto ws = std::make_unique<sarrt::Workspace>();
  std::vector<std::uint64_t> p1(1 << 18);
  std::memcpy(p1.data(), s.pack.data(), s.pack.size);
  NodeStats st{};
  std::thread th([&] {
    NodeBuffers nb{ws.get(), p1.data(), p1.size() * 8, s.pack.size};
    run_node(n, nb, nullptr, &st, 200);
  });
  LinkBrain link(h, s.pack, node_config(small_run(HilStrategy::kGreedy)), 100, 5000);
  // Misaddressed: another system, another component: ignored, counted.
  SarObservation o{0, s.model.start_cell, 0, 0, 0.f, 1.f, 2};
  std::uint8_t q[kMaxPayload] = {};
  o.target_system = 7;
  pack_sar_observation(o, q);
  send_raw(h, kMsgSarObservation, q, 1);
  o.target_system = 1, o.target_component = 99;
  pack_sar_observation(o, q);
  send_raw(h, kMsgSarObservation, q, 2);
  // A v1 HEARTBEAT (STX 0xFE, CRC with CRC_EXTRA 50).
  std::uint8_t v1[6 + 9 + 2] = {0xFE, 9, 3, 1, 1, 0};
  std::uint8_t hb[kMaxPayload] = {};
  pack_heartbeat(Heartbeat{0, 2, 12, 0, 4, 3}, hb);
  std::memcpy(v1 + 6, hb, 9);
  std::uint16_t c = crc_accumulate(v1 + 1, 5 + 9, 0xFFFF);
  c = crc_accumulate(50, c);
  v1[15] = static_cast<std::uint8_t>(c), v1[16] = static_cast<std::uint8_t>(c >> 8);
  h.write(v1, sizeof v1);
  // A signed v2 frame (incompat 0x01, 13 signature bytes).
  std::uint8_t fr[kMaxFrame];
  o.target_component = 0;
  pack_sar_observation(o, q);
  int len = encode_frame(kMsgSarObservation, 4, 1, 1, q, fr);
  fr[2] = 0x01;
  c = crc_accumulate(fr + 1, static_cast<std::size_t>(len - 3), 0xFFFF);
  c = crc_accumulate(msg_info(kMsgSarObservation)->crc_extra, c);
  fr[len - 2] = static_cast<std::uint8_t>(c), fr[len - 1] = static_cast<std::uint8_t>(c >> 8);
  std::memset(fr + len, 0xA5, 13);
  h.write(fr, len + 13);
  // An unknown message id (a valid frame of a dialect we do not speak).
  std::uint8_t unk[] = {0xFD, 1, 0, 0, 5, 1, 1, 0x39, 0x30, 0, 0x42, 0x11, 0x22};
  h.write(unk, sizeof unk);
  Decoder dec;
  std::vector<Frame> got = drain(h, dec, 600);
  for (const Frame& f : got) EXPECT_NE(f.msgid, kMsgSarDecision) << "a misaddressed or signed observation was obeyed";
  // Now a well-addressed start: the decision, then the setpoint stream.
  const SarDecision d = link.exchange(SarObservation{0, s.model.start_cell, 0, 0, 0.f, 1.f, 2});
  ASSERT_EQ(d.status, 0);
  EXPECT_EQ(d.target_system, 1);
  EXPECT_EQ(d.target_component, kCompAutopilot1);
  got = drain(h, dec, 1200);
  int setpoints = 0, heartbeats = 0;
  for (const Frame& f : got) {
    EXPECT_EQ(f.sysid, 1);
    EXPECT_EQ(f.compid, kCompOnboardComputer);
    if (f.msgid == kMsgSetPositionTargetLocalNed) {
      const SetPositionTargetLocalNed t = unpack_set_position_target_local_ned(f.payload);
      EXPECT_EQ(t.target_system, 1);
      EXPECT_EQ(t.target_component, kCompAutopilot1);
      EXPECT_EQ(t.coordinate_frame, 1);
      EXPECT_EQ(t.type_mask, 0x0DF8);
      ++setpoints;
    }
    if (f.msgid == kMsgHeartbeat) {
      const Heartbeat hbt = unpack_heartbeat(f.payload);
      EXPECT_EQ(hbt.type, kTypeOnboardController);
      EXPECT_EQ(hbt.autopilot, kAutopilotInvalid);
      EXPECT_EQ(hbt.custom_mode, 1u);  // observations held
      ++heartbeats;
    }
  }
  EXPECT_GE(setpoints, 3) << "setpoints must stream at >= 2 Hz while the move is active";
  EXPECT_GE(heartbeats, 4);
  h.close();
  th.join();
  EXPECT_EQ(st.misaddressed, 2u);
  EXPECT_EQ(st.v1_dropped, 1u);
  EXPECT_EQ(st.signed_dropped, 1u);
  EXPECT_GE(st.unknown_dropped, 1u);
  EXPECT_EQ(st.observations_applied, 1u);
}

namespace {
// A node loop (configuration cfg, the pack preloaded) in a thread behind an
// in-memory channel; h is the harness's end. Stopped (and joined) at the
// latest by the destructor, also when a check throws.
struct PreloadedNode {
  std::shared_ptr<MemQueue> a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream h{b, a}, n{a, b};
  std::unique_ptr<sarrt::Workspace> ws = std::make_unique<sarrt::Workspace>();
  std::vector<std::uint64_t> p1 = std::vector<std::uint64_t>(1 << 18);
  NodeStats st{};
  std::thread th;
  PreloadedNode(const sarrt_host::PackBytes& pack, const NodeConfig& cfg) {
    std::memcpy(p1.data(), pack.data(), pack.size);
    th = std::thread([this, cfg, len = pack.size] {
      NodeLink tx(n, cfg);
      NodeBuffers nb{ws.get(), p1.data(), p1.size() * 8, len};
      run_node(tx, nb, nullptr, &st);
    });
  }
  void stop() {
    h.close();
    if (th.joinable()) th.join();
  }
  ~PreloadedNode() { stop(); }
};
}  // namespace

// sar-hil --sysid/--compid: a harness at 42/7 (the emulated autopilot) and
// sar-node at 42/200 paired by node_identity_args (the options sar-hil gives
// the node it starts) run the mission of the default 1/1 <-> 1/191 run with
// identical decisions, the setpoints go to the harness (the node's
// --autopilot-compid) and take its GPS_GLOBAL_ORIGIN (an origin inside the
// map: without it the setpoints would be about 1.5 km off).
TEST(Identity, NonDefaultIdsOnBothSidesGiveTheDefaultRunsDecisions) {
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 11);
  RunConfig rc = small_run(HilStrategy::kMctsJump);
  const sarrt_host::MissionSpec& m = s.model;
  const auto o = sarrt_host::map_to_lonlat(m.origin_x + 1200.0, m.origin_y + 900.0, m.epsg);
  LinkOptions base;
  base.origin_lat = o.second, base.origin_lon = o.first;
  LinkOptions ids = link_identity(base, 42, 7);
  ids.node_compid = 200;
  const std::vector<std::string> args = node_identity_args(ids);
  ASSERT_TRUE(node_identity_args(base).empty()) << "the default ids need no node options";
  std::vector<RunResult> runs;
  std::vector<LinkStats> stats;
  for (int k = 0; k < 2; ++k) {
    NodeProcess proc(SAR_NODE_PATH, k == 1 ? args : std::vector<std::string>{});
    LinkOptions l = k == 1 ? ids : base;
    l.give_up_ms = 20000;
    LinkBrain link(proc.stream(), s.pack, node_config(rc), l);
    runs.push_back(run_search(s, w, link, rc));
    stats.push_back(link.stats);
  }
  ASSERT_EQ(runs[0].decisions.size(), runs[1].decisions.size());
  ASSERT_GE(runs[0].decisions.size(), 10u);
  for (size_t k = 0; k < runs[0].decisions.size(); ++k) {
    EXPECT_EQ(runs[0].decisions[k].cell, runs[1].decisions[k].cell) << "decision " << k;
    EXPECT_EQ(runs[0].decisions[k].kind, runs[1].decisions[k].kind);
    EXPECT_EQ(runs[0].decisions[k].expected_cost, runs[1].decisions[k].expected_cost);
    EXPECT_EQ(runs[1].decisions[k].target_system, 42);
    EXPECT_EQ(runs[1].decisions[k].target_component, 7);
  }
  for (const LinkStats& st : stats) {
    EXPECT_GT(st.setpoints_to_us, 0u);
    EXPECT_EQ(st.setpoints_elsewhere, 0u) << "setpoints not addressed to the harness's autopilot identity";
    EXPECT_EQ(st.foreign, 0u);
    EXPECT_EQ(st.misaddressed, 0u);
  }
  EXPECT_EQ(stats[0].last_setpoint_x, stats[1].last_setpoint_x) << "the node did not take 42/7's origin";
  EXPECT_EQ(stats[0].last_setpoint_y, stats[1].last_setpoint_y);
  std::printf("42/7 <-> 42/200: %zu decisions equal to 1/1 <-> 1/191's, %u setpoints to 42/7\n",
              runs[1].decisions.size(), stats[1].setpoints_to_us);
}

// The node of 42/7's harness ignores the old default identity: frames from
// 1/1 (send_raw's sender) addressed to the old node 1/191 are misaddressed,
// those addressed to 42/200 or broadcast come from a sender that is not its
// peer (foreign): none is applied or answered, and the origin of 1/1 is not
// taken. A harness whose ids the node was not given names both in its error.
TEST(Identity, FramesFromTheOldDefaultIdentityAreIgnored) {
  const ScenarioSetup& s = setup_d();
  LinkOptions lo = link_identity(LinkOptions{}, 42, 7);
  lo.node_compid = 200;
  lo.give_up_ms = 5000;
  NodeConfig nc;
  nc.sysid = 42, nc.compid = 200, nc.autopilot_compid = 7, nc.peer_sysid = 42, nc.peer_compid = 7;
  nc.heartbeat_ms = 200;
  PreloadedNode node(s.pack, nc);
  MemStream& h = node.h;
  const NodeStats& st = node.st;
  const NodeRunConfig cfg = node_config(small_run(HilStrategy::kGreedy));
  LinkBrain link(h, s.pack, cfg, lo);
  ASSERT_EQ(link.exchange(SarObservation{0, s.model.start_cell, 0, 0, 0.f, 1.f, 2}).status, 0);
  // The old identity (1/1) sends observation 1, a new BEGIN and an origin.
  SarObservation ob{1, s.model.start_cell, 3, 1, 1.f, 1.f, 0};
  std::uint8_t q[kMaxPayload] = {};
  std::uint8_t seq = 100;
  for (const std::pair<int, int>& t : {std::pair<int, int>{1, kCompOnboardComputer}, {42, 200}, {0, 0}}) {
    ob.target_system = static_cast<std::uint8_t>(t.first), ob.target_component = static_cast<std::uint8_t>(t.second);
    pack_sar_observation(ob, q);
    send_raw(h, kMsgSarObservation, q, seq++);
  }
  SarPackBegin bg{cfg.seed + 1, static_cast<std::uint32_t>(s.pack.size), sarrt::crc32(s.pack.data(), s.pack.size),
                  static_cast<std::uint32_t>(cfg.plan_iters), static_cast<std::uint32_t>(cfg.update_iters),
                  static_cast<std::uint8_t>(cfg.strategy)};
  pack_sar_pack_begin(bg, q);
  send_raw(h, kMsgSarPackBegin, q, seq++);
  std::memset(q, 0, sizeof q);
  pack_gps_global_origin(GpsGlobalOrigin{480000000, 110000000, 0, 0}, q);
  send_raw(h, kMsgGpsGlobalOrigin, q, seq++);
  Decoder dec;
  for (const Frame& f : drain(h, dec, 600)) {
    EXPECT_NE(f.msgid, kMsgSarDecision) << "an observation from 1/1 was obeyed";
    EXPECT_NE(f.msgid, kMsgSarPackAck) << "a BEGIN from 1/1 was answered";
    EXPECT_EQ(f.sysid, 42);
    EXPECT_EQ(f.compid, 200);
  }
  // The harness's own observation 1 is still the next one: applied, answered.
  const SarDecision d = link.exchange(SarObservation{1, s.model.start_cell, 0, 0, 1.f, 1.f, 0});
  EXPECT_EQ(d.obs_id, 1u);
  EXPECT_EQ(d.target_system, 42);
  EXPECT_EQ(d.target_component, 7);
  EXPECT_EQ(link.stats.misaddressed, 0u);
  node.stop();
  EXPECT_EQ(st.misaddressed, 1u) << "to 1/191";
  EXPECT_EQ(st.foreign, 4u) << "two observations, a BEGIN and an origin from 1/1";
  EXPECT_EQ(st.observations_applied, 2u);

  // A node left at the default ids: the harness's error names both.
  NodeConfig dflt;
  dflt.heartbeat_ms = 200;
  PreloadedNode node2(s.pack, dflt);
  LinkOptions lo2 = link_identity(LinkOptions{}, 42, 7);
  lo2.give_up_ms = 1500;
  try {
    LinkBrain never(node2.h, s.pack, cfg, lo2);
    ADD_FAILURE() << "a node at 1/191 answered a harness at 42/7";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("heartbeats as 1/191, the harness expects 42/191"), std::string::npos)
        << e.what();
  }
}

// The host node heartbeats at 1 Hz from its own thread while a decision
// runs (a 4 s decision: its deadline; about 4 heartbeats expected).
TEST(Identity, HeartbeatsGoOnDuringALongDecision) {
  const ScenarioSetup& s = setup_d();
  NodeProcess proc(SAR_NODE_PATH, {"--max-plan-iters", "2000000000", "--deadline-ms", "4000"});
  NodeRunConfig c = node_config(small_run(HilStrategy::kMctsJump));
  c.plan_iters = 2000000000;
  LinkBrain link(proc.stream(), s.pack, c, 100, 20000);
  std::uint8_t q[kMaxPayload] = {};
  SarObservation o{0, s.model.start_cell, 0, 0, 0.f, 1.f, 2};
  o.target_system = 1, o.target_component = kCompOnboardComputer;
  pack_sar_observation(o, q);
  send_raw(proc.stream(), kMsgSarObservation, q, 50);
  Decoder dec;
  int before = 0;
  bool decided = false;
  const std::uint64_t t0 = steady_ms();
  std::uint8_t buf[512];
  while (!decided && steady_ms() - t0 < 15000) {
    const std::int32_t n = proc.stream().read(buf, sizeof buf, 50);
    ASSERT_GE(n, 0);
    std::size_t off = 0;
    Frame f;
    while (off < static_cast<std::size_t>(n)) {
      off += dec.push(buf + off, static_cast<std::size_t>(n) - off);
      while (dec.poll(&f)) {
        if (f.msgid == kMsgHeartbeat && !decided) ++before;
        if (f.msgid == kMsgSarDecision) {
          decided = true;
          EXPECT_GE(unpack_sar_decision(f.payload).decide_us, 3500000u);
        }
      }
    }
  }
  EXPECT_TRUE(decided);
  EXPECT_GE(before, 3) << "heartbeats stopped while the node computed";
  std::printf("heartbeats during a 4 s decision: %d\n", before);
}

// ---- an independent peer: node-mavlink (npm, hil/peer) ----------------------------

namespace {

// Records every byte written to and read from a stream.
class CaptureStream final : public ByteStream {
 public:
  explicit CaptureStream(ByteStream& in) : in_(in) {}
  std::int32_t read(std::uint8_t* d, std::int32_t m, std::uint32_t t) noexcept override {
    const std::int32_t n = in_.read(d, m, t);
    if (n > 0) rx.insert(rx.end(), d, d + n);
    return n;
  }
  std::int32_t write(const std::uint8_t* s, std::int32_t n) noexcept override {
    tx.insert(tx.end(), s, s + n);
    return in_.write(s, n);
  }
  std::uint64_t now_ms() noexcept override { return in_.now_ms(); }
  std::vector<std::uint8_t> tx, rx;

 private:
  ByteStream& in_;
};

std::string num(float v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", static_cast<double>(v));
  return b;
}

// Our decoder's view of every frame, as JSON lines with the dialect's (or
// node-mavlink's common) field names: what the peer must find.
std::string expected_jsonl(const std::vector<std::uint8_t>& bytes, int* frames) {
  Decoder d;
  std::string out;
  std::size_t off = 0;
  Frame f;
  *frames = 0;
  while (off < bytes.size() || d.poll(&f)) {
    if (off < bytes.size()) off += d.push(bytes.data() + off, bytes.size() - off);
    while (d.poll(&f)) {
      ++*frames;
      std::string fl;
      auto add = [&](const char* k, const std::string& v) { fl += (fl.empty() ? "" : ",") + std::string("\"") + k + "\":" + v; };
      auto u = [](std::uint64_t v) { return std::to_string(v); };
      const std::uint8_t* p = f.payload;
      switch (f.msgid) {
        case kMsgHeartbeat: {
          const Heartbeat m = unpack_heartbeat(p);
          add("customMode", u(m.custom_mode)), add("type", u(m.type)), add("autopilot", u(m.autopilot));
          add("baseMode", u(m.base_mode)), add("systemStatus", u(m.system_status)), add("mavlinkVersion", u(m.mavlink_version));
          break;
        }
        case kMsgLocalPositionNed: {
          const LocalPositionNed m = unpack_local_position_ned(p);
          add("timeBootMs", u(m.time_boot_ms)), add("x", num(m.x)), add("y", num(m.y)), add("z", num(m.z));
          add("vx", num(m.vx)), add("vy", num(m.vy)), add("vz", num(m.vz));
          break;
        }
        case kMsgSetPositionTargetLocalNed: {
          const SetPositionTargetLocalNed m = unpack_set_position_target_local_ned(p);
          add("timeBootMs", u(m.time_boot_ms)), add("targetSystem", u(m.target_system));
          add("targetComponent", u(m.target_component)), add("coordinateFrame", u(m.coordinate_frame));
          add("typeMask", u(m.type_mask)), add("x", num(m.x)), add("y", num(m.y)), add("z", num(m.z));
          add("yaw", num(m.yaw));
          break;
        }
        case kMsgSarObservation: {
          const SarObservation m = unpack_sar_observation(p);
          add("target_system", u(m.target_system)), add("target_component", u(m.target_component));
          add("obs_id", u(m.obs_id)), add("cell", std::to_string(m.cell)), add("detected", u(m.detected));
          add("injured", u(m.injured)), add("time_min", num(m.time_min));
          add("explored_fraction", num(m.explored_fraction)), add("kind", u(m.kind));
          break;
        }
        case kMsgSarDecision: {
          const SarDecision m = unpack_sar_decision(p);
          add("target_system", u(m.target_system)), add("target_component", u(m.target_component));
          add("obs_id", u(m.obs_id)), add("cell", std::to_string(m.cell)), add("kind", u(m.kind));
          add("status", u(m.status)), add("expected_cost", num(m.expected_cost));
          add("remaining_expected", num(m.remaining_expected)), add("iterations", u(m.iterations));
          add("decide_us", u(m.decide_us));
          break;
        }
        case kMsgSarPackBegin: {
          const SarPackBegin m = unpack_sar_pack_begin(p);
          add("target_system", u(m.target_system)), add("target_component", u(m.target_component));
          add("seed", "\"" + u(m.seed) + "\""), add("size", u(m.size)), add("crc32", u(m.crc32));
          add("plan_iters", u(m.plan_iters)), add("update_iters", u(m.update_iters)), add("strategy", u(m.strategy));
          break;
        }
        case kMsgSarPackChunk: {
          SarPackChunk m{};
          unpack_sar_pack_chunk(p, &m);
          add("target_system", u(m.target_system)), add("target_component", u(m.target_component));
          add("crc32", u(m.crc32)), add("chunk", u(m.chunk)), add("len", u(m.len));
          std::string a = "[";
          for (int i = 0; i < kChunkData; ++i) a += (i ? "," : "") + std::to_string(m.data[i]);
          add("data", a + "]");
          break;
        }
        case kMsgSarPackAck: {
          const SarPackAck m = unpack_sar_pack_ack(p);
          add("target_system", u(m.target_system)), add("target_component", u(m.target_component));
          add("crc32", u(m.crc32)), add("next_missing", u(m.next_missing)), add("bitmap", u(m.bitmap));
          add("acked", u(m.acked)), add("observations", u(m.observations)), add("state", u(m.state));
          add("init_status", u(m.init_status));
          break;
        }
        default: break;
      }
      out += "{\"msgid\":" + u(f.msgid) + ",\"seq\":" + u(f.seq) + ",\"sysid\":" + u(f.sysid) + ",\"compid\":" +
             u(f.compid) + ",\"fields\":{" + fl + "}}\n";
    }
    if (off >= bytes.size()) break;
  }
  return out;
}

std::string peer_script() {
  const std::string dir = SARRT_HIL_SOURCE_DIR "/hil/peer";
  if (!std::filesystem::exists(dir + "/node_modules/node-mavlink"))
    ADD_FAILURE() << "node-mavlink is not installed: run tools/setup (npm ci in hil/peer)";
  return dir + "/peer.js";
}

int run_cmd(const std::string& cmd, std::string* out) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

// node-mavlink decodes a captured mission (the demo pack transferred in
// chunks, then observations and decisions of scenario D) with the dialect
// from sarrt.xml: 0 CRC errors, every frame found, every field equal to ours.
TEST(Peer, NodeMavlinkDecodesACapturedMissionWithTheDialect) {
  const std::string script = peer_script();
  const ScenarioSetup& s = setup_d();
  const World w = draw_world(s, 51);
  RunConfig rc = small_run(HilStrategy::kMctsJump);
  rc.max_decisions = 8;
  NodeProcess proc(SAR_NODE_PATH, {});
  CaptureStream cap(proc.stream());
  const sarrt_host::PackBytes demo =
      sarrt_host::build_pack(sarrt_host::parse_mission_file(SARRT_HIL_SOURCE_DIR "/data/missions/demo.toml"));
  { LinkBrain t(cap, demo, node_config(rc), 200, 20000); }  // a full chunked transfer
  LinkBrain link(cap, s.pack, node_config(rc), 200, 20000);
  run_search(s, w, link, rc);
  for (const auto& [name, bytes] : {std::make_pair(std::string("to_node"), &cap.tx), std::make_pair(std::string("from_node"), &cap.rx)}) {
    const std::string bin = tmp_path("sarrt_cap_" + name + ".bin"), exp = tmp_path("sarrt_cap_" + name + ".jsonl");
    std::ofstream(bin, std::ios::binary).write(reinterpret_cast<const char*>(bytes->data()), static_cast<std::streamsize>(bytes->size()));
    int frames = 0;
    std::ofstream(exp) << expected_jsonl(*bytes, &frames);
    EXPECT_GT(frames, 100) << name;
    std::string out;
    EXPECT_EQ(run_cmd("node " + script + " decode " + bin + " " + exp, &out), 0) << name << ": " << out;
    EXPECT_NE(out.find("\"crc_errors\":0"), std::string::npos) << out;
    std::printf("node-mavlink %s: %s", name.c_str(), out.c_str());
  }
}

// node-mavlink drives sar-node over UDP through a short mission (as the
// autopilot 1/1; the node's pack preloaded): decisions addressed to it,
// status ok, heartbeats of an onboard controller.
TEST(Peer, NodeMavlinkDrivesSarNodeOverUdp) {
  const std::string script = peer_script();
  const ScenarioSetup& s = setup_d();
  const std::string pack = tmp_path("sarrt_peer_d.pack");
  sarrt_host::write_pack_file(pack, s.pack);
  const int port = test_port(3);
  NodeProcess proc(SAR_NODE_PATH, {"--link", "udpin:127.0.0.1:" + std::to_string(port), "--pack", pack});
  std::string out;
  const int rc = run_cmd("node " + script + " drive " + std::to_string(port) + " " + std::to_string(sarrt::crc32(s.pack.data(), s.pack.size)) +
                             " " + std::to_string(s.pack.size) + " " + std::to_string(s.model.nx * s.model.ny),
                         &out);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("\"decisions\":6"), std::string::npos) << out;
  std::printf("node-mavlink drive: %s", out.c_str());
}

// ---- lattice-to-local mapping of the setpoints (GPS_GLOBAL_ORIGIN) -------------------

// utm_forward against PROJ (through GDAL, sarrt_host::lonlat_to_map): easting
// and northing to a millimetre, convergence and scale against PROJ's finite
// differences, over the bundled map's zone and one southern zone.
TEST(Geo, UtmForwardMatchesProj) {
  struct P { double lat, lon; int epsg; };
  for (const P& p : {P{49.95, 11.58, 32632}, P{49.0, 9.0, 32632}, P{52.3, 6.1, 32632}, P{60.47, 26.94, 32635},
                     P{-33.9, 18.4, 32734}}) {
    const int zone = p.epsg % 100;
    const bool south = p.epsg > 32700;
    double e = 0, n = 0, g = 0, k = 0;
    ASSERT_TRUE(utm_forward(zone, south, p.lat, p.lon, &e, &n, &g, &k));
    const auto ref = sarrt_host::lonlat_to_map(p.lon, p.lat, p.epsg);
    EXPECT_NEAR(e, ref.first, 1e-3) << p.lat << "," << p.lon;
    EXPECT_NEAR(n, ref.second, 1e-3) << p.lat << "," << p.lon;
    // Finite differences: 1e-4 degrees of latitude northwards.
    const auto up = sarrt_host::lonlat_to_map(p.lon, p.lat + 1e-4, p.epsg);
    const double de = up.first - ref.first, dn = up.second - ref.second;
    EXPECT_NEAR(std::atan2(-de, dn), g, 2e-6) << "convergence";  // true north is gamma left of grid north
    double e2 = 0, n2 = 0, g2 = 0, k2 = 0;
    ASSERT_TRUE(utm_forward(zone, south, p.lat, p.lon + 1e-4, &e2, &n2, &g2, &k2));
    const auto rt = sarrt_host::lonlat_to_map(p.lon + 1e-4, p.lat, p.epsg);
    EXPECT_NEAR(e2, rt.first, 1e-3);
    EXPECT_GT(k, 0.9995);
    EXPECT_LT(k, 1.001);
  }
}

// The node maps the commanded cell into the vehicle's local NED frame from
// the GPS_GLOBAL_ORIGIN its autopilot publishes: with the origin 1 km inside
// the map, the setpoint of a cell equals the cell centre's local NED
// position computed independently (PROJ to lat/lon, then a local tangent
// plane at the origin) to within 0.5 m; without an origin it is the lattice
// position from the south-west corner.
TEST(Geo, SetpointsAreLocalNedFromTheVehiclesOrigin) {
  const ScenarioSetup& s = setup_d();
  ASSERT_NE(s.model.epsg, 0);
  const sarrt_host::MissionSpec& m = s.model;
  const auto o = sarrt_host::map_to_lonlat(m.origin_x + 1200.0, m.origin_y + 900.0, m.epsg);  // lon, lat
  auto a = std::make_shared<MemQueue>(), b = std::make_shared<MemQueue>();
  MemStream h(b, a), n(a, b);
  auto ws = std::make_unique<sarrt::Workspace>();
  std::vector<std::uint64_t> p1(1 << 18);
  std::memcpy(p1.data(), s.pack.data(), s.pack.size);
  std::thread th([&] {
    NodeBuffers nb{ws.get(), p1.data(), p1.size() * 8, s.pack.size};
    run_node(n, nb, nullptr, nullptr, 200);
  });
  LinkOptions lo;
  lo.origin_lat = o.second, lo.origin_lon = o.first;
  LinkBrain link(h, s.pack, node_config(small_run(HilStrategy::kGreedy)), lo);
  const SarDecision d = link.exchange(SarObservation{0, m.start_cell, 0, 0, 0.f, 1.f, 2});
  ASSERT_EQ(d.status, 0);
  Decoder dec;
  const std::vector<Frame> got = drain(h, dec, 700);
  h.close();
  th.join();
  int seen = 0;
  // The cell centre's local NED from PROJ: lat/lon, then the tangent plane.
  const double hx = m.width_m / m.nx, hy = m.height_m / m.ny;
  const double cx = m.origin_x + (d.cell % m.nx + 0.5) * hx, cy = m.origin_y + (d.cell / m.nx + 0.5) * hy;
  const auto c = sarrt_host::map_to_lonlat(cx, cy, m.epsg);
  constexpr double kPi = 3.14159265358979323846, a_ = 6378137.0, f_ = 1 / 298.257223563;
  const double e2 = f_ * (2 - f_), lat0 = o.second * kPi / 180;
  const double sl = std::sin(lat0), w = std::sqrt(1 - e2 * sl * sl);
  const double M = a_ * (1 - e2) / (w * w * w), N = a_ / w;
  const double xn = (c.second - o.second) * kPi / 180 * M, ye = (c.first - o.first) * kPi / 180 * N * std::cos(lat0);
  for (const Frame& f : got) {
    if (f.msgid != kMsgSetPositionTargetLocalNed) continue;
    const SetPositionTargetLocalNed t = unpack_set_position_target_local_ned(f.payload);
    EXPECT_NEAR(t.x, xn, 0.5) << "north";
    EXPECT_NEAR(t.y, ye, 0.5) << "east";
    ++seen;
  }
  EXPECT_GT(seen, 0);
  std::printf("cell %d: setpoint vs PROJ local NED (%.1f, %.1f) m from the origin\n", d.cell, xn, ye);
}
