// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// ldl.cpp: numeric LDL' on a precomputed pattern, solves, log-determinant
// and the selected inverse (Takahashi). Storage and contracts: ldl.hpp.
#include "sarrt/ldl.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "ldl_internal.hpp"

namespace sarrt {
namespace {

using std::int32_t;

constexpr double kMaxFinite = std::numeric_limits<double>::max();

// Supernodes, found from the pattern in O(1) per column: columns j and j + 1
// are in one supernode when the parent of j is j + 1 and column j has one
// row more than column j + 1; closure of the pattern (ldl.hpp) then makes
// the rows of column j exactly {j + 1} and the rows of column j + 1. So the
// columns k0..k1 of a supernode share their rows from any row r > k1 - 1
// on, stored contiguously in each column.
inline bool joins_next(const int32_t* Lp, const std::uint16_t* Li, int32_t n, int32_t j) noexcept {
  return j + 1 < n && Lp[j + 1] > Lp[j] && Li[Lp[j]] == j + 1 && Lp[j + 1] - Lp[j] == Lp[j + 2] - Lp[j + 1] + 1;
}

constexpr int32_t kChunk = 64;  // rows per pass of the panel update (the accumulator lives on the stack)

// Up to four columns of a panel from row u0 on: e[c][u] = L(row u0 + u, k_c)
// and t[c] = L(j, k_c) d_k.
struct Group {
  const double* e[4];
  double t[4];
};

// On the first pass (u0 == 1) also d -= t_c a_c, c ascending.
inline Group group_at(const LdlPattern& pat, const LdlValues& V, const double* D, int32_t k, int32_t count,
                      int32_t kl, int32_t base, int32_t u0, double& d) noexcept {
  Group g{};
  for (int32_t c = 0; c < count; ++c) {
    const double* const col = ldl_column(V, pat, k + c) + (base + (kl - k - c));
    const double a = col[0];
    g.t[c] = a * D[k + c];
    g.e[c] = col + u0;
    if (u0 == 1) d -= g.t[c] * a;
  }
  return g;
}

// The sum of one group at row u, in the fixed order of its width.
inline double head_value(const Group& g, int32_t width, int32_t u) noexcept {
  switch (width) {
    case 1: return g.t[0] * g.e[0][u];
    case 2: return g.t[0] * g.e[0][u] + g.t[1] * g.e[1][u];
    default: return (g.t[0] * g.e[0][u] + g.t[1] * g.e[1][u]) + g.t[2] * g.e[2][u];
  }
}
inline double group_value(const Group& g, int32_t u) noexcept {
  return (g.t[0] * g.e[0][u] + g.t[1] * g.e[1][u]) + (g.t[2] * g.e[2][u] + g.t[3] * g.e[3][u]);
}

// Applies the columns k0..kl (all < j, one supernode) to column j, where
// slot s of column kl holds L(j, kl): column k holds the same rows from row j
// on, from offset (s - Lp[kl]) + (kl - k) of the column. With a_k = L(j,k)
// and t_k = a_k d_k: d_j -= t_k a_k (k ascending), and for each row i after
// j: x_i -= sum_k t_k L(i,k). The sum over k is taken in a fixed order: the
// first (w mod 4) columns, then groups of four ((t0 l0 + t1 l1) + (t2 l2 +
// t3 l3)), added left to right; one scatter per row and panel instead of
// one per row and column. The order depends on the pattern alone; the
// per-row loops have no dependence between rows (the compiler may vectorize
// them: with -ffp-contract=off and no reassociation that changes no bit).
inline double panel_update(const LdlPattern& pat, const LdlValues& V, const double* D, int32_t k0, int32_t kl,
                           int32_t s, double* x, double d) noexcept {
  const int32_t* const Lp = pat.Lp;
  const int32_t m = Lp[kl + 1] - s;  // rows from j on
  const int32_t base = s - Lp[kl];
  const std::uint16_t* const rows = pat.Li + s;
  const int32_t w = kl - k0 + 1;
  if (m == 1) {  // row j only
    for (int32_t k = k0; k <= kl; ++k) {
      const double a = ldl_column(V, pat, k)[base + (kl - k)];
      const double t = a * D[k];
      d -= t * a;
    }
    return d;
  }
  const int32_t hw = w & 3;       // head columns k0 .. k0 + hw - 1
  const int32_t ng = w >> 2;      // then ng groups of four
  double acc[kChunk];
  for (int32_t u0 = 1; u0 < m; u0 += kChunk) {
    const int32_t len = m - u0 < kChunk ? m - u0 : kChunk;
    const std::uint16_t* const r = rows + u0;
    int32_t g = 0;  // groups done
    if (hw > 0) {
      const Group h = group_at(pat, V, D, k0, hw, kl, base, u0, d);
      if (ng == 0) {
        for (int32_t u = 0; u < len; ++u) x[r[u]] -= head_value(h, hw, u);
        continue;
      }
      for (int32_t u = 0; u < len; ++u) acc[u] = head_value(h, hw, u);
    } else {
      const Group f = group_at(pat, V, D, k0, 4, kl, base, u0, d);
      if (ng == 1) {
        for (int32_t u = 0; u < len; ++u) x[r[u]] -= group_value(f, u);
        continue;
      }
      for (int32_t u = 0; u < len; ++u) acc[u] = group_value(f, u);
      g = 1;
    }
    for (; g + 2 < ng; g += 2) {  // two groups per pass over acc
      const Group q = group_at(pat, V, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
      const Group q2 = group_at(pat, V, D, k0 + hw + 4 * g + 4, 4, kl, base, u0, d);
      for (int32_t u = 0; u < len; ++u) acc[u] += group_value(q, u) + group_value(q2, u);
    }
    for (; g + 1 < ng; ++g) {
      const Group q = group_at(pat, V, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
      for (int32_t u = 0; u < len; ++u) acc[u] += group_value(q, u);
    }
    const Group q = group_at(pat, V, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
    for (int32_t u = 0; u < len; ++u) x[r[u]] -= acc[u] + group_value(q, u);
  }
  return d;
}

}  // namespace

bool ldl_values_valid(const LdlPattern& pat, const LdlValues& V) noexcept {
  const int32_t n = pat.n;
  const int32_t total = n + pat.Lp[n];
  if (V.seg[0] == nullptr || V.cut < n || V.cut > total) return false;
  if (V.cut == total) return true;
  if (V.seg[1] == nullptr) return false;
  int32_t lo = 0, hi = n;  // find the first j with n + Lp[j] >= cut
  while (lo < hi) {
    const int32_t mid = lo + (hi - lo) / 2;
    if (n + pat.Lp[mid] < V.cut) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return n + pat.Lp[lo] == V.cut;
}

// Left-looking by columns, supernodal on the source side: column j is A(:,j)
// minus the contributions of the supernodes with a column k, L(j,k) != 0.
// These are (a) the earlier columns of j's own supernode and (b) whole
// earlier supernodes, found without searching: a finished supernode (named
// by its last column k1) keeps the slot in column k1 of its first row not yet
// reached (next_slot[k1]) and sits in the singly linked list of that row
// (head[r] / link[k1]); after updating column j it moves to the list of its
// next row. head[k1] is free once column k1 is done and keeps the first
// column of the supernode. Closure of the pattern guarantees that the rows
// reached lie in the pattern of column j, so x is non-zero only there.
Status ldl_factor(const LdlPattern& pat, const LdlValues& V, const LdlWork& work, double min_pivot,
                  int32_t* failed_col) noexcept {
  if (failed_col != nullptr) *failed_col = -1;
  const int32_t n = pat.n;
  if (n < 0) return Status::kInvalidArgument;
  if (n == 0) return Status::kOk;
  if (pat.Lp == nullptr || work.x == nullptr || work.iw == nullptr || (pat.Li == nullptr && pat.Lp[n] > 0) ||
      !ldl_values_valid(pat, V)) {
    return Status::kInvalidArgument;
  }
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  double* const D = V.seg[0];
  double* const x = work.x;
  int32_t* const next_slot = work.iw;
  int32_t* const head = work.iw + n;
  int32_t* const link = work.iw + 2 * static_cast<std::int64_t>(n);
  for (int32_t i = 0; i < n; ++i) head[i] = -1;

  int32_t j0 = 0;  // first column of the current supernode
  for (int32_t j = 0; j < n; ++j) {
    const int32_t p0 = Lp[j];
    const int32_t p1 = Lp[j + 1];
    double* const lj = ldl_column(V, pat, j);
    for (int32_t s = p0; s < p1; ++s) x[Li[s]] = lj[s - p0];
    double d = D[j];
    if (j > j0) d = panel_update(pat, V, D, j0, j - 1, Lp[j - 1], x, d);
    int32_t k1 = head[j];
    while (k1 >= 0) {
      const int32_t k_next = link[k1];
      const int32_t s = next_slot[k1];  // Li[s] == j
      d = panel_update(pat, V, D, head[k1], k1, s, x, d);
      if (s + 1 < Lp[k1 + 1]) {
        const int32_t r = Li[s + 1];
        next_slot[k1] = s + 1;
        link[k1] = head[r];
        head[r] = k1;
      }
      k1 = k_next;
    }
    // Also rejects NaN and +-Inf (NaN anywhere in the input reaches a pivot).
    if (!(d > min_pivot) || !(d <= kMaxFinite)) {
      for (int32_t s = p0; s < p1; ++s) x[Li[s]] = 0.0;
      if (failed_col != nullptr) *failed_col = j;
      return Status::kNotPositiveDefinite;
    }
    D[j] = d;
    const double inv_d = 1.0 / d;
    for (int32_t s = p0; s < p1; ++s) {
      const int32_t i = Li[s];
      lj[s - p0] = x[i] * inv_d;
      x[i] = 0.0;
    }
    if (!joins_next(Lp, Li, n, j)) {  // j ends its supernode j0..j
      head[j] = j0;
      if (p0 < p1) {
        const int32_t r = Li[p0];
        next_slot[j] = p0;
        link[j] = head[r];
        head[r] = j;
      }
      j0 = j + 1;
    }
  }
  return Status::kOk;
}

void ldl_lsolve(const LdlPattern& pat, const LdlValues& V, double* b) noexcept {
  const int32_t n = pat.n;
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  for (int32_t j = 0; j < n; ++j) {
    const double bj = b[j];
    const double* const lj = ldl_column(V, pat, j);
    const std::uint16_t* const r = Li + Lp[j];
    const int32_t m = Lp[j + 1] - Lp[j];
    for (int32_t u = 0; u < m; ++u) b[r[u]] -= lj[u] * bj;
  }
}

void ldl_ltsolve(const LdlPattern& pat, const LdlValues& V, double* b) noexcept {
  const int32_t n = pat.n;
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  for (int32_t j = n - 1; j >= 0; --j) {
    double bj = b[j];
    const double* const lj = ldl_column(V, pat, j);
    const std::uint16_t* const r = Li + Lp[j];
    const int32_t m = Lp[j + 1] - Lp[j];
    for (int32_t u = 0; u < m; ++u) bj -= lj[u] * b[r[u]];
    b[j] = bj;
  }
}

void ldl_solve(const LdlPattern& pat, const LdlValues& V, double* b) noexcept {
  ldl_lsolve(pat, V, b);
  for (int32_t j = 0; j < pat.n; ++j) b[j] /= V.seg[0][j];
  ldl_ltsolve(pat, V, b);
}

double ldl_logdet(const LdlPattern& pat, const LdlValues& V) noexcept {
  double s = 0.0;
  for (int32_t j = 0; j < pat.n; ++j) s += std::log(V.seg[0][j]);
  return s;
}

namespace {

// Index maps of the selected inverse: for a chain of supernode columns
// k, k+1, .. at positions s, s+1, .. of column j, at(v) is the offset in
// column k of the row at position s + 1 + v of column j; in column k + c it
// is at(v) - c. Direct: column k holds exactly the rows of column j past s.
struct Direct {
  int32_t operator()(int32_t v) const noexcept { return v; }
};
struct Indirect {
  const int32_t* off;
  int32_t operator()(int32_t v) const noexcept { return off[v]; }
};
// at(v0 + u) - c: the rows from v0 on, in column k + c.
template <class Map>
struct Shifted {
  Map at;
  int32_t v0, c;
  int32_t operator()(int32_t u) const noexcept { return at(v0 + u) - c; }
};

// sum_t a_t l_t over G <= 4 terms in a fixed order: pairs, then the pairs' sums.
template <int G>
inline double dot(const double* a, const double* l) noexcept {
  if (G == 1) return a[0] * l[0];
  if (G == 2) return a[0] * l[0] + a[1] * l[1];
  if (G == 3) return (a[0] * l[0] + a[1] * l[1]) + a[2] * l[2];
  return (a[0] * l[0] + a[1] * l[1]) + (a[2] * l[2] + a[3] * l[3]);
}

// The rows v in [v0, rest) past a group of G columns (takahashi_group):
// z_v += sum_t S(v,kt) l_t and zt_t += sum_v S(v,kt) l_v, the latter in two
// partial sums (even and odd rows from v0, added at the end) so that
// consecutive rows do not wait on each other's additions.
template <int G, class Map>
inline void group_rows(const double* const* col, const double* l, double* zt, Map at, int32_t c, int32_t v0,
                       int32_t rest, const std::uint16_t* rows, double* z, const double* x) noexcept {
  double za[G], zb[G];
  for (int32_t t = 0; t < G; ++t) za[t] = zb[t] = 0.0;
  int32_t v = v0;
  for (; v + 2 <= rest; v += 2) {
    const int32_t o0 = at(v) - c, o1 = at(v + 1) - c;
    const double x0 = x[rows[v]], x1 = x[rows[v + 1]];
    double a[G], b[G];
    for (int32_t t = 0; t < G; ++t) {
      a[t] = col[t][o0 - t];
      b[t] = col[t][o1 - t];
      za[t] += a[t] * x0;
      zb[t] += b[t] * x1;
    }
    z[v] += dot<G>(a, l);
    z[v + 1] += dot<G>(b, l);
  }
  if (v < rest) {
    const int32_t o0 = at(v) - c;
    const double x0 = x[rows[v]];
    double a[G];
    for (int32_t t = 0; t < G; ++t) {
      a[t] = col[t][o0 - t];
      za[t] += a[t] * x0;
    }
    z[v] += dot<G>(a, l);
  }
  for (int32_t t = 0; t < G; ++t) zt[t] += za[t] + zb[t];
}

// Takahashi updates from g (1..4) consecutive chain columns kt = k + c + t
// (already inverted; positions s + c + t of column j) to column j, with
// l = L(:,j) dense in x, z at the slots of column j (z[v] is the slot of
// position s + 1 + v, so column kt's own z is z[c + t - 1]) and `rest` rows
// of column j past s:
//   z_i  += sum_t S(i,kt) l_kt   for the rows i past the group (one load
//           and store of z_i per group, the sum over t in a fixed order),
//   z_kt += S(kt,kt) l_kt + sum_{i past kt} S(i,kt) l_i,
// the triangle inside the group done first, rows in ascending order. For
// g = 1 the sum z_kt is split in four partial sums (latency).
template <class Map>
inline void takahashi_group(const LdlPattern& pat, const LdlValues& V, const double* D, Map at, int32_t k,
                            int32_t c, int32_t g, int32_t rest, const std::uint16_t* rows, double* z,
                            const double* x) noexcept {
  const double* col[4];
  double l[4], zt[4];
  for (int32_t t = 0; t < g; ++t) {
    col[t] = ldl_column(V, pat, k + c + t);
    l[t] = x[k + c + t];
    zt[t] = D[k + c + t] * l[t];
  }
  // Triangle: rows k + c + t2 (v = c + t2 - 1) of the columns t < t2.
  for (int32_t t2 = 1; t2 < g; ++t2) {
    const int32_t v = c + t2 - 1;
    for (int32_t t = 0; t < t2; ++t) {
      const double a = col[t][at(v) - c - t];
      zt[t] += a * l[t2];
      z[v] += a * l[t];
    }
  }
  const int32_t v0 = c + g - 1;  // rows past the group: v in [v0, rest)
  if (g == 1) {
    const Shifted<Map> at1{at, v0, c};
    z[c - 1] += zt[0] + ldl_detail::takahashi_cols(col[0], at1, rows + v0, z + v0, rest - v0, l[0], x);
    return;
  }
  switch (g) {
    case 2: group_rows<2>(col, l, zt, at, c, v0, rest, rows, z, x); break;
    case 3: group_rows<3>(col, l, zt, at, c, v0, rest, rows, z, x); break;
    default: group_rows<4>(col, l, zt, at, c, v0, rest, rows, z, x); break;
  }
  for (int32_t t = 0; t < g; ++t) z[c + t - 1] += zt[t];
}

}  // namespace

// Takahashi: with P the pattern of column j and l = L(P,j),
//   S(P,j) = -S(P,P) l,   S(j,j) = 1/d_j - l' S(P,j).
// S(P,P) lies in the columns k in P (> j, already done): for k in P and
// i in P with i > k, S(i,k) is in column k (P is a clique of the filled
// graph), so one pass over those entries of column k gives both S(i,k) l_k
// (to row i) and S(i,k) l_i (to row k). The slots of column j accumulate
// z = S(P,P) l and then receive S(P,j) = -z; l is kept dense in x.
// The columns of P are taken in chains k, k+1, .. of consecutive rows of P
// that are consecutive columns of one supernode (column k = {k+1} + column
// k+1), four columns per pass over the rows past them. The rows of P inside
// column k: if column k has exactly the rows of P past k, directly;
// otherwise by one branch-free pass over column k that records their
// offsets (mark[] flags the rows of P), reused along the chain (row offsets
// in column k+c are those in column k minus c).
void ldl_selinv(const LdlPattern& pat, const LdlValues& V, const LdlWork& work) noexcept {
  const int32_t n = pat.n;
  if (n <= 0) return;
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  double* const D = V.seg[0];
  double* const x = work.x;
  int32_t* const mark = work.iw;      // [n] 1 at the rows of column j
  int32_t* const off = work.iw + n;   // [n] their offsets inside a column k
  for (int32_t i = 0; i < n; ++i) mark[i] = 0;
  for (int32_t j = n - 1; j >= 0; --j) {
    const int32_t p0 = Lp[j];
    const int32_t p1 = Lp[j + 1];
    double* const lj = ldl_column(V, pat, j);  // lj[s - p0] is slot n + s
    ldl_detail::selinv_open_column(Li, p0, p1, lj, x, mark);
    int32_t s = p0;
    while (s < p1) {
      const int32_t k = Li[s];
      const int32_t rest = p1 - (s + 1);
      int32_t chain = 1;  // columns k .. k + chain - 1 at positions s .. s + chain - 1
      while (s + chain < p1 && Li[s + chain] == k + chain && joins_next(Lp, Li, n, k + chain - 1)) ++chain;
      const std::uint16_t* const rows = Li + s + 1;
      double* const z = lj + (s - p0) + 1;
      const int32_t q0 = Lp[k];
      const int32_t len = Lp[k + 1] - q0;
      if (len == rest) {
        for (int32_t c = 0; c < chain; c += 4) {
          const int32_t g = chain - c < 4 ? chain - c : 4;
          takahashi_group(pat, V, D, Direct{}, k, c, g, rest, rows, z, x);
        }
      } else {
        ldl_detail::record_offsets(Li, q0, len, mark, off);
        for (int32_t c = 0; c < chain; c += 4) {
          const int32_t g = chain - c < 4 ? chain - c : 4;
          takahashi_group(pat, V, D, Indirect{off}, k, c, g, rest, rows, z, x);
        }
      }
      s += chain;
    }
    D[j] = ldl_detail::selinv_close_column(Li, p0, p1, lj, x, mark, D[j]);
  }
}

}  // namespace sarrt
