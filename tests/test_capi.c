// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
/* The C API, exercised from C: load the demo pack, refuse bad input, run a
 * few search steps, check the belief of explored cells drops to 0, the
 * update report, the accessors, the geometry and the plan steps, and that
 * garbage memory (0x00, 0x01, 0x7F, 0xFF fills, also after a failed init on
 * it) is never taken for an initialized workspace. Prints
 * "N passed, N failed" and exits non-zero on any failure. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sarrt/sarrt.h"

static int passed = 0, failed = 0;
#define CHECK(cond)                                              \
  do {                                                           \
    if (cond) {                                                  \
      ++passed;                                                  \
    } else {                                                     \
      ++failed;                                                  \
      fprintf(stderr, "%s:%d: CHECK(%s)\n", __FILE__, __LINE__, #cond); \
    }                                                            \
  } while (0)

static uint64_t* read_file(const char* path, size_t* len) {
  FILE* f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  uint64_t* buf = (uint64_t*)calloc((size_t)n / 8 + 1, 8); /* 8-byte aligned */
  if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) { free(buf); buf = NULL; }
  fclose(f);
  *len = (size_t)n;
  return buf;
}

/* Every call on memory that sarrt_init did not build says so. */
static void check_not_initialized(void* ws) {
  sarrt_action a;
  sarrt_plan_result pr;
  sarrt_update_report rep;
  sarrt_geometry g;
  double th[2] = {7.0, 7.0};
  int32_t out = 9;
  CHECK(sarrt_is_initialized(ws) == 0);
  CHECK(sarrt_observe(ws, 0, 1, 0, 1.0) == SARRT_NOT_INITIALIZED);
  CHECK(sarrt_move_to(ws, 0) == SARRT_NOT_INITIALIZED);
  CHECK(sarrt_update(ws, 5, 0, NULL, NULL, &rep) == SARRT_NOT_INITIALIZED);
  CHECK(sarrt_plan(ws, 5, 0, NULL, NULL, &a) == SARRT_NOT_INITIALIZED);
  CHECK(sarrt_plan_steps(ws, 5, 0, NULL, NULL, &pr) == SARRT_NOT_INITIALIZED);
  CHECK(sarrt_num_cells(ws) == -1);
  CHECK(sarrt_num_parts(ws) == 0);
  CHECK(sarrt_uav_cell(ws) == -1);
  CHECK(isnan(sarrt_belief(ws, 0)));
  CHECK(sarrt_explored(ws, 0) == 0);
  CHECK(isnan(sarrt_eta_mean(ws, 0, 0)) && isnan(sarrt_eta_sd(ws, 0, 0)) && isnan(sarrt_log_ml(ws, 0)));
  CHECK(isnan(sarrt_remaining_expected(ws)));
  CHECK(sarrt_theta(ws, 0, th) == SARRT_NOT_INITIALIZED && th[0] == 7.0);
  CHECK(sarrt_last_outcome(ws, 0, &out) == SARRT_NOT_INITIALIZED && out == 9);
  CHECK(sarrt_get_geometry(ws, &g) == SARRT_NOT_INITIALIZED);
}

/* A static workspace sized by the compile-time constant (C99: a union for the alignment). */
static union {
  unsigned char bytes[SARRT_WORKSPACE_SIZE];
  double align_d;
  uint64_t align_u;
} g_static_ws;

/* A few search steps; returns a hash of the plan cells and beliefs. */
static uint64_t mission_hash(void* ws, int steps) {
  uint64_t h = 1469598103934665603ull;
  int32_t n = sarrt_num_cells(ws), c;
  int step;
  for (step = 0; step < steps; ++step) {
    sarrt_action a;
    if (sarrt_plan(ws, 500, 0, NULL, NULL, &a) != SARRT_OK) return 0;
    h = (h ^ (uint64_t)(uint32_t)a.cell) * 1099511628211ull;
    if (a.kind == SARRT_FLY_THROUGH) {
      if (sarrt_move_to(ws, a.cell) != SARRT_OK) return 0;
      continue;
    }
    if (sarrt_observe(ws, a.cell, (double)(step % 3), (double)(step % 3 == 2), 1.0) != SARRT_OK) return 0;
    if (sarrt_update(ws, 10, 0, NULL, NULL, NULL) != SARRT_OK) return 0;
  }
  for (c = 0; c < n; ++c) {
    double b = sarrt_belief(ws, c);
    uint64_t u;
    memcpy(&u, &b, sizeof u);
    h = (h ^ u) * 1099511628211ull;
  }
  return h;
}

/* The regions API: sizes equal the macros (capacity) or fit the pack, a
 * mission in regions runs bit for bit as in one workspace, bad regions are
 * refused with nothing written, and a moved state region is not initialized. */
static void check_regions(const void* pack, size_t len) {
  static const size_t macro[SARRT_NUM_PIECES] = {SARRT_PIECE_STATE_BYTES,      SARRT_PIECE_PART_DATA_BYTES,
                                                 SARRT_PIECE_POSTERIORS_BYTES, SARRT_PIECE_BELIEF_BYTES,
                                                 SARRT_PIECE_SCRATCH_BYTES,    SARRT_PIECE_FACTOR_SEG0_BYTES,
                                                 SARRT_PIECE_FACTOR_SEG1_BYTES};
  sarrt_piece_size cap[SARRT_NUM_PIECES], need[SARRT_NUM_PIECES];
  sarrt_region r[SARRT_NUM_PIECES], bad[SARRT_NUM_PIECES];
  void* block[SARRT_NUM_PIECES];
  void *ws = NULL, *out = NULL, *one;
  uint64_t h_regions, h_one;
  int k;
  CHECK(sarrt_memory_requirements(NULL, 0, cap) == SARRT_OK);
  for (k = 0; k < SARRT_NUM_PIECES; ++k) CHECK(cap[k].bytes == macro[k] && cap[k].align == SARRT_PIECE_ALIGN);
  CHECK(sarrt_memory_requirements(pack, len, NULL) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_memory_requirements(pack, len, need) == SARRT_OK);
  for (k = 0; k < SARRT_NUM_PIECES; ++k) {
    CHECK(need[k].bytes <= cap[k].bytes);
    block[k] = malloc(need[k].bytes + 8);
    memset(block[k], 0x6B, need[k].bytes + 8);
    r[k].base = need[k].bytes ? block[k] : NULL;
    r[k].bytes = need[k].bytes;
  }
  CHECK(sarrt_init_regions(r, pack, len, NULL, NULL) == SARRT_INVALID_ARGUMENT);
  memcpy(bad, r, sizeof bad);
  bad[SARRT_PIECE_BELIEF].bytes -= 8;
  CHECK(sarrt_init_regions(bad, pack, len, NULL, &out) == SARRT_INVALID_ARGUMENT);
  memcpy(bad, r, sizeof bad);
  bad[SARRT_PIECE_SCRATCH].base = (unsigned char*)bad[SARRT_PIECE_SCRATCH].base + 4;
  CHECK(sarrt_init_regions(bad, pack, len, NULL, &out) == SARRT_INVALID_ARGUMENT);
  memcpy(bad, r, sizeof bad);
  bad[SARRT_PIECE_POSTERIORS].base = bad[SARRT_PIECE_PART_DATA].base;
  CHECK(sarrt_init_regions(bad, pack, len, NULL, &out) == SARRT_INVALID_ARGUMENT);
  CHECK(out == NULL);
  CHECK(((unsigned char*)block[SARRT_PIECE_STATE])[0] == 0x6B && ((unsigned char*)block[SARRT_PIECE_BELIEF])[0] == 0x6B);
  CHECK(sarrt_init_regions(r, pack, len, NULL, &ws) == SARRT_OK);
  CHECK(ws == block[SARRT_PIECE_STATE]);
  h_regions = mission_hash(ws, 6);
  one = aligned_alloc(sarrt_workspace_align(), sarrt_workspace_size());
  CHECK(sarrt_init(one, sarrt_workspace_size(), pack, len, NULL) == SARRT_OK);
  h_one = mission_hash(one, 6);
  CHECK(h_regions != 0 && h_regions == h_one);
  {
    /* Moved: not initialized at the new place, still fine at the old one. */
    void* moved = malloc(need[SARRT_PIECE_STATE].bytes);
    memcpy(moved, ws, need[SARRT_PIECE_STATE].bytes);
    CHECK(sarrt_is_initialized(moved) == 0 && sarrt_num_cells(moved) == -1);
    CHECK(sarrt_is_initialized(ws) == 1);
    free(moved);
  }
  free(one);
  for (k = 0; k < SARRT_NUM_PIECES; ++k) free(block[k]);
}

/* The inference options from C (sarrt_options.simplified_laplace,
 * .theta_integration): three workspaces on the same observations, one with
 * the defaults, one with each option. Both options keep theta and the log
 * ML bit for bit; the corrected means move eta_mean (not eta_sd); the theta
 * integration widens eta_sd on average and changes the belief. Values other
 * than 0 / 1 are refused. */
static void check_inference_options(const void* pack, size_t len) {
  const size_t sz = (sarrt_workspace_size() + sarrt_workspace_align() - 1) / sarrt_workspace_align() *
                    sarrt_workspace_align();
  void* w[3];
  sarrt_options o[3];
  int k, c, step;
  double d_mean = 0.0, d_sd_sla = 0.0, sd_ratio = 0.0, d_mu = 0.0;
  for (k = 0; k < 3; ++k) {
    w[k] = aligned_alloc(sarrt_workspace_align(), sz);
    sarrt_default_options(&o[k]);
    CHECK(o[k].simplified_laplace == 0 && o[k].theta_integration == 0);
  }
  o[0].simplified_laplace = 2;
  CHECK(sarrt_init(w[0], sz, pack, len, &o[0]) == SARRT_INVALID_ARGUMENT);
  o[0].simplified_laplace = 0;
  o[0].theta_integration = -1;
  CHECK(sarrt_init(w[0], sz, pack, len, &o[0]) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_is_initialized(w[0]) == 0);
  o[0].theta_integration = 0;
  o[1].simplified_laplace = 1;
  o[2].theta_integration = 1;
  for (k = 0; k < 3; ++k) CHECK(sarrt_init(w[k], sz, pack, len, &o[k]) == SARRT_OK);
  const int32_t n = sarrt_num_cells(w[0]);
  for (step = 0; step < 12; ++step) {
    const int32_t cell = (step * 23 + 5) % n;
    const double det = (double)(step % 3), inj = step % 4 == 0 ? 1.0 : 0.0;
    for (k = 0; k < 3; ++k) {
      CHECK(sarrt_observe(w[k], cell, det, det > 0 ? inj : 0.0, 1.0) == SARRT_OK);
      CHECK(sarrt_update(w[k], 60, 0, NULL, NULL, NULL) == SARRT_OK);
    }
    for (k = 1; k < 3; ++k) {
      double t0[2], tk[2];
      CHECK(sarrt_theta(w[0], 0, t0) == SARRT_OK && sarrt_theta(w[k], 0, tk) == SARRT_OK);
      CHECK(t0[0] == tk[0] && t0[1] == tk[1]);
      CHECK(sarrt_log_ml(w[0], 0) == sarrt_log_ml(w[k], 0));
    }
  }
  for (c = 0; c < n; ++c) {
    d_mean = fmax(d_mean, fabs(sarrt_eta_mean(w[1], 0, c) - sarrt_eta_mean(w[0], 0, c)));
    d_sd_sla = fmax(d_sd_sla, fabs(sarrt_eta_sd(w[1], 0, c) - sarrt_eta_sd(w[0], 0, c)));
    sd_ratio += sarrt_eta_sd(w[2], 0, c) / sarrt_eta_sd(w[0], 0, c) / n;
    d_mu += fabs(sarrt_belief(w[2], c) - sarrt_belief(w[0], c));
  }
  printf("inference options: max |d eta_mean| (simplified Laplace) %.4f, mean sd ratio (theta integration) %.4f, "
         "belief L1 change %.4f of %.4f\n",
         d_mean, sd_ratio, d_mu, sarrt_remaining_expected(w[0]));
  CHECK(d_mean > 1e-3);
  CHECK(d_sd_sla == 0.0);
  CHECK(sd_ratio > 1.01);
  CHECK(d_mu > 0.01 * sarrt_remaining_expected(w[0]));
  for (k = 0; k < 3; ++k) free(w[k]);
}

/* A caller compiled with another profile: SARRT_LAYOUT_MISMATCH, not a size error. */
static void check_profile_mismatch(const void* pack, size_t len) {
  void* ws = aligned_alloc(sarrt_workspace_align(), sarrt_workspace_size());
  sarrt_region r[SARRT_NUM_PIECES];
  void* out = NULL;
  memset(r, 0, sizeof r);
#if defined(SARRT_PROFILE_CORTEX_M7)
  const uint32_t other_tag = 1u + 16u * (uint32_t)sizeof(void*);
  const size_t other_size = SARRT_WORKSPACE_SIZE_HOST;
#else
  const uint32_t other_tag = 2u + 16u * (uint32_t)sizeof(void*);
  const size_t other_size = SARRT_WORKSPACE_SIZE_CORTEX_M7;
#endif
  CHECK(sarrt_init_profile(ws, sarrt_workspace_size(), other_tag, other_size, pack, len, NULL) == SARRT_LAYOUT_MISMATCH);
  CHECK(sarrt_init_profile(ws, other_size, SARRT_PROFILE_TAG, other_size, pack, len, NULL) == SARRT_LAYOUT_MISMATCH);
  CHECK(sarrt_init_profile(ws, sarrt_workspace_size(), SARRT_PROFILE_TAG, SARRT_WORKSPACE_SIZE, pack, len, NULL) == SARRT_OK);
  CHECK(sarrt_init_regions_profile(r, other_tag, pack, len, NULL, &out) == SARRT_LAYOUT_MISMATCH);
  free(ws);
}

int main(int argc, char** argv) {
  if (argc < 2) { fprintf(stderr, "usage: test_capi PACK\n"); return 2; }
  size_t len = 0;
  uint64_t* pack = read_file(argv[1], &len);
  if (!pack) { fprintf(stderr, "cannot read %s\n", argv[1]); return 2; }
  void* ws = aligned_alloc(sarrt_workspace_align(),
                           (sarrt_workspace_size() + sarrt_workspace_align() - 1) / sarrt_workspace_align() * sarrt_workspace_align());
  CHECK(ws != NULL);
  memset(ws, 0, sarrt_workspace_size());

  CHECK(sarrt_workspace_size() == SARRT_WORKSPACE_SIZE);
  CHECK(sarrt_workspace_align() == SARRT_WORKSPACE_ALIGN);
  CHECK(sarrt_max_horizon() == SARRT_MAX_HORIZON);
  {
    static const int fills[] = {0x00, 0x01, 0x7F, 0xFF};
    int f;
    for (f = 0; f < 4; ++f) {
      memset(ws, fills[f], sarrt_workspace_size());
      check_not_initialized(ws);
      ((unsigned char*)pack)[len / 3] ^= 0x08; /* a failed init on garbage memory */
      CHECK(sarrt_init(ws, sarrt_workspace_size(), pack, len, NULL) == SARRT_BAD_CHECKSUM);
      ((unsigned char*)pack)[len / 3] ^= 0x08;
      check_not_initialized(ws);
    }
  }
  memset(ws, 0, sarrt_workspace_size());
  CHECK(sarrt_num_cells(ws) == -1);
  CHECK(sarrt_observe(ws, 0, 1, 0, 1.0) == SARRT_NOT_INITIALIZED);
  CHECK(sarrt_init(ws, sarrt_workspace_size() - 1, pack, len, NULL) == SARRT_INVALID_ARGUMENT);
  /* A flipped byte fails the checksum. */
  ((unsigned char*)pack)[len / 2] ^= 0x40;
  CHECK(sarrt_init(ws, sarrt_workspace_size(), pack, len, NULL) == SARRT_BAD_CHECKSUM);
  ((unsigned char*)pack)[len / 2] ^= 0x40;

  sarrt_options opt;
  sarrt_default_options(&opt);
  CHECK(opt.strategy == SARRT_MCTS_JUMP && opt.horizon == 20);
  CHECK(sizeof(sarrt_options) == 32);
  check_inference_options(pack, len);
  /* Options plan would refuse are refused by init. */
  opt.horizon = sarrt_max_horizon() + 1;
  CHECK(sarrt_init(ws, sarrt_workspace_size(), pack, len, &opt) == SARRT_INVALID_ARGUMENT);
  opt.horizon = 20;
  opt.exploration = INFINITY;
  CHECK(sarrt_init(ws, sarrt_workspace_size(), pack, len, &opt) == SARRT_INVALID_ARGUMENT);
  sarrt_default_options(&opt);
  CHECK(sarrt_is_initialized(ws) == 0);
  /* The compile-time size is enough. */
  CHECK(sarrt_init(g_static_ws.bytes, sizeof g_static_ws.bytes, pack, len, NULL) == SARRT_OK);
  CHECK(sarrt_num_cells(g_static_ws.bytes) == 280);
  CHECK(sarrt_init(ws, sarrt_workspace_size(), pack, len, &opt) == SARRT_OK);
  const int32_t n = sarrt_num_cells(ws);
  CHECK(n == 280);
  CHECK(strcmp(sarrt_status_name(SARRT_BAD_CHECKSUM), "pack checksum mismatch") == 0);

  /* Bad observations change nothing. */
  CHECK(sarrt_observe(ws, n, 1, 0, 1.0) == SARRT_OUT_OF_RANGE);
  CHECK(sarrt_observe(ws, -1, 1, 0, 1.0) == SARRT_OUT_OF_RANGE);
  CHECK(sarrt_observe(ws, 5, NAN, 0, 1.0) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_observe(ws, 5, -1, 0, 1.0) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_observe(ws, 5, 2, 3, 1.0) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_observe(ws, 5, 1.5, 0, 1.0) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_observe(ws, 5, 1, 0, 0.0) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_observe(ws, 5, 1, 0, 1.5) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_observe(ws, 5, 1, 0, NAN) == SARRT_INVALID_ARGUMENT);
  CHECK(sarrt_belief(ws, 5) > 0.0);
  CHECK(isnan(sarrt_belief(ws, n)));
  CHECK(sarrt_explored(ws, 5) == 0);
  CHECK(sarrt_num_parts(ws) == 2);

  /* Geometry and accessors. */
  {
    sarrt_geometry g;
    double th[2];
    int32_t oc = -1;
    CHECK(sarrt_get_geometry(ws, &g) == SARRT_OK);
    CHECK(g.nx * g.ny == n && g.hx > 0.0 && g.hy > 0.0 && g.start_cell >= 0 && g.start_cell < n);
    CHECK(fabs(g.cell_area_km2 - g.hx * g.hy * 1e-6) <= 1e-15 * g.cell_area_km2);
    CHECK(sarrt_get_geometry(ws, NULL) == SARRT_INVALID_ARGUMENT);
    CHECK(sarrt_theta(ws, 0, th) == SARRT_OK && isfinite(th[0]) && isfinite(th[1]));
    CHECK(sarrt_theta(ws, 2, th) == SARRT_OUT_OF_RANGE);
    CHECK(sarrt_last_outcome(ws, 1, &oc) == SARRT_OK && oc == SARRT_ITERATION_CAP);
    CHECK(isfinite(sarrt_log_ml(ws, 0)) && isnan(sarrt_log_ml(ws, 2)));
    CHECK(sarrt_eta_sd(ws, 0, 5) > 0.0 && isnan(sarrt_eta_sd(ws, 0, n)));
    CHECK(isfinite(sarrt_eta_mean(ws, 1, 5)));
    CHECK(sarrt_uav_cell(ws) == g.start_cell);
  }

  /* The whole plan. */
  {
    sarrt_plan_result pr;
    int k, ok = 1;
    CHECK(sarrt_plan_steps(ws, 500, 0, NULL, NULL, &pr) == SARRT_OK);
    CHECK(pr.length >= 1 && pr.length <= opt.horizon);
    CHECK(pr.steps[0].cell == pr.action.cell && pr.steps[0].kind == pr.action.kind);
    for (k = 0; k < pr.length; ++k)
      if (pr.steps[k].cell < 0 || pr.steps[k].cell >= n || !(pr.steps[k].t_end >= pr.steps[k].t_start)) ok = 0;
    for (k = pr.length; k < SARRT_MAX_HORIZON; ++k)
      if (pr.steps[k].cell != -1) ok = 0;
    CHECK(ok);
    CHECK(pr.outcome == SARRT_CONVERGED || pr.outcome == SARRT_ITERATION_CAP);
  }

  /* A few steps of the search loop. */
  int steps_ok = 1, observed = 0;
  double remaining_before = sarrt_remaining_expected(ws);
  for (int step = 0; step < 8; ++step) {
    sarrt_action a;
    int rc = sarrt_plan(ws, 2000, 0, NULL, NULL, &a);
    if (rc != SARRT_OK) { fprintf(stderr, "plan: %s\n", sarrt_status_name(rc)); steps_ok = 0; break; }
    if (a.cell < 0 || a.cell >= n) { steps_ok = 0; break; }
    if (a.kind == SARRT_FLY_THROUGH) {
      if (sarrt_move_to(ws, a.cell) != SARRT_OK) steps_ok = 0;
      continue;
    }
    const double before = sarrt_belief(ws, a.cell);
    if (!(before >= 0.0)) steps_ok = 0;
    rc = sarrt_observe(ws, a.cell, (double)(step % 3), (double)(step % 3 == 2), step == 3 ? 0.5 : 1.0);
    if (rc != SARRT_OK) { fprintf(stderr, "observe %d: %s\n", a.cell, sarrt_status_name(rc)); steps_ok = 0; break; }
    ++observed;
    if (sarrt_belief(ws, a.cell) != 0.0 || sarrt_explored(ws, a.cell) != 1) steps_ok = 0;
    if (sarrt_observe(ws, a.cell, 0, 0, 1.0) != SARRT_ALREADY_EXPLORED) steps_ok = 0;
    {
      sarrt_update_report rep;
      int32_t o0 = -1, o1 = -1;
      rep.outcome = -1;
      if (sarrt_update(ws, 10, 0, NULL, NULL, step % 2 ? &rep : NULL) != SARRT_OK) { steps_ok = 0; break; }
      if (step % 2) {
        if (rep.observations != observed) steps_ok = 0;
        if (sarrt_last_outcome(ws, 0, &o0) != SARRT_OK || sarrt_last_outcome(ws, 1, &o1) != SARRT_OK) steps_ok = 0;
        if (rep.part_outcome[0] != o0 || rep.part_outcome[1] != o1) steps_ok = 0;
        if (rep.outcome < SARRT_CONVERGED || rep.outcome > SARRT_FAILED_KEPT_LAST) steps_ok = 0;
        if (rep.outcome < o0 || rep.outcome < o1 || rep.factorizations[0] < 1) steps_ok = 0;
      }
    }
  }
  CHECK(steps_ok);
  CHECK(observed > 0 && sarrt_remaining_expected(ws) < remaining_before);
  CHECK(sarrt_update(ws, 0, 0, NULL, NULL, NULL) == SARRT_INVALID_ARGUMENT); /* no cap, no deadline */

  check_regions(pack, len);
  check_profile_mismatch(pack, len);

  printf("%d passed, %d failed\n", passed, failed);
  free(ws);
  free(pack);
  return failed == 0 ? 0 : 1;
}
