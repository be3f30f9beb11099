// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The runtime API (rt.hpp) along whole missions on the committed packs
// rt16x12 (both model parts) and rt12x8p (persons only), using public calls
// only (init / observe / move_to / update / plan / diagnostics, and the C
// API's read accessors sarrt_belief / sarrt_num_cells for the belief map).
// No CHOLMOD, GDAL or pack writer at test time: every target runs it (the
// aarch64 preset under qemu-aarch64). Each promise is checked on warm state,
// at every decision of a mission, not only after init.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "pack_problem.hpp"
#include "sarrt/rt.hpp"
#include "sarrt/sarrt.h"

namespace {

using sarrt::Status;
using sarrt_test::NoAllocGuard;

struct MissionCase {
  const char* pack;
  std::int32_t nx, ny, start_cell;
  bool injury;
};
void PrintTo(const MissionCase& m, std::ostream* os) { *os << m.pack; }
const MissionCase kBoth{"rt16x12", 16, 12, 0, true};
const MissionCase kPersonsOnly{"rt12x8p", 12, 8, 7 * 12 + 11, false};

// Workspaces are large (MiB): off the stack. Zeroed, as a static one is.
std::unique_ptr<sarrt::Workspace> zeroed_workspace() {
  auto ws = std::make_unique<sarrt::Workspace>();
  std::memset(static_cast<void*>(ws.get()), 0, sizeof(sarrt::Workspace));
  return ws;
}

std::vector<double> copy_of(const double* p, std::int32_t n) {
  return p == nullptr ? std::vector<double>() : std::vector<double>(p, p + n);
}

// Bit-for-bit equality of everything the public API shows: diagnostics, the
// belief map, explored flags, and per part theta, log_ml, the posterior mean
// and variance of eta and the last outcome.
void expect_same_state(const sarrt::Workspace& a, const sarrt::Workspace& b) {
  const sarrt::Diagnostics da = sarrt::diagnostics(a), db = sarrt::diagnostics(b);
  EXPECT_EQ(da.initialized, db.initialized);
  EXPECT_EQ(da.n_cells, db.n_cells);
  EXPECT_EQ(da.n_observed, db.n_observed);
  EXPECT_EQ(da.n_pending, db.n_pending);
  EXPECT_EQ(da.uav_cell, db.uav_cell);
  EXPECT_EQ(std::memcmp(da.theta, db.theta, sizeof da.theta), 0);
  EXPECT_EQ(std::memcmp(da.log_ml, db.log_ml, sizeof da.log_ml), 0);
  EXPECT_EQ(std::memcmp(&da.remaining_expected, &db.remaining_expected, sizeof(double)), 0);
  const std::int32_t N = sarrt::num_cells(a);
  ASSERT_EQ(N, sarrt::num_cells(b));
  ASSERT_EQ(sarrt::num_parts(a), sarrt::num_parts(b));
  EXPECT_EQ(copy_of(sarrt::belief(a), N), copy_of(sarrt::belief(b), N)) << "belief maps differ";
  for (std::int32_t c = 0; c < N; ++c) ASSERT_EQ(sarrt::explored(a, c), sarrt::explored(b, c)) << "cell " << c;
  for (std::int32_t k = 0; k < sarrt::num_parts(a); ++k) {
    EXPECT_EQ(copy_of(sarrt::eta_mean(a, k), N), copy_of(sarrt::eta_mean(b, k), N)) << "part " << k;
    EXPECT_EQ(copy_of(sarrt::eta_var(a, k), N), copy_of(sarrt::eta_var(b, k), N)) << "part " << k;
    sarrt::Outcome oa{}, ob{};
    EXPECT_EQ(sarrt::last_outcome(a, k, &oa), Status::kOk);
    EXPECT_EQ(sarrt::last_outcome(b, k, &ob), Status::kOk);
    EXPECT_EQ(oa, ob) << "part " << k;
  }
}

// A stand-in world: persons detected and injured in a cell on a visit.
sarrt::Observation sense(std::int32_t cell) {
  const double n = static_cast<double>((cell * 7 + 3) % 5);
  return sarrt::Observation{cell, n, (n > 0.0 && cell % 3 == 0) ? 1.0 : 0.0, cell % 4 == 1 ? 0.5 : 1.0};
}

bool adjacent(const MissionCase& mc, std::int32_t a, std::int32_t b) {
  const std::int32_t di = a % mc.nx - b % mc.nx, dj = a / mc.nx - b / mc.nx;
  return di >= -1 && di <= 1 && dj >= -1 && dj <= 1;
}

// Drives one workspace through a mission and checks every promise at every
// decision. explored[] is the test's own record of what was explored.
struct Flight {
  const MissionCase& mc;
  sarrt::Workspace& ws;
  std::vector<std::uint8_t> explored;
  std::vector<std::int32_t> decisions;
  std::int32_t uav;

  Flight(const MissionCase& m, sarrt::Workspace& w)
      : mc(m), ws(w), explored(static_cast<std::size_t>(m.nx * m.ny), 0), uav(m.start_cell) {}

  void check_belief() const {
    const sarrt::Diagnostics d = sarrt::diagnostics(ws);
    double sum = 0.0;
    const sarrt::Geometry geo = sarrt::geometry(ws);
    ASSERT_EQ(geo.nx, mc.nx);
    ASSERT_EQ(geo.ny, mc.ny);
    for (std::int32_t c = 0; c < mc.nx * mc.ny; ++c) {
      const double mu = sarrt::belief(ws)[c];
      ASSERT_EQ(sarrt_belief(&ws, c), mu);  // the C twin reads the same map
      ASSERT_EQ(sarrt::explored(ws, c), explored[static_cast<std::size_t>(c)] != 0) << "cell " << c;
      if (explored[static_cast<std::size_t>(c)]) {
        ASSERT_EQ(mu, 0.0) << "explored cell " << c;  // rt.hpp: its belief drops to 0 at once
      } else {
        ASSERT_TRUE(std::isfinite(mu) && mu > 0.0) << "cell " << c << " mu " << mu;
        sum += mu;
      }
    }
    // Diagnostics::remaining_expected: R = sum of mu_c over unexplored cells.
    EXPECT_NEAR(d.remaining_expected, sum, 1e-12 * sum);
    EXPECT_EQ(sarrt::remaining_expected(ws), d.remaining_expected);
  }

  // One decision: plan, fly, observe, update. Returns false when all is explored.
  bool step(std::int64_t plan_iterations, std::int64_t update_cap) {
    sarrt::Plan plan;
    Status s;
    {
      NoAllocGuard g;
      s = sarrt::plan(ws, sarrt::Budget{plan_iterations, 0}, nullptr, &plan);
    }
    if (s == Status::kNoUnexplored) return false;
    EXPECT_EQ(s, Status::kOk);
    if (s != Status::kOk) return false;
    const std::int32_t cell = plan.action.cell;
    EXPECT_TRUE(cell >= 0 && cell < mc.nx * mc.ny) << cell;
    if (cell < 0 || cell >= mc.nx * mc.ny) return false;
    const bool was_explored = explored[static_cast<std::size_t>(cell)] != 0;
    switch (plan.action.kind) {
      case sarrt::ActionKind::kExplore:
        EXPECT_FALSE(was_explored) << "explore an explored cell " << cell;
        EXPECT_TRUE(adjacent(mc, cell, uav)) << "explore cell " << cell << " from " << uav;
        break;
      case sarrt::ActionKind::kFlyThrough:
        EXPECT_TRUE(was_explored) << "fly through an unexplored cell " << cell;
        EXPECT_TRUE(adjacent(mc, cell, uav) && cell != uav) << "fly through " << cell << " from " << uav;
        break;
      case sarrt::ActionKind::kJump: EXPECT_FALSE(was_explored) << "jump to an explored cell " << cell; break;
    }
    decisions.push_back(cell * 4 + static_cast<std::int32_t>(plan.action.kind));
    uav = cell;
    const sarrt::Diagnostics before = sarrt::diagnostics(ws);
    if (plan.action.kind == sarrt::ActionKind::kFlyThrough) {
      EXPECT_EQ(sarrt::move_to(ws, cell), Status::kOk);
      EXPECT_EQ(sarrt::diagnostics(ws).uav_cell, cell);
      return true;
    }
    sarrt::UpdateReport rep{};
    {
      NoAllocGuard g;
      EXPECT_EQ(sarrt::observe(ws, sense(cell)), Status::kOk);
      explored[static_cast<std::size_t>(cell)] = 1;
      const sarrt::Diagnostics mid = sarrt::diagnostics(ws);
      EXPECT_EQ(mid.n_observed, before.n_observed + 1);
      EXPECT_EQ(mid.n_pending, before.n_pending + 1);
      EXPECT_EQ(mid.uav_cell, cell);
      EXPECT_EQ(sarrt_belief(&ws, cell), 0.0);
      EXPECT_EQ(sarrt::update(ws, sarrt::Budget{update_cap, 0}, nullptr, &rep), Status::kOk);
    }
    // rt.hpp: max_iterations caps the factorizations per part.
    for (int k = 0; k < sarrt::kNumParts; ++k) EXPECT_LE(rep.part[k].factorizations, update_cap) << "part " << k;
    if (!mc.injury) EXPECT_EQ(rep.part[1].factorizations, 0) << "persons-only mission ran the injury part";
    EXPECT_EQ(rep.observations, before.n_observed + 1);
    EXPECT_EQ(sarrt::diagnostics(ws).n_pending, 0);
    check_belief();
    return true;
  }

  void fly(int n, std::int64_t plan_iterations = 1500) {
    for (int k = 0; k < n; ++k)
      if (!step(plan_iterations, 1 + k % 4)) break;
  }
};

// Flies both `n` decisions: they must decide alike and end in the same state.
void fly_twins(Flight& a, Flight& b, int n) {
  a.fly(n);
  b.fly(n);
  EXPECT_EQ(a.decisions, b.decisions);
  expect_same_state(a.ws, b.ws);
}

std::unique_ptr<sarrt::Workspace> initialized(const MissionCase& mc) {
  auto ws = zeroed_workspace();
  const sarrt_test::PackFile& p = sarrt_test::committed_pack(mc.pack);
  EXPECT_EQ(sarrt::init(*ws, p.data(), p.size, sarrt::default_options()), Status::kOk) << mc.pack;
  return ws;
}

class RuntimeOnPacks : public ::testing::TestWithParam<MissionCase> {};

}  // namespace

TEST_P(RuntimeOnPacks, InitGivesAFiniteBeliefEverywhere) {
  const MissionCase& mc = GetParam();
  auto ws = zeroed_workspace();
  const sarrt_test::PackFile& p = sarrt_test::committed_pack(mc.pack);
  {
    NoAllocGuard g;
    ASSERT_EQ(sarrt::init(*ws, p.data(), p.size, sarrt::default_options()), Status::kOk);
  }
  const sarrt::Diagnostics d = sarrt::diagnostics(*ws);
  EXPECT_TRUE(d.initialized);
  EXPECT_EQ(d.n_cells, mc.nx * mc.ny);
  EXPECT_EQ(sarrt_num_cells(ws.get()), mc.nx * mc.ny);
  EXPECT_EQ(d.n_observed, 0);
  EXPECT_EQ(d.n_pending, 0);
  EXPECT_EQ(d.uav_cell, mc.start_cell);
  EXPECT_EQ(d.workspace_bytes, sizeof(sarrt::Workspace));
  if (!mc.injury) {
    EXPECT_EQ(d.theta[1][0], 0.0);
    EXPECT_EQ(d.log_ml[1], 0.0);
  }
  EXPECT_GT(d.remaining_expected, 0.0);
  Flight(mc, *ws).check_belief();
}

TEST_P(RuntimeOnPacks, WholeMissionKeepsEveryPromiseAtEveryDecision) {
  const MissionCase& mc = GetParam();
  auto ws = initialized(mc);
  Flight f(mc, *ws);
  f.fly(40);
  EXPECT_GE(static_cast<int>(f.decisions.size()), 40);
  EXPECT_GT(sarrt::diagnostics(*ws).n_observed, 20);
}

TEST_P(RuntimeOnPacks, TwinsMakeTheSameDecisionsBitForBit) {
  const MissionCase& mc = GetParam();
  auto a = initialized(mc), b = initialized(mc);
  Flight fa(mc, *a), fb(mc, *b);
  fly_twins(fa, fb, 25);
}

TEST_P(RuntimeOnPacks, InitSetsEverythingWhateverTheMemoryHeld) {
  // rt.hpp: zero-initialization is not required, init() sets everything.
  const MissionCase& mc = GetParam();
  auto zero = initialized(mc);
  auto junk = std::make_unique<sarrt::Workspace>();
  std::memset(static_cast<void*>(junk.get()), 0xA5, sizeof(sarrt::Workspace));
  const sarrt_test::PackFile& p = sarrt_test::committed_pack(mc.pack);
  ASSERT_EQ(sarrt::init(*junk, p.data(), p.size, sarrt::default_options()), Status::kOk);
  expect_same_state(*zero, *junk);
  Flight fz(mc, *zero), fj(mc, *junk);
  fly_twins(fz, fj, 12);
}

TEST_P(RuntimeOnPacks, RefusedCallsOnWarmStateChangeNothing) {
  const MissionCase& mc = GetParam();
  auto ws = initialized(mc), twin = initialized(mc);
  Flight f(mc, *ws), ft(mc, *twin);
  fly_twins(f, ft, 15);
  std::int32_t seen = -1, unseen = -1;
  for (std::int32_t c = 0; c < mc.nx * mc.ny; ++c) (f.explored[static_cast<std::size_t>(c)] ? seen : unseen) = c;
  ASSERT_GE(seen, 0);
  ASSERT_GE(unseen, 0);
  const std::int32_t N = mc.nx * mc.ny;
  const double nan = std::nan("");
  const struct {
    sarrt::Observation obs;
    Status want;
  } bad_obs[] = {
      {{-1, 1, 0, 1.0}, Status::kOutOfRange},        {{N, 1, 0, 1.0}, Status::kOutOfRange},
      {{seen, 1, 0, 1.0}, Status::kAlreadyExplored}, {{unseen, nan, 0, 1.0}, Status::kInvalidArgument},
      {{unseen, 1, nan, 1.0}, Status::kInvalidArgument}, {{unseen, -1, 0, 1.0}, Status::kInvalidArgument},
      {{unseen, 2.5, 0, 1.0}, Status::kInvalidArgument}, {{unseen, 2, 3, 1.0}, Status::kInvalidArgument},
      {{unseen, 2e6, 0, 1.0}, Status::kInvalidArgument}, {{unseen, INFINITY, 0, 1.0}, Status::kInvalidArgument},
      {{unseen, 1, 0, 0.0}, Status::kInvalidArgument},  {{unseen, 1, 0, 1.25}, Status::kInvalidArgument},
      {{unseen, 1, 0, nan}, Status::kInvalidArgument},
  };
  sarrt::UpdateReport rep{};
  sarrt::Plan plan;
  {
    NoAllocGuard g;
    for (const auto& c : bad_obs)
      EXPECT_EQ(sarrt::observe(*ws, c.obs), c.want) << "cell " << c.obs.cell << " n " << c.obs.detected;
    EXPECT_EQ(sarrt::move_to(*ws, N), Status::kOutOfRange);
    EXPECT_EQ(sarrt::move_to(*ws, -1), Status::kOutOfRange);
    EXPECT_EQ(sarrt::update(*ws, sarrt::Budget{0, 0}, nullptr, &rep), Status::kInvalidArgument);
    EXPECT_EQ(sarrt::update(*ws, sarrt::Budget{0, 5}, nullptr, &rep), Status::kInvalidArgument);
    EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{10, 0}, nullptr, nullptr), Status::kInvalidArgument);
  }
  // Bad packs: a flipped byte, a short buffer, bad magic, a future version
  // (with its CRC fixed), a null pointer.
  sarrt_test::PackFile bad = sarrt_test::committed_pack(mc.pack);
  const std::size_t len = bad.size;
  bad.bytes()[len - 5] ^= 0x10;
  EXPECT_EQ(sarrt::init(*ws, bad.data(), len, sarrt::default_options()), Status::kBadChecksum);
  bad.bytes()[len - 5] ^= 0x10;
  EXPECT_EQ(sarrt::init(*ws, bad.data(), 100, sarrt::default_options()), Status::kCorruptPack);
  bad.bytes()[0] = 'X';
  EXPECT_EQ(sarrt::init(*ws, bad.data(), len, sarrt::default_options()), Status::kBadMagic);
  bad.bytes()[0] = 'S';
  reinterpret_cast<sarrt::PackHeader*>(bad.bytes())->version = sarrt::kPackVersion + 1;
  reinterpret_cast<sarrt::PackHeader*>(bad.bytes())->crc32 = sarrt::crc32(bad.bytes() + 24, len - 24);
  EXPECT_EQ(sarrt::init(*ws, bad.data(), len, sarrt::default_options()), Status::kBadVersion);
  EXPECT_EQ(sarrt::init(*ws, nullptr, len, sarrt::default_options()), Status::kInvalidArgument);
  sarrt::Options opt = sarrt::default_options();
  opt.planner.horizon = 0;
  const sarrt_test::PackFile& good = sarrt_test::committed_pack(mc.pack);
  EXPECT_EQ(sarrt::init(*ws, good.data(), good.size, opt), Status::kInvalidArgument);

  // Nothing the API shows changed, and the mission goes on exactly as the twin's.
  expect_same_state(*ws, *twin);
  fly_twins(f, ft, 10);
}

TEST_P(RuntimeOnPacks, ASecondInitStartsANewMission) {
  const MissionCase& mc = GetParam();
  const MissionCase& other = mc.injury ? kPersonsOnly : kBoth;
  auto ws = initialized(mc);
  Flight(mc, *ws).fly(10);
  const sarrt_test::PackFile& p = sarrt_test::committed_pack(other.pack);
  ASSERT_EQ(sarrt::init(*ws, p.data(), p.size, sarrt::default_options()), Status::kOk);
  auto fresh = initialized(other);
  expect_same_state(*ws, *fresh);
  Flight f(other, *ws), ff(other, *fresh);
  fly_twins(f, ff, 10);
}

TEST_P(RuntimeOnPacks, CallsBeforeInitAreRefused) {
  auto ws = zeroed_workspace();
  sarrt::Plan plan;
  sarrt::UpdateReport rep{};
  EXPECT_EQ(sarrt::observe(*ws, sarrt::Observation{0, 0, 0, 1.0}), Status::kNotInitialized);
  EXPECT_EQ(sarrt::move_to(*ws, 0), Status::kNotInitialized);
  EXPECT_EQ(sarrt::update(*ws, sarrt::Budget{5, 0}, nullptr, &rep), Status::kNotInitialized);
  EXPECT_EQ(sarrt::plan(*ws, sarrt::Budget{5, 0}, nullptr, &plan), Status::kNotInitialized);
  EXPECT_FALSE(sarrt::diagnostics(*ws).initialized);
  EXPECT_EQ(sarrt_num_cells(ws.get()), -1);
  EXPECT_TRUE(std::isnan(sarrt_belief(ws.get(), 0)));
  // A refused pack leaves it uninitialized.
  sarrt_test::PackFile bad = sarrt_test::committed_pack(GetParam().pack);
  bad.bytes()[bad.size / 2] ^= 1;
  EXPECT_EQ(sarrt::init(*ws, bad.data(), bad.size, sarrt::default_options()), Status::kBadChecksum);
  EXPECT_FALSE(sarrt::diagnostics(*ws).initialized);
}

namespace {
std::uint64_t late_clock(void*) { return 1000; }  // always past the deadlines below
}  // namespace

TEST_P(RuntimeOnPacks, PastDeadlinesGiveAValidPlanAndNoFactorization) {
  const MissionCase& mc = GetParam();
  auto ws = initialized(mc);
  Flight f(mc, *ws);
  f.fly(6);
  const sarrt::Clock clock{late_clock, nullptr};
  // rt.hpp: plan() always returns a valid action when it returns kOk, even at a zero budget.
  sarrt::Plan plan;
  ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{0, 1}, &clock, &plan), Status::kOk);
  EXPECT_TRUE(plan.action.cell >= 0 && plan.action.cell < mc.nx * mc.ny);
  if (plan.action.kind != sarrt::ActionKind::kFlyThrough)
    EXPECT_FALSE(f.explored[static_cast<std::size_t>(plan.action.cell)]);
  else
    EXPECT_TRUE(f.explored[static_cast<std::size_t>(plan.action.cell)]);
  // update(): the clock is read before each factorization and selected
  // inverse and none starts once the deadline has passed: a deadline passed
  // before the call allows none; the part keeps its posterior and its pending
  // data, the call succeeds and reports kDeadline.
  std::int32_t cell = 0;
  while (f.explored[static_cast<std::size_t>(cell)]) ++cell;
  ASSERT_EQ(sarrt::observe(*ws, sense(cell)), Status::kOk);
  f.explored[static_cast<std::size_t>(cell)] = 1;
  const std::vector<double> mean0 = copy_of(sarrt::eta_mean(*ws, 0), mc.nx * mc.ny);
  sarrt::UpdateReport rep{};
  ASSERT_EQ(sarrt::update(*ws, sarrt::Budget{0, 1}, &clock, &rep), Status::kOk);
  EXPECT_EQ(rep.outcome, sarrt::Outcome::kDeadline);
  for (int k = 0; k < sarrt::kNumParts; ++k) EXPECT_EQ(rep.part[k].factorizations, 0) << "part " << k;
  EXPECT_EQ(sarrt::diagnostics(*ws).n_pending, 1);
  EXPECT_EQ(copy_of(sarrt::eta_mean(*ws, 0), mc.nx * mc.ny), mean0);
  f.check_belief();
  // ... and the next update with a budget brings the observation in.
  ASSERT_EQ(sarrt::update(*ws, sarrt::Budget{20, 0}, nullptr, &rep), Status::kOk);
  EXPECT_EQ(sarrt::diagnostics(*ws).n_pending, 0);
}

// rt.hpp init(const Memory&): a mission in one region per piece, with the
// factor values split a few columns after the diagonal (so nearly all of
// them and the planner's tree are in segment 1), decides and ends exactly as
// in one Workspace, on every target.
TEST_P(RuntimeOnPacks, RegionsWithASplitFactorDecideAsOneWorkspace) {
  const MissionCase& mc = GetParam();
  const sarrt_test::PackFile& p = sarrt_test::committed_pack(mc.pack);
  const std::size_t seg0 = static_cast<std::size_t>(mc.nx * mc.ny + sarrt::kMaxFixed) * sizeof(double) + 512;
  sarrt::PieceSize need[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements_split(p.data(), p.size, seg0, need), Status::kOk);
  ASSERT_GT(need[static_cast<int>(sarrt::Piece::kFactorSeg1)].bytes, need[static_cast<int>(sarrt::Piece::kFactorSeg0)].bytes);
  std::vector<std::vector<std::uint64_t>> block;
  sarrt::Memory mem{};
  for (int k = 0; k < sarrt::kNumPieces; ++k) {
    block.emplace_back(need[k].bytes / 8 + 1, 0x5A5A5A5A5A5A5A5Aull);
    mem.piece[k] = sarrt::Region{block.back().data(), need[k].bytes};
  }
  sarrt::Workspace* ws = nullptr;
  ASSERT_EQ(sarrt::init(mem, p.data(), p.size, sarrt::default_options(), &ws), Status::kOk);
  auto one = initialized(mc);
  Flight fa(mc, *ws), fb(mc, *one);
  fly_twins(fa, fb, 25);
}

INSTANTIATE_TEST_SUITE_P(CommittedPacks, RuntimeOnPacks, ::testing::Values(kBoth, kPersonsOnly),
                         [](const ::testing::TestParamInfo<MissionCase>& i) { return std::string(i.param.pack); });
