// sarrt/rt.hpp: the device runtime's public C++ API.
//
//   init(pack) -> [observe(cell, n, m) -> update(budget) -> plan(budget)]*
//
// All state lives in one caller-owned Workspace (plain fixed arrays sized by
// rt/config.hpp; sizeof(Workspace) is the RAM footprint). The pack is read
// in place and must outlive the workspace. No function allocates, throws or
// blocks past its budget; every one is noexcept. A call that fails returns
// its Status and changes nothing already stored. Reaching an iteration cap
// or a deadline is an Outcome in a report, not an error. A pack changed
// after init is never read: update/plan check it first, verify_pack scrubs
// it (scrub.hpp); once it is found changed, observe, move_to, update and
// plan fail with kCorruptPack and the last good belief stays readable.
#pragma once
#include <cstddef>
#include <cstdint>

#include "sarrt/belief.hpp"
#include "sarrt/budget.hpp"
#include "sarrt/config.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/ldl.hpp"
#include "sarrt/pack.hpp"
#include "sarrt/planner.hpp"
#include "sarrt/scrub.hpp"
#include "sarrt/status.hpp"

namespace sarrt {

/// Which planner plan() runs.
enum class Strategy : std::int32_t { kMcts = 0, kMctsJump = 1, kGreedy = 2, kLawnmower = 3 };

struct Options {
  Strategy strategy;        ///< default kMctsJump
  PlannerOptions planner;   ///< horizon, jumps (overridden by strategy), UCT constant
  std::uint64_t seed;       ///< planner PRNG seed (deterministic for a given seed)
  std::int32_t max_eb_steps;  ///< EB trial points per part per update (default 1)
};

/// Defaults: MCTSJump with default_mcts_jump_options(), seed 1, 1 EB step.
Options default_options() noexcept;

/// One visited cell: n detected persons, m of them injured (MODEL.md 2).
/// Counts are doubles so that bad input (NaN, negative, fractional) from a
/// link can be refused: they must be finite integers, 0 <= m <= n <= 1e6.
/// explored_fraction in (0, 1] scales the exposure E_c = fraction * A_c.
struct Observation {
  std::int32_t cell;
  double detected;
  double injured;
  double explored_fraction;
};

/// What update() did.
struct UpdateReport {
  Outcome outcome;                  ///< worst of the parts (kFailedKeptLast > kDeadline > kIterationCap > kConverged)
  LaplaceReport part[kNumParts];    ///< per part (part 1 zero in persons-only missions)
  std::int32_t observations;        ///< observations included in the posterior
};

/// Snapshot of the runtime state. O(N) (sums the belief map).
struct Diagnostics {
  bool initialized;
  std::int32_t n_cells;
  std::int32_t n_observed;          ///< observations accepted
  std::int32_t n_pending;           ///< accepted but not yet in the posterior (update() pending)
  std::int32_t uav_cell;
  double theta[kNumParts][2];       ///< (log rho, log sigma) per part
  double log_ml[kNumParts];
  double remaining_expected;        ///< R = sum of mu_c over unexplored cells
  PlanDiagnostics last_plan;
  std::uint64_t workspace_bytes;    ///< sizeof(Workspace)
};

/// The whole runtime state. Treat as opaque; fields are public for tests and
/// tools. Zero-initialization is not required: init() sets everything.
struct Workspace {
  bool initialized;
  Options opt;
  PackView pack;
  GmrfTable gmrf;
  LaplaceModel model[kNumParts];
  PartData data[kNumParts];
  PartPosterior post[kNumParts];
  std::int32_t n_parts;             ///< 1 (persons only) or 2
  std::int32_t n_observed;
  std::int32_t n_in_posterior;
  std::int32_t uav_cell;
  bool dirty[kNumParts];            ///< part has information not yet in its posterior
  Outcome last_outcome[kNumParts];  ///< of the part's last update
  std::uint8_t explored[kMaxCells];
  double mu[kMaxCells];             ///< belief map (MODEL.md 5), 0 at explored cells
  double area_km2;                  ///< A_c
  PlanDiagnostics last_plan;
  /// What the planner keeps between calls (PRNG, previous best plan for the
  /// warm start, counters); its node pool and marks are rebuilt per call and
  /// live in the scratch union, so they cost no RAM beyond the inference's.
  struct PlannerKeep {
    std::uint64_t rng[4];
    Action prev[kMaxHorizon];
    std::int32_t prev_length;
    std::int32_t nodes_used;
    std::int64_t calls;
    std::int64_t total_iterations;
  } planner_keep;
  ScrubState scrub;                 ///< pack scrub and guard (scrub.hpp), armed by init
  union {                           ///< scratch: validation in init, inference in update, the tree in plan
    PackScratch pack;
    LaplaceScratch laplace;
    PlannerState planner;
  } scratch;
};

/// Validates the pack (validate_pack), binds both model parts, computes the
/// prior posterior (a bounded fit with no data: the mode is the prior mean)
/// and its belief map, seeds the planner. Time: validation O(pack size) plus
/// one factorization and one selected inverse per part. Fails with the pack
/// status (kBadMagic, kBadVersion, kBadChecksum, kCorruptPack, kMisaligned,
/// kCapacity), kInvalidArgument for bad options or a null pointer, or a
/// numerical status; on failure `ws` keeps its previous state (an
/// initialized workspace stays usable).
[[nodiscard]] Status init(Workspace& ws, const void* pack, std::size_t pack_len, const Options& opt) noexcept;

/// Records that the UAV explored a cell (it is now there). The posterior is
/// brought up to date by update(); the cell's belief drops to 0 at once.
/// O(1). Fails with kNotInitialized, kOutOfRange (cell), kAlreadyExplored,
/// kInvalidArgument (NaN/negative/fractional/absurd counts, m > n, fraction
/// outside (0, 1]); then nothing changes.
[[nodiscard]] Status observe(Workspace& ws, const Observation& obs) noexcept;

/// Records a fly-through: the UAV is now in `cell` without exploring it.
/// O(1). Fails with kNotInitialized or kOutOfRange.
[[nodiscard]] Status move_to(Workspace& ws, std::int32_t cell) noexcept;

/// Incremental Laplace + EB update of both parts with the observations since
/// the last update (laplace_update: warm start, bounded Newton, EB steps,
/// marginals), then the belief map. A part whose data carry no new
/// information (the injury part after cells with no detected person: a
/// Binomial(0, q) observation has likelihood 1) and whose last update
/// converged is skipped: recomputing would reproduce its posterior to the
/// solver tolerances. budget.max_iterations (> 0) caps the
/// factorizations per part; budget.deadline_ns (with clock) bounds the whole
/// call: each part is checked before each factorization. A numerical
/// failure keeps the last good posterior of that part (outcome
/// kFailedKeptLast, status kOk): never a half-updated belief.
/// Fails with kNotInitialized or kInvalidArgument (no cap and no deadline,
/// deadline without clock).
[[nodiscard]] Status update(Workspace& ws, const Budget& budget, const Clock* clock,
                            UpdateReport* report) noexcept;

/// Plans the next move with the configured strategy on the current belief
/// (plan_mcts / plan_greedy / plan_lawnmower). Always returns a valid action
/// when it returns kOk, even at a zero budget. Fails with kNotInitialized,
/// kNoUnexplored, kInvalidArgument (null out, bad budget).
[[nodiscard]] Status plan(Workspace& ws, const Budget& budget, const Clock* clock, Plan* out) noexcept;

/// The current state in brief. O(N).
Diagnostics diagnostics(const Workspace& ws) noexcept;

}  // namespace sarrt
