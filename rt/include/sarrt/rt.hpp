// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/rt.hpp: the device runtime's public C++ API.
//
//   init(pack) -> [observe(cell, n, m) -> update(budget) -> plan(budget)]*
//
// All state lives in caller-owned memory: one Workspace (plain fixed arrays
// sized by rt/config.hpp; sizeof(Workspace) is the RAM footprint), or one
// caller-provided region per piece (Memory: each piece can go into its own
// RAM block; memory_requirements gives the sizes before anything is allocated). The pack is read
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
  std::int32_t max_eb_steps;  ///< EB trial points per part per update, at most (default 6; laplace.hpp)
  /// Skewness-corrected marginal means for the belief map (simplified
  /// Laplace, sarrt/marginals.hpp): one more factorization per part and
  /// update, optional work inside the budget (laplace.hpp). Default off.
  bool simplified_laplace;
  /// Theta integration (laplace.hpp LaplaceOptions::theta_integration):
  /// each part's eta marginals, and so the belief map, are those of the
  /// mixture over a central composite design of 9 theta points around the
  /// EB estimate, so the belief carries theta's uncertainty: belief() is
  /// E[lambda r q] under the mixture, eta_sd() the mixture's SD, eta_mean()
  /// the location that gives the belief map the mixture's expectation (not
  /// the mixture's mean: laplace.hpp). Up to 8 more Newton runs and selected
  /// inverses per part and update (README "Speed"), optional work after
  /// the commit inside the same budget: a cut design mixes the points done
  /// and the part's outcome says kIterationCap / kDeadline. theta, log_ml
  /// and the EB path are unchanged. Default off.
  bool theta_integration;
  /// Posterior sampling (sarrt/posterior_draw.hpp, docs/planner.md 8):
  /// 0 (default): plan() plans on the belief map. H > 0: plan() plans on
  /// the belief map of one joint draw of the posterior (posterior_draw),
  /// whose standard normals are kept for H consecutive plan() calls and
  /// then renewed (draw k = calls / H, seed a fixed function of seed and k),
  /// so that a kept draw moves with the posterior instead of jumping at
  /// every decision; H = 1 is a fresh draw per call. Costs one
  /// factorization and one solve per part per plan() call before the
  /// search, outside budget.max_iterations; with a deadline the clock is
  /// read before each part and a deadline already passed (or a failed
  /// factorization) plans on the belief map instead. belief() stays the
  /// posterior's belief map. 0..1000000.
  std::int32_t posterior_draw_hold;
  /// With posterior_draw_hold > 0: the fraction s in [0, 1) of the
  /// posterior variance that the draw leaves to the belief map's
  /// expectation (posterior_draw's shrink): 0 (default) a full draw, s -> 1
  /// the belief map itself.
  double posterior_draw_shrink;
  /// Knowledge-gradient choice of the next cell
  /// (sarrt/knowledge_gradient.hpp, docs/planner.md 9 and 11), used by
  /// Strategy::kGreedy and Strategy::kMctsJump (kMcts and the lawnmower
  /// ignore it): 0 (default) off; 1 the candidate of largest expected
  /// two-step rate V(c) after the observation at c (two factorizations and
  /// kKgCandidates solves per part per plan() call, outside
  /// budget.max_iterations; with a deadline the clock is read first and
  /// before each part's factorization, and a passed deadline or a failed
  /// factorization plans as without the option); 2 the certainty-equivalent twin V_CE(c) (b = 0:
  /// the two-step rate on the belief map, no factorization). Greedy: the
  /// candidates are its kKgCandidates best rates, and the plan continues
  /// as greedy from the chosen cell. MCTSJump: after its search, its own
  /// first cell (unless the plan starts with a fly-through) is scored with
  /// the candidates (knowledge_gradient_scores' `must`); when it has the
  /// largest value the search's plan is returned unchanged, otherwise the
  /// plan explores the chosen cell and continues as greedy, with the
  /// search's diagnostics. The scores come after the search, so a deadline
  /// the search uses up skips them (the search's plan): give MCTSJump an
  /// iteration budget, or a deadline earlier by the scores' time.
  /// 0..2; not with posterior_draw_hold > 0.
  std::int32_t knowledge_gradient;
};

/// Defaults: MCTSJump with default_mcts_jump_options(), seed 1, 1 EB step.
Options default_options() noexcept;

/// One visited cell: n detected persons, m of them injured (docs/model.md 2).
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

/// Capacity profile of this build (rt/config.hpp), recorded in the state and
/// compared by init(): 1 = host, 2 = cortex_m7, plus 16 * the pointer size.
inline constexpr std::uint32_t kProfileTag =
#if defined(SARRT_PROFILE_CORTEX_M7)
    2u
#else
    1u
#endif
    + 16u * static_cast<std::uint32_t>(sizeof(void*));

/// The pieces of the runtime's memory. A firmware gives each piece as its
/// own region (Memory, init(Memory)), so that each can go into a RAM block
/// of its own; init(Workspace&) carves all of them out of one Workspace.
enum class Piece : std::int32_t {
  kState = 0,        ///< header, options, pack view, eigenvalue table, models, counters, planner warm start
  kPartData = 1,     ///< observations of the parts (PartData per part)
  kPosteriors = 2,   ///< posteriors of the parts (PartPosterior per part)
  kBelief = 3,       ///< belief map and explored flags
  kScratch = 4,      ///< inference work vectors (LaplaceScratch)
  kFactorSeg0 = 5,   ///< factor values, slots before the split column (D and the first columns of L);
                     ///< the planner's tree and init's validation scratch overlap it (or segment 1,
                     ///< if segment 0 is smaller than the tree)
  kFactorSeg1 = 6,   ///< factor values from the split column on (may be empty)
};
inline constexpr std::int32_t kNumPieces = 7;
struct PieceSize {
  std::size_t bytes;
  std::size_t align;
};

/// One caller-provided memory region.
struct Region {
  void* base;
  std::size_t bytes;
};
/// The runtime's memory, one region per Piece (index = Piece).
struct Memory {
  Region piece[kNumPieces];
};

namespace detail {
constexpr std::size_t cmax(std::size_t a, std::size_t b) noexcept { return a > b ? a : b; }
constexpr std::size_t round8(std::size_t b) noexcept { return (b + 7u) / 8u * 8u; }
/// The capacity sizes of the pieces (memory_requirements(nullptr)): the
/// formulas of capacity.h, checked against the real layout by static_assert
/// (rt/src/workspace_internal.hpp).
inline constexpr std::size_t kStatePieceBytes = SARRT_PIECE_STATE_BYTES;
/// The state without its eigenvalue table (8 * (nx + ny) bytes after it).
inline constexpr std::size_t kStateFixedBytes = SARRT_STATE_FIXED_BYTES;
/// The part data piece without its arrays (the two PartData headers).
inline constexpr std::size_t kPartDataHeaderBytes = SARRT_PART_DATA_HEADER_BYTES;
inline constexpr std::size_t kFactorValueBytes = SARRT_FACTOR_VALUE_BYTES_FOR(SARRT_MAX_CELLS, SARRT_MAX_FIXED, SARRT_MAX_NNZ_L);
/// What segment 0 must hold at least besides values: the planner's tree and
/// the validation scratch overlap it.
inline constexpr std::size_t kSeg0MinBytes = SARRT_SEG0_MIN_BYTES_FOR(SARRT_MAX_CELLS, SARRT_MAX_NODES, SARRT_MAX_HORIZON);
/// Segment 0's size memory_requirements() proposes when the values do not
/// fit in one piece: 448 KiB, so that segment 0 leaves 12.5 % of a 512 KiB
/// RAM block free.
inline constexpr std::size_t kSeg0SplitBytes = SARRT_SEG0_SPLIT_BYTES;
inline constexpr std::size_t kCapacityPieceBytes[kNumPieces] = {
    SARRT_PIECE_STATE_BYTES,   SARRT_PIECE_PART_DATA_BYTES,   SARRT_PIECE_POSTERIORS_BYTES,
    SARRT_PIECE_BELIEF_BYTES,  SARRT_PIECE_SCRATCH_BYTES,     SARRT_PIECE_FACTOR_SEG0_BYTES,
    SARRT_PIECE_FACTOR_SEG1_BYTES};
constexpr std::size_t sum_pieces(std::int32_t k) noexcept {
  return k == 5 ? 0u : kCapacityPieceBytes[k] + sum_pieces(k + 1);
}
/// A Workspace holds the factor values in one segment (no column slack).
inline constexpr std::size_t kWorkspaceValueBytes = cmax(kSeg0MinBytes, kFactorValueBytes);
}  // namespace detail

/// Alignment of every piece and of a Workspace (the C twins are
/// SARRT_PIECE_ALIGN / SARRT_WORKSPACE_ALIGN).
inline constexpr std::size_t kPieceAlign = SARRT_PIECE_ALIGN;
inline constexpr std::size_t kWorkspaceAlign = 8;
/// Size of a Workspace for this capacity profile: the capacity pieces one
/// after the other, the factor values in one segment (the C twin is
/// sarrt_workspace_size()).
inline constexpr std::size_t kWorkspaceBytes = detail::sum_pieces(0) + detail::kWorkspaceValueBytes;
static_assert(kWorkspaceBytes == SARRT_WORKSPACE_SIZE, "capacity.h's SARRT_WORKSPACE_SIZE_FOR disagrees");

/// Size and alignment of every piece (indexed by Piece) that init() needs.
/// pack == nullptr: this profile's capacity (any pack that fits the profile
/// initializes in regions of these sizes; equal to capacity.h's
/// SARRT_PIECE_<NAME>_BYTES_<PROFILE> macros). Else the sizes that this pack
/// needs (validated first: the pack's status on failure, out untouched), so
/// a firmware can size its regions per mission. The factor values are
/// proposed in one piece (kFactorSeg0, kFactorSeg1 empty) if they fit in
/// 448 KiB, else split: kFactorSeg0 448 KiB, kFactorSeg1 the rest. Segment 0
/// also holds the planner's tree, so it is never smaller than that. Any other
/// split is fine (memory_requirements_split). kInvalidArgument for a null
/// out. O(pack size) for a pack, O(1) for nullptr.
[[nodiscard]] Status memory_requirements(const void* pack, std::size_t pack_len, PieceSize out[kNumPieces]) noexcept;
/// As memory_requirements for a pack (not nullptr), with segment 0 given as
/// seg0_bytes: out[kFactorSeg1] is then what segment 1 needs for the split
/// that init() chooses from seg0_bytes (the largest prefix of whole columns
/// that fits), and at least the planner's tree if segment 0 cannot hold it
/// (the tree goes into segment 1 then). kInvalidArgument for a null out or
/// pack, or a seg0_bytes below the factor's diagonal (n doubles).
[[nodiscard]] Status memory_requirements_split(const void* pack, std::size_t pack_len, std::size_t seg0_bytes,
                                               PieceSize out[kNumPieces]) noexcept;
/// The capacity pieces (memory_requirements(nullptr)); kept for old callers.
void workspace_pieces(PieceSize out[kNumPieces]) noexcept;
/// Short static name of a piece ("state", "part data", ...); never null.
const char* piece_name(Piece p) noexcept;

/// The whole runtime state, opaque: its layout is private to rt (read it
/// through the accessors below). Either a Workspace object holding every
/// piece (init(Workspace&, ...)), or, after init(const Memory&, ...), the
/// state piece of a Memory (the other pieces are elsewhere; sizeof does not
/// apply then: never copy it by assignment). Zero-initialization is not
/// required: init() sets everything, and every other call recognises a
/// workspace that init() built by a magic value and a checksum of its state
/// header, so calls on uninitialized or garbage memory return
/// kNotInitialized (never a crash).
/// Relocation: a Workspace initialized by init(Workspace&, ...) may be copied
/// (memcpy, or plain assignment) to any other kWorkspaceAlign-aligned address
/// between calls and used there. The pieces of a Memory must not move: the
/// state records their addresses, and a state piece found at another address
/// than init() gave it is not initialized (kNotInitialized; re-run init to
/// move). In both cases the pack must stay where it was.
/// Threading and interrupts: calls on one workspace must not overlap (none is
/// reentrant for the same workspace: the caller serializes them, e.g. one
/// task owns it; an interrupt handler must not call into a workspace whose
/// call it may have interrupted). Calls on distinct workspaces may run
/// concurrently on any threads: rt has no global or static mutable state,
/// takes no lock, never blocks and never touches interrupt masks, so a call
/// may also run from an interrupt handler, for its bounded duration. The
/// accessors are O(1) reads except remaining_expected() and diagnostics()
/// (O(N)).
struct Workspace {
  alignas(kWorkspaceAlign) unsigned char opaque[kWorkspaceBytes];
};

/// Validates the pack (validate_pack), binds both model parts, computes the
/// prior posterior (a bounded fit with no data: the mode is the prior mean)
/// and its belief map, seeds the planner. Time: validation O(pack size) plus
/// one factorization and one selected inverse per part. Fails with the pack
/// status (kBadMagic, kBadVersion, kBadChecksum, kCorruptPack, kMisaligned,
/// kCapacity), kInvalidArgument for a null pointer or options that plan()
/// would refuse (the same rules, checked once here), or kLayoutMismatch if the
/// caller was compiled with another capacity profile or layout than the
/// library. validate_pack refuses every value known to make the prior fit
/// fail (prior SDs, PC-prior scales; theta_init is clamped into the EB box).
/// On a failure of validation or options the workspace's state is exactly
/// as it was: an initialized workspace stays usable and gives the same
/// results as if the failed call had not happened; an uninitialized one
/// stays uninitialized. validate_pack also checks that Q's Laplacian
/// sections make Q positive definite for every theta (QL1 a weighted graph
/// Laplacian, QL2 its square): fuzzing had found packs with a changed QL2
/// entry that validated and then failed the prior fit with
/// kNotPositiveDefinite (tests/fuzz/repro/validated_pack_qL2_not_square_*,
/// replayed by CTest). Should the prior fit of a validated pack still fail,
/// the workspace is left uninitialized, never half built.
/// The scratch part of the workspace carries nothing between calls and may
/// be overwritten by a failed init.
[[nodiscard]] Status init_checked(Workspace& ws, std::size_t ws_bytes, std::uint32_t profile_tag, const void* pack,
                                  std::size_t pack_len, const Options& opt) noexcept;
/// init_checked with the caller's compile-time view of the layout.
[[nodiscard]] inline Status init(Workspace& ws, const void* pack, std::size_t pack_len, const Options& opt) noexcept {
  return init_checked(ws, sizeof(Workspace), kProfileTag, pack, pack_len, opt);
}

/// init with the runtime's memory in caller-provided regions (one per Piece,
/// sizes from memory_requirements). The regions are checked first: each
/// base non-null and kPieceAlign-aligned (kFactorSeg1 may be {nullptr, 0}
/// when segment 0 holds every value), no two overlapping (an empty region
/// overlaps nothing), the state and scratch at least their fixed sizes, one
/// factor segment large enough for the planner's tree (segment 0 if it is,
/// else segment 1); else kInvalidArgument and nothing is written. Then the
/// pack is validated (its status on failure), writing only into the tree's
/// segment; then the sizes that depend on the pack (part data, posteriors,
/// belief, factor values: each part's values split at the largest prefix of
/// whole columns that fits in segment 0, the rest in segment 1) are checked:
/// kInvalidArgument if one is too small. On any failure only the scratch
/// pieces (kScratch, kFactorSeg0, kFactorSeg1) may have been written, so a
/// mission initialized in the same regions before stays usable bit for bit.
/// Then as init(Workspace&). On success *ws (non-null, else
/// kInvalidArgument; untouched on failure) is the workspace to pass to every
/// other call: the state region itself. Time as init plus O(log n).
[[nodiscard]] Status init_checked(const Memory& mem, std::uint32_t profile_tag, const void* pack,
                                  std::size_t pack_len, const Options& opt, Workspace** ws) noexcept;
[[nodiscard]] inline Status init(const Memory& mem, const void* pack, std::size_t pack_len, const Options& opt,
                                 Workspace** ws) noexcept {
  return init_checked(mem, kProfileTag, pack, pack_len, opt, ws);
}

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
/// factorizations per part (selected inverses: see laplace_update);
/// budget.deadline_ns (with clock) bounds the whole call: the clock is read
/// before each factorization and selected inverse of each part, and the
/// call ends at most one of them after the deadline (a part whose commit
/// point did not fit keeps its posterior and its pending data, outcome
/// kDeadline; report.observations says what the belief includes). A numerical
/// failure keeps the last good posterior of that part (outcome
/// kFailedKeptLast, status kOk): never a half-updated belief.
/// Fails with kNotInitialized or kInvalidArgument (no cap and no deadline,
/// deadline without clock).
[[nodiscard]] Status update(Workspace& ws, const Budget& budget, const Clock* clock,
                            UpdateReport* report) noexcept;

/// Plans the next move with the configured strategy on the current belief
/// (plan_mcts / plan_greedy / plan_lawnmower), or, with
/// Options::posterior_draw_hold > 0, on the belief map of a joint posterior
/// draw (posterior_draw.hpp; one factorization and solve per part first). Always returns a valid action
/// when it returns kOk, even at a zero budget (a deadline already passed).
/// Fails with kNotInitialized, kNoUnexplored, kInvalidArgument (null out;
/// Budget{0, 0} or a deadline without a clock, for every strategy:
/// budget.hpp); then nothing changes.
[[nodiscard]] Status plan(Workspace& ws, const Budget& budget, const Clock* clock, Plan* out) noexcept;

/// The current state in brief. O(N). On a workspace that is not
/// initialized: initialized = false and every other field zero.
Diagnostics diagnostics(const Workspace& ws) noexcept;

// ---- Read-only accessors (the whole reach of code outside rt into a
// Workspace). Each is O(1) unless said otherwise and never fails loudly: on a
// workspace that is not initialized, or for a bad part or cell, it returns
// the stated "none" value.

/// True if init() succeeded on this workspace (magic and header checksum).
bool is_initialized(const Workspace& ws) noexcept;
/// N = nx * ny, or -1.
std::int32_t num_cells(const Workspace& ws) noexcept;
/// Model parts: 1 (persons only) or 2; 0 if not initialized.
std::int32_t num_parts(const Workspace& ws) noexcept;
/// The belief map mu[0..N) (docs/model.md 5; 0 at explored cells), or nullptr.
/// Valid until the next call that changes the workspace.
const double* belief(const Workspace& ws) noexcept;
/// True if `cell` was observed (explored); false for a bad cell.
bool explored(const Workspace& ws, std::int32_t cell) noexcept;
/// Posterior mean E(eta_c) of part `part`'s linear predictor, [0..N), or nullptr.
const double* eta_mean(const Workspace& ws, std::int32_t part) noexcept;
/// Posterior variance Var(eta_c) of part `part`'s linear predictor, [0..N), or nullptr.
const double* eta_var(const Workspace& ws, std::int32_t part) noexcept;
/// E(eta_c) of one cell, NaN for a bad part or cell.
double eta_mean(const Workspace& ws, std::int32_t part, std::int32_t cell) noexcept;
/// sd(eta_c) = sqrt(Var(eta_c)) of one cell, NaN for a bad part or cell.
double eta_sd(const Workspace& ws, std::int32_t part, std::int32_t cell) noexcept;
/// theta = (log rho, log sigma) of part `part` into out[2]. kNotInitialized,
/// kOutOfRange (part), kInvalidArgument (null out); then out is untouched.
[[nodiscard]] Status theta(const Workspace& ws, std::int32_t part, double out[2]) noexcept;
/// Laplace log marginal likelihood of part `part` at its theta, NaN if bad.
double log_ml(const Workspace& ws, std::int32_t part) noexcept;
/// R = sum of mu_c (the remaining expected targets; explored cells are 0). O(N). NaN if not initialized.
double remaining_expected(const Workspace& ws) noexcept;
/// Outcome of part `part`'s last update (kIterationCap right after init).
/// kNotInitialized, kOutOfRange (part), kInvalidArgument (null out).
[[nodiscard]] Status last_outcome(const Workspace& ws, std::int32_t part, Outcome* out) noexcept;
/// Cell the UAV is in (after observe / move_to), or -1.
std::int32_t uav_cell(const Workspace& ws) noexcept;

/// Lattice geometry and georeference of the mission (from the pack).
struct Geometry {
  std::int32_t nx, ny;          ///< cells east, north; cell c = j*nx + i
  double hx, hy;                ///< cell size east, north (m)
  double width_m, height_m;     ///< region W x H (m)
  double origin_x, origin_y;    ///< map coordinates of the south-west corner, in the CRS below
  std::uint32_t epsg;           ///< CRS of the origin (0 = none)
  std::int32_t start_cell;      ///< UAV start cell
  double speed_mps;             ///< flight speed
  double cell_area_km2;         ///< A_c = hx * hy / 1e6
};
/// The geometry, or all zeros (nx = 0) if not initialized.
Geometry geometry(const Workspace& ws) noexcept;
/// The validated view of the pack the workspace was initialized with (read
/// only: mission info, covariates, explore times, patterns), or nullptr.
const PackView* pack_view(const Workspace& ws) noexcept;


}  // namespace sarrt
