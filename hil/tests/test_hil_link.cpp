// The link: exactly-once observations under corruption, truncation,
// duplication, reordering and outages (node loop in a thread over an
// in-memory channel with fault injection), and identical decisions in
// process, through sar-node (a separate process over pipes) and through a
// faulty link, for the same seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <type_traits>
#include <vector>
#include <thread>

#include "harness.hpp"
#include "link.hpp"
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
      NodeBuffers nb{ws.get(), packbuf.data(), packbuf.size() * 8, pre};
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
