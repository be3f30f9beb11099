// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// h743_memory.cpp: where each piece of the runtime's memory lives on the
// STM32H743 layout (h743.ld), for the cortex_m7 profile. The blocks and why:
//   DTCM     (128 KiB) the stack (h743.ld), the state (touched by every call),
//                      the belief map; the firmware's own .data/.bss
//   AXI SRAM (512 KiB) factor values segment 0 (with the planner's tree and
//                      init's validation scratch, which overlap it)
//   SRAM1-3  (288 KiB) factor values segment 1, the scratch
//   SRAM4    ( 64 KiB) (see targets/README.md, "Memory on the H743 layout")
// tools/footprint prints the resulting table from the linked ELF.
#include "h743_memory.hpp"

#include "h743.hpp"
#include "sarrt/capacity.h"

#define SARRT_M7_PIECE(name, block, bytes) \
  extern "C" alignas(SARRT_PIECE_ALIGN) block unsigned char sarrt_m7_piece_##name[bytes]; \
  alignas(SARRT_PIECE_ALIGN) block unsigned char sarrt_m7_piece_##name[bytes]

SARRT_M7_PIECE(state, SARRT_M7_IN_DTCM, SARRT_PIECE_STATE_BYTES_CORTEX_M7);
SARRT_M7_PIECE(part_data, SARRT_M7_IN_SRAM123, SARRT_PIECE_PART_DATA_BYTES_CORTEX_M7);
SARRT_M7_PIECE(posteriors, SARRT_M7_IN_SRAM4, SARRT_PIECE_POSTERIORS_BYTES_CORTEX_M7);
SARRT_M7_PIECE(belief, SARRT_M7_IN_DTCM, SARRT_PIECE_BELIEF_BYTES_CORTEX_M7);
SARRT_M7_PIECE(scratch, SARRT_M7_IN_DTCM, SARRT_PIECE_SCRATCH_BYTES_CORTEX_M7);
SARRT_M7_PIECE(factor_seg0, SARRT_M7_IN_AXI, SARRT_PIECE_FACTOR_SEG0_BYTES_CORTEX_M7);
SARRT_M7_PIECE(factor_seg1, SARRT_M7_IN_SRAM123, SARRT_PIECE_FACTOR_SEG1_BYTES_CORTEX_M7);

const sarrt::Memory& m7::h743_memory() noexcept {
  static const sarrt::Memory mem{{
      {sarrt_m7_piece_state, sizeof sarrt_m7_piece_state},
      {sarrt_m7_piece_part_data, sizeof sarrt_m7_piece_part_data},
      {sarrt_m7_piece_posteriors, sizeof sarrt_m7_piece_posteriors},
      {sarrt_m7_piece_belief, sizeof sarrt_m7_piece_belief},
      {sarrt_m7_piece_scratch, sizeof sarrt_m7_piece_scratch},
      {sarrt_m7_piece_factor_seg0, sizeof sarrt_m7_piece_factor_seg0},
      {sarrt_m7_piece_factor_seg1, sizeof sarrt_m7_piece_factor_seg1},
  }};
  return mem;
}
