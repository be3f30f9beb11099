// The runtime API end to end on the demo mission's pack: init refuses bad
// packs and keeps its state, observe refuses bad input and changes nothing,
// the search loop allocates nothing, is deterministic, and its incremental
// posterior matches a from-scratch fit at the same theta.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>

#include "alloc_guard.hpp"
#include "sarrt/rt.hpp"
// Only for the tests of rt's internals (their names contain "Internal").
#include "../rt/src/workspace_internal.hpp"
#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace {

const sarrt_host::PackBytes& demo_pack() {
  static const sarrt_host::PackBytes pack =
      sarrt_host::build_pack(sarrt_host::parse_mission_file(SARRT_SOURCE_DIR "/data/missions/demo.toml"));
  return pack;
}

// Workspaces are large (MiB): keep them off the stack.
std::unique_ptr<sarrt::Workspace> new_workspace() { return std::make_unique<sarrt::Workspace>(); }

// Poisson/binomial counts from a fixed intensity of 300 persons/km² times
// exp(2 * building fraction) (a stand-in world; the HIL harness draws a
// real truth from the model).
struct World {
  std::mt19937_64 rng{7};
  sarrt::Observation visit(const sarrt::Workspace& ws, std::int32_t cell) {
    const double lam =
        sarrt::geometry(ws).cell_area_km2 * 300.0 * std::exp(2.0 * sarrt::pack_view(ws)->covariates[cell]);
    const int n = std::poisson_distribution<int>(lam)(rng);
    const int m = std::binomial_distribution<int>(n, 0.3)(rng);
    return sarrt::Observation{cell, double(n), double(m), 1.0};
  }
};

// Runs `steps` decisions; returns the chosen cells. All rt calls under a guard.
std::vector<std::int32_t> run_loop(sarrt::Workspace& ws, int steps, std::int64_t plan_iters) {
  World world;
  std::vector<std::int32_t> cells;
  cells.reserve(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    sarrt::Plan plan;
    sarrt::Status s;
    {
      sarrt_test::NoAllocGuard g;
      s = sarrt::plan(ws, sarrt::Budget{plan_iters, 0}, nullptr, &plan);
    }
    EXPECT_EQ(s, sarrt::Status::kOk);
    if (s != sarrt::Status::kOk) break;
    cells.push_back(plan.action.cell);
    if (plan.action.kind == sarrt::ActionKind::kFlyThrough) {
      EXPECT_EQ(sarrt::move_to(ws, plan.action.cell), sarrt::Status::kOk);
      continue;
    }
    const sarrt::Observation obs = world.visit(ws, plan.action.cell);
    sarrt::UpdateReport rep{};
    {
      sarrt_test::NoAllocGuard g;
      EXPECT_EQ(sarrt::observe(ws, obs), sarrt::Status::kOk) << "cell " << obs.cell << " n " << obs.detected;
      EXPECT_EQ(sarrt::update(ws, sarrt::Budget{20, 0}, nullptr, &rep), sarrt::Status::kOk);
    }
    EXPECT_NE(rep.outcome, sarrt::Outcome::kFailedKeptLast);
  }
  return cells;
}

}  // namespace

TEST(Runtime, InitOnDemoPack) {
  auto ws = new_workspace();
  const auto& pack = demo_pack();
  sarrt::Status s;
  {
    sarrt_test::NoAllocGuard g;
    s = sarrt::init(*ws, pack.data(), pack.size, sarrt::default_options());
  }
  ASSERT_EQ(s, sarrt::Status::kOk);
  const sarrt::Diagnostics d = sarrt::diagnostics(*ws);
  EXPECT_TRUE(d.initialized);
  EXPECT_EQ(d.n_cells, 280);
  EXPECT_EQ(sarrt::num_parts(*ws), 2);
  EXPECT_GT(d.remaining_expected, 0.0);
  EXPECT_EQ(d.workspace_bytes, sizeof(sarrt::Workspace));
  for (int c = 0; c < d.n_cells; ++c) {
    ASSERT_TRUE(std::isfinite(sarrt::belief(*ws)[c]));
    ASSERT_GT(sarrt::belief(*ws)[c], 0.0);
  }
}

TEST(Runtime, RefusesBadPackAndKeepsState) {
  auto ws = new_workspace();
  const auto& good = demo_pack();
  ASSERT_EQ(sarrt::init(*ws, good.data(), good.size, sarrt::default_options()), sarrt::Status::kOk);
  std::vector<double> mu_before(sarrt::belief(*ws), sarrt::belief(*ws) + sarrt::num_cells(*ws));

  // Corrupt an L row index, then fix the CRC: only the structural checks can catch it.
  sarrt_host::PackBytes bad = good;
  const auto* h = reinterpret_cast<const sarrt::PackHeader*>(bad.data());
  const auto* table = reinterpret_cast<const sarrt::SectionEntry*>(bad.bytes() + sizeof(sarrt::PackHeader));
  std::uint32_t li_off = 0;
  for (std::uint32_t k = 0; k < h->n_sections; ++k)
    if (table[k].id == static_cast<std::uint32_t>(sarrt::SectionId::kLi)) li_off = table[k].offset;
  ASSERT_NE(li_off, 0u);
  reinterpret_cast<std::uint16_t*>(bad.bytes() + li_off)[10] = 0;  // row 0 can never be below a diagonal
  reinterpret_cast<sarrt::PackHeader*>(bad.bytes())->crc32 = sarrt::crc32(bad.bytes() + 24, bad.size - 24);
  {
    sarrt_test::NoAllocGuard g;
    EXPECT_EQ(sarrt::init(*ws, bad.data(), bad.size, sarrt::default_options()), sarrt::Status::kCorruptPack);
    bad.bytes()[bad.size - 3] ^= 1;  // now the checksum too
    EXPECT_EQ(sarrt::init(*ws, bad.data(), bad.size, sarrt::default_options()), sarrt::Status::kBadChecksum);
    EXPECT_EQ(sarrt::init(*ws, bad.data(), 100, sarrt::default_options()), sarrt::Status::kCorruptPack);
  }
  EXPECT_TRUE(sarrt::is_initialized(*ws));
  EXPECT_EQ(sarrt::geometry(*ws).nx, 20);
  for (int c = 0; c < sarrt::num_cells(*ws); ++c) ASSERT_EQ(sarrt::belief(*ws)[c], mu_before[c]);
  // Still usable on the old pack.
  sarrt::Plan plan;
  EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{100, 0}, nullptr, &plan), sarrt::Status::kOk);
}

TEST(Runtime, RefusesPackOverCapacity) {
  sarrt_host::MissionSpec spec = sarrt_host::parse_mission_file(SARRT_SOURCE_DIR "/data/missions/demo.toml");
  // Writers refuse specs over capacity; a pack claiming more is refused by init.
  sarrt_host::PackBytes pack = sarrt_host::build_pack(spec);
  auto* mission = static_cast<sarrt::MissionInfo*>(nullptr);
  const auto* h = reinterpret_cast<const sarrt::PackHeader*>(pack.data());
  const auto* table = reinterpret_cast<const sarrt::SectionEntry*>(pack.bytes() + sizeof(sarrt::PackHeader));
  for (std::uint32_t k = 0; k < h->n_sections; ++k)
    if (table[k].id == static_cast<std::uint32_t>(sarrt::SectionId::kMission))
      mission = reinterpret_cast<sarrt::MissionInfo*>(pack.bytes() + table[k].offset);
  ASSERT_NE(mission, nullptr);
  mission->nx = static_cast<std::uint32_t>(sarrt::kMaxCells);  // nx*ny > kMaxCells
  reinterpret_cast<sarrt::PackHeader*>(pack.bytes())->crc32 = sarrt::crc32(pack.bytes() + 24, pack.size - 24);
  auto ws = new_workspace();
  std::memset(static_cast<void*>(ws.get()), 0, sizeof(sarrt::Workspace));
  EXPECT_EQ(sarrt::init(*ws, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kCapacity);
  EXPECT_FALSE(sarrt::is_initialized(*ws));
}

TEST(Runtime, RefusesBadObservationsAndChangesNothing) {
  auto ws = new_workspace();
  const auto& pack = demo_pack();
  ASSERT_EQ(sarrt::init(*ws, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  ASSERT_EQ(sarrt::observe(*ws, sarrt::Observation{3, 2, 1, 1.0}), sarrt::Status::kOk);
  auto copy = std::make_unique<sarrt::Workspace>();
  std::memcpy(static_cast<void*>(copy.get()), ws.get(), sizeof(sarrt::Workspace));
  const double nan = std::nan("");
  const struct {
    sarrt::Observation obs;
    sarrt::Status want;
  } cases[] = {
      {{-1, 1, 0, 1.0}, sarrt::Status::kOutOfRange},
      {{280, 1, 0, 1.0}, sarrt::Status::kOutOfRange},
      {{3, 1, 0, 1.0}, sarrt::Status::kAlreadyExplored},
      {{4, nan, 0, 1.0}, sarrt::Status::kInvalidArgument},
      {{4, 1, nan, 1.0}, sarrt::Status::kInvalidArgument},
      {{4, -1, 0, 1.0}, sarrt::Status::kInvalidArgument},
      {{4, 2.5, 0, 1.0}, sarrt::Status::kInvalidArgument},
      {{4, 2, 3, 1.0}, sarrt::Status::kInvalidArgument},
      {{4, 1e9, 0, 1.0}, sarrt::Status::kInvalidArgument},
      {{4, INFINITY, 0, 1.0}, sarrt::Status::kInvalidArgument},
      {{4, 1, 0, 0.0}, sarrt::Status::kInvalidArgument},
      {{4, 1, 0, 1.5}, sarrt::Status::kInvalidArgument},
      {{4, 1, 0, nan}, sarrt::Status::kInvalidArgument},
  };
  for (const auto& c : cases) {
    sarrt_test::NoAllocGuard g;
    EXPECT_EQ(sarrt::observe(*ws, c.obs), c.want) << "cell " << c.obs.cell << " n " << c.obs.detected;
  }
  EXPECT_EQ(sarrt::move_to(*ws, 280), sarrt::Status::kOutOfRange);
  EXPECT_EQ(std::memcmp(copy.get(), ws.get(), sizeof(sarrt::Workspace)), 0) << "a refused call changed the workspace";
  sarrt::UpdateReport rep{};
  EXPECT_EQ(sarrt::update(*ws, sarrt::Budget{0, 0}, nullptr, &rep), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(sarrt::update(*ws, sarrt::Budget{0, 5}, nullptr, &rep), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{10, 0}, nullptr, nullptr), sarrt::Status::kInvalidArgument);
}

TEST(Runtime, NotInitialized) {
  auto ws = new_workspace();
  std::memset(static_cast<void*>(ws.get()), 0, sizeof(sarrt::Workspace));
  sarrt::Plan plan;
  sarrt::UpdateReport rep{};
  EXPECT_EQ(sarrt::observe(*ws, sarrt::Observation{0, 0, 0, 1.0}), sarrt::Status::kNotInitialized);
  EXPECT_EQ(sarrt::update(*ws, sarrt::Budget{5, 0}, nullptr, &rep), sarrt::Status::kNotInitialized);
  EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{5, 0}, nullptr, &plan), sarrt::Status::kNotInitialized);
  EXPECT_FALSE(sarrt::diagnostics(*ws).initialized);
}

TEST(Runtime, SearchLoopIsDeterministicAndHeapFree) {
  const auto& pack = demo_pack();
  auto a = new_workspace(), b = new_workspace();
  ASSERT_EQ(sarrt::init(*a, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  ASSERT_EQ(sarrt::init(*b, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  const auto ca = run_loop(*a, 25, 3000);
  const auto cb = run_loop(*b, 25, 3000);
  EXPECT_EQ(ca, cb);
  for (int c = 0; c < sarrt::num_cells(*a); ++c) ASSERT_EQ(sarrt::belief(*a)[c], sarrt::belief(*b)[c]) << "cell " << c;
  for (int k = 0; k < 2; ++k) {
    double ta[2], tb[2];
    ASSERT_EQ(sarrt::theta(*a, k, ta), sarrt::Status::kOk);
    ASSERT_EQ(sarrt::theta(*b, k, tb), sarrt::Status::kOk);
    EXPECT_EQ(ta[0], tb[0]);
    EXPECT_EQ(ta[1], tb[1]);
  }
  const sarrt::Diagnostics d = sarrt::diagnostics(*a);
  EXPECT_EQ(d.n_pending, 0);
  EXPECT_GT(d.n_observed, 10);
}

TEST(Runtime, InternalIncrementalPosteriorMatchesFromScratchAtSameTheta) {
  const auto& pack = demo_pack();
  auto wsp = new_workspace();
  ASSERT_EQ(sarrt::init(*wsp, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  run_loop(*wsp, 30, 2000);
  sarrt::detail::WorkspaceImpl* ws = sarrt::detail::checked(*wsp);
  ASSERT_NE(ws, nullptr);
  auto fresh = std::make_unique<sarrt::PartPosterior>();
  for (int k = 0; k < ws->n_parts; ++k) {
    const sarrt::PartPosterior& inc = ws->post[k];
    sarrt::laplace_posterior_clear(ws->model[k], fresh.get());
    sarrt::LaplaceOptions lo = sarrt::laplace_fit_options(ws->model[k]);
    sarrt::LaplaceReport rep{};
    ASSERT_EQ(sarrt::laplace_at_theta(ws->model[k], ws->data[k], inc.theta, lo, ws->scratch.laplace, fresh.get(), &rep),
              sarrt::Status::kOk);
    double worst_m = 0, worst_v = 0;
    for (int c = 0; c < ws->pack.n_cells; ++c) {
      worst_m = std::fmax(worst_m, std::fabs(fresh->eta_mean[c] - inc.eta_mean[c]));
      worst_v = std::fmax(worst_v, std::fabs(fresh->eta_var[c] - inc.eta_var[c]) / fresh->eta_var[c]);
    }
    EXPECT_LT(worst_m, 1e-6) << "part " << k;
    EXPECT_LT(worst_v, 1e-6) << "part " << k;
    EXPECT_NEAR(fresh->log_ml, inc.log_ml, 1e-6 * std::fabs(fresh->log_ml) + 1e-8);
  }
}

TEST(Runtime, InternalSkipsInjuryPartWhenNobodyWasDetected) {
  const auto& pack = demo_pack();
  auto wsp = new_workspace();
  ASSERT_EQ(sarrt::init(*wsp, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  sarrt::detail::WorkspaceImpl* ws = sarrt::detail::checked(*wsp);
  ASSERT_NE(ws, nullptr);
  sarrt::UpdateReport rep{};
  const auto outcome1 = [&] {
    sarrt::Outcome o{};
    EXPECT_EQ(sarrt::last_outcome(*wsp, 1, &o), sarrt::Status::kOk);
    return o;
  };
  // Drive both parts to a converged update first.
  ASSERT_EQ(sarrt::observe(*wsp, sarrt::Observation{10, 3, 1, 1.0}), sarrt::Status::kOk);
  for (int r = 0; r < 30 && outcome1() != sarrt::Outcome::kConverged; ++r)
    ASSERT_EQ(sarrt::update(*wsp, sarrt::Budget{40, 0}, nullptr, &rep), sarrt::Status::kOk);
  ASSERT_EQ(outcome1(), sarrt::Outcome::kConverged);
  auto before = std::make_unique<sarrt::PartPosterior>(ws->post[1]);
  ASSERT_EQ(sarrt::observe(*wsp, sarrt::Observation{11, 0, 0, 1.0}), sarrt::Status::kOk);
  ASSERT_EQ(sarrt::update(*wsp, sarrt::Budget{40, 0}, nullptr, &rep), sarrt::Status::kOk);
  EXPECT_GT(rep.part[0].factorizations, 0);
  EXPECT_EQ(rep.part[1].factorizations, 0);
  EXPECT_EQ(std::memcmp(before.get(), &ws->post[1], sizeof(sarrt::PartPosterior)), 0);
  // ... and recomputing it with the zero-count cell included agrees.
  auto redo = std::make_unique<sarrt::PartPosterior>(ws->post[1]);
  sarrt::LaplaceReport lr{};
  ASSERT_EQ(sarrt::laplace_at_theta(ws->model[1], ws->data[1], redo->theta, sarrt::laplace_fit_options(ws->model[1]),
                                    ws->scratch.laplace, redo.get(), &lr),
            sarrt::Status::kOk);
  for (int c = 0; c < ws->pack.n_cells; ++c) {
    ASSERT_NEAR(redo->eta_mean[c], before->eta_mean[c], 1e-5);
    ASSERT_NEAR(redo->eta_var[c], before->eta_var[c], 1e-5 * before->eta_var[c]);
  }
  // A detection makes the injury part run again.
  ASSERT_EQ(sarrt::observe(*wsp, sarrt::Observation{12, 2, 0, 1.0}), sarrt::Status::kOk);
  ASSERT_EQ(sarrt::update(*wsp, sarrt::Budget{40, 0}, nullptr, &rep), sarrt::Status::kOk);
  EXPECT_GT(rep.part[1].factorizations, 0);
}
