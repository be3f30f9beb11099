// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bench_ldl_frozen.hpp: a frozen copy of rt's ldl_factor and ldl_selinv as
// they were at the start of issue 10's third kernel pass (rt/src/ldl.cpp at
// commit 549fd22), kept in the bench only, under its own namespace, so that
// bench_ldl measures the kernels against it in the same process and checks
// that they give the same bits (the kernels may change how they are
// organized, not the floating-point operations or their order).
// Do not edit: it is the yardstick. It uses only rt's public API (ldl.hpp).
#pragma once
#include <cstdint>
#include <cstring>
#include <limits>

#include "sarrt/ldl.hpp"

namespace ldl_frozen {

using namespace sarrt;

namespace detail {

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
      switch (hw) {
        case 1: head_rows<1>(h, r, len, ng == 0, x, acc); break;
        case 2: head_rows<2>(h, r, len, ng == 0, x, acc); break;
        default: head_rows<3>(h, r, len, ng == 0, x, acc); break;
      }
      if (ng == 0) continue;
    } else {
      const Group f = group_at(pat, V, D, k0, 4, kl, base, u0, d);
      if (ng == 1) {
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
        for (int32_t u = 0; u < len; ++u) x[r[u]] -= group_value(f, u);
        continue;
      }
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
      for (int32_t u = 0; u < len; ++u) acc[u] = group_value(f, u);
      g = 1;
    }
    for (; g + 2 < ng; g += 2) {  // two groups per pass over acc
      const Group q = group_at(pat, V, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
      const Group q2 = group_at(pat, V, D, k0 + hw + 4 * g + 4, 4, kl, base, u0, d);
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
      for (int32_t u = 0; u < len; ++u) acc[u] += group_value(q, u) + group_value(q2, u);
    }
    for (; g + 1 < ng; ++g) {
      const Group q = group_at(pat, V, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
      for (int32_t u = 0; u < len; ++u) acc[u] += group_value(q, u);
    }
    const Group q = group_at(pat, V, D, k0 + hw + 4 * g, 4, kl, base, u0, d);
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
    for (int32_t u = 0; u < len; ++u) x[r[u]] -= acc[u] + group_value(q, u);
  }
  return d;
}

}  // namespace detail
using namespace detail;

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
inline Status ldl_factor(const LdlPattern& pat, const LdlValues& V, const LdlWork& work, double min_pivot,
                  int32_t* failed_col) noexcept {
  if (failed_col != nullptr) *failed_col = -1;
  const int32_t n = pat.n;
  if (n < 0) return Status::kInvalidArgument;
  if (n == 0) return Status::kOk;
  if (pat.Lp == nullptr || work.x == nullptr || work.iw == nullptr || (pat.Li == nullptr && pat.Lp[n] > 0) ||
      !sarrt::ldl_values_valid(pat, V)) {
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
#pragma GCC unroll 4  // sequential semantics: the same operations, in order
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

namespace detail {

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

// ldl_detail::record_offsets unrolled by four (the same offsets; one loop
// test per four entries of column k).
inline void record_offsets4(const std::uint16_t* Li, int32_t q0, int32_t len, const int32_t* mark,
                            int32_t* off) noexcept {
  const std::uint16_t* const rows = Li + q0;
  int32_t cnt = 0, q = 0;
  for (; q + 4 <= len; q += 4) {
    off[cnt] = q;
    cnt += mark[rows[q]];
    off[cnt] = q + 1;
    cnt += mark[rows[q + 1]];
    off[cnt] = q + 2;
    cnt += mark[rows[q + 2]];
    off[cnt] = q + 3;
    cnt += mark[rows[q + 3]];
  }
  for (; q < len; ++q) {
    off[cnt] = q;
    cnt += mark[rows[q]];
  }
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
#define SARRT_LDL_FROZEN_PAIRS 1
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
#ifdef SARRT_LDL_FROZEN_PAIRS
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
#ifdef SARRT_LDL_FROZEN_PAIRS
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
  int32_t t = 0;
  for (; t + 1 < chain; t += 2)
    block_column2<W>(ldl_column(V, pat, k + t), ldl_column(V, pat, k + t + 1), D[k + t], D[k + t + 1], at, s, t,
                     s + t, m, Lt, Z);
  for (; t < chain; ++t) block_column<W>(ldl_column(V, pat, k + t), D[k + t], at, s, t, s + t, m, Lt, Z);
}

// Z = S(R,R) Lt over the m rows R of the group (positions ascending; the
// columns of R in chains of consecutive supernode columns, which share one
// index map). mark[] flags the rows of R.
template <int W>
void block_update(const LdlPattern& pat, const LdlValues& V, const double* D, const std::uint16_t* R, int32_t m,
                  const int32_t* mark, int32_t* off, const double* Lt, double* Z) noexcept {
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  const int32_t n = pat.n;
  int32_t s = 0;  // Z is zero on entry (x is cleared after each group)
  while (s < m) {
    const int32_t k = R[s];
    int32_t chain = 1;  // columns k .. k + chain - 1 at positions s .. s + chain - 1
    while (s + chain < m && R[s + chain] == k + chain && joins_next(Lp, Li, n, k + chain - 1)) ++chain;
    const int32_t q0 = Lp[k];
    const int32_t len = Lp[k + 1] - q0;
    if (len == m - s - 1) {
      block_chain<W>(pat, V, D, Direct{}, k, chain, s, m, Lt, Z);
    } else {
      record_offsets4(Li, q0, len, mark, off);
      block_chain<W>(pat, V, D, Indirect{off}, k, chain, s, m, Lt, Z);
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
  for (int32_t c = W - 1; c >= 0; --c) {
    const int32_t j = g0 + c;
    const int32_t na = W - 1 - c;  // columns of A
    double* const lj = ldl_column(V, pat, j);
    double* const zr = lj + na;  // the R part of column j
    double la[W] = {};
    double za[W] = {};
    for (int32_t b = 0; b < na; ++b) la[b] = lj[b];
    for (int32_t u = 0; u < m; ++u) zr[u] = Z[u * W + c];
    for (int32_t b = 0; b < na; ++b) {
      const int32_t a = j + 1 + b;
      const double* const sra = ldl_column(V, pat, a) + (g1 - a);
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
        const double sab = a == bb ? D[a] : (a > bb ? ldl_column(V, pat, bb)[a - bb - 1] : ldl_column(V, pat, a)[bb - a - 1]);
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
void selinv_group(const LdlPattern& pat, const LdlValues& V, double* D, int32_t g1, int32_t* mark, int32_t* off,
                  double* x) noexcept {
  const int32_t p0 = pat.Lp[g1];
  const int32_t m = pat.Lp[g1 + 1] - p0;
  const std::uint16_t* const R = pat.Li + p0;
  for (int32_t u = 0; u < m; ++u) mark[R[u]] = 1;
  if (W == 1) {  // one column: L(R,j) read in place, Z = x[0 .. m)
    double* const lj = ldl_column(V, pat, g1);
    for (int32_t u = 0; u < m; ++u) x[u] = 0.0;  // an earlier group's Lt may be there
    block_update<1>(pat, V, D, R, m, mark, off, lj, x);
    for (int32_t u = 0; u < m; ++u) mark[R[u]] = 0;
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
    const double* const rc = ldl_column(V, pat, g0 + c) + (W - 1 - c);
    for (int32_t u = 0; u < m; ++u) Lt[u * W + c] = rc[u];
  }
  block_update<W>(pat, V, D, R, m, mark, off, Lt, Z);
  for (int32_t u = 0; u < m; ++u) mark[R[u]] = 0;
  block_finish<W>(pat, V, D, g1, m, Lt, Z);
}

}  // namespace detail
using namespace detail;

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
// exactly them) or by one branch-free pass over column k that records their
// offsets (mark[] flags R), shared along a chain of consecutive supernode
// columns k, k+1, .. of R (offsets in column k+c are those in column k
// minus c). x holds L(R,group) and Z (2 m W doubles <= n: W is halved until
// it fits).
inline void ldl_selinv(const LdlPattern& pat, const LdlValues& V, const LdlWork& work) noexcept {
  const int32_t n = pat.n;
  if (n <= 0) return;
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  double* const D = V.seg[0];
  int32_t* const mark = work.iw;      // [n] 1 at the rows of R
  int32_t* const off = work.iw + n;   // [n] their offsets inside a column k
  for (int32_t i = 0; i < n; ++i) mark[i] = 0;
  int32_t used = 0;  // x[0 .. used) written by the groups (left zero at the end)
  int32_t j = n - 1;
  while (j >= 0) {
    const int32_t m = Lp[j + 1] - Lp[j];
    int32_t w = 1;  // columns j - w + 1 .. j of one supernode
    while (w < 8 && j - w >= 0 && joins_next(Lp, Li, n, j - w)) ++w;
    int32_t W = w >= 8 ? 8 : (w >= 4 ? 4 : (w >= 2 ? 2 : 1));
    while (W > 1 && 2 * static_cast<std::int64_t>(m) * W > n) W /= 2;
    if (W > 1 && 2 * m * W > used) used = 2 * m * W;
    switch (W) {
      case 8: selinv_group<8>(pat, V, D, j, mark, off, work.x); break;
      case 4: selinv_group<4>(pat, V, D, j, mark, off, work.x); break;
      case 2: selinv_group<2>(pat, V, D, j, mark, off, work.x); break;
      default: selinv_group<1>(pat, V, D, j, mark, off, work.x); break;  // m <= n always fits
    }
    j -= W;
  }
  for (int32_t i = 0; i < used; ++i) work.x[i] = 0.0;
}

}  // namespace ldl_frozen
