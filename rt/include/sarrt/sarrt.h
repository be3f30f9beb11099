// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
/* sarrt.h: plain C API over the runtime (rt.hpp), for C firmware.
 *
 * Link: libsarrt.a plus the C++ runtime's math library: `-lsarrt -lm`
 * (rt uses no exceptions, RTTI or heap, so no -lstdc++ is needed with gcc for
 * the runtime itself; link with g++ if your toolchain wants it).
 *
 * Memory: the caller owns the runtime's memory: either one workspace of at
 * least sarrt_workspace_size() bytes (compile time: SARRT_WORKSPACE_SIZE,
 * exact for this capacity profile on 32- and 64-bit targets), aligned to
 * sarrt_workspace_align() (SARRT_WORKSPACE_ALIGN), typically a static array;
 * or one region per piece (sarrt_init_regions; sizes from
 * sarrt_memory_requirements or the SARRT_PIECE_* macros of capacity.h).
 * It need not be zeroed: a workspace that sarrt_init built is recognised by a
 * magic value and a checksum of its state header, so every call on memory
 * that sarrt_init did not build (whatever its bytes, also after a failed
 * sarrt_init on such memory) returns SARRT_NOT_INITIALIZED (accessors: their
 * "none" value). Relocation: between calls a workspace from sarrt_init may
 * be copied to another suitably aligned buffer and used there; regions from
 * sarrt_init_regions must not move; the pack must not move.
 *
 * Threading and interrupts: calls on one workspace must not overlap (the
 * caller serializes them; an interrupt handler must not call into a
 * workspace whose call it may have interrupted). Calls on distinct
 * workspaces may run concurrently: the library has no global mutable state,
 * takes no lock and never blocks.
 *
 * Failure: no call allocates, blocks past its budget or fails silently;
 * every call returns a status code (0 = ok, the values of sarrt::Status) and
 * a call that fails changes nothing stored. Deterministic with iteration
 * budgets only (deadline_ns = 0).
 */
#ifndef SARRT_H
#define SARRT_H
#include <stddef.h>
#include <stdint.h>

#include "sarrt/capacity.h"
#include "sarrt/version.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
  SARRT_OK = 0,
  SARRT_INVALID_ARGUMENT = 1,
  SARRT_OUT_OF_RANGE = 2,
  SARRT_ALREADY_EXPLORED = 3,
  SARRT_BAD_MAGIC = 10,
  SARRT_BAD_VERSION = 11,
  SARRT_BAD_CHECKSUM = 12,
  SARRT_CORRUPT_PACK = 13,
  SARRT_MISALIGNED = 14,
  SARRT_CAPACITY = 15,
  SARRT_LAYOUT_MISMATCH = 16,
  SARRT_NOT_POSITIVE_DEFINITE = 20,
  SARRT_NO_PROGRESS = 21,
  SARRT_NOT_INITIALIZED = 30,
  SARRT_NO_UNEXPLORED = 31
};

/* Strategies of sarrt_options.strategy. */
enum { SARRT_MCTS = 0, SARRT_MCTS_JUMP = 1, SARRT_GREEDY = 2, SARRT_LAWNMOWER = 3 };
/* Action kinds of sarrt_action.kind. */
enum { SARRT_EXPLORE = 0, SARRT_FLY_THROUGH = 1, SARRT_JUMP = 2 };
/* Outcomes of a bounded computation (not errors). */
enum { SARRT_CONVERGED = 0, SARRT_ITERATION_CAP = 1, SARRT_DEADLINE = 2, SARRT_FAILED_KEPT_LAST = 3 };

/* Workspace size and alignment at compile time: SARRT_WORKSPACE_SIZE (for
 * the profile the including code is compiled with:
 * SARRT_WORKSPACE_SIZE_HOST or SARRT_WORKSPACE_SIZE_CORTEX_M7) and
 * SARRT_WORKSPACE_ALIGN, in sarrt/capacity.h. */

/* Fields are fixed-width; later ones are appended (32 bytes on every target:
 * checked by static_assert in capi.cpp). Fill with sarrt_default_options
 * first, then set what you need. */
typedef struct sarrt_options {
  int32_t strategy;   /* SARRT_MCTS_JUMP by default */
  int32_t horizon;    /* actions per plan, 1..SARRT_MAX_HORIZON (= sarrt_max_horizon()) */
  double exploration; /* UCT constant, finite and >= 0 */
  uint64_t seed;
  /* 0 or 1 (else SARRT_INVALID_ARGUMENT), default 0 (rt.hpp Options):
   * simplified_laplace: skewness-corrected means of eta for the belief map
   * (one more factorization per part and update, optional work in the
   * budget); theta_integration: the belief is E[lambda r q] under the
   * mixture over 9 theta points around the EB estimate, sarrt_eta_sd the
   * mixture's SD, sarrt_eta_mean the location the belief map reads (rt.hpp
   * Options::theta_integration) (up to 8 more Newton runs
   * and selected inverses per part and update, optional work in the
   * budget: a cut design reports SARRT_ITERATION_CAP / SARRT_DEADLINE). */
  int32_t simplified_laplace;
  int32_t theta_integration;
} sarrt_options;

typedef struct sarrt_action {
  int32_t cell;         /* target cell j*nx + i */
  int32_t kind;         /* SARRT_EXPLORE, SARRT_FLY_THROUGH, SARRT_JUMP */
  double expected_cost; /* of the whole plan (person-minutes) */
  int64_t iterations;   /* planner iterations run */
} sarrt_action;

/* One step of a plan: the action and its time window (minutes from now). */
typedef struct sarrt_plan_step {
  int32_t cell;
  int32_t kind;
  double t_start;
  double t_end;
} sarrt_plan_step;

/* The whole plan: steps[0..length), steps[0] is the action to take now. */
typedef struct sarrt_plan_result {
  sarrt_action action;
  int32_t length;
  int32_t outcome; /* SARRT_CONVERGED, SARRT_ITERATION_CAP or SARRT_DEADLINE */
  sarrt_plan_step steps[SARRT_MAX_HORIZON];
} sarrt_plan_result;

/* What sarrt_update did. outcome is the worst of the parts; a part with
 * SARRT_FAILED_KEPT_LAST kept its last good posterior (status still ok). */
typedef struct sarrt_update_report {
  int32_t outcome;
  int32_t part_outcome[2];
  int32_t factorizations[2];
  int32_t observations; /* observations included in the posterior */
} sarrt_update_report;

/* Lattice geometry and georeference of the mission (from the pack). */
typedef struct sarrt_geometry {
  int32_t nx, ny;          /* cells east, north; cell = j*nx + i */
  double hx, hy;           /* cell size (m) */
  double width_m, height_m;
  double origin_x, origin_y; /* south-west corner, CRS below */
  uint32_t epsg;           /* 0 = none */
  int32_t start_cell;
  double speed_mps;
  double cell_area_km2;
} sarrt_geometry;

/* Monotonic nanoseconds; may be NULL when only iteration budgets are used. */
typedef uint64_t (*sarrt_clock_fn)(void* ctx);

size_t sarrt_workspace_size(void);
size_t sarrt_workspace_align(void);
int32_t sarrt_max_horizon(void);
/* Fills *opt with the defaults (MCTSJump, horizon 20, seed 1, corrections off); NULL: nothing. */
void sarrt_default_options(sarrt_options* opt);
/* Static name of a status code; never NULL. */
const char* sarrt_status_name(int status);

/* mem: at least sarrt_workspace_size() bytes aligned to sarrt_workspace_align()
 * (else SARRT_INVALID_ARGUMENT, nothing written). A caller compiled with
 * another capacity profile or other SARRT_MAX_* values than the library gets
 * SARRT_LAYOUT_MISMATCH (sarrt_init passes the caller's SARRT_PROFILE_TAG and
 * SARRT_WORKSPACE_SIZE). pack: 8-byte aligned, must outlive the workspace.
 * opt may be NULL (defaults). Options that sarrt_plan would refuse are
 * refused here (SARRT_INVALID_ARGUMENT). On failure the workspace is as it
 * was (an initialized one stays usable). */
int sarrt_init_profile(void* mem, size_t mem_size, uint32_t profile_tag, size_t caller_workspace_size,
                       const void* pack, size_t pack_len, const sarrt_options* opt);
static inline int sarrt_init(void* mem, size_t mem_size, const void* pack, size_t pack_len, const sarrt_options* opt) {
  return sarrt_init_profile(mem, mem_size, SARRT_PROFILE_TAG, SARRT_WORKSPACE_SIZE, pack, pack_len, opt);
}

/* Caller-provided memory regions (rt.hpp Memory): one region per piece, so
 * that each piece can go into a RAM block of its own. */
enum {
  SARRT_PIECE_STATE = 0,       /* the state; also the workspace handle */
  SARRT_PIECE_PART_DATA = 1,   /* observations */
  SARRT_PIECE_POSTERIORS = 2,  /* posteriors */
  SARRT_PIECE_BELIEF = 3,      /* belief map and explored flags */
  SARRT_PIECE_SCRATCH = 4,     /* inference work vectors */
  SARRT_PIECE_FACTOR_SEG0 = 5, /* factor values before the split column; the planner's tree */
  SARRT_PIECE_FACTOR_SEG1 = 6  /* factor values from the split column on (may be empty) */
};
typedef struct sarrt_region {
  void* base;
  size_t bytes;
} sarrt_region;
typedef struct sarrt_piece_size {
  size_t bytes;
  size_t align;
} sarrt_piece_size;
/* Sizes per piece (rt.hpp memory_requirements): pack NULL gives this
 * profile's capacity (= the SARRT_PIECE_<NAME>_BYTES macros of capacity.h;
 * compile time for another profile: SARRT_PIECE_<NAME>_BYTES_CORTEX_M7 /
 * _HOST), else what this pack needs (the pack's status if it is refused). */
int sarrt_memory_requirements(const void* pack, size_t pack_len, sarrt_piece_size out[SARRT_NUM_PIECES]);
/* As sarrt_memory_requirements for a pack with segment 0 of seg0_bytes. */
int sarrt_memory_requirements_split(const void* pack, size_t pack_len, size_t seg0_bytes,
                                    sarrt_piece_size out[SARRT_NUM_PIECES]);
/* init in regions: each base non-NULL and SARRT_PIECE_ALIGN-aligned (the
 * factor segment 1 may be {NULL, 0} when segment 0 holds every value), each
 * at least what the pack needs, none overlapping another; else
 * SARRT_INVALID_ARGUMENT and nothing written (a mission already in these
 * regions stays usable bit for bit, also after a refused pack or options).
 * On success *ws is the workspace for every other call (the state region).
 * The regions must not move: a state region copied elsewhere is not
 * initialized there (SARRT_NOT_INITIALIZED). */
int sarrt_init_regions_profile(const sarrt_region regions[SARRT_NUM_PIECES], uint32_t profile_tag, const void* pack,
                               size_t pack_len, const sarrt_options* opt, void** ws);
static inline int sarrt_init_regions(const sarrt_region regions[SARRT_NUM_PIECES], const void* pack, size_t pack_len,
                                     const sarrt_options* opt, void** ws) {
  return sarrt_init_regions_profile(regions, SARRT_PROFILE_TAG, pack, pack_len, opt, ws);
}
/* explored_fraction in (0, 1] scales the exposure (1 = the whole cell). */
int sarrt_observe(void* ws, int32_t cell, double detected, double injured, double explored_fraction);
int sarrt_move_to(void* ws, int32_t cell);
/* report may be NULL. */
int sarrt_update(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
                 sarrt_update_report* report);
int sarrt_plan(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
               sarrt_action* out);
/* As sarrt_plan, with every step of the plan. */
int sarrt_plan_steps(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
                     sarrt_plan_result* out);

/* Pack scrub (sarrt/scrub.hpp): advances the CRC pass over the pack by at
 * most max_bytes bytes (0: only reports). SARRT_OK while every completed
 * pass matched; SARRT_CORRUPT_PACK once one did not, or once update/plan
 * found the pack changed: from then on observe, move_to, update and plan
 * return SARRT_CORRUPT_PACK and the last belief stays readable, until a
 * successful sarrt_init. passes (may be NULL) receives the number of clean
 * passes completed since init. */
int sarrt_verify_pack(void* ws, size_t max_bytes, uint32_t* passes);

/* Accessors: on a workspace that is not initialized, or a bad part/cell,
 * they return the stated "none" value (or the status). */
int sarrt_is_initialized(const void* ws);        /* 1 or 0 */
int32_t sarrt_num_cells(const void* ws);          /* -1 if none */
int32_t sarrt_num_parts(const void* ws);          /* 1 or 2; 0 if none */
double sarrt_belief(const void* ws, int32_t cell); /* mu_c (docs/model.md 5); NaN if none */
int sarrt_explored(const void* ws, int32_t cell); /* 1 explored, 0 not or bad cell */
double sarrt_eta_mean(const void* ws, int32_t part, int32_t cell); /* NaN if none */
double sarrt_eta_sd(const void* ws, int32_t part, int32_t cell);   /* NaN if none */
double sarrt_log_ml(const void* ws, int32_t part);                 /* NaN if none */
double sarrt_remaining_expected(const void* ws);                    /* NaN if none; O(N) */
int32_t sarrt_uav_cell(const void* ws);                             /* -1 if none */
/* Status; out untouched on failure. */
int sarrt_theta(const void* ws, int32_t part, double out[2]);
int sarrt_last_outcome(const void* ws, int32_t part, int32_t* out);
int sarrt_get_geometry(const void* ws, sarrt_geometry* out);

#ifdef __cplusplus
}
#endif
#endif /* SARRT_H */
