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

/* Upper bounds of sizeof(sarrt::Workspace) per profile, on 32- and 64-bit
 * targets (checked by static_assert in rt/src/capi.cpp for the profile the
 * library is built with; valid only without SARRT_MAX_* overrides). */
#define SARRT_WORKSPACE_SIZE_HOST 6434816u
#define SARRT_WORKSPACE_SIZE_CORTEX_M7 991232u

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
#define SARRT_WORKSPACE_SIZE SARRT_WORKSPACE_SIZE_CORTEX_M7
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
#define SARRT_WORKSPACE_SIZE SARRT_WORKSPACE_SIZE_HOST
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

#endif /* SARRT_CAPACITY_H */
