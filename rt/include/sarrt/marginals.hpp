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
//
// Theta integration (the ccd int.strategy of INLA): a central composite
// design of kCcdPoints points around the EB mode theta* of one part,
// theta_k = theta* + L z_k with L L' = (-H)^-1 (H the EB model Hessian of
// F = log p(y|theta) + log pi(theta)), z_0 = 0, axial points +-sqrt(2) f0
// e_i and factorial points (+-f0, +-f0); design weights Delta_k of R-INLA
// (non-centre 1 / ((np - 1)(1 + e^{-d f0^2/2}(f0^2 - 1))), centre the
// rest), which integrate a Gaussian exactly to second order; integration
// weights w_k proportional to Delta_k exp(F(theta_k) - F(theta*)). The mixed
// marginal of eta_c has mean sum w_k m_k and variance
// sum w_k (v_k + m_k^2) - mean^2.
//
// Skew-normal marginals (INLA's simplified Laplace fits a skew-normal to
// mean, variance and the third cumulant of each marginal): the third
// cumulant of eta_c is kappa3_c = sum_{c'} g'''_{c'} Cov(eta_c, eta_c')^3
// over visited cells c' (first order in the cubic term, as for the mean);
// laplace_third_cumulants computes it at a posterior's mode (CumulantMethod),
// skewnormal_fit matches a skew-normal SN(xi, omega, alpha) to (mean,
// variance, kappa3), and skewnormal_quantile / skewnormal_log_mgf give its
// interval endpoints and log E[exp(eta)].
#pragma once
#include <cstdint>

#include "sarrt/status.hpp"

namespace sarrt {

struct LaplaceModel;
struct PartData;
struct LaplaceOptions;
struct LaplaceScratch;
struct PartPosterior;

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

/// Points of the 2-D central composite design (centre, 4 axial, 4 factorial).
inline constexpr std::int32_t kCcdPoints = 9;
/// R-INLA's default scaling f0 of the design.
inline constexpr double kCcdF0 = 1.1;

/// The design around theta (theta box not applied: the caller clamps).
/// hess = (h00, h01, h11) must be negative definite and finite, f0 > 1
/// (the centre weight is positive then); else kInvalidArgument and nothing
/// written. points[2k], points[2k+1]: theta_k; delta[k]: design weights
/// (sum 1; delta[0] the centre's). O(1).
[[nodiscard]] Status ccd_design(const double theta[2], const double hess[3], double f0, double* points,
                                double* delta) noexcept;

/// Integration weights w[k] = delta[k] exp(F[k] - F[0]) / sum, over k < n
/// (F[0] the centre's; a non-finite F[k] gets weight 0; exponents capped at
/// 50). Returns the sum before normalization (> 0 when F[0] is finite).
double ccd_weights(std::int32_t n, const double* delta, const double* F, double* w) noexcept;

/// Starts a mixture over n cells with weight w: acc_m[c] = w mean[c],
/// acc_s2[c] = w (var[c] + mean[c]^2); acc_m / acc_s2 may be mean / var
/// (in place). O(n).
void mix_start(std::int32_t n, double w, const double* mean, const double* var, double* acc_m,
               double* acc_s2) noexcept;

/// Mixture accumulation over n cells: acc_m[c] += w mean[c],
/// acc_s2[c] += w (var[c] + mean[c]^2). O(n).
void mix_accumulate(std::int32_t n, double w, const double* mean, const double* var, double* acc_m,
                    double* acc_s2) noexcept;

/// What the belief map (belief.hpp) needs of a mixture over n cells:
/// f[c] = E[exp(eta_c)] (likelihood 0; exponent capped at 100 as the
/// belief map does) or E[logistic(eta_c)] (1) of one component N(mean,
/// var), accumulated as f_acc[c] += w f[c] (start: set = true writes
/// f_acc[c] = w f[c]). O(n) (O(32 n) binomial).
void mix_accumulate_belief(std::int32_t likelihood, std::int32_t n, double w, const double* mean, const double* var,
                           double* f_acc, bool set) noexcept;

/// Turns a finished mixture (mix_finish: mean[c], var[c]) and its belief
/// accumulation f_acc (weights summing to `total`) into the Gaussian the
/// belief map reads: var[c] stays the mixture's variance, mean[c] becomes
/// the location whose Gaussian with that variance has the mixture's
/// E[exp(eta_c)] (likelihood 0: log(f) - var / 2) or E[logistic(eta_c)]
/// (1: belief.hpp logistic_location from the mixture mean). A cell whose
/// expectation is not positive and finite keeps the mixture mean. O(n)
/// (binomial: up to 12 trapezoid rules per cell).
void mix_belief_location(std::int32_t likelihood, std::int32_t n, double total, const double* f_acc, double* mean,
                         const double* var) noexcept;

/// Normalizes accumulations made with weights summing to `total` (> 0) and
/// turns the second moments into variances, in place: acc_m[c] /= total,
/// acc_s2[c] = max(acc_s2[c] / total - acc_m[c]^2, 0). O(n).
void mix_finish(std::int32_t n, double total, double* acc_m, double* acc_s2) noexcept;

/// How laplace_third_cumulants gets Cov(eta_c, eta_c').
enum class CumulantMethod : std::int32_t {
  /// From one selected inverse: Cov(eta_c, eta_c') = Cov(eta_c, eta_c' | beta)
  /// + Cov(eta_c, beta) Sigma_bb^-1 Cov(beta, eta_c'); the second term (the
  /// fixed effects', reaching every pair) summed over all visited cells, the
  /// first over the precision's stencil pairs only (a packed p^3 / 6 tensor
  /// on the stack). O(nnz(Q) p^2 + (N + n_visited) p^3).
  kSelectedInverse = 0,
  /// The whole first-order sum: one solve with the factor per visited cell
  /// (a column of Cov(eta)). O(n_visited (nnz(L) + N p)).
  kExactSolves = 1,
};

/// Third cumulants kappa3[c] (c < N) of eta_c at the mode of `post` (valid,
/// fitted on `d` with model m: post.n == m.n): one factorization of P at
/// (post.theta, post.z), then by `method` (unbudgeted: host tools and tests
/// call it after a fit; the posterior and the stored data are not changed,
/// the scratch is). Failure causes: null kappa3, an invalid posterior or one
/// of another model, data of another model, an unknown method
/// (kInvalidArgument), a factorization that fails (its status). Without
/// visited cells every kappa3 is 0.
[[nodiscard]] Status laplace_third_cumulants(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt,
                                             LaplaceScratch& s, const PartPosterior& post, CumulantMethod method,
                                             double* kappa3) noexcept;

/// A skew-normal SN(xi, omega, alpha): density 2/omega phi(z) Phi(alpha z),
/// z = (x - xi) / omega; delta = alpha / sqrt(1 + alpha^2).
struct SkewNormal {
  double xi, omega, alpha, delta;
};

/// Largest |skewness| skewnormal_fit matches (the family's supremum is
/// 0.9953); larger ones are clamped to it.
inline constexpr double kMaxSkewness = 0.95;

/// The skew-normal with mean `mean`, variance `var` (> 0) and third cumulant
/// `kappa3` (skewness kappa3 / var^1.5 clamped to +-kMaxSkewness); kappa3 = 0
/// gives the Gaussian (alpha = 0). var not positive and finite, a
/// non-finite mean or kappa3, or a null out: kInvalidArgument, *out not
/// written. O(1).
[[nodiscard]] Status skewnormal_fit(double mean, double var, double kappa3, SkewNormal* out) noexcept;

/// P(X <= x) of the skew-normal: Phi(z) - 2 T(z, alpha) (Owen's T by a
/// 20-point Gauss-Legendre rule on |a| <= 1 and its reflection beyond). O(1).
double skewnormal_cdf(const SkewNormal& sn, double x) noexcept;

/// The p-quantile (0 < p < 1; else NaN) of the skew-normal: bisection on
/// skewnormal_cdf over xi +- 40 omega, 80 halvings. O(1).
double skewnormal_quantile(const SkewNormal& sn, double p) noexcept;

/// log E[exp(t X)] = log 2 + xi t + omega^2 t^2 / 2 + log Phi(delta omega t).
/// O(1).
double skewnormal_log_mgf(const SkewNormal& sn, double t) noexcept;

}  // namespace sarrt
