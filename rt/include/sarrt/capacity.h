/* sarrt/capacity.h: the capacity macros of the runtime, plain C (shared by
 * config.hpp and sarrt.h). Each value may be overridden with -DSARRT_MAX_...;
 * the profile (CMake SARRT_PROFILE, which defines SARRT_PROFILE_CORTEX_M7 for
 * cortex_m7) picks the defaults. */
#ifndef SARRT_CAPACITY_H
#define SARRT_CAPACITY_H

#if defined(SARRT_PROFILE_CORTEX_M7)
/* STM32H7 class: about 1 MiB SRAM. Sized for the paper's 50 x 33 lattice */
/* (data/missions/bayreuth.toml: 1650 cells, nnz(L) 70112 and 66805 per */
/* part) so that sizeof(Workspace) plus stack fits 1 MiB; with 1700 / 90000 */
/* / 4096 it was 1,256,032 bytes. See targets/README.md. The planner's node */
/* pool shares the scratch union with the inference (rt.hpp), so nodes up to */
/* sizeof(LaplaceScratch) / 24 (about 31,000 here) cost no extra RAM. */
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
/* Host / companion computer: up to 100 x 66 lattices. */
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

#endif /* SARRT_CAPACITY_H */
