// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// ldl_internal.hpp: steps shared by the kernels of ldl.cpp and their
// references in ldl_reference.cpp (not part of rt's contract).
#pragma once
#include <cstdint>

#include "sarrt/ldl.hpp"

namespace sarrt {
namespace ldl_detail {

using std::int32_t;

/// Selected inverse, start of column j: l = L(P,j) into x (dense), the
/// slots of column j zeroed (they accumulate z), mark[] set on P.
inline void selinv_open_column(const std::uint16_t* Li, int32_t p0, int32_t p1, double* lj, double* x,
                               int32_t* mark) noexcept {
  for (int32_t s = p0; s < p1; ++s) {
    const int32_t i = Li[s];
    x[i] = lj[s - p0];
    lj[s - p0] = 0.0;
    mark[i] = 1;
  }
}

/// Selected inverse, end of column j: S(P,j) = -z into the slots, x and
/// mark cleared; returns S(j,j) = 1/d_j - l' S(P,j).
inline double selinv_close_column(const std::uint16_t* Li, int32_t p0, int32_t p1, double* lj, double* x,
                                  int32_t* mark, double dj) noexcept {
  double sjj = 1.0 / dj;
  for (int32_t t = p0; t < p1; ++t) {
    const int32_t i = Li[t];
    const double sij = -lj[t - p0];
    lj[t - p0] = sij;
    sjj -= x[i] * sij;
    x[i] = 0.0;
    mark[i] = 0;
  }
  return sjj;
}

/// Offsets inside column k (rows Li[q0 .. q0 + len)) of the marked rows, in
/// order, by one branch-free pass: off[0 .. count of marked rows).
inline void record_offsets(const std::uint16_t* Li, int32_t q0, int32_t len, const int32_t* mark,
                           int32_t* off) noexcept {
  int32_t cnt = 0;
  for (int32_t q = q0; q < q0 + len; ++q) {
    off[cnt] = q - q0;
    cnt += mark[Li[q]];
  }
}

/// One Takahashi update from one column (already inverted) over m rows:
/// with a_u = sk[at(u)], zs[u] += a_u lk and the return value is
/// sum_u a_u x[rows[u]], in four partial sums (one sum would chain every
/// add's latency; no reassociation without -ffast-math).
template <class Map>
inline double takahashi_cols(const double* sk, Map at, const std::uint16_t* rows, double* zs, int32_t m, double lk,
                             const double* x) noexcept {
  double z0 = 0.0, z1 = 0.0, z2 = 0.0, z3 = 0.0;
  int32_t u = 0;
  for (; u + 4 <= m; u += 4) {
    const double a0 = sk[at(u)], a1 = sk[at(u + 1)], a2 = sk[at(u + 2)], a3 = sk[at(u + 3)];
    z0 += a0 * x[rows[u]];
    z1 += a1 * x[rows[u + 1]];
    z2 += a2 * x[rows[u + 2]];
    z3 += a3 * x[rows[u + 3]];
    zs[u] += a0 * lk;
    zs[u + 1] += a1 * lk;
    zs[u + 2] += a2 * lk;
    zs[u + 3] += a3 * lk;
  }
  for (; u < m; ++u) {
    const double a = sk[at(u)];
    z0 += a * x[rows[u]];
    zs[u] += a * lk;
  }
  return (z0 + z1) + (z2 + z3);
}

}  // namespace ldl_detail
}  // namespace sarrt
