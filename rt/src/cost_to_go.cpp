// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// cost_to_go.cpp: a location-aware cost-to-go by greedy completion, used by
// the root rollout of PlannerOptions::root_rollout (cost_to_go_internal.hpp,
// docs/planner.md section 7). The score of a candidate is the time until it
// has found a fixed expected amount X: the quantity the half-time measures
// (the time to find a fixed number of targets), here for the amount greedy
// finds in L actions, so that it never prefers a plan that finds the same
// amount later; the completion from the candidate's end is the baseline
// greedy, so the score knows where the candidate leaves the UAV.
#include "cost_to_go_internal.hpp"

namespace sarrt {
namespace planner_detail {

namespace {

/// One candidate's walk: prefix[0..nprefix), then greedy from its end.
/// flags (scratch, [n]) start as in.explored; a cell the walk explores is set,
/// and greedy_target runs on a copy of the input that sees flags as explored.
struct Walk {
  const Lattice& lat;
  const PlannerInput& in;
  std::uint8_t* flags;

  void restart() noexcept {
    for (std::int32_t c = 0; c < lat.n; ++c) flags[c] = in.explored[c];
  }
  bool open(std::int32_t c) const noexcept { return flags[c] == 0; }
  std::int32_t next(std::int32_t from) const noexcept {
    PlannerInput view = in;
    view.explored = flags;
    return greedy_target(lat, view, from, nullptr, 0);
  }

  /// Walks at most max_steps actions; returns the time X is reached (x > 0),
  /// or -1 if not (then *found_end, *t_end say where the walk stopped). The
  /// first `keep` actions go to cells (if not null); *ncells their number.
  double run(const std::int32_t* prefix, std::int32_t nprefix, double x, std::int32_t max_steps, std::int32_t keep,
             std::int32_t* cells, std::int32_t* ncells, double* found_end, double* t_end) noexcept {
    std::int32_t pos = in.uav_cell, n = 0;
    double found = 0.0, t = 0.0, crossed = -1.0;
    for (std::int32_t k = 0; k < max_steps; ++k) {
      const std::int32_t c = k < nprefix ? prefix[k] : next(pos);
      if (c < 0) break;
      double d = lat.flight(pos, c), gain = 0.0;
      if (open(c)) {
        d += in.explore_time[c];
        gain = in.mu[c];
        flags[c] = 1;
      }
      if (crossed < 0.0 && gain > 0.0 && found + gain >= x) crossed = t + d * ((x - found) / gain);
      found += gain;
      t += d;
      pos = c;
      if (cells != nullptr && n < keep) cells[n++] = c;
      if (crossed >= 0.0 && n >= keep && k + 1 >= nprefix) break;
    }
    if (ncells != nullptr) *ncells = n;
    *found_end = found;
    *t_end = t;
    return crossed;
  }
};

}  // namespace

std::int32_t root_rollout(const Lattice& lat, const PlannerInput& in, std::int32_t L, double amount, double R,
                          std::int32_t horizon,
                          const std::int32_t* best, std::int32_t nbest, const std::int32_t* roots,
                          std::int32_t nroots, std::uint8_t* flags, std::int32_t* out_cells,
                          std::int32_t* candidates) noexcept {
  Walk w{lat, in, flags};
  w.restart();
  // The reference: greedy's first L actions find X in T_X.
  double x = 0.0, tx = 0.0;
  (void)w.run(nullptr, 0, HUGE_VAL, L, 0, nullptr, nullptr, &x, &tx);
  *candidates = 1;
  if (!(x > 0.0) || !(tx > 0.0)) return 0;
  const double rate = x / tx;  // greedy's rate over its first L actions: extrapolates a short candidate
  if (amount > 0.0) x = amount * R;
  if (!(x > 0.0)) return 0;
  const std::int32_t max_steps = 2 * L + horizon;
  auto score = [&](const std::int32_t* prefix, std::int32_t np, std::int32_t* cells, std::int32_t* ncells) {
    w.restart();
    double f = 0.0, te = 0.0;
    const double t = w.run(prefix, np, x, max_steps, horizon, cells, ncells, &f, &te);
    return t >= 0.0 ? t : te + (x - f) / rate;
  };
  std::int32_t n = 0, tmp[kMaxHorizon];
  double best_t = score(nullptr, 0, out_cells, &n);
  auto offer = [&](const std::int32_t* prefix, std::int32_t np) {
    std::int32_t m = 0;
    const double t = score(prefix, np, tmp, &m);
    ++*candidates;
    if (t < best_t && m > 0) {
      best_t = t;
      n = m;
      for (std::int32_t k = 0; k < m; ++k) out_cells[k] = tmp[k];
    }
  };
  // Only candidates whose first action explores: a fly-through first costs
  // flight only to change where greedy starts from, and replanning after it
  // can fly back (the UAV then circles: docs/planner.md 7).
  const auto explores = [&](std::int32_t c) { return in.explored[c] == 0; };
  if (nbest > 0 && explores(best[0])) offer(best, nbest);
  for (std::int32_t k = 0; k < nroots; ++k)
    if (explores(roots[k])) offer(roots + k, 1);
  return n;
}

}  // namespace planner_detail
}  // namespace sarrt
