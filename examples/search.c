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
 * is the same program against rt.hpp; both print the same decisions.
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

static const char* kind_name(int32_t kind) {
  return kind == SARRT_EXPLORE ? "explore" : kind == SARRT_FLY_THROUGH ? "fly-through" : "jump";
}

int main(int argc, char** argv) {
  size_t pack_len = 0;
  const uint64_t* pack = argc > 1 ? read_pack(argv[1], &pack_len) : NULL;
  const int decisions = argc > 2 ? atoi(argv[2]) : 8;
  if (pack == NULL) {
    fprintf(stderr, "usage: search PACK [DECISIONS] (cannot read the pack)\n");
    return 2;
  }
  printf("sarrt %s, workspace %lu bytes\n", SARRT_VERSION_STRING, (unsigned long)sarrt_workspace_size());

  /* [quickstart] */
  /* The runtime's whole RAM: sarrt_workspace_size() bytes, aligned (calloc is) and zeroed. */
  void* ws = calloc(1, sarrt_workspace_size());
  int k, s = ws != NULL ? sarrt_init(ws, sarrt_workspace_size(), pack, pack_len, NULL) : SARRT_INVALID_ARGUMENT;
  if (s != SARRT_OK) { /* the pack was refused: nothing changed */
    fprintf(stderr, "init: %s\n", sarrt_status_name(s));
    return 1;
  }
  for (k = 0; k < decisions; ++k) {
    sarrt_action a;
    double detected, injured;
    s = sarrt_plan(ws, 2000, 0, NULL, NULL, &a); /* MCTSJump, 2000 iterations, no clock */
    if (s != SARRT_OK) break;                    /* SARRT_NO_UNEXPLORED: all searched */
    printf("decision %d: %s cell %d, expected cost %.6g person-min\n", k, kind_name(a.kind), (int)a.cell,
           a.expected_cost);
    /* ... fly to cell a.cell (your autopilot) ... */
    if (a.kind == SARRT_FLY_THROUGH) {
      if ((s = sarrt_move_to(ws, a.cell)) != SARRT_OK) break;
      continue;
    }
    sense(a.cell, &detected, &injured);
    if ((s = sarrt_observe(ws, a.cell, detected, injured)) != SARRT_OK) break; /* refused: nothing changed */
    if ((s = sarrt_update(ws, 12, 0, NULL, NULL)) != SARRT_OK) break;          /* <= 12 factorizations per part */
  }
  /* [quickstart-end] */
  if (s != SARRT_OK && s != SARRT_NO_UNEXPLORED) {
    fprintf(stderr, "search: %s\n", sarrt_status_name(s));
    return 1;
  }
  printf("%d decisions, %d cells\n", k, (int)sarrt_num_cells(ws));
  free(ws);
  free((void*)pack);
  return 0;
}
