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

namespace {

// E[logistic(Z)] and, if d != nullptr, E[p (1 - p)] (its derivative in m)
// for Z ~ N(m, v), v > 0, v <= kMaxVar: the trapezoid rule of expected_logistic.
double trapezoid_logistic(double m, double v, double* d) noexcept {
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
  double acc = 0.0, dacc = 0.0;
  for (int k = half; k >= 1; --k) {
    const double x = h * k;
    const double g = w0 * std::exp(-0.5 * x * x / v);
    const double pp = logistic(m + x), pm = logistic(m - x);
    acc += g * (pp + pm);
    if (d != nullptr) dacc += g * (pp * (1.0 - pp) + pm * (1.0 - pm));
  }
  const double p0 = logistic(m);
  if (d != nullptr) *d = dacc + w0 * p0 * (1.0 - p0);
  return acc + w0 * p0;
}

}  // namespace

double expected_logistic(double m, double v) noexcept {
  if (!(v > 0.0)) return v == 0.0 ? logistic(m) : std::numeric_limits<double>::quiet_NaN();
  if (v > kMaxVar) return std::isnan(m) ? m : 0.5;  // so diffuse the mean hardly matters
  return trapezoid_logistic(m, v, nullptr);
}

double logistic_location(double target, double v, double m0) noexcept {
  if (!(target > 0.0 && target < 1.0) || !(v >= 0.0) || !(v <= kMaxVar) || !std::isfinite(m0)) return m0;
  // Newton on G(m) = E[logistic(m + sd Z)] - target, G' = E[p (1 - p)] > 0;
  // a step is at most 1 + sd (G is a smoothed logistic: a full Newton step
  // from far out can overshoot).
  const double cap = 1.0 + std::sqrt(v);
  double m = m0;
  for (int it = 0; it < 12; ++it) {
    double d = 0.0;
    double g;
    if (v > 0.0) {
      g = trapezoid_logistic(m, v, &d);
    } else {
      g = logistic(m);
      d = g * (1.0 - g);
    }
    const double r = g - target;
    if (std::fabs(r) <= 1e-13 || !(d > 0.0)) break;
    double step = -r / d;
    if (step > cap) step = cap;
    if (step < -cap) step = -cap;
    m += step;
    if (std::fabs(step) <= 1e-13 * (1.0 + std::fabs(m))) break;
  }
  return m;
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
