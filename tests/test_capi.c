/* The C API, exercised from C: load the demo pack, refuse bad input, run a
 * few search steps, check the belief of explored cells drops to 0. Prints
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

int main(int argc, char** argv) {
  if (argc < 2) { fprintf(stderr, "usage: test_capi PACK\n"); return 2; }
  size_t len = 0;
  uint64_t* pack = read_file(argv[1], &len);
  if (!pack) { fprintf(stderr, "cannot read %s\n", argv[1]); return 2; }
  void* ws = aligned_alloc(sarrt_workspace_align(),
                           (sarrt_workspace_size() + sarrt_workspace_align() - 1) / sarrt_workspace_align() * sarrt_workspace_align());
  CHECK(ws != NULL);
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
  CHECK(sarrt_belief(ws, 5) > 0.0);
  CHECK(isnan(sarrt_belief(ws, n)));

  /* A few steps of the search loop. */
  int steps_ok = 1;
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
    rc = sarrt_observe(ws, a.cell, (double)(step % 3), (double)(step % 3 == 2), 1.0);
    if (rc != SARRT_OK) { fprintf(stderr, "observe %d: %s\n", a.cell, sarrt_status_name(rc)); steps_ok = 0; break; }
    if (sarrt_belief(ws, a.cell) != 0.0) steps_ok = 0;
    if (sarrt_observe(ws, a.cell, 0, 0, 1.0) != SARRT_ALREADY_EXPLORED) steps_ok = 0;
    if (sarrt_update(ws, 10, 0, NULL, NULL, NULL) != SARRT_OK) { steps_ok = 0; break; }
  }
  CHECK(steps_ok);
  CHECK(sarrt_update(ws, 0, 0, NULL, NULL, NULL) == SARRT_INVALID_ARGUMENT); /* no cap, no deadline */

  printf("%d passed, %d failed\n", passed, failed);
  free(ws);
  free(pack);
  return failed == 0 ? 0 : 1;
}
