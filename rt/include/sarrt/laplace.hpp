// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/laplace.hpp: inference of one model part (docs/model.md sections 2-4):
// Newton mode, Laplace approximation, marginals, empirical Bayes over theta.
//
// Part 0 (Poisson):  n_c ~ Poisson(E_c exp(eta_c))
// Part 1 (binomial): m_c ~ Bin(n_c, logistic(eta_c))
// eta = A z, A = [I X], z = (xi[0..N), beta[0..p)), X from the pack's
// FixedEffect table (cov_index -1: intercept x = 1, else covariate column).
// Prior z ~ N(mu, Qz^-1), Qz = blockdiag(Q(theta), diag(1/s_k²)), mu = (0, m_k).
//
// Numerics (all on the pack's fixed pattern; one shared value buffer V):
// - P = Qz + A'WA is assembled into V through Q2L, B2L, F2L (W only at visited
//   cells: O(nnz_q + visited p²)), factored by ldl_factor, solved by ldl_solve.
// - Newton on f(z) = log p(y|eta) - 1/2 (z-mu)'Qz(z-mu) (strictly concave),
//   warm-started from the previous mode. Stopping test on the Newton
//   decrement lambda = sqrt(grad' P^-1 grad), which bounds |dz_i| / sd_i for
//   every latent (sd_i the Laplace marginal SD): converged when lambda <=
//   newton_tol, or at the rounding floor (lambda stops falling
//   quadratically after a full step in the trusted region lambda <= 0.05,
//   where the full step is taken without a line search); above 0.05 the
//   step is halved until f does not decrease. No test compares values of f
//   near the mode, so rounding cannot make Newton run to max_newton at a
//   mode it has reached. The last (tiny) step is taken without refactoring:
//   the factor at the returned mode is the one of the last factored
//   iterate, O(lambda) SD away. laplace_update (not laplace_fit,
//   laplace_at_theta or the finite-difference Hessians) also stops when the
//   quadratic convergence seen in its own Newton run predicts the next
//   decrement below newton_tol: lambda <= 10 newton_tol and
//   4 C lambda^2 <= newton_tol, C the largest lambda_{k+1} / lambda_k^2
//   after a full step in this run; that saves the confirming factorization
//   (tested: tests/test_newton_stop.cpp).
// - Laplace log marginal likelihood with every constant:
//     log p(y|z*) - 1/2 (z*-mu)'Qz(z*-mu) + 1/2 log|Qz| - 1/2 log|P| ,
//   (the 2 pi terms cancel), log|Q| in closed form (gmrf.hpp), log|P| from D.
// - Exact gradient of F(theta) = log p(y|theta) + log pi(theta):
//     dF/dθ_k = -1/2 xi*' dQ_k xi* + 1/2 dlog|Q|/dθ_k
//               - 1/2 [ tr(P^-1 dQ_k) + sum_c W'_c (d eta*_c/dθ_k) Var(eta_c) ] + dlog pi/dθ_k
//   with dz*/dθ_k = -P^-1 [dQ_k xi*; 0] (one solve per component, done before
//   ldl_selinv overwrites the factor), tr(P^-1 dQ_k) on the Q pattern (which
//   lies inside L's) and Var(eta_c) from the selected inverse.
// - Marginals: sd of every latent, and Var(eta_c) = S_cc + 2 x_c'S_{c,beta}
//   + x_c'S_{beta,beta} x_c from the selected inverse's field-fixed entries.
// - Optional (LaplaceOptions::simplified_laplace): eta_mean corrected for the
//   likelihood's skewness (sarrt/marginals.hpp), computed after the commit
//   (and after the EB trials) from the committed mode and Var(eta_c); z,
//   sd, eta_var and the EB path are those of plain Laplace, bit for bit.
// - Theta integration (laplace_integrate_theta, and laplace_update with
//   LaplaceOptions::theta_integration): the marginals of eta mixed over a
//   central composite design around the EB mode (marginals.hpp), the
//   design points' marginals held in the scratch only (no further posterior).
//
// Empirical Bayes step (2-D trust region, quasi-Newton, projected at the box):
//   delta = -H^-1 g with H a negative-definite model Hessian of F, clipped to
//   the trust radius (<= max_theta_step in each log unit). A coordinate on a
//   bound of the theta box whose gradient points out of the box is held
//   and the step is the reduced one, -g_k / H_kk, in the other; the step is
//   then shortened to stay in the box. "Converged" means the projected
//   gradient (zero in held coordinates) is <= eb_grad_tol; laplace_fit
//   reports kIterationCap wherever it is not, also when no further step is
//   possible. laplace_fit builds H by central differences of the exact
//   gradient at each iterate (robust to start far away; its evaluations
//   use newton_tol <= 1e-8 and are dropped if they do not converge).
//   laplace_update with a stored H takes its first step with the gradient
//   of the previous update (lagged by the latest observations) so that an
//   update costs one selected inverse when theta is steady: mode at theta
//   with the latest data (factorizations only), mode at the trial theta,
//   keep it if F increases, else re-factor at theta; then one selected
//   inverse for gradient + marginals at the kept theta. Then, with the
//   fresh gradient, further trials (BFGS updates of H, one selected inverse
//   each) while the full projected step is predicted to gain >= eb_gain_tol
//   in F or to move theta by >= eb_track_step, up to max_eb_steps trial
//   points in all: the update tracks a from-scratch fit (tested along a
//   mission replay: |dtheta| <= 0.01, |dmean|/sd <= 0.005 with the
//   defaults). A rejected step halves the radius; the posterior stays at
//   the previous theta (still a valid, consistent result).
// Guard against the field collapsing (sigma -> 0, i.e. log tau running off):
//   1. the PC prior (docs/model.md 3): on the theta scale its sigma part is
//      log l2 - l2 sigma + log sigma (Jacobian), which goes to -inf as
//      sigma -> 0 while log p(y|theta) tends to a constant (field off), so
//      F has an interior maximum in log sigma whatever the data;
//   2. the step limit max_theta_step (default 0.5 per update) so one early,
//      uninformative observation cannot move theta far away, and the warm
//      start cannot end up on the flat collapsed plateau in one step;
//   3. hard box [log_rho_min, log_rho_max] x [log_sigma_min, log_sigma_max]
//      (defaults: rho in [h/2, 10*max(W,H)], sigma in [e^-6, e^3]), so even
//      a pack without a prior cannot collapse to sigma = 0 numerically.
//
// Failure: if no factorization succeeds at the current theta with the new
// data (non-PD pivot, or Newton cannot improve f), the posterior passed in is
// left exactly as it was (bit-for-bit) and the status says so; the report's
// outcome is kFailedKeptLast. A failure at a trial theta of an EB step only
// rejects that step. The posterior is written only after a successful
// factorization, at a point where nothing can fail any more.
//
// Everything here is noexcept and does not allocate.
#pragma once
#include <cstdint>

#include "sarrt/budget.hpp"
#include "sarrt/config.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/ldl.hpp"
#include "sarrt/marginals.hpp"
#include "sarrt/pack.hpp"
#include "sarrt/status.hpp"

namespace sarrt {

/// Likelihood of a part (PartInfo::likelihood).
enum Likelihood : std::int32_t { kPoisson = 0, kBinomial = 1 };

/// Observations of one part: part_data_clear + part_data_add. The arrays
/// live where the pointers say (set by the owner for N cells: the runtime's
/// part data piece, PartDataBuffer below for host code). The runtime's two
/// parts share `visited` (both see every observation, in the same order)
/// and the binomial part's `e` is the Poisson part's `y` (the trials n_c are
/// the detected counts): part_data_add writes the same values into them.
struct PartData {
  std::int32_t likelihood;            ///< kPoisson or kBinomial
  std::int32_t n_cells;               ///< N
  std::int32_t n_visited;
  std::int32_t* visited;              ///< [n_visited] visited cells, in visit order
  std::uint8_t* is_visited;           ///< [N] 1 if visited
  double* y;                          ///< [N] Poisson: n_c; binomial: m_c (0 if unvisited)
  double* e;                          ///< [N] Poisson: exposure E_c; binomial: trials n_c (0 if unvisited)
  double log_const_sum;               ///< sum over the visited cells, in visit order, of -log n_c! (Poisson)
                                      ///< or log C(n_c, m_c) (binomial): the constant of log p(y|eta)
};

/// A PartData with its own arrays for any lattice of the profile (host tools
/// and tests). Copy one with part_data_copy (a plain copy would share the
/// other's arrays).
struct PartDataBuffer : PartData {
  std::int32_t visited_storage[kMaxCells];
  std::uint8_t is_visited_storage[kMaxCells];
  double y_storage[kMaxCells];
  double e_storage[kMaxCells];
  PartDataBuffer() noexcept : PartData() {
    visited = visited_storage;
    is_visited = is_visited_storage;
    y = y_storage;
    e = e_storage;
  }
  PartDataBuffer(const PartDataBuffer&) = delete;
  PartDataBuffer& operator=(const PartDataBuffer&) = delete;
};

/// Copies the observations of `from` into `to`'s own arrays (which must hold
/// from.n_cells cells). O(N). Cannot fail (nothing happens for a null to).
void part_data_copy(const PartData& from, PartData* to) noexcept;

/// Empties `d` for a part with N cells. O(N). kInvalidArgument on bad args.
[[nodiscard]] Status part_data_clear(PartData* d, std::int32_t likelihood, std::int32_t n_cells) noexcept;

/// Adds one visited cell. Poisson: y = n_c (integer >= 0), e = E_c >= 0.
/// Binomial: y = m_c, e = n_c, integers with 0 <= m_c <= n_c. Counts must be
/// <= kMaxCount. Fails (kOutOfRange, kAlreadyExplored, kInvalidArgument) and
/// changes nothing on bad input. O(1) (log-factorials by Stirling's series
/// beyond 32, exact sums of log below).
inline constexpr double kMaxCount = 1.0e6;
[[nodiscard]] Status part_data_add(PartData* d, std::int32_t cell, double y, double e) noexcept;

/// The model of one part: pointers into the validated pack plus the prior.
struct LaplaceModel {
  const PackView* pack;
  const PartView* part;
  const GmrfTable* gmrf;
  std::int32_t likelihood;
  std::int32_t n_cells;  ///< N
  std::int32_t p;        ///< fixed effects
  std::int32_t n;        ///< N + p
  LdlPattern pat;
  PcPriorParams pc;
  double theta_init[2];
};

/// Binds part `part` (0, 1) of a validated pack. Fails with kInvalidArgument
/// if the part is absent, its likelihood code is not 0/1, or the Q pattern's
/// columns do not start with their diagonal; O(N).
[[nodiscard]] Status laplace_model_init(const PackView& pack, std::int32_t part, const GmrfTable& gmrf,
                                        LaplaceModel* out) noexcept;

/// Posterior of one part: the Gaussian approximation at theta.
struct PartPosterior {
  bool valid;                    ///< false: never fitted (or cleared)
  std::int32_t n, p, n_cells;
  std::int32_t n_visited;        ///< observations included
  double theta[2];               ///< (log rho, log sigma)
  double rho, sigma, kappa, tau;
  double z[kMaxLatent];          ///< [n] mode z*, original latent order (field, then fixed)
  double sd_fixed[kMaxFixed];    ///< [p] marginal SD of the fixed effects (z[N..n))
  /// Optional (host tools and tests; the runtime leaves it null, the device
  /// never reads latent SDs: eta_sd() gives sd(eta_c) from eta_var): if
  /// non-null, [n] marginal SD of every latent, written with the posterior.
  /// laplace_posterior_clear keeps it.
  double* latent_sd;
  double eta_mean[kMaxCells];    ///< [N] E(eta_c) = (A z*)_c
  double eta_var[kMaxCells];     ///< [N] Var(eta_c)
  double log_ml;                 ///< Laplace log p(y|theta), all constants
  double log_prior;              ///< log pi(theta), theta scale (docs/model.md 3)
  double grad[2];                ///< dF/dtheta at theta, F = log_ml + log_prior
  double hess[3];                ///< EB model Hessian of F (h00, h01, h11), negative definite
  bool hess_valid;
  double trust_radius;           ///< current EB trust radius (log units)
};

/// Makes `post` an invalid (unfitted) posterior of the model. O(1).
void laplace_posterior_clear(const LaplaceModel& m, PartPosterior* post) noexcept;

/// Shared scratch: the work vectors and the address of the value buffer of
/// ldl.hpp (D then L, then the selected inverse), which lives elsewhere (the
/// runtime's factor pieces; LaplaceScratchBuffer below for host code). Both
/// parts use it one after the other. The value buffer is given in two
/// segments: a model's n + nnz(L) slots are all in vseg[0] if they fit in
/// vseg_slots[0], else split at the largest prefix of whole columns that fits
/// (ldl.hpp LdlValues), the rest in vseg[1], which must then hold them
/// (laplace_values_fit). Results are bit-identical for every split.
struct LaplaceScratch {
  double* vseg[2];                  ///< value buffer segments (vseg[1] may be null if unused)
  std::int64_t vseg_slots[2];       ///< their capacity in doubles
  double ldl_x[kMaxLatent];         ///< LdlWork::x (kept zero)
  std::int32_t ldl_iw[3 * kMaxLatent];
  double z[kMaxLatent];             ///< current Newton iterate (original order)
  double z_try[kMaxLatent];
  double z_keep[kMaxLatent];        ///< mode at the current theta during an update's EB trial
  double g[kMaxLatent];             ///< gradient, then Newton step (pivot order)
  double t1[kMaxLatent];            ///< temporaries
  double t2[kMaxLatent];
  double dz[2][kMaxLatent];         ///< dz*/dtheta_k (original order)
  double eta[kMaxCells];            ///< linear predictor at visited cells
  double w[kMaxCells];              ///< W_c at visited cells
  bool sens_valid;                  ///< dz holds dz*/dtheta of the last finished theta
};

/// The value buffer of model m in segments seg0 (seg0_slots doubles) and
/// seg1 (split as said above). O(log n).
LdlValues laplace_values_in(const LaplaceModel& m, double* seg0, double* seg1, std::int64_t seg0_slots) noexcept;
/// True if the segments hold the value buffer of model m. O(log n).
bool laplace_values_fit_in(const LaplaceModel& m, const double* seg0, const double* seg1, std::int64_t seg0_slots,
                           std::int64_t seg1_slots) noexcept;
/// laplace_values_in with s's segments.
LdlValues laplace_values(const LaplaceModel& m, const LaplaceScratch& s) noexcept;

/// A LaplaceScratch with its own one-segment value buffer of the profile's
/// capacity (host tools and tests: allocate it on the heap, it is large).
struct LaplaceScratchBuffer : LaplaceScratch {
  double values[kMaxLatent + kMaxNnzL];
  LaplaceScratchBuffer() noexcept : LaplaceScratch() {
    vseg[0] = values;
    vseg[1] = nullptr;
    vseg_slots[0] = static_cast<std::int64_t>(kMaxLatent) + kMaxNnzL;
    vseg_slots[1] = 0;
  }
  LaplaceScratchBuffer(const LaplaceScratchBuffer&) = delete;
  LaplaceScratchBuffer& operator=(const LaplaceScratchBuffer&) = delete;
};

struct LaplaceOptions {
  double newton_tol;        ///< converged when the Newton decrement (SD units) is <= newton_tol
  std::int32_t max_newton;  ///< Newton iterations per theta
  std::int32_t max_halvings;
  std::int32_t max_eb_steps;   ///< accepted + rejected EB trial points
  double eb_grad_tol;       ///< EB converged when |projected grad F|_inf <= eb_grad_tol
  double eb_step_tol;       ///< ... or the step is below this (log units)
  double eb_gain_tol;       ///< laplace_update skips a trial whose predicted gain in F is below this ...
  double eb_track_step;     ///< ... and whose predicted theta step (|.|_inf, log units) is below this
  double max_theta_step;    ///< trust radius cap, log units per component
  double min_pivot;         ///< ldl_factor's threshold
  double log_rho_min, log_rho_max, log_sigma_min, log_sigma_max;  ///< theta box (guard 3)
  /// Skewness-corrected marginal means (sarrt/marginals.hpp, in the spirit
  /// of INLA's simplified Laplace): after the commit, eta_mean holds
  /// E(eta_c) corrected to first order in the likelihood's third
  /// derivatives. Costs one more factorization and one solve per call,
  /// asked of the budget as optional work after the EB trials (refused:
  /// plain Laplace means, outcome kIterationCap / kDeadline). Default off.
  bool simplified_laplace;
  /// Theta integration in laplace_update (marginals.hpp, INLA's "ccd"):
  /// after the commit and the simplified-Laplace correction, the eta
  /// marginals of the posterior (eta_mean, eta_var) are replaced by those of
  /// the mixture over the central composite design around the committed
  /// theta (its EB Hessian; mean and variance of the mixture, the design
  /// points' means corrected too if simplified_laplace). z, theta, log_ml,
  /// grad, hess and the EB path are those without it, bit for bit.
  /// Optional work, point by point (laplace_integrate_theta's rules); the
  /// mixture is over the points done, outcome kIterationCap / kDeadline if
  /// the design was cut. Needs a stored EB Hessian (hess_valid) and
  /// converged Newton at theta; else nothing is mixed. Default off.
  bool theta_integration;
};

/// Defaults for bounded updates (laplace_update): newton_tol 1e-4 (decrement,
/// SD units; the last step is still taken, so the mode is accurate to
/// newton_tol / 4 SD, the factor and marginals to 10 newton_tol = 1e-3 SD:
/// the predicted stop above), 20 Newton steps, up to 6 EB trial points (eb_gain_tol 1e-3,
/// eb_track_step 0.002), step cap 0.5. Box from the model.
LaplaceOptions laplace_update_options(const LaplaceModel& m) noexcept;
/// Defaults for fits to convergence (laplace_fit): newton_tol 1e-8,
/// 50 Newton steps, 60 EB points, grad tol 1e-6, step cap 1.0.
LaplaceOptions laplace_fit_options(const LaplaceModel& m) noexcept;

struct LaplaceReport {
  Status status;
  Outcome outcome;
  std::int32_t newton_iterations;
  std::int32_t eb_steps;          ///< trial thetas evaluated (accepted or not)
  std::int32_t eb_accepted;
  std::int32_t factorizations;
  std::int32_t selinvs;
  std::int32_t corrections;       ///< simplified-Laplace mean corrections applied (the commit's, design points')
  std::int32_t design_points;     ///< theta integration: design points mixed, the centre included (0: none)
};

/// Posterior at a fixed theta: Newton from post->z if post->valid (else from
/// mu), then log_ml, log_prior, grad (exact, see above) and the marginals.
/// hess/trust_radius of *post are kept. On failure *post is unchanged.
/// Cost: Newton factorizations + 2 solves + one selected inverse.
[[nodiscard]] Status laplace_at_theta(const LaplaceModel& m, const PartData& d, const double theta[2],
                                      const LaplaceOptions& opt, LaplaceScratch& s, PartPosterior* post,
                                      LaplaceReport* rep) noexcept;

/// Fits to convergence from scratch (theta from the pack's init, z = mu):
/// EB by trust-region Newton with finite-difference Hessians of the exact
/// gradient. On failure *post is unchanged. Outcome kConverged or
/// kIterationCap (max_eb_steps reached; *post holds the best point).
[[nodiscard]] Status laplace_fit(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt,
                                 LaplaceScratch& s, PartPosterior* post, LaplaceReport* rep) noexcept;

/// Bounded incremental update after further observations: warm start from
/// *post (if valid; else as laplace_fit but bounded), mode at the current
/// theta with the latest data, then up to opt.max_eb_steps EB trial points
/// (laplace.hpp above), each committed if it improves F.
///
/// Budget (budget.hpp; Budget{0, 0}, a negative cap without a deadline, or a
/// deadline without a clock: kInvalidArgument, nothing changed). Every
/// factorization and selected inverse asks one budget controller before it
/// starts:
/// - max_iterations = k > 0: at most k factorizations. The commit point is
///   reserved inside the cap (a trial starts only if the return to theta
///   still fits). At least one factorization always runs, so the latest data
///   are always committed under a cap; if the cap ends Newton at theta, the
///   last factored iterate is committed and the outcome is kIterationCap.
/// - Selected inverses: at most the number of factorizations, and at most
///   3 + max_eb_steps (one per commit or accepted trial, two for a
///   finite-difference Hessian when none is stored), plus kCcdPoints - 1
///   with theta_integration (one per design point).
/// - deadline_ns (with clock): the clock is read before each factorization
///   and selected inverse; none starts once it reads >= deadline_ns, so the
///   call ends at most one factorization or one selected inverse after the
///   deadline. Optional work (a further Newton step before the commit, an EB
///   trial) starts only if its predicted time (the longest factorization and
///   selected inverse measured in this call) plus the commit's fits. If the
///   deadline leaves no room for the commit point (the selected inverse at
///   the updated mode), nothing is committed: *post is left bit-for-bit as it
///   was (its n_visited tells which data it includes) and the outcome is
///   kDeadline. Whenever the deadline stopped anything, the outcome is
///   kDeadline.
[[nodiscard]] Status laplace_update(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt,
                                    const Budget& budget, const Clock* clock, LaplaceScratch& s,
                                    PartPosterior* post, LaplaceReport* rep) noexcept;

/// Theta integration (sarrt/marginals.hpp: INLA's int.strategy "ccd").
struct ThetaIntegration {
  std::int32_t points;                 ///< design points evaluated, the centre included (1..kCcdPoints)
  double theta[kCcdPoints][2];         ///< the design (clamped into the theta box)
  double F[kCcdPoints];                ///< log_ml + log_prior at each evaluated point
  double weight[kCcdPoints];           ///< integration weights of the evaluated points (sum 1)
};

/// Mixes the marginals of eta over a central composite design around the
/// EB mode `mode` (valid, with its EB Hessian: hess_valid, and the data of
/// `d`): the centre is `mode` itself, each other point a Laplace fit at its
/// theta (Newton warm-started at mode.z, then one selected inverse, and the
/// simplified-Laplace correction if opt.simplified_laplace), its marginals
/// kept in the scratch only (`work` is not used and may be null; the
/// argument stays for compatibility). The same loop is laplace_update's
/// theta_integration. Writes the mixed mean and variance of every eta_c
/// into eta_mean[N], eta_var[N]; `mode` is not changed. Anytime: each point
/// asks the budget (laplace_update's rules: cap = factorizations, deadline
/// with clock) for room for two factorizations (three with the
/// correction) and a selected inverse before it starts, and its Newton
/// keeps the room for its selected inverse and correction;
/// the mixture is over the points done (outcome kIterationCap / kDeadline
/// if the design was cut, kConverged if complete). A point whose Newton
/// fails or does not converge (or whose correction the budget refused)
/// gets weight 0. kInvalidArgument (nothing written) on a bad budget, an
/// invalid mode or one without its Hessian, or `work` / the output arrays
/// aliasing `mode`.
/// Cost: up to 8 x (Newton + one selected inverse [+ one factorization]).
[[nodiscard]] Status laplace_integrate_theta(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt,
                                             const Budget& budget, const Clock* clock, LaplaceScratch& s,
                                             const PartPosterior& mode, PartPosterior* work, double* eta_mean,
                                             double* eta_var, ThetaIntegration* out, LaplaceReport* rep) noexcept;

}  // namespace sarrt
