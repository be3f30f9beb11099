// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// planner_internal.hpp: helpers shared by mcts.cpp, baselines.cpp and
// planner_common.cpp. Not part of the public API.
#pragma once
#include <cmath>
#include <cstdint>

#include "sarrt/planner.hpp"

namespace sarrt {
namespace planner_detail {

/// Direction d = (dj+1)*3 + (di+1); 4 is "stay".
inline constexpr std::int32_t kDirDx[9] = {-1, 0, 1, -1, 0, 1, -1, 0, 1};
inline constexpr std::int32_t kDirDy[9] = {-1, -1, -1, 0, 0, 0, 1, 1, 1};
inline constexpr std::uint8_t kDirJump = 255;

/// Lattice geometry and flight times (minutes). Every flight time, table or
/// not, goes through flight_ij so that the same move costs the same bits.
struct Lattice {
  std::int32_t nx, ny, n;
  double hx, hy;
  double inv_speed_min;  ///< 1 / (speed * 60): metres -> minutes
  double fl[9];          ///< flight time per direction
  std::int32_t doff[9];  ///< cell offset per direction

  double flight_ij(std::int32_t di, std::int32_t dj) const noexcept {
    const double dx = static_cast<double>(di) * hx;
    const double dy = static_cast<double>(dj) * hy;
    return std::sqrt(dx * dx + dy * dy) * inv_speed_min;
  }
  double flight(std::int32_t a, std::int32_t b) const noexcept {
    return flight_ij(b % nx - a % nx, b / nx - a / nx);
  }
  bool adjacent_or_same(std::int32_t a, std::int32_t b) const noexcept {
    const std::int32_t di = b % nx - a % nx, dj = b / nx - a / nx;
    return di >= -1 && di <= 1 && dj >= -1 && dj <= 1;
  }
};

/// Totals over the unexplored cells.
struct Totals {
  double R;             ///< sum of mu_c
  double T;             ///< sum of T_c
  std::int32_t count;   ///< number of unexplored cells
};

/// Validates the input (see plan_mcts for the failure causes) and the
/// horizon, fills *lat and *tot. O(nx*ny).
Status validate(const PlannerInput& in, std::int32_t horizon, Lattice* lat, Totals* tot) noexcept;

/// Validates options (horizon, jumps, exploration, rollout_random).
bool options_ok(const PlannerOptions& o) noexcept;

/// True if candidate (ratio mu/d) beats incumbent: larger mu/d, then smaller
/// d; equal: false (the earlier one stays). d > 0.
inline bool greedy_better(double mu_a, double d_a, double mu_b, double d_b) noexcept {
  const double lhs = mu_a * d_b, rhs = mu_b * d_a;
  if (lhs != rhs) return lhs > rhs;
  return d_a < d_b;
}

/// The unexplored cell maximizing mu_c / (flight(from, c) + T_c), skipping
/// cells with skip_a[c] nonzero (may be null) and cells listed in
/// skip_cells[0..nskip). -1 if none. O(nx*ny * (1 + nskip)).
std::int32_t greedy_target(const Lattice& lat, const PlannerInput& in, std::int32_t from,
                           const std::int32_t* skip_cells, std::int32_t nskip) noexcept;

/// The baseline greedy plan from in.uav_cell: up to horizon cells, each the
/// greedy_target from the previous one (cells chosen earlier count as
/// explored); with first >= 0 (a valid cell) the plan's first cell is
/// `first` and greedy continues from it. Returns its length.
/// O(horizon^2 + horizon * nx*ny).
std::int32_t greedy_plan(const Lattice& lat, const PlannerInput& in, std::int32_t horizon,
                         std::int32_t* cells, std::int32_t first = -1) noexcept;

/// Costs cells[0..n) from in.uav_cell into *out (docs/model.md 6), deriving the
/// kinds; search_cost as plan_mcts ranks plans under `objective`
/// (expected_cost for kPaper).
/// Arithmetic identical to the MCTS simulation. O(n^2).
void replay(const Lattice& lat, const PlannerInput& in, const Totals& tot,
            const std::int32_t* cells, std::int32_t n, PlanObjective objective, Plan* out) noexcept;

}  // namespace planner_detail
}  // namespace sarrt
