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
/// (absolute, on the Clock) plus one iteration's predicted worst case.
/// One rule for update() and plan() with every strategy: Budget{0, 0} (no
/// cap and no deadline) is no budget and refused with kInvalidArgument, as
/// is a deadline without a clock; a deadline already passed is a zero
/// budget: plan() still returns a valid action (the greedy one), update()
/// does the least its contract allows.
struct Budget {
  std::int64_t max_iterations;   ///< <= 0: no iteration cap (then a deadline is required)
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
