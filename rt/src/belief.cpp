// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
#include "sarrt/belief.hpp"

#include <cmath>
#include <limits>

namespace sarrt {

namespace {

// Trapezoid rule on a grid centred at m: for a Gaussian-weighted integrand
// analytic in the strip |Im z| < pi (logistic has its poles at +-i pi) the
// error falls like exp(-2 pi^2 / h) in the step h, and like
// exp(-2 pi^2 sd^2 / h^2) for resolving the Gaussian itself; h = min(0.5,
// 0.6 sd) makes both below 1e-16. The grid spans +-8.5 sd (tail < 1e-16)
// with at most kMaxHalf nodes each side: beyond v = 52 the step grows
// (h = 1.2 at v = 100: error about 1e-7).
constexpr int kMaxHalf = 72;
// Beyond this variance E[logistic(Z)] is within 1e-3 of 1/2 for |m| < 10.
constexpr double kMaxVar = 1.0e8;
// exp argument cap of the belief: keeps mu and sums of mu finite whatever
// the posterior (e^100 persons per cell is absurd, never infinite).
constexpr double kMaxLogMu = 100.0;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;

}  // namespace

double logistic(double x) noexcept {
  if (x >= 0.0) return 1.0 / (1.0 + std::exp(-x));
  const double e = std::exp(x);
  return e / (1.0 + e);
}

double expected_logistic(double m, double v) noexcept {
  if (!(v > 0.0)) return v == 0.0 ? logistic(m) : std::numeric_limits<double>::quiet_NaN();
  if (v > kMaxVar) return std::isnan(m) ? m : 0.5;  // so diffuse the mean hardly matters
  const double sd = std::sqrt(v);
  double h = sd * 0.6 < 0.5 ? sd * 0.6 : 0.5;
  const double halfd = std::ceil(8.5 * sd / h);  // <= 8.5 sqrt(kMaxVar) / 0.5: no overflow
  int half = static_cast<int>(halfd);
  if (half > kMaxHalf) {  // keep the +-8.5 sd span, coarsen the step
    half = kMaxHalf;
    h = 8.5 * sd / kMaxHalf;
  }
  const double w0 = h * kInvSqrt2Pi / sd;
  // Outermost (smallest) terms first: a fixed order, less rounding.
  double acc = 0.0;
  for (int k = half; k >= 1; --k) {
    const double d = h * k;
    acc += w0 * std::exp(-0.5 * d * d / v) * (logistic(m + d) + logistic(m - d));
  }
  return acc + w0 * logistic(m);
}

void belief_map(std::int32_t N, double area_km2, const double* eta_m, const double* eta_v,
                const double* zeta_m, const double* zeta_v, const std::uint8_t* explored,
                double* mu) noexcept {
  for (std::int32_t c = 0; c < N; ++c) {
    if (explored[c] != 0) {
      mu[c] = 0.0;
      continue;
    }
    double e = eta_m[c] + 0.5 * eta_v[c];
    if (!(e <= kMaxLogMu)) e = kMaxLogMu;  // also NaN -> cap: the planner needs finite input
    double x = area_km2 * std::exp(e);
    if (zeta_m != nullptr) x *= expected_logistic(zeta_m[c], zeta_v[c]);
    mu[c] = x;
  }
}

}  // namespace sarrt
