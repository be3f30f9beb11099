// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
/* examples/regions.c: the runtime's memory as one region per piece, the way
 * a firmware places it in its RAM blocks (C99, sarrt.h).
 *
 *   regions PACK [DECISIONS]
 *
 * Prints the size of every piece at this profile's capacity (the
 * SARRT_PIECE_<NAME>_BYTES macros, what the static arrays below use) and what
 * PACK needs (sarrt_memory_requirements), initializes the runtime in the
 * static regions (sarrt_init_regions) and plans DECISIONS times (default 3)
 * with the stand-in sensor of examples/search.c, printing each decision.
 * For the Cortex-M7 profile's figures on a host (64-bit: the scratch piece is
 * 8 bytes larger than on the 32-bit M7), build rt and this file with
 * -DSARRT_PROFILE_CORTEX_M7: examples/regions_m7.sh PACK does.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "sarrt/sarrt.h"

/* One static array per piece; a firmware gives each its linker section
 * (e.g. __attribute__((section(".axi_bss"))) for segment 0). uint64_t keeps
 * them SARRT_PIECE_ALIGN (8) aligned; segment 1 may be empty. */
#define SARRT_WORDS_(bytes) (((bytes) + 7u) / 8u + 1u)
static uint64_t g_state[SARRT_WORDS_(SARRT_PIECE_STATE_BYTES)];
static uint64_t g_part_data[SARRT_WORDS_(SARRT_PIECE_PART_DATA_BYTES)];
static uint64_t g_posteriors[SARRT_WORDS_(SARRT_PIECE_POSTERIORS_BYTES)];
static uint64_t g_belief[SARRT_WORDS_(SARRT_PIECE_BELIEF_BYTES)];
static uint64_t g_scratch[SARRT_WORDS_(SARRT_PIECE_SCRATCH_BYTES)];
static uint64_t g_seg0[SARRT_WORDS_(SARRT_PIECE_FACTOR_SEG0_BYTES)];
static uint64_t g_seg1[SARRT_WORDS_(SARRT_PIECE_FACTOR_SEG1_BYTES)];

static const char* const kNames[SARRT_NUM_PIECES] = {"state",      "part data",  "posteriors",     "belief map",
                                                    "scratch",    "factor values 0", "factor values 1"};

int main(int argc, char** argv) {
  const size_t capacity[SARRT_NUM_PIECES] = {SARRT_PIECE_STATE_BYTES,      SARRT_PIECE_PART_DATA_BYTES,
                                             SARRT_PIECE_POSTERIORS_BYTES, SARRT_PIECE_BELIEF_BYTES,
                                             SARRT_PIECE_SCRATCH_BYTES,    SARRT_PIECE_FACTOR_SEG0_BYTES,
                                             SARRT_PIECE_FACTOR_SEG1_BYTES};
  void* const base[SARRT_NUM_PIECES] = {g_state, g_part_data, g_posteriors, g_belief, g_scratch, g_seg0, g_seg1};
  sarrt_region regions[SARRT_NUM_PIECES];
  sarrt_piece_size need[SARRT_NUM_PIECES];
  size_t pack_len = 0, total_capacity = 0, total_need = 0;
  uint64_t* pack = NULL;
  void* ws = NULL;
  int k, s, decisions = argc > 2 ? atoi(argv[2]) : 3;
  FILE* f = argc > 1 ? fopen(argv[1], "rb") : NULL;
  if (f != NULL && fseek(f, 0, SEEK_END) == 0) {
    const long n = ftell(f);
    if (n > 0 && fseek(f, 0, SEEK_SET) == 0 && (pack = (uint64_t*)calloc((size_t)n / 8 + 1, 8)) != NULL &&
        fread(pack, 1, (size_t)n, f) == (size_t)n)
      pack_len = (size_t)n;
  }
  if (f != NULL) fclose(f);
  if (pack_len == 0) {
    fprintf(stderr, "usage: regions PACK [DECISIONS] (cannot read the pack)\n");
    return 2;
  }
  s = sarrt_memory_requirements(pack, pack_len, need);
  if (s != SARRT_OK) {
    fprintf(stderr, "memory_requirements: %s\n", sarrt_status_name(s));
    return 1;
  }
  printf("| piece | capacity (bytes) | this pack (bytes) |\n|---|---:|---:|\n");
  for (k = 0; k < SARRT_NUM_PIECES; ++k) {
    printf("| %s | %lu | %lu |\n", kNames[k], (unsigned long)capacity[k], (unsigned long)need[k].bytes);
    total_capacity += capacity[k];
    total_need += need[k].bytes;
    /* The capacity regions; regions of need[k].bytes would do for this pack. */
    regions[k].base = base[k];
    regions[k].bytes = capacity[k];
  }
  printf("| total | %lu (%.1f KiB) | %lu (%.1f KiB) |\n", (unsigned long)total_capacity, total_capacity / 1024.0,
         (unsigned long)total_need, total_need / 1024.0);
  s = sarrt_init_regions(regions, pack, pack_len, NULL, &ws); /* ws: the state region */
  if (s != SARRT_OK) {
    fprintf(stderr, "init: %s\n", sarrt_status_name(s)); /* bad regions or pack: nothing changed */
    return 1;
  }
  for (k = 0; k < decisions; ++k) {
    sarrt_action a;
    double detected;
    if ((s = sarrt_plan(ws, 2000, 0, NULL, NULL, &a)) != SARRT_OK) break;
    printf("decision %d: cell %d, expected cost %.6g person-min\n", k, (int)a.cell, a.expected_cost);
    if (a.kind == SARRT_FLY_THROUGH) {
      if ((s = sarrt_move_to(ws, a.cell)) != SARRT_OK) break;
      continue;
    }
    detected = (double)((a.cell * 7) % 4); /* the stand-in sensor of examples/search.c */
    if ((s = sarrt_observe(ws, a.cell, detected, (detected > 0.0 && a.cell % 3 == 0) ? 1.0 : 0.0, 1.0)) != SARRT_OK ||
        (s = sarrt_update(ws, 12, 0, NULL, NULL, NULL)) != SARRT_OK)
      break;
  }
  free(pack);
  if (s != SARRT_OK && s != SARRT_NO_UNEXPLORED) {
    fprintf(stderr, "decision %d: %s\n", k, sarrt_status_name(s));
    return 1;
  }
  return 0;
}
