// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// ldl.cpp: numeric LDL' on a precomputed pattern, solves, log-determinant
// and the selected inverse (Takahashi). Storage and contracts: ldl.hpp.
#include "sarrt/ldl.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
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

// The first slot of column k of L (ldl_column) with the segment split
// precomputed once per factorization.
struct ColMap {
  double* b0;          // seg[0] + n
  double* b1;          // seg[1]
  int32_t cut_l;       // cut - n: columns with Lp[k] < cut_l are in seg[0]
  const int32_t* Lp;
  ColMap(const LdlPattern& pat, const LdlValues& V) noexcept
      : b0(V.seg[0] + pat.n), b1(V.seg[1]), cut_l(V.cut - pat.n), Lp(pat.Lp) {}
  double* operator()(int32_t k) const noexcept {
    const int32_t p = Lp[k];
    return p < cut_l ? b0 + p : b1 + (p - cut_l);
  }
};

// Up to four columns of a panel from row u0 on: e[c][u] = L(row u0 + u, k_c)
// and t[c] = L(j, k_c) d_k.
struct Group {
  const double* e[4];
  double t[4];
};

// On the first pass (u0 == 1) also d -= t_c a_c, c ascending.
inline Group group_at(const ColMap& cm, const double* D, int32_t k, int32_t count, int32_t kl, int32_t base,
                      int32_t u0, double& d) noexcept {
  Group g{};
  for (int32_t c = 0; c < count; ++c) {
    const double* const col = cm(k + c) + (base + (kl - k - c));
    const double a = col[0];
    g.t[c] = a * D[k + c];
    g.e[c] = col + u0;
    if (u0 == 1) d -= g.t[c] * a;
  }
  return g;
}

// The sum of one group at row u, in the fixed order of its width (HW
// head columns, or four: group_value).
template <int HW>
inline double head_value_t(const Group& g, int32_t u) noexcept {
  if (HW == 1) return g.t[0] * g.e[0][u];
  if (HW == 2) return g.t[0] * g.e[0][u] + g.t[1] * g.e[1][u];
  return (g.t[0] * g.e[0][u] + g.t[1] * g.e[1][u]) + g.t[2] * g.e[2][u];
}
// The head rows of one pass: scattered into x (no groups follow) or
// written to acc.
template <int HW>
inline void head_rows(const Group& h, const std::uint16_t* r, int32_t len, bool scatter, double* x,
                      double* acc) noexcept {
  if (scatter) {
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
    for (int32_t u = 0; u < len; ++u) x[r[u]] -= head_value_t<HW>(h, u);
  } else {
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
    for (int32_t u = 0; u < len; ++u) acc[u] = head_value_t<HW>(h, u);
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
// panel_update for a panel of HW < 4 columns (no groups of four): the same
// operations as panel_wide's head path, without its setup (most panels of a
// sparse factor are one column wide).
template <int HW>
inline double panel_narrow(const ColMap& cm, const double* D, int32_t k0, int32_t base, const std::uint16_t* rows,
                           int32_t m, double* x, double d) noexcept {
  Group h{};
  for (int32_t c = 0; c < HW; ++c) {
    const double* const col = cm(k0 + c) + (base + (HW - 1 - c));
    const double a = col[0];
    h.t[c] = a * D[k0 + c];
    h.e[c] = col + 1;
    d -= h.t[c] * a;
  }
  const std::uint16_t* const r = rows + 1;
  const int32_t len = m - 1;
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
  for (int32_t u = 0; u < len; ++u) x[r[u]] -= head_value_t<HW>(h, u);
  return d;
}

__attribute__((noinline)) double panel_wide(const LdlPattern& pat, const ColMap& cm, const double* D, int32_t k0,
                                            int32_t kl, int32_t s, double* x, double d) noexcept;

__attribute__((always_inline)) inline double panel_update(const LdlPattern& pat, const ColMap& cm, const double* D, int32_t k0, int32_t kl,
                           int32_t s, double* x, double d) noexcept {
  const int32_t* const Lp = pat.Lp;
  const int32_t m = Lp[kl + 1] - s;  // rows from j on
  const int32_t base = s - Lp[kl];
  const int32_t w = kl - k0 + 1;
  if (m == 1) {  // row j only
    for (int32_t k = k0; k <= kl; ++k) {
      const double a = cm(k)[base + (kl - k)];
      const double t = a * D[k];
      d -= t * a;
    }
    return d;
  }
  switch (w) {
    case 1: return panel_narrow<1>(cm, D, k0, base, pat.Li + s, m, x, d);
    case 2: return panel_narrow<2>(cm, D, k0, base, pat.Li + s, m, x, d);
    case 3: return panel_narrow<3>(cm, D, k0, base, pat.Li + s, m, x, d);
    default: return panel_wide(pat, cm, D, k0, kl, s, x, d);
  }
}

// panel_update for panels of four or more columns (m > 1).
double panel_wide(const LdlPattern& pat, const ColMap& cm, const double* D, int32_t k0, int32_t kl, int32_t s,
                  double* x, double d) noexcept {
  const int32_t* const Lp = pat.Lp;
  const int32_t m = Lp[kl + 1] - s;  // rows from j on
  const int32_t base = s - Lp[kl];
  const std::uint16_t* const rows = pat.Li + s;
  const int32_t w = kl - k0 + 1;
  const int32_t hw = w & 3;       // head columns k0 .. k0 + hw - 1
  const int32_t ng = w >> 2;      // then ng groups of four
  double acc[kChunk];
  for (int32_t u0 = 1; u0 < m; u0 += kChunk) {
    const int32_t len = m - u0 < kChunk ? m - u0 : kChunk;
    const std::uint16_t* const r = rows + u0;
    int32_t g = 0;  // groups done
    if (hw > 0) {
      const Group h = group_at(cm, D, k0, hw, kl, base, u0, d);
      switch (hw) {
        case 1: head_rows<1>(h, r, len, ng == 0, x, acc); break;
        case 2: head_rows<2>(h, r, len, ng == 0, x, acc); break;
        default: head_rows<3>(h, r, len, ng == 0, x, acc); break;
      }
      if (ng == 0) continue;
    } else {
      const Group f = group_at(cm, D, k0, 4, kl, base, u0, d);
      if (ng == 1) {
        for (int32_t u = 0; u < len; ++u) acc[u] = group_value(f, u);  // vectorizable: no scatter
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
        for (int32_t u = 0; u < len; ++u) x[r[u]] -= acc[u];
        continue;
      }
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
      for (int32_t u = 0; u < len; ++u) acc[u] = group_value(f, u);
      g = 1;
    }
    for (; g + 2 < ng; g += 2) {  // two groups per pass over acc
      const Group q = group_at(cm, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
      const Group q2 = group_at(cm, D, k0 + hw + 4 * g + 4, 4, kl, base, u0, d);
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
      for (int32_t u = 0; u < len; ++u) acc[u] += group_value(q, u) + group_value(q2, u);
    }
    for (; g + 1 < ng; ++g) {
      const Group q = group_at(cm, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
      for (int32_t u = 0; u < len; ++u) acc[u] += group_value(q, u);
    }
    const Group q = group_at(cm, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
    // x_i -= acc + last group, as two loops (the sum first, vectorizable;
    // then the scatter): the same two operations per row.
    for (int32_t u = 0; u < len; ++u) acc[u] += group_value(q, u);
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
    for (int32_t u = 0; u < len; ++u) x[r[u]] -= acc[u];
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
  const ColMap cm(pat, V);

  int32_t j0 = 0;  // first column of the current supernode
  for (int32_t j = 0; j < n; ++j) {
    const int32_t p0 = Lp[j];
    const int32_t p1 = Lp[j + 1];
    double* const lj = ldl_column(V, pat, j);
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
    for (int32_t s = p0; s < p1; ++s) x[Li[s]] = lj[s - p0];
    double d = D[j];
    if (j > j0) d = panel_update(pat, cm, D, j0, j - 1, Lp[j - 1], x, d);
    int32_t k1 = head[j];
    while (k1 >= 0) {
      const int32_t k_next = link[k1];
      const int32_t s = next_slot[k1];  // Li[s] == j
      d = panel_update(pat, cm, D, head[k1], k1, s, x, d);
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
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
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
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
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
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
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
// k, k+1, .. at positions s, s+1, .. of the group's row set R, at(v) is the
// offset in column k of the row at position s + 1 + v of R; in column k + c
// it is at(v) - c. Direct: column k holds exactly the rows of R past s.
struct Direct {
  int32_t operator()(int32_t v) const noexcept { return v; }
};
struct Indirect {
  const int32_t* off;
  int32_t operator()(int32_t v) const noexcept { return off[v]; }
};
// Through the row -> offset map of column k - d (PosCache) directly: rows
// are the rows of R past s.
struct ViaPos {
  const int32_t* pos;
  const std::uint16_t* rows;
  int32_t d;
  int32_t operator()(int32_t v) const noexcept { return pos[rows[v]] - d; }
};

// The offsets of rows inside column k by a row -> offset map of one column
// c0 whose rows are c0 + 1 .. k, then exactly the rows of column k (c0 is
// the first column of k's supernode): pos[r] = offset of r in column c0 for
// the rows r of column c0 (other entries of pos are not read), so the
// offset of r in column k is pos[r] - (k - c0). The map of one column is
// kept between groups (PosCache); refilling it costs one pass over column c0.
struct PosCache {
  int32_t* pos;    // [n]
  int32_t col;     // the column c0 whose map pos holds, -1 if none
};

// Makes pc hold the map of column c0.
inline void pos_fill(const LdlPattern& pat, PosCache& pc, int32_t c0) noexcept {
  if (pc.col != c0) {
    const std::uint16_t* const r0 = pat.Li + pat.Lp[c0];
    const int32_t len0 = pat.Lp[c0 + 1] - pat.Lp[c0];
    int32_t* const pos = pc.pos;
    int32_t q = 0;
    for (; q + 4 <= len0; q += 4) {
      pos[r0[q]] = q;
      pos[r0[q + 1]] = q + 1;
      pos[r0[q + 2]] = q + 2;
      pos[r0[q + 3]] = q + 3;
    }
    for (; q < len0; ++q) pos[r0[q]] = q;
    pc.col = c0;
  }
}

// off[v] = offset in column k of the row rows[v], v < count (rows of column
// k; pos holds the map of column c0 = k - d).
inline void pos_offsets(const int32_t* pos, int32_t d, const std::uint16_t* rows, int32_t count,
                        int32_t* off) noexcept {
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
  for (int32_t v = 0; v < count; ++v) off[v] = pos[rows[v]] - d;
}

// Z += S(R,R) Lt for one chain column kt at position v of R (S(kt,kt) = skk,
// S(R_u, kt) = sk[at(u - s - 1) - t] for u > v): with lv = Lt row v,
//   Z(u,:) += S(R_u,kt) lv          (u > v, ascending),
//   Z(v,:) += S(kt,kt) lv + sum_{u > v} S(R_u,kt) Lt(u,:)   (the sum in one
//             accumulator per column, u ascending, added last).
// Rows of Lt and Z are W doubles wide (row-major); every column c of the
// group is summed on its own, in an order fixed by the pattern, so the
// compiler may vectorize over c without changing a bit (-ffp-contract=off).
#if defined(__SSE2__) || defined(__ARM_NEON)
#define SARRT_LDL_PAIRS 1
// Two lanes of doubles (SSE2 / NEON). Lane-wise IEEE multiply and add, the
// same operations as the scalar loop (no contraction: -ffp-contract=off).
typedef double Pair __attribute__((vector_size(16)));
inline Pair pair_at(const double* p) noexcept {
  Pair v;
  std::memcpy(&v, p, sizeof(Pair));
  return v;
}
inline void pair_add(double* p, Pair v) noexcept {  // p[0..1] += v
  Pair z = pair_at(p);
  z += v;
  std::memcpy(p, &z, sizeof(Pair));
}
#endif

template <int W, class Map>
inline void block_column(const double* sk, double skk, Map at, int32_t s, int32_t t, int32_t v, int32_t m,
                         const double* Lt, double* Z) noexcept {
#ifdef SARRT_LDL_PAIRS
  if (W % 2 == 0) {
    constexpr int32_t H = W / 2 > 0 ? W / 2 : 1;
    Pair lv[H], acc[H];
    const Pair sv = {skk, skk};
    for (int32_t h = 0; h < H; ++h) {
      lv[h] = pair_at(Lt + v * W + 2 * h);
      acc[h] = sv * lv[h];
    }
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
    for (int32_t u = v + 1; u < m; ++u) {
      const double a = sk[at(u - s - 1) - t];
      const Pair av = {a, a};
      double* const zu = Z + u * W;
      const double* const lu = Lt + u * W;
      for (int32_t h = 0; h < H; ++h) {
        acc[h] += av * pair_at(lu + 2 * h);
        pair_add(zu + 2 * h, av * lv[h]);
      }
    }
    for (int32_t h = 0; h < H; ++h) pair_add(Z + v * W + 2 * h, acc[h]);
    return;
  }
#endif
  const double* const lv = Lt + v * W;
  double acc[W];
  for (int32_t c = 0; c < W; ++c) acc[c] = skk * lv[c];
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
  for (int32_t u = v + 1; u < m; ++u) {
    const double a = sk[at(u - s - 1) - t];
    double* const zu = Z + u * W;
    const double* const lu = Lt + u * W;
    for (int32_t c = 0; c < W; ++c) {
      zu[c] += a * lv[c];
      acc[c] += a * lu[c];
    }
  }
  double* const zv = Z + v * W;
  for (int32_t c = 0; c < W; ++c) zv[c] += acc[c];
}

// Two consecutive chain columns kt = k + t, k + t + 1 at positions v, v + 1
// of R in one pass over the rows past them (one load and store of Z(u,:)
// per two columns): the same sums as block_column for each in
// turn, in the fixed order
//   Z(v+1,:) += S(R_{v+1},kt) lv;  acc0 = S(kt,kt) lv + S(R_{v+1},kt) l_{v+1};
//   per u > v + 1: Z(u,:) += S(R_u,kt) lv + S(R_u,kt+1) l_{v+1},
//                  acc0 += S(R_u,kt) Lt(u,:), acc1 += S(R_u,kt+1) Lt(u,:);
//   Z(v,:) += acc0, Z(v+1,:) += acc1 (acc1 starts at S(kt+1,kt+1) l_{v+1}).
template <int W, class Map>
inline void block_column2(const double* s0, const double* s1, double skk0, double skk1, Map at, int32_t s,
                          int32_t t, int32_t v, int32_t m, const double* Lt, double* Z) noexcept {
#ifdef SARRT_LDL_PAIRS
  if (W % 2 == 0) {
    constexpr int32_t H = W / 2 > 0 ? W / 2 : 1;
    Pair l0[H], l1[H], acc0[H], acc1[H];
    const Pair sv0 = {skk0, skk0}, sv1 = {skk1, skk1};
    const double a01 = s0[at(v - s) - t];
    const Pair av01 = {a01, a01};
    double* const z1 = Z + (v + 1) * W;
    for (int32_t h = 0; h < H; ++h) {
      l0[h] = pair_at(Lt + v * W + 2 * h);
      l1[h] = pair_at(Lt + (v + 1) * W + 2 * h);
      acc0[h] = sv0 * l0[h];
      acc1[h] = sv1 * l1[h];
      pair_add(z1 + 2 * h, av01 * l0[h]);
      acc0[h] += av01 * l1[h];
    }
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
    for (int32_t u = v + 2; u < m; ++u) {
      const int32_t o = at(u - s - 1) - t;
      const double a0 = s0[o], a1 = s1[o - 1];
      const Pair av0 = {a0, a0}, av1 = {a1, a1};
      double* const zu = Z + u * W;
      const double* const lu = Lt + u * W;
      for (int32_t h = 0; h < H; ++h) {
        const Pair l = pair_at(lu + 2 * h);
        acc0[h] += av0 * l;
        acc1[h] += av1 * l;
        pair_add(zu + 2 * h, av0 * l0[h] + av1 * l1[h]);
      }
    }
    for (int32_t h = 0; h < H; ++h) {
      pair_add(Z + v * W + 2 * h, acc0[h]);
      pair_add(z1 + 2 * h, acc1[h]);
    }
    return;
  }
#endif
  const double* const l0 = Lt + v * W;
  const double* const l1 = Lt + (v + 1) * W;
  double* const z1 = Z + (v + 1) * W;
  double acc0[W], acc1[W];
  const double a01 = s0[at(v - s) - t];
  for (int32_t c = 0; c < W; ++c) {
    acc0[c] = skk0 * l0[c];
    acc1[c] = skk1 * l1[c];
    z1[c] += a01 * l0[c];
    acc0[c] += a01 * l1[c];
  }
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
  for (int32_t u = v + 2; u < m; ++u) {
    const int32_t o = at(u - s - 1) - t;
    const double a0 = s0[o], a1 = s1[o - 1];
    double* const zu = Z + u * W;
    const double* const lu = Lt + u * W;
    for (int32_t c = 0; c < W; ++c) {
      zu[c] += a0 * l0[c] + a1 * l1[c];
      acc0[c] += a0 * lu[c];
      acc1[c] += a1 * lu[c];
    }
  }
  double* const z0 = Z + v * W;
  for (int32_t c = 0; c < W; ++c) {
    z0[c] += acc0[c];
    z1[c] += acc1[c];
  }
}

// The chain columns t = 0 .. chain - 1 (k + t at position s + t of R): in
// pairs, an odd last one alone.
template <int W, class Map>
inline void block_chain(const LdlPattern& pat, const LdlValues& V, const double* D, Map at, int32_t k, int32_t chain,
                        int32_t s, int32_t m, const double* Lt, double* Z) noexcept {
  const ColMap cm(pat, V);
  int32_t t = 0;
  for (; t + 1 < chain; t += 2)
    block_column2<W>(cm(k + t), cm(k + t + 1), D[k + t], D[k + t + 1], at, s, t,
                     s + t, m, Lt, Z);
  for (; t < chain; ++t) block_column<W>(cm(k + t), D[k + t], at, s, t, s + t, m, Lt, Z);
}

// Z = S(R,R) Lt over the m rows R of the group (positions ascending; the
// columns of R in chains of consecutive supernode columns, which share one
// index map). first[k] is the first column of k's supernode.
template <int W>
void block_update(const LdlPattern& pat, const LdlValues& V, const double* D, const std::uint16_t* R, int32_t m,
                  const int32_t* first, PosCache& pc, int32_t* off, const double* Lt, double* Z) noexcept {
  const int32_t* const Lp = pat.Lp;
  int32_t s = 0;  // Z is zero on entry (x is cleared after each group)
  while (s < m) {
    const int32_t k = R[s];
    int32_t chain = 1;  // columns k .. k + chain - 1 at positions s .. s + chain - 1
    while (s + chain < m && R[s + chain] == k + chain && first[k + chain] == first[k]) ++chain;
    const int32_t q0 = Lp[k];
    const int32_t len = Lp[k + 1] - q0;
    if (len == m - s - 1) {
      block_chain<W>(pat, V, D, Direct{}, k, chain, s, m, Lt, Z);
    } else {
      const int32_t c0 = first[k];
      pos_fill(pat, pc, c0);
      if (chain <= 2) {  // one pass over the rows: the map directly
        block_chain<W>(pat, V, D, ViaPos{pc.pos, R + s + 1, k - c0}, k, chain, s, m, Lt, Z);
      } else {
        pos_offsets(pc.pos, k - c0, R + s + 1, m - s - 1, off);
        block_chain<W>(pat, V, D, Indirect{off}, k, chain, s, m, Lt, Z);
      }
    }
    s += chain;
  }
}

// The selected inverse of the group's columns g1 - W + 1 .. g1 (one
// supernode), from Z = S(R,R) L(R,group) (Lt: L(R,group), both row-major W
// wide). Columns from last to first; for column j (c = j - g0) with A the
// group's columns after j and l = L(:,j):
//   S(R,j) = -(Z(:,c) + sum_{a in A, ascending} S(R,a) l_a),
//   S(a,j) = -(sum_u S(R_u,a) l_{R_u} + sum_{b in A, ascending} S(a,b) l_b),
//   S(j,j) = 1/d_j - sum_{i in A then R, ascending} l_i S(i,j).
// S(a,b) (a > b in the group) is slot a - b - 1 of column b; S(R,a) starts
// at slot g1 - a of column a.
template <int W>
void block_finish(const LdlPattern& pat, const LdlValues& V, double* D, int32_t g1, int32_t m, const double* Lt,
                  const double* Z) noexcept {
  const int32_t g0 = g1 - W + 1;
  const ColMap cm(pat, V);
  for (int32_t c = W - 1; c >= 0; --c) {
    const int32_t j = g0 + c;
    const int32_t na = W - 1 - c;  // columns of A
    double* const lj = cm(j);
    double* const zr = lj + na;  // the R part of column j
    double la[W] = {};
    double za[W] = {};
    for (int32_t b = 0; b < na; ++b) la[b] = lj[b];
    for (int32_t u = 0; u < m; ++u) zr[u] = Z[u * W + c];
    for (int32_t b = 0; b < na; ++b) {
      const int32_t a = j + 1 + b;
      const double* const sra = cm(a) + (g1 - a);
      const double lb = la[b];
      double d0 = 0.0, d1 = 0.0;
      int32_t u = 0;
      for (; u + 2 <= m; u += 2) {
        zr[u] += sra[u] * lb;
        zr[u + 1] += sra[u + 1] * lb;
        d0 += sra[u] * Lt[u * W + c];
        d1 += sra[u + 1] * Lt[(u + 1) * W + c];
      }
      if (u < m) {
        zr[u] += sra[u] * lb;
        d0 += sra[u] * Lt[u * W + c];
      }
      za[b] = d0 + d1;
    }
    for (int32_t b = 0; b < na; ++b) {  // row a = j + 1 + b
      const int32_t a = j + 1 + b;
      double z = za[b];
      for (int32_t e = 0; e < na; ++e) {
        const int32_t bb = j + 1 + e;
        const double sab = a == bb ? D[a] : (a > bb ? cm(bb)[a - bb - 1] : cm(a)[bb - a - 1]);
        z += sab * la[e];
      }
      lj[b] = -z;
    }
    double sjj = 1.0 / D[j];
    for (int32_t b = 0; b < na; ++b) sjj -= la[b] * lj[b];
    for (int32_t u = 0; u < m; ++u) {
      zr[u] = -zr[u];
      sjj -= Lt[u * W + c] * zr[u];
    }
    D[j] = sjj;
  }
}

template <int W>
void selinv_group(const LdlPattern& pat, const LdlValues& V, double* D, int32_t g1, const int32_t* first,
                  PosCache& pc, int32_t* off, double* x) noexcept {
  const ColMap cm(pat, V);
  const int32_t p0 = pat.Lp[g1];
  const int32_t m = pat.Lp[g1 + 1] - p0;
  const std::uint16_t* const R = pat.Li + p0;
  if (W == 1) {  // one column: L(R,j) read in place, Z = x[0 .. m)
    double* const lj = cm(g1);
    for (int32_t u = 0; u < m; ++u) x[u] = 0.0;  // an earlier group's Lt may be there
    block_update<1>(pat, V, D, R, m, first, pc, off, lj, x);
    double sjj = 1.0 / D[g1];
    for (int32_t u = 0; u < m; ++u) {
      const double sij = -x[u];
      sjj -= lj[u] * sij;
      lj[u] = sij;
      x[u] = 0.0;
    }
    D[g1] = sjj;
    return;
  }
  double* const Lt = x;  // every entry written below
  double* const Z = x + m * W;
  for (int32_t i = 0; i < m * W; ++i) Z[i] = 0.0;
  const int32_t g0 = g1 - W + 1;
  for (int32_t c = 0; c < W; ++c) {
    const double* const rc = cm(g0 + c) + (W - 1 - c);
    for (int32_t u = 0; u < m; ++u) Lt[u * W + c] = rc[u];
  }
  block_update<W>(pat, V, D, R, m, first, pc, off, Lt, Z);
  block_finish<W>(pat, V, D, g1, m, Lt, Z);
}

}  // namespace

// Takahashi: with P the pattern of column j and l = L(P,j),
//   S(P,j) = -S(P,P) l,   S(j,j) = 1/d_j - l' S(P,j).
// Supernodal: the columns are taken from last to first in groups of W
// (8, 4, 2 or 1) consecutive columns of one supernode, g0 .. g1. They share
// the rows R of column g1 (column g0 + c has rows g0 + c + 1 .. g1, then R),
// so S(R,R) L(R,group) is one pass over S(R,R) for all W columns
// (block_update: each S(i,k) loaded once for 4 W multiply-adds), the rest
// is inside the group (block_finish). S(R,R) lies in the columns k in R
// (> g1, already done): R is a clique of the filled graph, so for k in R the
// rows of R past k are rows of column k, found directly (column k holds
// exactly them) or through a row -> offset map of the first column c0 of
// k's supernode (PosCache: offset in column k = pos[r] - (k - c0); the map
// of one supernode is kept from group to group and refilled, one pass over
// column c0, only when a chain of another supernode needs it), shared along
// a chain of consecutive supernode columns k, k+1, .. of R. x holds
// L(R,group) and Z (2 m W doubles <= n: W is halved until it fits).
void ldl_selinv(const LdlPattern& pat, const LdlValues& V, const LdlWork& work) noexcept {
  const int32_t n = pat.n;
  if (n <= 0) return;
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  double* const D = V.seg[0];
  PosCache pc{work.iw, -1};               // [n] row -> offset map of one column
  int32_t* const off = work.iw + n;       // [n] offsets of rows of R inside a column k
  int32_t* const first = work.iw + 2 * static_cast<std::int64_t>(n);  // [n] first column of each supernode
  for (int32_t k = 0, k0 = 0; k < n; ++k) {
    first[k] = k0;
    if (!joins_next(Lp, Li, n, k)) k0 = k + 1;
  }
  int32_t used = 0;  // x[0 .. used) written by the groups (left zero at the end)
  int32_t j = n - 1;
  while (j >= 0) {
    const int32_t m = Lp[j + 1] - Lp[j];
    int32_t w = 1;  // columns j - w + 1 .. j of one supernode
    while (w < 8 && j - w >= 0 && first[j - w] == first[j]) ++w;
    int32_t W = w >= 8 ? 8 : (w >= 4 ? 4 : (w >= 2 ? 2 : 1));
    while (W > 1 && 2 * static_cast<std::int64_t>(m) * W > n) W /= 2;
    if (W > 1 && 2 * m * W > used) used = 2 * m * W;
    switch (W) {
      case 8: selinv_group<8>(pat, V, D, j, first, pc, off, work.x); break;
      case 4: selinv_group<4>(pat, V, D, j, first, pc, off, work.x); break;
      case 2: selinv_group<2>(pat, V, D, j, first, pc, off, work.x); break;
      default: selinv_group<1>(pat, V, D, j, first, pc, off, work.x); break;  // m <= n always fits
    }
    j -= W;
  }
  for (int32_t i = 0; i < used; ++i) work.x[i] = 0.0;
}

}  // namespace sarrt
