// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// laplace.cpp: data of a part, Newton mode, Laplace value, exact EB gradient
// and marginals for one model part (docs/model.md 4). The theta steps are in eb.cpp.
#include "sarrt/laplace.hpp"

#include <cmath>

#include "laplace_internal.hpp"
#include "sarrt/marginals.hpp"
#include "sarrt/posterior_draw.hpp"

namespace sarrt {
namespace {

LdlValues values_of(const LaplaceModel& m, LaplaceScratch& s) noexcept { return laplace_values(m, s); }

constexpr double kHalfLog2Pi = 0.91893853320467274178;

// log(n!) for integer n >= 0: exact sum below 33, Stirling's series above
// (first omitted term < 1e-17 there). lgamma is avoided (libm-dependent).
double log_factorial(double n) noexcept {
  if (n < 33.0) {
    double s = 0.0;
    for (double k = 2.0; k <= n; k += 1.0) s += std::log(k);
    return s;
  }
  const double x = n + 1.0;
  const double ix = 1.0 / x, ix2 = ix * ix;
  const double series = ix * (1.0 / 12.0 - ix2 * (1.0 / 360.0 - ix2 * (1.0 / 1260.0 - ix2 * (1.0 / 1680.0))));
  return (x - 0.5) * std::log(x) - x + kHalfLog2Pi + series;
}

bool is_count(double v) noexcept { return v >= 0.0 && v <= kMaxCount && std::floor(v) == v; }

// Packed column-major lower index of fixed-fixed entry (k >= l).
inline std::int32_t fidx(std::int32_t p, std::int32_t k, std::int32_t l) noexcept {
  return l * p - (l * (l - 1)) / 2 + (k - l);
}

inline double xval(const LaplaceModel& m, std::int32_t c, std::int32_t k) noexcept {
  const std::int32_t ci = m.part->fixed[k].cov_index;
  return ci < 0 ? 1.0 : m.pack->covariates[static_cast<std::size_t>(ci) * static_cast<std::size_t>(m.n_cells) +
                                           static_cast<std::size_t>(c)];
}

inline double eta_of(const LaplaceModel& m, const double* z, std::int32_t c) noexcept {
  double e = z[c];
  for (std::int32_t k = 0; k < m.p; ++k) e += xval(m, c, k) * z[m.n_cells + k];
  return e;
}

inline double inv_var(const LaplaceModel& m, std::int32_t k) noexcept {
  const double sd = m.part->fixed[k].prior_sd;
  return 1.0 / (sd * sd);
}

// f(z) = log p(y|A z) - 1/2 (z-mu)'Qz(z-mu), with all constants of log p(y|eta).
// Side effects (the "objective state" of z): s.t1[0..N) = Q xi, and at visited
// cells s.eta, s.w = W_c, s.t2 = d log p / d eta_c. O(nnz_q + visited p).
double objective(const LaplaceModel& m, const PartData& d, const QCoef& q, const double* z,
                 LaplaceScratch& s) noexcept {
  gmrf_matvec(*m.pack, q, z, s.t1);
  double quad = 0.0;
  for (std::int32_t i = 0; i < m.n_cells; ++i) quad += z[i] * s.t1[i];
  for (std::int32_t k = 0; k < m.p; ++k) {
    const double r = z[m.n_cells + k] - m.part->fixed[k].prior_mean;
    quad += r * r * inv_var(m, k);
  }
  double ll = 0.0;
  for (std::int32_t v = 0; v < d.n_visited; ++v) {
    const std::int32_t c = d.visited[v];
    const double eta = eta_of(m, z, c);
    s.eta[c] = eta;
    if (d.likelihood == kPoisson) {
      const double mu = d.e[c] * std::exp(eta);
      ll += d.y[c] * eta - mu;
      s.w[c] = mu;
      s.t2[c] = d.y[c] - mu;
    } else {
      // log(1 + e^eta) without overflow; p = logistic(eta).
      double l1pe, p;
      if (eta > 0.0) {
        const double em = std::exp(-eta);
        l1pe = eta + std::log(1.0 + em);
        p = 1.0 / (1.0 + em);
      } else {
        const double ep = std::exp(eta);
        l1pe = std::log(1.0 + ep);
        p = ep / (1.0 + ep);
      }
      ll += d.y[c] * eta - d.e[c] * l1pe;
      s.w[c] = d.e[c] * p * (1.0 - p);
      s.t2[c] = d.y[c] - d.e[c] * p;
    }
  }
  return (ll + d.log_const_sum) - 0.5 * quad;
}

// Writes P = Qz + A'WA (W = s.w at visited cells) into the value buffer and factors it.
Status assemble_factor(const LaplaceModel& m, const PartData& d, const QCoef& q, const LaplaceOptions& opt,
                       LaplaceScratch& s, detail::Ctl& ctl, LaplaceReport& rep) noexcept {
  const std::int32_t total = m.n + m.part->nnz_l;
  const LdlValues V = values_of(m, s);
  for (std::int32_t i = 0; i < total; ++i) ldl_slot(V, i) = 0.0;
  gmrf_add_to_slots(*m.pack, m.part->q2l, q, V);
  const std::int32_t p = m.p;
  const std::int32_t* b2l = m.part->b2l;
  const std::int32_t* f2l = m.part->f2l;
  for (std::int32_t k = 0; k < p; ++k) ldl_slot(V, f2l[fidx(p, k, k)]) += inv_var(m, k);
  double x[kMaxFixed];
  for (std::int32_t v = 0; v < d.n_visited; ++v) {
    const std::int32_t c = d.visited[v];
    const double w = s.w[c];
    ldl_slot(V, m.part->q2l[m.pack->Qp[c]]) += w;
    for (std::int32_t k = 0; k < p; ++k) {
      x[k] = xval(m, c, k);
      ldl_slot(V, b2l[c * p + k]) += w * x[k];
    }
    for (std::int32_t l = 0; l < p; ++l) {
      const double wl = w * x[l];
      for (std::int32_t k = l; k < p; ++k) ldl_slot(V, f2l[fidx(p, k, l)]) += wl * x[k];
    }
  }
  detail::ctl_charge_factor(ctl);
  ++rep.factorizations;
  const LdlWork work{s.ldl_x, s.ldl_iw};
  return ldl_factor(m.pat, V, work, opt.min_pivot, nullptr);
}

// Gradient of f at z (from the objective state), permuted into s.g (pivot order).
void gradient_pivot(const LaplaceModel& m, const PartData& d, const double* z, LaplaceScratch& s) noexcept {
  double* g = s.dz[0];  // original-order temporary
  s.sens_valid = false;
  const std::int32_t N = m.n_cells;
  for (std::int32_t i = 0; i < N; ++i) g[i] = -s.t1[i];
  for (std::int32_t k = 0; k < m.p; ++k) g[N + k] = -(z[N + k] - m.part->fixed[k].prior_mean) * inv_var(m, k);
  for (std::int32_t v = 0; v < d.n_visited; ++v) {
    const std::int32_t c = d.visited[v];
    const double r = s.t2[c];
    g[c] += r;
    for (std::int32_t k = 0; k < m.p; ++k) g[N + k] += xval(m, c, k) * r;
  }
  for (std::int32_t j = 0; j < m.n; ++j) s.g[j] = g[m.part->perm[j]];
}

double var_eta_cell(const LaplaceModel& m, const LdlValues& S, std::int32_t c) noexcept {
  const std::int32_t p = m.p;
  double x[kMaxFixed];
  for (std::int32_t k = 0; k < p; ++k) x[k] = xval(m, c, k);
  double v = ldl_slot(S, m.part->q2l[m.pack->Qp[c]]);
  for (std::int32_t k = 0; k < p; ++k) v += 2.0 * x[k] * ldl_slot(S, m.part->b2l[c * p + k]);
  for (std::int32_t l = 0; l < p; ++l) {
    v += x[l] * x[l] * ldl_slot(S, m.part->f2l[fidx(p, l, l)]);
    for (std::int32_t k = l + 1; k < p; ++k) v += 2.0 * x[k] * x[l] * ldl_slot(S, m.part->f2l[fidx(p, k, l)]);
  }
  return v;
}

}  // namespace

// ---------------------------------------------------------------- value buffer

LdlValues laplace_values_in(const LaplaceModel& m, double* seg0, double* seg1, std::int64_t seg0_slots) noexcept {
  const std::int32_t count = m.n + m.part->nnz_l;
  if (count <= seg0_slots) return ldl_one_segment(seg0, count);
  // The largest j with n + Lp[j] <= seg0_slots (Lp nondecreasing, Lp[0] = 0).
  std::int32_t lo = 0, hi = m.n;
  while (lo < hi) {
    const std::int32_t mid = lo + (hi - lo + 1) / 2;
    if (static_cast<std::int64_t>(m.n) + m.pat.Lp[mid] <= seg0_slots) lo = mid;
    else hi = mid - 1;
  }
  return LdlValues{{seg0, seg1}, m.n + m.pat.Lp[lo]};
}

bool laplace_values_fit_in(const LaplaceModel& m, const double* seg0, const double* seg1, std::int64_t seg0_slots,
                           std::int64_t seg1_slots) noexcept {
  const std::int32_t count = m.n + m.part->nnz_l;
  if (seg0 == nullptr) return false;
  if (count <= seg0_slots) return true;
  if (seg0_slots < m.n) return false;  // D must be in segment 0
  const LdlValues v = laplace_values_in(m, nullptr, nullptr, seg0_slots);
  return seg1 != nullptr && count - v.cut <= seg1_slots;
}

LdlValues laplace_values(const LaplaceModel& m, const LaplaceScratch& s) noexcept {
  return laplace_values_in(m, s.vseg[0], s.vseg[1], s.vseg_slots[0]);
}

// ---------------------------------------------------------------- data

Status part_data_clear(PartData* d, std::int32_t likelihood, std::int32_t n_cells) noexcept {
  if (d == nullptr || (likelihood != kPoisson && likelihood != kBinomial) || n_cells <= 0 || n_cells > kMaxCells)
    return Status::kInvalidArgument;
  d->likelihood = likelihood;
  d->n_cells = n_cells;
  d->n_visited = 0;
  d->log_const_sum = 0.0;
  for (std::int32_t c = 0; c < n_cells; ++c) {
    d->is_visited[c] = 0;
    d->y[c] = 0.0;
    d->e[c] = 0.0;
  }
  return Status::kOk;
}

void part_data_copy(const PartData& from, PartData* to) noexcept {
  if (to == nullptr) return;
  to->likelihood = from.likelihood;
  to->n_cells = from.n_cells;
  to->n_visited = from.n_visited;
  to->log_const_sum = from.log_const_sum;
  for (std::int32_t v = 0; v < from.n_visited; ++v) to->visited[v] = from.visited[v];
  for (std::int32_t c = 0; c < from.n_cells; ++c) {
    to->is_visited[c] = from.is_visited[c];
    to->y[c] = from.y[c];
    to->e[c] = from.e[c];
  }
}

Status part_data_add(PartData* d, std::int32_t cell, double y, double e) noexcept {
  if (d == nullptr) return Status::kInvalidArgument;
  if (cell < 0 || cell >= d->n_cells) return Status::kOutOfRange;
  if (d->is_visited[cell] != 0) return Status::kAlreadyExplored;
  if (!is_count(y)) return Status::kInvalidArgument;
  double lc;
  if (d->likelihood == kPoisson) {
    if (!(e >= 0.0) || !std::isfinite(e) || (e == 0.0 && y > 0.0)) return Status::kInvalidArgument;
    // log p(n|eta) = n eta - E e^eta + [n log E - log n!]
    lc = -log_factorial(y) + (y > 0.0 ? y * std::log(e) : 0.0);
  } else {
    if (!is_count(e) || y > e) return Status::kInvalidArgument;
    lc = log_factorial(e) - log_factorial(y) - log_factorial(e - y);
  }
  d->is_visited[cell] = 1;
  d->visited[d->n_visited++] = cell;
  d->y[cell] = y;
  d->e[cell] = e;
  d->log_const_sum += lc;
  return Status::kOk;
}

// ---------------------------------------------------------------- model

Status laplace_model_init(const PackView& pack, std::int32_t part, const GmrfTable& gmrf,
                          LaplaceModel* out) noexcept {
  if (out == nullptr || part < 0 || part >= kNumParts) return Status::kInvalidArgument;
  const PartView& pv = pack.part[part];
  if (!pv.present || pv.info == nullptr) return Status::kInvalidArgument;
  if (pv.info->likelihood > 1u || gmrf.n_cells != pack.n_cells) return Status::kInvalidArgument;
  if (pv.p < 0 || pv.p > kMaxFixed || pv.n != pack.n_cells + pv.p) return Status::kInvalidArgument;
  for (std::int32_t c = 0; c < pack.n_cells; ++c)
    if (pack.Qp[c] >= pack.Qp[c + 1] || pack.Qi[pack.Qp[c]] != c) return Status::kInvalidArgument;
  for (std::int32_t k = 0; k < pv.p; ++k)
    if (!(pv.fixed[k].prior_sd > 0.0)) return Status::kInvalidArgument;
  LaplaceModel m{};
  m.pack = &pack;
  m.part = &pv;
  m.gmrf = &gmrf;
  m.likelihood = static_cast<std::int32_t>(pv.info->likelihood);
  m.n_cells = pack.n_cells;
  m.p = pv.p;
  m.n = pv.n;
  m.pat = LdlPattern{pv.n, pv.Lp, pv.Li, pv.parent};
  m.pc = pc_prior_params(*pv.info);
  m.theta_init[0] = pv.info->log_rho_init;
  m.theta_init[1] = pv.info->log_sigma_init;
  *out = m;
  return Status::kOk;
}

void laplace_posterior_clear(const LaplaceModel& m, PartPosterior* post) noexcept {
  post->valid = false;
  post->hess_valid = false;
  post->n = m.n;
  post->p = m.p;
  post->n_cells = m.n_cells;
  post->n_visited = 0;
  post->theta[0] = m.theta_init[0];
  post->theta[1] = m.theta_init[1];
  post->trust_radius = 0.0;
}

static LaplaceOptions base_options(const LaplaceModel& m) noexcept {
  LaplaceOptions o{};
  const MissionInfo& mi = *m.pack->mission;
  const double hmin = mi.hx < mi.hy ? mi.hx : mi.hy;
  const double ext = mi.width_m > mi.height_m ? mi.width_m : mi.height_m;
  o.log_rho_min = std::log(0.5 * hmin);
  o.log_rho_max = std::log(10.0 * ext);
  o.log_sigma_min = -6.0;
  o.log_sigma_max = 3.0;
  o.min_pivot = 0.0;
  o.max_halvings = 30;
  return o;
}

LaplaceOptions laplace_update_options(const LaplaceModel& m) noexcept {
  LaplaceOptions o = base_options(m);
  o.newton_tol = 1e-4;
  o.max_newton = 20;
  o.max_eb_steps = 6;
  o.eb_grad_tol = 1e-4;
  o.eb_step_tol = 1e-4;
  // A trial costs about two factorizations; a predicted gain of 1e-3 in
  // log p(y|theta) changes the belief far below anything the planner sees.
  o.eb_gain_tol = 1e-3;
  // ... unless it moves theta by more than this (tracking of the EB optimum).
  o.eb_track_step = 0.002;
  o.max_theta_step = 0.5;
  return o;
}

LaplaceOptions laplace_fit_options(const LaplaceModel& m) noexcept {
  LaplaceOptions o = base_options(m);
  o.newton_tol = 1e-8;
  o.max_newton = 50;
  o.max_eb_steps = 60;
  o.eb_grad_tol = 1e-6;
  o.eb_step_tol = 1e-7;
  o.eb_gain_tol = 0.0;
  o.eb_track_step = 0.0;
  o.max_theta_step = 1.0;
  return o;
}

// ---------------------------------------------------------------- internals

namespace detail {

Ctl ctl_make(const Budget* budget, const Clock* clock) noexcept {
  Ctl c{};
  c.budget = budget;
  c.clock = (budget != nullptr && budget->deadline_ns != 0 && clock != nullptr && clock->now_ns != nullptr) ? clock
                                                                                                      : nullptr;
  c.stop_reason = Outcome::kConverged;
  return c;
}

namespace {

// Reads the clock and updates the duration estimate of the running unit.
std::uint64_t ctl_now(Ctl& c) noexcept {
  const std::uint64_t t = c.clock->now_ns(c.clock->ctx);
  c.t_read = t;
  if (c.last_kind != 0 && t >= c.t_start) {
    const std::uint64_t dur = t - c.t_start;
    std::uint64_t& e = c.est[c.last_kind - 1];
    if (dur > e) e = dur;
  }
  return t;
}

bool ctl_stop(Ctl& c, Outcome why) noexcept {
  c.stopped = true;
  c.stop_reason = why;
  return false;
}

void ctl_started(Ctl& c, std::int32_t kind) noexcept {
  if (c.clock == nullptr) return;
  c.t_start = c.t_read;  // the reading of the allow that admitted this unit
  c.last_kind = kind;
}

}  // namespace

bool ctl_room(Ctl& c, std::int32_t nf, std::int32_t ns, Outcome* why) noexcept {
  *why = c.stop_reason;
  if (c.stopped) return false;
  if (c.budget == nullptr) return true;
  *why = Outcome::kIterationCap;
  if (c.budget->max_iterations > 0 && c.facts + nf + c.reserve > c.budget->max_iterations) return false;
  if (c.clock != nullptr) {
    *why = Outcome::kDeadline;
    const std::uint64_t t = ctl_now(c);
    if (t >= c.budget->deadline_ns) return false;
    // Durations not measured yet count as the other kind's (or as zero).
    const std::uint64_t ef = c.est[0] != 0 ? c.est[0] : c.est[1];
    const std::uint64_t es = c.est[1] != 0 ? c.est[1] : c.est[0];
    const std::uint64_t need = static_cast<std::uint64_t>(nf + c.reserve) * ef +
                               static_cast<std::uint64_t>(ns + c.reserve_selinv) * es;
    if (need > c.budget->deadline_ns - t) return false;
  }
  return true;
}

bool ctl_allow_factor(Ctl& c) noexcept {
  Outcome why = Outcome::kConverged;
  if (!ctl_room(c, 1, 0, &why)) return ctl_stop(c, why);
  return true;
}

bool ctl_allow_selinv(Ctl& c) noexcept {
  // Only the clock itself refuses a selected inverse (not the cap, not a
  // predicted overrun: its time was reserved by the factorizations).
  if (c.budget == nullptr || c.clock == nullptr) return true;
  if (ctl_now(c) >= c.budget->deadline_ns) return ctl_stop(c, Outcome::kDeadline);
  return true;
}

void ctl_charge_factor(Ctl& c) noexcept {
  ++c.facts;
  ctl_started(c, 1);
}

void ctl_charge_selinv(Ctl& c) noexcept {
  ++c.selinvs;
  ctl_started(c, 2);
}

void scratch_begin(const LaplaceModel& m, LaplaceScratch& s) noexcept {
  s.sens_valid = false;
  for (std::int32_t i = 0; i < m.n; ++i) s.ldl_x[i] = 0.0;
}

void prior_mean(const LaplaceModel& m, double* z) noexcept {
  for (std::int32_t i = 0; i < m.n_cells; ++i) z[i] = 0.0;
  for (std::int32_t k = 0; k < m.p; ++k) z[m.n_cells + k] = m.part->fixed[k].prior_mean;
}

void clamp_theta(const LaplaceOptions& opt, double theta[2]) noexcept {
  if (theta[0] < opt.log_rho_min) theta[0] = opt.log_rho_min;
  if (theta[0] > opt.log_rho_max) theta[0] = opt.log_rho_max;
  if (theta[1] < opt.log_sigma_min) theta[1] = opt.log_sigma_min;
  if (theta[1] > opt.log_sigma_max) theta[1] = opt.log_sigma_max;
}

Status eval_theta(const LaplaceModel& m, const PartData& d, const double theta[2], const LaplaceOptions& opt,
                  LaplaceScratch& s, Ctl& ctl, LaplaceReport& rep, ThetaEval* out) noexcept {
  const GmrfTheta t = gmrf_theta(theta[0], theta[1]);
  const QCoef q = gmrf_coef(t, m.gmrf->a, -1);
  const std::int32_t n = m.n;
  const std::int32_t* perm = m.part->perm;
  double f = objective(m, d, q, s.z, s);
  if (!std::isfinite(f)) {  // a warm start can overflow after a large theta move
    prior_mean(m, s.z);
    f = objective(m, d, q, s.z, s);
    if (!std::isfinite(f)) return Status::kNoProgress;
  }
  if (!ctl_allow_factor(ctl)) return Status::kNoProgress;
  Status st = assemble_factor(m, d, q, opt, s, ctl, rep);
  if (st != Status::kOk) return st;
  // Newton on the concave f. The step dz = P^-1 grad f has the decrement
  // lambda = sqrt(grad' P^-1 grad), which bounds every |dz_i| / sd_i (sd_i =
  // sqrt((P^-1)_ii), the Laplace marginal SD): the test is scaled to the
  // posterior, not to the units of z, and does not compare values of f, so
  // rounding in f cannot defeat it. Below kTrust the quadratic model is
  // exact to O(lambda^3) and the full step is taken without a line search;
  // there lambda falls quadratically, and when it stops doing so (rounding
  // floor of the gradient) Newton ends too.
  constexpr double kTrust = 0.05;
  constexpr double kFloorZone = 1e-6;
  // Predicted stop (laplace_update only, ctl.predict_stop): after a full
  // step lambda falls as lambda_{k+1} ~ C lambda_k^2; with C the largest
  // ratio measured in this run, if kSafety C lambda^2 <= newton_tol the
  // last step is taken as below instead of confirming it with one more
  // factorization, provided lambda <= kFactorTol newton_tol (the factor,
  // hence log|P| and the marginals, stays that close to the mode).
  constexpr double kSafety = 4.0;
  constexpr double kFactorTol = 10.0;
  bool converged = false;
  double lam_prev = 0.0;
  bool prev_full_trusted = false;
  bool prev_full = false;
  double c_quad = 0.0;  // largest lambda_{k+1} / lambda_k^2 seen after a full step
  for (std::int32_t it = 0; it < opt.max_newton; ++it) {
    gradient_pivot(m, d, s.z, s);
    ldl_solve(m.pat, values_of(m, s), s.g);
    double dec = 0.0;
    for (std::int32_t j = 0; j < n; ++j) dec += s.g[j] * s.dz[0][perm[j]];  // dz[0]: gradient, original order
    const double lam = dec > 0.0 ? std::sqrt(dec) : 0.0;
    // Rounding floor: far below the trusted region lambda must fall
    // quadratically after a full step; if it does not even fall by 4x, the
    // gradient is at its rounding level (far above it, a slow but real
    // decrease is not a floor: kFloorZone).
    const bool floor = prev_full_trusted && lam <= kFloorZone && lam > 0.25 * lam_prev;
    if (prev_full && lam_prev > 0.0) {
      const double c = lam / (lam_prev * lam_prev);
      if (c > c_quad) c_quad = c;
    }
    const bool predicted = ctl.predict_stop && c_quad > 0.0 && lam <= kFactorTol * opt.newton_tol &&
                           kSafety * c_quad * lam * lam <= opt.newton_tol;
    if (lam <= opt.newton_tol || floor || predicted || !std::isfinite(lam)) {
      if (!std::isfinite(lam)) return Status::kNoProgress;
      // Take the (tiny) last step without refactoring: z error O(lambda²),
      // the factor stays that of the previous iterate (difference O(lambda) SD).
      for (std::int32_t j = 0; j < n; ++j) s.z[perm[j]] += s.g[j];
      f = objective(m, d, q, s.z, s);
      converged = true;
      break;
    }
    if (!ctl_allow_factor(ctl)) break;  // the budget ends Newton at the factored iterate
    double step = 1.0;
    double ft = 0.0;
    bool ok = false;
    for (std::int32_t h = 0; h <= opt.max_halvings; ++h) {
      for (std::int32_t j = 0; j < n; ++j) s.z_try[perm[j]] = s.z[perm[j]] + step * s.g[j];
      ft = objective(m, d, q, s.z_try, s);
      if (std::isfinite(ft) && (ft >= f || (h == 0 && lam <= kTrust))) {
        ok = true;
        break;
      }
      step *= 0.5;
    }
    if (!ok) return Status::kNoProgress;  // lambda > kTrust: f must increase along dz
    prev_full_trusted = step == 1.0 && lam <= kTrust;
    prev_full = step == 1.0;
    lam_prev = lam;
    for (std::int32_t i = 0; i < n; ++i) s.z[i] = s.z_try[i];
    f = ft;
    ++rep.newton_iterations;
    st = assemble_factor(m, d, q, opt, s, ctl, rep);
    if (st != Status::kOk) return st;
  }
  double logdet_qz = gmrf_logdet(*m.gmrf, t, nullptr);
  for (std::int32_t k = 0; k < m.p; ++k) logdet_qz += std::log(inv_var(m, k));
  ThetaEval ev{};
  ev.theta[0] = theta[0];
  ev.theta[1] = theta[1];
  ev.log_ml = f + 0.5 * logdet_qz - 0.5 * ldl_logdet(m.pat, values_of(m, s));
  ev.log_prior = pc_log_prior(m.pc, theta, nullptr, nullptr);
  ev.F = ev.log_ml + ev.log_prior;
  ev.converged = converged;
  if (!std::isfinite(ev.F)) return Status::kNoProgress;
  *out = ev;
  return Status::kOk;
}

void sensitivities(const LaplaceModel& m, const GmrfTheta& t, LaplaceScratch& s, QCoef dq[2],
                   double expl[2]) noexcept {
  const std::int32_t N = m.n_cells, n = m.n;
  const std::int32_t* perm = m.part->perm;
  for (int k = 0; k < 2; ++k) {
    dq[k] = gmrf_coef(t, m.gmrf->a, k);
    gmrf_matvec(*m.pack, dq[k], s.z, s.t1);
    double quad = 0.0;
    for (std::int32_t i = 0; i < N; ++i) quad += s.z[i] * s.t1[i];
    expl[k] = -0.5 * quad;
    for (std::int32_t j = 0; j < n; ++j) {
      const std::int32_t o = perm[j];
      s.g[j] = o < N ? s.t1[o] : 0.0;
    }
    ldl_solve(m.pat, values_of(m, s), s.g);
    for (std::int32_t j = 0; j < n; ++j) s.dz[k][perm[j]] = -s.g[j];
  }
  s.sens_valid = true;
}

void finish_theta(const LaplaceModel& m, const PartData& d, const ThetaEval& ev, LaplaceScratch& s, Ctl& ctl,
                  LaplaceReport& rep, double grad[2], PartPosterior* post) noexcept {
  const GmrfTheta t = gmrf_theta(ev.theta[0], ev.theta[1]);
  const std::int32_t N = m.n_cells, n = m.n, p = m.p;
  const PackView& pk = *m.pack;
  QCoef dq[2];
  double expl[2];
  sensitivities(m, t, s, dq, expl);  // while the factor is intact
  const LdlWork work{s.ldl_x, s.ldl_iw};
  ctl_charge_selinv(ctl);
  const LdlValues S = values_of(m, s);
  ldl_selinv(m.pat, S, work);
  ++rep.selinvs;
  double tr[2] = {0.0, 0.0};
  for (std::int32_t j = 0; j < N; ++j) {
    for (std::int32_t e = pk.Qp[j]; e < pk.Qp[j + 1]; ++e) {
      const bool diag = pk.Qi[e] == j;
      const double sv = ldl_slot(S, m.part->q2l[e]) * (diag ? 1.0 : 2.0);
      tr[0] += sv * qcoef_entry(dq[0], pk.QL1[e], pk.QL2[e], diag);
      tr[1] += sv * qcoef_entry(dq[1], pk.QL1[e], pk.QL2[e], diag);
    }
  }
  double impl[2] = {0.0, 0.0};
  for (std::int32_t v = 0; v < d.n_visited; ++v) {
    const std::int32_t c = d.visited[v];
    double wp;  // dW/deta at the mode
    if (d.likelihood == kPoisson) {
      wp = s.w[c];
    } else {
      const double pr = 1.0 / (1.0 + std::exp(-s.eta[c]));
      wp = s.w[c] * (1.0 - 2.0 * pr);
    }
    const double ve = var_eta_cell(m, S, c);
    for (int k = 0; k < 2; ++k) impl[k] += wp * eta_of(m, s.dz[k], c) * ve;
  }
  double gq[2], gp[2];
  gmrf_logdet(*m.gmrf, t, gq);
  pc_log_prior(m.pc, ev.theta, gp, nullptr);
  for (int k = 0; k < 2; ++k) grad[k] = expl[k] + 0.5 * gq[k] - 0.5 * tr[k] - 0.5 * impl[k] + gp[k];
  if (post == nullptr) return;
  post->valid = true;
  post->n = n;
  post->p = p;
  post->n_cells = N;
  post->n_visited = d.n_visited;
  post->theta[0] = ev.theta[0];
  post->theta[1] = ev.theta[1];
  post->rho = t.rho;
  post->sigma = t.sigma;
  post->kappa = t.kappa;
  post->tau = t.tau;
  for (std::int32_t i = 0; i < n; ++i) post->z[i] = s.z[i];
  for (std::int32_t c = 0; c < N; ++c) {
    if (post->latent_sd != nullptr) post->latent_sd[c] = std::sqrt(ldl_slot(S, m.part->q2l[pk.Qp[c]]));
    post->eta_mean[c] = eta_of(m, s.z, c);
    post->eta_var[c] = var_eta_cell(m, S, c);
  }
  for (std::int32_t k = 0; k < p; ++k) {
    post->sd_fixed[k] = std::sqrt(ldl_slot(S, m.part->f2l[fidx(p, k, k)]));
    if (post->latent_sd != nullptr) post->latent_sd[N + k] = post->sd_fixed[k];
  }
  post->log_ml = ev.log_ml;
  post->log_prior = ev.log_prior;
  post->grad[0] = grad[0];
  post->grad[1] = grad[1];
}

bool correct_marginals(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s,
                       Ctl& ctl, LaplaceReport& rep, PartPosterior* post) noexcept {
  // Without data the posterior is Gaussian (h = 0): nothing to correct.
  if (!opt.simplified_laplace || !post->valid || d.n_visited == 0) return false;
  return correct_means(m, d, opt, s, ctl, rep, post->theta, post->z, post->eta_var, post->eta_mean);
}

void marginals_of_selinv(const LaplaceModel& m, const LaplaceScratch& s, double* mean, double* var) noexcept {
  const LdlValues S = laplace_values(m, s);
  for (std::int32_t c = 0; c < m.n_cells; ++c) {
    mean[c] = eta_of(m, s.z, c);
    var[c] = var_eta_cell(m, S, c);
  }
}

bool correct_means(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt, LaplaceScratch& s,
                   Ctl& ctl, LaplaceReport& rep, const double theta[2], const double* z, const double* var,
                   double* mean) noexcept {
  if (d.n_visited == 0) return false;
  if (!ctl_allow_factor(ctl)) return false;
  const std::int32_t N = m.n_cells, n = m.n;
  const std::int32_t* perm = m.part->perm;
  const QCoef q = gmrf_coef(gmrf_theta(theta[0], theta[1]), m.gmrf->a, -1);
  if (z != s.z)
    for (std::int32_t i = 0; i < n; ++i) s.z[i] = z[i];
  (void)objective(m, d, q, s.z, s);  // W, eta at the visited cells of the mode
  if (assemble_factor(m, d, q, opt, s, ctl, rep) != Status::kOk) return false;
  // h_c (marginals.hpp) in s.t2 at the visited cells, then the solve P delta = A'h.
  sla_mean_weights(d.likelihood, d.n_visited, d.visited, s.w, s.eta, var, s.t2);
  double* rhs = s.t1;  // original order
  for (std::int32_t i = 0; i < n; ++i) rhs[i] = 0.0;
  for (std::int32_t v = 0; v < d.n_visited; ++v) {
    const std::int32_t c = d.visited[v];
    const double h = s.t2[c];
    rhs[c] += h;
    for (std::int32_t k = 0; k < m.p; ++k) rhs[N + k] += xval(m, c, k) * h;
  }
  for (std::int32_t j = 0; j < n; ++j) s.g[j] = rhs[perm[j]];
  ldl_solve(m.pat, values_of(m, s), s.g);
  for (std::int32_t j = 0; j < n; ++j) s.z_try[perm[j]] = s.g[j];  // delta, original order
  for (std::int32_t c = 0; c < N; ++c) s.t1[c] = eta_of(m, s.z_try, c);
  (void)sla_apply_mean_shift(N, s.t1, var, mean);
  ++rep.corrections;
  return true;
}

Status factor_at(const LaplaceModel& m, const PartData& d, const double theta[2], const double* z,
                 double min_pivot, LaplaceScratch& s) noexcept {
  scratch_begin(m, s);
  const QCoef q = gmrf_coef(gmrf_theta(theta[0], theta[1]), m.gmrf->a, -1);
  if (z != s.z)
    for (std::int32_t i = 0; i < m.n; ++i) s.z[i] = z[i];
  (void)objective(m, d, q, s.z, s);  // W at the visited cells of z
  LaplaceOptions opt{};
  opt.min_pivot = min_pivot;
  Ctl ctl = ctl_make(nullptr, nullptr);
  LaplaceReport rep{};
  return assemble_factor(m, d, q, opt, s, ctl, rep);
}

void design_row(const LaplaceModel& m, std::int32_t c, double* x) noexcept {
  for (std::int32_t k = 0; k < m.p; ++k) x[k] = xval(m, c, k);
}

}  // namespace detail

void laplace_eta_of(const LaplaceModel& m, const double* z, double* eta) noexcept {
  for (std::int32_t c = 0; c < m.n_cells; ++c) eta[c] = eta_of(m, z, c);
}

Status laplace_at_theta(const LaplaceModel& m, const PartData& d, const double theta[2], const LaplaceOptions& opt,
                        LaplaceScratch& s, PartPosterior* post, LaplaceReport* rep) noexcept {
  LaplaceReport r{};
  if (post == nullptr || theta == nullptr || d.n_cells != m.n_cells || d.likelihood != m.likelihood) {
    r.status = Status::kInvalidArgument;
    r.outcome = Outcome::kFailedKeptLast;
    if (rep != nullptr) *rep = r;
    return r.status;
  }
  detail::scratch_begin(m, s);
  if (post->valid) {
    for (std::int32_t i = 0; i < m.n; ++i) s.z[i] = post->z[i];
  } else {
    detail::prior_mean(m, s.z);
  }
  detail::Ctl ctl = detail::ctl_make(nullptr, nullptr);
  detail::ThetaEval ev{};
  const double th[2] = {theta[0], theta[1]};
  r.status = detail::eval_theta(m, d, th, opt, s, ctl, r, &ev);
  if (r.status == Status::kOk) {
    double g[2];
    detail::finish_theta(m, d, ev, s, ctl, r, g, post);
    r.outcome = ev.converged ? Outcome::kConverged : Outcome::kIterationCap;
    if (ev.converged) (void)detail::correct_marginals(m, d, opt, s, ctl, r, post);
  } else {
    r.outcome = Outcome::kFailedKeptLast;
  }
  if (rep != nullptr) *rep = r;
  return r.status;
}

// ---------------------------------------------------------------- third cumulants (marginals.hpp)

namespace {

// Cov(eta_i, eta_j) from the selected inverse S, e the entry of Q at (i, j).
double cov_eta_cells(const LaplaceModel& m, const LdlValues& S, std::int32_t i, std::int32_t j,
                     std::int32_t e) noexcept {
  const std::int32_t p = m.p;
  double xi[kMaxFixed], xj[kMaxFixed];
  for (std::int32_t k = 0; k < p; ++k) {
    xi[k] = xval(m, i, k);
    xj[k] = xval(m, j, k);
  }
  double v = ldl_slot(S, m.part->q2l[e]);
  for (std::int32_t k = 0; k < p; ++k)
    v += xj[k] * ldl_slot(S, m.part->b2l[i * p + k]) + xi[k] * ldl_slot(S, m.part->b2l[j * p + k]);
  for (std::int32_t l = 0; l < p; ++l) {
    v += xi[l] * xj[l] * ldl_slot(S, m.part->f2l[fidx(p, l, l)]);
    for (std::int32_t k = l + 1; k < p; ++k)
      v += (xi[k] * xj[l] + xi[l] * xj[k]) * ldl_slot(S, m.part->f2l[fidx(p, k, l)]);
  }
  return v;
}

double sigma_bb(const LaplaceModel& m, const LdlValues& S, std::int32_t k, std::int32_t l) noexcept {
  return k >= l ? ldl_slot(S, m.part->f2l[fidx(m.p, k, l)]) : ldl_slot(S, m.part->f2l[fidx(m.p, l, k)]);
}

// u = L^-1 Cov(beta, eta_c), Sigma_bb = L L' (lower L in lb, row-major p x p):
// u_i . u_j = Cov(eta_i, beta) Sigma_bb^-1 Cov(beta, eta_j). O(p^2).
void beta_coord(const LaplaceModel& m, const LdlValues& S, const double* lb, std::int32_t c, double* u) noexcept {
  const std::int32_t p = m.p;
  double x[kMaxFixed];
  for (std::int32_t k = 0; k < p; ++k) x[k] = xval(m, c, k);
  for (std::int32_t k = 0; k < p; ++k) {
    double h = ldl_slot(S, m.part->b2l[c * p + k]);
    for (std::int32_t l = 0; l < p; ++l) h += x[l] * sigma_bb(m, S, l, k);
    for (std::int32_t l = 0; l < k; ++l) h -= lb[k * p + l] * u[l];
    u[k] = h / lb[k * p + k];
  }
}

}  // namespace

Status laplace_third_cumulants(const LaplaceModel& m, const PartData& d, const LaplaceOptions& opt,
                               LaplaceScratch& s, const PartPosterior& post, CumulantMethod method,
                               double* kappa3) noexcept {
  if (kappa3 == nullptr || !post.valid || post.n != m.n || post.n_cells != m.n_cells || d.n_cells != m.n_cells ||
      d.likelihood != m.likelihood ||
      (method != CumulantMethod::kSelectedInverse && method != CumulantMethod::kExactSolves))
    return Status::kInvalidArgument;
  const std::int32_t N = m.n_cells, p = m.p;
  for (std::int32_t c = 0; c < N; ++c) kappa3[c] = 0.0;
  if (d.n_visited == 0) return Status::kOk;
  detail::scratch_begin(m, s);
  for (std::int32_t i = 0; i < m.n; ++i) s.z[i] = post.z[i];
  detail::Ctl ctl = detail::ctl_make(nullptr, nullptr);
  LaplaceReport rep{};
  const QCoef q = gmrf_coef(gmrf_theta(post.theta[0], post.theta[1]), m.gmrf->a, -1);
  (void)objective(m, d, q, s.z, s);  // W, eta at the visited cells of the mode
  const Status st = assemble_factor(m, d, q, opt, s, ctl, rep);
  if (st != Status::kOk) return st;
  const LdlValues S = values_of(m, s);
  double* g3 = s.t2;  // third derivatives by cell, 0 where not visited
  for (std::int32_t c = 0; c < N; ++c) g3[c] = 0.0;
  for (std::int32_t v = 0; v < d.n_visited; ++v) {
    const std::int32_t c = d.visited[v];
    g3[c] = loglik_third_derivative(d.likelihood, s.w[c], s.eta[c]);
  }
  if (method == CumulantMethod::kExactSolves) {
    // Column c' of Cov(eta) = A P^-1 A' e_c' by one solve with the factor.
    const std::int32_t n = m.n;
    const std::int32_t* perm = m.part->perm;
    for (std::int32_t v = 0; v < d.n_visited; ++v) {
      const std::int32_t c2 = d.visited[v];
      double* rhs = s.t1;  // original order
      for (std::int32_t i = 0; i < n; ++i) rhs[i] = 0.0;
      rhs[c2] = 1.0;
      for (std::int32_t k = 0; k < p; ++k) rhs[N + k] = xval(m, c2, k);
      for (std::int32_t j = 0; j < n; ++j) s.g[j] = rhs[perm[j]];
      ldl_solve(m.pat, S, s.g);
      for (std::int32_t j = 0; j < n; ++j) s.z_try[perm[j]] = s.g[j];
      for (std::int32_t c = 0; c < N; ++c) {
        const double cv = eta_of(m, s.z_try, c);
        kappa3[c] += g3[c2] * cv * cv * cv;
      }
    }
    return Status::kOk;
  }
  ldl_selinv(m.pat, S, LdlWork{s.ldl_x, s.ldl_iw});
  // Cov(eta_i, eta_j) = Cov(eta_i, eta_j | beta) + u_i . u_j: the second
  // term (through the fixed effects, reaching every pair) summed over all
  // visited cells, the first only over the stencil pairs.
  double lb[kMaxFixed * kMaxFixed];
  for (std::int32_t k = 0; k < p; ++k)
    for (std::int32_t l = 0; l <= k; ++l) {
      double v = sigma_bb(m, S, k, l);
      for (std::int32_t r = 0; r < l; ++r) v -= lb[k * p + r] * lb[l * p + r];
      if (k == l) {
        if (!(v > 0.0)) return Status::kNotPositiveDefinite;
        lb[k * p + k] = std::sqrt(v);
      } else {
        lb[k * p + l] = v / lb[l * p + l];
      }
    }
  // sum_{c'} g'''_c' (u_c . u_c')^3 = sum_{a<=b<=d} mult T_abd u_ca u_cb u_cd with
  // T_abd = sum_{c'} g'''_c' u_c'a u_c'b u_c'd (packed a <= b <= d, mult 1 / 3 / 6).
  constexpr std::int32_t kTensor = kMaxFixed * (kMaxFixed + 1) * (kMaxFixed + 2) / 6;
  double tensor[kTensor];
  double ui[kMaxFixed], uj[kMaxFixed];
  if (p > 0) {
    std::int32_t nt = 0;
    for (std::int32_t a = 0; a < p; ++a)
      for (std::int32_t b = a; b < p; ++b)
        for (std::int32_t e = b; e < p; ++e) tensor[nt++] = 0.0;
    for (std::int32_t v = 0; v < d.n_visited; ++v) {
      const std::int32_t c2 = d.visited[v];
      beta_coord(m, S, lb, c2, uj);
      std::int32_t t = 0;
      for (std::int32_t a = 0; a < p; ++a)
        for (std::int32_t b = a; b < p; ++b) {
          const double gab = g3[c2] * uj[a] * uj[b];
          for (std::int32_t e = b; e < p; ++e) tensor[t++] += gab * uj[e];
        }
    }
    for (std::int32_t c = 0; c < N; ++c) {
      beta_coord(m, S, lb, c, ui);
      double k3 = 0.0;
      std::int32_t t = 0;
      for (std::int32_t a = 0; a < p; ++a)
        for (std::int32_t b = a; b < p; ++b) {
          const double uab = ui[a] * ui[b];
          for (std::int32_t e = b; e < p; ++e) {
            const double mult = a == e ? 1.0 : (a == b || b == e ? 3.0 : 6.0);
            k3 += mult * tensor[t++] * uab * ui[e];
          }
        }
      kappa3[c] = k3;
    }
  }
  const PackView& pk = *m.pack;
  for (std::int32_t j = 0; j < N; ++j) {
    for (std::int32_t e = pk.Qp[j]; e < pk.Qp[j + 1]; ++e) {
      const std::int32_t i = pk.Qi[e];
      if (g3[i] == 0.0 && g3[j] == 0.0) continue;
      const double cv = cov_eta_cells(m, S, i, j, e);
      double b = 0.0;
      if (p > 0) {
        beta_coord(m, S, lb, i, ui);
        beta_coord(m, S, lb, j, uj);
        for (std::int32_t k = 0; k < p; ++k) b += ui[k] * uj[k];
      }
      const double c3 = cv * cv * cv - b * b * b;
      if (i == j) {
        kappa3[j] += g3[j] * c3;
      } else {
        kappa3[j] += g3[i] * c3;
        kappa3[i] += g3[j] * c3;
      }
    }
  }
  return Status::kOk;
}

}  // namespace sarrt
