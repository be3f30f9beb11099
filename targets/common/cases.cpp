// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
#include "cases.hpp"

namespace sarrt_targets {

sarrt::Status factor_case(const sarrt::LaplaceModel& m, const sarrt::LdlValues& vals, const sarrt::LdlWork& work,
                          double* logdet) noexcept {
  const std::int32_t n = m.n;
  const std::int32_t total = n + m.part->nnz_l;
  for (std::int32_t k = 0; k < total; ++k) sarrt::ldl_slot(vals, k) = 0.0;
  const sarrt::GmrfTheta t = sarrt::gmrf_theta(m.theta_init[0], m.theta_init[1]);
  sarrt::gmrf_add_to_slots(*m.pack, m.part->q2l, sarrt::gmrf_coef(t, m.gmrf->a, -1), vals);
  const std::int32_t p = m.p;
  for (std::int32_t k = 0; k < p; ++k) {
    // Packed column-major lower index of the diagonal (k, k) (pack.hpp kF2L).
    const std::int32_t idx = k * p - k * (k - 1) / 2;
    const double sd = m.part->fixed[k].prior_sd;
    sarrt::ldl_slot(vals, m.part->f2l[idx]) += 1.0 / (sd * sd);
  }
  std::int32_t failed = -1;
  const sarrt::Status st = sarrt::ldl_factor(m.pat, vals, work, 0.0, &failed);
  if (st != sarrt::Status::kOk) return st;
  *logdet = sarrt::ldl_logdet(m.pat, vals);
  return sarrt::Status::kOk;
}

sarrt::Status factor_case(const sarrt::LaplaceModel& m, double* V, const sarrt::LdlWork& work,
                          double* logdet) noexcept {
  return factor_case(m, sarrt::ldl_one_segment(V, m.n + m.part->nnz_l), work, logdet);
}

namespace {

// One step on a workspace that init just built.
sarrt::Status step_after_init(sarrt::Workspace& ws, const ReplayObs& o, std::int64_t update_iterations,
                              std::int64_t plan_iterations, std::uint64_t* post_hash, sarrt::Plan* plan) noexcept {
  sarrt::Status st;
  st = sarrt::observe(ws, {o.cell, static_cast<double>(o.detected), static_cast<double>(o.injured), 1.0});
  if (st != sarrt::Status::kOk) return st;
  sarrt::UpdateReport rep{};
  st = sarrt::update(ws, {update_iterations, 0}, nullptr, &rep);
  if (st != sarrt::Status::kOk) return st;
  std::uint64_t h = kFnvOffset;
  const std::size_t n_bytes = sizeof(double) * static_cast<std::size_t>(sarrt::num_cells(ws));
  for (std::int32_t p = 0; p < sarrt::num_parts(ws); ++p) {
    double theta[2] = {0.0, 0.0};
    (void)sarrt::theta(ws, p, theta);
    h = fnv1a64(theta, sizeof theta, h);
    h = fnv1a64(sarrt::eta_mean(ws, p), n_bytes, h);
    h = fnv1a64(sarrt::eta_var(ws, p), n_bytes, h);
  }
  *post_hash = h;
  return sarrt::plan(ws, {plan_iterations, 0}, nullptr, plan);
}

}  // namespace

sarrt::Status one_step(sarrt::Workspace& ws, const void* pack, std::size_t len, const ReplayObs& o,
                       std::int64_t update_iterations, std::int64_t plan_iterations, std::uint64_t* post_hash,
                       sarrt::Plan* plan) noexcept {
  const sarrt::Status st = sarrt::init(ws, pack, len, sarrt::default_options());
  if (st != sarrt::Status::kOk) return st;
  return step_after_init(ws, o, update_iterations, plan_iterations, post_hash, plan);
}

sarrt::Status one_step(const sarrt::Memory& mem, const void* pack, std::size_t len, const ReplayObs& o,
                       std::int64_t update_iterations, std::int64_t plan_iterations, std::uint64_t* post_hash,
                       sarrt::Plan* plan) noexcept {
  sarrt::Workspace* ws = nullptr;
  const sarrt::Status st = sarrt::init(mem, pack, len, sarrt::default_options(), &ws);
  if (st != sarrt::Status::kOk) return st;
  return step_after_init(*ws, o, update_iterations, plan_iterations, post_hash, plan);
}

}  // namespace sarrt_targets
