// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
/* examples/search.c: the search loop from C (C99) through sarrt.h.
 *
 *   search PACK [DECISIONS]
 *
 * Loads a mission pack (sar-precompute mission.toml -o PACK), initializes the
 * runtime, then DECISIONS times (default 8): plan the next move, fly it,
 * report what the sensor saw, update the posterior; prints each decision and
 * exits non-zero if any call fails. A stand-in sensor replaces the camera
 * (sense() below); iteration budgets only, so the output is deterministic.
 * Build from the installed package (cmake --install ... --prefix PREFIX):
 *   cc -std=c99 -Wall -Wextra -pedantic -Werror search.c \
 *      $(PKG_CONFIG_PATH=PREFIX/lib/pkgconfig pkg-config --cflags --libs sarrt) -o search
 * (the libs include -lm: libsarrt.a calls exp, log and sqrt). examples/search.cpp
 * is the same program against rt.hpp; both print the same lines.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "sarrt/sarrt.h"
#include "sarrt/version.h"

/* Reads a whole file into an 8-byte aligned buffer (the pack is read in place). */
static uint64_t* read_pack(const char* path, size_t* len) {
  FILE* f = fopen(path, "rb");
  uint64_t* buf = NULL;
  long n;
  if (f == NULL) return NULL;
  if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) > 0 && fseek(f, 0, SEEK_SET) == 0) {
    buf = (uint64_t*)calloc((size_t)n / 8 + 1, sizeof(uint64_t));
    if (buf != NULL && fread(buf, 1, (size_t)n, f) != (size_t)n) {
      free(buf);
      buf = NULL;
    }
    *len = (size_t)n;
  }
  fclose(f);
  return buf;
}

/* Stand-in sensor: persons detected and injured among them in a cell. */
static void sense(int32_t cell, double* detected, double* injured) {
  *detected = (double)((cell * 7) % 4);
  *injured = (*detected > 0.0 && cell % 3 == 0) ? 1.0 : 0.0;
}

static char kind_letter(int32_t kind) { return kind == SARRT_EXPLORE ? 'E' : kind == SARRT_FLY_THROUGH ? 'F' : 'J'; }

/* The runtime's whole RAM, a static array: SARRT_WORKSPACE_SIZE bytes, 8-byte aligned. */
static uint64_t workspace[(SARRT_WORKSPACE_SIZE + 7) / 8];

int main(int argc, char** argv) {
  size_t pack_len = 0;
  const uint64_t* pack = argc > 1 ? read_pack(argv[1], &pack_len) : NULL;
  const int decisions = argc > 2 ? atoi(argv[2]) : 8;
  void* ws = workspace;
  if (pack == NULL) {
    fprintf(stderr, "usage: search PACK [DECISIONS] (cannot read the pack)\n");
    return 2;
  }
  printf("sarrt %s\n", SARRT_VERSION_STRING);

  /* [quickstart] */
  sarrt_geometry geo;
  sarrt_plan_result plan;
  sarrt_update_report report;
  int k, t, s = sarrt_init(ws, sizeof workspace, pack, pack_len, NULL); /* MCTSJump, horizon 20, seed 1 */
  if (s != SARRT_OK || (s = sarrt_get_geometry(ws, &geo)) != SARRT_OK) {
    fprintf(stderr, "init: %s\n", sarrt_status_name(s)); /* the pack was refused: nothing changed */
    return 1;
  }
  for (k = 0; k < decisions; ++k) {
    double detected, injured;
    s = sarrt_plan_steps(ws, 2000, 0, NULL, NULL, &plan); /* 2000 planner iterations, no clock */
    if (s != SARRT_OK) break;                             /* SARRT_NO_UNEXPLORED: all searched */
    printf("decision %d: %c cell %d (i %d, j %d), expected cost %.6g person-min\n  plan:", k,
           kind_letter(plan.action.kind), (int)plan.action.cell, (int)(plan.action.cell % geo.nx),
           (int)(plan.action.cell / geo.nx), plan.action.expected_cost);
    for (t = 0; t < plan.length; ++t) printf(" %c%d", kind_letter(plan.steps[t].kind), (int)plan.steps[t].cell);
    printf("\n");
    /* ... fly to cell plan.action.cell (your autopilot) ... */
    if (plan.action.kind == SARRT_FLY_THROUGH) {
      if ((s = sarrt_move_to(ws, plan.action.cell)) != SARRT_OK) break;
      continue;
    }
    sense(plan.action.cell, &detected, &injured);
    s = sarrt_observe(ws, plan.action.cell, detected, injured, 1.0); /* refused: nothing changed */
    if (s != SARRT_OK) break;
    s = sarrt_update(ws, 12, 0, NULL, NULL, &report); /* Laplace + EB, <= 12 factorizations per part */
    if (s != SARRT_OK) break;
    if (report.outcome == SARRT_FAILED_KEPT_LAST) printf("  update failed: kept the last posterior\n");
  }
  /* [quickstart-end] */
  if (s != SARRT_OK && s != SARRT_NO_UNEXPLORED) {
    fprintf(stderr, "search: %s\n", sarrt_status_name(s));
    return 1;
  }
  printf("%d decisions, %d cells, %.6g persons expected in the rest\n", k, (int)sarrt_num_cells(ws),
         sarrt_remaining_expected(ws));
  free((void*)pack);
  return 0;
}
