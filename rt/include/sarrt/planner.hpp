// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/planner.hpp: the search planner (docs/model.md section 6): MCTS and
// MCTSJump under an iteration budget or a deadline, and the lawnmower and
// greedy baselines with the same output type.
//
// The planner is independent of the inference: it sees a lattice, a belief
// mu_c per cell (expected unexplored detectable injured), explore times T_c
// (minutes) and explored flags. Times are minutes relative to the call,
// costs person-minutes. All functions are noexcept and do not allocate; the
// only mutable memory is the caller-owned PlannerState (it lives inside the
// runtime's Workspace).
//
// Cost model (docs/model.md 6). An action moves the UAV from cell p to cell c:
//   duration d = |s_p - s_c| / speed / 60 + (c unexplored ? T_c : 0)
//   R_after    = R_before - (c unexplored ? mu_c : 0)
//   cost      += d * (R_before + R_after) / 2        (trapezoid)
// where R is the sum of mu over unexplored cells. After the last action of a
// plan the cost-to-go of an ideal lawnmower is added: R_H * T_rest / 2, with
// T_rest the summed explore time of all cells still unexplored. Planned
// explorations remove mu_c from R (certainty equivalence); the belief is not
// updated inside a plan. This cost J (Plan::expected_cost) is what every
// planner reports.
//
// What the search minimises (PlannerOptions::objective, docs/planner.md).
// kPaper (the default): J itself. kHorizonMean: the horizon cost divided by
// the plan's duration (the mean of R(t) over the plan, no cost-to-go): it
// prefers plans that remove much belief early per minute, the way the
// half-time counts. kRate: minus the expected targets found per minute over
// the plan. A Smith-rule cost-to-go was tried and removed (it made the
// search hover beside the good cells: docs/planner.md). The defaults stay
// the paper's planner (kPaper, root jumps only, direction child order)
// because no variant (these objectives, deep jumps, greedy child order)
// beat it on the half-time, paired by replicate on the default map and the
// Kotka window (docs/planner.md sections 2 and 6).
#pragma once
#include <cstdint>

#include "sarrt/budget.hpp"
#include "sarrt/config.hpp"
#include "sarrt/status.hpp"

namespace sarrt {

/// Maximum number of jump targets of MCTSJump (the paper uses 10).
inline constexpr std::int32_t kMaxJumps = 16;
/// Entries of the UCT exploration-bonus table: c sqrt(ln N), exact below 512 visits, on
/// 5-significant-bit buckets of N above (mcts.cpp), so no log runs per visit.
inline constexpr std::int32_t kBonusTable = 1024;

/// What an action does when the UAV arrives in its target cell.
enum class ActionKind : std::uint8_t {
  kExplore = 0,     ///< fly to a neighbour (or stay, for the UAV's own unexplored cell) and explore it
  kFlyThrough = 1,  ///< fly to an explored neighbour: flight time only
  kJump = 2,        ///< fly straight to a non-adjacent cell, then explore it
};

/// One action: target cell c = j*nx + i and kind.
struct Action {
  std::int32_t cell;
  ActionKind kind;
};

/// One step of a plan with its start and end times (minutes from now).
struct PlanStep {
  std::int32_t cell;
  ActionKind kind;
  double t_start;
  double t_end;
};

/// Diagnostics of one planning call.
struct PlanDiagnostics {
  std::int64_t iterations;       ///< MCTS iterations run (each evaluates one full plan)
  std::int64_t plans_evaluated;  ///< full horizon plans costed, incl. the greedy and warm-start seeds
  std::int32_t nodes_used;       ///< MCTS nodes allocated this call (<= kMaxNodes)
  std::int32_t warm_started;     ///< 1 if the previous best plan (shifted) seeded the search
  Outcome outcome;               ///< kConverged (tree exhausted: the plan is optimal), kIterationCap or kDeadline
};

/// The result of a planning call. steps[0..length) is the best plan found,
/// action == steps[0] is the action to take now.
struct Plan {
  Action action;
  PlanStep steps[kMaxHorizon];
  std::int32_t length;          ///< 1..horizon (shorter only if every cell gets explored)
  double expected_cost;         ///< horizon_cost + cost_to_go (person-minutes)
  double horizon_cost;          ///< integral of R(t) over the plan's actions (trapezoid per action)
  double cost_to_go;            ///< R_H * T_rest / 2 after the last action
  double search_cost;           ///< the objective the search minimised (== expected_cost for kPaper and the baselines)
  PlanDiagnostics diag;
};

/// The search situation. Arrays have nx*ny entries, indexed c = j*nx + i
/// (i east, j north); they are read only during the call.
struct PlannerInput {
  std::int32_t nx;               ///< cells east, >= 1
  std::int32_t ny;               ///< cells north, >= 1; nx*ny <= kMaxCells
  double hx;                     ///< cell width east (m), > 0
  double hy;                     ///< cell height north (m), > 0
  const double* mu;              ///< [nx*ny] belief mu_c >= 0 (ignored for explored cells)
  const double* explore_time;    ///< [nx*ny] T_c > 0 (minutes)
  const std::uint8_t* explored;  ///< [nx*ny] nonzero = explored
  std::int32_t uav_cell;         ///< current cell of the UAV (may be unexplored: then "explore here" is an action)
  std::int32_t origin_cell;      ///< mission start cell (lawnmower corner); -1: use uav_cell
  double speed_mps;              ///< flight speed (m/s), > 0 (paper: 10)
};

/// What the search minimises (see the top of this file).
enum class PlanObjective : std::uint8_t {
  kPaper = 0,        ///< J: horizon cost + lawnmower cost-to-go R_H * T_rest / 2 (docs/model.md 6)
  kHorizonMean = 1,  ///< horizon cost / plan duration: the mean of R(t) over the plan (no cost-to-go)
  kRate = 2,         ///< -(R_0 - R_H) / plan duration: expected targets found per minute over the plan,
                     ///< negated (no cost-to-go); the half-time is the time to find a fixed amount

};

/// How MCTSJump picks its jump targets.
enum class JumpChoice : std::uint8_t {
  kLargestMu = 0,  ///< the num_jumps unexplored cells of largest mu_c (the paper)
  kBestRate = 1,   ///< the num_jumps cells of largest mu_c / (flight from the UAV + T_c) (greedy's ranking)
};

/// In which order a freshly expanded tree node's children are tried (each unvisited child is
/// tried once, in this order, before UCT ranks them).
enum class ChildOrder : std::uint8_t {
  kDirection = 0,  ///< the paper's: stay, then the 8 directions south-west to north-east, then the jumps
  kGreedy = 1,     ///< by mu_c / (flight + T_c) from the node's cell (greedy's ranking; stable), then
                   ///< the cells the plan has already explored (fly-throughs), in direction order
};

/// Planner options (a mission option in the pack; see default_mcts_options).
/// Brace-initialising only the first five fields gives the paper's planner
/// (objective kPaper, jumps kLargestMu, child order kDirection, no deep jumps).
struct PlannerOptions {
  std::int32_t horizon;        ///< actions per plan, 1..kMaxHorizon (paper: 20)
  std::int32_t num_jumps;      ///< 0: MCTS; > 0: MCTSJump with that many jump targets (paper: 10), <= kMaxJumps
  double exploration;          ///< UCT constant c on min-max normalized costs (see mcts.cpp), >= 0
  double rollout_random;       ///< probability in [0,1] of a uniform random rollout move (else locally greedy)
  std::int32_t expand_visits;  ///< a tree leaf gets its children once visited this often, 1..1000000
  PlanObjective objective;     ///< what the search minimises
  JumpChoice jumps;            ///< how jump targets are ranked
  ChildOrder child_order;      ///< order in which untried children are tried
  std::int32_t deep_jumps;     ///< MCTSJump: jumps per node below the root (0: the paper, jumps only at
                               ///< the root), 0..kMaxJumps: the cells of best mu_c / (flight + T_c) from the
                               ///< node's cell among the 32 best such cells from the UAV, not yet explored in
                               ///< the plan and not adjacent; ignored when num_jumps == 0
};

/// MCTS defaults (the paper's planner): horizon 20, no jumps, exploration 0.3, rollout_random
/// 0.3, expand_visits 8, objective kPaper, jumps kLargestMu. Exploration and expand_visits were
/// chosen by the sweeps in bench/bench_planner.cpp; objective, jumps and rollout_random were kept
/// because the alternatives (kHorizonMean, kBestRate, rollout_random 0.1) did not shorten the
/// half-time of sar-experiment, paired by replicate (docs/planner.md).
PlannerOptions default_mcts_options() noexcept;
/// MCTSJump defaults: as default_mcts_options with num_jumps = 10.
PlannerOptions default_mcts_jump_options() noexcept;
/// The alternative planner of docs/planner.md: as default_mcts_options with objective
/// kHorizonMean, jumps kBestRate and rollout_random 0.1.
PlannerOptions rate_mcts_options() noexcept;

/// One MCTS tree node (24 bytes). Children of a node are contiguous.
struct PlannerNode {
  double mean_cost;          ///< mean cost of the plans through this node
  std::uint32_t visits;
  std::int32_t first_child;  ///< index of the first child, -1 if not expanded
  float inv_sqrt_visits;     ///< 1 / sqrt(visits), cached for UCT
  std::uint16_t cell;        ///< target cell of the action leading here
  std::uint8_t dir;          ///< neighbour direction 0..8 ((dj+1)*3 + di+1), 255 for a jump
  std::uint8_t flags;        ///< bits 0..5: number of children; bit 6: all children visited; bit 7: closed (subtree exhausted)
};
static_assert(sizeof(PlannerNode) == 24, "PlannerNode layout");
static_assert(kMaxCells <= 65535, "PlannerNode stores cells in 16 bits");

/// Caller-owned planner state: node pool, PRNG, the previous best plan
/// (warm start), scratch arrays and counters. Contract: only rng, prev,
/// prev_length and the counters carry information from one plan_mcts call to
/// the next; nodes, mark and epoch are rebuilt by every call (so the runtime
/// keeps them in scratch memory shared with the inference). Plain data; initialize with
/// planner_reset before the first call. sizeof(PlannerState) is about
/// 24*kMaxNodes + 13*kMaxCells + 8*kBonusTable bytes.
struct PlannerState {
  PlannerNode nodes[kMaxNodes];
  std::uint32_t mark[kMaxCells];   ///< per-plan explored marks (epoch stamps)
  std::int32_t queue[kMaxCells];   ///< breadth-first search scratch
  std::uint8_t toward[kMaxCells];  ///< per cell: low 4 bits the direction of a step toward the nearest unexplored cell, high 4 bits which neighbours exist
  std::uint32_t nbord[kMaxCells];  ///< per cell: its unexplored neighbours' directions + 1, 4 bits each, best greedy ratio first, 0 ends
  double bonus[kBonusTable];       ///< c sqrt(ln N) (c: the exploration constant) per visit count or bucket (entry 0: N = 1), filled in index order as far as a call needs (the rest: stale)
  std::uint32_t epoch;
  std::uint64_t rng[4];            ///< xoshiro256** state
  Action prev[kMaxHorizon];        ///< previous best plan
  std::int32_t prev_length;        ///< 0: none
  std::int32_t nodes_used;
  std::int64_t calls;              ///< planning calls since reset
  std::int64_t total_iterations;   ///< MCTS iterations since reset
};

/// Seeds the PRNG (splitmix64 of seed), forgets the warm start and zeroes the
/// counters. O(1) (the pool and marks are rebuilt per call). Does not allocate.
void planner_reset(PlannerState& state, std::uint64_t seed) noexcept;

/// MCTS (options.num_jumps == 0) or MCTSJump (num_jumps > 0) over plans of
/// options.horizon actions from in.uav_cell (docs/model.md 6). Root actions: the
/// 8 neighbours (explore if unexplored, fly-through if explored), the UAV's
/// own cell if unexplored, and for MCTSJump jumps to the num_jumps unexplored
/// cells ranked by options.jumps (largest mu_c, or largest mu_c / (flight +
/// T_c); ties: lower index; merged with the neighbour actions when they
/// coincide). Deeper actions: the 8 neighbour moves. Plans are ranked by
/// options.objective (Plan::search_cost); Plan::expected_cost is J.
/// The plan is seeded with the greedy plan over the tree's moves, for
/// MCTSJump also with the baseline greedy plan (plan_greedy's: it jumps at
/// every step, so its first action may be a jump to a cell outside the jump
/// list), and with the previous best plan shifted by one step (if its first
/// action was taken); the best plan found
/// (minimum search_cost) is returned, so *out is never worse than the greedy
/// plan in that objective.
///
/// Budget: stops after budget.max_iterations iterations (if > 0; bit-for-bit
/// deterministic for a given state, i.e. seed and call history) or before
/// an iteration whose predicted duration (the longest interval between two
/// clock reads seen in this call) would end after budget.deadline_ns on
/// *clock; it returns no later than the deadline plus one iteration (when
/// the prediction holds: preemption of the caller's thread is not foreseen).
/// The O(nx*ny) set-up and the greedy seed always run (about 20 us on
/// 50 x 33 on x86-64): if the deadline has passed on entry, the greedy plan
/// is returned (iterations = 0, outcome kDeadline, one clock read).
/// The tree is exhausted (outcome kConverged, plan optimal) on tiny problems.
/// When the node pool is full the search continues with rollouts.
///
/// Time O(nx*ny*(1 + num_jumps)) set-up plus O(horizon * 8) per iteration;
/// clock->now_ns is called once per iteration. Does not allocate.
/// Fails (*out unspecified, state unchanged except the PRNG) with
/// kInvalidArgument (null arrays/out, nx*ny outside 1..kMaxCells, non-finite
/// or non-positive hx/hy/speed/T_c, negative or non-finite mu, bad options,
/// no iteration cap and no deadline, a deadline without a clock),
/// kOutOfRange (uav_cell or origin_cell outside the lattice), kNoUnexplored.
[[nodiscard]] Status plan_mcts(const PlannerInput& in, const PlannerOptions& options,
                               PlannerState& state, const Budget& budget,
                               const Clock* clock, Plan* out) noexcept;

/// Greedy baseline: repeatedly flies to and explores the unexplored cell
/// maximizing mu_c / (flight + T_c) (ties: lower index), options.horizon
/// times (or until all are explored). Only options.horizon is used.
/// Time O(horizon * nx*ny). Does not allocate. Fails as plan_mcts's input
/// validation (no budget is needed).
[[nodiscard]] Status plan_greedy(const PlannerInput& in, const PlannerOptions& options,
                                 Plan* out) noexcept;

/// Lawnmower baseline: visits the cells in the boustrophedon order of
/// lawnmower_cell (rows along the longer side of the region, from the corner
/// nearest in.origin_cell), exploring the next options.horizon unexplored
/// cells of that order (kExplore if adjacent, else kJump). Only
/// options.horizon is used. Time O(nx*ny). Does not allocate. Fails as
/// plan_greedy.
[[nodiscard]] Status plan_lawnmower(const PlannerInput& in, const PlannerOptions& options,
                                    Plan* out) noexcept;

/// The k-th cell (0 <= k < nx*ny) of the boustrophedon order on an nx x ny
/// lattice of hx x hy cells starting at the corner nearest origin_cell
/// (ties: lower cell index): rows along the longer side (nx*hx >= ny*hy:
/// east-west rows), consecutive cells orthogonally adjacent. O(1).
/// Returns -1 for k or origin_cell out of range.
std::int32_t lawnmower_cell(std::int32_t nx, std::int32_t ny, double hx, double hy,
                            std::int32_t origin_cell, std::int32_t k) noexcept;

/// Costs a fixed plan from in.uav_cell (docs/model.md 6): each action flies
/// straight to its target; the kind is derived (kExplore / kJump if the
/// target is unexplored at that point of the plan, adjacent or not;
/// kFlyThrough otherwise) and written to out->steps. Fills out->steps,
/// length, horizon_cost, cost_to_go, expected_cost; diag zeroed.
/// cells[n] are cell indices, 1 <= n <= kMaxHorizon. Time O(nx*ny + n).
/// Does not allocate. Fails with kInvalidArgument or kOutOfRange.
[[nodiscard]] Status evaluate_plan(const PlannerInput& in, const std::int32_t* cells,
                                   std::int32_t n, Plan* out) noexcept;

}  // namespace sarrt
