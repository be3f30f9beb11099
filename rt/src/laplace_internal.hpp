// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// laplace_internal.hpp: pieces shared by laplace.cpp (mode, Laplace value,
// gradient, marginals) and eb.cpp (the theta steps). Not installed.
#pragma once
#include "sarrt/laplace.hpp"

namespace sarrt {
namespace detail {

/// The budget controller of one laplace_* call: every factorization and
/// every selected inverse asks it before it starts (ctl_allow_factor /
/// ctl_allow_selinv) and is charged when it starts (ctl_charge_*).
/// Cap (budget.max_iterations = k > 0): a factorization may start only if
/// facts + 1 + reserve <= k, where `reserve` factorizations are held back for
/// the commit point (the return to theta after a rejected EB trial).
/// Deadline (budget.deadline_ns with clock): nothing starts once the clock
/// reads >= deadline; optional work (an EB trial, a further Newton step
/// before the commit) also needs the predicted time of itself plus the
/// reserved commit work, from the durations measured earlier in this call.
struct Ctl {
  const Budget* budget;  // null: unlimited
  const Clock* clock;    // null: no deadline
  std::int64_t facts;    // factorizations started
  std::int64_t selinvs;  // selected inverses started
  std::int32_t reserve;  // factorizations held back for the commit (cap)
  std::int32_t reserve_selinv;  // selected inverses held back (deadline prediction)
  Outcome stop_reason;   // set when a request is first refused
  bool stopped;
  std::uint64_t t_read;   // last clock reading
  std::uint64_t t_start;  // clock reading at the start of the last unit
  std::int32_t last_kind; // 0 none, 1 factorization, 2 selected inverse
  std::uint64_t est[2];   // largest measured duration: factorization, selected inverse (0: unknown)
  bool predict_stop;      // Newton may stop on its predicted next decrement (laplace_update)
};
/// A controller for one call (budget may be null: unlimited).
Ctl ctl_make(const Budget* budget, const Clock* clock) noexcept;
/// May one factorization start now, keeping the reserves? Records why not.
bool ctl_allow_factor(Ctl& c) noexcept;
/// May one selected inverse start now? (Only the deadline limits it.)
bool ctl_allow_selinv(Ctl& c) noexcept;
/// Is there room for nf factorizations and ns selected inverses beyond the
/// reserves (cap, and predicted time before the deadline)? Does not stop;
/// *why says which limit said no.
bool ctl_room(Ctl& c, std::int32_t nf, std::int32_t ns, Outcome* why) noexcept;
/// Charges a unit that is starting now (after an allow that returned true).
void ctl_charge_factor(Ctl& c) noexcept;
void ctl_charge_selinv(Ctl& c) noexcept;

/// Result of evaluating F at one theta (mode found, factor of P in s.V).
struct ThetaEval {
  double theta[2];
  double log_ml;
  double log_prior;
  double F;              // log_ml + log_prior
  bool converged;        // Newton converged (false: budget ended it)
};

/// Prepares scratch for a top-level call (zeroes LdlWork::x). O(n).
void scratch_begin(const LaplaceModel& m, LaplaceScratch& s) noexcept;

/// Writes the prior mean mu into z[n].
void prior_mean(const LaplaceModel& m, double* z) noexcept;

/// Newton from s.z at theta; on success s.z is the mode, s.V its factor,
/// *out the Laplace value. Status kNotPositiveDefinite / kNoProgress on failure
/// (s.z then undefined); kNoProgress with ctl.stopped if the budget refused
/// the first factorization. Stops on the Newton decrement (laplace.hpp).
Status eval_theta(const LaplaceModel& m, const PartData& d, const double theta[2], const LaplaceOptions& opt,
                  LaplaceScratch& s, Ctl& ctl, LaplaceReport& rep, ThetaEval* out) noexcept;

/// With the factor of P at the mode of theta in s.V: the sensitivities
/// s.dz[k] = dz*/dtheta_k = -P^-1 [dQ_k xi*; 0] (two solves), the
/// coefficients dq[k] of dQ/dtheta_k and the explicit gradient terms
/// expl[k] = -1/2 xi*' dQ_k xi*. O(nnz(L) + nnz(Q)). Keeps the factor.
void sensitivities(const LaplaceModel& m, const GmrfTheta& t, LaplaceScratch& s, QCoef dq[2],
                   double expl[2]) noexcept;

/// After a successful eval_theta and ctl_allow_selinv: the two sensitivity
/// solves, the selected inverse (destroys the factor; charged to ctl), the
/// exact gradient grad[2] of F; if `post` is non-null also commits theta,
/// mode, marginals and values into it (hess and trust_radius untouched).
/// Cannot fail.
void finish_theta(const LaplaceModel& m, const PartData& d, const ThetaEval& ev, LaplaceScratch& s, Ctl& ctl,
                  LaplaceReport& rep, double grad[2], PartPosterior* post) noexcept;

/// The simplified-Laplace mean correction (sarrt/marginals.hpp) of a
/// committed posterior, if opt.simplified_laplace: one factorization of P
/// at post's mode (asked of and charged to ctl; optional work, skipped when
/// refused) and one solve; then post->eta_mean holds the corrected means.
/// Uses post->eta_var (the plain Laplace variances of the commit). Leaves
/// s.V factored at the mode. Returns true if the correction was applied
/// (rep.corrections counts it).
bool correct_marginals(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s,
                       Ctl& ctl, LaplaceReport& rep, PartPosterior* post) noexcept;

/// The same correction from explicit arrays (a design point of the theta
/// integration, whose marginals are not in a posterior): z[n] the mode at
/// theta (may be s.z), var[N] its plain Laplace Var(eta_c); adds the shift
/// to mean[N]. One factorization (asked of ctl), one solve; var and mean
/// must not be scratch arrays other than s.dz. Returns true if applied.
bool correct_means(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s,
                   Ctl& ctl, LaplaceReport& rep, const double theta[2], const double* z, const double* var,
                   double* mean) noexcept;

/// After finish_theta (the selected inverse in the value buffer, s.z the
/// mode): mean[c] = (A s.z)_c and var[c] = Var(eta_c) for every cell. O(N p²).
void marginals_of_selinv(const LaplaceModel& m, const LaplaceScratch& s, double* mean, double* var) noexcept;

/// P = Qz + A'WA at theta with W at z[n] (the first d.n_visited
/// observations of d), assembled and factored into s's value buffer (s.z = z
/// afterwards; s.t1, s.t2, s.eta, s.w written; ldl_x zeroed first). One
/// factorization, not charged to any budget. ldl_factor's status.
/// (posterior_draw.cpp: the factor of a committed posterior's mode.)
Status factor_at(const LaplaceModel& m, const PartData& d, const double theta[2], const double* z,
                 double min_pivot, LaplaceScratch& s) noexcept;

/// x[k] = X_ck for k < m.p: the fixed-effect part of row c of A = [I X]
/// (the covariate of fixed effect k at cell c, 1 for the intercept). O(p).
void design_row(const LaplaceModel& m, std::int32_t c, double* x) noexcept;

/// Clamps theta into the option box.
void clamp_theta(const LaplaceOptions& opt, double theta[2]) noexcept;

}  // namespace detail
}  // namespace sarrt
