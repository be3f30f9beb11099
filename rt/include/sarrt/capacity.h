// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
/* sarrt/capacity.h: the capacity macros of the runtime, plain C (shared by
 * config.hpp and sarrt.h). Each value may be overridden with -DSARRT_MAX_...;
 * the profile (CMake SARRT_PROFILE, which defines SARRT_PROFILE_CORTEX_M7 for
 * cortex_m7) picks the defaults. Both profiles' defaults are named here so
 * that host tools can check a pack against either (sar-precompute --profile). */
#ifndef SARRT_CAPACITY_H
#define SARRT_CAPACITY_H

/* STM32H7 class: about 1 MiB SRAM. Sized for the paper's 50 x 33 lattice
 * (data/missions/bayreuth.toml: 1650 cells, nnz(L) 70112 and 66805 per
 * part). The planner's node pool shares the scratch union with the
 * inference (rt.hpp), so it costs no RAM beyond the inference's. See
 * targets/README.md. */
#define SARRT_CORTEX_M7_MAX_CELLS 1650
#define SARRT_CORTEX_M7_MAX_NNZ_L 72000
#define SARRT_CORTEX_M7_MAX_NODES 16384
/* Host / companion computer: up to 100 x 66 lattices. */
#define SARRT_HOST_MAX_CELLS 6600
#define SARRT_HOST_MAX_NNZ_L 600000
#define SARRT_HOST_MAX_NODES 65536

#if defined(SARRT_PROFILE_CORTEX_M7)
#ifndef SARRT_MAX_CELLS
#define SARRT_MAX_CELLS SARRT_CORTEX_M7_MAX_CELLS
#endif
#ifndef SARRT_MAX_NNZ_L
#define SARRT_MAX_NNZ_L SARRT_CORTEX_M7_MAX_NNZ_L
#endif
#ifndef SARRT_MAX_NODES
#define SARRT_MAX_NODES SARRT_CORTEX_M7_MAX_NODES
#endif
#else
#ifndef SARRT_MAX_CELLS
#define SARRT_MAX_CELLS SARRT_HOST_MAX_CELLS
#endif
#ifndef SARRT_MAX_NNZ_L
#define SARRT_MAX_NNZ_L SARRT_HOST_MAX_NNZ_L
#endif
#ifndef SARRT_MAX_NODES
#define SARRT_MAX_NODES SARRT_HOST_MAX_NODES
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
#define SARRT_WORKSPACE_ALIGN 8

/* The pieces of the runtime's memory (rt.hpp Piece, sarrt.h
 * sarrt_init_regions), in bytes, as functions of the capacities: K cells,
 * F fixed effects, Z = nnz(L), M planner nodes, H horizon (latent dimension
 * K + F). Every piece is aligned to SARRT_PIECE_ALIGN. rt checks each
 * formula against the real layout by static_assert (rt/src/capi.cpp, for
 * the profile the library is built with; valid on 32- and 64-bit targets),
 * and memory_requirements(nullptr) / sarrt_memory_requirements(NULL) return
 * exactly these values (CTest test_capi, test_host_runtime). */
#define SARRT_PIECE_ALIGN 8u
#define SARRT_R8_(x) ((((x) + 7u) / 8u) * 8u)
#define SARRT_R4_(x) ((((x) + 3u) / 4u) * 4u)
#define SARRT_MAX_(a, b) ((a) > (b) ? (a) : (b))
#define SARRT_MIN_(a, b) ((a) < (b) ? (a) : (b))
/* State: the fixed state (at most SARRT_STATE_FIXED_BYTES) and the
 * eigenvalue table (nx + ny <= K + 1 doubles). */
#define SARRT_STATE_FIXED_BYTES 1536u
#define SARRT_PIECE_STATE_BYTES_FOR(K) (SARRT_STATE_FIXED_BYTES + 8u * ((K) + 1u))
/* Part data: two headers, the shared visit list, a visited flag per part and
 * cell, and n_c, E_c, m_c per cell (the binomial part's trials are n_c). */
#define SARRT_PART_DATA_HEADER_BYTES 112u
#define SARRT_PIECE_PART_DATA_BYTES_FOR(K) \
  (SARRT_PART_DATA_HEADER_BYTES + SARRT_R8_(4u * (K)) + SARRT_R8_(2u * (K)) + 24u * (K))
#define SARRT_PIECE_POSTERIORS_BYTES_FOR(K, F) (2u * (152u + 8u * ((K) + (F)) + 8u * (F) + 16u * (K)))
#define SARRT_PIECE_BELIEF_BYTES_FOR(K) SARRT_R8_(9u * (K))
#define SARRT_PIECE_SCRATCH_BYTES_FOR(K, F) (40u + SARRT_R8_(20u * ((K) + (F))) + 64u * ((K) + (F)) + 16u * (K))
/* Factor values: K + F + Z doubles; segment 0 also holds the planner's tree. */
#define SARRT_FACTOR_VALUE_BYTES_FOR(K, F, Z) (8u * ((K) + (F) + (Z)))
#define SARRT_SEG0_MIN_BYTES_FOR(K, M, H) \
  (24u * (M) + SARRT_R8_(SARRT_R4_(9u * (K)) + 4u * (K)) + 8192u + 64u + 8u * (H))
/* Segment 0 as proposed: all values if they fit in 448 KiB, else 448 KiB. */
#define SARRT_SEG0_SPLIT_BYTES 458752u
#define SARRT_PIECE_FACTOR_SEG0_BYTES_FOR(K, F, Z, M, H)                   \
  SARRT_MAX_(SARRT_SEG0_MIN_BYTES_FOR(K, M, H),                              \
             SARRT_MIN_(SARRT_FACTOR_VALUE_BYTES_FOR(K, F, Z), SARRT_SEG0_SPLIT_BYTES))
/* Segment 1: the rest, plus one column of slack (the split is at a whole column). */
#define SARRT_PIECE_FACTOR_SEG1_BYTES_FOR(K, F, Z, M, H)                                                  \
  (SARRT_FACTOR_VALUE_BYTES_FOR(K, F, Z) <= SARRT_MAX_(SARRT_SEG0_MIN_BYTES_FOR(K, M, H), SARRT_SEG0_SPLIT_BYTES) \
       ? 0u                                                                                                \
       : SARRT_FACTOR_VALUE_BYTES_FOR(K, F, Z) -                                                           \
             SARRT_MAX_(SARRT_SEG0_MIN_BYTES_FOR(K, M, H), SARRT_SEG0_SPLIT_BYTES) + 8u * ((K) + (F)))
/* One Workspace (init(Workspace&), sarrt_init): every piece, the factor values in one segment. */
#define SARRT_WORKSPACE_SIZE_FOR(K, F, Z, M, H)                                                  \
  (SARRT_PIECE_STATE_BYTES_FOR(K) + SARRT_PIECE_PART_DATA_BYTES_FOR(K) +                         \
   SARRT_PIECE_POSTERIORS_BYTES_FOR(K, F) + SARRT_PIECE_BELIEF_BYTES_FOR(K) +                    \
   SARRT_PIECE_SCRATCH_BYTES_FOR(K, F) +                                                          \
   SARRT_MAX_(SARRT_SEG0_MIN_BYTES_FOR(K, M, H), SARRT_FACTOR_VALUE_BYTES_FOR(K, F, Z)))

/* Per profile (the defaults above; SARRT_MAX_FIXED and SARRT_MAX_HORIZON as set). */
#define SARRT_PIECE_STATE_BYTES_CORTEX_M7 SARRT_PIECE_STATE_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS)
#define SARRT_PIECE_PART_DATA_BYTES_CORTEX_M7 SARRT_PIECE_PART_DATA_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS)
#define SARRT_PIECE_POSTERIORS_BYTES_CORTEX_M7 SARRT_PIECE_POSTERIORS_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_MAX_FIXED)
#define SARRT_PIECE_BELIEF_BYTES_CORTEX_M7 SARRT_PIECE_BELIEF_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS)
#define SARRT_PIECE_SCRATCH_BYTES_CORTEX_M7 SARRT_PIECE_SCRATCH_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_MAX_FIXED)
#define SARRT_PIECE_FACTOR_SEG0_BYTES_CORTEX_M7                                                   \
  SARRT_PIECE_FACTOR_SEG0_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_MAX_FIXED, SARRT_CORTEX_M7_MAX_NNZ_L, \
                                    SARRT_CORTEX_M7_MAX_NODES, SARRT_MAX_HORIZON)
#define SARRT_PIECE_FACTOR_SEG1_BYTES_CORTEX_M7                                                   \
  SARRT_PIECE_FACTOR_SEG1_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_MAX_FIXED, SARRT_CORTEX_M7_MAX_NNZ_L, \
                                    SARRT_CORTEX_M7_MAX_NODES, SARRT_MAX_HORIZON)
#define SARRT_WORKSPACE_SIZE_CORTEX_M7                                                          \
  SARRT_WORKSPACE_SIZE_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_MAX_FIXED, SARRT_CORTEX_M7_MAX_NNZ_L, \
                           SARRT_CORTEX_M7_MAX_NODES, SARRT_MAX_HORIZON)
#define SARRT_PIECE_STATE_BYTES_HOST SARRT_PIECE_STATE_BYTES_FOR(SARRT_HOST_MAX_CELLS)
#define SARRT_PIECE_PART_DATA_BYTES_HOST SARRT_PIECE_PART_DATA_BYTES_FOR(SARRT_HOST_MAX_CELLS)
#define SARRT_PIECE_POSTERIORS_BYTES_HOST SARRT_PIECE_POSTERIORS_BYTES_FOR(SARRT_HOST_MAX_CELLS, SARRT_MAX_FIXED)
#define SARRT_PIECE_BELIEF_BYTES_HOST SARRT_PIECE_BELIEF_BYTES_FOR(SARRT_HOST_MAX_CELLS)
#define SARRT_PIECE_SCRATCH_BYTES_HOST SARRT_PIECE_SCRATCH_BYTES_FOR(SARRT_HOST_MAX_CELLS, SARRT_MAX_FIXED)
#define SARRT_PIECE_FACTOR_SEG0_BYTES_HOST                                                             \
  SARRT_PIECE_FACTOR_SEG0_BYTES_FOR(SARRT_HOST_MAX_CELLS, SARRT_MAX_FIXED, SARRT_HOST_MAX_NNZ_L, SARRT_HOST_MAX_NODES, \
                                    SARRT_MAX_HORIZON)
#define SARRT_PIECE_FACTOR_SEG1_BYTES_HOST                                                             \
  SARRT_PIECE_FACTOR_SEG1_BYTES_FOR(SARRT_HOST_MAX_CELLS, SARRT_MAX_FIXED, SARRT_HOST_MAX_NNZ_L, SARRT_HOST_MAX_NODES, \
                                    SARRT_MAX_HORIZON)
#define SARRT_WORKSPACE_SIZE_HOST                                                                   \
  SARRT_WORKSPACE_SIZE_FOR(SARRT_HOST_MAX_CELLS, SARRT_MAX_FIXED, SARRT_HOST_MAX_NNZ_L, SARRT_HOST_MAX_NODES, \
                           SARRT_MAX_HORIZON)

/* The build's own profile (with any SARRT_MAX_* overrides). */
#define SARRT_PIECE_STATE_BYTES SARRT_PIECE_STATE_BYTES_FOR(SARRT_MAX_CELLS)
#define SARRT_PIECE_PART_DATA_BYTES SARRT_PIECE_PART_DATA_BYTES_FOR(SARRT_MAX_CELLS)
#define SARRT_PIECE_POSTERIORS_BYTES SARRT_PIECE_POSTERIORS_BYTES_FOR(SARRT_MAX_CELLS, SARRT_MAX_FIXED)
#define SARRT_PIECE_BELIEF_BYTES SARRT_PIECE_BELIEF_BYTES_FOR(SARRT_MAX_CELLS)
#define SARRT_PIECE_SCRATCH_BYTES SARRT_PIECE_SCRATCH_BYTES_FOR(SARRT_MAX_CELLS, SARRT_MAX_FIXED)
#define SARRT_PIECE_FACTOR_SEG0_BYTES \
  SARRT_PIECE_FACTOR_SEG0_BYTES_FOR(SARRT_MAX_CELLS, SARRT_MAX_FIXED, SARRT_MAX_NNZ_L, SARRT_MAX_NODES, SARRT_MAX_HORIZON)
#define SARRT_PIECE_FACTOR_SEG1_BYTES \
  SARRT_PIECE_FACTOR_SEG1_BYTES_FOR(SARRT_MAX_CELLS, SARRT_MAX_FIXED, SARRT_MAX_NNZ_L, SARRT_MAX_NODES, SARRT_MAX_HORIZON)
#define SARRT_WORKSPACE_SIZE \
  SARRT_WORKSPACE_SIZE_FOR(SARRT_MAX_CELLS, SARRT_MAX_FIXED, SARRT_MAX_NNZ_L, SARRT_MAX_NODES, SARRT_MAX_HORIZON)
#define SARRT_NUM_PIECES 7

/* The profile tag init compares (rt.hpp kProfileTag): 1 = host, 2 =
 * cortex_m7, plus 16 * the pointer size. */
#if defined(SARRT_PROFILE_CORTEX_M7)
#define SARRT_PROFILE_ID 2u
#else
#define SARRT_PROFILE_ID 1u
#endif
#define SARRT_PROFILE_TAG (SARRT_PROFILE_ID + 16u * (unsigned)sizeof(void*))

#endif /* SARRT_CAPACITY_H */
