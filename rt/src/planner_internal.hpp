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

/// Number of "good cells" (first in the Smith order) of the location term.
inline constexpr std::int32_t kSmithTop = 16;

/// The kSmithLocal cost-to-go (planner.hpp): W, the per-cell gains (in a
/// caller array) and the kSmithTop first cells of the Smith order.
struct SmithCtg {
  double W;
  const double* gain;            ///< [n] g_c (unexplored cells only)
  std::int32_t ntop;
  std::int32_t top[kSmithTop];   ///< cells, Smith order
  std::int32_t top_i[kSmithTop], top_j[kSmithTop];
};

/// Sorts the unexplored cells by descending mu_c / T_c (ties: lower index;
/// heap sort in idx[kMaxCells], no recursion) and fills gain[] and *out.
/// O(n log n).
void smith_setup(const Lattice& lat, const PlannerInput& in, std::int32_t* idx, double* gain,
                 SmithCtg* out) noexcept;

/// The cost-to-go of kSmithLocal after a plan that collected the gains G
/// and ends in (pi, pj) with R_H = R: max(0, W - G) + R * flight to the
/// nearest of the top cells (planned or not: excluding the planned ones made
/// exploring a good cell raise the cost-to-go by the flight to the next one,
/// and the search then hovered beside the good cells; docs/planner.md). One sqrt.
inline double smith_ctg(const Lattice& lat, const SmithCtg& sm, double G, double R, std::int32_t pi,
                        std::int32_t pj) noexcept {
  double best = -1.0;
  for (std::int32_t k = 0; k < sm.ntop; ++k) {
    const double dx = static_cast<double>(sm.top_i[k] - pi) * lat.hx;
    const double dy = static_cast<double>(sm.top_j[k] - pj) * lat.hy;
    const double d2 = dx * dx + dy * dy;
    if (best < 0.0 || d2 < best) best = d2;
  }
  const double rest = sm.W - G;
  return (rest > 0.0 ? rest : 0.0) + (best > 0.0 ? R * (std::sqrt(best) * lat.inv_speed_min) : 0.0);
}

/// Costs cells[0..n) from in.uav_cell into *out (MODEL.md 6), deriving the
/// kinds; search_cost by sm (kSmithLocal), horizon cost / duration (mean:
/// kHorizonMean) or = expected_cost.
/// Arithmetic identical to the MCTS simulation. O(n^2).
void replay(const Lattice& lat, const PlannerInput& in, const Totals& tot,
            const std::int32_t* cells, std::int32_t n, const SmithCtg* sm, bool mean, Plan* out) noexcept;

}  // namespace planner_detail
}  // namespace sarrt
