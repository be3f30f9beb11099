// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The knowledge-gradient choice of the next cell (sarrt/knowledge_gradient.hpp).
#include "sarrt/knowledge_gradient.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "knowledge_gradient_internal.hpp"
#include "laplace_internal.hpp"
#include "planner_internal.hpp"
#include "posterior_draw_internal.hpp"
#include "sarrt/belief.hpp"
#include "sarrt/ldl.hpp"
#include "sarrt/posterior_draw.hpp"
#include "scrub_internal.hpp"

namespace sarrt {
namespace {

// Gauss-Hermite rules for E f(Z), Z ~ N(0, 1) (probabilists' nodes,
// weights normalised to sum 1; exact for polynomials of degree 2n - 1).
constexpr double kNode0[kKgNodes0] = {-6.3639478888298386, -5.1900935913047812, -4.1962077112690155,
                                      -3.2890824243987664, -2.4324368270097581, -1.6067100690287297,
                                      -0.799129068324548,  0.0,                 0.799129068324548,
                                      1.6067100690287297,  2.4324368270097581,  3.2890824243987664,
                                      4.1962077112690155,  5.1900935913047812,  6.3639478888298386};
constexpr double kWeight0[kKgNodes0] = {8.5896498996332705e-10, 5.9754195979206046e-07, 5.642146405189017e-05,
                                        0.0015673575035499562,  0.017365774492137605,   0.089417795399844402,
                                        0.23246229360973222,    0.31825951825951826,    0.23246229360973222,
                                        0.089417795399844402,   0.017365774492137605,   0.0015673575035499562,
                                        5.642146405189017e-05,  5.9754195979206046e-07, 8.5896498996332705e-10};
constexpr double kNode1[kKgNodes1] = {-3.7504397177257425, -2.3667594107345411, -1.1544053947399682, 0.0,
                                      1.1544053947399682,  2.3667594107345411,  3.7504397177257425};
constexpr double kWeight1[kKgNodes1] = {0.00054826885597221778, 0.030757123967586498, 0.24012317860501273,
                                        0.45714285714285713,    0.24012317860501273,  0.030757123967586498,
                                        0.00054826885597221778};

static_assert(kKgCandidates * kKgTargets <= kMaxLatent, "the shifts of all candidates live in one dz array");

bool finite(double x) noexcept { return std::isfinite(x); }

// Cov(eta_j, eta_cell) into cov[N] with the factor of P already in s's
// value buffer (factor_posterior): P x = a_cell (pivot order), cov = A x.
void eta_cov_solve(const LaplaceModel& m, std::int32_t cell, LaplaceScratch& s, double* cov) noexcept {
  const LdlValues V = laplace_values(m, s);
  const std::int32_t n = m.n, N = m.n_cells;
  double x[kMaxFixed];
  detail::design_row(m, cell, x);
  for (std::int32_t i = 0; i < N; ++i) s.g[i] = 0.0;
  s.g[cell] = 1.0;
  for (std::int32_t k = 0; k < m.p; ++k) s.g[N + k] = x[k];
  const std::int32_t* perm = m.part->perm;
  for (std::int32_t j = 0; j < n; ++j) s.z_try[j] = s.g[perm[j]];
  ldl_solve(m.pat, V, s.z_try);
  for (std::int32_t j = 0; j < n; ++j) s.g[perm[j]] = s.z_try[j];
  laplace_eta_of(m, s.g, cov);
}

// The expected Fisher information on eta_c (part 0) or zeta_c (part 1) of
// exploring cell c fully, from the posterior marginals (the top of
// knowledge_gradient.hpp): nbar_c = A_c E[exp(eta_c)] (belief_map's
// persons-only formula for one cell), times q_c (1 - q_c) for part 1.
double information(const detail::WorkspaceImpl& ws, std::int32_t part, std::int32_t c) noexcept {
  const PartPosterior& p0 = ws.post[0];
  const std::uint8_t unexplored = 0;
  double nbar = 0.0;
  belief_map(1, ws.area_km2, &p0.eta_mean[c], &p0.eta_var[c], nullptr, nullptr, &unexplored, &nbar);
  if (part == 0) return nbar;
  const double q = expected_logistic(ws.post[1].eta_mean[c], ws.post[1].eta_var[c]);
  return nbar * q * (1.0 - q);
}

// Inserts cell c with key (num / den, greedy_better's order) into the
// sorted lists cells/num/den of length *len, capacity cap (best first;
// equal keys: the earlier insertion stays ahead).
void insert_ranked(std::int32_t c, double num, double den, std::int32_t* cells, double* nums, double* dens,
                   std::int32_t* len, std::int32_t cap) noexcept {
  std::int32_t pos = *len;
  while (pos > 0 && planner_detail::greedy_better(num, den, nums[pos - 1], dens[pos - 1])) --pos;
  if (pos >= cap) return;
  const std::int32_t last = *len < cap ? *len : cap - 1;
  for (std::int32_t k = last; k > pos; --k) {
    cells[k] = cells[k - 1];
    nums[k] = nums[k - 1];
    dens[k] = dens[k - 1];
  }
  cells[pos] = c;
  nums[pos] = num;
  dens[pos] = den;
  if (*len < cap) ++*len;
}

}  // namespace

Status laplace_eta_cov(const LaplaceModel& m, const PartData& d, const PartPosterior& post, std::int32_t cell,
                       LaplaceScratch& s, double* cov) noexcept {
  if (cov == nullptr || cell < 0 || cell >= m.n_cells) return Status::kInvalidArgument;
  if (cov == s.z || cov == s.t1 || cov == s.t2 || cov == s.g || cov == s.z_try || cov == s.eta || cov == s.w)
    return Status::kInvalidArgument;
  const Status st = detail::factor_posterior(m, d, post, s);
  if (st != Status::kOk) return st;
  eta_cov_solve(m, cell, s, cov);
  return Status::kOk;
}

double kg_shift_scale(double v, double w) noexcept {
  if (!(v >= 0.0 && w >= 0.0) || !finite(v) || !finite(w)) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(w / (1.0 + v * w));
}

Status kg_two_step_value(double mu_c, double t_uc, const KgTarget* targets, std::int32_t n, bool injury,
                         double* value) noexcept {
  if (value == nullptr || n < 0 || n > kKgTargets || (n > 0 && targets == nullptr)) return Status::kInvalidArgument;
  if (!(mu_c >= 0.0) || !finite(mu_c) || !(t_uc > 0.0) || !finite(t_uc)) return Status::kInvalidArgument;
  for (std::int32_t j = 0; j < n; ++j) {
    const KgTarget& g = targets[j];
    if (!(g.mu >= 0.0) || !finite(g.mu) || !(g.t > 0.0) || !finite(g.t) || !finite(g.b0)) return Status::kInvalidArgument;
    if (injury && (!finite(g.m1) || !(g.v1 >= 0.0) || !finite(g.v1) || !finite(g.b1))) return Status::kInvalidArgument;
  }
  if (n == 0) {
    *value = mu_c / t_uc;
    return Status::kOk;
  }
  // ratio[b][j] = E[q_j | Z2 = z2_b] / q_j (1 without injury).
  const std::int32_t nb = injury ? kKgNodes1 : 1;
  double ratio[kKgNodes1][kKgTargets];
  for (std::int32_t j = 0; j < n; ++j) {
    if (!injury) {
      ratio[0][j] = 1.0;
      continue;
    }
    const KgTarget& g = targets[j];
    const double q0 = expected_logistic(g.m1, g.v1);
    const double rest = g.v1 - g.b1 * g.b1;
    const double vr = rest > 0.0 ? rest : 0.0;
    for (std::int32_t b = 0; b < nb; ++b)
      ratio[b][j] = q0 > 0.0 ? expected_logistic(g.m1 + g.b1 * kNode1[b], vr) / q0 : 1.0;
  }
  double f[kKgTargets];
  double sum = 0.0;
  for (std::int32_t a = 0; a < kKgNodes0; ++a) {
    for (std::int32_t j = 0; j < n; ++j) {
      const double b0 = targets[j].b0;
      f[j] = targets[j].mu * std::exp(b0 * kNode0[a] - 0.5 * b0 * b0);
    }
    for (std::int32_t b = 0; b < nb; ++b) {
      double best = 0.0;
      for (std::int32_t j = 0; j < n; ++j) {
        const double r = (mu_c + f[j] * ratio[b][j]) / (t_uc + targets[j].t);
        if (j == 0 || r > best) best = r;
      }
      sum += kWeight0[a] * (injury ? kWeight1[b] : 1.0) * best;
    }
  }
  *value = sum;
  return Status::kOk;
}

namespace detail {

Status kg_scores(WorkspaceImpl& ws, const PlannerInput& in, std::int32_t mode, const Budget* budget,
                 const Clock* clock, KgScores* out, std::int32_t must) noexcept {
  if (out == nullptr || (mode != 1 && mode != 2)) return Status::kInvalidArgument;
  planner_detail::Lattice lat;
  planner_detail::Totals tot;
  const Status sv = planner_detail::validate(in, 1, &lat, &tot);
  if (sv != Status::kOk) return sv;
  const std::int32_t N = lat.n, u = in.uav_cell;
  // A passed deadline: no scores (every mode; mode 1 reads the clock again
  // before each part's factorization).
  const bool timed = budget != nullptr && budget->deadline_ns != 0 && clock != nullptr && clock->now_ns != nullptr;
  if (timed && clock->now_ns(clock->ctx) >= budget->deadline_ns) return Status::kNoProgress;
  // Candidates: the best greedy rates from the UAV.
  KgScores sc{};
  double cden[kKgCandidates], cnum[kKgCandidates];
  for (std::int32_t c = 0; c < N; ++c) {
    if (in.explored[c]) continue;
    insert_ranked(c, in.mu[c], lat.flight(u, c) + in.explore_time[c], sc.cell, cnum, cden, &sc.n, kKgCandidates);
  }
  if (sc.n == 0) return Status::kNoUnexplored;
  if (must >= 0 && must < N && !in.explored[must]) {  // scored in any case: the last place if not ranked
    bool listed = false;
    for (std::int32_t i = 0; i < sc.n && !listed; ++i) listed = sc.cell[i] == must;
    if (!listed) {
      const std::int32_t i = sc.n < kKgCandidates ? sc.n++ : kKgCandidates - 1;
      sc.cell[i] = must;
      cnum[i] = in.mu[must];
      cden[i] = lat.flight(u, must) + in.explore_time[must];
    }
  }
  // Follow-ups of each candidate by the two-step rate (mu_c + mu_j) /
  // (t_uc + t_cj) (the first kKgByRate of its row of tidx, so the
  // certainty-equivalent maximum is always among them; the shift-ranked
  // ones are appended with part 0 below).
  std::int32_t tidx[kKgCandidates][kKgTargets];
  std::int32_t nt[kKgCandidates];
  for (std::int32_t i = 0; i < sc.n; ++i) {
    const std::int32_t c = sc.cell[i];
    double num[kKgByRate], den[kKgByRate];
    nt[i] = 0;
    for (std::int32_t j = 0; j < N; ++j) {
      if (in.explored[j] || j == c) continue;
      insert_ranked(j, in.mu[c] + in.mu[j], cden[i] + lat.flight(c, j) + in.explore_time[j], tidx[i], num, den,
                    &nt[i], kKgByRate);
    }
  }
  LaplaceScratch& s = *ws.laplace;
  const bool injury = ws.n_parts == 2;
  if (mode == 1) {
    bind_values(ws);
    for (std::int32_t k = 0; k < ws.n_parts; ++k) {
      if (timed && clock->now_ns(clock->ctx) >= budget->deadline_ns) return Status::kNoProgress;
      const LaplaceModel& m = ws.model[k];
      const Status st = factor_posterior(m, ws.data[k], ws.post[k], s);
      if (st != Status::kOk) return st;
      double* bk = s.dz[k];
      for (std::int32_t i = 0; i < sc.n; ++i) {
        const std::int32_t c = sc.cell[i];
        eta_cov_solve(m, c, s, s.z_keep);
        const double scale = kg_shift_scale(s.z_keep[c] > 0.0 ? s.z_keep[c] : 0.0, information(ws, k, c));
        if (!finite(scale)) return Status::kNotPositiveDefinite;
        if (k == 0) {  // append the cells the observation at c can lift most
          std::int32_t extra[kKgByShift];
          double num[kKgByShift], den[kKgByShift];
          std::int32_t ne = 0;
          for (std::int32_t j = 0; j < N; ++j) {
            if (in.explored[j] || j == c) continue;
            bool listed = false;
            for (std::int32_t q = 0; q < nt[i] && !listed; ++q) listed = tidx[i][q] == j;
            if (listed) continue;
            const double b = s.z_keep[j] * scale;
            insert_ranked(j, (b < 0.0 ? -b : b) * in.mu[j], cden[i] + lat.flight(c, j) + in.explore_time[j], extra,
                          num, den, &ne, kKgByShift);
          }
          for (std::int32_t q = 0; q < ne; ++q) tidx[i][nt[i]++] = extra[q];
        }
        for (std::int32_t q = 0; q < nt[i]; ++q) bk[i * kKgTargets + q] = s.z_keep[tidx[i][q]] * scale;
      }
    }
  }
  // The values.
  for (std::int32_t i = 0; i < sc.n; ++i) {
    const std::int32_t c = sc.cell[i];
    KgTarget tg[kKgTargets];
    for (std::int32_t q = 0; q < nt[i]; ++q) {
      const std::int32_t j = tidx[i][q];
      tg[q].mu = in.mu[j];
      tg[q].t = lat.flight(c, j) + in.explore_time[j];
      tg[q].b0 = mode == 1 ? s.dz[0][i * kKgTargets + q] : 0.0;
      tg[q].m1 = injury ? ws.post[1].eta_mean[j] : 0.0;
      tg[q].v1 = injury ? ws.post[1].eta_var[j] : 0.0;
      tg[q].b1 = mode == 1 && injury ? s.dz[1][i * kKgTargets + q] : 0.0;
    }
    sc.rate[i] = cnum[i] / cden[i];
    // Mode 2 (b = 0): the injury ratios are exactly 1, so they are skipped.
    const Status st = kg_two_step_value(in.mu[c], cden[i], tg, nt[i], injury && mode == 1, &sc.value[i]);
    if (st != Status::kOk) return st;
  }
  sc.best = 0;
  for (std::int32_t i = 1; i < sc.n; ++i)
    if (sc.value[i] > sc.value[sc.best]) sc.best = i;
  *out = sc;
  return Status::kOk;
}

Status kg_plan(const PlannerInput& in, const PlannerOptions& options, std::int32_t first, Plan* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  planner_detail::Lattice lat;
  planner_detail::Totals tot;
  const Status s = planner_detail::validate(in, options.horizon, &lat, &tot);
  if (s != Status::kOk) return s;
  if (first < 0 || first >= lat.n || in.explored[first]) return Status::kInvalidArgument;
  std::int32_t cells[kMaxHorizon];
  const std::int32_t n = planner_detail::greedy_plan(lat, in, options.horizon, cells, first);
  planner_detail::replay(lat, in, tot, cells, n, PlanObjective::kPaper, out);
  out->diag = PlanDiagnostics{0, 1, 0, 0, Outcome::kConverged};
  return Status::kOk;
}

}  // namespace detail

Status knowledge_gradient_shift(Workspace& wsp, std::int32_t part, std::int32_t cell, double* b) noexcept {
  detail::WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr) return Status::kNotInitialized;
  detail::WorkspaceImpl& ws = *w;
  if (b == nullptr || part < 0 || part >= ws.n_parts || cell < 0 || cell >= ws.pack.n_cells)
    return Status::kInvalidArgument;
  if (scrub_guard_plan(ws.scrub) != Status::kOk) return Status::kCorruptPack;
  detail::bind_values(ws);
  LaplaceScratch& s = *ws.laplace;
  const LaplaceModel& m = ws.model[part];
  const Status st = laplace_eta_cov(m, ws.data[part], ws.post[part], cell, s, s.z_keep);
  if (st != Status::kOk) return st;
  const double scale = kg_shift_scale(s.z_keep[cell] > 0.0 ? s.z_keep[cell] : 0.0, information(ws, part, cell));
  if (!finite(scale)) return Status::kNotPositiveDefinite;
  for (std::int32_t j = 0; j < m.n_cells; ++j) b[j] = s.z_keep[j] * scale;
  return Status::kOk;
}

Status knowledge_gradient_scores(Workspace& wsp, std::int32_t mode, KgScores* out, std::int32_t must) noexcept {
  detail::WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr) return Status::kNotInitialized;
  if (out == nullptr || (mode != 1 && mode != 2)) return Status::kInvalidArgument;
  if (must != -1 && !(must >= 0 && must < w->pack.n_cells && detail::explored_of(*w)[must] == 0))
    return Status::kInvalidArgument;
  if (scrub_guard_plan(w->scrub) != Status::kOk) return Status::kCorruptPack;
  return detail::kg_scores(*w, detail::planner_input(*w), mode, nullptr, nullptr, out, must);
}

}  // namespace sarrt
