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

#if defined(SARRT_PROFILE_CORTEX_M7)
// STM32H7 class: about 1 MiB SRAM. Sized for the paper's 50 x 33 lattice
// (data/missions/bayreuth.toml: 1650 cells, nnz(L) 70112 and 66805 per
// part) so that sizeof(Workspace) plus stack fits 1 MiB; with 1700 / 90000
// / 4096 it was 1,256,032 bytes. See targets/README.md. The planner's node
// pool shares the scratch union with the inference (rt.hpp), so nodes up to
// sizeof(LaplaceScratch) / 24 (about 31,000 here) cost no extra RAM.
#ifndef SARRT_MAX_CELLS
#define SARRT_MAX_CELLS 1650
#endif
#ifndef SARRT_MAX_NNZ_L
#define SARRT_MAX_NNZ_L 72000
#endif
#ifndef SARRT_MAX_NODES
#define SARRT_MAX_NODES 16384
#endif
#else
// Host / companion computer: up to 100 x 66 lattices.
#ifndef SARRT_MAX_CELLS
#define SARRT_MAX_CELLS 6600
#endif
#ifndef SARRT_MAX_NNZ_L
#define SARRT_MAX_NNZ_L 600000
#endif
#ifndef SARRT_MAX_NODES
#define SARRT_MAX_NODES 65536
#endif
#endif

#ifndef SARRT_MAX_FIXED
#define SARRT_MAX_FIXED 12
#endif
#ifndef SARRT_MAX_COVARIATES
#define SARRT_MAX_COVARIATES 16
#endif
#ifndef SARRT_MAX_HORIZON
#define SARRT_MAX_HORIZON 20
#endif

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

static_assert(kMaxLatent <= 65535, "row indices of L are 16-bit: latent dimension must fit");

}  // namespace sarrt
