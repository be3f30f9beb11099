// The runtime's hooks into the pack scrub (sarrt/scrub.hpp): arming at
// init, the guard at update/plan, the sticky corrupt mark.
#pragma once
#include <cstddef>
#include <cstdint>

#include "sarrt/pack.hpp"
#include "sarrt/scrub.hpp"

namespace sarrt {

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
