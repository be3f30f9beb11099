// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/marginals.hpp: corrections of the Gaussian (Laplace) marginals for
// the skewness of the likelihood, in the spirit of INLA's simplified Laplace
// approximation (Rue, Martino & Chopin 2009, section 3.2.3): third-derivative
// terms of log p(y | eta) at the mode, with the marginal variances of the
// selected inverse already computed (docs/model.md 4).
//
// Take one part at a fixed theta, mode z*, P = Qz + A'WA, Sigma = P^-1, and
// write the log posterior around the mode as
//     f(z* + u) = f(z*) - 1/2 u'P u + 1/6 sum_c g'''_c (a_c'u)^3 + O(u^4),
// g'''_c the third derivative of the cell's log-likelihood at eta*_c (only
// visited cells). To first order in the cubic term:
//   - the posterior mean moves by  delta = P^-1 A' h,  h_c = 1/2 g'''_c Var(eta_c),
//     so E(eta_c) = eta*_c + (A delta)_c  (one solve with the factor of P);
//   - the third cumulant of eta_c is  sum_{c'} g'''_{c'} Cov(eta_c, eta_c')^3.
// Poisson: g''' = -E e^eta = -W (the mean falls, log-scale skew to the left);
// binomial: g''' = -W (1 - 2 p). The laplace_* calls apply the mean term
// when LaplaceOptions::simplified_laplace is set (laplace.hpp); the belief
// then uses the corrected mean (belief.hpp).
//
// Plain arrays with explicit lengths; nothing allocates; noexcept; O(length).
#pragma once
#include <cstdint>

namespace sarrt {

/// Third derivative g'''(eta) of one visited cell's log-likelihood, given
/// W = -g''(eta) at the same eta (likelihood 0 Poisson: -W; 1 binomial:
/// -W (1 - 2 logistic(eta))). Cannot fail.
double loglik_third_derivative(std::int32_t likelihood, double w, double eta) noexcept;

/// h[c] = 1/2 g'''_c var_eta[c] for the n_visited cells visited[0..n_visited)
/// (arrays w, eta, var_eta, h indexed by cell; other entries of h are not
/// touched). The right-hand side of the mean correction, A' h. O(n_visited).
void sla_mean_weights(std::int32_t likelihood, std::int32_t n_visited, const std::int32_t* visited,
                      const double* w, const double* eta, const double* var_eta, double* h) noexcept;

/// eta_mean[c] += shift[c] for c < n, then clamps nothing: the shift is
/// (A delta)_c computed by the caller. Returns max_c |shift[c]| / sd, with
/// sd = sqrt(var_eta[c]) (the size of the correction in SD units; 0 for
/// n = 0). O(n).
double sla_apply_mean_shift(std::int32_t n, const double* shift, const double* var_eta, double* eta_mean) noexcept;

}  // namespace sarrt
