// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// eb.cpp: empirical Bayes over theta = (log rho, log sigma) for one part
// (docs/model.md 4): laplace_fit (to convergence, finite-difference Hessians of the
// exact gradient) and laplace_update (bounded, BFGS-updated stored Hessian).
// See laplace.hpp for the step, the guard against field collapse and the
// failure contract.
#include <array>
#include <cmath>
#include <limits>

#include "laplace_internal.hpp"
#include "sarrt/laplace.hpp"

namespace sarrt {
namespace {

using detail::Ctl;
using detail::ThetaEval;

constexpr double kFdStep = 1e-4;

double inf_norm2(const double v[2]) noexcept {
  const double a = std::fabs(v[0]), b = std::fabs(v[1]);
  return a > b ? a : b;
}

// Shifts symmetric H = [h0 h1; h1 h2] so that its largest eigenvalue is at
// most -floor (a Levenberg-type modification keeping the eigenvectors).
void make_neg_def(double h[3]) noexcept {
  const double mean = 0.5 * (h[0] + h[2]);
  const double half = 0.5 * (h[0] - h[2]);
  const double r = std::sqrt(half * half + h[1] * h[1]);
  const double lmax = mean + r, lmin = mean - r;
  double floor = 1e-3 * std::fabs(lmin);
  if (floor < 1e-3) floor = 1e-3;
  if (lmax > -floor) {
    const double mu = lmax + floor;
    h[0] -= mu;
    h[2] -= mu;
  }
}

// The theta box (LaplaceOptions): a coordinate is "held" when it sits on a
// bound and the gradient points out of the box; the projected gradient is
// zero there. Converged means |projected gradient|_inf <= eb_grad_tol.
bool on_lower(const LaplaceOptions& o, const double th[2], int k) noexcept {
  return th[k] <= (k == 0 ? o.log_rho_min : o.log_sigma_min);
}
bool on_upper(const LaplaceOptions& o, const double th[2], int k) noexcept {
  return th[k] >= (k == 0 ? o.log_rho_max : o.log_sigma_max);
}

void projected_grad(const LaplaceOptions& o, const double th[2], const double g[2], double pg[2]) noexcept {
  for (int k = 0; k < 2; ++k)
    pg[k] = (on_lower(o, th, k) && g[k] < 0.0) || (on_upper(o, th, k) && g[k] > 0.0) ? 0.0 : g[k];
}

double pg_norm(const LaplaceOptions& o, const double th[2], const double g[2]) noexcept {
  double pg[2];
  projected_grad(o, th, g, pg);
  const double a = std::fabs(pg[0]), b = std::fabs(pg[1]);
  return a > b ? a : b;
}

// Projected quasi-Newton step from th (H negative definite): the reduced
// step -H_FF^-1 g_F in the free coordinates F, zero in the held ones (a
// free coordinate on a bound whose reduced step leaves the box is held as
// well), scaled to |delta|_inf <= radius (radius < 0: unscaled), then
// shortened so that th + delta stays in the box. An ascent direction
// wherever the projected gradient is not zero.
void box_step(const LaplaceOptions& o, const double h[3], const double g[2], const double th[2], double radius,
              double delta[2]) noexcept {
  bool held[2];
  for (int k = 0; k < 2; ++k) held[k] = (on_lower(o, th, k) && g[k] <= 0.0) || (on_upper(o, th, k) && g[k] >= 0.0);
  for (int pass = 0; pass < 3; ++pass) {
    if (!held[0] && !held[1]) {
      const double det = h[0] * h[2] - h[1] * h[1];
      delta[0] = -(h[2] * g[0] - h[1] * g[1]) / det;
      delta[1] = -(-h[1] * g[0] + h[0] * g[1]) / det;
    } else {
      for (int k = 0; k < 2; ++k) delta[k] = held[k] ? 0.0 : -g[k] / h[k == 0 ? 0 : 2];
    }
    if (!std::isfinite(delta[0]) || !std::isfinite(delta[1])) delta[0] = delta[1] = 0.0;
    bool more = false;
    for (int k = 0; k < 2; ++k)
      if (!held[k] && ((on_lower(o, th, k) && delta[k] < 0.0) || (on_upper(o, th, k) && delta[k] > 0.0))) {
        held[k] = true;
        more = true;
      }
    if (!more) break;
  }
  const double nrm = inf_norm2(delta);
  if (radius >= 0.0 && nrm > radius) {
    delta[0] *= radius / nrm;
    delta[1] *= radius / nrm;
  }
  double alpha = 1.0;
  const double lo[2] = {o.log_rho_min, o.log_sigma_min}, hi[2] = {o.log_rho_max, o.log_sigma_max};
  int limit = -1;  // the coordinate whose bound shortened the step
  for (int k = 0; k < 2; ++k) {
    double a = alpha;
    if (th[k] + delta[k] > hi[k] && delta[k] > 0.0) a = (hi[k] - th[k]) / delta[k];
    if (th[k] + delta[k] < lo[k] && delta[k] < 0.0) a = (lo[k] - th[k]) / delta[k];
    if (a < alpha) {
      alpha = a;
      limit = k;
    }
  }
  if (alpha < 0.0) alpha = 0.0;
  delta[0] *= alpha;
  delta[1] *= alpha;
  // Land exactly on that bound (th + alpha delta can miss it by rounding;
  // a theta a few ulps inside a bound is not "on" it, and the next step
  // from there would be cut to nothing).
  if (limit >= 0 && alpha > 0.0) delta[limit] = (delta[limit] > 0.0 ? hi[limit] : lo[limit]) - th[limit];
}

// Gain of the quadratic model of F along delta: g'delta + 1/2 delta'H delta.
double model_gain(const double h[3], const double g[2], const double dl[2]) noexcept {
  return g[0] * dl[0] + g[1] * dl[1] + 0.5 * (h[0] * dl[0] * dl[0] + 2.0 * h[1] * dl[0] * dl[1] + h[2] * dl[1] * dl[1]);
}

// laplace_update's test for a trial: the full projected quasi-Newton step
// gains at least eb_gain_tol in F or moves theta by at least eb_track_step.
bool worth_trial(const LaplaceOptions& o, const double h[3], const double g[2], const double th[2]) noexcept {
  const double det = h[0] * h[2] - h[1] * h[1];
  if (!(h[0] < 0.0) || !(det > 0.0)) return true;
  double dl[2];
  box_step(o, h, g, th, -1.0, dl);
  return model_gain(h, g, dl) >= o.eb_gain_tol || inf_norm2(dl) >= o.eb_track_step;
}

// Damped-free BFGS on B = -H with s = step, y = -(g_new - g_old); skipped
// unless the curvature condition holds.
void bfgs_update(double h[3], const double sv[2], const double g_old[2], const double g_new[2]) noexcept {
  const double b0 = -h[0], b1 = -h[1], b2 = -h[2];
  const double y0 = -(g_new[0] - g_old[0]), y1 = -(g_new[1] - g_old[1]);
  const double ys = y0 * sv[0] + y1 * sv[1];
  const double bs0 = b0 * sv[0] + b1 * sv[1], bs1 = b1 * sv[0] + b2 * sv[1];
  const double sbs = sv[0] * bs0 + sv[1] * bs1;
  const double ny = std::sqrt(y0 * y0 + y1 * y1), ns = std::sqrt(sv[0] * sv[0] + sv[1] * sv[1]);
  if (!(ys > 1e-10 * ny * ns) || !(sbs > 0.0)) return;
  h[0] = -(b0 - bs0 * bs0 / sbs + y0 * y0 / ys);
  h[1] = -(b1 - bs0 * bs1 / sbs + y0 * y1 / ys);
  h[2] = -(b2 - bs1 * bs1 / sbs + y1 * y1 / ys);
}

// The one meaning of a Budget (budget.hpp): a cap k > 0 and/or a deadline
// with a clock; neither (Budget{0, 0}) or a deadline without a clock is an
// invalid argument.
bool budget_valid(const Budget& b, const Clock* clock) noexcept {
  if (b.max_iterations <= 0 && b.deadline_ns == 0) return false;
  if (b.deadline_ns != 0 && (clock == nullptr || clock->now_ns == nullptr)) return false;
  return true;
}

void load_z(const LaplaceModel& m, const PartPosterior& post, LaplaceScratch& s) noexcept {
  for (std::int32_t i = 0; i < m.n; ++i) s.z[i] = post.z[i];
}

// Forward-difference Hessian of F from the exact gradient at post->theta
// (post->grad). Two extra Newton runs + selected inverses; post unchanged.
// A difference of gradients needs modes far more accurate than the step:
// the Newton tolerance is at most 1e-8 here. Falls back to the prior's
// curvature (minus 1) where an evaluation fails, does not converge, or the
// budget refuses it.
void fd_hessian(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s, Ctl& ctl,
                LaplaceReport& rep, const PartPosterior& post, double h[3]) noexcept {
  LaplaceOptions o = opt;
  if (o.newton_tol > 1e-8) o.newton_tol = 1e-8;
  double hd[2];
  pc_log_prior(m.pc, post.theta, nullptr, hd);
  double col[2][2] = {{hd[0] - 1.0, 0.0}, {0.0, hd[1] - 1.0}};
  const bool predict_stop = ctl.predict_stop;
  ctl.predict_stop = false;  // differences of gradients need the factor at the mode
  for (int k = 0; k < 2; ++k) {
    double th[2] = {post.theta[0], post.theta[1]};
    th[k] += kFdStep;
    load_z(m, post, s);
    ThetaEval ev{};
    if (detail::eval_theta(m, d, th, o, s, ctl, rep, &ev) != Status::kOk || !ev.converged) continue;
    if (!detail::ctl_allow_selinv(ctl)) continue;
    double g[2];
    detail::finish_theta(m, d, ev, s, ctl, rep, g, nullptr);
    col[k][0] = (g[0] - post.grad[0]) / kFdStep;
    col[k][1] = (g[1] - post.grad[1]) / kFdStep;
  }
  ctl.predict_stop = predict_stop;
  h[0] = col[0][0];
  h[1] = 0.5 * (col[0][1] + col[1][0]);
  h[2] = col[1][1];
  make_neg_def(h);
}

// First-order predictor of the mode after a theta step sv, in place on s.z:
// z*(theta + sv) ~ z* + dz*/dtheta sv (s.dz must hold the sensitivities).
void predict_mode(const LaplaceModel& m, const double sv[2], LaplaceScratch& s) noexcept {
  for (std::int32_t i = 0; i < m.n; ++i) s.z[i] += s.dz[0][i] * sv[0] + s.dz[1][i] * sv[1];
}

// One trust-region trial from post->theta along the projected quasi-Newton
// step. Returns true if accepted (post then holds the trial theta, committed
// with its selected inverse). Rejection (F does not increase, Newton did not
// converge, the budget ended it) halves post->trust_radius and leaves post
// as it was. *step_size: |step|_inf (0 if none was possible).
bool eb_trial(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s, Ctl& ctl,
              LaplaceReport& rep, PartPosterior* post, double* F, bool update_hess, double* step_size) noexcept {
  double sv[2];
  box_step(opt, post->hess, post->grad, post->theta, post->trust_radius, sv);
  double th[2] = {post->theta[0] + sv[0], post->theta[1] + sv[1]};
  detail::clamp_theta(opt, th);
  sv[0] = th[0] - post->theta[0];
  sv[1] = th[1] - post->theta[1];
  *step_size = inf_norm2(sv);
  if (*step_size < opt.eb_step_tol) return false;
  ++rep.eb_steps;
  const bool predict = s.sens_valid;
  load_z(m, *post, s);
  if (predict) predict_mode(m, sv, s);
  ThetaEval ev{};
  const Status st = detail::eval_theta(m, d, th, opt, s, ctl, rep, &ev);
  if (st != Status::kOk || !ev.converged || !(ev.F > *F) || !detail::ctl_allow_selinv(ctl)) {
    post->trust_radius *= 0.5;
    return false;
  }
  const double g_old[2] = {post->grad[0], post->grad[1]};
  double g_new[2];
  detail::finish_theta(m, d, ev, s, ctl, rep, g_new, post);
  if (update_hess) {
    bfgs_update(post->hess, sv, g_old, g_new);
    make_neg_def(post->hess);
  }
  if (*step_size >= 0.99 * post->trust_radius) {
    post->trust_radius *= 2.0;
    if (post->trust_radius > opt.max_theta_step) post->trust_radius = opt.max_theta_step;
  }
  *F = ev.F;
  ++rep.eb_accepted;
  return true;
}

void finish_report(const LaplaceReport& r, LaplaceReport* rep) noexcept {
  if (rep != nullptr) *rep = r;
}

// The report of a call refused for its arguments (nothing changed).
Status refuse(LaplaceReport* rep) noexcept {
  LaplaceReport r{};
  r.status = Status::kInvalidArgument;
  r.outcome = Outcome::kFailedKeptLast;
  finish_report(r, rep);
  return r.status;
}

bool bad_args(const LaplaceModel& m, const PartData& d, const PartPosterior* post) noexcept {
  return post == nullptr || d.n_cells != m.n_cells || d.likelihood != m.likelihood || m.pack == nullptr;
}

// The theta integration's design loop (laplace_integrate_theta and
// laplace_update's theta_integration): the centre's marginals are mode's
// eta_mean / eta_var, each further point a Laplace fit at its theta
// (Newton warm-started at mode.z, one selected inverse, the correction if
// opt.simplified_laplace) whose marginals go to s.dz[0] / s.dz[1] only (free
// between a selected inverse and the next Newton: no further posterior is
// needed). acc_m / acc_s2 get the mixed mean and variance and may be
// mode.eta_mean / mode.eta_var (in place: the centre is read first, the
// points read only mode.z and mode.theta). Each point asks ctl for its room
// first and holds its selected inverse (and correction) in reserve during
// its Newton. belief: acc_m ends as the belief map's location instead of
// the mixture mean (marginals.hpp mix_belief_location; the accumulation of
// E[exp] / E[logistic] in s.z_keep, free here). Returns kConverged if the
// whole design was mixed, else why it was cut; rep.design_points counts
// the points mixed.
Outcome integrate_design(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s,
                         Ctl& ctl, LaplaceReport& rep, const PartPosterior& mode, const double* pts,
                         const double* delta, double* acc_m, double* acc_s2, bool belief,
                         ThetaIntegration* out) noexcept {
  const std::int32_t N = m.n_cells;
  const bool sla = opt.simplified_laplace && d.n_visited > 0;
  double* acc_f = s.z_keep;
  ThetaIntegration ti{};
  double F[kCcdPoints];
  ti.theta[0][0] = mode.theta[0];
  ti.theta[0][1] = mode.theta[1];
  F[0] = mode.log_ml + mode.log_prior;
  double total = delta[0];
  // The centre (read before mix_start: acc_m / acc_s2 may be mode's arrays).
  if (belief) mix_accumulate_belief(m.likelihood, N, delta[0], mode.eta_mean, mode.eta_var, acc_f, true);
  mix_start(N, delta[0], mode.eta_mean, mode.eta_var, acc_m, acc_s2);
  rep.design_points = 1;
  std::int32_t np = 1;
  Outcome result = Outcome::kConverged;
  const std::int32_t reserve0 = ctl.reserve, reserve_selinv0 = ctl.reserve_selinv;
  // Each point is a Laplace fit at its theta, as laplace_at_theta makes it:
  // Newton to its full stop (laplace_update's predicted stop is for the
  // tracking of the mode, not for the design's points).
  const bool predict_stop = ctl.predict_stop;
  ctl.predict_stop = false;
  for (std::int32_t k = 1; k < kCcdPoints; ++k) {
    Outcome why = Outcome::kConverged;
    if (!detail::ctl_room(ctl, sla ? 3 : 2, 1, &why)) {
      result = why;
      break;
    }
    double th[2] = {pts[2 * k], pts[2 * k + 1]};
    detail::clamp_theta(opt, th);
    ti.theta[np][0] = th[0];
    ti.theta[np][1] = th[1];
    F[np] = -std::numeric_limits<double>::infinity();
    load_z(m, mode, s);
    ThetaEval ev{};
    ctl.reserve = reserve0 + (sla ? 1 : 0);  // the correction's factorization
    ctl.reserve_selinv = reserve_selinv0 + 1;
    const Status st = detail::eval_theta(m, d, th, opt, s, ctl, rep, &ev);
    ctl.reserve = reserve0;
    ctl.reserve_selinv = reserve_selinv0;
    if (st == Status::kOk && ev.converged && detail::ctl_allow_selinv(ctl)) {
      double g[2];
      detail::finish_theta(m, d, ev, s, ctl, rep, g, nullptr);
      double* pm = s.dz[0];
      double* pv = s.dz[1];
      detail::marginals_of_selinv(m, s, pm, pv);
      s.sens_valid = false;  // s.dz holds marginals now
      if (!sla || detail::correct_means(m, d, opt, s, ctl, rep, th, s.z, pv, pm)) {
        F[np] = ev.F;
        double e = ev.F - F[0];
        if (e > 50.0) e = 50.0;
        const double w = delta[k] * std::exp(e);
        total += w;
        mix_accumulate(N, w, pm, pv, acc_m, acc_s2);
        if (belief) mix_accumulate_belief(m.likelihood, N, w, pm, pv, acc_f, false);
        ++rep.design_points;
      }
    }
    ++np;
    if (ctl.stopped) {
      result = ctl.stop_reason;
      break;
    }
  }
  ctl.predict_stop = predict_stop;
  mix_finish(N, total, acc_m, acc_s2);
  if (belief) mix_belief_location(m.likelihood, N, total, acc_f, acc_m, acc_s2);
  if (out != nullptr) {
    double dl[kCcdPoints];
    for (std::int32_t k = 0; k < np; ++k) dl[k] = delta[k == 0 ? 0 : 1];
    (void)ccd_weights(np, dl, F, ti.weight);
    for (std::int32_t k = 0; k < np; ++k) ti.F[k] = F[k];
    ti.points = np;
    *out = ti;
  }
  return result;
}

}  // namespace

Status laplace_fit(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s,
                   PartPosterior* post, LaplaceReport* rep) noexcept {
  LaplaceReport r{};
  if (bad_args(m, d, post)) {
    return refuse(rep);
  }
  detail::scratch_begin(m, s);
  Ctl ctl = detail::ctl_make(nullptr, nullptr);
  double th[2] = {m.theta_init[0], m.theta_init[1]};
  detail::clamp_theta(opt, th);
  detail::prior_mean(m, s.z);
  ThetaEval ev{};
  r.status = detail::eval_theta(m, d, th, opt, s, ctl, r, &ev);
  if (r.status != Status::kOk) {
    r.outcome = Outcome::kFailedKeptLast;
    finish_report(r, rep);
    return r.status;
  }
  double g[2];
  detail::finish_theta(m, d, ev, s, ctl, r, g, post);  // commit point: nothing below can fail
  post->trust_radius = opt.max_theta_step;
  post->hess_valid = false;
  if (!ev.converged) {
    // Newton hit max_newton at the start: the posterior is the last iterate,
    // not a mode; no EB step is taken from it.
    r.outcome = Outcome::kIterationCap;
    finish_report(r, rep);
    return Status::kOk;
  }
  double F = ev.F;
  r.outcome = Outcome::kIterationCap;
  bool need_hess = true;
  while (r.eb_steps < opt.max_eb_steps) {
    if (pg_norm(opt, post->theta, post->grad) <= opt.eb_grad_tol) {
      r.outcome = Outcome::kConverged;
      break;
    }
    if (need_hess) {
      fd_hessian(m, d, opt, s, ctl, r, *post, post->hess);
      post->hess_valid = true;
      need_hess = false;
    }
    double step = 0.0;
    if (eb_trial(m, d, opt, s, ctl, r, post, &F, false, &step)) {
      need_hess = true;
    } else if (step < opt.eb_step_tol || post->trust_radius < opt.eb_step_tol) {
      break;  // no step left to take: converged only if the projected gradient is small
    }
  }
  if (pg_norm(opt, post->theta, post->grad) <= opt.eb_grad_tol) r.outcome = Outcome::kConverged;
  if (need_hess && r.outcome == Outcome::kConverged) {
    // Leave a Hessian at the final theta for later warm-started updates.
    fd_hessian(m, d, opt, s, ctl, r, *post, post->hess);
    post->hess_valid = true;
  }
  if (post->trust_radius > opt.max_theta_step) post->trust_radius = opt.max_theta_step;
  (void)detail::correct_marginals(m, d, opt, s, ctl, r, post);
  finish_report(r, rep);
  return Status::kOk;
}

Status laplace_update(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, const Budget& budget,
                      const Clock* clock, LaplaceScratch& s, PartPosterior* post, LaplaceReport* rep) noexcept {
  LaplaceReport r{};
  if (bad_args(m, d, post) || !budget_valid(budget, clock)) {
    return refuse(rep);
  }
  detail::scratch_begin(m, s);
  Ctl ctl = detail::ctl_make(&budget, clock);
  ctl.predict_stop = true;
  double th[2];
  if (post->valid) {
    th[0] = post->theta[0];
    th[1] = post->theta[1];
    load_z(m, *post, s);
  } else {
    th[0] = m.theta_init[0];
    th[1] = m.theta_init[1];
    detail::prior_mean(m, s.z);
  }
  detail::clamp_theta(opt, th);
  // The commit point needs one selected inverse: Newton at theta starts a
  // further factorization only if its predicted time leaves room for it.
  ctl.reserve_selinv = 1;
  ThetaEval ev{};
  r.status = detail::eval_theta(m, d, th, opt, s, ctl, r, &ev);
  if (r.status != Status::kOk) {
    if (ctl.stopped && r.factorizations == 0) {
      // The deadline had passed before the first factorization: nothing ran,
      // the posterior stands (its data do not yet include the newly visited cells).
      r.status = Status::kOk;
      r.outcome = ctl.stop_reason;
      finish_report(r, rep);
      return Status::kOk;
    }
    r.outcome = Outcome::kFailedKeptLast;
    finish_report(r, rep);
    return r.status;
  }
  const bool had_hess = post->valid && post->hess_valid;
  double radius = post->valid ? post->trust_radius : opt.max_theta_step;
  if (!(radius > 0.0) || radius > opt.max_theta_step) radius = opt.max_theta_step;
  std::int32_t eb_left = opt.max_eb_steps;
  bool committed = false;
  double g[2];
  Outcome why = Outcome::kConverged;
  if (had_hess && ev.converged && eb_left > 0 && pg_norm(opt, th, post->grad) > opt.eb_grad_tol &&
      detail::ctl_room(ctl, 2, 0, &why)) {
    // Fast path (one selected inverse per update): step theta with the
    // gradient of the previous update (stale by the latest observations) and the
    // stored Hessian; keep the trial if F improves, else return to theta.
    // The return costs one factorization, held back from the trial's Newton.
    for (std::int32_t i = 0; i < m.n; ++i) s.z_keep[i] = s.z[i];
    const ThetaEval ev0 = ev;
    double dv[2];
    box_step(opt, post->hess, post->grad, th, radius, dv);
    double th1[2] = {th[0] + dv[0], th[1] + dv[1]};
    detail::clamp_theta(opt, th1);
    dv[0] = th1[0] - th[0];
    dv[1] = th1[1] - th[1];
    const double step = inf_norm2(dv);
    if (step >= opt.eb_step_tol && worth_trial(opt, post->hess, post->grad, th)) {
      ++r.eb_steps;
      --eb_left;
      // Warm start the trial at the first-order prediction of its mode,
      // z*(th1) ~ z*(th) + dz*/dtheta (th1 - th): two solves with the factor
      // at th save about one Newton factorization.
      {
        QCoef dq[2];
        double expl[2];
        detail::sensitivities(m, gmrf_theta(th[0], th[1]), s, dq, expl);
        predict_mode(m, dv, s);
      }
      ThetaEval ev1{};
      ctl.reserve = 1;
      const Status st = detail::eval_theta(m, d, th1, opt, s, ctl, r, &ev1);
      ctl.reserve = 0;
      if (st == Status::kOk && ev1.converged && ev1.F > ev0.F && detail::ctl_allow_selinv(ctl)) {
        detail::finish_theta(m, d, ev1, s, ctl, r, g, post);  // commit point
        ++r.eb_accepted;
        if (step >= 0.99 * radius) radius = 2.0 * radius > opt.max_theta_step ? opt.max_theta_step : 2.0 * radius;
        ev = ev1;
        committed = true;
      } else {
        // Back to the mode at theta: the same matrix factored before, so
        // Newton stops at its first convergence check (one factorization,
        // the one held back). A cap stop inside the trial does not stop this.
        if (ctl.stopped && ctl.stop_reason == Outcome::kIterationCap) ctl.stopped = false;
        for (std::int32_t i = 0; i < m.n; ++i) s.z[i] = s.z_keep[i];
        ThetaEval ev2{};
        const Status st2 = detail::eval_theta(m, d, th, opt, s, ctl, r, &ev2);
        radius *= 0.5;
        if (st2 != Status::kOk || !detail::ctl_allow_selinv(ctl)) {
          // Only the deadline can get here (the factorization was
          // reserved and succeeded before): nothing is committed.
          r.status = ctl.stopped ? Status::kOk : st2;
          r.outcome = ctl.stopped ? ctl.stop_reason : Outcome::kFailedKeptLast;
          finish_report(r, rep);
          return r.status;
        }
        ev = ev2;
        detail::finish_theta(m, d, ev, s, ctl, r, g, post);  // commit point
        committed = true;
      }
    }
  }
  // With a stored Hessian the first EB slot belongs to the fast path even if
  // the lagged gradient was already below tolerance: theta then lags the
  // data by one observation (its fresh gradient is used by the next update).
  if (had_hess && !committed && eb_left > 0) --eb_left;
  if (!committed) {
    if (!detail::ctl_allow_selinv(ctl)) {
      // The deadline passed during the last factorization: the commit's
      // selected inverse would be a second unit past it. Nothing committed.
      r.outcome = Outcome::kDeadline;
      finish_report(r, rep);
      return Status::kOk;
    }
    detail::finish_theta(m, d, ev, s, ctl, r, g, post);  // commit point: nothing below can fail
  }
  ctl.reserve_selinv = 0;
  if (!had_hess) post->hess_valid = false;
  post->trust_radius = radius;
  double F = ev.F;
  r.outcome = ev.converged ? Outcome::kConverged : (ctl.stopped ? ctl.stop_reason : Outcome::kIterationCap);
  if (!ev.converged) {
    finish_report(r, rep);
    return Status::kOk;
  }
  for (std::int32_t k = 0; k < eb_left; ++k) {
    if (pg_norm(opt, post->theta, post->grad) <= opt.eb_grad_tol) break;
    if (!post->hess_valid) {
      if (!detail::ctl_room(ctl, 2, 2, &why)) {
        r.outcome = why;
        break;
      }
      fd_hessian(m, d, opt, s, ctl, r, *post, post->hess);
      post->hess_valid = true;
    }
    // A fresh gradient whose projected step gains less than eb_gain_tol
    // (quadratic model) and moves theta less than eb_track_step is not
    // worth a trial.
    if (!worth_trial(opt, post->hess, post->grad, post->theta)) break;
    if (!detail::ctl_room(ctl, 1, 1, &why)) {
      r.outcome = why;
      break;
    }
    double step = 0.0;
    eb_trial(m, d, opt, s, ctl, r, post, &F, true, &step);
    if (ctl.stopped) {
      r.outcome = ctl.stop_reason;
      break;
    }
    if (step < opt.eb_step_tol) break;
  }
  // Converged: the projected gradient is small, or the quasi-Newton model
  // says the best projected step gains less than eb_gain_tol (the criterion
  // the trials use).
  if (r.outcome == Outcome::kConverged && pg_norm(opt, post->theta, post->grad) > opt.eb_grad_tol &&
      !(post->hess_valid && !worth_trial(opt, post->hess, post->grad, post->theta)))
    r.outcome = Outcome::kIterationCap;
  // Optional work last: the simplified-Laplace means (one factorization).
  const bool corrected = opt.simplified_laplace && detail::correct_marginals(m, d, opt, s, ctl, r, post);
  if (opt.simplified_laplace && !corrected && ctl.stopped && r.outcome == Outcome::kConverged)
    r.outcome = ctl.stop_reason;
  // Then the theta integration (laplace.hpp theta_integration): the
  // posterior's eta marginals become the mixture's variance and the belief
  // map's location, in place. Only on a centre whose means are those of the
  // option (corrected if asked).
  double pts[2 * kCcdPoints], delta[kCcdPoints];
  if (opt.theta_integration && post->hess_valid && (corrected || !opt.simplified_laplace || d.n_visited == 0) &&
      ccd_design(post->theta, post->hess, kCcdF0, pts, delta) == Status::kOk) {
    const Outcome o =
        integrate_design(m, d, opt, s, ctl, r, *post, pts, delta, post->eta_mean, post->eta_var, true, nullptr);
    if (o != Outcome::kConverged && r.outcome == Outcome::kConverged) r.outcome = o;
  }
  finish_report(r, rep);
  return Status::kOk;
}

Status laplace_integrate_theta(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt,
                               const Budget& budget, const Clock* clock, LaplaceScratch& s, const PartPosterior& mode,
                               PartPosterior* work, double* eta_mean, double* eta_var, ThetaIntegration* out,
                               LaplaceReport* rep) noexcept {
  LaplaceReport r{};
  double pts[2 * kCcdPoints], delta[kCcdPoints];
  if (bad_args(m, d, &mode) || eta_mean == nullptr || eta_var == nullptr || out == nullptr || work == &mode ||
      eta_mean == mode.eta_mean || eta_var == mode.eta_var || !mode.valid || !mode.hess_valid ||
      mode.n_visited != d.n_visited || mode.n != m.n || !budget_valid(budget, clock) ||
      ccd_design(mode.theta, mode.hess, kCcdF0, pts, delta) != Status::kOk) {
    return refuse(rep);
  }
  detail::scratch_begin(m, s);
  Ctl ctl = detail::ctl_make(&budget, clock);
  r.outcome = integrate_design(m, d, opt, s, ctl, r, mode, pts, delta, eta_mean, eta_var, false, out);
  r.status = Status::kOk;
  finish_report(r, rep);
  return Status::kOk;
}

}  // namespace sarrt
