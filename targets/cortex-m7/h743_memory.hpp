// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// h743_memory.hpp: the runtime's memory on the STM32H743 layout (h743.ld).
// One static array per rt.hpp Piece, of capacity.h's size for the cortex_m7
// profile (SARRT_PIECE_<NAME>_BYTES_CORTEX_M7), each in a named RAM block
// section (h743.hpp). The arrays are extern "C" sarrt_m7_piece_<name>, so
// tools/footprint finds each piece's block and size in the linked ELF.
#pragma once
#include "sarrt/rt.hpp"

namespace m7 {

/// The regions of every piece (index = sarrt::Piece), for sarrt::init(const
/// Memory&, ...). Static storage: the same regions on every call, never moved.
const sarrt::Memory& h743_memory() noexcept;

}  // namespace m7
