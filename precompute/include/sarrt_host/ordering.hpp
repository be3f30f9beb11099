// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/ordering.hpp: the lattice pattern of Q, its fill-reducing
// ordering (CHOLMOD) and the symbolic factorization of P (host only).
//
// These are the building blocks of build_pack(); the CLI also calls them to
// print the AMD vs METIS fill comparison. Host code: allocates, throws Error.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace sarrt_host {

/// Lower triangle of Q (docs/model.md 3) on an nx x ny lattice, cell c = j*nx + i.
/// Column c holds the rows r >= c of the 13-point stencil inside the lattice,
/// sorted. L1 holds the 5-point Neumann Laplacian L on that pattern (zero at
/// the distance-2 positions), L2 holds L*L, so that
/// Q = tau^2 a (kappa^4 I + 2 kappa^2 L1 + L2).
struct QPattern {
  int nx = 0, ny = 0;
  int n_cells = 0;
  std::vector<std::int32_t> Qp;  ///< [N+1]
  std::vector<std::int32_t> Qi;  ///< [nnz_q]
  std::vector<double> L1;        ///< [nnz_q]
  std::vector<double> L2;        ///< [nnz_q]
  long nnz() const { return static_cast<long>(Qi.size()); }
};

/// Builds the pattern and the entries of L and L*L. O(N). Throws Error if
/// nx, ny < 1 or hx, hy <= 0.
QPattern build_q_pattern(int nx, int ny, double hx, double hy);

/// A fill-reducing ordering of the field block (the N x N pattern of Q).
struct FieldOrdering {
  std::string method;              ///< "amd" or "metis"
  std::string variant;             ///< CHOLMOD ordering used: CHOLMOD_AMD, CHOLMOD_METIS or CHOLMOD_NESDIS
  std::vector<std::int32_t> perm;  ///< [N] pivot k -> cell (as CHOLMOD's L->Perm)
  long nnz_l_field = 0;            ///< strictly-lower nnz of L of Q alone
};

/// Orders the field block with CHOLMOD: "amd" (CHOLMOD_AMD) or "metis"
/// (nested dissection: the one of CHOLMOD_METIS (METIS_NodeND) and
/// CHOLMOD_NESDIS with less fill), postordered. Deterministic.
/// Throws Error on an unknown method or a CHOLMOD failure.
FieldOrdering order_field(const QPattern& q, const std::string& method);

/// Symbolic factorization of P~ = Perm' P Perm, P's pattern being
/// Q ∪ dense border (all cells x all fixed) ∪ dense fixed block, n = N + p.
/// Row indices in pivot order, strictly lower, sorted per column.
struct Symbolic {
  std::vector<std::int32_t> perm;    ///< [n] pivot -> latent index (fixed last)
  std::vector<std::int32_t> iperm;   ///< [n] latent index -> pivot
  std::vector<std::int32_t> Lp;      ///< [n+1]
  std::vector<std::int32_t> Li;      ///< [nnz_l]
  std::vector<std::int32_t> parent;  ///< [n] elimination tree, -1 at roots
  long nnz_l = 0;
  /// Flops of one numeric LDL' factorization: sum over columns j of
  /// c_j (c_j + 2), c_j = strictly-lower count of column j (c_j divisions
  /// and c_j (c_j + 1) / 2 multiply-subtract pairs in the update).
  double flops = 0.0;
};

/// Computes the elimination tree (Liu) and the row patterns by row subtrees
/// (ereach) of P~, exact and structural, in O(nnz(L)); then checks the
/// column counts against CHOLMOD's cholmod_analyze_p with the same given
/// permutation (no postorder). field_perm: [N] from order_field; p: number
/// of fixed effects. Throws Error on a bad permutation or a mismatch.
Symbolic symbolic_factor(const QPattern& q, int p, const std::vector<std::int32_t>& field_perm);

/// Slot of entry (row r, column c) of P in original latent indices, in the
/// value buffer V of pack.hpp: iperm[r] if r == c, else n + s with s the
/// position of max(pr, pc) in column min(pr, pc) of L. Throws Error if the
/// entry is not in the pattern. O(log column length).
std::int32_t slot_of(const Symbolic& s, std::int32_t r, std::int32_t c);

}  // namespace sarrt_host
