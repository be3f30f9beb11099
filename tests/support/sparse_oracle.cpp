// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
#include "sparse_oracle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <utility>

#include <Eigen/OrderingMethods>
#include <Eigen/Sparse>

namespace sarrt_test {
namespace {

using Triplets = std::map<std::pair<int, int>, double>;  // (row, col), row >= col

void add(Triplets& t, int r, int c, double v) {
  if (r < c) std::swap(r, c);
  t[{r, c}] += v;
}

SymLower from_triplets(int n, const Triplets& t) {
  SymLower A;
  A.n = n;
  A.p.assign(static_cast<std::size_t>(n) + 1, 0);
  // std::map orders by (row, col); CSC needs (col, row).
  std::vector<std::pair<std::pair<int, int>, double>> e;
  e.reserve(t.size());
  for (const auto& kv : t) e.push_back({{kv.first.second, kv.first.first}, kv.second});
  std::sort(e.begin(), e.end());
  for (const auto& kv : e) {
    A.p[static_cast<std::size_t>(kv.first.first) + 1]++;
    A.i.push_back(kv.first.second);
    A.x.push_back(kv.second);
  }
  for (int c = 0; c < n; ++c) A.p[c + 1] += A.p[c];
  return A;
}

void check_perm(const std::vector<std::int32_t>& perm, int n) {
  if (static_cast<int>(perm.size()) != n) throw std::invalid_argument("perm: wrong length");
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (std::int32_t v : perm) {
    if (v < 0 || v >= n || seen[v]) throw std::invalid_argument("perm: not a permutation");
    seen[v] = 1;
  }
}

// Slots of A's entries, given Lp/Li and iperm.
void assign_slots(Symbolic& S, const SymLower& A) {
  S.slot.assign(A.i.size(), -1);
  for (int c = 0; c < A.n; ++c) {
    for (int q = A.p[c]; q < A.p[c + 1]; ++q) {
      int a = S.iperm[A.i[q]];
      int b = S.iperm[c];
      if (a < b) std::swap(a, b);
      if (a == b) {
        S.slot[q] = b;
        continue;
      }
      const auto first = S.Li.begin() + S.Lp[b];
      const auto last = S.Li.begin() + S.Lp[b + 1];
      const auto it = std::lower_bound(first, last, static_cast<std::uint16_t>(a));
      if (it == last || *it != a) throw std::logic_error("symbolic: entry not in pattern");
      S.slot[q] = S.n + static_cast<std::int32_t>(it - S.Li.begin());
    }
  }
}

Symbolic start_symbolic(const SymLower& A, const std::vector<std::int32_t>& perm) {
  check_perm(perm, A.n);
  if (A.n > 65535) throw std::invalid_argument("symbolic: n > 65535 (uint16 rows)");
  Symbolic S;
  S.n = A.n;
  S.perm = perm;
  S.iperm.assign(perm.size(), 0);
  for (int k = 0; k < A.n; ++k) S.iperm[perm[k]] = k;
  return S;
}

void finish_symbolic(Symbolic& S, const std::vector<std::vector<int>>& pat, const SymLower& A) {
  S.Lp.assign(static_cast<std::size_t>(S.n) + 1, 0);
  S.parent.assign(static_cast<std::size_t>(S.n), -1);
  for (int j = 0; j < S.n; ++j) {
    S.Lp[j + 1] = S.Lp[j] + static_cast<std::int32_t>(pat[j].size());
    for (int r : pat[j]) S.Li.push_back(static_cast<std::uint16_t>(r));
    S.parent[j] = pat[j].empty() ? -1 : pat[j].front();
  }
  assign_slots(S, A);
}

}  // namespace

SymLower random_lattice_spd(const LatticeSpec& spec, std::uint64_t seed) {
  const int nx = spec.nx, ny = spec.ny, N = nx * ny, p = spec.n_border;
  if (nx < 1 || ny < 1 || p < 0) throw std::invalid_argument("random_lattice_spd: bad sizes");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto jitter = [&] { return 1.0 + spec.edge_jitter * (2.0 * u01(rng) - 1.0); };

  // K = kappa2 I + Lw (sparse, symmetric).
  std::vector<Eigen::Triplet<double>> kt;
  std::vector<double> kdiag(static_cast<std::size_t>(N), spec.kappa2 / (spec.hx * spec.hy));
  auto edge = [&](int a, int b, double w) {
    kt.emplace_back(a, b, -w);
    kt.emplace_back(b, a, -w);
    kdiag[a] += w;
    kdiag[b] += w;
  };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      if (i + 1 < nx) edge(c, c + 1, jitter() / (spec.hx * spec.hx));
      if (j + 1 < ny) edge(c, c + nx, jitter() / (spec.hy * spec.hy));
    }
  }
  for (int c = 0; c < N; ++c) kt.emplace_back(c, c, kdiag[c]);
  Eigen::SparseMatrix<double> K(N, N);
  K.setFromTriplets(kt.begin(), kt.end());
  const Eigen::SparseMatrix<double> KK = (K * K).eval();

  // Visited cells and weights.
  std::vector<double> w(static_cast<std::size_t>(N), spec.unvisited_w);
  for (int c = 0; c < N; ++c) {
    if (u01(rng) < spec.visited_fraction) w[c] = spec.w_lo + (spec.w_hi - spec.w_lo) * u01(rng);
  }

  Triplets t;
  // Exactly the 13-point pattern, values from tau2 * K K.
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      for (int dj = -2; dj <= 2; ++dj) {
        for (int di = -2; di <= 2; ++di) {
          if (std::abs(di) + std::abs(dj) > 2) continue;
          const int i2 = i + di, j2 = j + dj;
          if (i2 < 0 || i2 >= nx || j2 < 0 || j2 >= ny) continue;
          const int c2 = j2 * nx + i2;
          if (c2 < c) continue;
          t[{c2, c}] += spec.tau2 * KK.coeff(c2, c);
        }
      }
      add(t, c, c, w[c]);
    }
  }
  // Border: W X, X'W X + diag(r).
  if (p > 0) {
    Eigen::MatrixXd X(N, p);
    for (int c = 0; c < N; ++c) {
      X(c, 0) = 1.0;
      for (int k = 1; k < p; ++k) X(c, k) = u01(rng);
    }
    for (int k = 0; k < p; ++k) {
      for (int c = 0; c < N; ++c) add(t, N + k, c, w[c] * X(c, k));
      for (int l = 0; l <= k; ++l) {
        double s = 0.0;
        for (int c = 0; c < N; ++c) s += X(c, k) * w[c] * X(c, l);
        if (l == k) s += 0.5 + 1.5 * u01(rng);
        add(t, N + k, N + l, s);
      }
    }
  }
  return from_triplets(N + p, t);
}

std::vector<std::int32_t> identity_perm(int n) {
  std::vector<std::int32_t> perm(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) perm[k] = k;
  return perm;
}

std::vector<std::int32_t> random_perm(int n_field, int n_fixed, std::mt19937_64& rng) {
  std::vector<std::int32_t> perm = identity_perm(n_field + n_fixed);
  std::shuffle(perm.begin(), perm.begin() + n_field, rng);
  return perm;
}

std::vector<std::int32_t> amd_perm(const SymLower& A, int n_fixed) {
  const int nf = A.n - n_fixed;
  std::vector<Eigen::Triplet<double>> tr;
  for (int c = 0; c < nf; ++c) {
    for (int q = A.p[c]; q < A.p[c + 1]; ++q) {
      const int r = A.i[q];
      if (r >= nf) continue;
      tr.emplace_back(r, c, 1.0);
      if (r != c) tr.emplace_back(c, r, 1.0);
    }
  }
  Eigen::SparseMatrix<double> F(nf, nf);
  F.setFromTriplets(tr.begin(), tr.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P;
  Eigen::AMDOrdering<int> amd;
  amd(F, P);
  // As in Eigen's SimplicialCholesky, the permuted matrix is F(idx[a], idx[b]).
  std::vector<std::int32_t> perm = identity_perm(A.n);
  for (int k = 0; k < nf; ++k) perm[k] = P.indices()[k];
  return perm;
}

Symbolic symbolic_factor(const SymLower& A, const std::vector<std::int32_t>& perm) {
  Symbolic S = start_symbolic(A, perm);
  const int n = A.n;
  std::vector<std::vector<int>> pat(static_cast<std::size_t>(n));
  for (int c = 0; c < n; ++c) {
    for (int q = A.p[c]; q < A.p[c + 1]; ++q) {
      int a = S.iperm[A.i[q]], b = S.iperm[c];
      if (a < b) std::swap(a, b);
      if (a != b) pat[b].push_back(a);
    }
  }
  for (int j = 0; j < n; ++j) {
    auto& pj = pat[j];
    std::sort(pj.begin(), pj.end());
    pj.erase(std::unique(pj.begin(), pj.end()), pj.end());
    if (pj.empty()) continue;
    // pattern(j) \ {parent} goes into the parent's pattern (children merge).
    auto& pp = pat[pj.front()];
    pp.insert(pp.end(), pj.begin() + 1, pj.end());
  }
  finish_symbolic(S, pat, A);
  return S;
}

Symbolic dense_symbolic(const SymLower& A, const std::vector<std::int32_t>& perm) {
  Symbolic S = start_symbolic(A, perm);
  std::vector<std::vector<int>> pat(static_cast<std::size_t>(A.n));
  for (int j = 0; j < A.n; ++j) {
    for (int r = j + 1; r < A.n; ++r) pat[j].push_back(r);
  }
  finish_symbolic(S, pat, A);
  return S;
}

std::vector<double> fill_values(const Symbolic& S, const SymLower& A) {
  std::vector<double> V(S.value_count(), 0.0);
  for (int q = 0; q < A.nnz(); ++q) V[S.slot[q]] += A.x[q];
  return V;
}

Eigen::MatrixXd to_dense(const SymLower& A) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(A.n, A.n);
  for (int c = 0; c < A.n; ++c) {
    for (int q = A.p[c]; q < A.p[c + 1]; ++q) {
      M(A.i[q], c) = A.x[q];
      M(c, A.i[q]) = A.x[q];
    }
  }
  return M;
}

Eigen::MatrixXd permute(const Eigen::MatrixXd& M, const std::vector<std::int32_t>& perm) {
  const int n = static_cast<int>(perm.size());
  Eigen::MatrixXd B(n, n);
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a) B(a, b) = M(perm[a], perm[b]);
  return B;
}

Eigen::VectorXd permute(const Eigen::VectorXd& v, const std::vector<std::int32_t>& perm) {
  Eigen::VectorXd b(static_cast<Eigen::Index>(perm.size()));
  for (std::size_t a = 0; a < perm.size(); ++a) b(static_cast<Eigen::Index>(a)) = v(perm[a]);
  return b;
}

Eigen::MatrixXd dense_L(const Symbolic& S, const double* V) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Identity(S.n, S.n);
  for (int j = 0; j < S.n; ++j)
    for (int s = S.Lp[j]; s < S.Lp[j + 1]; ++s) L(S.Li[s], j) = V[S.n + s];
  return L;
}

Eigen::VectorXd dense_D(const Symbolic& S, const double* V) {
  Eigen::VectorXd d(S.n);
  for (int j = 0; j < S.n; ++j) d(j) = V[j];
  return d;
}

Eigen::MatrixXd dense_on_pattern(const Symbolic& S, const double* V) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(S.n, S.n);
  for (int j = 0; j < S.n; ++j) {
    M(j, j) = V[j];
    for (int s = S.Lp[j]; s < S.Lp[j + 1]; ++s) {
      M(S.Li[s], j) = V[S.n + s];
      M(j, S.Li[s]) = V[S.n + s];
    }
  }
  return M;
}

Eigen::MatrixXd pattern_mask(const Symbolic& S) {
  std::vector<double> ones(S.value_count(), 1.0);
  return dense_on_pattern(S, ones.data());
}

double rel_err(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const double scale = std::max(B.cwiseAbs().maxCoeff(), 1e-300);
  return (A - B).cwiseAbs().maxCoeff() / scale;
}

double rel_err_masked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& mask) {
  const Eigen::MatrixXd Bm = B.cwiseProduct(mask);
  const double scale = std::max(Bm.cwiseAbs().maxCoeff(), 1e-300);
  return (A - B).cwiseProduct(mask).cwiseAbs().maxCoeff() / scale;
}

}  // namespace sarrt_test
