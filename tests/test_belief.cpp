// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "alloc_guard.hpp"
#include "sarrt/belief.hpp"

namespace {

// E[logistic(Z)] by the trapezoid rule on [m - 14 sd, m + 14 sd], 200k steps.
double reference(double m, double v) {
  const double sd = std::sqrt(v), a = m - 14 * sd, b = m + 14 * sd;
  const int n = 200000;
  const double h = (b - a) / n;
  double acc = 0;
  for (int k = 0; k <= n; ++k) {
    const double z = a + k * h;
    const double f = std::exp(-0.5 * (z - m) * (z - m) / v) / std::sqrt(2 * M_PI * v) / (1 + std::exp(-z));
    acc += (k == 0 || k == n) ? 0.5 * f : f;
  }
  return acc * h;
}

}  // namespace

TEST(Belief, LogisticIsStableAtExtremes) {
  EXPECT_DOUBLE_EQ(sarrt::logistic(0.0), 0.5);
  EXPECT_EQ(sarrt::logistic(-800.0), 0.0);
  EXPECT_EQ(sarrt::logistic(800.0), 1.0);
  EXPECT_NEAR(sarrt::logistic(-30.0), std::exp(-30.0), 1e-25);
}

TEST(Belief, ExpectedLogisticMatchesQuadratureReference) {
  double worst = 0;
  for (double m : {-8.0, -4.0, -2.0, -0.5, 0.0, 0.7, 3.0, 6.0})
    for (double v : {1e-4, 0.01, 0.3, 1.0, 4.0, 9.0, 25.0}) {
      const double e = std::fabs(sarrt::expected_logistic(m, v) - reference(m, v));
      worst = std::fmax(worst, e);
      EXPECT_LT(e, 1e-12) << "m=" << m << " v=" << v;
    }
  std::printf("worst abs error %.3g\n", worst);
  for (double m : {-6.0, 0.0, 2.5})
    for (double v : {60.0, 100.0, 150.0}) EXPECT_LT(std::fabs(sarrt::expected_logistic(m, v) - reference(m, v)), 1e-6);
}

TEST(Belief, ExpectedLogisticSymmetryAndLimits) {
  EXPECT_NEAR(sarrt::expected_logistic(1.3, 2.0) + sarrt::expected_logistic(-1.3, 2.0), 1.0, 1e-15);
  EXPECT_EQ(sarrt::expected_logistic(0.4, 0.0), sarrt::logistic(0.4));
  EXPECT_TRUE(std::isnan(sarrt::expected_logistic(0.0, -1.0)));
  EXPECT_TRUE(std::isnan(sarrt::expected_logistic(0.0, NAN)));
  EXPECT_EQ(sarrt::expected_logistic(3.0, INFINITY), 0.5);
  const double huge = sarrt::expected_logistic(3.0, 1e7);  // degenerate: only sanity is promised
  EXPECT_TRUE(huge >= 0.0 && huge <= 1.0);
}

TEST(Belief, MapStaysFiniteForDegeneratePosteriors) {
  const double em[3] = {1e300, 0.0, NAN}, ev[3] = {1.0, INFINITY, 1.0};
  const double zm[3] = {0.0, 0.0, 0.0}, zv[3] = {INFINITY, 1.0, 1.0};
  const std::uint8_t ex[3] = {0, 0, 0};
  double mu[3];
  sarrt::belief_map(3, 0.0064, em, ev, zm, zv, ex, mu);
  for (double x : mu) {
    EXPECT_TRUE(std::isfinite(x));
    EXPECT_GT(x, 0.0);
  }
}

TEST(Belief, MapFollowsModelSection5) {
  const double em[3] = {1.0, -2.0, 0.5}, ev[3] = {0.2, 0.5, 1.0};
  const double zm[3] = {-1.0, 0.0, 2.0}, zv[3] = {0.1, 0.4, 0.0};
  const std::uint8_t ex[3] = {0, 1, 0};
  double mu[3], mup[3];
  {
    sarrt_test::NoAllocGuard g;
    sarrt::belief_map(3, 0.0064, em, ev, zm, zv, ex, mu);
    sarrt::belief_map(3, 0.0064, em, ev, nullptr, nullptr, ex, mup);
  }
  EXPECT_NEAR(mu[0], 0.0064 * std::exp(1.1) * reference(-1.0, 0.1), 1e-12);
  EXPECT_EQ(mu[1], 0.0);
  EXPECT_NEAR(mu[2], 0.0064 * std::exp(1.0) * sarrt::logistic(2.0), 1e-15);
  EXPECT_NEAR(mup[0], 0.0064 * std::exp(1.1), 1e-15);
  EXPECT_EQ(mup[1], 0.0);
}

TEST(Belief, LogisticLocationInvertsExpectedLogistic) {
  // belief.hpp: |expected_logistic(m, v) - target| < 1e-12 for v <= 25,
  // from a start up to 6 SD (and 10 logit units) away; refused input gives m0.
  double worst = 0.0;
  for (double v : {0.0, 0.01, 0.3, 1.0, 4.0, 9.0, 25.0})
    for (double m_true : {-8.0, -3.0, -0.5, 0.0, 0.7, 2.5, 6.0}) {
      const double target = sarrt::expected_logistic(m_true, v);
      for (double off : {-1.0, 0.0, 1.0}) {
        const double m0 = m_true + off * (6.0 * std::sqrt(v) + 4.0);
        sarrt_test::NoAllocGuard g;
        const double m = sarrt::logistic_location(target, v, m0);
        worst = std::max(worst, std::fabs(sarrt::expected_logistic(m, v) - target));
      }
    }
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(sarrt::logistic_location(0.0, 1.0, 0.25), 0.25);
  EXPECT_EQ(sarrt::logistic_location(1.0, 1.0, 0.25), 0.25);
  EXPECT_EQ(sarrt::logistic_location(0.5, -1.0, 0.25), 0.25);
  EXPECT_TRUE(std::isnan(sarrt::logistic_location(0.5, 1.0, NAN)));
}
