// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Joint posterior draws (sarrt/posterior_draw.hpp) against independent
// oracles, on the committed packs (every target runs it):
// - exact: with unit vectors as the standard normals, the draws' offsets from
//   the mode are the columns of Pi L^-T D^-1/2, whose outer products must sum
//   to the dense covariance P^-1 of support/dense_laplace (Eigen Cholesky of
//   P assembled from its definition, not from the pack's slot maps): fails
//   for L^-1 instead of L^-T, a missing or inverted D scaling, or a wrong
//   permutation;
// - Monte Carlo: the seeded draws' mean and covariance against the mode, the
//   selected inverse's variances and the dense covariance, within 5 standard
//   errors; at the runtime level the draws' eta against eta_mean / eta_var and
//   the draws' belief map against belief();
// - the runtime's planner option (Options::posterior_draw_hold): kept normals
//   give the same plan, renewed ones another; a passed deadline plans on the
//   belief; nothing stored changes.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "alloc_guard.hpp"
#include "bits_hash.hpp"
#include "fitted_part.hpp"
#include "pack_part.hpp"
#include "pack_problem.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/posterior_draw.hpp"
#include "sarrt/rt.hpp"

namespace {

using sarrt::Status;
using sarrt_test::NoAllocGuard;

using Fitted = sarrt_test::FittedPart;
Fitted fitted(int part) { return sarrt_test::fitted_lap6x5(part); }

TEST(PosteriorDraw, UnitNormalsRebuildTheDenseCovarianceExactly) {
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE(part);
    Fitted f = fitted(part);
    const int n = f.b->model.n;
    ASSERT_EQ(f.dense.cov.rows(), n);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(f.post->z[i], f.dense.z(i), 1e-7);
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
    std::vector<double> w(static_cast<size_t>(n)), z(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) {
      std::fill(w.begin(), w.end(), 0.0);
      w[static_cast<size_t>(j)] = 1.0;
      {
        NoAllocGuard g;
        ASSERT_EQ(sarrt::laplace_draw(f.b->model, *f.b->d, *f.post, w.data(), *f.b->s, z.data()), Status::kOk);
      }
      Eigen::VectorXd x(n);
      for (int i = 0; i < n; ++i) x(i) = z[static_cast<size_t>(i)] - f.post->z[i];
      C += x * x.transpose();
    }
    double err = 0.0;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k)
        err = std::max(err, std::fabs(C(i, k) - f.dense.cov(i, k)) /
                                std::sqrt(f.dense.cov(i, i) * f.dense.cov(k, k)));
    std::printf("part %d: n = %d, max |sum x x' - P^-1| / sd sd = %.2e\n", part, n, err);
    EXPECT_LT(err, 1e-7);
  }
}

TEST(PosteriorDraw, SeededDrawsHaveTheModeAndTheCovarianceOfThePosterior) {
  constexpr int kDraws = 20000;
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE(part);
    Fitted f = fitted(part);
    const int n = f.b->model.n;
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd sum2 = Eigen::MatrixXd::Zero(n, n);
    std::vector<double> w(static_cast<size_t>(n)), z(static_cast<size_t>(n));
    for (int r = 0; r < kDraws; ++r) {
      sarrt::standard_normals(1000u + static_cast<std::uint64_t>(r), static_cast<std::uint32_t>(part), n, w.data());
      ASSERT_EQ(sarrt::laplace_draw(f.b->model, *f.b->d, *f.post, w.data(), *f.b->s, z.data()), Status::kOk);
      Eigen::VectorXd x(n);
      for (int i = 0; i < n; ++i) x(i) = z[static_cast<size_t>(i)] - f.post->z[i];
      sum += x;
      sum2 += x * x.transpose();
    }
    const Eigen::VectorXd mean = sum / kDraws;
    const Eigen::MatrixXd cov = (sum2 - kDraws * mean * mean.transpose()) / (kDraws - 1);
    const double se = 1.0 / std::sqrt(static_cast<double>(kDraws));
    double worst_mean = 0.0, worst_var = 0.0, worst_cov = 0.0;
    for (int i = 0; i < n; ++i) {
      const double v = f.latent_sd[static_cast<size_t>(i)] * f.latent_sd[static_cast<size_t>(i)];  // selected inverse
      EXPECT_NEAR(v, f.dense.cov(i, i), 1e-6 * f.dense.cov(i, i));
      worst_mean = std::max(worst_mean, std::fabs(mean(i)) / std::sqrt(v) / se);
      // Var of a sample variance: 2 v^2 / K.
      worst_var = std::max(worst_var, std::fabs(cov(i, i) / v - 1.0) / (std::sqrt(2.0) * se));
      for (int k = 0; k < n; ++k) {
        const double s = std::sqrt(f.dense.cov(i, i) * f.dense.cov(k, k));
        const double rho = f.dense.cov(i, k) / s;
        // Var of a sample covariance (Gaussian): (C_ii C_kk + C_ik^2) / K.
        worst_cov = std::max(worst_cov, std::fabs(cov(i, k) - f.dense.cov(i, k)) / s / (std::sqrt(1.0 + rho * rho) * se));
      }
    }
    std::printf("part %d: %d draws, worst |mean - z*| %.2f SE, |var / selinv - 1| %.2f SE, |cov - dense| %.2f SE\n",
                part, kDraws, worst_mean, worst_var, worst_cov);
    EXPECT_LT(worst_mean, 5.0);
    EXPECT_LT(worst_var, 5.0);
    EXPECT_LT(worst_cov, 5.0);
  }
}

TEST(PosteriorDraw, StandardNormalsAreStandardAndIndependentAcrossStreams) {
  constexpr int kN = 200000;
  double s0 = 0, s2 = 0, s4 = 0, s01 = 0;
  for (int j = 0; j < kN; ++j) {
    const double a = sarrt::standard_normal_at(7, 0, static_cast<std::uint32_t>(j));
    const double b = sarrt::standard_normal_at(7, 1, static_cast<std::uint32_t>(j));
    s0 += a, s2 += a * a, s4 += a * a * a * a, s01 += a * b;
  }
  const double se = 1.0 / std::sqrt(static_cast<double>(kN));
  EXPECT_LT(std::fabs(s0 / kN), 5 * se);
  EXPECT_LT(std::fabs(s2 / kN - 1.0), 5 * std::sqrt(2.0) * se);
  EXPECT_LT(std::fabs(s4 / kN - 3.0), 5 * std::sqrt(96.0) * se);
  EXPECT_LT(std::fabs(s01 / kN), 5 * se);
  // A fixed function of (seed, stream, index).
  EXPECT_EQ(sarrt::standard_normal_at(7, 0, 5), sarrt::standard_normal_at(7, 0, 5));
  EXPECT_NE(sarrt::standard_normal_at(7, 0, 5), sarrt::standard_normal_at(8, 0, 5));
}

TEST(PosteriorDraw, RefusesBadInputAndWritesNothing) {
  Fitted f = fitted(0);
  const int n = f.b->model.n;
  std::vector<double> w(static_cast<size_t>(n), 0.5), z(static_cast<size_t>(n), -7.0);
  auto invalid = f.b->fresh();
  EXPECT_EQ(sarrt::laplace_draw(f.b->model, *f.b->d, *invalid, w.data(), *f.b->s, z.data()), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::laplace_draw(f.b->model, *f.b->d, *f.post, nullptr, *f.b->s, z.data()), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::laplace_draw(f.b->model, *f.b->d, *f.post, w.data(), *f.b->s, f.b->s->z), Status::kInvalidArgument);
  auto fewer = sarrt_test::part_of("lap6x5", 0);  // no data: fewer observations than the posterior
  EXPECT_EQ(sarrt::laplace_draw(f.b->model, *fewer->d, *f.post, w.data(), *f.b->s, z.data()), Status::kInvalidArgument);
  for (double v : z) EXPECT_EQ(v, -7.0);
}

// ---- runtime level

std::unique_ptr<sarrt::Workspace> mission(const sarrt::Options& opt, int visits) {
  return sarrt_test::rt16x12_mission(opt, visits);
}

TEST(PosteriorDraw, RuntimeDrawsMatchTheMarginalsAndTheBeliefMap) {
  constexpr int kDraws = 4000;
  const sarrt::Options opt = sarrt::default_options();
  auto ws = mission(opt, 12);
  const int N = sarrt::num_cells(*ws), P = sarrt::num_parts(*ws);
  ASSERT_EQ(P, 2);
  EXPECT_GT(sarrt::posterior_draw_size(*ws, 0), N);  // N field values and the fixed effects
  EXPECT_EQ(sarrt::posterior_draw_size(*ws, 2), -1);
  const std::vector<double> belief0(sarrt::belief(*ws), sarrt::belief(*ws) + N);
  std::vector<double> mu(static_cast<size_t>(N)), eta(static_cast<size_t>(P * N));
  for (double shrink : {0.0, 0.75}) {
    SCOPED_TRACE(shrink);
    std::vector<double> sm(static_cast<size_t>(N)), sm2(static_cast<size_t>(N)), se(static_cast<size_t>(P * N)),
        se2(static_cast<size_t>(P * N));
    for (int r = 0; r < kDraws; ++r) {
      {
        NoAllocGuard g;
        ASSERT_EQ(sarrt::posterior_draw(*ws, nullptr, 500u + static_cast<std::uint64_t>(r), shrink, mu.data(),
                                        eta.data()),
                  Status::kOk);
      }
      for (int c = 0; c < N; ++c) {
        sm[static_cast<size_t>(c)] += mu[static_cast<size_t>(c)];
        sm2[static_cast<size_t>(c)] += mu[static_cast<size_t>(c)] * mu[static_cast<size_t>(c)];
      }
      for (size_t i = 0; i < eta.size(); ++i) se[i] += eta[i], se2[i] += eta[i] * eta[i];
    }
    double worst_m = 0, worst_v = 0, worst_mu = 0;
    for (int k = 0; k < P; ++k)
      for (int c = 0; c < N; ++c) {
        const size_t i = static_cast<size_t>(k * N + c);
        const double m = se[i] / kDraws, v = se2[i] / kDraws - m * m;
        // The drawn part has the fraction 1 - shrink of the variance.
        const double pm = sarrt::eta_mean(*ws, k)[c], pv = (1.0 - shrink) * sarrt::eta_var(*ws, k)[c];
        worst_m = std::max(worst_m, std::fabs(m - pm) / std::sqrt(pv / kDraws));
        worst_v = std::max(worst_v, std::fabs(v / pv - 1.0) / std::sqrt(2.0 / kDraws));
      }
    for (int c = 0; c < N; ++c) {
      const double m = sm[static_cast<size_t>(c)] / kDraws;
      const double sd = std::sqrt(std::max(sm2[static_cast<size_t>(c)] / kDraws - m * m, 0.0));
      if (belief0[static_cast<size_t>(c)] == 0.0) {
        EXPECT_EQ(m, 0.0);  // explored
        continue;
      }
      worst_mu = std::max(worst_mu, std::fabs(m - belief0[static_cast<size_t>(c)]) / (sd / std::sqrt(1.0 * kDraws)));
    }
    std::printf("%d runtime draws, shrink %.2f: worst eta mean %.2f SE, eta var %.2f SE, belief %.2f SE\n", kDraws,
                shrink, worst_m, worst_v, worst_mu);
    EXPECT_LT(worst_m, 5.0);
    EXPECT_LT(worst_v, 5.0);
    // E[mu] of a draw is the belief map for every shrink; the sample mean of
    // a lognormal times a logistic is skewed, so its error is looser than
    // Gaussian: 6 SE.
    EXPECT_LT(worst_mu, 6.0);
  }
  // Nothing stored changed; the same seed gives the same map; the caller's
  // normals equal to the seed's give the same map too.
  for (int c = 0; c < N; ++c) EXPECT_EQ(sarrt::belief(*ws)[c], belief0[static_cast<size_t>(c)]);
  std::vector<double> a(static_cast<size_t>(N)), b(static_cast<size_t>(N));
  ASSERT_EQ(sarrt::posterior_draw(*ws, nullptr, 99, 0.0, a.data(), nullptr), Status::kOk);
  std::vector<std::vector<double>> w(2);
  for (int k = 0; k < P; ++k) {
    w[static_cast<size_t>(k)].resize(static_cast<size_t>(sarrt::posterior_draw_size(*ws, k)));
    sarrt::standard_normals(99, static_cast<std::uint32_t>(k), sarrt::posterior_draw_size(*ws, k),
                            w[static_cast<size_t>(k)].data());
  }
  const double* normals[2] = {w[0].data(), w[1].data()};
  ASSERT_EQ(sarrt::posterior_draw(*ws, normals, 12345, 0.0, b.data(), nullptr), Status::kOk);
  EXPECT_EQ(a, b);
}

TEST(PosteriorDraw, RuntimeRefusesBadArguments) {
  auto ws = mission(sarrt::default_options(), 3);
  const int N = sarrt::num_cells(*ws);
  std::vector<double> mu(static_cast<size_t>(N), -1.0);
  EXPECT_EQ(sarrt::posterior_draw(*ws, nullptr, 1, 0.0, nullptr, nullptr), Status::kInvalidArgument);
  // An output inside the workspace (here: the belief map itself) is refused.
  double* inside = const_cast<double*>(sarrt::belief(*ws));
  const std::vector<double> before(inside, inside + N);
  EXPECT_EQ(sarrt::posterior_draw(*ws, nullptr, 1, 0.0, inside, nullptr), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::posterior_draw(*ws, nullptr, 1, 0.0, mu.data(), inside), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::posterior_draw(*ws, nullptr, 1, 1.0, mu.data(), nullptr), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::posterior_draw(*ws, nullptr, 1, std::nan(""), mu.data(), nullptr), Status::kInvalidArgument);
  for (int c = 0; c < N; ++c) EXPECT_EQ(inside[c], before[static_cast<size_t>(c)]);
  for (double v : mu) EXPECT_EQ(v, -1.0);
  auto garbage = std::make_unique<sarrt::Workspace>();
  std::memset(static_cast<void*>(garbage.get()), 0x5a, sizeof(sarrt::Workspace));
  EXPECT_EQ(sarrt::posterior_draw(*garbage, nullptr, 1, 0.0, mu.data(), nullptr), Status::kNotInitialized);
  EXPECT_EQ(sarrt::posterior_draw_size(*garbage, 0), -1);
  // The option's range is checked by init.
  sarrt::Options bad = sarrt::default_options();
  bad.posterior_draw_hold = -1;
  auto ws2 = std::make_unique<sarrt::Workspace>();
  const auto& pk = sarrt_test::committed_pack("rt16x12");
  EXPECT_EQ(sarrt::init(*ws2, pk.data(), pk.size, bad), Status::kInvalidArgument);
  bad = sarrt::default_options();
  bad.posterior_draw_shrink = 1.0;
  EXPECT_EQ(sarrt::init(*ws2, pk.data(), pk.size, bad), Status::kInvalidArgument);
}

std::uint64_t late_clock(void*) { return 1000; }

TEST(PosteriorDraw, PlannerOptionKeepsTheDrawForHoldCalls) {
  // Greedy on the draw: with the posterior unchanged between plan() calls, a
  // kept draw gives the same plan, a renewed one (almost surely) another.
  for (sarrt::Strategy strat : {sarrt::Strategy::kGreedy, sarrt::Strategy::kMctsJump}) {
    SCOPED_TRACE(static_cast<int>(strat));
    sarrt::Options opt = sarrt::default_options();
    opt.strategy = strat;
    opt.posterior_draw_hold = 3;
    auto ws = mission(opt, 8);
    const int N = sarrt::num_cells(*ws);
    const std::vector<double> belief0(sarrt::belief(*ws), sarrt::belief(*ws) + N);
    std::vector<double> J;
    for (int call = 0; call < 6; ++call) {
      sarrt::Plan p{};
      {
        NoAllocGuard g;
        ASSERT_EQ(sarrt::plan(*ws, sarrt::Budget{300, 0}, nullptr, &p), Status::kOk);
      }
      J.push_back(p.expected_cost);
    }
    for (int c = 0; c < N; ++c) EXPECT_EQ(sarrt::belief(*ws)[c], belief0[static_cast<size_t>(c)]);
    if (strat == sarrt::Strategy::kGreedy) {
      EXPECT_EQ(J[0], J[1]);
      EXPECT_EQ(J[1], J[2]);
      EXPECT_NE(J[2], J[3]);
      EXPECT_EQ(J[3], J[4]);
      EXPECT_EQ(J[4], J[5]);
    }
    // Off: the plan of the belief map. On, with the deadline already passed
    // before the draw: the same plan (the draw is skipped).
    sarrt::Options off = opt;
    off.posterior_draw_hold = 0;
    auto a = mission(off, 8), b = mission(opt, 8);
    sarrt::Plan pa{}, pb{}, pc{};
    const sarrt::Clock clk{late_clock, nullptr};
    ASSERT_EQ(sarrt::plan(*a, sarrt::Budget{0, 10}, &clk, &pa), Status::kOk);
    ASSERT_EQ(sarrt::plan(*b, sarrt::Budget{0, 10}, &clk, &pb), Status::kOk);
    EXPECT_EQ(pa.action.cell, pb.action.cell);
    EXPECT_EQ(pa.expected_cost, pb.expected_cost);
    // A draw differs from the mean (greedy on the draw at hold 1 vs off).
    ASSERT_EQ(sarrt::plan(*b, sarrt::Budget{300, 0}, nullptr, &pc), Status::kOk);
    EXPECT_NE(pc.expected_cost, pa.expected_cost);
  }
}

}  // namespace

namespace {

using sarrt_test::fnv_doubles;
std::uint64_t fnv(const std::vector<double>& v) { return fnv_doubles(v); }

TEST(PosteriorDraw, BitsArePinnedAcrossTargets) {
  // The same bits on x86-64 and aarch64 (this test runs under the aarch64
  // preset too): a draw's map along a short mission, full and shrunk.
  auto ws = mission(sarrt::default_options(), 6);
  const int N = sarrt::num_cells(*ws);
  std::vector<double> a(static_cast<size_t>(N)), b(static_cast<size_t>(N)), w(64);
  ASSERT_EQ(sarrt::posterior_draw(*ws, nullptr, 2026, 0.0, a.data(), nullptr), Status::kOk);
  ASSERT_EQ(sarrt::posterior_draw(*ws, nullptr, 2026, 0.9, b.data(), nullptr), Status::kOk);
  sarrt::standard_normals(2026, 1, 64, w.data());
  std::printf("hashes %016llx %016llx %016llx\n", static_cast<unsigned long long>(fnv(a)),
              static_cast<unsigned long long>(fnv(b)), static_cast<unsigned long long>(fnv(w)));
  EXPECT_EQ(fnv(a), 0x78289b2303620baaull);
  EXPECT_EQ(fnv(b), 0x52c1040f015ca3a2ull);
  EXPECT_EQ(fnv(w), 0xda3b7af7f9a8dcc4ull);
}

}  // namespace
