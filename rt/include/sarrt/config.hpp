// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/config.hpp: compile-time capacities of the runtime.
//
// Every array in the Workspace is sized from these. A mission pack that needs
// more is refused by init() with Status::kCapacity before anything changes;
// another disaster needs another pack, never another firmware. Each value may be
// overridden with -DSARRT_MAX_... ; the profile (CMake SARRT_PROFILE) picks
// the defaults.
#pragma once
#include <cstddef>
#include <cstdint>

#include "sarrt/capacity.h"

namespace sarrt {

/// Maximum lattice cells (nx * ny).
inline constexpr std::int32_t kMaxCells = SARRT_MAX_CELLS;
/// Maximum fixed effects (intercept + betas) of one model part.
inline constexpr std::int32_t kMaxFixed = SARRT_MAX_FIXED;
/// Maximum latent dimension of one part: field cells + fixed effects.
inline constexpr std::int32_t kMaxLatent = kMaxCells + kMaxFixed;
/// Maximum strictly-lower non-zeros of the Cholesky factor L of one part.
inline constexpr std::int32_t kMaxNnzL = SARRT_MAX_NNZ_L;
/// Maximum covariates stored per cell in the pack.
inline constexpr std::int32_t kMaxCovariates = SARRT_MAX_COVARIATES;
/// MCTS node pool capacity.
inline constexpr std::int32_t kMaxNodes = SARRT_MAX_NODES;
/// Maximum planning horizon (actions).
inline constexpr std::int32_t kMaxHorizon = SARRT_MAX_HORIZON;
/// Two model parts: 0 = Poisson (population x detection), 1 = binomial (injury).
inline constexpr std::int32_t kNumParts = 2;

/// The capacities of a profile (for host tools that check a pack against a
/// profile other than their own build's: sar-precompute --profile).
struct Capacity {
  const char* name;
  std::int32_t max_cells, max_nnz_l, max_fixed, max_covariates;
  std::uint64_t workspace_bytes;  ///< upper bound of sizeof(Workspace) (capacity.h)
};
inline constexpr Capacity kHostCapacity{"host", SARRT_HOST_MAX_CELLS, SARRT_HOST_MAX_NNZ_L, SARRT_MAX_FIXED,
                                        SARRT_MAX_COVARIATES, SARRT_WORKSPACE_SIZE_HOST};
inline constexpr Capacity kCortexM7Capacity{"cortex_m7", SARRT_CORTEX_M7_MAX_CELLS, SARRT_CORTEX_M7_MAX_NNZ_L,
                                            SARRT_MAX_FIXED, SARRT_MAX_COVARIATES, SARRT_WORKSPACE_SIZE_CORTEX_M7};

static_assert(kMaxLatent <= 65535, "row indices of L are 16-bit: latent dimension must fit");

}  // namespace sarrt
