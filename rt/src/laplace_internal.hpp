// laplace_internal.hpp: pieces shared by laplace.cpp (mode, Laplace value,
// gradient, marginals) and eb.cpp (the theta steps). Not installed.
#pragma once
#include "sarrt/laplace.hpp"

namespace sarrt {
namespace detail {

/// Budget accounting: factorizations used, deadline.
struct Ctl {
  const Budget* budget;  // may be null: unlimited
  const Clock* clock;    // may be null
  std::int64_t used;     // factorizations so far
  Outcome stop_reason;   // set when allow() first returns false
  bool stopped;
};
/// May one more factorization (or selected inverse) start? Records why not.
bool ctl_allow(Ctl& c) noexcept;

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
/// (s.z then undefined).
Status eval_theta(const LaplaceModel& m, const PartData& d, const double theta[2], const LaplaceOptions& opt,
                  LaplaceScratch& s, Ctl& ctl, LaplaceReport& rep, ThetaEval* out) noexcept;

/// With the factor of P at the mode of theta in s.V: the sensitivities
/// s.dz[k] = dz*/dtheta_k = -P^-1 [dQ_k xi*; 0] (two solves), the
/// coefficients dq[k] of dQ/dtheta_k and the explicit gradient terms
/// expl[k] = -1/2 xi*' dQ_k xi*. O(nnz(L) + nnz(Q)). Keeps the factor.
void sensitivities(const LaplaceModel& m, const GmrfTheta& t, LaplaceScratch& s, QCoef dq[2],
                   double expl[2]) noexcept;

/// After a successful eval_theta: the two sensitivity solves, the selected
/// inverse (destroys the factor), the exact gradient grad[2] of F; if `post`
/// is non-null also commits theta, mode, marginals and values into it
/// (hess and trust_radius untouched). Cannot fail.
void finish_theta(const LaplaceModel& m, const PartData& d, const ThetaEval& ev, LaplaceScratch& s,
                  LaplaceReport& rep, double grad[2], PartPosterior* post) noexcept;

/// Clamps theta into the option box.
void clamp_theta(const LaplaceOptions& opt, double theta[2]) noexcept;

}  // namespace detail
}  // namespace sarrt
