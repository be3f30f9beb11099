// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The runtime API end to end on the demo mission's pack: init refuses bad
// packs and keeps its state, observe refuses bad input and changes nothing,
// the search loop allocates nothing, is deterministic, and its incremental
// posterior matches a from-scratch fit at the same theta.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <thread>

#include "alloc_guard.hpp"
#include "sarrt/rt.hpp"
#include "sarrt/version.h"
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
    ASSERT_EQ(sarrt::laplace_at_theta(ws->model[k], ws->data[k], inc.theta, lo, *ws->laplace, fresh.get(), &rep),
              sarrt::Status::kOk);
    double worst_m = 0, worst_v = 0;
    for (int c = 0; c < ws->pack.n_cells; ++c) {
      worst_m = std::fmax(worst_m, std::fabs(fresh->eta_mean[c] - inc.eta_mean[c]));
      worst_v = std::fmax(worst_v, std::fabs(fresh->eta_var[c] - inc.eta_var[c]) / fresh->eta_var[c]);
    }
    EXPECT_LT(worst_m, 1e-6) << "part " << k;
    // The update stops Newton at a decrement of 1e-3 SD and takes that last
    // step, so its mode is within O(1e-6) SD (laplace.hpp); Var(eta) moves
    // with W(mode) at first order: 1e-5 relative (1.2e-6 seen).
    EXPECT_LT(worst_v, 1e-5) << "part " << k;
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
                                    *ws->laplace, redo.get(), &lr),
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

// ---- init failure contract, options, garbage memory, relocation, accessors

namespace {

template <class T>
T* section_of(sarrt_host::PackBytes& pack, std::uint32_t id) {
  const auto* h = reinterpret_cast<const sarrt::PackHeader*>(pack.data());
  const auto* table = reinterpret_cast<const sarrt::SectionEntry*>(pack.bytes() + sizeof(sarrt::PackHeader));
  for (std::uint32_t k = 0; k < h->n_sections; ++k)
    if (table[k].id == id) return reinterpret_cast<T*>(pack.bytes() + table[k].offset);
  return nullptr;
}

void fix_crc(sarrt_host::PackBytes& pack) {
  reinterpret_cast<sarrt::PackHeader*>(pack.bytes())->crc32 = sarrt::crc32(pack.bytes() + 24, pack.size - 24);
}

sarrt::PartInfo* part_info(sarrt_host::PackBytes& pack, std::uint32_t part) {
  return section_of<sarrt::PartInfo>(pack, static_cast<std::uint32_t>(sarrt::SectionId::kPartInfo) + part);
}

// Everything a caller can see of the state, bit for bit.
struct Seen {
  std::vector<double> mu, m0, v0, m1, v1;
  double th[2][2] = {};
  sarrt::Diagnostics d{};
  bool operator==(const Seen& o) const {
    return mu == o.mu && m0 == o.m0 && v0 == o.v0 && m1 == o.m1 && v1 == o.v1 &&
           std::memcmp(th, o.th, sizeof th) == 0 && d.n_observed == o.d.n_observed && d.uav_cell == o.d.uav_cell &&
           d.n_pending == o.d.n_pending;
  }
};

Seen seen(const sarrt::Workspace& ws) {
  Seen s;
  const std::int32_t n = sarrt::num_cells(ws);
  const auto vec = [n](const double* p) { return p ? std::vector<double>(p, p + n) : std::vector<double>{}; };
  s.mu = vec(sarrt::belief(ws));
  s.m0 = vec(sarrt::eta_mean(ws, 0));
  s.v0 = vec(sarrt::eta_var(ws, 0));
  s.m1 = vec(sarrt::eta_mean(ws, 1));
  s.v1 = vec(sarrt::eta_var(ws, 1));
  for (int k = 0; k < sarrt::num_parts(ws); ++k) EXPECT_EQ(sarrt::theta(ws, k, s.th[k]), sarrt::Status::kOk);
  s.d = sarrt::diagnostics(ws);
  return s;
}

std::uint64_t fake_now(void* ctx) { return *static_cast<std::uint64_t*>(ctx); }

}  // namespace

TEST(Runtime, PackThatPassesValidationAlwaysInitializes) {
  const auto& good = demo_pack();
  auto ws = new_workspace();
  auto scratch = std::make_unique<sarrt::PackScratch>();
  const double extremes[] = {700.0, -700.0, 1e300, -1e300, 50.0, -50.0, 0.0};
  int validated = 0, tried = 0;
  const auto try_pack = [&](sarrt_host::PackBytes& p, const char* what, double v) {
    fix_crc(p);
    sarrt::PackView view{};
    const sarrt::Status vs = sarrt::validate_pack(p.data(), p.size, *scratch, &view);
    ++tried;
    if (vs != sarrt::Status::kOk) return;
    ++validated;
    EXPECT_EQ(sarrt::init(*ws, p.data(), p.size, sarrt::default_options()), sarrt::Status::kOk) << what << " = " << v;
    sarrt::Plan plan;
    EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{50, 0}, nullptr, &plan), sarrt::Status::kOk) << what << " = " << v;
  };
  for (std::uint32_t part = 0; part < 2; ++part) {
    for (double v : extremes) {
      sarrt_host::PackBytes p = good;
      part_info(p, part)->log_rho_init = v;
      try_pack(p, "log_rho_init", v);
      p = good;
      part_info(p, part)->log_sigma_init = v;
      try_pack(p, "log_sigma_init", v);
    }
    for (double v : {1e-200, 1e-4, 1e-3, 1e3, 5e3, 1e300}) {
      sarrt_host::PackBytes p = good;
      part_info(p, part)->rho0 = v;
      try_pack(p, "rho0", v);
      p = good;
      part_info(p, part)->sigma0 = v;
      try_pack(p, "sigma0", v);
      p = good;
      section_of<sarrt::FixedEffect>(p, static_cast<std::uint32_t>(sarrt::SectionId::kFixed) + part)->prior_sd = v;
      try_pack(p, "prior_sd", v);
    }
  }
  // p_rho <= 0 switches the PC prior off, so sigma0 and p_sigma are not
  // checked and must not be used: an l2 = -log(p_sigma) / sigma0 that
  // overflows made init fail (fuzz_pack_nocrc, repro/pc_prior_off_tiny_sigma0.sarpack).
  for (std::uint32_t part = 0; part < 2; ++part)
    for (double p_rho : {0.0, -4.5e-187, -1.0})
      for (double sigma0 : {7.6e-322, 1e-308, -1.0, 1e300})
        for (double p_sigma : {0.05, 1e-300, 0.5}) {
          sarrt_host::PackBytes p = good;
          part_info(p, part)->p_rho = p_rho;
          part_info(p, part)->sigma0 = sigma0;
          part_info(p, part)->p_sigma = p_sigma;
          try_pack(p, "sigma0 (p_rho <= 0)", sigma0);
        }
  EXPECT_GT(validated, tried / 3);
  // The case of issue 9: log_rho_init = 700 made init fail with kNoProgress.
  sarrt_host::PackBytes p = good;
  part_info(p, 0)->log_rho_init = 700.0;
  fix_crc(p);
  EXPECT_EQ(sarrt::init(*ws, p.data(), p.size, sarrt::default_options()), sarrt::Status::kOk);
  // A prior SD of 1e-200 (an infinite prior precision) is refused by validation.
  p = good;
  section_of<sarrt::FixedEffect>(p, static_cast<std::uint32_t>(sarrt::SectionId::kFixed))->prior_sd = 1e-200;
  fix_crc(p);
  EXPECT_EQ(sarrt::init(*ws, p.data(), p.size, sarrt::default_options()), sarrt::Status::kCorruptPack);
}

TEST(Runtime, FailedInitOfSecondPackLeavesFirstMissionUsable) {
  const auto& good = demo_pack();
  auto a = new_workspace(), b = new_workspace();
  ASSERT_EQ(sarrt::init(*a, good.data(), good.size, sarrt::default_options()), sarrt::Status::kOk);
  ASSERT_EQ(sarrt::init(*b, good.data(), good.size, sarrt::default_options()), sarrt::Status::kOk);
  const auto ca = run_loop(*a, 12, 1000);
  const auto cb = run_loop(*b, 12, 1000);
  ASSERT_EQ(ca, cb);

  sarrt_host::PackBytes crc = good;
  crc.bytes()[crc.size / 2] ^= 4;
  sarrt_host::PackBytes corrupt = good;
  part_info(corrupt, 0)->n_latent += 1;
  fix_crc(corrupt);
  sarrt_host::PackBytes cap = good;
  section_of<sarrt::MissionInfo>(cap, static_cast<std::uint32_t>(sarrt::SectionId::kMission))->nx =
      static_cast<std::uint32_t>(sarrt::kMaxCells);
  fix_crc(cap);
  sarrt::Options inf_opt = sarrt::default_options();
  inf_opt.planner.exploration = INFINITY;
  const sarrt::Options o = sarrt::default_options();
  EXPECT_EQ(sarrt::init(*a, crc.data(), crc.size, o), sarrt::Status::kBadChecksum);
  EXPECT_EQ(sarrt::init(*a, corrupt.data(), corrupt.size, o), sarrt::Status::kCorruptPack);
  EXPECT_EQ(sarrt::init(*a, cap.data(), cap.size, o), sarrt::Status::kCapacity);
  EXPECT_EQ(sarrt::init(*a, good.data(), good.size, inf_opt), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(sarrt::init(*a, nullptr, good.size, o), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(sarrt::init(*a, static_cast<const unsigned char*>(good.data()) + 8, good.size - 8, o), sarrt::Status::kBadMagic);
  EXPECT_EQ(sarrt::init_checked(*a, sizeof(sarrt::Workspace) - 8, sarrt::kProfileTag, good.data(), good.size, o),
            sarrt::Status::kLayoutMismatch);
  EXPECT_EQ(sarrt::init_checked(*a, sizeof(sarrt::Workspace), sarrt::kProfileTag ^ 3u, good.data(), good.size, o),
            sarrt::Status::kLayoutMismatch);
  // Everything the caller can see is as before, and the mission goes on
  // exactly as on the twin that never saw the failed calls.
  EXPECT_TRUE(seen(*a) == seen(*b));
  EXPECT_EQ(run_loop(*a, 12, 1000), run_loop(*b, 12, 1000));
  EXPECT_TRUE(seen(*a) == seen(*b));
}

TEST(Runtime, InternalFailedInitLeavesStateBytesUnchanged) {
  const auto& good = demo_pack();
  auto ws = new_workspace();
  ASSERT_EQ(sarrt::init(*ws, good.data(), good.size, sarrt::default_options()), sarrt::Status::kOk);
  run_loop(*ws, 6, 500);
  // The state is every byte before the scratch (which carries nothing between calls).
  constexpr std::size_t kState = sarrt::detail::piece_offset(static_cast<std::int32_t>(sarrt::Piece::kScratch));
  std::vector<unsigned char> before(kState);
  std::memcpy(before.data(), ws.get(), kState);
  sarrt_host::PackBytes bad = good;
  part_info(bad, 1)->likelihood = 0;
  fix_crc(bad);
  EXPECT_EQ(sarrt::init(*ws, bad.data(), bad.size, sarrt::default_options()), sarrt::Status::kCorruptPack);
  sarrt::Options o = sarrt::default_options();
  o.planner.horizon = sarrt::kMaxHorizon + 1;
  EXPECT_EQ(sarrt::init(*ws, good.data(), good.size, o), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(std::memcmp(before.data(), ws.get(), kState), 0);
}

TEST(Runtime, OptionsRefusedAtInitWithThePlannersRules) {
  const auto& pack = demo_pack();
  auto ws = new_workspace();
  std::memset(static_cast<void*>(ws.get()), 0xFF, sizeof(sarrt::Workspace));
  const auto bad = [](auto edit) {
    sarrt::Options o = sarrt::default_options();
    edit(o);
    return o;
  };
  const sarrt::Options cases[] = {
      bad([](sarrt::Options& o) { o.planner.exploration = INFINITY; }),
      bad([](sarrt::Options& o) { o.planner.exploration = std::nan(""); }),
      bad([](sarrt::Options& o) { o.planner.exploration = -1.0; }),
      bad([](sarrt::Options& o) { o.planner.horizon = 0; }),
      bad([](sarrt::Options& o) { o.planner.horizon = sarrt::kMaxHorizon + 1; }),
      bad([](sarrt::Options& o) { o.planner.rollout_random = 2.0; }),
      bad([](sarrt::Options& o) { o.planner.expand_visits = 0; }),
      bad([](sarrt::Options& o) { o.planner.num_jumps = sarrt::kMaxJumps + 1; }),
      bad([](sarrt::Options& o) { o.strategy = static_cast<sarrt::Strategy>(7); }),
      bad([](sarrt::Options& o) { o.max_eb_steps = -1; }),
      bad([](sarrt::Options& o) {
        o.strategy = sarrt::Strategy::kGreedy;
        o.planner.exploration = INFINITY;
      }),
  };
  for (const sarrt::Options& o : cases) {
    EXPECT_EQ(sarrt::init(*ws, pack.data(), pack.size, o), sarrt::Status::kInvalidArgument);
    EXPECT_FALSE(sarrt::is_initialized(*ws));
  }
  // Options init accepts never make plan fail; one budget rule for all strategies.
  for (int st = 0; st < 4; ++st) {
    sarrt::Options o = sarrt::default_options();
    o.strategy = static_cast<sarrt::Strategy>(st);
    ASSERT_EQ(sarrt::init(*ws, pack.data(), pack.size, o), sarrt::Status::kOk) << st;
    sarrt::Plan plan;
    EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{0, 0}, nullptr, &plan), sarrt::Status::kInvalidArgument) << st;
    EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{0, 5}, nullptr, &plan), sarrt::Status::kInvalidArgument) << st;
    std::uint64_t now = 1000;
    const sarrt::Clock clock{fake_now, &now};
    ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{0, 10}, &clock, &plan), sarrt::Status::kOk) << st;  // deadline passed
    EXPECT_TRUE(plan.action.cell >= 0 && plan.action.cell < sarrt::num_cells(*ws));
    EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{30, 0}, nullptr, &plan), sarrt::Status::kOk) << st;
  }
}

TEST(Runtime, GarbageMemoryIsNotInitialized) {
  const auto& good = demo_pack();
  sarrt_host::PackBytes bad = good;
  bad.bytes()[bad.size - 1] ^= 1;
  auto ws = new_workspace();
  for (int fill : {0x00, 0x01, 0x7F, 0xFF}) {
    for (int after_failed_init = 0; after_failed_init < 2; ++after_failed_init) {
      std::memset(static_cast<void*>(ws.get()), fill, sizeof(sarrt::Workspace));
      if (after_failed_init)
        ASSERT_EQ(sarrt::init(*ws, bad.data(), bad.size, sarrt::default_options()), sarrt::Status::kBadChecksum);
      SCOPED_TRACE(fill);
      sarrt::Plan plan;
      sarrt::UpdateReport rep{};
      double th[2] = {7, 7};
      sarrt::Outcome out = sarrt::Outcome::kDeadline;
      EXPECT_FALSE(sarrt::is_initialized(*ws));
      EXPECT_EQ(sarrt::observe(*ws, sarrt::Observation{0, 0, 0, 1.0}), sarrt::Status::kNotInitialized);
      EXPECT_EQ(sarrt::move_to(*ws, 0), sarrt::Status::kNotInitialized);
      EXPECT_EQ(sarrt::update(*ws, sarrt::Budget{5, 0}, nullptr, &rep), sarrt::Status::kNotInitialized);
      EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{5, 0}, nullptr, &plan), sarrt::Status::kNotInitialized);
      EXPECT_EQ(sarrt::theta(*ws, 0, th), sarrt::Status::kNotInitialized);
      EXPECT_EQ(th[0], 7.0);
      EXPECT_EQ(sarrt::last_outcome(*ws, 0, &out), sarrt::Status::kNotInitialized);
      EXPECT_EQ(out, sarrt::Outcome::kDeadline);
      EXPECT_EQ(sarrt::num_cells(*ws), -1);
      EXPECT_EQ(sarrt::num_parts(*ws), 0);
      EXPECT_EQ(sarrt::uav_cell(*ws), -1);
      EXPECT_EQ(sarrt::belief(*ws), nullptr);
      EXPECT_EQ(sarrt::eta_mean(*ws, 0), nullptr);
      EXPECT_EQ(sarrt::pack_view(*ws), nullptr);
      EXPECT_FALSE(sarrt::explored(*ws, 0));
      EXPECT_TRUE(std::isnan(sarrt::eta_sd(*ws, 0, 0)));
      EXPECT_TRUE(std::isnan(sarrt::remaining_expected(*ws)));
      EXPECT_EQ(sarrt::geometry(*ws).nx, 0);
      EXPECT_FALSE(sarrt::diagnostics(*ws).initialized);
    }
  }
}

TEST(Runtime, RelocatedWorkspaceContinuesIdentically) {
  const auto& pack = demo_pack();
  auto a = new_workspace(), twin = new_workspace();
  ASSERT_EQ(sarrt::init(*a, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  ASSERT_EQ(sarrt::init(*twin, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  run_loop(*a, 8, 800);
  run_loop(*twin, 8, 800);
  auto moved = new_workspace();
  *moved = *a;  // plain assignment: a byte copy
  std::memset(static_cast<void*>(a.get()), 0xA5, sizeof(sarrt::Workspace));  // the old place is gone
  EXPECT_EQ(run_loop(*moved, 10, 800), run_loop(*twin, 10, 800));
  EXPECT_TRUE(seen(*moved) == seen(*twin));
}

TEST(Runtime, AccessorsAgreeWithTheStateAlongAMission) {
  const auto& pack = demo_pack();
  auto ws = new_workspace();
  ASSERT_EQ(sarrt::init(*ws, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  auto scratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView view{};
  ASSERT_EQ(sarrt::validate_pack(pack.data(), pack.size, *scratch, &view), sarrt::Status::kOk);
  const sarrt::Geometry g = sarrt::geometry(*ws);
  EXPECT_EQ(g.nx, static_cast<std::int32_t>(view.mission->nx));
  EXPECT_EQ(g.ny, static_cast<std::int32_t>(view.mission->ny));
  EXPECT_EQ(g.hx, view.mission->hx);
  EXPECT_EQ(g.origin_x, view.mission->origin_x);
  EXPECT_EQ(g.origin_y, view.mission->origin_y);
  EXPECT_EQ(g.epsg, view.mission->epsg);
  EXPECT_EQ(g.start_cell, static_cast<std::int32_t>(view.mission->start_cell));
  EXPECT_EQ(g.cell_area_km2, view.mission->hx * view.mission->hy * 1e-6);
  EXPECT_EQ(sarrt::pack_view(*ws)->mission, view.mission);
  std::vector<int> visited(static_cast<std::size_t>(g.nx * g.ny), 0);
  World world;
  for (int step = 0; step < 15; ++step) {
    sarrt::Plan plan;
    ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{500, 0}, nullptr, &plan), sarrt::Status::kOk);
    if (plan.action.kind == sarrt::ActionKind::kFlyThrough) {
      ASSERT_EQ(sarrt::move_to(*ws, plan.action.cell), sarrt::Status::kOk);
    } else {
      ASSERT_EQ(sarrt::observe(*ws, world.visit(*ws, plan.action.cell)), sarrt::Status::kOk);
      visited[static_cast<std::size_t>(plan.action.cell)] = 1;
      sarrt::UpdateReport rep{};
      ASSERT_EQ(sarrt::update(*ws, sarrt::Budget{20, 0}, nullptr, &rep), sarrt::Status::kOk);
      for (int k = 0; k < 2; ++k) {
        sarrt::Outcome o{};
        ASSERT_EQ(sarrt::last_outcome(*ws, k, &o), sarrt::Status::kOk);
        EXPECT_EQ(o, rep.part[k].outcome);
      }
    }
    EXPECT_EQ(sarrt::uav_cell(*ws), plan.action.cell);
    const sarrt::Diagnostics d = sarrt::diagnostics(*ws);
    double r = 0.0;
    for (int c = 0; c < g.nx * g.ny; ++c) {
      r += sarrt::belief(*ws)[c];
      ASSERT_EQ(sarrt::explored(*ws, c), visited[static_cast<std::size_t>(c)] != 0) << c;
      if (visited[static_cast<std::size_t>(c)]) ASSERT_EQ(sarrt::belief(*ws)[c], 0.0);
      for (int k = 0; k < 2; ++k) {
        ASSERT_EQ(sarrt::eta_mean(*ws, k, c), sarrt::eta_mean(*ws, k)[c]);
        ASSERT_EQ(sarrt::eta_sd(*ws, k, c), std::sqrt(sarrt::eta_var(*ws, k)[c]));
      }
    }
    EXPECT_EQ(sarrt::remaining_expected(*ws), r);
    EXPECT_EQ(d.remaining_expected, r);
    for (int k = 0; k < 2; ++k) {
      double th[2];
      ASSERT_EQ(sarrt::theta(*ws, k, th), sarrt::Status::kOk);
      EXPECT_EQ(th[0], d.theta[k][0]);
      EXPECT_EQ(th[1], d.theta[k][1]);
      EXPECT_EQ(sarrt::log_ml(*ws, k), d.log_ml[k]);
    }
  }
  // Bad part or cell: the "none" values.
  double th[2] = {3, 3};
  EXPECT_EQ(sarrt::theta(*ws, 2, th), sarrt::Status::kOutOfRange);
  EXPECT_EQ(sarrt::theta(*ws, 0, nullptr), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(th[0], 3.0);
  EXPECT_EQ(sarrt::eta_mean(*ws, 2), nullptr);
  EXPECT_EQ(sarrt::eta_var(*ws, -1), nullptr);
  EXPECT_TRUE(std::isnan(sarrt::eta_mean(*ws, 0, g.nx * g.ny)));
  EXPECT_TRUE(std::isnan(sarrt::eta_sd(*ws, 0, -1)));
  EXPECT_TRUE(std::isnan(sarrt::log_ml(*ws, 2)));
  EXPECT_FALSE(sarrt::explored(*ws, g.nx * g.ny));
}

TEST(Runtime, DistinctWorkspacesRunConcurrently) {
  const auto& pack = demo_pack();
  constexpr int kThreads = 2;
  std::unique_ptr<sarrt::Workspace> par[kThreads], seq = new_workspace();
  std::vector<std::int32_t> cells[kThreads];
  const auto mission = [&](sarrt::Workspace& ws, std::vector<std::int32_t>& out) {
    if (sarrt::init(ws, pack.data(), pack.size, sarrt::default_options()) != sarrt::Status::kOk) return;
    std::mt19937_64 rng(3);
    for (int step = 0; step < 12; ++step) {
      sarrt::Plan plan;
      if (sarrt::plan(ws, sarrt::Budget{800, 0}, nullptr, &plan) != sarrt::Status::kOk) return;
      out.push_back(plan.action.cell);
      if (sarrt::observe(ws, sarrt::Observation{plan.action.cell, double(rng() % 3), 0, 1.0}) != sarrt::Status::kOk)
        (void)sarrt::move_to(ws, plan.action.cell);
      sarrt::UpdateReport rep{};
      (void)sarrt::update(ws, sarrt::Budget{10, 0}, nullptr, &rep);
    }
  };
  std::vector<std::int32_t> want;
  mission(*seq, want);
  ASSERT_EQ(want.size(), 12u);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    par[t] = new_workspace();
    threads.emplace_back([&, t] { mission(*par[t], cells[t]); });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(cells[t], want) << "thread " << t;
    EXPECT_TRUE(seen(*par[t]) == seen(*seq));
  }
}

// sar-precompute --profile: the paper's 50 x 33 mission fits both profiles;
// a 50 x 38 lattice (1900 cells, the case of issue 9) does not fit cortex_m7
// and the reason names the capacity.
TEST(Runtime, ProfileFitNamesTheExceededCapacity) {
  sarrt_host::MissionSpec s = sarrt_host::parse_mission_file(SARRT_SOURCE_DIR "/data/missions/demo.toml");
  EXPECT_TRUE(sarrt_host::profile_misfit(demo_pack(), sarrt::kCortexM7Capacity).empty());
  EXPECT_TRUE(sarrt_host::profile_misfit(demo_pack(), sarrt::kHostCapacity).empty());
  s.nx = 50;
  s.ny = 38;
  s.width_m = 50 * 80.0;
  s.height_m = 38 * 80.0;
  const std::size_t N = 50 * 38;
  for (auto& c : s.cov) c.assign(N, 0.1);
  for (auto& t : s.terrain)
    if (!t.empty()) t.assign(N, 0.2);
  const sarrt_host::PackBytes big = sarrt_host::build_pack(s);
  const std::vector<std::string> why = sarrt_host::profile_misfit(big, sarrt::kCortexM7Capacity);
  ASSERT_FALSE(why.empty());
  EXPECT_EQ(why[0], "cells 1900 > 1650 (SARRT_MAX_CELLS)");
  bool nnz = false;
  for (const auto& w : why) nnz = nnz || w.find("nnz(L)") != std::string::npos;
  EXPECT_TRUE(nnz);
  EXPECT_TRUE(sarrt_host::profile_misfit(big, sarrt::kHostCapacity).empty());
}

// The capacity pieces are capacity.h's macros, and a Workspace is exactly
// the pieces one after the other (the factor values in one segment).
TEST(Runtime, CapacityPiecesAreTheMacrosAndCoverTheWorkspace) {
  sarrt::PieceSize p[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements(nullptr, 0, p), sarrt::Status::kOk);
  const std::size_t macro[sarrt::kNumPieces] = {SARRT_PIECE_STATE_BYTES_HOST,       SARRT_PIECE_PART_DATA_BYTES_HOST,
                                                SARRT_PIECE_POSTERIORS_BYTES_HOST,  SARRT_PIECE_BELIEF_BYTES_HOST,
                                                SARRT_PIECE_SCRATCH_BYTES_HOST,     SARRT_PIECE_FACTOR_SEG0_BYTES_HOST,
                                                SARRT_PIECE_FACTOR_SEG1_BYTES_HOST};
  for (int k = 0; k < sarrt::kNumPieces; ++k) {
    EXPECT_EQ(p[k].bytes, macro[k]) << sarrt::piece_name(static_cast<sarrt::Piece>(k));
    EXPECT_EQ(p[k].align, std::size_t{SARRT_PIECE_ALIGN});
    EXPECT_EQ(p[k].bytes % SARRT_PIECE_ALIGN, 0u);
  }
  sarrt::PieceSize w[sarrt::kNumPieces];
  sarrt::workspace_pieces(w);
  for (int k = 0; k < sarrt::kNumPieces; ++k) EXPECT_EQ(w[k].bytes, p[k].bytes);
  std::size_t sum = 0;
  for (int k = 0; k < 5; ++k) sum += p[k].bytes;
  const std::size_t values = (sarrt::kMaxLatent + sarrt::kMaxNnzL) * sizeof(double);
  EXPECT_EQ(sum + std::max(values, sizeof(sarrt::PlannerState)), sizeof(sarrt::Workspace));
  EXPECT_EQ(sizeof(sarrt::Workspace), std::size_t{SARRT_WORKSPACE_SIZE_HOST});
  EXPECT_GE(p[5].bytes + p[6].bytes, values);
  EXPECT_STREQ(sarrt::piece_name(sarrt::Piece::kFactorSeg1), "factor values 1");
}

// The pack writer records the API version it was built with (sarrt/version.h).
TEST(Runtime, PackRecordsTheWriterVersion) {
  const auto* h = static_cast<const sarrt::PackHeader*>(demo_pack().data());
  EXPECT_EQ(h->version, sarrt::kPackVersion);
  EXPECT_EQ(h->writer_version, static_cast<std::uint32_t>(SARRT_VERSION_NUMBER));
}

// ---------------------------------------------------------------- Memory

namespace {

// One region per piece, each in its own heap block, filled with a pattern.
struct Regions {
  std::vector<std::unique_ptr<std::uint64_t[]>> block;
  sarrt::Memory mem{};
  explicit Regions(const sarrt::PieceSize* need, unsigned char fill = 0x5A) {
    for (int k = 0; k < sarrt::kNumPieces; ++k) {
      const std::size_t words = need[k].bytes / 8 + 1;
      block.emplace_back(new std::uint64_t[words]);
      std::memset(block.back().get(), fill, words * 8);
      mem.piece[k] = sarrt::Region{need[k].bytes ? block.back().get() : nullptr, need[k].bytes};
    }
  }
  std::vector<unsigned char> bytes(sarrt::Piece p) const {
    const auto& r = mem.piece[static_cast<int>(p)];
    const auto* b = static_cast<const unsigned char*>(r.base);
    return b ? std::vector<unsigned char>(b, b + r.bytes) : std::vector<unsigned char>{};
  }
};

sarrt::PieceSize need_of(const sarrt_host::PackBytes& pack, sarrt::Piece p) {
  sarrt::PieceSize n[sarrt::kNumPieces];
  EXPECT_EQ(sarrt::memory_requirements(pack.data(), pack.size, n), sarrt::Status::kOk);
  return n[static_cast<int>(p)];
}

}  // namespace

// A mission in caller-provided regions runs exactly as in one Workspace,
// whatever the split of the factor values (segment 0 from the diagonal
// alone to every value), along a whole mission.
TEST(Memory, RegionsRunTheMissionBitForBitForEverySplit) {
  const auto& pack = demo_pack();
  auto ref = new_workspace();
  ASSERT_EQ(sarrt::init(*ref, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  const std::vector<std::int32_t> ref_cells = run_loop(*ref, 14, 600);
  const Seen ref_seen = seen(*ref);
  auto pv = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView view{};
  ASSERT_EQ(sarrt::validate_pack(pack.data(), pack.size, *pv, &view), sarrt::Status::kOk);
  const std::int32_t n0 = view.part[0].n, n1 = view.part[1].n;
  const std::size_t all = static_cast<std::size_t>(std::max(n0 + view.part[0].nnz_l, n1 + view.part[1].nnz_l)) * 8;
  const std::size_t diag = static_cast<std::size_t>(std::max(n0, n1)) * 8;
  int splits = 0;
  for (std::size_t seg0 : {diag, diag + 8, all / 3, all / 2 + 8, all - 8, all, std::size_t{SARRT_PIECE_FACTOR_SEG0_BYTES_HOST}}) {
    SCOPED_TRACE(seg0);
    sarrt::PieceSize need[sarrt::kNumPieces];
    ASSERT_EQ(sarrt::memory_requirements_split(pack.data(), pack.size, seg0, need), sarrt::Status::kOk);
    if (seg0 < all) {
      EXPECT_GT(need[6].bytes, 0u);
      ++splits;
    }
    Regions r(need);
    sarrt::Workspace* ws = nullptr;
    ASSERT_EQ(sarrt::init(r.mem, pack.data(), pack.size, sarrt::default_options(), &ws), sarrt::Status::kOk);
    ASSERT_EQ(static_cast<void*>(ws), r.mem.piece[0].base);
    EXPECT_EQ(run_loop(*ws, 14, 600), ref_cells);
    EXPECT_TRUE(seen(*ws) == ref_seen);
  }
  EXPECT_GE(splits, 5);
}

// memory_requirements(pack) is enough and every byte of it is needed: a
// region one step (8 bytes) smaller is refused, and so is every other bad
// region (null, misaligned, overlapping), with nothing written.
TEST(Memory, RequirementsAreExactAndBadRegionsAreRefused) {
  const auto& pack = demo_pack();
  sarrt::PieceSize need[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements(pack.data(), pack.size, need), sarrt::Status::kOk);
  sarrt::PieceSize cap[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements(nullptr, 0, cap), sarrt::Status::kOk);
  for (int k = 0; k < sarrt::kNumPieces; ++k) EXPECT_LE(need[k].bytes, cap[k].bytes) << k;
  EXPECT_LT(need[3].bytes, cap[3].bytes);  // the demo lattice is smaller than the capacity
  {
    Regions r(need);
    sarrt::Workspace* ws = nullptr;
    EXPECT_EQ(sarrt::init(r.mem, pack.data(), pack.size, sarrt::default_options(), &ws), sarrt::Status::kOk);
    EXPECT_TRUE(sarrt::is_initialized(*ws));
  }
  const sarrt::Options o = sarrt::default_options();
  Regions r(need, 0x3C);
  std::vector<std::vector<unsigned char>> before;
  for (int k = 0; k < 5; ++k) before.push_back(r.bytes(static_cast<sarrt::Piece>(k)));
  sarrt::Workspace* ws = nullptr;
  const auto refuse = [&](sarrt::Memory m) {
    EXPECT_EQ(sarrt::init(m, pack.data(), pack.size, o, &ws), sarrt::Status::kInvalidArgument);
  };
  for (int k = 0; k < sarrt::kNumPieces; ++k) {
    SCOPED_TRACE(sarrt::piece_name(static_cast<sarrt::Piece>(k)));
    if (need[k].bytes == 0) continue;
    sarrt::Memory m = r.mem;
    m.piece[k].bytes -= 8;
    refuse(m);
    m = r.mem;
    m.piece[k].base = nullptr;
    refuse(m);
    m = r.mem;
    m.piece[k].base = static_cast<unsigned char*>(m.piece[k].base) + 4;
    refuse(m);
    m = r.mem;
    const int other = k == 0 ? 1 : 0;  // overlapping another piece by 8 bytes
    m.piece[k].base = static_cast<unsigned char*>(m.piece[other].base) + m.piece[other].bytes - 8;
    refuse(m);
  }
  EXPECT_EQ(sarrt::init(r.mem, pack.data(), pack.size, o, nullptr), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(sarrt::init_checked(r.mem, sarrt::kProfileTag ^ 3u, pack.data(), pack.size, o, &ws),
            sarrt::Status::kLayoutMismatch);
  EXPECT_EQ(ws, nullptr);
  // The refused calls wrote nothing (the scratch pieces included: the
  // regions are checked before validation, and the sizes needing the pack
  // fail after validation, which writes only the planner's segment).
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(r.bytes(static_cast<sarrt::Piece>(k)) == before[static_cast<std::size_t>(k)]) << k;
  sarrt::PieceSize bad[sarrt::kNumPieces];
  EXPECT_EQ(sarrt::memory_requirements(pack.data(), pack.size, nullptr), sarrt::Status::kInvalidArgument);
  sarrt_host::PackBytes crc = pack;
  crc.bytes()[crc.size / 2] ^= 4;
  EXPECT_EQ(sarrt::memory_requirements(crc.data(), crc.size, bad), sarrt::Status::kBadChecksum);
  EXPECT_EQ(sarrt::memory_requirements_split(pack.data(), pack.size, 8, bad), sarrt::Status::kInvalidArgument);
}

// A failed init in the regions of a running mission (bad regions, a bad
// pack, bad options) leaves that mission usable bit for bit: its state
// pieces are unchanged and it goes on exactly as a twin that never saw the
// failed calls.
TEST(Memory, FailedInitLeavesThePreviousMissionBitForBit) {
  const auto& pack = demo_pack();
  sarrt::PieceSize need[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements(pack.data(), pack.size, need), sarrt::Status::kOk);
  Regions r(need), twin_r(need);
  sarrt::Workspace *ws = nullptr, *twin = nullptr;
  ASSERT_EQ(sarrt::init(r.mem, pack.data(), pack.size, sarrt::default_options(), &ws), sarrt::Status::kOk);
  ASSERT_EQ(sarrt::init(twin_r.mem, pack.data(), pack.size, sarrt::default_options(), &twin), sarrt::Status::kOk);
  run_loop(*ws, 7, 500);
  run_loop(*twin, 7, 500);
  std::vector<std::vector<unsigned char>> before;
  for (int k = 0; k < 4; ++k) before.push_back(r.bytes(static_cast<sarrt::Piece>(k)));
  sarrt::Workspace* out = ws;
  sarrt::Memory small = r.mem;
  small.piece[3].bytes -= 8;
  EXPECT_EQ(sarrt::init(small, pack.data(), pack.size, sarrt::default_options(), &out), sarrt::Status::kInvalidArgument);
  sarrt::Memory overlap = r.mem;
  overlap.piece[4].base = r.mem.piece[2].base;
  EXPECT_EQ(sarrt::init(overlap, pack.data(), pack.size, sarrt::default_options(), &out), sarrt::Status::kInvalidArgument);
  sarrt_host::PackBytes bad = pack;
  part_info(bad, 1)->likelihood = 0;
  fix_crc(bad);
  EXPECT_EQ(sarrt::init(r.mem, bad.data(), bad.size, sarrt::default_options(), &out), sarrt::Status::kCorruptPack);
  sarrt::Options o = sarrt::default_options();
  o.planner.horizon = 0;
  EXPECT_EQ(sarrt::init(r.mem, pack.data(), pack.size, o, &out), sarrt::Status::kInvalidArgument);
  EXPECT_EQ(out, ws);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(r.bytes(static_cast<sarrt::Piece>(k)) == before[static_cast<std::size_t>(k)]) << k;
  EXPECT_TRUE(seen(*ws) == seen(*twin));
  EXPECT_EQ(run_loop(*ws, 9, 500), run_loop(*twin, 9, 500));
  EXPECT_TRUE(seen(*ws) == seen(*twin));
}

// The relocation rule of rt.hpp: the pieces of a Memory must not move; a
// state piece copied elsewhere is not initialized (every call refuses, no
// stale pointer is followed), while at its place it goes on.
TEST(Memory, MovedStatePieceIsNotInitialized) {
  const auto& pack = demo_pack();
  sarrt::PieceSize need[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements(pack.data(), pack.size, need), sarrt::Status::kOk);
  Regions r(need);
  sarrt::Workspace* ws = nullptr;
  ASSERT_EQ(sarrt::init(r.mem, pack.data(), pack.size, sarrt::default_options(), &ws), sarrt::Status::kOk);
  run_loop(*ws, 4, 300);
  std::unique_ptr<std::uint64_t[]> copy(new std::uint64_t[need[0].bytes / 8]);
  std::memcpy(copy.get(), r.mem.piece[0].base, need[0].bytes);
  auto& moved = *reinterpret_cast<sarrt::Workspace*>(copy.get());
  EXPECT_FALSE(sarrt::is_initialized(moved));
  sarrt::Plan plan;
  EXPECT_EQ(sarrt::plan(moved, sarrt::Budget{10, 0}, nullptr, &plan), sarrt::Status::kNotInitialized);
  EXPECT_EQ(sarrt::belief(moved), nullptr);
  EXPECT_TRUE(sarrt::is_initialized(*ws));
  EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{10, 0}, nullptr, &plan), sarrt::Status::kOk);
}

// A self-contained Workspace and Memory regions hold the same mission; a
// Workspace is also a valid set of regions' worth of bytes for the sizes.
TEST(Memory, RequirementsForTheCommittedPacksFitTheirProfile) {
  const auto& pack = demo_pack();
  sarrt::PieceSize need[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements(pack.data(), pack.size, need), sarrt::Status::kOk);
  std::size_t total = 0;
  for (const auto& p : need) total += p.bytes;
  EXPECT_LT(total, sizeof(sarrt::Workspace));
}

// rt.hpp: the scratch pieces (scratch, both factor segments) carry nothing
// between calls: overwriting them with garbage before every call changes no
// decision and no bit of the state a caller can see, along a whole mission.
TEST(Memory, ScratchPiecesCarryNothingBetweenCalls) {
  const auto& pack = demo_pack();
  sarrt::PieceSize need[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements_split(pack.data(), pack.size, 24 * 1024, need), sarrt::Status::kOk);
  ASSERT_GT(need[6].bytes, 0u);  // a split and the tree in segment 1
  Regions r(need), twin_r(need);
  sarrt::Workspace *ws = nullptr, *twin = nullptr;
  ASSERT_EQ(sarrt::init(r.mem, pack.data(), pack.size, sarrt::default_options(), &ws), sarrt::Status::kOk);
  ASSERT_EQ(sarrt::init(twin_r.mem, pack.data(), pack.size, sarrt::default_options(), &twin), sarrt::Status::kOk);
  World world_a, world_b;
  int fill = 0;
  const auto clobber = [&] {
    for (int k = 4; k < sarrt::kNumPieces; ++k)
      if (r.mem.piece[k].base != nullptr) std::memset(r.mem.piece[k].base, (fill++ * 37) & 0xFF, r.mem.piece[k].bytes);
  };
  for (int step = 0; step < 16; ++step) {
    sarrt::Plan pa, pb;
    clobber();
    ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{400, 0}, nullptr, &pa), sarrt::Status::kOk);
    ASSERT_EQ(sarrt::plan(*twin, sarrt::Budget{400, 0}, nullptr, &pb), sarrt::Status::kOk);
    ASSERT_EQ(pa.action.cell, pb.action.cell) << step;
    ASSERT_EQ(pa.expected_cost, pb.expected_cost) << step;
    if (pa.action.kind == sarrt::ActionKind::kFlyThrough) {
      clobber();
      ASSERT_EQ(sarrt::move_to(*ws, pa.action.cell), sarrt::Status::kOk);
      ASSERT_EQ(sarrt::move_to(*twin, pb.action.cell), sarrt::Status::kOk);
      continue;
    }
    clobber();
    ASSERT_EQ(sarrt::observe(*ws, world_a.visit(*ws, pa.action.cell)), sarrt::Status::kOk);
    ASSERT_EQ(sarrt::observe(*twin, world_b.visit(*twin, pb.action.cell)), sarrt::Status::kOk);
    clobber();
    ASSERT_EQ(sarrt::update(*ws, sarrt::Budget{20, 0}, nullptr, nullptr), sarrt::Status::kOk);
    ASSERT_EQ(sarrt::update(*twin, sarrt::Budget{20, 0}, nullptr, nullptr), sarrt::Status::kOk);
    clobber();
    ASSERT_TRUE(seen(*ws) == seen(*twin)) << step;
  }
}
