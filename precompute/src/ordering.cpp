// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Q pattern + Laplacian entries, CHOLMOD orderings, symbolic factorization.
#include "sarrt_host/ordering.hpp"

#include <cholmod.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "sarrt_host/mission.hpp"

namespace sarrt_host {
namespace {

// 13-point stencil of K K (docs/model.md 3): offsets (di, dj) of the non-zeros of a row.
constexpr std::array<std::array<int, 2>, 13> kStencil = {{{0, 0},
                                                           {1, 0},
                                                           {-1, 0},
                                                           {0, 1},
                                                           {0, -1},
                                                           {2, 0},
                                                           {-2, 0},
                                                           {0, 2},
                                                           {0, -2},
                                                           {1, 1},
                                                           {1, -1},
                                                           {-1, 1},
                                                           {-1, -1}}};

// RAII for cholmod_common: every CHOLMOD object is freed on every path.
struct Cholmod {
  cholmod_common c;
  Cholmod() {
    cholmod_start(&c);
    c.print = 0;
    c.error_handler = nullptr;
  }
  ~Cholmod() { cholmod_finish(&c); }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
};

struct SparseDel {
  cholmod_common* c;
  void operator()(cholmod_sparse* a) const { cholmod_free_sparse(&a, c); }
};
struct FactorDel {
  cholmod_common* c;
  void operator()(cholmod_factor* f) const { cholmod_free_factor(&f, c); }
};
using SparsePtr = std::unique_ptr<cholmod_sparse, SparseDel>;
using FactorPtr = std::unique_ptr<cholmod_factor, FactorDel>;

// Lower-triangular pattern-only CHOLMOD matrix from column lists.
SparsePtr make_lower(Cholmod& cm, int n, const std::vector<std::int32_t>& colp,
                     const std::vector<std::int32_t>& rowi) {
  cholmod_sparse* a = cholmod_allocate_sparse(static_cast<size_t>(n), static_cast<size_t>(n),
                                              rowi.size(), /*sorted=*/1, /*packed=*/1,
                                              /*stype=*/-1, CHOLMOD_PATTERN, &cm.c);
  if (a == nullptr) throw Error("CHOLMOD: cannot allocate a matrix of dimension " + std::to_string(n));
  SparsePtr ptr(a, SparseDel{&cm.c});
  std::copy(colp.begin(), colp.end(), static_cast<int*>(a->p));
  std::copy(rowi.begin(), rowi.end(), static_cast<int*>(a->i));
  return ptr;
}

}  // namespace

QPattern build_q_pattern(int nx, int ny, double hx, double hy) {
  if (nx < 1 || ny < 1) throw Error("lattice: nx and ny must be >= 1");
  if (!(hx > 0.0) || !(hy > 0.0)) throw Error("lattice: cell size must be > 0");
  QPattern q;
  q.nx = nx;
  q.ny = ny;
  q.n_cells = nx * ny;
  const int n = q.n_cells;
  const double wx = 1.0 / (hx * hx), wy = 1.0 / (hy * hy);
  // Rows of the 5-point Laplacian as (column, value) lists, diagonal first.
  std::vector<std::array<std::pair<int, double>, 5>> lrow(static_cast<size_t>(n));
  std::vector<int> lcount(static_cast<size_t>(n), 0);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      auto& row = lrow[static_cast<size_t>(c)];
      int m = 1;
      double diag = 0.0;
      auto add = [&](int ii, int jj, double w) {
        if (ii < 0 || ii >= nx || jj < 0 || jj >= ny) return;
        row[static_cast<size_t>(m++)] = {jj * nx + ii, -w};
        diag += w;
      };
      add(i - 1, j, wx);
      add(i + 1, j, wx);
      add(i, j - 1, wy);
      add(i, j + 1, wy);
      row[0] = {c, diag};
      lcount[static_cast<size_t>(c)] = m;
    }
  }
  auto lval = [&](int r, int c) {
    const auto& row = lrow[static_cast<size_t>(r)];
    for (int k = 0; k < lcount[static_cast<size_t>(r)]; ++k)
      if (row[static_cast<size_t>(k)].first == c) return row[static_cast<size_t>(k)].second;
    return 0.0;
  };
  q.Qp.assign(static_cast<size_t>(n) + 1, 0);
  std::vector<int> rows;
  for (int c = 0; c < n; ++c) {
    const int i = c % nx, j = c / nx;
    rows.clear();
    for (const auto& o : kStencil) {
      const int ii = i + o[0], jj = j + o[1];
      if (ii < 0 || ii >= nx || jj < 0 || jj >= ny) continue;
      const int r = jj * nx + ii;
      if (r >= c) rows.push_back(r);
    }
    std::sort(rows.begin(), rows.end());
    for (int r : rows) {
      q.Qi.push_back(r);
      q.L1.push_back(lval(r, c));
      // (L L)(r, c) = sum_k L(r, k) L(k, c), k over the non-zeros of column c (L symmetric).
      double s = 0.0;
      const auto& colc = lrow[static_cast<size_t>(c)];
      for (int k = 0; k < lcount[static_cast<size_t>(c)]; ++k)
        s += lval(r, colc[static_cast<size_t>(k)].first) * colc[static_cast<size_t>(k)].second;
      q.L2.push_back(s);
    }
    q.Qp[static_cast<size_t>(c) + 1] = static_cast<std::int32_t>(q.Qi.size());
  }
  return q;
}

namespace {

// One CHOLMOD ordering of the field block, postordered (simplicial analysis).
FieldOrdering cholmod_order(const QPattern& q, int ordering, const char* method, const char* variant) {
  Cholmod cm;
  cm.c.nmethods = 1;
  cm.c.method[0].ordering = ordering;
  cm.c.postorder = 1;
  cm.c.supernodal = CHOLMOD_SIMPLICIAL;
  SparsePtr a = make_lower(cm, q.n_cells, q.Qp, q.Qi);
  FactorPtr f(cholmod_analyze(a.get(), &cm.c), FactorDel{&cm.c});
  if (!f || cm.c.status != CHOLMOD_OK || f->Perm == nullptr || f->ColCount == nullptr)
    throw Error(std::string("ordering: CHOLMOD analyze with ") + variant + " failed (status " +
                std::to_string(cm.c.status) + ")");
  FieldOrdering out;
  out.method = method;
  out.variant = variant;
  const int* perm = static_cast<const int*>(f->Perm);
  const int* cc = static_cast<const int*>(f->ColCount);
  out.perm.assign(perm, perm + q.n_cells);
  long nnz = 0;
  for (int j = 0; j < q.n_cells; ++j) nnz += cc[j] - 1;
  out.nnz_l_field = nnz;
  return out;
}

}  // namespace

FieldOrdering order_field(const QPattern& q, const std::string& method) {
  if (method == "amd") return cholmod_order(q, CHOLMOD_AMD, "amd", "CHOLMOD_AMD");
  if (method == "metis") {
    // Both are METIS nested dissection; NESDIS (CHOLMOD's recursive METIS
    // bisection + CCOLAMD on the separators) usually fills less on lattices.
    FieldOrdering nd = cholmod_order(q, CHOLMOD_METIS, "metis", "CHOLMOD_METIS");
    FieldOrdering nes = cholmod_order(q, CHOLMOD_NESDIS, "metis", "CHOLMOD_NESDIS");
    return nes.nnz_l_field <= nd.nnz_l_field ? nes : nd;
  }
  throw Error("ordering: unknown method '" + method + "' (amd, metis)");
}

Symbolic symbolic_factor(const QPattern& q, int p, const std::vector<std::int32_t>& field_perm) {
  const int N = q.n_cells;
  const int n = N + p;
  if (p < 0) throw Error("symbolic: negative number of fixed effects");
  if (static_cast<int>(field_perm.size()) != N) throw Error("symbolic: field permutation has wrong length");
  Symbolic s;
  s.perm.assign(static_cast<size_t>(n), -1);
  s.iperm.assign(static_cast<size_t>(n), -1);
  for (int k = 0; k < N; ++k) {
    const int c = field_perm[static_cast<size_t>(k)];
    if (c < 0 || c >= N || s.iperm[static_cast<size_t>(c)] != -1)
      throw Error("symbolic: field ordering is not a permutation");
    s.perm[static_cast<size_t>(k)] = c;
    s.iperm[static_cast<size_t>(c)] = k;
  }
  for (int k = N; k < n; ++k) s.perm[static_cast<size_t>(k)] = s.iperm[static_cast<size_t>(k)] = k;

  // Symmetric adjacency of the field block (both triangles) for row access.
  std::vector<std::vector<int>> adj(static_cast<size_t>(N));
  for (int c = 0; c < N; ++c)
    for (int e = q.Qp[static_cast<size_t>(c)]; e < q.Qp[static_cast<size_t>(c) + 1]; ++e) {
      const int r = q.Qi[static_cast<size_t>(e)];
      if (r == c) continue;
      adj[static_cast<size_t>(c)].push_back(r);
      adj[static_cast<size_t>(r)].push_back(c);
    }
  // Columns i < k with P~(k, i) != 0, for pivot row k.
  std::vector<int> rowk;
  auto row_entries = [&](int k) {
    rowk.clear();
    if (k < N) {
      for (int c2 : adj[static_cast<size_t>(s.perm[static_cast<size_t>(k)])]) {
        const int i = s.iperm[static_cast<size_t>(c2)];
        if (i < k) rowk.push_back(i);
      }
    } else {
      for (int i = 0; i < k; ++i) rowk.push_back(i);  // dense border and fixed block
    }
  };

  // Elimination tree (Liu's algorithm with path compression).
  s.parent.assign(static_cast<size_t>(n), -1);
  std::vector<int> ancestor(static_cast<size_t>(n), -1);
  for (int k = 0; k < n; ++k) {
    row_entries(k);
    for (int i : rowk) {
      while (i != -1 && i < k) {
        const int next = ancestor[static_cast<size_t>(i)];
        ancestor[static_cast<size_t>(i)] = k;
        if (next == -1) s.parent[static_cast<size_t>(i)] = k;
        i = next;
      }
    }
  }
  // Row patterns by row subtrees: row k of L = union of etree paths from
  // each i in row k of P~ up to k. Visiting rows in order gives sorted columns.
  std::vector<int> mark(static_cast<size_t>(n), -1);
  std::vector<std::vector<int>> rowpat(static_cast<size_t>(n));
  std::vector<std::int32_t> count(static_cast<size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    row_entries(k);
    mark[static_cast<size_t>(k)] = k;
    auto& rp = rowpat[static_cast<size_t>(k)];
    for (int i : rowk) {
      for (;; i = s.parent[static_cast<size_t>(i)]) {
        if (i < 0 || i > k) throw Error("symbolic: inconsistent elimination tree");
        if (mark[static_cast<size_t>(i)] == k) break;
        mark[static_cast<size_t>(i)] = k;
        rp.push_back(i);
        ++count[static_cast<size_t>(i)];
      }
    }
  }
  s.Lp.assign(static_cast<size_t>(n) + 1, 0);
  for (int j = 0; j < n; ++j) s.Lp[static_cast<size_t>(j) + 1] = s.Lp[static_cast<size_t>(j)] + count[static_cast<size_t>(j)];
  s.nnz_l = s.Lp[static_cast<size_t>(n)];
  s.Li.assign(static_cast<size_t>(s.nnz_l), 0);
  std::vector<std::int32_t> next(s.Lp.begin(), s.Lp.end() - 1);
  for (int k = 0; k < n; ++k)
    for (int i : rowpat[static_cast<size_t>(k)]) s.Li[static_cast<size_t>(next[static_cast<size_t>(i)]++)] = k;
  s.flops = 0.0;
  for (int j = 0; j < n; ++j) {
    const double cj = count[static_cast<size_t>(j)];
    s.flops += cj * (cj + 2.0);
  }

  // Cross-check the column counts with CHOLMOD's symbolic analysis of the
  // full P under the same permutation (given, no postorder).
  std::vector<std::int32_t> pp(static_cast<size_t>(n) + 1, 0), pi;
  for (int c = 0; c < N; ++c) {
    for (int e = q.Qp[static_cast<size_t>(c)]; e < q.Qp[static_cast<size_t>(c) + 1]; ++e)
      pi.push_back(q.Qi[static_cast<size_t>(e)]);
    for (int k = 0; k < p; ++k) pi.push_back(N + k);
    pp[static_cast<size_t>(c) + 1] = static_cast<std::int32_t>(pi.size());
  }
  for (int l = 0; l < p; ++l) {
    for (int k = l; k < p; ++k) pi.push_back(N + k);
    pp[static_cast<size_t>(N + l) + 1] = static_cast<std::int32_t>(pi.size());
  }
  Cholmod cm;
  cm.c.nmethods = 1;
  cm.c.method[0].ordering = CHOLMOD_GIVEN;
  cm.c.postorder = 0;
  cm.c.supernodal = CHOLMOD_SIMPLICIAL;
  SparsePtr a = make_lower(cm, n, pp, pi);
  std::vector<int> uperm(s.perm.begin(), s.perm.end());
  FactorPtr f(cholmod_analyze_p(a.get(), uperm.data(), nullptr, 0, &cm.c), FactorDel{&cm.c});
  if (!f || cm.c.status != CHOLMOD_OK)
    throw Error("symbolic: CHOLMOD analyze_p failed (status " + std::to_string(cm.c.status) + ")");
  const int* fperm = static_cast<const int*>(f->Perm);
  const int* cc = static_cast<const int*>(f->ColCount);
  for (int j = 0; j < n; ++j) {
    if (fperm[j] != s.perm[static_cast<size_t>(j)])
      throw Error("symbolic: CHOLMOD changed the given permutation at pivot " + std::to_string(j));
    if (cc[j] - 1 != count[static_cast<size_t>(j)])
      throw Error("symbolic: column count of pivot " + std::to_string(j) + " differs from CHOLMOD (" +
                  std::to_string(count[static_cast<size_t>(j)]) + " vs " + std::to_string(cc[j] - 1) + ")");
  }
  return s;
}

std::int32_t slot_of(const Symbolic& s, std::int32_t r, std::int32_t c) {
  const std::int32_t n = static_cast<std::int32_t>(s.perm.size());
  if (r < 0 || c < 0 || r >= n || c >= n) throw Error("slot: latent index out of range");
  const std::int32_t pr = s.iperm[static_cast<size_t>(r)], pc = s.iperm[static_cast<size_t>(c)];
  if (pr == pc) return pr;
  const std::int32_t col = std::min(pr, pc), row = std::max(pr, pc);
  const auto b = s.Li.begin() + s.Lp[static_cast<size_t>(col)];
  const auto e = s.Li.begin() + s.Lp[static_cast<size_t>(col) + 1];
  const auto it = std::lower_bound(b, e, row);
  if (it == e || *it != row)
    throw Error("slot: entry (" + std::to_string(r) + ", " + std::to_string(c) + ") not in the pattern of L");
  return n + static_cast<std::int32_t>(it - s.Li.begin());
}

}  // namespace sarrt_host
