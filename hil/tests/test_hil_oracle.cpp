// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The oracle's planners (harness.hpp, OraclePlanner, run_oracle):
// - greedy on the realised targets flies, decision after decision, to the
//   unexplored cell of largest World::target(c) / (flight + T_c), recomputed
//   here by brute force from the world and the pack's geometry;
// - run_oracle keeps the best run of all its planners: it is never later
//   than any of them run alone, and --oracle-expectation's set (without the
//   realised one) is never sooner than the full set.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "harness.hpp"

using namespace sarrt_hil;

namespace {

const ScenarioSetup& setup(const char* name) {
  static const ScenarioSetup c = setup_scenario(load_scenario(SARRT_HIL_SOURCE_DIR "/hil/scenarios/C.toml"));
  static const ScenarioSetup d = setup_scenario(load_scenario(SARRT_HIL_SOURCE_DIR "/hil/scenarios/D.toml"));
  return name[0] == 'C' ? c : d;
}

RunConfig oracle_run(int max_decisions) {
  RunConfig rc;
  rc.strategy = HilStrategy::kOracle;
  rc.seed = 2;
  rc.plan_iters = 200;
  rc.stop_fraction = 0.5;
  rc.t_max_min = 2000;
  rc.max_decisions = max_decisions;
  return rc;
}

TEST(Oracle, RealisedGreedyFliesToTheBestRealisedRate) {
  for (const char* name : {"C", "D"}) {
    SCOPED_TRACE(name);
    const ScenarioSetup& s = setup(name);
    const World w = replicate_world(s, 1);
    const sarrt_host::MissionSpec& m = s.model;
    const int N = m.nx * m.ny;
    const double hx = m.width_m / m.nx, hy = m.height_m / m.ny;
    OracleBrain b(s, w, 2, 200, OraclePlanner::kGreedyRealised);
    const RunResult r = run_search(s, w, b, oracle_run(40));
    ASSERT_GE(r.path.size(), 3u);
    std::vector<char> explored(static_cast<size_t>(N), 0);
    int differs_from_expected = 0;
    for (size_t k = 1; k < r.path.size(); ++k) {
      const int from = r.path[k - 1];
      int best = -1, best_expected = -1;
      double rate = -1.0, rate_expected = -1.0;
      for (int c = 0; c < N; ++c) {
        if (explored[static_cast<size_t>(c)]) continue;
        const double dx = (c % m.nx - from % m.nx) * hx, dy = (c / m.nx - from / m.nx) * hy;
        const double t = std::sqrt(dx * dx + dy * dy) / m.speed_mps / 60.0 + s.explore_time[static_cast<size_t>(c)];
        const double v = w.target(c) / t, ve = w.expected_target[static_cast<size_t>(c)] / t;
        if (v > rate) rate = v, best = c;
        if (ve > rate_expected) rate_expected = ve, best_expected = c;
      }
      ASSERT_GT(rate, 0.0) << "the test needs a target left before half";
      EXPECT_EQ(r.path[k], best) << "decision " << k;
      differs_from_expected += best != best_expected;
      explored[static_cast<size_t>(r.path[k])] = 1;
    }
    // Otherwise planning on the expectation would pass this test too.
    EXPECT_GT(differs_from_expected, 0);
  }
}

TEST(Oracle, KeepsTheBestOfItsPlannersAndTheRealisedOneOnlyHelps) {
  int realised_sooner = 0;
  for (const char* name : {"C", "D"}) {
    SCOPED_TRACE(name);
    const ScenarioSetup& s = setup(name);
    for (int rep = 0; rep < 2; ++rep) {
      SCOPED_TRACE(rep);
      const World w = replicate_world(s, rep);
      RunConfig rc = oracle_run(400);
      const RunResult all = run_oracle(s, w, rc);
      rc.oracle_expectation_only = true;
      const RunResult expectation = run_oracle(s, w, rc);
      EXPECT_FALSE(better_outcome(expectation, all));
      realised_sooner += better_outcome(all, expectation);
      for (OraclePlanner p : kOraclePlanners) {
        SCOPED_TRACE(oracle_planner_name(p));
        OracleBrain b(s, w, rc.seed, rc.plan_iters * kOracleBudgetFactor, p);
        RunConfig alone = oracle_run(400);
        alone.give_up_min = -1.0;
        const RunResult r = run_search(s, w, b, alone);
        EXPECT_FALSE(better_outcome(r, all));
        if (p != OraclePlanner::kGreedyRealised) EXPECT_FALSE(better_outcome(r, expectation));
      }
    }
  }
  // The two sets must differ somewhere, or oracle_expectation_only would be untested.
  EXPECT_GT(realised_sooner, 0);
}

}  // namespace
