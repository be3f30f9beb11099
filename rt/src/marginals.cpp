// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// marginals.cpp: see sarrt/marginals.hpp.
#include "sarrt/marginals.hpp"

#include <cmath>

#include "sarrt/belief.hpp"

namespace sarrt {

double loglik_third_derivative(std::int32_t likelihood, double w, double eta) noexcept {
  if (likelihood == 0) return -w;
  return -w * (1.0 - 2.0 * logistic(eta));
}

void sla_mean_weights(std::int32_t likelihood, std::int32_t n_visited, const std::int32_t* visited,
                      const double* w, const double* eta, const double* var_eta, double* h) noexcept {
  for (std::int32_t v = 0; v < n_visited; ++v) {
    const std::int32_t c = visited[v];
    h[c] = 0.5 * loglik_third_derivative(likelihood, w[c], eta[c]) * var_eta[c];
  }
}

double sla_apply_mean_shift(std::int32_t n, const double* shift, const double* var_eta, double* eta_mean) noexcept {
  double worst = 0.0;
  for (std::int32_t c = 0; c < n; ++c) {
    eta_mean[c] += shift[c];
    const double v = var_eta[c];
    if (v > 0.0) {
      const double r = std::fabs(shift[c]) / std::sqrt(v);
      if (r > worst) worst = r;
    }
  }
  return worst;
}

Status ccd_design(const double theta[2], const double hess[3], double f0, double* points, double* delta) noexcept {
  // B = -H positive definite; Sigma = B^-1 = L L' (Cholesky of the 2 x 2).
  const double b00 = -hess[0], b01 = -hess[1], b11 = -hess[2];
  const double det = b00 * b11 - b01 * b01;
  if (!(b00 > 0.0) || !(det > 0.0) || !std::isfinite(det) || !(f0 > 1.0) || !(f0 < 10.0))
    return Status::kInvalidArgument;
  const double s00 = b11 / det, s01 = -b01 / det, s11 = b00 / det;
  const double l00 = std::sqrt(s00);
  const double l10 = s01 / l00;
  const double r = s11 - l10 * l10;
  if (!(r > 0.0)) return Status::kInvalidArgument;
  const double l11 = std::sqrt(r);
  const double a = f0 * std::sqrt(2.0);
  const double z[kCcdPoints][2] = {{0.0, 0.0}, {a, 0.0}, {-a, 0.0}, {0.0, a}, {0.0, -a},
                                   {f0, f0},   {f0, -f0}, {-f0, f0}, {-f0, -f0}};
  for (std::int32_t k = 0; k < kCcdPoints; ++k) {
    points[2 * k] = theta[0] + l00 * z[k][0];
    points[2 * k + 1] = theta[1] + l10 * z[k][0] + l11 * z[k][1];
  }
  // R-INLA's design weights (d = 2): the Gaussian's second moments exactly.
  const double w = 1.0 / ((kCcdPoints - 1) * (1.0 + std::exp(-f0 * f0) * (f0 * f0 - 1.0)));
  delta[0] = 1.0 - (kCcdPoints - 1) * w;
  for (std::int32_t k = 1; k < kCcdPoints; ++k) delta[k] = w;
  return Status::kOk;
}

double ccd_weights(std::int32_t n, const double* delta, const double* F, double* w) noexcept {
  double sum = 0.0;
  for (std::int32_t k = 0; k < n; ++k) {
    double e = F[k] - F[0];
    if (!std::isfinite(e)) {
      w[k] = 0.0;
      continue;
    }
    if (e > 50.0) e = 50.0;
    w[k] = delta[k] * std::exp(e);
    sum += w[k];
  }
  if (sum > 0.0)
    for (std::int32_t k = 0; k < n; ++k) w[k] /= sum;
  return sum;
}

void mix_start(std::int32_t n, double w, const double* mean, const double* var, double* acc_m,
               double* acc_s2) noexcept {
  for (std::int32_t c = 0; c < n; ++c) {
    const double m = mean[c], v = var[c];  // read both before writing: the arrays may alias
    acc_m[c] = w * m;
    acc_s2[c] = w * (v + m * m);
  }
}

void mix_accumulate(std::int32_t n, double w, const double* mean, const double* var, double* acc_m,
                    double* acc_s2) noexcept {
  for (std::int32_t c = 0; c < n; ++c) {
    acc_m[c] += w * mean[c];
    acc_s2[c] += w * (var[c] + mean[c] * mean[c]);
  }
}

void mix_accumulate_belief(std::int32_t likelihood, std::int32_t n, double w, const double* mean, const double* var,
                           double* f_acc, bool set) noexcept {
  for (std::int32_t c = 0; c < n; ++c) {
    double f;
    if (likelihood == 0) {
      double e = mean[c] + 0.5 * var[c];
      if (!(e <= 100.0)) e = 100.0;  // belief.cpp kMaxLogMu
      f = std::exp(e);
    } else {
      f = expected_logistic(mean[c], var[c]);
    }
    f_acc[c] = set ? w * f : f_acc[c] + w * f;
  }
}

void mix_belief_location(std::int32_t likelihood, std::int32_t n, double total, const double* f_acc, double* mean,
                         const double* var) noexcept {
  const double inv = 1.0 / total;
  for (std::int32_t c = 0; c < n; ++c) {
    const double f = f_acc[c] * inv;
    if (!(f > 0.0) || !std::isfinite(f)) continue;
    if (likelihood == 0) {
      mean[c] = std::log(f) - 0.5 * var[c];
    } else if (f < 1.0) {
      mean[c] = logistic_location(f, var[c], mean[c]);
    }
  }
}

void mix_finish(std::int32_t n, double total, double* acc_m, double* acc_s2) noexcept {
  const double inv = 1.0 / total;
  for (std::int32_t c = 0; c < n; ++c) {
    acc_m[c] *= inv;
    const double v = acc_s2[c] * inv - acc_m[c] * acc_m[c];
    acc_s2[c] = v > 0.0 ? v : 0.0;
  }
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;

// Phi(z) with exp only (libm's erfc is not on rt's symbol list): for |z| < 3
// Marsaglia's series 1/2 + phi(z) sum z^(2k+1) / (2k+1)!!, 60 terms; beyond,
// the tail phi(|z|) / (|z| + 1/(|z| + 2/(|z| + ...))) by 60 levels of the
// continued fraction, evaluated backwards. Absolute error about 1e-16.
double norm_cdf(double z) noexcept {
  if (!(z == z)) return z;
  const double a = std::fabs(z);
  if (a > 38.0) return z < 0.0 ? 0.0 : 1.0;
  const double phi = kInvSqrt2Pi * std::exp(-0.5 * z * z);
  if (a < 3.0) {
    double term = z, sum = z;
    const double z2 = z * z;
    for (int k = 1; k < 60; ++k) {
      term *= z2 / (2 * k + 1);
      sum += term;
    }
    return 0.5 + phi * sum;
  }
  double cf = a;
  for (int k = 60; k >= 1; --k) cf = a + k / cf;
  const double tail = phi / cf;
  return z < 0.0 ? tail : 1.0 - tail;
}

// Owen's T(h, a) for 0 <= a <= 1: (1/2pi) int_0^a exp(-h^2 (1 + x^2) / 2) / (1 + x^2) dx,
// 20-point Gauss-Legendre on [0, a].
double owen_t_small(double h, double a) noexcept {
  static constexpr double kX[10] = {0.0765265211334973, 0.2277858511416451, 0.3737060887154195,
                                    0.5108670019508271, 0.6360536807265150, 0.7463319064601508,
                                    0.8391169718222188, 0.9122344282513259, 0.9639719272779138,
                                    0.9931285991850949};
  static constexpr double kW[10] = {0.1527533871307258, 0.1491729864726037, 0.1420961093183820,
                                    0.1316886384491766, 0.1181945319615184, 0.1019301198172404,
                                    0.0832767415767048, 0.0626720483341091, 0.0406014298003869,
                                    0.0176140071391521};
  const double half = 0.5 * a, hh = -0.5 * h * h;
  double sum = 0.0;
  for (int i = 0; i < 10; ++i) {
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      const double x = half * (1.0 + sgn * kX[i]);
      const double q = 1.0 + x * x;
      sum += kW[i] * std::exp(hh * q) / q;
    }
  }
  return sum * half / (2.0 * kPi);
}

// T(h, a) for any a: T(-h, a) = T(h, a), T(h, -a) = -T(h, a); for h >= 0, a > 1,
// T(h, a) = (Phi(h) + Phi(a h)) / 2 - Phi(h) Phi(a h) - T(a h, 1/a).
double owen_t(double h, double a) noexcept {
  h = std::fabs(h);
  const double sign = a < 0.0 ? -1.0 : 1.0;
  a = std::fabs(a);
  if (a <= 1.0) return sign * owen_t_small(h, a);
  const double ah = a * h, ph = norm_cdf(h), pah = norm_cdf(ah);
  return sign * (0.5 * (ph + pah) - ph * pah - owen_t_small(ah, 1.0 / a));
}

}  // namespace

Status skewnormal_fit(double mean, double var, double kappa3, SkewNormal* out) noexcept {
  if (out == nullptr || !(var > 0.0) || !std::isfinite(var) || !std::isfinite(mean) || !std::isfinite(kappa3))
    return Status::kInvalidArgument;
  const double sd = std::sqrt(var);
  double g = kappa3 / (var * sd);
  if (g > kMaxSkewness) g = kMaxSkewness;
  if (g < -kMaxSkewness) g = -kMaxSkewness;
  // skewness = (4 - pi)/2 m^3 / (1 - m^2)^1.5 with m = delta sqrt(2/pi).
  const double r3 = 2.0 * std::fabs(g) / (4.0 - kPi);
  const double r = r3 > 0.0 ? std::exp(std::log(r3) / 3.0) : 0.0;  // cube root (cbrt is not on rt's list)
  double m = r / std::sqrt(1.0 + r * r);
  if (g < 0.0) m = -m;
  const double delta = m / std::sqrt(2.0 / kPi);
  out->omega = sd / std::sqrt(1.0 - m * m);
  out->xi = mean - out->omega * m;
  out->delta = delta;
  out->alpha = delta / std::sqrt(1.0 - delta * delta);
  return Status::kOk;
}

double skewnormal_cdf(const SkewNormal& sn, double x) noexcept {
  const double z = (x - sn.xi) / sn.omega;
  const double f = norm_cdf(z) - 2.0 * owen_t(z, sn.alpha);
  return f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
}

double skewnormal_quantile(const SkewNormal& sn, double p) noexcept {
  if (!(p > 0.0) || !(p < 1.0)) return std::nan("");
  double lo = sn.xi - 40.0 * sn.omega, hi = sn.xi + 40.0 * sn.omega;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (skewnormal_cdf(sn, mid) < p) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

double skewnormal_log_mgf(const SkewNormal& sn, double t) noexcept {
  return 0.69314718055994530942 + sn.xi * t + 0.5 * sn.omega * sn.omega * t * t +
         std::log(norm_cdf(sn.delta * sn.omega * t));
}

}  // namespace sarrt
