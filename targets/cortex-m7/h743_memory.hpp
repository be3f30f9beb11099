// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// h743_memory.hpp: the runtime's memory on the STM32H743 layout (h743.ld).
// One static array per rt.hpp Piece, each in a named RAM block section
// (h743.hpp), sized for the image's mission (tools/pack2c.py --header) or
// for the cortex_m7 profile's capacity (h743_memory.cpp). The arrays are
// extern "C" sarrt_m7_piece_<name>, so tools/footprint finds each piece's
// block and size in the linked ELF.
#pragma once
#include <cstddef>

#include "sarrt/rt.hpp"

namespace m7 {

/// The regions of every piece (index = sarrt::Piece), for sarrt::init(const
/// Memory&, ...). Static storage: the same regions on every call, never moved.
const sarrt::Memory& h743_memory() noexcept;

/// True if the pieces were sized for one mission (SARRT_M7_PIECES_HEADER),
/// false if for the profile's capacity.
bool h743_memory_sized_per_mission() noexcept;

/// True if `pack` initializes in h743_memory(): for a per-mission image,
/// the pack it was sized for (length and CRC-32 of the pack2c header), and
/// in either case every region at least what memory_requirements_split
/// gives for it with segment 0's size. False otherwise, with *short_piece
/// (if non-null) the first region that is too small (kState if the pack is
/// another one or invalid). init() refuses such a pack as well
/// (kInvalidArgument); this says why.
bool h743_memory_check(const void* pack, std::size_t len, sarrt::Piece* short_piece) noexcept;

/// h743_memory_check, and on failure one semihosting line saying why
/// ("sarrt-m7: the pieces ... do not fit this pack: <piece> too small").
bool h743_memory_fits(const void* pack, std::size_t len) noexcept;

}  // namespace m7
