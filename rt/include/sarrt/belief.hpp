// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/belief.hpp: the belief map for planning (docs/model.md 5).
#pragma once
#include <cstdint>

namespace sarrt {

/// logistic(x) = 1 / (1 + exp(-x)), computed without overflow. Cannot fail.
double logistic(double x) noexcept;

/// E[logistic(Z)] for Z ~ N(m, v), v >= 0, by the trapezoid rule on a grid
/// of step min(0.5, 0.6 sd) over m +- 8.5 sd (exponentially convergent for
/// this analytic integrand; Gauss-Hermite with 32 nodes was off by 8e-4 at
/// v = 25 because of logistic's poles at +-i pi). Absolute error below
/// 1e-12 for v <= 25 and below 1e-6 for v <= 150 (test_belief.cpp, against
/// a 200k-step reference); for larger v a value in [0, 1] without accuracy
/// promise (such a posterior is degenerate).
/// O(min(145, 2 + 17 sd / h)) exp calls. v < 0 or NaN in: NaN out;
/// v > 1e8 (or +inf): 1/2.
double expected_logistic(double m, double v) noexcept;

/// The location m with expected_logistic(m, v) = target (0 < target < 1,
/// v >= 0), by safeguarded Newton from m0 (E[logistic(Z)] is increasing in
/// m, its derivative E[p (1 - p)] comes from the same trapezoid rule): at
/// most 12 steps, each O(expected_logistic); |expected_logistic(m, v) -
/// target| below 1e-12 for v <= 25 when it converges (test_belief.cpp).
/// NaN in or target outside (0, 1): m0 out. Cannot fail.
double logistic_location(double target, double v, double m0) noexcept;

/// Fills mu[N]: mu_c = area_km2 * exp(eta_m + eta_v / 2) * E[logistic(zeta)]
/// for unexplored cells and 0 for explored ones (explored[c] != 0). With
/// zeta_m == nullptr (persons-only mission, scenario A) the injury factor is
/// dropped. The exponent m + v/2 is capped at 100 (also for NaN) so that mu
/// and its sums stay finite for the planner whatever the posterior.
/// Arrays: eta_m, eta_v, zeta_m, zeta_v, explored, mu of length N. The
/// runtime passes the parts' marginal means and variances: the Gaussian
/// (Laplace) means, or the simplified-Laplace corrected ones when
/// Options::simplified_laplace is set (sarrt/marginals.hpp); with
/// Options::theta_integration the mixture's variance and the location
/// that makes exp(eta_m + eta_v / 2) and E[logistic(zeta)] the mixture's
/// (marginals.hpp mix_belief_location), so mu is E[lambda r q] under the
/// mixture over theta.
/// O(N) (O(32 N) with injury). Does not allocate. Cannot fail.
void belief_map(std::int32_t N, double area_km2, const double* eta_m, const double* eta_v,
                const double* zeta_m, const double* zeta_v, const std::uint8_t* explored,
                double* mu) noexcept;

}  // namespace sarrt
