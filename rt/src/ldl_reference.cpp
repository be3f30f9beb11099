// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// ldl_reference.cpp: the first numeric kernels of rt, kept as the references
// that tests and bench_ldl compare ldl_factor and ldl_selinv with:
// ldl_factor_reference (simplicial, left-looking, one scatter per entry of L
// per update) and ldl_selinv_reference (Takahashi one column k at a time).
// Contracts: ldl.hpp.
#include <cmath>
#include <cstdint>
#include <limits>

#include "ldl_internal.hpp"
#include "sarrt/ldl.hpp"

namespace sarrt {
namespace {

using std::int32_t;

constexpr double kMaxFinite = std::numeric_limits<double>::max();

// Left-looking: column j is A(:,j) minus the contributions of the columns k
// with L(j,k) != 0. Those k are found without searching: every column k
// keeps the slot of its first row not yet reached (next_slot[k]) and sits in
// the singly linked list of that row (head[r] / link[k]); after column k
// updates column j it moves to the list of its next row. Closure of the
// pattern (ldl.hpp) guarantees that the rows of L(:,k) below j lie in the
// pattern of column j, so the dense accumulator x is non-zero only there.
inline void push_column(int32_t k, int32_t slot, const std::uint16_t* Li, int32_t* next_slot,
                        int32_t* head, int32_t* link) noexcept {
  const int32_t r = Li[slot];
  next_slot[k] = slot;
  link[k] = head[r];
  head[r] = k;
}

}  // namespace

Status ldl_factor_reference(const LdlPattern& pat, const LdlValues& V, const LdlWork& work, double min_pivot,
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

  for (int32_t j = 0; j < n; ++j) {
    const int32_t p0 = Lp[j];
    const int32_t p1 = Lp[j + 1];
    double* const lj = ldl_column(V, pat, j);
    for (int32_t s = p0; s < p1; ++s) x[Li[s]] = lj[s - p0];
    double d = D[j];
    int32_t k = head[j];
    while (k >= 0) {
      const int32_t k_next = link[k];
      const int32_t s = next_slot[k];  // Li[s] == j
      const int32_t e = Lp[k + 1];
      const double* const a = ldl_column(V, pat, k) + (s - Lp[k]);  // a[0] = L(j,k)
      const double ljk = a[0];
      const double t = ljk * D[k];  // L(j,k) d_k
      d -= t * ljk;
      const std::uint16_t* const r = Li + s;
      const int32_t m = e - s;
      for (int32_t u = 1; u < m; ++u) x[r[u]] -= a[u] * t;
      if (s + 1 < e) push_column(k, s + 1, Li, next_slot, head, link);
      k = k_next;
    }
    // Also rejects NaN and +-Inf (NaN anywhere in the input reaches a pivot).
    if (!(d > min_pivot) || !(d <= kMaxFinite)) {
      for (int32_t s = p0; s < p1; ++s) x[Li[s]] = 0.0;
      if (failed_col != nullptr) *failed_col = j;
      return Status::kNotPositiveDefinite;
    }
    D[j] = d;
    for (int32_t s = p0; s < p1; ++s) {
      const int32_t i = Li[s];
      lj[s - p0] = x[i] / d;
      x[i] = 0.0;
    }
    if (p0 < p1) push_column(j, p0, Li, next_slot, head, link);
  }
  return Status::kOk;
}


namespace {

// One Takahashi update from column k (already inverted) to column j:
// for the m rows i of column j past k, whose S(i,k) are sk[off[u]]:
//   z_i += S(i,k) l_k   (into zs[u], the slots of column j),
//   z_k += S(i,k) l_i   (returned),
// with l dense in x. off == nullptr means off[u] = u. Four partial sums
// for z_k: one sum would chain every add's latency (no reassociation
// without -ffast-math).
// Index maps for takahashi_col: the rows of column j sit at offsets u of
// column k (Direct) or at off[u] (Indirect). A template, so that each
// inner loop is compiled with its own addressing.
struct Direct {
  int32_t operator()(int32_t u) const noexcept { return u; }
};
struct Indirect {
  const int32_t* off;
  int32_t bias;
  int32_t operator()(int32_t u) const noexcept { return off[u] - bias; }
};

inline double takahashi_col(const double* sk, const int32_t* off, int32_t bias, const std::uint16_t* rows,
                            double* zs, int32_t m, double lk, const double* x) noexcept {
  return off == nullptr ? ldl_detail::takahashi_cols(sk, Direct{}, rows, zs, m, lk, x)
                        : ldl_detail::takahashi_cols(sk, Indirect{off, bias}, rows, zs, m, lk, x);
}

}  // namespace

// Takahashi: with P the pattern of column j and l = L(P,j),
//   S(P,j) = -S(P,P) l,   S(j,j) = 1/d_j - l' S(P,j).
// S(P,P) lies in the columns k in P (> j, already done): for k in P and
// i in P with i > k, S(i,k) is in column k (P is a clique of the filled
// graph), so one pass over those entries of column k gives both S(i,k) l_k
// (to row i) and S(i,k) l_i (to row k). The slots of column j accumulate
// z = S(P,P) l and then receive S(P,j) = -z; l is kept dense in x.
// Finding the rows of P inside column k: if column k has exactly the rows of
// P past k, directly; otherwise by one branch-free pass over column k that
// records their offsets (mark[] flags the rows of P). The offsets are then
// reused along a chain k, k+1, k+2, ... of consecutive rows of P that are
// consecutive columns of one supernode (column k = {k+1} + column k+1):
// row offsets in column k+c are those in column k minus c.
void ldl_selinv_reference(const LdlPattern& pat, const LdlValues& V, const LdlWork& work) noexcept {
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
      const int32_t q0 = Lp[k];
      const int32_t len = Lp[k + 1] - q0;
      if (len == rest) {
        lj[s - p0] += D[k] * x[k] +
                      takahashi_col(ldl_column(V, pat, k), nullptr, 0, Li + s + 1, lj + (s - p0) + 1, rest, x[k], x);
        ++s;
        continue;
      }
      ldl_detail::record_offsets(Li, q0, len, mark, off);
      for (int32_t c = 0;; ++c) {
        const int32_t kc = k + c;
        const int32_t sc = s + c;
        const double lk = x[kc];
        lj[sc - p0] += D[kc] * lk + takahashi_col(ldl_column(V, pat, kc), off + c, c, Li + sc + 1,
                                                  lj + (sc - p0) + 1, rest - c, lk, x);
        const bool chain = sc + 1 < p1 && Li[sc + 1] == kc + 1 &&
                           Lp[kc + 1] - Lp[kc] == Lp[kc + 2] - Lp[kc + 1] + 1;
        if (!chain) {
          s = sc + 1;
          break;
        }
      }
    }
    D[j] = ldl_detail::selinv_close_column(Li, p0, p1, lj, x, mark, D[j]);
  }
}

}  // namespace sarrt
