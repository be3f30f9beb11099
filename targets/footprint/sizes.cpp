// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sizes.cpp: compiled (not linked) by tools/footprint with the cortex_m7
// profile; the sizes are read back from the object's .rodata. It measures
// rt's private layout, so it includes the rt-private header (the only file
// outside rt/ and rt's internal tests that does).
#include <cstddef>

#include "../../rt/src/workspace_internal.hpp"

using Impl = sarrt::detail::WorkspaceImpl;
#define SARRT_SIZE(name, expr) extern "C" __attribute__((used)) const unsigned sz_##name = sizeof(expr);
SARRT_SIZE(Workspace, sarrt::Workspace)
SARRT_SIZE(GmrfTable, sarrt::GmrfTable)
SARRT_SIZE(LaplaceModel_x2, Impl::model)
SARRT_SIZE(PartData_x2, sarrt::PartData[2])
SARRT_SIZE(PartPosterior_x2, sarrt::PartPosterior[2])
SARRT_SIZE(PlannerState, sarrt::PlannerState)
SARRT_SIZE(PlannerState_nodes, sarrt::PlannerState::nodes)
extern "C" __attribute__((used)) const unsigned sz_scratch_union = sarrt::detail::kWorkspaceValueBytes;
SARRT_SIZE(LaplaceScratch, sarrt::LaplaceScratch)
extern "C" __attribute__((used)) const unsigned sz_LaplaceScratch_V = sarrt::detail::kFactorValueBytes;
SARRT_SIZE(PackScratch, sarrt::PackScratch)
extern "C" __attribute__((used)) const unsigned sz_mu_explored = sarrt::detail::kCapacityPieceBytes[3];
// The pieces of rt.hpp's Piece (workspace_pieces()).
extern "C" __attribute__((used)) const unsigned piece_state = sarrt::detail::kPieceBytes[0];
extern "C" __attribute__((used)) const unsigned piece_part_data = sarrt::detail::kPieceBytes[1];
extern "C" __attribute__((used)) const unsigned piece_posteriors = sarrt::detail::kPieceBytes[2];
extern "C" __attribute__((used)) const unsigned piece_belief = sarrt::detail::kPieceBytes[3];
extern "C" __attribute__((used)) const unsigned piece_scratch = sarrt::detail::kPieceBytes[4];
extern "C" __attribute__((used)) const unsigned piece_factor_values = sarrt::detail::kPieceBytes[5] + sarrt::detail::kPieceBytes[6];
extern "C" __attribute__((used)) const unsigned piece_factor_seg0 = sarrt::detail::kPieceBytes[5];
extern "C" __attribute__((used)) const unsigned piece_factor_seg1 = sarrt::detail::kPieceBytes[6];
extern "C" __attribute__((used)) const unsigned cfg_MaxCells = sarrt::kMaxCells;
extern "C" __attribute__((used)) const unsigned cfg_MaxNnzL = sarrt::kMaxNnzL;
extern "C" __attribute__((used)) const unsigned cfg_MaxNodes = sarrt::kMaxNodes;
