// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The knowledge-gradient choice (sarrt/knowledge_gradient.hpp) against
// independent oracles, on the committed packs (every target runs it):
// - Cov(eta_j, eta_c) of laplace_eta_cov against A P^-1 A' of the dense
//   Laplace of support/dense_laplace (Eigen, P from the model's definition);
// - the shift b_j = Cov(j, c) kg_shift_scale(v_c, W): b_j^2 must be the drop
//   of Var(eta_j) after the rank-one update P + W a_c a_c' (dense inverse);
// - at the runtime, b_c against eta_var and the expected Fisher information
//   recomputed from the belief map (nbar_c = mu_c / q_c);
// - the Gauss-Hermite value against a brute-force Monte Carlo of (Z, Z2);
// - the martingale property: with one follow-up the max is linear, so V must
//   be (mu_c + mu_j) / (t_uc + t_j) however large the shifts;
// - V_CE of knowledge_gradient_scores against an independent brute-force
//   two-step rate over every unexplored cell, and V >= V_CE (Jensen);
// - the planner option, bad input (nothing written).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "alloc_guard.hpp"
#include "bits_hash.hpp"
#include "fitted_part.hpp"
#include "pack_part.hpp"
#include "pack_problem.hpp"
#include "sarrt/belief.hpp"
#include "sarrt/knowledge_gradient.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/rt.hpp"

namespace {

using sarrt::Status;
using sarrt_test::NoAllocGuard;

using Fitted = sarrt_test::FittedPart;
Fitted fitted(int part) { return sarrt_test::fitted_lap6x5(part); }

TEST(KnowledgeGradient, CovColumnsMatchTheDenseInverse) {
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE(part);
    Fitted f = fitted(part);
    const int N = f.b->model.n_cells;
    const Eigen::MatrixXd C = f.A * f.dense.cov * f.A.transpose();  // Cov(eta)
    std::vector<double> cov(static_cast<size_t>(N));
    double err = 0.0;
    for (int c = 0; c < N; ++c) {
      {
        NoAllocGuard g;
        ASSERT_EQ(sarrt::laplace_eta_cov(f.b->model, *f.b->d, *f.post, c, *f.b->s, cov.data()), Status::kOk);
      }
      for (int j = 0; j < N; ++j)
        err = std::max(err, std::fabs(cov[static_cast<size_t>(j)] - C(j, c)) / std::sqrt(C(j, j) * C(c, c)));
    }
    std::printf("part %d: max |Cov(eta_j, eta_c) - A P^-1 A'| / sd sd = %.2e\n", part, err);
    EXPECT_LT(err, 1e-7);
  }
}

TEST(KnowledgeGradient, ShiftSquaredIsTheRankOneVarianceDrop) {
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE(part);
    Fitted f = fitted(part);
    const int N = f.b->model.n_cells;
    const Eigen::MatrixXd P = f.dense.cov.inverse();
    const Eigen::MatrixXd C = f.A * f.dense.cov * f.A.transpose();
    std::vector<double> cov(static_cast<size_t>(N));
    double err = 0.0;
    for (int c : {0, 7, 17, 29})
      for (double W : {0.05, 1.3, 40.0}) {
        ASSERT_EQ(sarrt::laplace_eta_cov(f.b->model, *f.b->d, *f.post, c, *f.b->s, cov.data()), Status::kOk);
        const double scale = sarrt::kg_shift_scale(cov[static_cast<size_t>(c)], W);
        const Eigen::VectorXd a = f.A.row(c).transpose();
        const Eigen::MatrixXd P2 = P + W * a * a.transpose();
        const Eigen::MatrixXd C2 = f.A * P2.inverse() * f.A.transpose();
        for (int j = 0; j < N; ++j) {
          const double b = cov[static_cast<size_t>(j)] * scale;
          err = std::max(err, std::fabs(b * b - (C(j, j) - C2(j, j))) / C(j, j));
        }
      }
    std::printf("part %d: max |b_j^2 - (Var - Var after P + W a a')| / Var = %.2e\n", part, err);
    EXPECT_LT(err, 1e-8);
  }
}

// ---- the value

// mu_j(Z, Z2) of the header, written out from the definitions.
double belief_after(const sarrt::KgTarget& g, bool injury, double z, double z2) {
  double m = g.mu * std::exp(g.b0 * z - 0.5 * g.b0 * g.b0);
  if (injury) {
    const double q0 = sarrt::expected_logistic(g.m1, g.v1);
    m *= sarrt::expected_logistic(g.m1 + g.b1 * z2, std::max(g.v1 - g.b1 * g.b1, 0.0)) / q0;
  }
  return m;
}

std::vector<sarrt::KgTarget> some_targets(int n, double shift) {
  std::vector<sarrt::KgTarget> t(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    sarrt::KgTarget& g = t[static_cast<size_t>(j)];
    g.mu = 0.2 + 0.9 * std::fabs(std::sin(1.7 * j + 0.3));
    g.t = 1.0 + 0.6 * j + 0.5 * std::cos(0.9 * j);
    g.b0 = shift * (0.3 + 0.8 * std::fabs(std::cos(2.3 * j))) * (j % 3 == 0 ? -1.0 : 1.0);
    g.m1 = -1.0 + 0.3 * j;
    g.v1 = 0.4 + 0.1 * (j % 5);
    g.b1 = std::min(shift, 1.0) * 0.9 * std::sqrt(g.v1) * (j % 2 == 0 ? 1.0 : -0.6);  // b1^2 <= v1
  }
  return t;
}

TEST(KnowledgeGradient, QuadratureMatchesMonteCarlo) {
  constexpr int kDraws = 400000;
  for (bool injury : {false, true})
    for (int n : {3, 12}) {
      SCOPED_TRACE(injury ? "injury" : "persons");
      SCOPED_TRACE(n);
      const std::vector<sarrt::KgTarget> t = some_targets(n, 1.0);
      const double mu_c = 0.4, t_uc = 2.0;
      double v = 0.0;
      ASSERT_EQ(sarrt::kg_two_step_value(mu_c, t_uc, t.data(), n, injury, &v), Status::kOk);
      std::mt19937_64 rng(12345);
      std::normal_distribution<double> nd;
      double s = 0.0, s2 = 0.0;
      for (int r = 0; r < kDraws; ++r) {
        const double z = nd(rng), z2 = nd(rng);
        double best = -1.0;
        for (const sarrt::KgTarget& g : t) best = std::max(best, (mu_c + belief_after(g, injury, z, z2)) / (t_uc + g.t));
        s += best;
        s2 += best * best;
      }
      const double m = s / kDraws, se = std::sqrt((s2 / kDraws - m * m) / kDraws);
      std::printf("%s, %2d targets: GH %.6f, Monte Carlo %.6f +- %.6f (%.2f SE)\n", injury ? "injury " : "persons", n, v,
                  m, se, (v - m) / se);
      // The integrand is a max (kinks): the rule is not exact, 0.3 % of V
      // on top of the Monte Carlo error.
      EXPECT_LT(std::fabs(v - m), 4.0 * se + 3e-3 * m);
    }
}

TEST(KnowledgeGradient, OneFollowUpKeepsTheExpectation) {
  // One follow-up: the max is linear in mu_j(Z, Z2), so V = (mu_c + E
  // mu_j(Z, Z2)) / (t_uc + t_j) and E mu_j(Z, Z2) = mu_j (martingale).
  const std::vector<sarrt::KgTarget> all = some_targets(8, 1.5);
  double worst = 0.0;
  for (bool injury : {false, true})
    for (const sarrt::KgTarget& g : all) {
      double v = 0.0;
      ASSERT_EQ(sarrt::kg_two_step_value(0.3, 1.5, &g, 1, injury, &v), Status::kOk);
      const double want = (0.3 + g.mu) / (1.5 + g.t);
      worst = std::max(worst, std::fabs(v / want - 1.0));
    }
  std::printf("one follow-up, shifts up to %.2f: max |V / ((mu_c + mu_j) / t) - 1| = %.2e\n", 1.5 * 1.1, worst);
  EXPECT_LT(worst, 1e-5);
}

TEST(KnowledgeGradient, ValueRefusesBadInputAndWritesNothing) {
  std::vector<sarrt::KgTarget> t = some_targets(4, 1.0);
  double v = -7.0;
  EXPECT_EQ(sarrt::kg_two_step_value(0.3, 1.0, t.data(), 4, true, nullptr), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::kg_two_step_value(0.3, 1.0, nullptr, 4, true, &v), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::kg_two_step_value(0.3, 1.0, t.data(), sarrt::kKgTargets + 1, true, &v), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::kg_two_step_value(0.3, 1.0, t.data(), -1, true, &v), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::kg_two_step_value(-0.3, 1.0, t.data(), 4, true, &v), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::kg_two_step_value(0.3, 0.0, t.data(), 4, true, &v), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::kg_two_step_value(std::nan(""), 1.0, t.data(), 4, true, &v), Status::kInvalidArgument);
  t[2].t = -1.0;
  EXPECT_EQ(sarrt::kg_two_step_value(0.3, 1.0, t.data(), 4, true, &v), Status::kInvalidArgument);
  t = some_targets(4, 1.0);
  t[1].v1 = -0.1;
  EXPECT_EQ(sarrt::kg_two_step_value(0.3, 1.0, t.data(), 4, true, &v), Status::kInvalidArgument);
  EXPECT_EQ(v, -7.0);
  EXPECT_EQ(sarrt::kg_two_step_value(0.3, 1.0, t.data(), 4, false, &v), Status::kOk);  // v1 unused
  EXPECT_TRUE(std::isnan(sarrt::kg_shift_scale(-1.0, 1.0)));
  EXPECT_TRUE(std::isnan(sarrt::kg_shift_scale(1.0, std::nan(""))));
  Fitted f = fitted(0);
  std::vector<double> cov(static_cast<size_t>(f.b->model.n_cells), -7.0);
  EXPECT_EQ(sarrt::laplace_eta_cov(f.b->model, *f.b->d, *f.post, -1, *f.b->s, cov.data()), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::laplace_eta_cov(f.b->model, *f.b->d, *f.post, f.b->model.n_cells, *f.b->s, cov.data()),
            Status::kInvalidArgument);
  EXPECT_EQ(sarrt::laplace_eta_cov(f.b->model, *f.b->d, *f.post, 0, *f.b->s, f.b->s->g), Status::kInvalidArgument);
  auto invalid = f.b->fresh();
  EXPECT_EQ(sarrt::laplace_eta_cov(f.b->model, *f.b->d, *invalid, 0, *f.b->s, cov.data()), Status::kInvalidArgument);
  for (double x : cov) EXPECT_EQ(x, -7.0);
}

// ---- runtime level

std::unique_ptr<sarrt::Workspace> mission(const sarrt::Options& opt, int visits) {
  return sarrt_test::rt16x12_mission(opt, visits);
}

// The pack's geometry, read from the pack itself.
struct Geometry {
  int nx = 0, ny = 0;
  double hx = 0, hy = 0, speed = 0;
  std::vector<double> T;
  double flight(int a, int b) const {
    const double dx = (b % nx - a % nx) * hx, dy = (b / nx - a / nx) * hy;
    return std::sqrt(dx * dx + dy * dy) / speed / 60.0;
  }
};
Geometry geometry() {
  auto part = sarrt_test::part_of("rt16x12", 0);
  Geometry g;
  const sarrt::MissionInfo& m = *part->view.mission;
  g.nx = static_cast<int>(m.nx), g.ny = static_cast<int>(m.ny), g.hx = m.hx, g.hy = m.hy, g.speed = m.speed_mps;
  g.T.assign(part->view.explore_time, part->view.explore_time + g.nx * g.ny);
  return g;
}

TEST(KnowledgeGradient, RuntimeShiftOfTheObservedCellMatchesItsVariance) {
  auto ws = mission(sarrt::default_options(), 12);
  const int N = sarrt::num_cells(*ws);
  ASSERT_EQ(sarrt::num_parts(*ws), 2);
  const double* mu = sarrt::belief(*ws);
  std::vector<double> b(static_cast<size_t>(N));
  double worst = 0.0;
  int checked = 0;
  for (int c = 0; c < N; c += 13) {
    if (sarrt::explored(*ws, c)) continue;
    // nbar_c = A_c E[exp(eta_c)] = mu_c / q_c; W0 = nbar, W1 = nbar q (1 - q).
    const double q = sarrt::expected_logistic(sarrt::eta_mean(*ws, 1)[c], sarrt::eta_var(*ws, 1)[c]);
    const double nbar = mu[c] / q;
    for (int part = 0; part < 2; ++part) {
      {
        NoAllocGuard g;
        ASSERT_EQ(sarrt::knowledge_gradient_shift(*ws, part, c, b.data()), Status::kOk);
      }
      const double v = sarrt::eta_var(*ws, part)[c];
      const double W = part == 0 ? nbar : nbar * q * (1.0 - q);
      const double want = v * std::sqrt(W / (1.0 + v * W));
      worst = std::max(worst, std::fabs(b[static_cast<size_t>(c)] / want - 1.0));
      ++checked;
    }
  }
  std::printf("%d cells x parts: max |b_c / (v_c sqrt(W / (1 + v_c W))) - 1| = %.2e\n", checked, worst);
  EXPECT_GT(checked, 10);
  // eta_var is the selected inverse at the update's last Newton point, the
  // shift uses the factor at the stored mode: they agree to the Newton
  // tolerance (1.2e-6 seen), not to rounding.
  EXPECT_LT(worst, 1e-5);
}

// The certainty-equivalent two-step rate of candidate c from the UAV's cell
// u, by brute force over every unexplored j != c:
// max_j (mu_c + mu_j) / (t_uc + t_cj).
double brute_two_step_rate(const sarrt::Workspace& ws, const Geometry& G, int u, int c) {
  const double* mu = sarrt::belief(ws);
  const double t_uc = G.flight(u, c) + G.T[static_cast<size_t>(c)];
  double best = 0.0;
  for (int j = 0; j < sarrt::num_cells(ws); ++j)
    if (j != c && !sarrt::explored(ws, j))
      best = std::max(best, (mu[c] + mu[j]) / (t_uc + G.flight(c, j) + G.T[static_cast<size_t>(j)]));
  return best;
}

// The same plan, step for step (fields, not bytes: PlanStep has padding).
void expect_same_steps(const sarrt::Plan& a, const sarrt::Plan& b) {
  ASSERT_EQ(a.length, b.length);
  for (int k = 0; k < a.length; ++k) {
    EXPECT_EQ(a.steps[k].cell, b.steps[k].cell) << k;
    EXPECT_EQ(a.steps[k].kind, b.steps[k].kind) << k;
    EXPECT_EQ(a.steps[k].t_start, b.steps[k].t_start) << k;
    EXPECT_EQ(a.steps[k].t_end, b.steps[k].t_end) << k;
  }
}

TEST(KnowledgeGradient, CertaintyEquivalentValueIsTheBruteForceTwoStepRate) {
  auto ws = mission(sarrt::default_options(), 12);
  ASSERT_EQ(sarrt::move_to(*ws, 77), Status::kOk);
  const Geometry G = geometry();
  const int N = sarrt::num_cells(*ws), u = sarrt::diagnostics(*ws).uav_cell;
  const double* mu = sarrt::belief(*ws);
  sarrt::KgScores ce{}, kg{};
  {
    NoAllocGuard g;
    ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, 2, &ce), Status::kOk);
    ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, 1, &kg), Status::kOk);
  }
  ASSERT_EQ(ce.n, sarrt::kKgCandidates);
  // The candidates: the best greedy rates from the UAV, best first.
  std::vector<double> rate;
  for (int c = 0; c < N; ++c)
    if (!sarrt::explored(*ws, c)) rate.push_back(mu[c] / (G.flight(u, c) + G.T[static_cast<size_t>(c)]));
  std::sort(rate.rbegin(), rate.rend());
  double worst = 0.0;
  for (int i = 0; i < ce.n; ++i) {
    const int c = ce.cell[i];
    EXPECT_EQ(kg.cell[i], c);
    const double t_uc = G.flight(u, c) + G.T[static_cast<size_t>(c)];
    EXPECT_NEAR(mu[c] / t_uc, rate[static_cast<size_t>(i)], 1e-15 * rate[0]);
    const double best = brute_two_step_rate(*ws, G, u, c);
    worst = std::max(worst, std::fabs(ce.value[i] / best - 1.0));
    // Jensen: E max >= max E.
    EXPECT_GE(kg.value[i], ce.value[i] * (1.0 - 1e-12));
  }
  std::printf("V_CE against the brute-force two-step rate over every cell: max relative error %.2e; KG best %d "
              "(V %.4g), CE best %d (V %.4g), greedy %d\n",
              worst, kg.cell[kg.best], kg.value[kg.best], ce.cell[ce.best], ce.value[ce.best], ce.cell[0]);
  EXPECT_LT(worst, 1e-12);
  for (int i = 0; i < ce.n; ++i) EXPECT_LE(ce.value[i], ce.value[ce.best]);
}

// After the first cell the plan is greedy's: each step has the best
// mu / (flight + T) among the cells not yet taken.
void expect_greedy_after_first(const sarrt::Workspace& ws, const sarrt::Plan& p) {
  const Geometry G = geometry();
  const int N = sarrt::num_cells(ws);
  const double* mu = sarrt::belief(ws);
  std::vector<char> taken(static_cast<size_t>(N), 0);
  taken[static_cast<size_t>(p.steps[0].cell)] = 1;
  for (int k = 1; k < p.length; ++k) {
    const int from = p.steps[k - 1].cell, c = p.steps[k].cell;
    double best = 0.0;
    for (int j = 0; j < N; ++j)
      if (!taken[static_cast<size_t>(j)] && !sarrt::explored(ws, j))
        best = std::max(best, mu[j] / (G.flight(from, j) + G.T[static_cast<size_t>(j)]));
    EXPECT_NEAR(mu[c] / (G.flight(from, c) + G.T[static_cast<size_t>(c)]), best, 1e-12 * best);
    taken[static_cast<size_t>(c)] = 1;
  }
}

// knowledge_gradient_scores' `must` (MCTSJump's own cell): a cell outside
// the best greedy rates takes the last place, scored as every candidate (its
// V_CE against the brute-force two-step rate); the others keep their places
// and values; a cell already ranked changes nothing.
TEST(KnowledgeGradient, MustCellTakesTheLastPlace) {
  auto ws = mission(sarrt::default_options(), 12);
  ASSERT_EQ(sarrt::move_to(*ws, 77), Status::kOk);
  const Geometry G = geometry();
  const int N = sarrt::num_cells(*ws), u = sarrt::diagnostics(*ws).uav_cell;
  const double* mu = sarrt::belief(*ws);
  int must = -1;  // the unexplored cell of lowest greedy rate
  for (int c = 0; c < N; ++c) {
    if (sarrt::explored(*ws, c)) continue;
    const double r = mu[c] / (G.flight(u, c) + G.T[static_cast<size_t>(c)]);
    if (must < 0 || r < mu[must] / (G.flight(u, must) + G.T[static_cast<size_t>(must)])) must = c;
  }
  for (int mode : {1, 2}) {
    SCOPED_TRACE(mode);
    sarrt::KgScores plain{}, with{}, ranked{};
    ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, mode, &plain), Status::kOk);
    ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, mode, &with, must), Status::kOk);
    ASSERT_EQ(plain.n, sarrt::kKgCandidates);
    ASSERT_EQ(with.n, plain.n);
    const int last = with.n - 1;
    for (int i = 0; i < last; ++i) {
      EXPECT_EQ(with.cell[i], plain.cell[i]);
      EXPECT_EQ(with.value[i], plain.value[i]);
    }
    EXPECT_EQ(with.cell[last], must);
    const double t_uc = G.flight(u, must) + G.T[static_cast<size_t>(must)];
    EXPECT_NEAR(with.rate[last], mu[must] / t_uc, 1e-15 * with.rate[0]);
    const double best = brute_two_step_rate(*ws, G, u, must);
    if (mode == 2) EXPECT_NEAR(with.value[last], best, 1e-12 * best);
    if (mode == 1) EXPECT_GE(with.value[last], best * (1.0 - 1e-12));  // Jensen
    ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, mode, &ranked, plain.cell[3]), Status::kOk);
    ASSERT_EQ(ranked.n, plain.n);
    EXPECT_EQ(ranked.best, plain.best);
    for (int i = 0; i < plain.n; ++i) {
      EXPECT_EQ(ranked.cell[i], plain.cell[i]);
      EXPECT_EQ(ranked.value[i], plain.value[i]);
    }
  }
}

TEST(KnowledgeGradient, PlannerOptionExploresTheBestCandidateThenGreedy) {
  for (int mode : {1, 2}) {
    SCOPED_TRACE(mode);
    sarrt::Options opt = sarrt::default_options();
    opt.strategy = sarrt::Strategy::kGreedy;
    auto ws0 = mission(opt, 10);
    opt.knowledge_gradient = mode;
    auto ws = mission(opt, 10);
    const int N = sarrt::num_cells(*ws);
    const std::vector<double> belief0(sarrt::belief(*ws), sarrt::belief(*ws) + N);
    sarrt::KgScores sc{};
    ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, mode, &sc), Status::kOk);
    sarrt::Plan p{}, g{}, again{};
    {
      NoAllocGuard guard;
      ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{100, 0}, nullptr, &p), Status::kOk);
    }
    ASSERT_EQ(sarrt::plan(*ws0, sarrt::Budget{100, 0}, nullptr, &g), Status::kOk);
    EXPECT_EQ(p.action.cell, sc.cell[sc.best]);
    EXPECT_EQ(g.action.cell, sc.cell[0]);  // plain greedy: the best rate
    ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{100, 0}, nullptr, &again), Status::kOk);
    expect_same_steps(p, again);
    expect_greedy_after_first(*ws, p);
    for (int c = 0; c < N; ++c) EXPECT_EQ(sarrt::belief(*ws)[c], belief0[static_cast<size_t>(c)]);
  }
}

std::uint64_t late_clock(void*) { return 1000; }

TEST(KnowledgeGradient, PassedDeadlinePlansAsGreedy) {
  // rt.hpp: with a deadline the clock is read before each part's
  // factorization, and a passed deadline plans as greedy. In this state the
  // knowledge gradient leaves greedy's cell (checked first, so the test can
  // fail), and a deadline already passed gives greedy's plan step for step.
  sarrt::Options opt = sarrt::default_options();
  opt.strategy = sarrt::Strategy::kGreedy;
  auto ws0 = mission(opt, 10);
  opt.knowledge_gradient = 1;
  auto ws = mission(opt, 10);
  sarrt::KgScores sc{};
  ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, 1, &sc), Status::kOk);
  ASSERT_NE(sc.best, 0) << "the knowledge gradient keeps greedy's cell here: the test could not fail";
  const sarrt::Clock late{late_clock, nullptr};
  sarrt::Plan p{}, g{}, free_run{};
  ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{0, 10}, &late, &p), Status::kOk);
  ASSERT_EQ(sarrt::plan(*ws0, sarrt::Budget{0, 10}, &late, &g), Status::kOk);
  EXPECT_EQ(p.action.cell, sc.cell[0]);
  expect_same_steps(p, g);
  ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{100, 0}, nullptr, &free_run), Status::kOk);  // no deadline: KG's cell
  EXPECT_EQ(free_run.action.cell, sc.cell[sc.best]);
}

// rt.hpp (Options::knowledge_gradient with MCTSJump): after the search, its
// own first cell is scored with the candidates; when it has the largest
// value the search's plan is returned unchanged, otherwise the plan explores
// the candidate of largest value and continues as greedy, with the search's
// diagnostics; a passed deadline keeps the search's plan. Along one mission
// (warm state) both cases must occur, so each branch is checked. A second
// search (one-action plans ranked by their mean R, which ignores the flight
// there) picks first cells outside the 12 best greedy rates in some of these
// states, so the runtime's path that passes its own cell as `must` runs too
// (2 of these 9 states; no heap). In none of them does the added cell win
// (nor in 61 states x horizons 1, 2, 3, 20 probed once), so the plan would
// be the same if the runtime did not pass it: that mutation is not caught
// here, only by MustCellTakesTheLastPlace at the scores' level.
TEST(KnowledgeGradient, MctsJumpKeepsItsPlanOnlyWhenItsOwnCellHasTheLargestValue) {
  struct Search {
    const char* name;
    std::int32_t horizon;
    sarrt::PlanObjective objective;
  };
  const sarrt::Options defaults = sarrt::default_options();
  const Search searches[] = {{"defaults", defaults.planner.horizon, defaults.planner.objective},
                             {"one-action mean", 1, sarrt::PlanObjective::kHorizonMean}};
  int own_added = 0, own_added_replaced = 0;
  for (const Search& search : searches) for (int mode : {1, 2}) {
    SCOPED_TRACE(search.name);
    SCOPED_TRACE(mode);
    int kept = 0, replaced = 0, deadline_checked = 0, added_here = 0;
    for (int visits = 0; visits <= 24; visits += 3) {
      SCOPED_TRACE(visits);
      sarrt::Options opt = sarrt::default_options();
      ASSERT_EQ(opt.strategy, sarrt::Strategy::kMctsJump);
      opt.planner.horizon = search.horizon;
      opt.planner.objective = search.objective;
      auto ws0 = mission(opt, visits);
      opt.knowledge_gradient = mode;
      auto ws = mission(opt, visits);
      sarrt::Plan j{}, p{};
      ASSERT_EQ(sarrt::plan(*ws0, sarrt::Budget{300, 0}, nullptr, &j), Status::kOk);
      const int own = j.action.kind != sarrt::ActionKind::kFlyThrough ? j.action.cell : -1;
      sarrt::KgScores sc{}, plain{};
      ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, mode, &sc, own), Status::kOk);
      ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, mode, &plain), Status::kOk);
      bool ranked = false;
      for (int i = 0; i < plain.n; ++i) ranked = ranked || plain.cell[i] == own;
      const bool added = own >= 0 && !ranked;
      if (added) {  // its own cell took the last place
        ++own_added;
        ++added_here;
        EXPECT_EQ(sc.cell[sc.n - 1], own);
      }
      {
        NoAllocGuard guard;
        ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{300, 0}, nullptr, &p), Status::kOk);
      }
      EXPECT_EQ(p.diag.iterations, j.diag.iterations);
      EXPECT_EQ(p.diag.nodes_used, j.diag.nodes_used);
      if (sc.cell[sc.best] == own) {
        ++kept;
        expect_same_steps(p, j);
        EXPECT_EQ(p.expected_cost, j.expected_cost);
        continue;
      }
      ++replaced;
      own_added_replaced += added ? 1 : 0;
      EXPECT_EQ(p.action.cell, sc.cell[sc.best]);
      EXPECT_NE(p.action.kind, sarrt::ActionKind::kFlyThrough);
      expect_greedy_after_first(*ws, p);
      // The same state with a deadline already passed: the search's plan.
      sarrt::Options opt0 = opt;
      opt0.knowledge_gradient = 0;
      auto ws0_late = mission(opt0, visits);
      auto ws_late = mission(opt, visits);
      const sarrt::Clock late{late_clock, nullptr};
      sarrt::Plan a{}, b{};
      ASSERT_EQ(sarrt::plan(*ws0_late, sarrt::Budget{0, 10}, &late, &a), Status::kOk);
      ASSERT_EQ(sarrt::plan(*ws_late, sarrt::Budget{0, 10}, &late, &b), Status::kOk);
      expect_same_steps(a, b);
      ++deadline_checked;
    }
    EXPECT_GT(kept, 0) << "MCTSJump's own cell never won: the kept branch is not checked";
    EXPECT_GT(replaced, 0) << "the knowledge gradient never left MCTSJump's cell: the test could not fail";
    EXPECT_GT(deadline_checked, 0);
    std::printf("%s, mode %d: kept %d, replaced %d, own cell added %d\n", search.name, mode, kept, replaced,
                added_here);
  }
  EXPECT_GT(own_added, 0) << "MCTSJump's own cell was always among the candidates: `must` is not exercised";
  EXPECT_GT(own_added_replaced, 0);
}

TEST(KnowledgeGradient, RuntimeRefusesBadArgumentsAndWritesNothing) {
  auto ws = mission(sarrt::default_options(), 3);
  const int N = sarrt::num_cells(*ws);
  std::vector<double> b(static_cast<size_t>(N), -7.0);
  EXPECT_EQ(sarrt::knowledge_gradient_shift(*ws, 0, 0, nullptr), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::knowledge_gradient_shift(*ws, 2, 0, b.data()), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::knowledge_gradient_shift(*ws, 0, N, b.data()), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::knowledge_gradient_shift(*ws, 0, -1, b.data()), Status::kInvalidArgument);
  for (double v : b) EXPECT_EQ(v, -7.0);
  sarrt::KgScores sc{};
  sc.n = -5;
  EXPECT_EQ(sarrt::knowledge_gradient_scores(*ws, 0, &sc), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::knowledge_gradient_scores(*ws, 3, &sc), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::knowledge_gradient_scores(*ws, 1, nullptr), Status::kInvalidArgument);
  // must: -1 or an unexplored cell (the mission explored cell 5 first).
  ASSERT_TRUE(sarrt::explored(*ws, 5));
  for (int must : {-2, N, 5}) EXPECT_EQ(sarrt::knowledge_gradient_scores(*ws, 1, &sc, must), Status::kInvalidArgument);
  EXPECT_EQ(sc.n, -5);
  auto garbage = std::make_unique<sarrt::Workspace>();
  std::memset(static_cast<void*>(garbage.get()), 0x5a, sizeof(sarrt::Workspace));
  EXPECT_EQ(sarrt::knowledge_gradient_shift(*garbage, 0, 0, b.data()), Status::kNotInitialized);
  EXPECT_EQ(sarrt::knowledge_gradient_scores(*garbage, 1, &sc), Status::kNotInitialized);
  EXPECT_EQ(sc.n, -5);
  // The option's range, and its exclusion of posterior_draw_hold, are checked by init.
  const auto& pk = sarrt_test::committed_pack("rt16x12");
  auto ws2 = std::make_unique<sarrt::Workspace>();
  sarrt::Options bad = sarrt::default_options();
  for (int k : {-1, 3}) {
    bad.knowledge_gradient = k;
    EXPECT_EQ(sarrt::init(*ws2, pk.data(), pk.size, bad), Status::kInvalidArgument);
  }
  bad.knowledge_gradient = 1;
  bad.posterior_draw_hold = 1;
  EXPECT_EQ(sarrt::init(*ws2, pk.data(), pk.size, bad), Status::kInvalidArgument);
}

using sarrt_test::fnv_doubles;
std::uint64_t fnv(const std::vector<double>& v) { return fnv_doubles(v); }

TEST(KnowledgeGradient, BitsArePinnedAcrossTargets) {
  // The same bits on x86-64 and aarch64 (this test runs under the aarch64
  // preset too): the candidates' cells and values, V and V_CE, along a short
  // mission, and one map of shifts.
  auto ws = mission(sarrt::default_options(), 8);
  const int N = sarrt::num_cells(*ws);
  std::vector<double> v, b(static_cast<size_t>(N));
  for (int mode : {1, 2}) {
    sarrt::KgScores sc{};
    ASSERT_EQ(sarrt::knowledge_gradient_scores(*ws, mode, &sc), Status::kOk);
    for (int i = 0; i < sc.n; ++i) v.push_back(sc.cell[i]), v.push_back(sc.value[i]);
    v.push_back(sc.best);
  }
  ASSERT_EQ(sarrt::knowledge_gradient_shift(*ws, 1, 40, b.data()), Status::kOk);
  std::printf("hashes %016llx %016llx\n", static_cast<unsigned long long>(fnv(v)),
              static_cast<unsigned long long>(fnv(b)));
  EXPECT_EQ(fnv(v), 0xcb8944143baaec4dull);
  EXPECT_EQ(fnv(b), 0x250fb69ba3a23751ull);
}

}  // namespace
