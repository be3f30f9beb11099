// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
/* CTest pack2c_c: a pack compiled in as C99 (tools/pack2c.py --lang c, built
 * with -std=c99 -Wall -Wextra -pedantic -Werror) is 8-byte aligned, equals the
 * pack file byte for byte and initializes through the C API.
 *   pack2c_c PACK_FILE EXPECTED_CELLS */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sarrt/sarrt.h"

extern const unsigned char sarrt_test_pack[];
extern const size_t sarrt_test_pack_len;

int main(int argc, char** argv) {
  FILE* f;
  unsigned char* file;
  long n;
  void* ws;
  int s, failed = 0;
  if (argc != 3) {
    fprintf(stderr, "usage: pack2c_c PACK_FILE EXPECTED_CELLS\n");
    return 2;
  }
  f = fopen(argv[1], "rb");
  if (f == NULL || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) <= 0 || fseek(f, 0, SEEK_SET) != 0) return 2;
  file = (unsigned char*)malloc((size_t)n);
  if (file == NULL || fread(file, 1, (size_t)n, f) != (size_t)n) return 2;
  fclose(f);
  if ((uintptr_t)sarrt_test_pack % 8 != 0) {
    fprintf(stderr, "pack2c_c: the array is not 8-byte aligned\n");
    failed = 1;
  }
  if (sarrt_test_pack_len != (size_t)n || memcmp(sarrt_test_pack, file, (size_t)n) != 0) {
    fprintf(stderr, "pack2c_c: the array differs from %s\n", argv[1]);
    failed = 1;
  }
  ws = calloc(1, sarrt_workspace_size());
  if (ws == NULL) return 2;
  s = sarrt_init(ws, sarrt_workspace_size(), sarrt_test_pack, sarrt_test_pack_len, NULL);
  if (s != SARRT_OK || sarrt_num_cells(ws) != atoi(argv[2])) {
    fprintf(stderr, "pack2c_c: init %s, %d cells (want %s)\n", sarrt_status_name(s), (int)sarrt_num_cells(ws), argv[2]);
    failed = 1;
  }
  free(ws);
  free(file);
  if (!failed) printf("pack2c_c: %lu bytes in place, aligned, init ok\n", (unsigned long)sarrt_test_pack_len);
  return failed;
}
