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

}  // namespace sarrt
