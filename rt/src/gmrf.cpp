// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// gmrf.cpp: Q(theta) of docs/model.md 3 on the pack's pattern, closed-form log det,
// PC prior. See gmrf.hpp for the formulas.
#include "sarrt/gmrf.hpp"

#include <cmath>

namespace sarrt {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrt8 = 2.82842712474619009760;
constexpr double kSqrt4Pi = 3.54490770181103205460;  // sqrt(4 pi)

// Taylor polynomials on [0, pi/4]: the first omitted term is below 5e-17.
double sin_poly(double x) noexcept {
  const double x2 = x * x;
  double s = 1.0 / 1307674368000.0;           // 1/15!
  s = s * -x2 + 1.0 / 6227020800.0;           // 1/13!
  s = s * -x2 + 1.0 / 39916800.0;             // 1/11!
  s = s * -x2 + 1.0 / 362880.0;               // 1/9!
  s = s * -x2 + 1.0 / 5040.0;                 // 1/7!
  s = s * -x2 + 1.0 / 120.0;                  // 1/5!
  s = s * -x2 + 1.0 / 6.0;                    // 1/3!
  s = s * -x2 + 1.0;
  return s * x;
}
double cos_poly(double x) noexcept {
  const double x2 = x * x;
  double c = 1.0 / 20922789888000.0;          // 1/16!
  c = c * -x2 + 1.0 / 87178291200.0;          // 1/14!
  c = c * -x2 + 1.0 / 479001600.0;            // 1/12!
  c = c * -x2 + 1.0 / 3628800.0;              // 1/10!
  c = c * -x2 + 1.0 / 40320.0;                // 1/8!
  c = c * -x2 + 1.0 / 720.0;                  // 1/6!
  c = c * -x2 + 1.0 / 24.0;                   // 1/4!
  c = c * -x2 + 0.5;                          // 1/2!
  return c * -x2 + 1.0;
}
}  // namespace

double sarrt_sin_quadrant(double x) noexcept {
  if (x <= 0.25 * kPi) return sin_poly(x);
  return cos_poly(0.5 * kPi - x);
}

Status gmrf_init(const PackView& pack, GmrfTable* out) noexcept {
  if (out == nullptr || pack.mission == nullptr) return Status::kInvalidArgument;
  const MissionInfo& mi = *pack.mission;
  if (mi.nx == 0 || mi.ny == 0 || !(mi.hx > 0.0) || !(mi.hy > 0.0)) return Status::kInvalidArgument;
  const std::uint64_t ncell = std::uint64_t{mi.nx} * std::uint64_t{mi.ny};
  if (ncell > static_cast<std::uint64_t>(kMaxCells)) return Status::kCapacity;
  if (ncell != static_cast<std::uint64_t>(pack.n_cells)) return Status::kInvalidArgument;
  const auto nx = static_cast<std::int32_t>(mi.nx);
  const auto ny = static_cast<std::int32_t>(mi.ny);
  if (out->lam == nullptr) return Status::kInvalidArgument;
  if (nx + ny > out->lam_capacity) return Status::kCapacity;
  out->nx = nx;
  out->ny = ny;
  out->n_cells = nx * ny;
  out->hx = mi.hx;
  out->hy = mi.hy;
  out->a = mi.hx * mi.hy;
  // 2 - 2cos(pi k/n) = 4 sin²(pi k/(2n)), argument in [0, pi/2).
  for (std::int32_t k = 0; k < nx; ++k) {
    const double sn = sarrt_sin_quadrant(kPi * static_cast<double>(k) / (2.0 * static_cast<double>(nx)));
    out->lam[k] = 4.0 * sn * sn / (mi.hx * mi.hx);
  }
  for (std::int32_t l = 0; l < ny; ++l) {
    const double sn = sarrt_sin_quadrant(kPi * static_cast<double>(l) / (2.0 * static_cast<double>(ny)));
    out->lam[nx + l] = 4.0 * sn * sn / (mi.hy * mi.hy);
  }
  return Status::kOk;
}

GmrfTheta gmrf_theta(double log_rho, double log_sigma) noexcept {
  GmrfTheta t{};
  t.log_rho = log_rho;
  t.log_sigma = log_sigma;
  t.rho = std::exp(log_rho);
  t.sigma = std::exp(log_sigma);
  t.kappa = kSqrt8 / t.rho;
  t.tau = 1.0 / (t.sigma * t.kappa * kSqrt4Pi);
  return t;
}

QCoef gmrf_coef(const GmrfTheta& t, double a, int k) noexcept {
  const double ta = t.tau * t.tau * a;
  const double k2 = t.kappa * t.kappa;
  if (k == 0) return QCoef{-2.0 * ta * k2 * k2, 0.0, 2.0 * ta};  // 2 tau² a (L L - kappa⁴ I)
  const double s = (k == 1) ? -2.0 : 1.0;                         // dQ/dlog sigma = -2 Q
  return QCoef{s * ta * k2 * k2, s * 2.0 * ta * k2, s * ta};
}

void gmrf_add_to_slots(const PackView& pack, const std::int32_t* q2l, const QCoef& c, const LdlValues& V) noexcept {
  const std::int32_t N = pack.n_cells;
  for (std::int32_t j = 0; j < N; ++j) {
    for (std::int32_t s = pack.Qp[j]; s < pack.Qp[j + 1]; ++s) {
      ldl_slot(V, q2l[s]) += qcoef_entry(c, pack.QL1[s], pack.QL2[s], pack.Qi[s] == j);
    }
  }
}

void gmrf_matvec(const PackView& pack, const QCoef& c, const double* x, double* y) noexcept {
  const std::int32_t N = pack.n_cells;
  for (std::int32_t i = 0; i < N; ++i) y[i] = 0.0;
  for (std::int32_t j = 0; j < N; ++j) {
    const double xj = x[j];
    double acc = 0.0;
    for (std::int32_t s = pack.Qp[j]; s < pack.Qp[j + 1]; ++s) {
      const std::int32_t i = pack.Qi[s];
      const double v = qcoef_entry(c, pack.QL1[s], pack.QL2[s], i == j);
      if (i == j) {
        acc += v * xj;
      } else {
        y[i] += v * xj;
        acc += v * x[i];
      }
    }
    y[j] += acc;
  }
}

double gmrf_logdet(const GmrfTable& tab, const GmrfTheta& t, double grad[2]) noexcept {
  const double k2 = t.kappa * t.kappa;
  double slog = 0.0;
  double sinv = 0.0;
  for (std::int32_t l = 0; l < tab.ny; ++l) {
    const double base = k2 + tab.lam[tab.nx + l];
    for (std::int32_t k = 0; k < tab.nx; ++k) {
      const double ev = base + tab.lam[k];
      slog += std::log(ev);
      sinv += 1.0 / ev;
    }
  }
  const double N = static_cast<double>(tab.n_cells);
  if (grad != nullptr) {
    grad[0] = 2.0 * N - 4.0 * k2 * sinv;  // dlog tau/dlog rho = 1, dkappa²/dlog rho = -2 kappa²
    grad[1] = -2.0 * N;
  }
  return N * std::log(t.tau * t.tau * tab.a) + 2.0 * slog;
}

PcPriorParams pc_prior_params(const PartInfo& info) noexcept {
  PcPriorParams pc{};
  // p_rho <= 0 switches the whole prior off (sarrt/pack.hpp, docs/pack-format.md),
  // its sigma term too: validate_pack checks sigma0 and p_sigma only when
  // p_rho > 0, so an unchecked sigma0 of 7.6e-322 behind p_rho = -4.5e-187
  // made l2 = -log(p_sigma) / sigma0 infinite and init fail with kNoProgress
  // (found by fuzz_pack_nocrc: tests/fuzz/repro/pc_prior_off_tiny_sigma0.sarpack).
  const bool on = info.p_rho > 0.0;
  pc.rho_on = on && info.p_rho < 1.0 && info.rho0 > 0.0;
  pc.sigma_on = on && info.p_sigma > 0.0 && info.p_sigma < 1.0 && info.sigma0 > 0.0;
  pc.l1 = pc.rho_on ? -std::log(info.p_rho) * info.rho0 : 0.0;
  pc.l2 = pc.sigma_on ? -std::log(info.p_sigma) / info.sigma0 : 0.0;
  return pc;
}

double pc_log_prior(const PcPriorParams& pc, const double theta[2], double grad[2],
                    double hess_diag[2]) noexcept {
  double lp = 0.0;
  double g0 = 0.0, g1 = 0.0, h0 = 0.0, h1 = 0.0;
  if (pc.rho_on) {
    const double e = pc.l1 * std::exp(-theta[0]);  // l1 / rho
    lp += std::log(pc.l1) - theta[0] - e;
    g0 = -1.0 + e;
    h0 = -e;
  }
  if (pc.sigma_on) {
    const double e = pc.l2 * std::exp(theta[1]);  // l2 sigma
    lp += std::log(pc.l2) + theta[1] - e;
    g1 = 1.0 - e;
    h1 = -e;
  }
  if (grad != nullptr) {
    grad[0] = g0;
    grad[1] = g1;
  }
  if (hess_diag != nullptr) {
    hess_diag[0] = h0;
    hess_diag[1] = h1;
  }
  return lp;
}

}  // namespace sarrt
