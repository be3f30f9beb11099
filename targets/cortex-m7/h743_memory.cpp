// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// h743_memory.cpp: where each piece of the runtime's memory lives on the
// STM32H743 layout (h743.ld), for the cortex_m7 profile: static arrays of
// capacity.h's sizes (any pack the profile accepts initializes in them).
//   DTCM     (128 KiB) the stack (h743.ld), the state, the belief map and the
//                      posteriors: what every update and plan reads, in the
//                      zero-wait-state RAM; the firmware's own .data/.bss
//   AXI SRAM (512 KiB) factor values segment 0 (the planner's tree and
//                      init's validation scratch overlap it)
//   SRAM1-3  (288 KiB) the scratch and factor values segment 1
//   SRAM4    ( 64 KiB) the part data (observations)
// The factor values are split where the two segments leave AXI SRAM and
// SRAM1-3 the same share free (kSeg0Bytes below); segment 1 gets the rest
// of the capacity's values plus one column (capacity.h: the split is at a
// whole column). tools/footprint --memory prints the resulting table from
// the linked ELF (targets/README.md).
#include "h743_memory.hpp"

#include "h743.hpp"
#include "sarrt/capacity.h"

namespace {
constexpr std::size_t kAxiBytes = 512u * 1024u, kSram123Bytes = 288u * 1024u;  // h743.ld
constexpr std::size_t kValues = SARRT_FACTOR_VALUE_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_MAX_FIXED,
                                                             SARRT_CORTEX_M7_MAX_NNZ_L);
constexpr std::size_t kColumn = 8u * (SARRT_CORTEX_M7_MAX_CELLS + SARRT_MAX_FIXED);
constexpr std::size_t kScratch = SARRT_PIECE_SCRATCH_BYTES_CORTEX_M7;
// Equal free share: (A - s0) / A = (S - scratch - (values + column - s0)) / S
// gives s0 = A (values + column + scratch) / (A + S) (64-bit: the product
// overflows a 32-bit size_t).
constexpr std::size_t kSeg0Balanced = static_cast<std::size_t>(
    static_cast<unsigned long long>(kAxiBytes) * (kValues + kColumn + kScratch) / (kAxiBytes + kSram123Bytes) / 8u * 8u);
constexpr std::size_t kSeg0Min = SARRT_SEG0_MIN_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_CORTEX_M7_MAX_NODES,
                                                          SARRT_MAX_HORIZON);
constexpr std::size_t kSeg0Bytes = kSeg0Balanced > kSeg0Min ? kSeg0Balanced : kSeg0Min;
constexpr std::size_t kSeg1Bytes = kValues + kColumn > kSeg0Bytes ? kValues + kColumn - kSeg0Bytes : 8u;
}  // namespace

#define SARRT_M7_PIECE(name, block, bytes)                                                    \
  extern "C" alignas(SARRT_PIECE_ALIGN) block unsigned char sarrt_m7_piece_##name[bytes]; \
  alignas(SARRT_PIECE_ALIGN) block unsigned char sarrt_m7_piece_##name[bytes]

SARRT_M7_PIECE(state, SARRT_M7_IN_DTCM, SARRT_PIECE_STATE_BYTES_CORTEX_M7);
SARRT_M7_PIECE(belief, SARRT_M7_IN_DTCM, SARRT_PIECE_BELIEF_BYTES_CORTEX_M7);
SARRT_M7_PIECE(posteriors, SARRT_M7_IN_DTCM, SARRT_PIECE_POSTERIORS_BYTES_CORTEX_M7);
SARRT_M7_PIECE(factor_seg0, SARRT_M7_IN_AXI, kSeg0Bytes);
SARRT_M7_PIECE(scratch, SARRT_M7_IN_SRAM123, SARRT_PIECE_SCRATCH_BYTES_CORTEX_M7);
SARRT_M7_PIECE(factor_seg1, SARRT_M7_IN_SRAM123, kSeg1Bytes);
SARRT_M7_PIECE(part_data, SARRT_M7_IN_SRAM4, SARRT_PIECE_PART_DATA_BYTES_CORTEX_M7);

namespace {
constexpr sarrt::Memory kMemory{{
    {sarrt_m7_piece_state, sizeof sarrt_m7_piece_state},
    {sarrt_m7_piece_part_data, sizeof sarrt_m7_piece_part_data},
    {sarrt_m7_piece_posteriors, sizeof sarrt_m7_piece_posteriors},
    {sarrt_m7_piece_belief, sizeof sarrt_m7_piece_belief},
    {sarrt_m7_piece_scratch, sizeof sarrt_m7_piece_scratch},
    {sarrt_m7_piece_factor_seg0, sizeof sarrt_m7_piece_factor_seg0},
    {sarrt_m7_piece_factor_seg1, sizeof sarrt_m7_piece_factor_seg1},
}};
static_assert(sarrt::kNumPieces == 7 && static_cast<int>(sarrt::Piece::kFactorSeg1) == 6, "one region per Piece");
}  // namespace

const sarrt::Memory& m7::h743_memory() noexcept { return kMemory; }
