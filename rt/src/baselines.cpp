// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// baselines.cpp: the greedy and lawnmower planners (docs/model.md 6), with the
// same Plan output as MCTS so that the experiment runner treats them alike.
#include "planner_internal.hpp"
#include "sarrt/planner.hpp"

namespace sarrt {

using namespace planner_detail;

Status plan_greedy(const PlannerInput& in, const PlannerOptions& options, Plan* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  Lattice lat;
  Totals tot;
  const Status s = validate(in, options.horizon, &lat, &tot);
  if (s != Status::kOk) return s;
  std::int32_t cells[kMaxHorizon];
  const std::int32_t n = greedy_plan(lat, in, options.horizon, cells);
  replay(lat, in, tot, cells, n, PlanObjective::kPaper, out);
  out->diag = PlanDiagnostics{0, 1, 0, 0, Outcome::kConverged};
  return Status::kOk;
}

Status plan_lawnmower(const PlannerInput& in, const PlannerOptions& options, Plan* out) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  Lattice lat;
  Totals tot;
  const Status s = validate(in, options.horizon, &lat, &tot);
  if (s != Status::kOk) return s;
  const std::int32_t origin = in.origin_cell < 0 ? in.uav_cell : in.origin_cell;
  std::int32_t cells[kMaxHorizon];
  std::int32_t n = 0;
  for (std::int32_t k = 0; k < lat.n && n < options.horizon; ++k) {
    const std::int32_t c = lawnmower_cell(in.nx, in.ny, in.hx, in.hy, origin, k);
    if (!in.explored[c]) cells[n++] = c;
  }
  replay(lat, in, tot, cells, n, PlanObjective::kPaper, out);
  out->diag = PlanDiagnostics{0, 1, 0, 0, Outcome::kConverged};
  return Status::kOk;
}

}  // namespace sarrt
