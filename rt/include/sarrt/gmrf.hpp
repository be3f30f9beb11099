// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/gmrf.hpp: the Matérn (nu = 1) GMRF of one field, docs/model.md section 3.
//
//   K = kappa² I + L,   Q(theta) = tau² a K K = tau² a (kappa⁴ I + 2 kappa² L + L L)
//   theta = (log rho, log sigma),  kappa = sqrt(8)/rho,  tau = 1/(sigma kappa sqrt(4 pi))
//
// Every matrix this module needs (Q and its two theta-derivatives) is of the
// form  M = c0 I + c1 L + c2 L L  on the Q pattern (QL1 = entries of L, QL2 =
// entries of L L in the pack), so one `QCoef` describes it:
//   Q             : (tau² a kappa⁴,  2 tau² a kappa², tau² a)
//   dQ/dlog sigma : -2 Q
//   dQ/dlog rho   : 2Q - 4 tau² a kappa² K = 2 tau² a (L L - kappa⁴ I)
//
// log det Q in closed form (O(N) per theta, no factorization) from the
// eigenvalues of the Neumann 5-point Laplacian,
//   lambda_kl = (2 - 2cos(pi k/nx))/hx² + (2 - 2cos(pi l/ny))/hy²,
// log det Q = N log(tau² a) + 2 sum_kl log(kappa² + lambda_kl).
// The 1-D eigenvalues are computed once per pack by gmrf_init into a table
// (nx + ny doubles) with our own sine (sarrt_sin_quadrant below: a fixed
// Taylor polynomial in + - * only), so the table is bit-identical on glibc,
// newlib and every target (libm's sin/cos differ in the last ulp between
// them). 2 - 2cos(x) is evaluated as 4 sin²(x/2), which is also more
// accurate near k = 0.
//
// All functions are noexcept and do not allocate.
#pragma once
#include <cstdint>

#include "sarrt/config.hpp"
#include "sarrt/ldl.hpp"
#include "sarrt/pack.hpp"
#include "sarrt/status.hpp"

namespace sarrt {

/// Eigenvalue table of the lattice Laplacian (built once per pack). The
/// nx + ny eigenvalues live where `lam` points (set by the owner, with its
/// capacity: the runtime's state piece sized per pack, GmrfTableBuffer below
/// for host code).
struct GmrfTable {
  std::int32_t nx, ny, n_cells;
  std::int32_t lam_capacity;      ///< doubles at lam (set by the owner)
  double hx, hy;
  double a;                       ///< cell area hx*hy (m²)
  double* lam;                    ///< [0,nx): (2-2cos(pi k/nx))/hx²; [nx, nx+ny): (2-2cos(pi l/ny))/hy²
};

/// A GmrfTable with its own storage for any lattice of the profile (host
/// tools and tests).
struct GmrfTableBuffer : GmrfTable {
  double storage[kMaxCells + 1];
  GmrfTableBuffer() noexcept : GmrfTable() {
    lam = storage;
    lam_capacity = kMaxCells + 1;
  }
  GmrfTableBuffer(const GmrfTableBuffer&) = delete;
  GmrfTableBuffer& operator=(const GmrfTableBuffer&) = delete;
};

/// theta and the derived parameters of docs/model.md 3.
struct GmrfTheta {
  double log_rho, log_sigma;
  double rho, sigma, kappa, tau;
};

/// M = c0 I + c1 L + c2 L L on the Q pattern.
struct QCoef {
  double c0, c1, c2;
};

/// PC prior of docs/model.md 3 on the theta scale (Jacobian included).
struct PcPriorParams {
  bool rho_on;    ///< false: no rho term (p_rho <= 0 in the pack)
  bool sigma_on;  ///< false: no sigma term (p_rho <= 0 or p_sigma <= 0 in the pack)
  double l1;      ///< -log(p_rho) * rho0
  double l2;      ///< -log(p_sigma) / sigma0
};

/// sin(x) for x in [0, pi/2], + - * / only (odd/even Taylor polynomials on
/// [0, pi/4] and its complement); max abs error about 1e-16. Cannot fail.
double sarrt_sin_quadrant(double x) noexcept;

/// Fills the eigenvalue table from the pack's mission info. O(nx + ny).
/// Fails with kInvalidArgument on a null pointer (out, or out->lam) or
/// non-positive sizes, kCapacity if nx*ny > kMaxCells or nx + ny >
/// out->lam_capacity; then *out is untouched.
[[nodiscard]] Status gmrf_init(const PackView& pack, GmrfTable* out) noexcept;

/// theta -> rho, sigma, kappa, tau. O(1), exp/sqrt only.
GmrfTheta gmrf_theta(double log_rho, double log_sigma) noexcept;

/// Coefficients of Q(theta) (k = -1), dQ/dlog rho (k = 0), dQ/dlog sigma (k = 1).
QCoef gmrf_coef(const GmrfTheta& t, double a, int k) noexcept;

/// Value of M at Q-pattern entry s (diag: s is the diagonal of its column).
inline double qcoef_entry(const QCoef& c, double l1, double l2, bool diag) noexcept {
  return (diag ? c.c0 : 0.0) + c.c1 * l1 + c.c2 * l2;
}

/// slot q2l[s] of V += M_s for every lower-triangle Q entry s (so the field block
/// of P, in the part's pivot order). O(nnz_q).
void gmrf_add_to_slots(const PackView& pack, const std::int32_t* q2l, const QCoef& c, const LdlValues& V) noexcept;

/// y[0..N) = M x[0..N) (original cell order; the full symmetric product of
/// the stored lower triangle). O(nnz_q). x and y must not alias.
void gmrf_matvec(const PackView& pack, const QCoef& c, const double* x, double* y) noexcept;

/// log det Q(theta) in closed form; grad (if non-null) gets d/dlog rho,
/// d/dlog sigma. O(nx*ny) logs.
double gmrf_logdet(const GmrfTable& tab, const GmrfTheta& t, double grad[2]) noexcept;

/// PC prior parameters from the pack's part info.
PcPriorParams pc_prior_params(const PartInfo& info) noexcept;

/// log pi(theta) incl. the Jacobian log rho + log sigma (docs/model.md 3):
///   log l1 - theta0 - l1 e^-theta0 + log l2 + theta1 - l2 e^theta1.
/// grad[2] and hess_diag[2] (d²/dtheta_k², the prior is separable) if non-null.
double pc_log_prior(const PcPriorParams& pc, const double theta[2], double grad[2],
                    double hess_diag[2]) noexcept;

}  // namespace sarrt
