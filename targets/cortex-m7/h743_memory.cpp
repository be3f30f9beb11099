// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// h743_memory.cpp: where each piece of the runtime's memory lives on the
// STM32H743 layout (h743.ld). Compiled into every image (firmware.cmake),
// with the pieces sized either for one mission or for the profile:
//   per mission  SARRT_M7_PIECES_HEADER names the header that
//                tools/pack2c.py --header wrote next to the image's pack
//                (the sizes rt's memory_requirements_split gives for that
//                pack, segment 0 = SARRT_MISSION_SEG0_BYTES); the image
//                refuses any other pack (h743_memory_check: its CRC and
//                length are in the header, and init refuses short regions);
//   capacity     no header: capacity.h's sizes for the cortex_m7 profile
//                (SARRT_PIECE_<NAME>_BYTES_CORTEX_M7): any pack the
//                profile accepts initializes in them.
// Placement (both; chosen so that the 50 x 33 mission leaves every block
// >= 10 % free, targets/README.md "Memory on the STM32H743 layout"):
//   DTCM     (128 KiB) the stack (h743.ld), factor values segment 1, the
//                      firmware's own .data/.bss
//   AXI SRAM (512 KiB) factor values segment 0 (the planner's tree and
//                      init's validation scratch overlap it)
//   SRAM1-3  (288 KiB) the scratch, the posteriors, the belief map (and
//                      the state at capacity size)
//   SRAM4    ( 64 KiB) the part data (observations), the state (per mission)
// The factor values are the only piece that can be split, so they fill the
// two blocks whose other contents are fixed (the stack in DTCM); the other
// pieces fill SRAM1-3 and SRAM4. tools/footprint --memory prints the
// resulting table from the linked ELF.
#include "h743_memory.hpp"

#include "h743.hpp"
#include "sarrt/capacity.h"
#include "semihost.hpp"
#if defined(SARRT_M7_PIECES_HEADER)
#include SARRT_M7_PIECES_HEADER  // NOLINT: tools/pack2c.py --header
#endif

namespace {
#if defined(SARRT_M7_PIECES_HEADER)
constexpr std::size_t kState = SARRT_MISSION_PIECE_STATE_BYTES, kPartData = SARRT_MISSION_PIECE_PART_DATA_BYTES,
                      kPosteriors = SARRT_MISSION_PIECE_POSTERIORS_BYTES, kBelief = SARRT_MISSION_PIECE_BELIEF_MAP_BYTES,
                      kScratch = SARRT_MISSION_PIECE_SCRATCH_BYTES, kSeg0Bytes = SARRT_MISSION_PIECE_FACTOR_VALUES_0_BYTES;
constexpr std::size_t kSeg1Bytes =
    SARRT_MISSION_PIECE_FACTOR_VALUES_1_BYTES > 0u ? SARRT_MISSION_PIECE_FACTOR_VALUES_1_BYTES : 8u;
constexpr bool kPerMission = true;
// Whether each block keeps >= 10 % free is checked on the linked image (the
// firmware's own .bss comes on top): tools/footprint --memory-check, CTest
// m7_block_table_up_to_date; a block that overflows fails the link.
#else
constexpr std::size_t kState = SARRT_PIECE_STATE_BYTES_CORTEX_M7, kPartData = SARRT_PIECE_PART_DATA_BYTES_CORTEX_M7,
                      kPosteriors = SARRT_PIECE_POSTERIORS_BYTES_CORTEX_M7, kBelief = SARRT_PIECE_BELIEF_BYTES_CORTEX_M7,
                      kScratch = SARRT_PIECE_SCRATCH_BYTES_CORTEX_M7;
constexpr std::size_t kValues = SARRT_FACTOR_VALUE_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_MAX_FIXED,
                                                             SARRT_CORTEX_M7_MAX_NNZ_L);
constexpr std::size_t kColumn = 8u * (SARRT_CORTEX_M7_MAX_CELLS + SARRT_MAX_FIXED);
// Segment 1 takes what DTCM has beside the 12 KiB stack and the firmware's
// own data (the node's are the largest: about 1.3 KiB); segment 0 the rest
// of the capacity's values plus one column (capacity.h: the split is at a
// whole column).
constexpr std::size_t kSeg1Bytes = 104u * 1024u;
constexpr std::size_t kSeg0Min = SARRT_SEG0_MIN_BYTES_FOR(SARRT_CORTEX_M7_MAX_CELLS, SARRT_CORTEX_M7_MAX_NODES,
                                                          SARRT_MAX_HORIZON);
constexpr std::size_t kSeg0Bytes = kValues + kColumn - kSeg1Bytes > kSeg0Min ? kValues + kColumn - kSeg1Bytes : kSeg0Min;
constexpr bool kPerMission = false;
#endif
}  // namespace

#define SARRT_M7_PIECE(name, block, bytes)                                                    \
  extern "C" alignas(SARRT_PIECE_ALIGN) block unsigned char sarrt_m7_piece_##name[bytes]; \
  alignas(SARRT_PIECE_ALIGN) block unsigned char sarrt_m7_piece_##name[bytes]

SARRT_M7_PIECE(factor_seg1, SARRT_M7_IN_DTCM, kSeg1Bytes);
SARRT_M7_PIECE(factor_seg0, SARRT_M7_IN_AXI, kSeg0Bytes);
SARRT_M7_PIECE(scratch, SARRT_M7_IN_SRAM123, kScratch);
SARRT_M7_PIECE(posteriors, SARRT_M7_IN_SRAM123, kPosteriors);
SARRT_M7_PIECE(belief, SARRT_M7_IN_SRAM123, kBelief);
SARRT_M7_PIECE(part_data, SARRT_M7_IN_SRAM4, kPartData);
#if defined(SARRT_M7_PIECES_HEADER)
SARRT_M7_PIECE(state, SARRT_M7_IN_SRAM4, kState);  // 2,200 bytes for 50 x 33: SRAM1-3 keeps 11.6 % free
#else
SARRT_M7_PIECE(state, SARRT_M7_IN_SRAM123, kState);  // 14,744 bytes at capacity: SRAM4 would keep 1.8 %
#endif

#if defined(SARRT_M7_PIECES_HEADER)
// The CRC of the pack the pieces were sized for, as a symbol: tools/footprint
// tells per-mission images from capacity-sized ones by it.
extern "C" const volatile std::uint32_t sarrt_m7_pieces_pack_crc;  // volatile: read, so kept in the image
const volatile std::uint32_t sarrt_m7_pieces_pack_crc = SARRT_MISSION_PACK_CRC32;
#endif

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

[[maybe_unused]] std::uint32_t load_u32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
}  // namespace

const sarrt::Memory& m7::h743_memory() noexcept { return kMemory; }

bool m7::h743_memory_sized_per_mission() noexcept { return kPerMission; }

bool m7::h743_memory_check(const void* pack, std::size_t len, sarrt::Piece* short_piece) noexcept {
  if (short_piece != nullptr) *short_piece = sarrt::Piece::kState;
#if defined(SARRT_M7_PIECES_HEADER)
  // The pack the pieces were sized for: its length and its header's CRC
  // (tools/pack2c.py: the CRC-32 of the bytes after the first 24).
  const auto* b = static_cast<const unsigned char*>(pack);
  if (pack == nullptr || len != SARRT_MISSION_PACK_BYTES || len < 24u || load_u32(b + 20) != sarrt_m7_pieces_pack_crc)
    return false;
#endif
  sarrt::PieceSize need[sarrt::kNumPieces];
  if (sarrt::memory_requirements_split(pack, len, kSeg0Bytes, need) != sarrt::Status::kOk) return false;
  for (std::int32_t k = 0; k < sarrt::kNumPieces; ++k)
    if (need[k].bytes > kMemory.piece[k].bytes) {
      if (short_piece != nullptr) *short_piece = static_cast<sarrt::Piece>(k);
      return false;
    }
  return true;
}

bool m7::h743_memory_fits(const void* pack, std::size_t len) noexcept {
  sarrt::Piece p = sarrt::Piece::kState;
  if (h743_memory_check(pack, len, &p)) return true;
  m7::Line l;
  l.str("sarrt-m7: the memory pieces (sized for ")
      .str(kPerMission ? "one mission: pack2c --header" : "the cortex_m7 capacity")
      .str(") do not fit this pack: ");
#if defined(SARRT_M7_PIECES_HEADER)
  if (len != SARRT_MISSION_PACK_BYTES || len < 24u ||
      load_u32(static_cast<const unsigned char*>(pack) + 20) != sarrt_m7_pieces_pack_crc) {
    l.str("another pack than the one they were sized for");
    l.emit();
    return false;
  }
#endif
  l.str(sarrt::piece_name(p)).str(" too small");
  l.emit();
  return false;
}
