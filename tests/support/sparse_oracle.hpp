// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sparse_oracle.hpp: host-side helpers for tests of the sparse linear algebra
// of rt (ldl.hpp) and of anything built on it (gmrf, laplace).
//
//  - random SPD matrices with the pattern of docs/model.md 3/4: a 2-D lattice
//    13-point pattern (K*K, Matern SPDE) plus an optional dense border of
//    fixed effects, last (P = Qz + A'WA, A = [I X]);
//  - permutations (identity, random, AMD on the field block), fixed effects
//    always the last pivots as in the pack (pack.hpp);
//  - a brute-force symbolic factorization for a permutation, producing the
//    storage of ldl.hpp (Lp, Li as uint16, parent) and the slot of every
//    input entry in the value buffer V;
//  - conversions to Eigen dense matrices for dense reference computations.
//
// Host code: allocates freely and is meant for small sizes (correctness over
// speed; the symbolic step is fine up to a few thousand unknowns).
//
// Typical use:
//   sarrt_test::LatticeSpec spec;  spec.nx = 6;  spec.ny = 5;  spec.n_border = 3;
//   auto A = sarrt_test::random_lattice_spd(spec, seed);
//   auto S = sarrt_test::symbolic_factor(A, sarrt_test::amd_perm(A, 3));
//   std::vector<double> V = sarrt_test::fill_values(S, A);
//   sarrt_test::LdlScratch ws(S.n);
//   sarrt::Status st = sarrt::ldl_factor(S.pattern(), V.data(), ws.work(), 0.0, nullptr);
//   Eigen::MatrixXd Pt = sarrt_test::permute(sarrt_test::to_dense(A), S.perm);  // P~ = Perm' P Perm
#pragma once
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "sarrt/ldl.hpp"

namespace sarrt_test {

/// A symmetric matrix by its lower triangle (diagonal included) in CSC:
/// column c holds rows i[p[c] .. p[c+1]), each >= c, sorted ascending, with
/// values x. The diagonal entry of every column is present (possibly 0).
struct SymLower {
  int n = 0;
  std::vector<int> p;      ///< [n+1]
  std::vector<int> i;      ///< [nnz]
  std::vector<double> x;   ///< [nnz]
  int nnz() const { return static_cast<int>(i.size()); }
};

/// Parameters of random_lattice_spd. The matrix is
///   P = [ Q + W     W X            ]      Q = tau2 * K K,
///       [ X'W       X'W X + diag(r) ]     K = kappa2 I + Lw,
/// with Lw a Laplacian on the nx x ny lattice (free boundary) whose edge
/// weights are 1/h^2 times U(1 - edge_jitter, 1 + edge_jitter), W diagonal
/// (U(w_lo, w_hi) at a random visited_fraction of the cells, unvisited_w
/// elsewhere), X uniform in [0,1] with a first column of ones (intercept),
/// r the prior precisions U(0.5, 2). SPD by construction. The field block
/// has exactly the 13-point pattern (all lattice pairs at graph distance
/// <= 2), the border is structurally dense (entries may be 0 if
/// unvisited_w = 0).
struct LatticeSpec {
  int nx = 5;
  int ny = 4;
  int n_border = 0;            ///< fixed effects p (dense rows/columns, last)
  double hx = 1.0, hy = 1.0;   ///< cell size
  double kappa2 = 0.25;        ///< kappa^2 in units of 1/h^2
  double tau2 = 1.0;
  double edge_jitter = 0.3;
  double visited_fraction = 0.3;
  double w_lo = 0.5, w_hi = 5.0;
  double unvisited_w = 0.05;
};

/// Random SPD matrix of the pattern described at LatticeSpec, n = nx*ny + p.
/// Cell c = j*nx + i (docs/model.md 1). Deterministic for a given seed.
SymLower random_lattice_spd(const LatticeSpec& spec, std::uint64_t seed);

/// perm[k] = k.
std::vector<std::int32_t> identity_perm(int n);
/// Uniformly random order of the first n_field indices, the n_fixed last
/// ones kept last (perm[n_field + k] = n_field + k).
std::vector<std::int32_t> random_perm(int n_field, int n_fixed, std::mt19937_64& rng);
/// Approximate minimum degree (Eigen's AMD) on the field block of A (the
/// first n - n_fixed indices), fixed effects last.
std::vector<std::int32_t> amd_perm(const SymLower& A, int n_fixed);

/// The symbolic factorization of the permuted matrix P~ = Perm' A Perm
/// (P~(a,b) = A(perm[a], perm[b])) in the storage of ldl.hpp / pack.hpp.
struct Symbolic {
  std::int32_t n = 0;
  std::vector<std::int32_t> perm;    ///< [n] pivot k -> original index
  std::vector<std::int32_t> iperm;   ///< [n] original index -> pivot
  std::vector<std::int32_t> Lp;      ///< [n+1] strict lower L column pointers
  std::vector<std::uint16_t> Li;     ///< [nnz_l] rows (pivot order), sorted, > column
  std::vector<std::int32_t> parent;  ///< [n] elimination tree, -1 at roots
  std::vector<std::int32_t> slot;    ///< [A.nnz()] slot in V of each entry of A (A's order)

  std::int32_t nnz_l() const { return static_cast<std::int32_t>(Li.size()); }
  /// Length of the value buffer V: n + nnz_l.
  std::size_t value_count() const { return static_cast<std::size_t>(n) + Li.size(); }
  /// View for the rt calls; valid while this object lives and is unchanged.
  sarrt::LdlPattern pattern() const { return {n, Lp.data(), Li.data(), parent.data()}; }
};

/// Elimination tree and exact pattern of L for A under perm (by merging
/// the children's patterns: pattern(j) = rows of P~(:,j) below j union
/// pattern(c) \ {j} over the children c). Requires n <= 65535.
Symbolic symbolic_factor(const SymLower& A, const std::vector<std::int32_t>& perm);

/// The same but with L's pattern the full lower triangle (a closed superset
/// of the exact pattern: stresses explicit zeros).
Symbolic dense_symbolic(const SymLower& A, const std::vector<std::int32_t>& perm);

/// V before ldl_factor: A's values at their slots, zeros at the fill.
std::vector<double> fill_values(const Symbolic& S, const SymLower& A);

/// Full symmetric dense matrix of A.
Eigen::MatrixXd to_dense(const SymLower& A);
/// B(a,b) = M(perm[a], perm[b]), i.e. Perm' M Perm.
Eigen::MatrixXd permute(const Eigen::MatrixXd& M, const std::vector<std::int32_t>& perm);
/// b(a) = v(perm[a]).
Eigen::VectorXd permute(const Eigen::VectorXd& v, const std::vector<std::int32_t>& perm);

/// Unit lower triangular L and diagonal D of a factored V (pivot order).
Eigen::MatrixXd dense_L(const Symbolic& S, const double* V);
Eigen::VectorXd dense_D(const Symbolic& S, const double* V);
/// Symmetric dense matrix with V's values at the pattern of L + L' + diag
/// and 0 elsewhere (pivot order), e.g. the selected inverse after ldl_selinv.
Eigen::MatrixXd dense_on_pattern(const Symbolic& S, const double* V);
/// 1 at the pattern of L + L' + diag, 0 elsewhere (pivot order).
Eigen::MatrixXd pattern_mask(const Symbolic& S);

/// max |A - B| / max(max |B|, tiny), over all entries.
double rel_err(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);
/// Same on the entries where mask != 0 only.
double rel_err_masked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& mask);

/// Owns the work arrays of ldl.hpp for dimension n (x zeroed).
struct LdlScratch {
  explicit LdlScratch(int n) : x(static_cast<std::size_t>(n > 0 ? n : 1), 0.0),
                               iw(3 * static_cast<std::size_t>(n > 0 ? n : 1), 0) {}
  std::vector<double> x;
  std::vector<std::int32_t> iw;
  sarrt::LdlWork work() { return {x.data(), iw.data()}; }
  bool x_is_zero() const {
    for (double v : x) if (v != 0.0) return false;
    return true;
  }
};

}  // namespace sarrt_test
