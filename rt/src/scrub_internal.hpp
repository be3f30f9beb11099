// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The runtime's hooks into the pack scrub (sarrt/scrub.hpp): arming at
// init, the guard at update/plan, the sticky corrupt mark.
#pragma once
#include <cstddef>
#include <cstdint>

#include "sarrt/pack.hpp"
#include "sarrt/scrub.hpp"

namespace sarrt {

/// The scrub state, one field of the workspace (workspace_internal.hpp);
/// init() arms it. Plain data; its pointers point into the pack, which does
/// not move, so a relocated workspace keeps working.
struct ScrubState {
  const std::uint8_t* base;    ///< the pack given to init
  std::uint32_t total;         ///< its total_bytes
  std::uint32_t crc_expected;  ///< CRC-32 of [24, total) (validated at init)
  std::uint32_t head_crc;      ///< CRC-32 of the header bytes [0, 24) at init
  std::uint32_t cursor;        ///< next byte of the running pass, in [24, total]
  std::uint32_t crc_running;   ///< CRC of [24, cursor)
  std::uint32_t passes;        ///< clean passes completed since init
  std::uint64_t guard[2];      ///< Fletcher-64 sums of the pack at init (checked by update)
  const void* plan_mission;    ///< what plan() reads: the MissionInfo ...
  const double* plan_explore;  ///< ... and the explore times [plan_cells]
  std::uint32_t plan_cells;
  std::uint64_t plan_guard[2]; ///< their sums at init (checked by plan)
  ScrubFinding finding;        ///< kNone until the pack is found changed
};


/// Arms `st` for a pack that validate_pack accepted, with the guard sums
/// of its total_bytes taken before validation (so that a change during
/// init is caught by the first update or plan).
/// Also takes the plan guard (the mission struct and the explore times, all
/// that plan() reads from the pack), after checking the whole pack still
/// has the guard sums taken before validation.
void scrub_arm(ScrubState& st, const void* pack, const PackView& view, const std::uint64_t guard[2]) noexcept;

/// kCorruptPack if the workspace is already marked, or if the pack's guard
/// sum changed since init (then marks it); else kOk. O(pack bytes).
[[nodiscard]] Status scrub_guard(ScrubState& st) noexcept;

/// The same for what plan() reads: O(N) instead of O(pack bytes).
[[nodiscard]] Status scrub_guard_plan(ScrubState& st) noexcept;

/// True once the pack was found changed (no pack read: O(1)).
inline bool scrub_marked(const ScrubState& st) noexcept { return st.finding != ScrubFinding::kNone; }

}  // namespace sarrt
