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

}  // namespace sarrt
