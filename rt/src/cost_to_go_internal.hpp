// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// cost_to_go_internal.hpp: the root rollout of PlannerOptions::root_rollout
// (cost_to_go.cpp, docs/planner.md section 7). Not part of the public API.
#pragma once
#include <cstdint>

#include "planner_internal.hpp"

namespace sarrt {
namespace planner_detail {

/// The root rollout (PlannerOptions::root_rollout = L > 0). X is the
/// expected targets the baseline greedy finds in its first L actions from
/// in.uav_cell, T_X their duration (amount > 0: X = amount * R instead). Candidates, in this order: the greedy
/// plan itself, the search's best plan best[0..nbest), and every root action
/// roots[0..nroots) as a one-action prefix, each only if its first action
/// explores (no fly-through first). Each candidate is followed by the
/// greedy completion (baseline greedy from the candidate's end, cells the
/// candidate explored count as explored) until it has found X; the time it
/// reaches X (linear within the action that crosses X, as the trapezoid cost
/// assumes R falls linearly over an action) is its score; a candidate that
/// has not reached X after 2L + horizon actions is extrapolated at greedy's
/// rate X / T_X. The candidate of least score wins (ties: the earlier one).
/// Writes the winner's first `horizon` actions (prefix, then completion) to
/// out_cells and returns their number (0: nothing to find, X == 0: keep the
/// search's plan). *candidates: how many were scored. flags[0..lat.n) is
/// scratch (overwritten). Time O(candidates * (2L + horizon) * nx*ny).
std::int32_t root_rollout(const Lattice& lat, const PlannerInput& in, std::int32_t L, double amount, double R,
                          std::int32_t horizon,
                          const std::int32_t* best, std::int32_t nbest, const std::int32_t* roots,
                          std::int32_t nroots, std::uint8_t* flags, std::int32_t* out_cells,
                          std::int32_t* candidates) noexcept;

}  // namespace planner_detail
}  // namespace sarrt
