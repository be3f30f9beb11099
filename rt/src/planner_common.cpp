// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// planner_common.cpp: input validation, plan costing (docs/model.md 6), options,
// lawnmower order and the greedy target shared by the planners.
#include <cmath>

#include "planner_internal.hpp"
#include "sarrt/planner.hpp"

namespace sarrt {
namespace planner_detail {

namespace {
bool finite_pos(double x) noexcept { return std::isfinite(x) && x > 0.0; }
}  // namespace

bool options_ok(const PlannerOptions& o) noexcept {
  return o.horizon >= 1 && o.horizon <= kMaxHorizon && o.num_jumps >= 0 &&
         o.num_jumps <= kMaxJumps && std::isfinite(o.exploration) && o.exploration >= 0.0 &&
         std::isfinite(o.rollout_random) && o.rollout_random >= 0.0 && o.rollout_random <= 1.0 &&
         o.expand_visits >= 1 && o.expand_visits <= 1000000 &&
         (o.objective == PlanObjective::kPaper || o.objective == PlanObjective::kHorizonMean ||
          o.objective == PlanObjective::kRate) &&
         (o.jumps == JumpChoice::kLargestMu || o.jumps == JumpChoice::kBestRate) &&
         (o.child_order == ChildOrder::kDirection || o.child_order == ChildOrder::kGreedy) &&
         o.deep_jumps >= 0 && o.deep_jumps <= kMaxJumps && o.root_rollout >= 0 &&
         o.root_rollout <= kMaxRootRollout && std::isfinite(o.root_amount) &&
         o.root_amount >= 0.0 && o.root_amount <= 1.0;
}

Status validate(const PlannerInput& in, std::int32_t horizon, Lattice* lat, Totals* tot) noexcept {
  if (in.mu == nullptr || in.explore_time == nullptr || in.explored == nullptr)
    return Status::kInvalidArgument;
  if (in.nx < 1 || in.ny < 1 || in.nx > kMaxCells || in.ny > kMaxCells / in.nx)
    return Status::kInvalidArgument;
  if (!finite_pos(in.hx) || !finite_pos(in.hy) || !finite_pos(in.speed_mps))
    return Status::kInvalidArgument;
  if (horizon < 1 || horizon > kMaxHorizon) return Status::kInvalidArgument;
  const std::int32_t n = in.nx * in.ny;
  if (in.uav_cell < 0 || in.uav_cell >= n) return Status::kOutOfRange;
  if (in.origin_cell < -1 || in.origin_cell >= n) return Status::kOutOfRange;
  Totals t{0.0, 0.0, 0};
  for (std::int32_t c = 0; c < n; ++c) {
    if (!finite_pos(in.explore_time[c])) return Status::kInvalidArgument;
    if (in.explored[c]) continue;
    const double m = in.mu[c];
    if (!std::isfinite(m) || m < 0.0) return Status::kInvalidArgument;
    t.R += m;
    t.T += in.explore_time[c];
    ++t.count;
  }
  if (t.count == 0) return Status::kNoUnexplored;
  lat->nx = in.nx;
  lat->ny = in.ny;
  lat->n = n;
  lat->hx = in.hx;
  lat->hy = in.hy;
  lat->inv_speed_min = 1.0 / (in.speed_mps * 60.0);
  for (std::int32_t d = 0; d < 9; ++d) {
    lat->fl[d] = lat->flight_ij(kDirDx[d], kDirDy[d]);
    lat->doff[d] = kDirDy[d] * in.nx + kDirDx[d];
  }
  *tot = t;
  return Status::kOk;
}

std::int32_t greedy_target(const Lattice& lat, const PlannerInput& in, std::int32_t from,
                           const std::int32_t* skip_cells, std::int32_t nskip) noexcept {
  std::int32_t best = -1;
  double best_mu = 0.0, best_d = 1.0;
  const std::int32_t fi = from % lat.nx, fj = from / lat.nx;
  for (std::int32_t j = 0, c = 0; j < lat.ny; ++j) {
    for (std::int32_t i = 0; i < lat.nx; ++i, ++c) {  // c = j * nx + i, in index order
      if (in.explored[c]) continue;
      const double d = lat.flight_ij(i - fi, j - fj) + in.explore_time[c];
      if (best < 0 || greedy_better(in.mu[c], d, best_mu, best_d)) {
        // a skipped cell is left out; looked up only for a cell that would win
        bool skip = false;
        for (std::int32_t k = 0; k < nskip; ++k) skip = skip || skip_cells[k] == c;
        if (skip) continue;
        best = c;
        best_mu = in.mu[c];
        best_d = d;
      }
    }
  }
  return best;
}

std::int32_t greedy_plan(const Lattice& lat, const PlannerInput& in, std::int32_t horizon,
                         std::int32_t* cells, std::int32_t first) noexcept {
  std::int32_t n = 0, pos = in.uav_cell;
  if (first >= 0 && horizon > 0) cells[n++] = pos = first;
  while (n < horizon) {
    // Cells chosen earlier in the plan count as explored (certainty equivalence).
    const std::int32_t c = greedy_target(lat, in, pos, cells, n);
    if (c < 0) break;
    cells[n++] = c;
    pos = c;
  }
  return n;
}

void replay(const Lattice& lat, const PlannerInput& in, const Totals& tot,
            const std::int32_t* cells, std::int32_t n, PlanObjective objective, Plan* out) noexcept {
  double R = tot.R, Trest = tot.T, cost = 0.0, t = 0.0;
  std::int32_t pos = in.uav_cell;
  for (std::int32_t k = 0; k < n; ++k) {
    const std::int32_t c = cells[k];
    bool unexplored = in.explored[c] == 0;
    for (std::int32_t q = 0; q < k && unexplored; ++q) unexplored = cells[q] != c;
    double d = lat.flight(pos, c);
    double Rn = R;
    ActionKind kind = ActionKind::kFlyThrough;
    if (unexplored) {
      d += in.explore_time[c];
      Rn = R - in.mu[c];
      Trest -= in.explore_time[c];
      kind = lat.adjacent_or_same(pos, c) ? ActionKind::kExplore : ActionKind::kJump;
    }
    cost += d * (R + Rn) * 0.5;
    out->steps[k] = PlanStep{c, kind, t, t + d};
    t += d;
    R = Rn;
    pos = c;
  }
  out->length = n;
  out->action = Action{out->steps[0].cell, out->steps[0].kind};
  out->horizon_cost = cost;
  out->cost_to_go = R * Trest * 0.5;
  out->expected_cost = cost + out->cost_to_go;
  out->search_cost = out->expected_cost;
  if (objective == PlanObjective::kHorizonMean) out->search_cost = cost / t;
  if (objective == PlanObjective::kRate) out->search_cost = (R - tot.R) / t;
}

}  // namespace planner_detail

using namespace planner_detail;

PlannerOptions default_mcts_options() noexcept {
  return PlannerOptions{20, 0, 0.3, 0.3, 8, PlanObjective::kPaper, JumpChoice::kLargestMu, ChildOrder::kDirection, 0, 0, 0.0};
}

PlannerOptions rate_mcts_options() noexcept {
  return PlannerOptions{20, 0, 0.3, 0.1, 8, PlanObjective::kHorizonMean, JumpChoice::kBestRate, ChildOrder::kDirection, 0, 0, 0.0};
}

PlannerOptions default_mcts_jump_options() noexcept {
  PlannerOptions o = default_mcts_options();
  o.num_jumps = 10;
  return o;
}

void planner_reset(PlannerState& state, std::uint64_t seed) noexcept {
  // splitmix64 expands the seed into the xoshiro256** state (never all zero).
  std::uint64_t z = seed;
  for (std::int32_t k = 0; k < 4; ++k) {
    z += 0x9E3779B97F4A7C15ull;
    std::uint64_t x = z;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    state.rng[k] = x ^ (x >> 31);
  }
  state.epoch = 0;
  state.prev_length = 0;
  state.nodes_used = 0;
  state.calls = 0;
  state.total_iterations = 0;
}

std::int32_t lawnmower_cell(std::int32_t nx, std::int32_t ny, double hx, double hy,
                            std::int32_t origin_cell, std::int32_t k) noexcept {
  if (nx < 1 || ny < 1 || nx > kMaxCells || ny > kMaxCells / nx) return -1;
  const std::int32_t n = nx * ny;
  if (origin_cell < 0 || origin_cell >= n || k < 0 || k >= n) return -1;
  // Nearest corner to the origin in metres (squared); ties: lower cell index.
  const std::int32_t oi = origin_cell % nx, oj = origin_cell / nx;
  std::int32_t ci = 0, cj = 0;
  double best = -1.0;
  std::int32_t best_cell = 0;
  for (std::int32_t q = 0; q < 4; ++q) {
    const std::int32_t i = (q & 1) ? nx - 1 : 0, j = (q & 2) ? ny - 1 : 0;
    const double dx = static_cast<double>(i - oi) * hx, dy = static_cast<double>(j - oj) * hy;
    const double d2 = dx * dx + dy * dy;
    const std::int32_t cell = j * nx + i;
    if (best < 0.0 || d2 < best || (d2 == best && cell < best_cell)) {
      best = d2;
      best_cell = cell;
      ci = i;
      cj = j;
    }
  }
  const bool rows_east = static_cast<double>(nx) * hx >= static_cast<double>(ny) * hy;
  const std::int32_t len = rows_east ? nx : ny;  // cells per sweep row
  const std::int32_t row = k / len, p = k % len;
  const std::int32_t along = (row % 2 == 0) ? p : len - 1 - p;
  std::int32_t i, j;
  if (rows_east) {
    i = ci == 0 ? along : nx - 1 - along;
    j = cj == 0 ? row : ny - 1 - row;
  } else {
    j = cj == 0 ? along : ny - 1 - along;
    i = ci == 0 ? row : nx - 1 - row;
  }
  return j * nx + i;
}

Status evaluate_plan(const PlannerInput& in, const std::int32_t* cells, std::int32_t n,
                     Plan* out) noexcept {
  if (cells == nullptr || out == nullptr || n < 1 || n > kMaxHorizon)
    return Status::kInvalidArgument;
  Lattice lat;
  Totals tot;
  const Status s = validate(in, 1, &lat, &tot);
  if (s != Status::kOk) return s;
  for (std::int32_t k = 0; k < n; ++k)
    if (cells[k] < 0 || cells[k] >= lat.n) return Status::kOutOfRange;
  replay(lat, in, tot, cells, n, PlanObjective::kPaper, out);
  out->diag = PlanDiagnostics{0, 1, 0, 0, Outcome::kConverged};
  return Status::kOk;
}

}  // namespace sarrt
