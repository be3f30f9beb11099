// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// knowledge_gradient_internal.hpp: the knowledge-gradient choice
// (sarrt/knowledge_gradient.hpp) on the runtime's own state, shared by
// knowledge_gradient_scores() and plan() with Options::knowledge_gradient.
// Not installed.
#pragma once
#include <cstdint>

#include "sarrt/budget.hpp"
#include "sarrt/knowledge_gradient.hpp"
#include "sarrt/planner.hpp"
#include "workspace_internal.hpp"

namespace sarrt {
namespace detail {

/// The planner's view of the runtime's state (belief map, explore times,
/// explored flags, UAV cell, lattice; runtime.cpp). O(1).
PlannerInput planner_input(const WorkspaceImpl& ws) noexcept;

/// knowledge_gradient_scores' work (knowledge_gradient.hpp) on a checked
/// workspace for the planner input `in` (planner_input(ws)). mode 1: V,
/// mode 2: V_CE. With a budget whose deadline is set (and a clock), the
/// clock is read first and (mode 1) before each part's factorization, and
/// kNoProgress returned once it reads >= the deadline; budget may be null. `must` (-1: none) is
/// a cell that is scored in any case: an unexplored cell not among the
/// kKgCandidates best greedy rates takes the last candidate's place (so
/// the order stays greedy's); MCTSJump's own first cell with
/// Options::knowledge_gradient (rt.hpp). Writes the scratch (z_try,
/// z_keep, dz, and the factor's) and, on success, *out.
Status kg_scores(WorkspaceImpl& ws, const PlannerInput& in, std::int32_t mode, const Budget* budget,
                 const Clock* clock, KgScores* out, std::int32_t must = -1) noexcept;

/// The plan that explores `first` (an unexplored cell) and then continues
/// as greedy from there (greedy_plan's rule), options.horizon actions at
/// most, costed as plan_greedy's (replay, objective kPaper). Fails as
/// plan_greedy, and with kInvalidArgument for a first cell out of range or
/// explored. O(horizon * nx*ny).
Status kg_plan(const PlannerInput& in, const PlannerOptions& options, std::int32_t first, Plan* out) noexcept;

}  // namespace detail
}  // namespace sarrt
