// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/knowledge_gradient.hpp: a knowledge-gradient (value-of-information)
// choice of the next cell for greedy (docs/planner.md section 9).
//
// Greedy explores the unexplored cell c of largest mu_c / t_uc (t_uc =
// flight from the UAV's cell u to c + explore time T_c, minutes). This scores
// a few candidates c by the expected two-step rate
//     V(c) = E_Z[ max_j (mu_c + mu_j(Z)) / (t_uc + t_cj) ]      (targets / minute)
// over unexplored j != c, where mu_j(Z) is the belief of j after the
// observation at c, by a linear-Gaussian preposterior of that observation:
// - part 0 (persons, Poisson n_c ~ Poisson(E_c exp(eta_c))): with v_c =
//   Var(eta_c) and W_c = the observation's expected Fisher information on
//   eta_c, the expected count nbar_c = A_c E[exp(eta_c)] (the exposure of a
//   full exploration is A_c), the posterior mean of every eta_j moves by
//   b_j Z, Z ~ N(0, 1) one scalar for the whole map, with
//       b_j = Cov(eta_j, eta_c) sqrt(W_c / (1 + v_c W_c)),
//   and Var(eta_j) falls by b_j^2 (a rank-one update P + W_c a_c a_c' of the
//   precision; the law of total variance), so A_j E[exp(eta_j) | Z] =
//   lambda_j exp(b_j Z - b_j^2 / 2) keeps its expectation (a martingale);
// - part 1 (injured, binomial m_c ~ Bin(n_c, logistic(zeta_c))): the same
//   with its own independent Z2 (the parts are independent a posteriori),
//   W_c = nbar_c q_c (1 - q_c), q_c = E[logistic(zeta_c)], and
//   E[logistic(zeta_j) | Z2] = expected_logistic(m_j + b_j Z2, v_j - b_j^2)
//   (belief.hpp), which keeps E[q_j] exactly (Gaussian convolution): the
//   lognormal factor exp(b Z - b^2/2) would not (logistic is not exp);
// so mu_j(Z, Z2) = mu_j exp(b0_j Z - b0_j^2 / 2) q_j(Z2) / q_j.
// Cov(eta_j, eta_c) = a_j' P^-1 a_c (a = row of A = [I X]) is one solve with
// the factor of P at the posterior's mode, the factor posterior_draw.hpp's
// laplace_draw builds (the same internal path). mu_c, the amount found at c,
// enters by its expectation (the max is over j only). E_Z by Gauss-Hermite
// quadrature: kKgNodes0 nodes in Z, kKgNodes1 in Z2. With b = 0 (the
// certainty-equivalent twin V_CE, Options::knowledge_gradient = 2) V is the
// plain two-step rate max_j (mu_c + mu_j) / (t_uc + t_cj): the difference
// between the two settings is the value of information alone.
//
// Everything here is noexcept, does not allocate and is deterministic (IEEE
// + - * / sqrt and exp, log: bit-identical across targets).
#pragma once
#include <cstdint>

#include "sarrt/laplace.hpp"
#include "sarrt/status.hpp"

namespace sarrt {

struct Workspace;

/// Candidate cells c scored per decision: the kKgCandidates unexplored
/// cells of largest greedy rate mu_c / t_uc.
inline constexpr std::int32_t kKgCandidates = 12;
/// Follow-up cells j per candidate: the kKgByRate unexplored cells j != c
/// of largest two-step rate (mu_c + mu_j) / (t_uc + t_cj) (so V_CE is the
/// exact maximum over all j), then (V only) the kKgByShift others of
/// largest |b0_j| mu_j / (t_uc + t_cj): the cells the observation at c can
/// lift most.
inline constexpr std::int32_t kKgByRate = 16;
inline constexpr std::int32_t kKgByShift = 8;
inline constexpr std::int32_t kKgTargets = kKgByRate + kKgByShift;
/// Gauss-Hermite nodes in Z (persons) and Z2 (injured).
/// (15 nodes integrate exp(b Z) to 1e-7 relative for |b| <= 3, the
/// shift of a prior sd of 3; E[logistic] given Z2 is smooth and bounded.)
inline constexpr std::int32_t kKgNodes0 = 15;
inline constexpr std::int32_t kKgNodes1 = 7;

/// Cov(eta_j, eta_cell) = a_j' P^-1 a_cell for j < N into cov[N], part m's
/// Laplace precision P at post's mode and theta with the first
/// post.n_visited observations of d (laplace_draw's factor: one assembly
/// and factorization) and one solve (ldl_solve) plus O(N p). cov[cell] is
/// Var(eta_cell) of the Gaussian at the mode. Overwrites s's value buffer,
/// s.z, s.t1, s.t2, s.eta, s.w, s.g and s.z_try; cov may be s.z_keep or any
/// array outside s. Fails with kInvalidArgument (null cov, cell outside
/// [0, N), the rest as laplace_draw), kNotPositiveDefinite; then cov is
/// untouched.
[[nodiscard]] Status laplace_eta_cov(const LaplaceModel& m, const PartData& d, const PartPosterior& post,
                                     std::int32_t cell, LaplaceScratch& s, double* cov) noexcept;

/// sqrt(W / (1 + v W)): b_j = Cov(eta_j, eta_c) times this for an
/// observation of expected Fisher information W >= 0 on eta_c, v = Var(eta_c)
/// >= 0. NaN for negative or NaN input. O(1).
double kg_shift_scale(double v, double w) noexcept;

/// One follow-up cell j of a candidate (kg_two_step_value).
struct KgTarget {
  double mu;  ///< belief mu_j >= 0 (expected detectable injured)
  double t;   ///< t_cj = flight c -> j + T_j > 0 (minutes)
  double b0;  ///< shift of eta_j per unit Z (0: certainty equivalence)
  double m1;  ///< injury part: E(zeta_j) (ignored without injury)
  double v1;  ///< injury part: Var(zeta_j) >= 0
  double b1;  ///< injury part: shift of zeta_j per unit Z2, b1^2 <= v1 (larger: clamped)
};

/// V = sum_a sum_b w_a w_b max_j (mu_c + mu_j(z_a, z2_b)) / (t_uc + t_j) over
/// targets[0..n), the Gauss-Hermite rule of kKgNodes0 x kKgNodes1 nodes
/// (only kKgNodes0 without injury), mu_j(Z, Z2) as at the top of this file
/// (mu_j exp(b0 Z - b0^2/2), times expected_logistic(m1 + b1 Z2, v1 - b1^2)
/// / expected_logistic(m1, v1) with injury; a target with q_j = 0 keeps
/// mu_j). n = 0: V = mu_c / t_uc. Targets/minute.
/// O(n (kKgNodes0 + kKgNodes0 kKgNodes1)) plus, with injury,
/// n (kKgNodes1 + 1) expected_logistic calls. Fails with kInvalidArgument
/// (null value, null targets with n > 0, n outside [0, kKgTargets], mu_c or
/// a mu_j negative or not finite, t_uc or a t_j not finite and > 0, a b
/// not finite, v1 negative or not finite with injury); then *value is
/// untouched.
[[nodiscard]] Status kg_two_step_value(double mu_c, double t_uc, const KgTarget* targets, std::int32_t n,
                                       bool injury, double* value) noexcept;

/// b_j (j < N) of part `part` for an observation at `cell` on the
/// runtime's posterior: Cov(eta_j, eta_cell) (laplace_eta_cov) times
/// kg_shift_scale(Cov(cell, cell), W_cell), W as at the top of this file
/// from the belief map's marginals (eta_mean, eta_var of the parts). One
/// factorization and solve. Writes only the runtime's scratch and factor
/// pieces (nothing they carry between calls) and, on success, b[N]. Fails,
/// b untouched, with kNotInitialized, kInvalidArgument (null b, bad part,
/// cell outside [0, N)), kCorruptPack (the pack changed since init),
/// kNotPositiveDefinite.
[[nodiscard]] Status knowledge_gradient_shift(Workspace& ws, std::int32_t part, std::int32_t cell,
                                              double* b) noexcept;

/// What the knowledge-gradient choice saw at one decision.
struct KgScores {
  std::int32_t n;                        ///< candidates scored (<= kKgCandidates)
  std::int32_t cell[kKgCandidates];      ///< candidate c, in greedy's order (best rate first)
  double rate[kKgCandidates];            ///< greedy's mu_c / t_uc
  double value[kKgCandidates];           ///< V(c) (mode 1) or V_CE(c) (mode 2)
  std::int32_t best;                     ///< index of the largest value (ties: the earlier, greedy's)
};

/// Scores the candidates from the UAV's cell on the runtime's belief:
/// mode 1 V(c) (knowledge gradient: two factorizations and kKgCandidates
/// solves per part), mode 2 V_CE(c) (b = 0, no factorization). `must`
/// (-1: none) is an unexplored cell scored in any case: when it is not
/// among the kKgCandidates best greedy rates it takes the last candidate's
/// place (MCTSJump's own first cell with Options::knowledge_gradient,
/// rt.hpp). Writes only the runtime's scratch and factor pieces and, on
/// success, *out. Fails, *out untouched, with kNotInitialized,
/// kInvalidArgument (null out, mode not 1 or 2, must not -1 and not an
/// unexplored cell), kCorruptPack, kNoUnexplored, kNotPositiveDefinite.
[[nodiscard]] Status knowledge_gradient_scores(Workspace& ws, std::int32_t mode, KgScores* out,
                                               std::int32_t must = -1) noexcept;

}  // namespace sarrt
