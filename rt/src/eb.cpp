// eb.cpp: empirical Bayes over theta = (log rho, log sigma) for one part
// (MODEL.md 4): laplace_fit (to convergence, finite-difference Hessians of the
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

// delta = -H^-1 g (ascent for negative-definite H), scaled to |delta|_inf <= radius.
void qn_step(const double h[3], const double g[2], double radius, double delta[2]) noexcept {
  const double det = h[0] * h[2] - h[1] * h[1];
  delta[0] = -(h[2] * g[0] - h[1] * g[1]) / det;
  delta[1] = -(-h[1] * g[0] + h[0] * g[1]) / det;
  const double nrm = inf_norm2(delta);
  if (!(nrm <= radius)) {
    const double sc = (nrm > 0.0 && std::isfinite(nrm)) ? radius / nrm : 0.0;
    delta[0] *= sc;
    delta[1] *= sc;
  }
}

// Predicted gain of the full quasi-Newton step, -1/2 g' H^-1 g (H negative
// definite), or +inf if H is not.
double newton_gain(const double h[3], const double g[2]) noexcept {
  const double det = h[0] * h[2] - h[1] * h[1];
  if (!(h[0] < 0.0) || !(det > 0.0)) return std::numeric_limits<double>::infinity();
  const double x0 = (h[2] * g[0] - h[1] * g[1]) / det, x1 = (-h[1] * g[0] + h[0] * g[1]) / det;
  return -0.5 * (g[0] * x0 + g[1] * x1);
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

void load_z(const LaplaceModel& m, const PartPosterior& post, LaplaceScratch& s) noexcept {
  for (std::int32_t i = 0; i < m.n; ++i) s.z[i] = post.z[i];
}

// Forward-difference Hessian of F from the exact gradient at post->theta
// (post->grad). Two extra Newton runs + selected inverses; post unchanged.
// Falls back to the prior's curvature (minus 1) where an evaluation fails.
void fd_hessian(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s, Ctl& ctl,
                LaplaceReport& rep, const PartPosterior& post, double h[3]) noexcept {
  double hd[2];
  pc_log_prior(m.pc, post.theta, nullptr, hd);
  double col[2][2] = {{hd[0] - 1.0, 0.0}, {0.0, hd[1] - 1.0}};
  for (int k = 0; k < 2; ++k) {
    double th[2] = {post.theta[0], post.theta[1]};
    th[k] += kFdStep;
    load_z(m, post, s);
    ThetaEval ev{};
    if (detail::eval_theta(m, d, th, opt, s, ctl, rep, &ev) != Status::kOk) continue;
    double g[2];
    detail::finish_theta(m, d, ev, s, rep, g, nullptr);
    col[k][0] = (g[0] - post.grad[0]) / kFdStep;
    col[k][1] = (g[1] - post.grad[1]) / kFdStep;
  }
  h[0] = col[0][0];
  h[1] = 0.5 * (col[0][1] + col[1][0]);
  h[2] = col[1][1];
  make_neg_def(h);
}

struct EbState {
  double F;
  std::int32_t accepted_in_row;
};

// One trust-region trial from post->theta. Returns true if accepted (post
// then holds the trial theta). Rejection halves post->trust_radius.
// First-order predictor of the mode after a theta step sv, in place on s.z:
// z*(theta + sv) ~ z* + dz*/dtheta sv (s.dz must hold the sensitivities).
void predict_mode(const LaplaceModel& m, const double sv[2], LaplaceScratch& s) noexcept {
  for (std::int32_t i = 0; i < m.n; ++i) s.z[i] += s.dz[0][i] * sv[0] + s.dz[1][i] * sv[1];
}

bool eb_trial(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s, Ctl& ctl,
              LaplaceReport& rep, PartPosterior* post, double* F, bool update_hess, double* step_size) noexcept {
  double delta[2];
  qn_step(post->hess, post->grad, post->trust_radius, delta);
  double th[2] = {post->theta[0] + delta[0], post->theta[1] + delta[1]};
  detail::clamp_theta(opt, th);
  const double sv[2] = {th[0] - post->theta[0], th[1] - post->theta[1]};
  *step_size = inf_norm2(sv);
  if (*step_size < opt.eb_step_tol) return false;
  ++rep.eb_steps;
  const bool predict = s.sens_valid;
  load_z(m, *post, s);
  if (predict) {
    // First-order predictor of the trial mode: z*(theta + s) ~ z* + dz*/dtheta s.
    predict_mode(m, sv, s);
  }
  ThetaEval ev{};
  const Status st = detail::eval_theta(m, d, th, opt, s, ctl, rep, &ev);
  if (st != Status::kOk || !ev.converged || !(ev.F > *F)) {
    post->trust_radius *= 0.5;
    return false;
  }
  const double g_old[2] = {post->grad[0], post->grad[1]};
  double g_new[2];
  detail::finish_theta(m, d, ev, s, rep, g_new, post);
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

bool bad_args(const LaplaceModel& m, const PartData& d, const PartPosterior* post) noexcept {
  return post == nullptr || d.n_cells != m.n_cells || d.likelihood != m.likelihood || m.pack == nullptr;
}

}  // namespace

Status laplace_fit(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s,
                   PartPosterior* post, LaplaceReport* rep) noexcept {
  LaplaceReport r{};
  if (bad_args(m, d, post)) {
    r.status = Status::kInvalidArgument;
    r.outcome = Outcome::kFailedKeptLast;
    finish_report(r, rep);
    return r.status;
  }
  detail::scratch_begin(m, s);
  Ctl ctl{nullptr, nullptr, 0, Outcome::kConverged, false};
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
  detail::finish_theta(m, d, ev, s, r, g, post);  // commit point: nothing below can fail
  post->trust_radius = opt.max_theta_step;
  post->hess_valid = false;
  double F = ev.F;
  r.outcome = Outcome::kIterationCap;
  bool need_hess = true;
  while (r.eb_steps < opt.max_eb_steps) {
    if (inf_norm2(post->grad) <= opt.eb_grad_tol) {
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
      if (step < opt.eb_step_tol) {
        r.outcome = Outcome::kConverged;
        break;
      }
    } else if (step < opt.eb_step_tol || post->trust_radius < opt.eb_step_tol) {
      r.outcome = Outcome::kConverged;  // stationary within the box / the step tolerance
      break;
    }
  }
  if (need_hess && r.outcome == Outcome::kConverged) {
    // Leave a Hessian at the final theta for later warm-started updates.
    fd_hessian(m, d, opt, s, ctl, r, *post, post->hess);
    post->hess_valid = true;
  }
  if (post->trust_radius > opt.max_theta_step) post->trust_radius = opt.max_theta_step;
  finish_report(r, rep);
  return Status::kOk;
}

Status laplace_update(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, const Budget& budget,
                      const Clock* clock, LaplaceScratch& s, PartPosterior* post, LaplaceReport* rep) noexcept {
  LaplaceReport r{};
  if (bad_args(m, d, post) || (budget.max_iterations <= 0 && (budget.deadline_ns == 0 || clock == nullptr))) {
    // Without a cap a deadline (and its clock) is required (budget.hpp).
    if (!bad_args(m, d, post) && budget.max_iterations <= 0 && budget.deadline_ns == 0) {
      // Treat "no cap, no deadline" as the option limits alone.
    } else {
      r.status = Status::kInvalidArgument;
      r.outcome = Outcome::kFailedKeptLast;
      finish_report(r, rep);
      return r.status;
    }
  }
  detail::scratch_begin(m, s);
  Ctl ctl{&budget, clock, 0, Outcome::kConverged, false};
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
  ThetaEval ev{};
  r.status = detail::eval_theta(m, d, th, opt, s, ctl, r, &ev);
  if (r.status != Status::kOk) {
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
  if (had_hess && ev.converged && eb_left > 0 && inf_norm2(post->grad) > opt.eb_grad_tol && detail::ctl_allow(ctl)) {
    // Fast path (one selected inverse per update): step theta with the
    // gradient of the previous update (stale by the latest observations) and the
    // stored Hessian; keep the trial if F improves, else return to theta.
    for (std::int32_t i = 0; i < m.n; ++i) s.z_keep[i] = s.z[i];
    const ThetaEval ev0 = ev;
    double delta[2];
    qn_step(post->hess, post->grad, radius, delta);
    double th1[2] = {th[0] + delta[0], th[1] + delta[1]};
    detail::clamp_theta(opt, th1);
    const double step = inf_norm2(std::array<double, 2>{th1[0] - th[0], th1[1] - th[1]}.data());
    const double d0 = th1[0] - th[0], d1 = th1[1] - th[1];
    const double gain = post->grad[0] * d0 + post->grad[1] * d1 +
                        0.5 * (post->hess[0] * d0 * d0 + 2.0 * post->hess[1] * d0 * d1 + post->hess[2] * d1 * d1);
    if (step >= opt.eb_step_tol && gain >= opt.eb_gain_tol) {
      ++r.eb_steps;
      --eb_left;
      // Warm start the trial at the first-order prediction of its mode,
      // z*(th1) ~ z*(th) + dz*/dtheta (th1 - th): two solves with the factor
      // at th save about one Newton factorization.
      {
        QCoef dq[2];
        double expl[2];
        detail::sensitivities(m, gmrf_theta(th[0], th[1]), s, dq, expl);
        const double dv[2] = {d0, d1};
        predict_mode(m, dv, s);
      }
      ThetaEval ev1{};
      const Status st = detail::eval_theta(m, d, th1, opt, s, ctl, r, &ev1);
      if (st == Status::kOk && ev1.converged && ev1.F > ev0.F) {
        detail::finish_theta(m, d, ev1, s, r, g, post);  // commit point
        ++r.eb_accepted;
        if (step >= 0.99 * radius) radius = 2.0 * radius > opt.max_theta_step ? opt.max_theta_step : 2.0 * radius;
        ev = ev1;
      } else {
        // Back to the mode at theta: the same matrix factored before, so
        // this cannot fail (Newton stops at its first convergence check).
        for (std::int32_t i = 0; i < m.n; ++i) s.z[i] = s.z_keep[i];
        ThetaEval ev2{};
        Ctl free_ctl{nullptr, nullptr, 0, Outcome::kConverged, false};
        if (detail::eval_theta(m, d, th, opt, s, free_ctl, r, &ev2) == Status::kOk) ev = ev2;
        else {
          for (std::int32_t i = 0; i < m.n; ++i) s.z[i] = s.z_keep[i];
          ev = ev0;  // unreachable in exact arithmetic; keep the first result's values
        }
        detail::finish_theta(m, d, ev, s, r, g, post);  // commit point
        radius *= 0.5;
      }
      committed = true;
    }
  }
  // With a stored Hessian the first EB slot belongs to the fast path even if
  // the lagged gradient was already below tolerance: theta then lags the
  // data by one observation (its fresh gradient is used by the next update).
  if (had_hess && !committed && eb_left > 0) --eb_left;
  if (!committed) detail::finish_theta(m, d, ev, s, r, g, post);  // commit point: nothing below can fail
  if (!had_hess) post->hess_valid = false;
  post->trust_radius = radius;
  double F = ev.F;
  r.outcome = ev.converged ? Outcome::kConverged : (ctl.stopped ? ctl.stop_reason : Outcome::kIterationCap);
  if (!ev.converged) {
    finish_report(r, rep);
    return Status::kOk;
  }
  for (std::int32_t k = 0; k < eb_left; ++k) {
    if (inf_norm2(post->grad) <= opt.eb_grad_tol) break;
    if (!detail::ctl_allow(ctl)) {
      r.outcome = ctl.stop_reason;
      break;
    }
    if (!post->hess_valid) {
      fd_hessian(m, d, opt, s, ctl, r, *post, post->hess);
      post->hess_valid = true;
      if (!detail::ctl_allow(ctl)) {
        r.outcome = ctl.stop_reason;
        break;
      }
    }
    double step = 0.0;
    eb_trial(m, d, opt, s, ctl, r, post, &F, true, &step);
    if (ctl.stopped) {
      r.outcome = ctl.stop_reason;
      break;
    }
    if (step < opt.eb_step_tol) break;
  }
  // Converged: the gradient is small, or the quasi-Newton model says the
  // best step gains less than eb_gain_tol (the criterion the trials use).
  if (r.outcome == Outcome::kConverged && inf_norm2(post->grad) > opt.eb_grad_tol && !ctl.stopped &&
      !(post->hess_valid && newton_gain(post->hess, post->grad) < opt.eb_gain_tol))
    r.outcome = Outcome::kIterationCap;
  finish_report(r, rep);
  return Status::kOk;
}

}  // namespace sarrt
