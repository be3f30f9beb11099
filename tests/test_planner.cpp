// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// test_planner.cpp: MCTS / MCTSJump against exhaustive search on tiny
// lattices, cost accounting by hand, determinism, deadlines with a fake
// clock, the baselines, and no heap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "alloc_guard.hpp"
#include "sarrt/planner.hpp"

using namespace sarrt;

namespace {

PlannerState g_state;  // large (node pool): static storage

struct Instance {
  std::int32_t nx, ny;
  double hx, hy, speed;
  std::vector<double> mu, T;
  std::vector<std::uint8_t> explored;
  std::int32_t uav;
  PlannerInput input() const {
    return PlannerInput{nx, ny, hx, hy, mu.data(), T.data(), explored.data(), uav, -1, speed};
  }
};

Instance random_instance(std::int32_t nx, std::int32_t ny, std::uint32_t seed, double p_explored) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Instance I{nx, ny, 80.0, 81.8, 10.0, {}, {}, {}, 0};
  const std::int32_t n = nx * ny;
  const double bt[5] = {1.0, 2.0, 0.5, 0.5, 0.75};
  for (std::int32_t c = 0; c < n; ++c) {
    const double u = U(gen);
    I.mu.push_back(u * u * u * 3.0);
    I.T.push_back(bt[gen() % 5]);
    I.explored.push_back(U(gen) < p_explored ? 1 : 0);
  }
  I.uav = static_cast<std::int32_t>(gen() % static_cast<std::uint32_t>(n));
  if (std::count(I.explored.begin(), I.explored.end(), 0) == 0) I.explored[0] = 0;
  return I;
}

/// Smooth field plus hot spots on 50 x 33 (hx 80, hy 81.8), 10 % explored.
Instance realistic_instance(std::uint32_t seed) {
  Instance I{50, 33, 80.0, 81.8, 10.0, {}, {}, {}, 0};
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double bt[5] = {1.0, 2.0, 0.5, 0.5, 0.75};
  double hot[4][2];
  for (auto& h : hot) {
    h[0] = U(gen) * 50.0;
    h[1] = U(gen) * 33.0;
  }
  for (std::int32_t j = 0; j < 33; ++j)
    for (std::int32_t i = 0; i < 50; ++i) {
      double m = 0.02 * (1.5 + std::sin(i * 0.21) * std::cos(j * 0.17 + 0.4));
      for (auto& h : hot) {
        const double dx = i - h[0], dy = j - h[1];
        m += 0.4 * std::exp(-(dx * dx + dy * dy) / 8.0);
      }
      I.mu.push_back(m);
      I.T.push_back(bt[gen() % 5]);
      const double dx = i - 5.0, dy = j - 5.0;
      I.explored.push_back(dx * dx + dy * dy < 16.0 ? 1 : 0);
    }
  I.uav = 5 * 50 + 5;
  return I;
}

/// Independent cost of a plan (docs/model.md 6), written from the text.
double ref_cost(const Instance& I, const std::vector<std::int32_t>& cells) {
  std::vector<std::uint8_t> ex = I.explored;
  double R = 0.0, Trest = 0.0;
  for (std::size_t c = 0; c < ex.size(); ++c)
    if (!ex[c]) {
      R += I.mu[c];
      Trest += I.T[c];
    }
  double cost = 0.0;
  std::int32_t pos = I.uav;
  for (std::int32_t c : cells) {
    const double dx = (c % I.nx - pos % I.nx) * I.hx, dy = (c / I.nx - pos / I.nx) * I.hy;
    double d = std::sqrt(dx * dx + dy * dy) / I.speed / 60.0;
    double Rn = R;
    if (!ex[c]) {
      d += I.T[c];
      Rn = R - I.mu[c];
      Trest -= I.T[c];
      ex[c] = 1;
    }
    cost += d * (R + Rn) / 2.0;
    R = Rn;
    pos = c;
  }
  return cost + R * Trest / 2.0;
}

/// Independent kHorizonMean search cost: the horizon cost over the plan's duration.
double ref_mean_cost(const Instance& I, const std::vector<std::int32_t>& cells) {
  std::vector<std::uint8_t> ex = I.explored;
  double R = 0.0;
  for (std::size_t c = 0; c < ex.size(); ++c)
    if (!ex[c]) R += I.mu[c];
  double cost = 0.0, t = 0.0;
  std::int32_t pos = I.uav;
  for (std::int32_t c : cells) {
    const double dx = (c % I.nx - pos % I.nx) * I.hx, dy = (c / I.nx - pos / I.nx) * I.hy;
    double d = std::sqrt(dx * dx + dy * dy) / I.speed / 60.0;
    double Rn = R;
    if (!ex[c]) {
      d += I.T[c];
      Rn = R - I.mu[c];
      ex[c] = 1;
    }
    cost += d * (R + Rn) / 2.0;
    t += d;
    R = Rn;
    pos = c;
  }
  return cost / t;
}

/// Independent kRate search cost: minus the expected targets found per minute over the plan.
double ref_rate_cost(const Instance& I, const std::vector<std::int32_t>& cells) {
  std::vector<std::uint8_t> ex = I.explored;
  double found = 0.0, t = 0.0;
  std::int32_t pos = I.uav;
  for (std::int32_t c : cells) {
    const double dx = (c % I.nx - pos % I.nx) * I.hx, dy = (c / I.nx - pos / I.nx) * I.hy;
    t += std::sqrt(dx * dx + dy * dy) / I.speed / 60.0;
    if (!ex[c]) {
      t += I.T[c];
      found += I.mu[c];
      ex[c] = 1;
    }
    pos = c;
  }
  return -found / t;
}

double ref_search_cost(const Instance& I, const std::vector<std::int32_t>& cells, PlanObjective o);

double ref_search_cost(const Instance& I, const std::vector<std::int32_t>& cells, PlanObjective o) {
  switch (o) {
    case PlanObjective::kPaper: return ref_cost(I, cells);
    case PlanObjective::kHorizonMean: return ref_mean_cost(I, cells);
    case PlanObjective::kRate: return ref_rate_cost(I, cells);
  }
  return 0.0;
}

/// Exhaustive minimum over every plan of H moves (8-neighbour moves; at the
/// root also "explore here" if unexplored and, with jumps, the top-K cells).
struct Exhaustive {
  const Instance& I;
  std::int32_t H;
  PlanObjective obj = PlanObjective::kPaper;  ///< non-paper objectives also rank jumps by rate
  double best = 1e300;
  std::vector<std::int32_t> best_plan, cur;
  std::vector<std::uint8_t> ex;
  std::int64_t plans = 0;
  std::int64_t nodes = 1;  // tree nodes MCTS needs to enumerate every plan (root + every prefix)
  std::int32_t remaining() const { return static_cast<std::int32_t>(std::count(ex.begin(), ex.end(), 0)); }
  void leaf() {
    ++plans;
    const double c = ref_search_cost(I, cur, obj);
    if (c < best) {
      best = c;
      best_plan = cur;
    }
  }
  void go(std::int32_t pos) {
    if (static_cast<std::int32_t>(cur.size()) == H || remaining() == 0) return leaf();
    const std::int32_t pi = pos % I.nx, pj = pos / I.nx;
    for (std::int32_t dj = -1; dj <= 1; ++dj)
      for (std::int32_t di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0) continue;
        const std::int32_t i = pi + di, j = pj + dj;
        if (i < 0 || j < 0 || i >= I.nx || j >= I.ny) continue;
        push(j * I.nx + i);
      }
  }
  void push(std::int32_t c) {
    ++nodes;
    const std::uint8_t was = ex[c];
    ex[c] = 1;
    cur.push_back(c);
    go(c);
    cur.pop_back();
    ex[c] = was;
  }
  double run(std::int32_t jumps) {
    ex = I.explored;
    std::vector<std::int32_t> roots;
    if (!ex[I.uav]) roots.push_back(I.uav);
    const std::int32_t pi = I.uav % I.nx, pj = I.uav / I.nx;
    for (std::int32_t c = 0; c < I.nx * I.ny; ++c) {
      const std::int32_t di = c % I.nx - pi, dj = c / I.nx - pj;
      if (c != I.uav && std::abs(di) <= 1 && std::abs(dj) <= 1) roots.push_back(c);
    }
    std::vector<std::int32_t> un;
    for (std::int32_t c = 0; c < I.nx * I.ny; ++c)
      if (!ex[c]) un.push_back(c);
    const auto rate = [&](std::int32_t c) {
      const double dx = (c % I.nx - pi) * I.hx, dy = (c / I.nx - pj) * I.hy;
      return I.mu[c] / (std::sqrt(dx * dx + dy * dy) / I.speed / 60.0 + I.T[c]);
    };
    if (obj != PlanObjective::kPaper)
      std::stable_sort(un.begin(), un.end(), [&](std::int32_t a, std::int32_t b) { return rate(a) > rate(b); });
    else
      std::stable_sort(un.begin(), un.end(), [&](std::int32_t a, std::int32_t b) { return I.mu[a] > I.mu[b]; });
    for (std::int32_t k = 0; k < jumps && k < static_cast<std::int32_t>(un.size()); ++k)
      if (std::find(roots.begin(), roots.end(), un[k]) == roots.end()) roots.push_back(un[k]);
    for (std::int32_t c : roots) push(c);
    return best;
  }
};

PlannerOptions opts(std::int32_t H, std::int32_t jumps, PlanObjective obj = PlanObjective::kPaper) {
  PlannerOptions o = obj == PlanObjective::kPaper ? default_mcts_options() : rate_mcts_options();
  o.objective = obj;
  o.horizon = H;
  o.num_jumps = jumps;
  return o;
}

bool is_root_action_legal(const Instance& I, const Action& a, std::int32_t jumps) {
  if (a.cell < 0 || a.cell >= I.nx * I.ny) return false;
  const std::int32_t di = a.cell % I.nx - I.uav % I.nx, dj = a.cell / I.nx - I.uav / I.nx;
  const bool adj = std::abs(di) <= 1 && std::abs(dj) <= 1;
  if (a.kind == ActionKind::kFlyThrough) return adj && a.cell != I.uav && I.explored[a.cell];
  if (a.kind == ActionKind::kExplore) return adj && !I.explored[a.cell];
  return jumps > 0 && !adj && !I.explored[a.cell];
}

/// The greedy choice among MCTS's root actions (max mu / (flight + T) over
/// the exploring ones), or -1 if none explores a cell of positive mu.
std::int32_t greedy_root_choice(const Instance& I, std::int32_t jumps) {
  std::vector<std::int32_t> roots;
  const std::int32_t n = I.nx * I.ny;
  for (std::int32_t c = 0; c < n; ++c) {
    const std::int32_t di = c % I.nx - I.uav % I.nx, dj = c / I.nx - I.uav / I.nx;
    if (std::abs(di) <= 1 && std::abs(dj) <= 1 && !(c == I.uav && I.explored[c])) roots.push_back(c);
  }
  std::vector<std::int32_t> un;
  for (std::int32_t c = 0; c < n; ++c)
    if (!I.explored[c]) un.push_back(c);
  std::stable_sort(un.begin(), un.end(), [&](std::int32_t a, std::int32_t b) { return I.mu[a] > I.mu[b]; });
  for (std::int32_t k = 0; k < jumps && k < static_cast<std::int32_t>(un.size()); ++k) roots.push_back(un[k]);
  std::int32_t best = -1;
  double best_r = 0.0;
  for (std::int32_t c : roots) {
    if (I.explored[c] || !(I.mu[c] > 0.0)) continue;
    const double dx = (c % I.nx - I.uav % I.nx) * I.hx, dy = (c / I.nx - I.uav / I.nx) * I.hy;
    const double r = I.mu[c] / (std::sqrt(dx * dx + dy * dy) / I.speed / 60.0 + I.T[c]);
    if (best < 0 || r > best_r) {
      best = c;
      best_r = r;
    }
  }
  if (best >= 0) return best;
  // Nothing to gain at the root: the action nearest the global greedy target.
  std::int32_t target = -1;
  double target_r = 0.0;
  for (std::int32_t c = 0; c < n; ++c) {
    if (I.explored[c]) continue;
    const double dx = (c % I.nx - I.uav % I.nx) * I.hx, dy = (c / I.nx - I.uav / I.nx) * I.hy;
    const double r = I.mu[c] / (std::sqrt(dx * dx + dy * dy) / I.speed / 60.0 + I.T[c]);
    if (target < 0 || r > target_r) {
      target = c;
      target_r = r;
    }
  }
  double best_f = 0.0;
  for (std::int32_t c : roots) {
    const double dx = (c % I.nx - target % I.nx) * I.hx, dy = (c / I.nx - target / I.nx) * I.hy;
    const double f = std::sqrt(dx * dx + dy * dy);
    if (best < 0 || f < best_f) {
      best = c;
      best_f = f;
    }
  }
  return best;
}

struct FakeClock {
  std::uint64_t t = 1000;
  std::uint64_t step = 100;
  std::int64_t calls = 0;
  static std::uint64_t now(void* ctx) {
    auto* c = static_cast<FakeClock*>(ctx);
    ++c->calls;
    c->t += c->step;
    return c->t;
  }
};

}  // namespace

TEST(PlanCost, MatchesHandComputation) {
  // 3 x 1 lattice of 600 m cells at 10 m/s: one minute between neighbours.
  Instance I{3, 1, 600.0, 600.0, 10.0, {1.0, 2.0, 3.0}, {1.0, 1.0, 2.0}, {1, 0, 0}, 0};
  const PlannerInput in = I.input();
  Plan p;
  const std::int32_t a[2] = {1, 2};  // explore 1 (d=2, R 5->3), explore 2 (d=3, R 3->0)
  ASSERT_EQ(evaluate_plan(in, a, 2, &p), Status::kOk);
  EXPECT_DOUBLE_EQ(p.horizon_cost, 2.0 * (5.0 + 3.0) / 2.0 + 3.0 * (3.0 + 0.0) / 2.0);  // 12.5
  EXPECT_DOUBLE_EQ(p.cost_to_go, 0.0);
  EXPECT_DOUBLE_EQ(p.expected_cost, 12.5);
  EXPECT_EQ(p.steps[0].kind, ActionKind::kExplore);
  EXPECT_DOUBLE_EQ(p.steps[0].t_start, 0.0);
  EXPECT_DOUBLE_EQ(p.steps[0].t_end, 2.0);
  EXPECT_DOUBLE_EQ(p.steps[1].t_end, 5.0);
  const std::int32_t b[1] = {2};  // jump: 2 min flight + 2 explore, R 5->2; rest: 2 * 1 / 2
  ASSERT_EQ(evaluate_plan(in, b, 1, &p), Status::kOk);
  EXPECT_EQ(p.steps[0].kind, ActionKind::kJump);
  EXPECT_DOUBLE_EQ(p.horizon_cost, 4.0 * (5.0 + 2.0) / 2.0);
  EXPECT_DOUBLE_EQ(p.cost_to_go, 2.0 * 1.0 / 2.0);
  EXPECT_DOUBLE_EQ(p.expected_cost, 15.0);
  const std::int32_t c[2] = {1, 0};  // explore 1, fly back through explored 0 (1 min at R=3)
  ASSERT_EQ(evaluate_plan(in, c, 2, &p), Status::kOk);
  EXPECT_EQ(p.steps[1].kind, ActionKind::kFlyThrough);
  EXPECT_DOUBLE_EQ(p.horizon_cost, 8.0 + 3.0);
  EXPECT_DOUBLE_EQ(p.cost_to_go, 3.0 * 2.0 / 2.0);
  EXPECT_DOUBLE_EQ(p.expected_cost, 14.0);
  // Diagonal flight on a 2 x 2 lattice of 300 x 400 m: 500 m = 50 s.
  Instance D{2, 2, 300.0, 400.0, 10.0, {0.0, 0.0, 0.0, 1.0}, {1.0, 1.0, 1.0, 1.0}, {1, 1, 1, 0}, 0};
  const std::int32_t d[1] = {3};
  ASSERT_EQ(evaluate_plan(D.input(), d, 1, &p), Status::kOk);
  EXPECT_DOUBLE_EQ(p.steps[0].t_end, 50.0 / 60.0 + 1.0);
  EXPECT_DOUBLE_EQ(p.expected_cost, (50.0 / 60.0 + 1.0) * 0.5);
}

TEST(PlanCost, ReferenceAgreesOnRandomPlans) {
  const Instance I = random_instance(6, 5, 7, 0.3);
  std::mt19937 gen(3);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::int32_t> cells;
    for (int k = 0; k < 1 + trial % 20; ++k) cells.push_back(static_cast<std::int32_t>(gen() % 30));
    Plan p;
    ASSERT_EQ(evaluate_plan(I.input(), cells.data(), static_cast<std::int32_t>(cells.size()), &p), Status::kOk);
    EXPECT_NEAR(p.expected_cost, ref_cost(I, cells), 1e-12 * ref_cost(I, cells));
  }
}

struct TinyCase {
  std::int32_t nx, ny, H;
  std::uint32_t seed;
  double p_explored;
};

class Tiny : public ::testing::TestWithParam<TinyCase> {};

TEST_P(Tiny, MctsFindsExhaustiveOptimumAndJumpIsNeverWorse) {
  const TinyCase tc = GetParam();
  const Instance I = random_instance(tc.nx, tc.ny, tc.seed, tc.p_explored);
  for (const PlanObjective obj : {PlanObjective::kPaper, PlanObjective::kHorizonMean, PlanObjective::kRate}) {
  SCOPED_TRACE(static_cast<int>(obj));
  Exhaustive e0{I, tc.H, obj}, ej{I, tc.H, obj};
  const double opt = e0.run(0), opt_tree = ej.run(10);
  const double scale = std::abs(opt);  // kRate costs are negative
  // MCTSJump also costs the baseline greedy plan (jumps at every step, outside the tree).
  Plan gp;
  ASSERT_EQ(plan_greedy(I.input(), opts(tc.H, 0, obj), &gp), Status::kOk);
  std::vector<std::int32_t> gcells;
  for (std::int32_t k = 0; k < gp.length; ++k) gcells.push_back(gp.steps[k].cell);
  const double opt_jump = std::min(opt_tree, ref_search_cost(I, gcells, obj));
  ASSERT_LE(opt_jump, opt + 1e-12 * scale);
  if (ej.nodes > kMaxNodes) GTEST_SKIP() << "node pool too small to exhaust this tree: " << ej.nodes;
  Plan p, pj;
  const auto cost = [&](const Plan& x) { return obj != PlanObjective::kPaper ? x.search_cost : x.expected_cost; };
  planner_reset(g_state, 1);
  ASSERT_EQ(plan_mcts(I.input(), opts(tc.H, 0, obj), g_state, Budget{2000000, 0}, nullptr, &p), Status::kOk);
  EXPECT_EQ(p.diag.outcome, Outcome::kConverged);
  EXPECT_NEAR(cost(p), opt, 1e-9 * scale);
  planner_reset(g_state, 1);
  ASSERT_EQ(plan_mcts(I.input(), opts(tc.H, 10, obj), g_state, Budget{2000000, 0}, nullptr, &pj), Status::kOk);
  EXPECT_EQ(pj.diag.outcome, Outcome::kConverged);
  EXPECT_NEAR(cost(pj), opt_jump, 1e-9 * scale);
  EXPECT_LE(cost(pj), cost(p) + 1e-12 * scale);
  // The returned plan is what it claims to cost, and not below the optimum at any budget.
  std::vector<std::int32_t> cells;
  for (std::int32_t k = 0; k < p.length; ++k) cells.push_back(p.steps[k].cell);
  EXPECT_NEAR(ref_search_cost(I, cells, obj), cost(p), 1e-12 * scale);
  EXPECT_NEAR(ref_cost(I, cells), p.expected_cost, 1e-12 * scale);  // J is reported under both
  for (std::int64_t it : {0, 1, 5, 50, 500}) {
    planner_reset(g_state, 9);
    FakeClock fc;
    const Clock clk{&FakeClock::now, &fc};
    const Budget b = it == 0 ? Budget{0, 1} : Budget{it, 0};
    ASSERT_EQ(plan_mcts(I.input(), opts(tc.H, 10, obj), g_state, b, it == 0 ? &clk : nullptr, &pj), Status::kOk);
    EXPECT_GE(cost(pj), opt_jump - 1e-12 * scale) << it;
    EXPECT_TRUE(is_root_action_legal(I, pj.action, 10)) << it;
  }
  }
}

INSTANTIATE_TEST_SUITE_P(Lattices, Tiny,
                         ::testing::Values(TinyCase{3, 3, 4, 1, 0.0}, TinyCase{3, 3, 4, 2, 0.3},
                                           TinyCase{3, 3, 5, 3, 0.2}, TinyCase{4, 3, 4, 4, 0.0},
                                           TinyCase{4, 3, 4, 5, 0.4}, TinyCase{4, 3, 5, 6, 0.25},
                                           TinyCase{3, 4, 4, 7, 0.1}, TinyCase{2, 2, 6, 8, 0.0},
                                           TinyCase{1, 1, 3, 9, 0.0}, TinyCase{5, 1, 5, 10, 0.2}));

TEST(Mcts, ReturnedCostEqualsEvaluatePlanBitwise) {
  const Instance I = realistic_instance(1);
  Plan p, q;
  planner_reset(g_state, 5);
  ASSERT_EQ(plan_mcts(I.input(), default_mcts_jump_options(), g_state, Budget{3000, 0}, nullptr, &p), Status::kOk);
  EXPECT_EQ(p.length, 20);
  std::int32_t cells[kMaxHorizon];
  for (std::int32_t k = 0; k < p.length; ++k) cells[k] = p.steps[k].cell;
  ASSERT_EQ(evaluate_plan(I.input(), cells, p.length, &q), Status::kOk);
  EXPECT_EQ(std::memcmp(&p.expected_cost, &q.expected_cost, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&p.search_cost, &p.expected_cost, sizeof(double)), 0);  // kPaper: J
  // kHorizonMean: the objective the search minimised against the text's formula.
  PlannerOptions so = rate_mcts_options();
  so.num_jumps = 10;
  Plan r;
  planner_reset(g_state, 5);
  ASSERT_EQ(plan_mcts(I.input(), so, g_state, Budget{3000, 0}, nullptr, &r), Status::kOk);
  std::vector<std::int32_t> w;
  for (std::int32_t k = 0; k < r.length; ++k) w.push_back(r.steps[k].cell);
  EXPECT_NEAR(r.search_cost, ref_mean_cost(I, w), 1e-12 * r.search_cost);
  EXPECT_NE(r.search_cost, r.expected_cost);
  for (std::int32_t k = 1; k < p.length; ++k) {  // after the first action: neighbour moves only
    EXPECT_NE(p.steps[k].kind, ActionKind::kJump);
    EXPECT_DOUBLE_EQ(p.steps[k].t_start, p.steps[k - 1].t_end);
  }
}

// Deep jumps (PlannerOptions::deep_jumps): with as many jumps as unexplored
// cells, every depth may fly to any unexplored cell, so on a tiny lattice the
// converged tree is the exact optimum over every order of cells (with the
// neighbour fly-throughs). Exhaustive reference over the same moves. With
// deep_jumps = 0 the tree cannot represent a jump after the first step, and
// the first check fails on 3 of these 8 instances (counted below).
double exhaustive_any_order(const Instance& I, std::int32_t H, std::vector<std::int32_t>& cur,
                            std::vector<std::uint8_t>& ex, std::int32_t pos) {
  const std::int32_t left = static_cast<std::int32_t>(std::count(ex.begin(), ex.end(), 0));
  if (static_cast<std::int32_t>(cur.size()) == H || left == 0) return ref_cost(I, cur);
  double best = 1e300;
  for (std::int32_t c = 0; c < I.nx * I.ny; ++c) {
    const std::int32_t di = c % I.nx - pos % I.nx, dj = c / I.nx - pos / I.nx;
    const bool adj = std::abs(di) <= 1 && std::abs(dj) <= 1;
    const bool root_stay = cur.empty() && c == pos && !ex[c];
    if (c == pos && !root_stay) continue;
    if (!adj && ex[c]) continue;  // far moves are jumps: to unexplored cells only
    const std::uint8_t was = ex[c];
    ex[c] = 1;
    cur.push_back(c);
    best = std::min(best, exhaustive_any_order(I, H, cur, ex, c));
    cur.pop_back();
    ex[c] = was;
  }
  return best;
}

TEST(Mcts, DeepJumpsReachTheOptimumOverEveryCellOrder) {
  int better_than_root_jumps = 0;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    const Instance I = random_instance(4, 3, 500 + seed, 0.2);
    std::vector<std::int32_t> cur;
    std::vector<std::uint8_t> ex = I.explored;
    const double opt = exhaustive_any_order(I, 3, cur, ex, I.uav);
    for (ChildOrder order : {ChildOrder::kDirection, ChildOrder::kGreedy}) {
      PlannerOptions o = opts(3, kMaxJumps);
      o.deep_jumps = kMaxJumps;
      o.child_order = order;
      Plan p;
      planner_reset(g_state, seed);
      ASSERT_EQ(plan_mcts(I.input(), o, g_state, Budget{2000000, 0}, nullptr, &p), Status::kOk);
      EXPECT_EQ(p.diag.outcome, Outcome::kConverged) << "seed " << seed;
      EXPECT_NEAR(p.expected_cost, opt, 1e-9 * opt) << "seed " << seed;
      o.deep_jumps = 0;
      Plan q;
      planner_reset(g_state, seed);
      ASSERT_EQ(plan_mcts(I.input(), o, g_state, Budget{2000000, 0}, nullptr, &q), Status::kOk);
      EXPECT_GE(q.expected_cost, opt - 1e-9 * opt);
      if (order == ChildOrder::kGreedy && q.expected_cost > opt + 1e-9 * opt) ++better_than_root_jumps;
    }
  }
  EXPECT_GT(better_than_root_jumps, 0) << "no instance needs a jump below the root: the test shows nothing";
}

// Greedy child order: with horizon 1 each iteration costs one root action,
// unvisited ones in child order. The seed costs the greedy action A; one more
// iteration then tries the next child: with kGreedy the second-best ratio B
// (built to be cheaper in J than A), with kDirection the south-west
// neighbour (a poor cell). So only kGreedy returns B after one iteration.
TEST(Mcts, GreedyChildOrderTriesTheNextBestRatioFirst) {
  Instance I{3, 3, 80.0, 80.0, 10.0, std::vector<double>(9, 0.01), std::vector<double>(9, 2.0),
             std::vector<std::uint8_t>(9, 0), 4};
  I.explored[4] = 1;
  const std::int32_t A = 7, B = 5;  // north, east of the centre
  I.mu[A] = 1.0, I.T[A] = 1.0;
  I.mu[B] = 3.0, I.T[B] = 4.0;
  Plan pa, pb;
  ASSERT_EQ(evaluate_plan(I.input(), &A, 1, &pa), Status::kOk);
  ASSERT_EQ(evaluate_plan(I.input(), &B, 1, &pb), Status::kOk);
  ASSERT_LT(pb.expected_cost, pa.expected_cost);  // B is the cheaper plan, A the greedy one
  Plan g;
  ASSERT_EQ(plan_greedy(I.input(), opts(1, 0), &g), Status::kOk);
  ASSERT_EQ(g.action.cell, A);
  for (ChildOrder order : {ChildOrder::kDirection, ChildOrder::kGreedy}) {
    PlannerOptions o = opts(1, 0);
    o.child_order = order;
    Plan p;
    planner_reset(g_state, 1);
    ASSERT_EQ(plan_mcts(I.input(), o, g_state, Budget{1, 0}, nullptr, &p), Status::kOk);
    EXPECT_EQ(p.action.cell, order == ChildOrder::kGreedy ? B : A);
  }
}

TEST(Mcts, DeterministicForSeedAndIterationBudget) {
  const Instance I = realistic_instance(2);
  static Plan a[3], b[3];
  for (Plan* out : {a, b}) {
    planner_reset(g_state, 42);
    Instance J = I;
    for (int call = 0; call < 3; ++call) {  // includes the warm starts
      ASSERT_EQ(plan_mcts(J.input(), default_mcts_jump_options(), g_state, Budget{20000, 0}, nullptr, &out[call]),
                Status::kOk);
      J.explored[out[call].action.cell] = 1;
      J.uav = out[call].action.cell;
    }
  }
  for (int call = 0; call < 3; ++call) {
    EXPECT_EQ(std::memcmp(&a[call].steps, &b[call].steps, sizeof(a[call].steps)), 0);
    EXPECT_EQ(std::memcmp(&a[call].expected_cost, &b[call].expected_cost, sizeof(double)), 0);
    EXPECT_EQ(a[call].diag.iterations, 20000);
    EXPECT_EQ(a[call].diag.nodes_used, b[call].diag.nodes_used);
  }
  EXPECT_EQ(a[1].diag.warm_started, 1);
}

TEST(Mcts, AnytimeMoreIterationsNeverWorse) {
  const Instance I = realistic_instance(3);
  double prev = 1e300;
  for (std::int64_t it : {1, 10, 100, 1000, 10000}) {
    Plan p;
    planner_reset(g_state, 7);  // same seed: the first it iterations are a prefix of the next run's
    ASSERT_EQ(plan_mcts(I.input(), rate_mcts_options(), g_state, Budget{it, 0}, nullptr, &p), Status::kOk);
    EXPECT_LE(p.search_cost, prev);
    prev = p.search_cost;
  }
  Plan l;
  ASSERT_EQ(plan_lawnmower(I.input(), default_mcts_options(), &l), Status::kOk);
  std::vector<std::int32_t> lc;
  for (std::int32_t k = 0; k < l.length; ++k) lc.push_back(l.steps[k].cell);
  EXPECT_LT(prev, ref_mean_cost(I, lc));  // MCTS beats the lawnmower in its objective
  Plan z;
  planner_reset(g_state, 7);
  PlannerOptions rj = rate_mcts_options();
  rj.num_jumps = 10;
  ASSERT_EQ(plan_mcts(I.input(), rj, g_state, Budget{100000, 0}, nullptr, &z), Status::kOk);
  // (Not compared with the greedy baseline's plan: that one may jump at every step.)
  EXPECT_LT(z.search_cost, prev);             // and MCTS (the UAV sits in explored ground)
  // The paper's objective: the same anytime property on J.
  prev = 1e300;
  for (std::int64_t it : {1, 10, 100, 1000, 10000}) {
    Plan p;
    planner_reset(g_state, 7);
    ASSERT_EQ(plan_mcts(I.input(), default_mcts_options(), g_state, Budget{it, 0}, nullptr, &p), Status::kOk);
    EXPECT_LE(p.expected_cost, prev);
    EXPECT_EQ(p.search_cost, p.expected_cost);
    prev = p.expected_cost;
  }
  EXPECT_LT(prev, l.expected_cost);
}

TEST(Mcts, WarmStartNeverWorseThanShiftedPlan) {
  Instance I = realistic_instance(4);
  Plan p, q, shifted;
  planner_reset(g_state, 11);
  ASSERT_EQ(plan_mcts(I.input(), default_mcts_options(), g_state, Budget{5000, 0}, nullptr, &p), Status::kOk);
  I.explored[p.action.cell] = 1;
  I.uav = p.action.cell;
  std::int32_t cells[kMaxHorizon];
  for (std::int32_t k = 1; k < p.length; ++k) cells[k - 1] = p.steps[k].cell;
  ASSERT_EQ(evaluate_plan(I.input(), cells, p.length - 1, &shifted), Status::kOk);
  Plan g;  // the greedy seed: plan_mcts's answer at zero budget
  FakeClock fc;
  const Clock clk{&FakeClock::now, &fc};
  PlannerState* st2 = new PlannerState;  // a copy of the state, to keep the warm start
  std::memcpy(static_cast<void*>(st2), &g_state, sizeof(PlannerState));
  ASSERT_EQ(plan_mcts(I.input(), default_mcts_options(), *st2, Budget{0, 1}, &clk, &g), Status::kOk);
  delete st2;
  EXPECT_EQ(g.diag.warm_started, 0);
  // One iteration: the warm seed (the shifted plan, extended by one rollout step).
  ASSERT_EQ(plan_mcts(I.input(), default_mcts_options(), g_state, Budget{1, 0}, nullptr, &q), Status::kOk);
  EXPECT_EQ(q.diag.warm_started, 1);
  EXPECT_EQ(q.diag.plans_evaluated, 2);
  EXPECT_LE(q.search_cost, g.search_cost);
  bool prefix = true;
  for (std::int32_t k = 0; k + 1 < p.length; ++k) prefix = prefix && q.steps[k].cell == cells[k];
  EXPECT_TRUE(prefix || std::memcmp(q.steps, g.steps, sizeof(q.steps)) == 0);
  EXPECT_TRUE(prefix) << "the shifted plan of 5000 iterations should beat the greedy plan here";
}

TEST(Mcts, NodePoolFullContinuesWithRollouts) {
  const Instance I = realistic_instance(5);
  Plan p;
  planner_reset(g_state, 3);
  const std::int64_t its = 3 * static_cast<std::int64_t>(kMaxNodes);
  ASSERT_EQ(plan_mcts(I.input(), default_mcts_jump_options(), g_state, Budget{its, 0}, nullptr, &p), Status::kOk);
  EXPECT_EQ(p.diag.iterations, its);
  EXPECT_LE(p.diag.nodes_used, kMaxNodes);
  EXPECT_GT(p.diag.nodes_used, kMaxNodes - 30);
  EXPECT_EQ(p.diag.outcome, Outcome::kIterationCap);
  EXPECT_TRUE(is_root_action_legal(I, p.action, 10));
}

TEST(Mcts, DeadlineStopsOnTimeWithValidActionAtEveryBudget) {
  const Instance I = realistic_instance(6);
  Plan g;
  ASSERT_EQ(plan_greedy(I.input(), default_mcts_options(), &g), Status::kOk);
  for (std::uint64_t budget_ns : {0ull, 1ull, 50ull, 100ull, 150ull, 1000ull, 12345ull, 100000ull}) {
    for (std::int32_t jumps : {0, 10}) {
      FakeClock fc;
      const Clock clk{&FakeClock::now, &fc};
      const std::uint64_t deadline = fc.t + budget_ns;
      Plan p;
      planner_reset(g_state, 1);
      ASSERT_EQ(plan_mcts(I.input(), opts(20, jumps), g_state, Budget{0, deadline}, &clk, &p), Status::kOk);
      EXPECT_EQ(p.diag.outcome, Outcome::kDeadline);
      EXPECT_LE(fc.t, deadline + fc.step) << budget_ns;  // at most one iteration late
      EXPECT_EQ(p.diag.iterations, fc.calls - 2 > 0 ? fc.calls - 2 : 0) << budget_ns;
      EXPECT_TRUE(is_root_action_legal(I, p.action, jumps)) << budget_ns;
      EXPECT_EQ(p.length, 20);
      if (budget_ns <= fc.step) {
        EXPECT_EQ(p.diag.iterations, 0);
        EXPECT_EQ(p.action.cell, greedy_root_choice(I, jumps)) << jumps;  // zero budget: the greedy choice
      }
    }
  }
  // Iteration cap and deadline together: whichever comes first.
  FakeClock fc;
  const Clock clk{&FakeClock::now, &fc};
  Plan p;
  ASSERT_EQ(plan_mcts(I.input(), default_mcts_options(), g_state, Budget{7, fc.t + 1000000}, &clk, &p), Status::kOk);
  EXPECT_EQ(p.diag.iterations, 7);
  EXPECT_EQ(p.diag.outcome, Outcome::kIterationCap);
}

TEST(Mcts, RejectsBadArguments) {
  Instance I = random_instance(4, 3, 1, 0.0);
  Plan p;
  EXPECT_EQ(plan_mcts(I.input(), default_mcts_options(), g_state, Budget{0, 0}, nullptr, &p),
            Status::kInvalidArgument);
  EXPECT_EQ(plan_mcts(I.input(), default_mcts_options(), g_state, Budget{0, 5}, nullptr, &p),
            Status::kInvalidArgument);
  EXPECT_EQ(plan_mcts(I.input(), default_mcts_options(), g_state, Budget{10, 0}, nullptr, nullptr),
            Status::kInvalidArgument);
  PlannerOptions o = default_mcts_options();
  o.horizon = kMaxHorizon + 1;
  EXPECT_EQ(plan_mcts(I.input(), o, g_state, Budget{10, 0}, nullptr, &p), Status::kInvalidArgument);
  o = default_mcts_options();
  o.num_jumps = kMaxJumps + 1;
  EXPECT_EQ(plan_mcts(I.input(), o, g_state, Budget{10, 0}, nullptr, &p), Status::kInvalidArgument);
  PlannerInput in = I.input();
  in.uav_cell = 12;
  EXPECT_EQ(plan_mcts(in, default_mcts_options(), g_state, Budget{10, 0}, nullptr, &p), Status::kOutOfRange);
  I.mu[3] = -1.0;
  EXPECT_EQ(plan_greedy(I.input(), default_mcts_options(), &p), Status::kInvalidArgument);
  I.mu[3] = 0.5;
  I.T[2] = 0.0;
  EXPECT_EQ(plan_lawnmower(I.input(), default_mcts_options(), &p), Status::kInvalidArgument);
  I.T[2] = 1.0;
  std::fill(I.explored.begin(), I.explored.end(), 1);
  EXPECT_EQ(plan_mcts(I.input(), default_mcts_options(), g_state, Budget{10, 0}, nullptr, &p),
            Status::kNoUnexplored);
}

TEST(Lawnmower, OrderIsABoustrophedonFromTheNearestCorner) {
  for (auto dims : {std::pair<int, int>{5, 4}, {4, 5}, {1, 6}, {6, 1}, {50, 33}}) {
    const std::int32_t nx = dims.first, ny = dims.second, n = nx * ny;
    for (std::int32_t origin : {0, nx - 1, n - 1, n - nx, n / 2}) {
      std::vector<int> seen(static_cast<std::size_t>(n), 0);
      std::int32_t prev = -1;
      for (std::int32_t k = 0; k < n; ++k) {
        const std::int32_t c = lawnmower_cell(nx, ny, 80.0, 81.8, origin, k);
        ASSERT_GE(c, 0);
        ASSERT_LT(c, n);
        ++seen[static_cast<std::size_t>(c)];
        if (prev >= 0) {
          EXPECT_EQ(std::abs(c % nx - prev % nx) + std::abs(c / nx - prev / nx), 1) << k;
        }
        prev = c;
      }
      for (int s : seen) EXPECT_EQ(s, 1);
      const std::int32_t c0 = lawnmower_cell(nx, ny, 80.0, 81.8, origin, 0);
      const std::int32_t c1 = lawnmower_cell(nx, ny, 80.0, 81.8, origin, 1);
      EXPECT_TRUE(c0 == 0 || c0 == nx - 1 || c0 == n - nx || c0 == n - 1);
      if (nx * 80.0 >= ny * 81.8 && nx > 1) EXPECT_EQ(c0 / nx, c1 / nx);  // rows east-west
      if (nx * 80.0 < ny * 81.8 && ny > 1) EXPECT_EQ(c0 % nx, c1 % nx);   // columns north-south
    }
  }
  EXPECT_EQ(lawnmower_cell(5, 4, 80.0, 81.8, 19, 0), 19);
  EXPECT_EQ(lawnmower_cell(5, 4, 80.0, 81.8, 6, 0), 0);
  EXPECT_EQ(lawnmower_cell(5, 4, 80.0, 81.8, 8, 0), 4);
}

TEST(Lawnmower, PolicyExploresEveryCellExactlyOnce) {
  Instance I = random_instance(7, 5, 12, 0.0);
  I.uav = 3 * 7 + 5;  // nearest corner: (6, 4)
  const PlannerInput in0 = I.input();
  const std::int32_t origin = I.uav;
  std::vector<int> count(35, 0);
  for (int step = 0; step < 35; ++step) {
    PlannerInput in = I.input();
    in.origin_cell = origin;
    Plan p;
    ASSERT_EQ(plan_lawnmower(in, default_mcts_options(), &p), Status::kOk);
    EXPECT_EQ(I.explored[p.action.cell], 0);
    if (step == 0) EXPECT_EQ(p.action.cell, 34);
    if (step > 0) EXPECT_EQ(p.action.kind, ActionKind::kExplore);  // neighbour to neighbour
    ++count[static_cast<std::size_t>(p.action.cell)];
    I.explored[p.action.cell] = 1;
    I.uav = p.action.cell;
  }
  for (int c : count) EXPECT_EQ(c, 1);
  Plan p;
  EXPECT_EQ(plan_lawnmower(I.input(), default_mcts_options(), &p), Status::kNoUnexplored);
  (void)in0;
}

TEST(Greedy, NeverExploresAnExploredCellAndMaximizesTheRatio) {
  Instance I = random_instance(8, 6, 21, 0.3);
  const std::int32_t n = 48;
  for (int step = 0; step < n; ++step) {
    Plan p;
    const Status s = plan_greedy(I.input(), default_mcts_options(), &p);
    if (s == Status::kNoUnexplored) break;
    ASSERT_EQ(s, Status::kOk);
    for (std::int32_t k = 0; k < p.length; ++k) {
      EXPECT_NE(p.steps[k].kind, ActionKind::kFlyThrough);
      EXPECT_EQ(I.explored[p.steps[k].cell], 0);
      for (std::int32_t q = 0; q < k; ++q) EXPECT_NE(p.steps[q].cell, p.steps[k].cell);
    }
    // Brute force the first choice.
    double best = -1.0;
    for (std::int32_t c = 0; c < n; ++c) {
      if (I.explored[c]) continue;
      const double dx = (c % 8 - I.uav % 8) * I.hx, dy = (c / 8 - I.uav / 8) * I.hy;
      best = std::max(best, I.mu[c] / (std::sqrt(dx * dx + dy * dy) / 600.0 + I.T[c]));
    }
    const std::int32_t c = p.action.cell;
    const double dx = (c % 8 - I.uav % 8) * I.hx, dy = (c / 8 - I.uav / 8) * I.hy;
    EXPECT_NEAR(I.mu[c] / (std::sqrt(dx * dx + dy * dy) / 600.0 + I.T[c]), best, 1e-12);
    I.explored[c] = 1;
    I.uav = c;
  }
  EXPECT_EQ(std::count(I.explored.begin(), I.explored.end(), 0), 0);
}

TEST(Planner, NoHeapAllocation) {
  const Instance I = realistic_instance(7);
  const PlannerInput in = I.input();
  Plan p;
  FakeClock fc;
  const Clock clk{&FakeClock::now, &fc};
  const std::int32_t cells[3] = {I.uav + 1, I.uav + 2, I.uav + 52};
  {
    sarrt_test::NoAllocGuard guard;
    planner_reset(g_state, 1);
    EXPECT_EQ(plan_mcts(in, default_mcts_jump_options(), g_state, Budget{20000, 0}, nullptr, &p), Status::kOk);
    EXPECT_EQ(plan_mcts(in, default_mcts_options(), g_state, Budget{0, fc.t + 5000}, &clk, &p), Status::kOk);
    EXPECT_EQ(plan_greedy(in, default_mcts_options(), &p), Status::kOk);
    EXPECT_EQ(plan_lawnmower(in, default_mcts_options(), &p), Status::kOk);
    EXPECT_EQ(evaluate_plan(in, cells, 3, &p), Status::kOk);
    EXPECT_EQ(guard.allocations(), 0u);
  }
}

// ---- Pinned search results (the speed work must not change what the search does) ----
//
// Each case runs a short mission (decisions with warm starts, the UAV taking
// the planned action) and hashes everything the search produced: every plan
// step and cost (bits), the diagnostics, the random state after the call and
// the whole tree (per node: visits, mean cost bits, first child, cell, kind,
// flags). The hashes were recorded from the planner of this commit; a change
// to the hot loops or the node layout that alters any search decision, the
// random stream or a rounding fails here. The inputs use no libm (only IEEE
// + - * /), so the same hashes hold on every target.

namespace {

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  }
  void i64(std::int64_t v) { bytes(&v, sizeof v); }
  void f64(double v) { bytes(&v, sizeof v); }
};

/// A libm-free field: i.i.d. base plus rational hot spots 0.4 / (1 + d^2 / 4).
Instance pinned_instance(std::int32_t nx, std::int32_t ny, std::uint32_t seed, double p_explored,
                         std::int32_t nhot) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Instance I{nx, ny, 80.0, 81.8, 10.0, {}, {}, {}, 0};
  const double bt[5] = {1.0, 2.0, 0.5, 0.5, 0.75};
  std::vector<double> hx, hy;
  for (std::int32_t h = 0; h < nhot; ++h) {
    hx.push_back(U(gen) * nx);
    hy.push_back(U(gen) * ny);
  }
  for (std::int32_t j = 0; j < ny; ++j)
    for (std::int32_t i = 0; i < nx; ++i) {
      double m = 0.01 + 0.04 * U(gen);
      for (std::int32_t h = 0; h < nhot; ++h) {
        const double dx = i - hx[h], dy = j - hy[h];
        m += 0.4 / (1.0 + (dx * dx + dy * dy) / 4.0);
      }
      I.mu.push_back(m);
      I.T.push_back(bt[gen() % 5]);
      I.explored.push_back(U(gen) < p_explored ? 1 : 0);
    }
  I.uav = static_cast<std::int32_t>(gen() % static_cast<std::uint32_t>(nx * ny));
  if (std::count(I.explored.begin(), I.explored.end(), 0) == 0) I.explored[0] = 0;
  return I;
}

struct MissionStats {
  int converged = 0, warm = 0;
  std::int32_t max_nodes = 0;
};

/// Hash of a mission of `decisions` plans of `its` iterations from seed `seed`.
std::uint64_t mission_hash(Instance I, const PlannerOptions& o, std::int64_t its, int decisions,
                           std::uint64_t seed, MissionStats* st) {
  Fnv f;
  planner_reset(g_state, seed);
  for (int k = 0; k < decisions; ++k) {
    Plan p;
    if (plan_mcts(I.input(), o, g_state, Budget{its, 0}, nullptr, &p) != Status::kOk) return 0;
    for (std::int32_t q = 0; q < p.length; ++q) {
      f.i64(p.steps[q].cell);
      f.i64(static_cast<std::int64_t>(p.steps[q].kind));
      f.f64(p.steps[q].t_start);
      f.f64(p.steps[q].t_end);
    }
    f.f64(p.horizon_cost);
    f.f64(p.cost_to_go);
    f.f64(p.expected_cost);
    f.f64(p.search_cost);
    f.i64(p.diag.iterations);
    f.i64(p.diag.plans_evaluated);
    f.i64(p.diag.nodes_used);
    f.i64(p.diag.warm_started);
    f.i64(static_cast<std::int64_t>(p.diag.outcome));
    for (std::uint64_t r : g_state.rng) f.i64(static_cast<std::int64_t>(r));
    for (std::int32_t q = 0; q < p.diag.nodes_used; ++q) {
      const PlannerNode& nd = g_state.nodes[q];
      f.i64(nd.visits);
      f.f64(nd.mean_cost);
      f.i64(nd.first_child);
      f.i64(nd.cell);
      f.i64(nd.dir);
      f.i64(nd.flags);
    }
    st->converged += p.diag.outcome == Outcome::kConverged;
    st->warm += static_cast<int>(p.diag.warm_started);
    st->max_nodes = std::max(st->max_nodes, p.diag.nodes_used);
    if (p.action.kind != ActionKind::kFlyThrough) I.explored[p.action.cell] = 1;
    I.uav = p.action.cell;
    if (std::count(I.explored.begin(), I.explored.end(), 0) == 0) break;
  }
  return f.h;
}

struct PinnedCase {
  const char* name;
  std::int32_t nx, ny;
  std::uint32_t map_seed;
  double p_explored;
  std::int32_t nhot;
  PlannerOptions o;
  std::int64_t its;
  int decisions;
  std::uint64_t expect;
};

PlannerOptions with(PlannerOptions o, void (*edit)(PlannerOptions&)) {
  edit(o);
  return o;
}

}  // namespace

TEST(Mcts, PinnedSearchResultsOnSeedsAndStates) {
  const PinnedCase cases[] = {
      {"mctsjump 50x33", 50, 33, 3, 0.1, 4, default_mcts_jump_options(), 6000, 4, 0xcb082209111627bull},
      {"mcts 50x33", 50, 33, 4, 0.1, 4, default_mcts_options(), 6000, 4, 0xa5de17a0ef80499full},
      {"mctsjump 50x33 nothing explored", 50, 33, 5, 0.0, 6, default_mcts_jump_options(), 4000, 3, 0xce3715fabcae7d51ull},
      {"rate options 30x20", 30, 20, 6, 0.3, 3, rate_mcts_options(), 5000, 4, 0x99377216fdc12353ull},
      {"rate objective, jumps 10", 30, 20, 7, 0.2, 3,
       with(default_mcts_jump_options(), [](PlannerOptions& o) { o.objective = PlanObjective::kRate; }), 5000, 3, 0x6494ec316e232e18ull},
      {"greedy order, deep jumps 4, expand 2", 40, 25, 8, 0.15, 5,
       with(default_mcts_jump_options(),
            [](PlannerOptions& o) {
              o.child_order = ChildOrder::kGreedy;
              o.deep_jumps = 4;
              o.expand_visits = 2;
            }),
       4000, 3, 0x9688dd399531dee0ull},
      {"no random rollout steps", 50, 33, 9, 0.1, 4,
       with(default_mcts_options(), [](PlannerOptions& o) { o.rollout_random = 0.0; }), 5000, 3, 0x70f6486d6c7934c2ull},
      {"all random rollout steps, c 1", 50, 33, 10, 0.1, 4,
       with(default_mcts_jump_options(),
            [](PlannerOptions& o) {
              o.rollout_random = 1.0;
              o.exploration = 1.0;
            }),
       5000, 3, 0xe47f6392a5caadbeull},
      {"tiny, horizon 5: converges, runs out of cells", 4, 3, 11, 0.2, 1,
       with(default_mcts_jump_options(),
            [](PlannerOptions& o) {
              o.horizon = 5;
              o.num_jumps = 3;
            }),
       200000, 8, 0xd520c4b18fa11d47ull},
      {"small, horizon 12, mostly explored", 9, 7, 12, 0.6, 2,
       with(default_mcts_options(), [](PlannerOptions& o) { o.horizon = 12; }), 20000, 5, 0xcc3983222b85c0f3ull},
      {"mctsjump 50x33, exploration 3 (the bonus table's buckets matter)", 50, 33, 14, 0.1, 4,
       with(default_mcts_jump_options(), [](PlannerOptions& o) { o.exploration = 3.0; }), 40000, 2, 0x264728970293b97cull},
      {"mctsjump 50x33, expand 1 (pool fills)", 50, 33, 13, 0.1, 4,
       with(default_mcts_jump_options(), [](PlannerOptions& o) { o.expand_visits = 1; }), 30000, 2, 0x25e7bf7abfa3164aull},
  };
  for (const PinnedCase& c : cases) {
    const Instance I = pinned_instance(c.nx, c.ny, c.map_seed, c.p_explored, c.nhot);
    MissionStats st;
    const std::uint64_t h = mission_hash(I, c.o, c.its, c.decisions, c.map_seed * 7919u, &st);
    EXPECT_EQ(h, c.expect) << c.name << ": 0x" << std::hex << h << "ull";
    EXPECT_GT(st.warm, 0) << c.name;  // the warm start is part of what is pinned
    if (c.o.horizon == 5) EXPECT_GT(st.converged, 0) << c.name;  // the closing logic is pinned too
    if (c.o.expand_visits == 1) EXPECT_GT(st.max_nodes, kMaxNodes - 30) << c.name;  // and a full pool
  }
}

// The same pinning on maps where every cell is alike (mu, T and the cell's
// sides equal): many plans cost the same, so children of equal mean and
// visits tie on the UCT score and the first of them must win, in the scan and
// in select_inner's depth caches alike (tie rule, cache hits and refills).
// The hashes are those of the planner before the depth caches (549fd22).
TEST(Mcts, PinnedSearchResultsOnUniformMaps) {
  struct Case {
    const char* name;
    std::int32_t nx, ny, uav;
    PlannerOptions o;
    std::int64_t its;
    std::uint64_t expect;
  };
  const Case cases[] = {
      {"mcts 21x21 from the centre", 21, 21, 220, default_mcts_options(), 20000, 0xca802680a2c59d87ull},
      {"mcts 21x21, no random rollout steps", 21, 21, 220,
       with(default_mcts_options(), [](PlannerOptions& o) { o.rollout_random = 0.0; }), 20000, 0x6585efad275b6baaull},
      {"mctsjump 15x15, exploration 1", 15, 15, 112,
       with(default_mcts_jump_options(), [](PlannerOptions& o) { o.exploration = 1.0; }), 20000, 0x24f0e82d1847d05full},
  };
  for (const Case& c : cases) {
    Instance I{c.nx, c.ny, 80.0, 80.0, 10.0, {}, {}, {}, c.uav};
    I.mu.assign(static_cast<std::size_t>(c.nx * c.ny), 0.05);
    I.T.assign(static_cast<std::size_t>(c.nx * c.ny), 1.0);
    I.explored.assign(static_cast<std::size_t>(c.nx * c.ny), 0);
    MissionStats st;
    const std::uint64_t h = mission_hash(I, c.o, c.its, 3, 17u, &st);
    EXPECT_EQ(h, c.expect) << c.name << ": 0x" << std::hex << h << "ull";
  }
}
