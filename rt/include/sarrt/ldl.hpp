// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/ldl.hpp: numeric sparse LDL' factorization on a precomputed pattern,
// triangular solves, log-determinant, and the selected inverse (Takahashi).
//
// The symbolic work (ordering, elimination tree, pattern of L) is done
// offline by precompute/ with CHOLMOD and shipped in the pack; these
// functions do numeric work only (QDLDL's split).
//
// Storage ("value buffer"): slot j in [0, n) holds the diagonal D (pivot
// order), slot n + s the strictly-lower entry s of unit-lower L (column j
// holds rows Li[Lp[j] .. Lp[j+1]) , each > j, sorted ascending). Before
// ldl_factor, the slots hold the lower triangle of the (permuted) SPD
// matrix, with zeros where L has fill. The slots may live in two memory
// regions (LdlValues: e.g. fast on-chip RAM for D and the first columns,
// slower RAM for the rest); results are bit-identical for every split. All
// routines are noexcept and do not allocate.
//
// Precondition of every routine (checked once by validate_pack, not here):
// the pattern is closed under the elimination tree, i.e. for every column j
// with parent p = Li[Lp[j]], the rows of column j other than p are rows of
// column p. The exact symbolic pattern of L has this property; so does any
// closed superset (explicit zeros are fine). The routines then only touch
// x at rows of the current column and never read outside Li.
#pragma once
#include <cstdint>

#include "sarrt/status.hpp"

namespace sarrt {

/// The pattern of L, pointers into the pack.
struct LdlPattern {
  std::int32_t n;               ///< dimension
  const std::int32_t* Lp;       ///< [n+1], Lp[0] = 0, nondecreasing
  const std::uint16_t* Li;      ///< [Lp[n]] strictly-lower row indices, sorted per column
  const std::int32_t* parent;   ///< [n] elimination tree (parent[j] = Li[Lp[j]] or -1)
};

/// The n + nnz(L) value slots, in at most two segments: slots [0, cut) are
/// seg[0][0 .. cut), slots [cut, n + nnz) are seg[1][0 .. n + nnz - cut).
/// cut = n + Lp[split_col] for a column split_col in [0, n], so D and the
/// columns before split_col are in seg[0] and no column is ever split;
/// cut == n + nnz means one segment (seg[1] is then not used, may be null).
struct LdlValues {
  double* seg[2];
  std::int32_t cut;
};

/// One segment holding all `count` (= n + nnz) slots.
inline LdlValues ldl_one_segment(double* v, std::int32_t count) noexcept { return LdlValues{{v, nullptr}, count}; }

/// Slot s (0 <= s < n + nnz).
inline double& ldl_slot(const LdlValues& v, std::int32_t s) noexcept {
  return s < v.cut ? v.seg[0][s] : v.seg[1][s - v.cut];
}

/// The first of the contiguous slots of column j of L (slot n + Lp[j]).
inline double* ldl_column(const LdlValues& v, const LdlPattern& pat, std::int32_t j) noexcept {
  const std::int32_t s = pat.n + pat.Lp[j];
  return s < v.cut ? v.seg[0] + s : v.seg[1] + (s - v.cut);
}

/// Work arrays the caller owns (from the Workspace). Lengths in doubles / ints.
struct LdlWork {
  double* x;                    ///< [n] dense accumulator, must be all zero on entry; left zero
  std::int32_t* iw;             ///< [3n] integer work (contents not kept between calls)
};

/// True if V is a valid value buffer for the pattern: seg[0] non-null,
/// cut = n + Lp[j] for some j in [0, n], seg[1] non-null if cut < n + nnz.
/// O(log n).
[[nodiscard]] bool ldl_values_valid(const LdlPattern& pat, const LdlValues& V) noexcept;

/// Factors the matrix in V in place into L D L'. On success V holds D and L.
/// Fails with kNotPositiveDefinite if a pivot d_j <= min_pivot or is not
/// finite (a NaN or Inf anywhere in the input always reaches a pivot: the
/// first one is the pivot of the NaN's row); then *failed_col (if non-null)
/// is that pivot column j, V is partially overwritten (the caller keeps a
/// good copy elsewhere or refills) and work.x is still left zero. On
/// success *failed_col = -1. kInvalidArgument for n < 0, null arrays or
/// !ldl_values_valid(pat, V) (nothing written then).
/// Left-looking by columns, supernodal on the source side (supernodes found
/// from the pattern, O(1) per column, nothing shipped): time
/// O(sum_j |L_j|^2) = O(flops of the factorization), one division per column
/// (L(:,j) = x * (1/d_j)), one scatter per row, target column and source supernode. The order
/// of the floating-point operations depends on the pattern only, so the
/// result is bit-identical on every target built with -ffp-contract=off,
/// and for every split of V. Uses work.iw[0..3n). Does not allocate; stack:
/// 512 bytes of row accumulator.
[[nodiscard]] Status ldl_factor(const LdlPattern& pat, const LdlValues& V, const LdlWork& work,
                                double min_pivot, std::int32_t* failed_col) noexcept;

/// The first kernel of ldl_factor (simplicial: one scatter per entry of L
/// and update), kept as the reference for tests and bench_ldl. Same
/// contract and arguments; its results agree with ldl_factor's to rounding
/// (the two sum the updates in different orders), not bit for bit.
[[nodiscard]] Status ldl_factor_reference(const LdlPattern& pat, const LdlValues& V, const LdlWork& work,
                                          double min_pivot, std::int32_t* failed_col) noexcept;

/// Solves (L D L') x = b in place on b[n] (pivot order), V as left by a
/// successful ldl_factor. O(n + nnz(L)). Cannot fail.
void ldl_solve(const LdlPattern& pat, const LdlValues& V, double* b) noexcept;

/// Solves L y = b in place (pivot order). O(n + nnz(L)).
void ldl_lsolve(const LdlPattern& pat, const LdlValues& V, double* b) noexcept;
/// Solves L' x = b in place (pivot order). O(n + nnz(L)).
void ldl_ltsolve(const LdlPattern& pat, const LdlValues& V, double* b) noexcept;

/// log det(L D L') = sum log d_j, V as left by a successful ldl_factor. O(n).
double ldl_logdet(const LdlPattern& pat, const LdlValues& V) noexcept;

/// Overwrites the factor in V with the selected inverse S = (L D L')^-1 on
/// the pattern of L (Takahashi recursions, columns from last to first):
/// afterwards slot j = S(j,j) and slot n+s = S(Li[s], j) for s in column j.
/// Needs the L pattern to be closed under the elimination tree (validated
/// at pack load) and V as left by a successful ldl_factor. S(i,j) outside
/// the pattern is not computed. Supernodal: the columns are taken in groups
/// of up to 8 consecutive columns of one supernode (supernodes found from
/// the pattern, as ldl_factor), which share the rows R below the group; one
/// pass over S(R,R) serves the whole group (each S(i,k) loaded once for
/// 4 x width multiply-adds, two chain columns of R per pass over its rows),
/// with L(R, group) and the group's sums held in work.x (2 |R| x width
/// doubles; the width is halved until that fits in n). Time O(sum_j |L_j|^2)
/// (the same inner trips as ldl_factor, two multiply-adds each) plus one
/// pass over column c0 (the first of k's supernode) each time a chain of
/// consecutive supernode columns k of R whose rows differ from R past k
/// needs another supernode's row -> offset map than the one kept (one map
/// is kept from group to group). The order of the operations
/// depends on the pattern only (bit-identical across targets and splits of
/// V, as ldl_factor; on SSE2 / NEON two columns of a group are computed per
/// vector operation, lane by lane the same IEEE operations as the scalar
/// loop). bench_ldl prints its time as a ratio to ldl_factor's.
/// Does not allocate; work.x must be zero on entry and is left zero;
/// work.iw[0..3n) is used (contents not kept). Cannot fail.
void ldl_selinv(const LdlPattern& pat, const LdlValues& V, const LdlWork& work) noexcept;

/// The first kernel of ldl_selinv (column by column, one chain column per
/// pass), kept as the reference for tests and bench_ldl. Same contract; agrees with
/// ldl_selinv to rounding, not bit for bit.
void ldl_selinv_reference(const LdlPattern& pat, const LdlValues& V, const LdlWork& work) noexcept;

}  // namespace sarrt
