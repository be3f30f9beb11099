// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/budget.hpp: time and iteration budgets, the injected clock, outcomes.
#pragma once
#include <cstdint>

namespace sarrt {

/// Monotonic time source injected by the caller (function pointer + context).
/// now_ns must be cheap, non-blocking and never fail.
struct Clock {
  std::uint64_t (*now_ns)(void* ctx);
  void* ctx;
};

/// A budget: an iteration cap and/or a deadline. With deadline_ns == 0 the
/// result depends only on the inputs, the seed and max_iterations (bit-for-
/// bit deterministic); otherwise the call returns no later than deadline_ns
/// (absolute, on the Clock) plus one iteration's worst case: for update()
/// and laplace_update one factorization or one selected inverse (whichever
/// is longer; the clock is read before each), for plan() one planner
/// iteration (planner.hpp).
///
/// One meaning everywhere (update, laplace_update, plan, plan_mcts):
/// max_iterations > 0 caps the iterations (factorizations per model part
/// for update/laplace_update, planner iterations for plan); max_iterations
/// <= 0 means no cap and then a deadline is required. Budget{0, 0} (no cap,
/// no deadline) and a deadline without a clock are invalid arguments
/// (kInvalidArgument, nothing changed).
/// A deadline already passed is a zero budget: plan() still returns a
/// valid action (the greedy one), update() does the least its contract
/// allows (laplace.hpp).
struct Budget {
  std::int64_t max_iterations;   ///< > 0: cap; <= 0: no iteration cap (then a deadline is required)
  std::uint64_t deadline_ns;     ///< 0: none
};

/// How a bounded computation ended. Not an error.
enum class Outcome : std::int32_t {
  kConverged = 0,
  kIterationCap = 1,
  kDeadline = 2,
  kFailedKeptLast = 3,  ///< a numerical step failed; the last good result was kept
};

}  // namespace sarrt
