// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// test_cost_to_go.cpp: the root rollout of PlannerOptions::root_rollout
// (rt/src/cost_to_go.cpp, docs/planner.md section 7) against a reference
// written from planner.hpp's text: the returned plan, followed by greedy,
// finds the amount X no later than greedy does; its first action explores;
// bad options are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sarrt/planner.hpp"

using namespace sarrt;

namespace {

PlannerState g_state;  // large (node pool): static storage

struct Instance {
  std::int32_t nx, ny;
  double hx, hy;
  std::vector<double> mu, T;
  std::vector<std::uint8_t> explored;
  std::int32_t uav;
  PlannerInput input() const {
    return PlannerInput{nx, ny, hx, hy, mu.data(), T.data(), explored.data(), uav, -1, 10.0};
  }
  double flight(std::int32_t a, std::int32_t b) const {
    const double dx = (b % nx - a % nx) * hx, dy = (b / nx - a / nx) * hy;
    return std::sqrt(dx * dx + dy * dy) / 600.0;
  }
};

/// Hot spots on a smooth field, a random explored disk of radius r cells, UAV inside it
/// (r >= 1.5: every root neighbour is explored, so only fly-throughs are next to the UAV).
Instance make(std::int32_t nx, std::int32_t ny, std::uint32_t seed, double r = 2.0) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Instance I{nx, ny, 80.0, 81.8, {}, {}, {}, 0};
  const double bt[4] = {0.5, 0.75, 1.0, 2.0};
  double hot[3][2];
  for (auto& h : hot) h[0] = U(gen) * nx, h[1] = U(gen) * ny;
  const double ci = U(gen) * nx, cj = U(gen) * ny;
  for (std::int32_t j = 0; j < ny; ++j)
    for (std::int32_t i = 0; i < nx; ++i) {
      double m = 0.02 * U(gen);
      for (auto& h : hot) m += 0.5 * std::exp(-((i - h[0]) * (i - h[0]) + (j - h[1]) * (j - h[1])) / 3.0);
      I.mu.push_back(m);
      I.T.push_back(bt[gen() % 4]);
      I.explored.push_back((i - ci) * (i - ci) + (j - cj) * (j - cj) < r * r ? 1 : 0);
    }
  I.uav = static_cast<std::int32_t>(cj) * nx + static_cast<std::int32_t>(ci);
  return I;
}

/// The walk of the reference: prefix, then the unexplored cell of largest
/// mu / (flight + T) (ties: smaller flight + T, then lower index). Returns
/// the time X is found (linear within the crossing action), or, if not found
/// after max_steps actions, the end time plus the rest at `rate`.
/// *found_end: expected targets found by the walk.
double ref_time(const Instance& I, const std::vector<std::int32_t>& prefix, double x, int max_steps, double rate,
                double* found_end = nullptr) {
  std::vector<std::uint8_t> done = I.explored;
  std::int32_t pos = I.uav;
  double found = 0.0, t = 0.0;
  for (int k = 0; k < max_steps; ++k) {
    std::int32_t c = -1;
    if (k < static_cast<int>(prefix.size())) {
      c = prefix[static_cast<size_t>(k)];
    } else {
      double bm = 0.0, bd = 1.0;
      for (std::int32_t q = 0; q < I.nx * I.ny; ++q) {
        if (done[static_cast<size_t>(q)]) continue;
        const double d = I.flight(pos, q) + I.T[static_cast<size_t>(q)], m = I.mu[static_cast<size_t>(q)];
        if (c < 0 || m * bd > bm * d || (m * bd == bm * d && d < bd)) c = q, bm = m, bd = d;
      }
    }
    if (c < 0) break;
    double d = I.flight(pos, c), g = 0.0;
    if (!done[static_cast<size_t>(c)]) {
      d += I.T[static_cast<size_t>(c)];
      g = I.mu[static_cast<size_t>(c)];
      done[static_cast<size_t>(c)] = 1;
    }
    if (g > 0.0 && found + g >= x) {
      if (found_end != nullptr) *found_end = found + g;
      return t + d * (x - found) / g;
    }
    found += g;
    t += d;
    pos = c;
  }
  if (found_end != nullptr) *found_end = found;
  return t + (x - found) / rate;
}

struct Check {
  int improved = 0, cases = 0;
};

/// Plans with the root rollout and checks the returned plan against greedy.
void check_case(const Instance& I, std::int32_t L, double amount, Check* out) {
  PlannerOptions o = default_mcts_jump_options();
  o.root_rollout = L;
  o.root_amount = amount;
  planner_reset(g_state, 7);
  Plan p;
  ASSERT_EQ(plan_mcts(I.input(), o, g_state, Budget{300, 0}, nullptr, &p), Status::kOk);
  // X and greedy's rate from greedy's first L actions (a reference walk with X out of reach).
  double x = 0.0;
  (void)ref_time(I, {}, HUGE_VAL, L, 1.0, &x);
  ASSERT_GT(x, 0.0);
  const double rate = x / ref_time(I, {}, x, L, 1.0);  // X over the duration of greedy's first L actions
  double R = 0.0;
  for (size_t c = 0; c < I.mu.size(); ++c) R += I.explored[c] ? 0.0 : I.mu[c];
  if (amount > 0.0) x = amount * R;
  const int max_steps = 2 * L + o.horizon;
  const double t_greedy = ref_time(I, {}, x, max_steps, rate);
  std::vector<std::int32_t> cells;
  for (std::int32_t k = 0; k < p.length; ++k) cells.push_back(p.steps[k].cell);
  const double t_plan = ref_time(I, cells, x, max_steps, rate);
  EXPECT_LE(t_plan, t_greedy * (1.0 + 1e-9)) << "L " << L << " amount " << amount;
  EXPECT_NE(p.action.kind, ActionKind::kFlyThrough);
  EXPECT_EQ(I.explored[static_cast<size_t>(p.action.cell)], 0);
  ++out->cases;
  if (t_plan < t_greedy * (1.0 - 1e-6)) ++out->improved;
}

TEST(RootRollout, FindsTheAmountNoLaterThanGreedyAndExploresFirst) {
  Check ck;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    const Instance I = make(seed % 2 ? 12 : 26, seed % 2 ? 9 : 20, seed);
    for (std::int32_t L : {3, 10}) check_case(I, L, 0.0, &ck);
    check_case(I, 10, 0.3, &ck);
    check_case(make(26, 20, seed, 4.0), 10, 0.0, &ck);  // inside explored ground
  }
  EXPECT_EQ(ck.cases, 48);
  // Not vacuous: in some cases the rollout's choice finds X sooner than greedy.
  EXPECT_GT(ck.improved, 3) << ck.improved << " of " << ck.cases;
}

// A fly-through first would find X sooner here (one step east makes greedy
// prefer the eastern cluster to the lone western cell), but it moves the UAV
// only to change where greedy starts: replanning after it can fly back, and
// in the experiment the UAV circled (docs/planner.md 7). The rollout skips it.
TEST(RootRollout, NeverStartsWithAFlyThrough) {
  Instance I{15, 5, 80.0, 80.0, std::vector<double>(75, 0.0), std::vector<double>(75, 1.0),
             std::vector<std::uint8_t>(75, 0), 2 * 15 + 6};
  for (std::int32_t dj = -1; dj <= 1; ++dj)
    for (std::int32_t di = -1; di <= 1; ++di) I.explored[static_cast<size_t>(I.uav + dj * 15 + di)] = 1;
  I.mu[2 * 15 + 3] = 1.0;  // lone cell, 3 cells west
  for (std::int32_t j = 1; j <= 3; ++j)
    for (std::int32_t i = 10; i <= 12; ++i) I.mu[static_cast<size_t>(j * 15 + i)] = 0.95;  // cluster, 4 east
  PlannerOptions o = default_mcts_options();  // no jumps: every root action is a fly-through
  o.root_rollout = 3;
  planner_reset(g_state, 7);
  Plan p;
  ASSERT_EQ(plan_mcts(I.input(), o, g_state, Budget{200, 0}, nullptr, &p), Status::kOk);
  EXPECT_NE(p.action.kind, ActionKind::kFlyThrough);
  EXPECT_EQ(p.action.cell, 2 * 15 + 3);  // greedy's choice: the lone cell
  // ... although flying east first would be sooner to X (what the rule gives up):
  double x = 0.0;
  (void)ref_time(I, {}, HUGE_VAL, 3, 1.0, &x);
  const double rate = x / ref_time(I, {}, x, 3, 1.0);
  EXPECT_LT(ref_time(I, {I.uav + 1}, x, 26, rate), ref_time(I, {}, x, 26, rate));
}

TEST(RootRollout, RefusesBadOptions) {
  const Instance I = make(12, 9, 3);
  Plan p;
  for (int bad = 0; bad < 4; ++bad) {
    PlannerOptions o = default_mcts_jump_options();
    if (bad == 0) o.root_rollout = -1;
    if (bad == 1) o.root_rollout = kMaxRootRollout + 1;
    if (bad == 2) o.root_rollout = 5, o.root_amount = 1.5;
    if (bad == 3) o.root_rollout = 5, o.root_amount = std::nan("");
    EXPECT_EQ(plan_mcts(I.input(), o, g_state, Budget{10, 0}, nullptr, &p), Status::kInvalidArgument) << bad;
  }
  PlannerOptions o = default_mcts_jump_options();
  o.root_rollout = kMaxRootRollout;
  o.root_amount = 1.0;
  EXPECT_EQ(plan_mcts(I.input(), o, g_state, Budget{10, 0}, nullptr, &p), Status::kOk);
}

}  // namespace
