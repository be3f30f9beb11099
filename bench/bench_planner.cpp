// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bench_planner: MCTS / MCTSJump throughput, decision quality against the
// budget, the exploration-constant sweep, and the planner's RAM.
//
// Lattice: the paper's 50 x 33 cells of 80 x 81.8 m, UAV at 10 m/s, explore
// times drawn from the terrain times {1, 2, 0.5, 0.5, 0.75} min. Belief
// ("realistic"): a smooth field (0.01..0.05 per cell) plus 4 Gaussian hot
// spots (peak 0.4 per cell, width 2 cells) at random places; the UAV sits
// in the middle of an explored disk of radius 4 cells near the south-west
// corner (a search under way). Other scenarios for the sweep: "smooth" (no
// hot spots, nothing explored, like scenario A) and "spiky" (12 narrow hot
// spots, peak 2, width 1 cell).
//
// Speed against a reference: BM_PlannerVsFrozen runs this planner and the
// frozen copy of the planner before the second speed pass (frozen_planner.hpp)
// on the same problem in the same process, interleaved, and reports both
// plans/s (thread CPU time) and their ratio. Instructions per plan:
//   valgrind --tool=callgrind --toggle-collect='sarrt::plan_mcts*' (or
//   'frozen_planner::detail::plan_mcts*') bench_planner
//   --benchmark_filter='BM_PlannerVsFrozen/jump:1' --benchmark_min_time=0.05
// then Ir / plans (both print plans_per_call).
//
// Run: build/<dir>/bench/bench_planner [--benchmark_filter=...]
// Throughput is the median of 5 repetitions; quality and sweep figures are
// medians over 5 belief maps (x 1 planner seed), printed as counters:
//   cost        expected cost of the chosen plan (person-minutes)
//   gain        greedy-plan cost minus chosen-plan cost (person-minutes; the
//               greedy plan is what the planner returns at zero budget)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <time.h>

#include "frozen_planner.hpp"
#include "sarrt/planner.hpp"

namespace {

using namespace sarrt;

PlannerState g_state;

struct Instance {
  std::int32_t nx = 50, ny = 33;
  double hx = 80.0, hy = 81.8, speed = 10.0;
  std::vector<double> mu, T;
  std::vector<std::uint8_t> explored;
  std::int32_t uav = 0;
  PlannerInput input() const {
    return PlannerInput{nx, ny, hx, hy, mu.data(), T.data(), explored.data(), uav, -1, speed};
  }
};

enum Scenario { kRealistic = 0, kSmooth = 1, kSpiky = 2 };

Instance make_instance(Scenario sc, std::uint32_t seed) {
  Instance I;
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double bt[5] = {1.0, 2.0, 0.5, 0.5, 0.75};
  const int nhot = sc == kRealistic ? 4 : sc == kSpiky ? 12 : 0;
  const double peak = sc == kSpiky ? 2.0 : 0.4, w2 = sc == kSpiky ? 1.0 : 4.0;
  std::vector<double> hx(nhot), hy(nhot);
  for (int h = 0; h < nhot; ++h) {
    hx[h] = U(gen) * 50.0;
    hy[h] = U(gen) * 33.0;
  }
  const double ph = U(gen) * 6.0;
  for (int j = 0; j < 33; ++j)
    for (int i = 0; i < 50; ++i) {
      // smooth part: products of slow waves (sin/cos only in the bench)
      double m = 0.03 + 0.02 * std::sin(i * 0.21 + ph) * std::cos(j * 0.17 + 0.4 * ph);
      for (int h = 0; h < nhot; ++h) {
        const double dx = i - hx[h], dy = j - hy[h];
        m += peak * std::exp(-(dx * dx + dy * dy) / (2.0 * w2));
      }
      I.mu.push_back(m);
      I.T.push_back(bt[gen() % 5]);
      const double dx = i - 6.0, dy = j - 6.0;
      I.explored.push_back(sc != kSmooth && dx * dx + dy * dy < 16.0 ? 1 : 0);
    }
  I.uav = 6 * 50 + 6;
  return I;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::uint64_t late_clock(void*) { return 2; }

/// The planner's answer at zero budget (deadline already passed): its greedy plan.
Plan zero_budget(const Instance& I, const PlannerOptions& o) {
  static PlannerState st;
  planner_reset(st, 0);
  const Clock clk{&late_clock, nullptr};
  Plan z;
  (void)plan_mcts(I.input(), o, st, Budget{0, 1}, &clk, &z);
  return z;
}

PlannerOptions opts(bool jump, double c = -1.0) {
  PlannerOptions o = jump ? default_mcts_jump_options() : default_mcts_options();
  if (c >= 0.0) o.exploration = c;
  return o;
}

// Plans (full horizon-20 evaluations) per second, one call of 100k iterations.
void BM_PlansPerSecond(benchmark::State& st) {
  const bool jump = st.range(0) != 0;
  const Instance I = make_instance(kRealistic, 1);
  const PlannerInput in = I.input();
  Plan p;
  std::int64_t plans = 0;
  planner_reset(g_state, 1);
  for (auto _ : st) {
    if (plan_mcts(in, opts(jump), g_state, Budget{100000, 0}, nullptr, &p) != Status::kOk)
      st.SkipWithError("plan_mcts failed");
    g_state.prev_length = 0;  // same problem every call: no warm start
    plans += p.diag.plans_evaluated;
    benchmark::DoNotOptimize(p.expected_cost);
  }
  st.counters["plans_per_s"] = benchmark::Counter(static_cast<double>(plans), benchmark::Counter::kIsRate);
  st.counters["nodes_used"] = p.diag.nodes_used;
}
BENCHMARK(BM_PlansPerSecond)->ArgName("jump")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)
    ->Repetitions(5)->ReportAggregatesOnly(true);

std::uint64_t cpu_ns() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

frozen_planner::State g_frozen;

// This planner and the frozen reference, one call of 100k iterations each per
// benchmark iteration, interleaved (same load for both). Counters: plans/s of
// each (thread CPU time), speedup = new / frozen, and plans per call.
void BM_PlannerVsFrozen(benchmark::State& st) {
  const bool jump = st.range(0) != 0;
  const Instance I = make_instance(kRealistic, 1);
  const PlannerInput in = I.input();
  Plan p, q;
  std::int64_t plans = 0, fplans = 0;
  std::uint64_t ns = 0, fns = 0;
  planner_reset(g_state, 1);
  frozen_planner::reset(g_frozen, 1);
  for (auto _ : st) {
    const std::uint64_t t0 = cpu_ns();
    if (plan_mcts(in, opts(jump), g_state, Budget{100000, 0}, nullptr, &p) != Status::kOk)
      st.SkipWithError("plan_mcts failed");
    const std::uint64_t t1 = cpu_ns();
    if (frozen_planner::plan_mcts(in, opts(jump), g_frozen, Budget{100000, 0}, nullptr, &q) != Status::kOk)
      st.SkipWithError("frozen plan_mcts failed");
    const std::uint64_t t2 = cpu_ns();
    g_state.prev_length = 0;  // same problem every call: no warm start
    g_frozen.prev_length = 0;
    ns += t1 - t0;
    fns += t2 - t1;
    plans += p.diag.plans_evaluated;
    fplans += q.diag.plans_evaluated;
    benchmark::DoNotOptimize(p.expected_cost);
    benchmark::DoNotOptimize(q.expected_cost);
  }
  const double r = static_cast<double>(plans) / (static_cast<double>(ns) * 1e-9);
  const double fr = static_cast<double>(fplans) / (static_cast<double>(fns) * 1e-9);
  st.counters["plans_per_s"] = r;
  st.counters["frozen_plans_per_s"] = fr;
  st.counters["speedup"] = r / fr;
  st.counters["plans_per_call"] = static_cast<double>(p.diag.plans_evaluated);
  st.counters["frozen_plans_per_call"] = static_cast<double>(q.diag.plans_evaluated);
}
BENCHMARK(BM_PlannerVsFrozen)->ArgName("jump")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)
    ->Repetitions(5)->ReportAggregatesOnly(true);

// Decision quality against the iteration budget (deterministic: one pass).
void BM_CostVsIterations(benchmark::State& st) {
  const bool jump = st.range(0) != 0;
  const std::int64_t its = st.range(1);
  std::vector<double> cost, gain;
  for (auto _ : st) {
    for (std::uint32_t seed = 1; seed <= 5; ++seed) {
      const Instance I = make_instance(kRealistic, seed);
      Plan p;
      planner_reset(g_state, seed);
      (void)plan_mcts(I.input(), opts(jump), g_state, Budget{its, 0}, nullptr, &p);
      cost.push_back(p.expected_cost);
      gain.push_back(zero_budget(I, opts(jump)).expected_cost - p.expected_cost);
    }
  }
  st.counters["cost"] = median(cost);
  st.counters["gain"] = median(gain);
}
BENCHMARK(BM_CostVsIterations)->ArgNames({"jump", "iters"})
    ->ArgsProduct({{0, 1}, {1000, 10000, 100000, 1000000}})->Iterations(1)->Unit(benchmark::kMillisecond);

// Baselines on the same maps, for scale.
void BM_BaselineCost(benchmark::State& st) {
  std::vector<double> cost;
  for (auto _ : st) {
    for (std::uint32_t seed = 1; seed <= 5; ++seed) {
      const Instance I = make_instance(kRealistic, seed);
      Plan p;
      if (st.range(0) == 0)
        (void)plan_greedy(I.input(), opts(false), &p);
      else
        (void)plan_lawnmower(I.input(), opts(false), &p);
      cost.push_back(p.expected_cost);
    }
  }
  st.counters["cost"] = median(cost);
}
BENCHMARK(BM_BaselineCost)->ArgName("lawnmower")->Arg(0)->Arg(1)->Iterations(1);

// Exploration-constant sweep: gain over the zero-budget plan at 100k
// iterations, MCTSJump, per scenario (median over 9 maps); c = range(0) / 1000.
void BM_ExplorationSweep(benchmark::State& st) {
  const double c = static_cast<double>(st.range(0)) / 1000.0;
  const Scenario sc = static_cast<Scenario>(st.range(1));
  std::vector<double> gain, cost;
  for (auto _ : st) {
    for (std::uint32_t seed = 1; seed <= 9; ++seed) {
      const Instance I = make_instance(sc, 100 + seed);
      Plan p;
      planner_reset(g_state, seed);
      (void)plan_mcts(I.input(), opts(true, c), g_state, Budget{100000, 0}, nullptr, &p);
      gain.push_back(zero_budget(I, opts(true, c)).expected_cost - p.expected_cost);
      cost.push_back(p.expected_cost);
    }
  }
  st.counters["gain"] = median(gain);
  st.counters["cost"] = median(cost);
}
BENCHMARK(BM_ExplorationSweep)->ArgNames({"c_milli", "scenario"})
    ->ArgsProduct({{0, 30, 100, 200, 300, 1000, 3000}, {kRealistic, kSmooth, kSpiky}})
    ->Iterations(1)->Unit(benchmark::kMillisecond);

// Expansion-threshold sweep: MCTSJump, realistic maps (median over 9),
// 100k iterations; a leaf gets children after range(0) visits.
void BM_ExpandSweep(benchmark::State& st) {
  std::vector<double> gain;
  for (auto _ : st) {
    for (std::uint32_t seed = 1; seed <= 9; ++seed) {
      const Instance I = make_instance(kRealistic, 200 + seed);
      PlannerOptions o = opts(true);
      o.expand_visits = static_cast<std::int32_t>(st.range(0));
      Plan p;
      planner_reset(g_state, seed);
      (void)plan_mcts(I.input(), o, g_state, Budget{st.range(1), 0}, nullptr, &p);
      gain.push_back(zero_budget(I, o).expected_cost - p.expected_cost);
    }
  }
  st.counters["gain"] = median(gain);
}
BENCHMARK(BM_ExpandSweep)->ArgNames({"expand_visits", "iters"})
    ->ArgsProduct({{1, 2, 4, 8, 16}, {10000, 100000}})->Iterations(1)->Unit(benchmark::kMillisecond);

std::uint64_t mono_ns(void* ctx) {
  timespec ts;
  clock_gettime(ctx ? CLOCK_THREAD_CPUTIME_ID : CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

// Deadline on a real clock: range(0) microseconds of budget per decision;
// range(1) = 0: CLOCK_MONOTONIC (wall: includes preemption by other
// processes), 1: CLOCK_THREAD_CPUTIME_ID (this thread's CPU time: the
// planner's own overshoot). Counters: overshoot past the deadline (median and
// max over the calls, microseconds) and the iterations per call (median).
void BM_Deadline(benchmark::State& st) {
  const Instance I = make_instance(kRealistic, 1);
  static int cpu_tag;
  void* ctx = st.range(1) ? &cpu_tag : nullptr;
  const Clock clk{&mono_ns, ctx};
  std::vector<double> over, its;
  Plan p;
  planner_reset(g_state, 1);
  for (auto _ : st) {
    const std::uint64_t deadline = mono_ns(ctx) + static_cast<std::uint64_t>(st.range(0)) * 1000ull;
    (void)plan_mcts(I.input(), opts(true), g_state, Budget{0, deadline}, &clk, &p);
    const std::uint64_t now = mono_ns(ctx);
    over.push_back(now > deadline ? static_cast<double>(now - deadline) * 1e-3 : -static_cast<double>(deadline - now) * 1e-3);
    its.push_back(static_cast<double>(p.diag.iterations));
    g_state.prev_length = 0;
  }
  st.counters["overshoot_us_median"] = median(over);
  st.counters["overshoot_us_max"] = *std::max_element(over.begin(), over.end());
  st.counters["iterations_median"] = median(its);
}
BENCHMARK(BM_Deadline)->ArgNames({"budget_us", "cpu_clock"})
    ->ArgsProduct({{0, 100, 1000, 10000, 100000}, {0, 1}})
    ->Iterations(20)->Unit(benchmark::kMillisecond);

// Decision probe (docs/planner.md): the UAV follows MCTSJump (defaults, 10,000
// plans) for 60 decisions on a realistic map (seed = range(0)); at each
// decision greedy's 20-step plan and MCTSJump's are costed in J. Counters:
// decisions where both choose the same first cell, where greedy's plan is
// cheaper in J, the median J gap (greedy - MCTSJump, % of MCTSJump's J) and
// the median share of the cost-to-go in J (%).
void BM_GreedyVsMctsJumpDecisions(benchmark::State& st) {
  Instance I = make_instance(kRealistic, static_cast<std::uint32_t>(st.range(0)));
  std::vector<double> gap, share;
  int same = 0, cheaper = 0;
  for (auto _ : st) {
    planner_reset(g_state, 1);
    for (int k = 0; k < 60; ++k) {
      Plan p, g;
      if (plan_mcts(I.input(), opts(true), g_state, Budget{10000, 0}, nullptr, &p) != Status::kOk ||
          plan_greedy(I.input(), opts(true), &g) != Status::kOk) {
        st.SkipWithError("planner failed");
        return;
      }
      same += p.action.cell == g.action.cell;
      cheaper += g.expected_cost < p.expected_cost;
      gap.push_back(100.0 * (g.expected_cost - p.expected_cost) / p.expected_cost);
      share.push_back(100.0 * p.cost_to_go / p.expected_cost);
      I.uav = p.action.cell;
      if (p.action.kind != ActionKind::kFlyThrough) I.explored[I.uav] = 1;
    }
  }
  st.counters["same_first_of_60"] = same;
  st.counters["greedy_cheaper_of_60"] = cheaper;
  st.counters["gap_pct_median"] = median(gap);
  st.counters["ctg_share_pct_median"] = median(share);
}
BENCHMARK(BM_GreedyVsMctsJumpDecisions)->ArgName("seed")->Arg(1)->Arg(2)->Arg(3)->Iterations(1)
    ->Unit(benchmark::kMillisecond);

void BM_StateSize(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(sizeof(PlannerState));
  st.counters["sizeof_PlannerState"] = static_cast<double>(sizeof(PlannerState));
  st.counters["sizeof_node_pool"] = static_cast<double>(sizeof(g_state.nodes));
  st.counters["kMaxNodes"] = kMaxNodes;
}
BENCHMARK(BM_StateSize)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
