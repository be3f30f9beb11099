// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/src/harness.hpp: the UAV emulator and the search loop (host only).
//
// The loop plays the UAV and the world: it asks a Brain for the next action
// (SAR_DECISION), flies there at the mission speed, explores the cell for its
// explore time T_c (docs/model.md 6; flying through an explored cell costs flight
// time only), reveals the cell's detectable persons from the World, and
// reports the observation (SAR_OBSERVATION). The clock is simulated
// (lockstep: advanced by each action's duration, so runs are reproducible)
// or paced against the wall clock (realtime > 0: simulated minutes per
// wall second = 60 * realtime).
//
// Brains: InProcessBrain (NodeCore in this process), LinkBrain (a node over
// a byte stream, see link.hpp) and OracleBrain (a planner on the truth's
// expected targets per cell instead of the posterior; run_oracle keeps the
// best of greedy, MCTSJump, the rate MCTSJump, MCTS and MCTSJump with the
// half-time root rollout on the truth, at twice the budget: the bound no
// belief should beat).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "node.hpp"
#include "world.hpp"

namespace sarrt_hil {

/// What the harness runs.
/// kMctsJumpRate: MCTSJump with rate_mcts_options (10 jumps) instead of the
/// defaults, in-process only (the alternative planner of docs/planner.md).
enum class HilStrategy { kLawnmower, kGreedy, kMcts, kMctsJump, kOracle, kMctsJumpRate };
const char* strategy_name(HilStrategy s);
HilStrategy strategy_from_name(const std::string& s);  ///< throws sarrt_host::Error

/// The brain the harness talks to: one observation in, one decision out.
class Brain {
 public:
  virtual ~Brain() = default;
  virtual SarDecision exchange(const SarObservation& obs) = 0;
};

/// NodeCore in-process (the same code the node runs).
class InProcessBrain final : public Brain {
 public:
  /// planner: options replacing the runtime's planner options (null: the defaults).
  InProcessBrain(const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg,
                 const sarrt::PlannerOptions* planner = nullptr);
  SarDecision exchange(const SarObservation& obs) override;
  const sarrt::Workspace& workspace() const { return *ws_; }

 private:
  std::unique_ptr<sarrt::Workspace> ws_;
  NodeCore core_;
};

/// The planners the oracle runs on the truth (run_oracle keeps the best).
/// kMctsJumpHalf: MCTSJump with the root rollout (root_rollout = kOracleHalfRollout) scored by the
/// time to find what is left until half of the truth's expected targets (docs/planner.md 7: on the
/// truth it is sooner than greedy in the long scenario A).
/// kGreedyRealised: greedy on the world's realised targets per cell (World::target: the detectable
/// injured, persons in A) instead of their expectation. The others plan on the expectation, and a
/// strategy on the belief can be luckier than that with the realised counts (docs/results: greedy
/// was sooner than the five in 5 of 75 worlds at 10,000 plans); with the realised counts the oracle
/// knows where every target is.
enum class OraclePlanner { kGreedy, kMctsJump, kMctsJumpRate, kMcts, kMctsJumpHalf, kGreedyRealised };
/// Every OraclePlanner in run_oracle's order; on a tie the earlier wins. kGreedyRealised runs first:
/// it is the soonest in nearly every world (74 of 75 of docs/results), so the others give up early.
inline constexpr OraclePlanner kOraclePlanners[] = {OraclePlanner::kGreedyRealised, OraclePlanner::kGreedy,
                                                    OraclePlanner::kMctsJump,       OraclePlanner::kMctsJumpRate,
                                                    OraclePlanner::kMcts,           OraclePlanner::kMctsJumpHalf};
inline constexpr std::int32_t kOracleHalfRollout = 200;

/// One planner on the truth's expected targets, or on its realised targets for kGreedyRealised
/// (explored cells set to 0).
class OracleBrain final : public Brain {
 public:
  /// options: the planner options of kMctsJump (null: default_mcts_jump_options).
  /// half_target (with options->root_rollout > 0): the root rollout's amount X is, at every decision,
  /// what is left to find until half of the truth's expected targets (root_amount = (R - R_0 / 2) / R),
  /// so that every decision ranks plans by the same time-consistent goal (docs/planner.md 7).
  OracleBrain(const ScenarioSetup& s, const World& w, std::uint64_t seed, std::int64_t plan_iters,
              OraclePlanner planner = OraclePlanner::kMctsJump, const sarrt::PlannerOptions* options = nullptr,
              bool half_target = false);
  SarDecision exchange(const SarObservation& obs) override;

 private:
  const ScenarioSetup& s_;
  OraclePlanner planner_;
  sarrt::PlannerOptions jump_options_;
  bool half_target_;
  double half_ = 0.0;
  std::vector<double> mu_;
  std::vector<std::uint8_t> explored_;
  std::unique_ptr<sarrt::PlannerState> st_;
  std::int64_t iters_;
  std::int32_t uav_;
  std::uint32_t next_id_ = 0;
};

struct RunConfig {
  HilStrategy strategy = HilStrategy::kMctsJump;
  std::uint64_t seed = 1;
  std::int64_t plan_iters = 100000;
  std::int64_t update_iters = 20;   ///< factorizations per part per update
  double stop_fraction = 1.0;        ///< stop when this fraction of the targets is found
  double t_max_min = 1e9;            ///< ... or at this mission time
  double realtime = 0.0;             ///< 0: lockstep; > 0: pacing factor (1 = real time)
  int max_decisions = 1 << 30;
  /// > 0: the run also ends once the mission time reaches this many minutes
  /// with half of the targets not yet found (run_oracle: a run that can no
  /// longer beat the best run so far). 0: never (run_oracle sets it per
  /// planner); < 0: never, and run_oracle does not set it either
  /// (`sar-experiment --oracle-full-runs`, the test that it changes nothing);
  /// run_oracle keeps a caller's value > 0 for every planner.
  double give_up_min = 0.0;
  /// run_oracle: true leaves out kGreedyRealised, so the oracle is the best of
  /// the planners on the truth's expected targets only (the oracle before the
  /// seventh session, `sar-experiment --oracle-expectation`): not a bound in
  /// every world, since the realised counts can favour a belief.
  bool oracle_expectation_only = false;
};

/// The node configuration of a strategy (lawnmower: no posterior update).
NodeRunConfig node_config(const RunConfig& rc);
/// The planner options a strategy runs with in-process (null: the runtime's defaults).
const sarrt::PlannerOptions* strategy_planner(HilStrategy s);

struct FoundEvent {
  double t_min;
  int cell;
  int found;       ///< targets found in the cell
  int cum_found;
};

struct RunResult {
  std::vector<FoundEvent> events;
  std::vector<int> path;                ///< cells visited, in order (start cell first)
  std::vector<double> path_t;           ///< mission time at arrival/end of each
  std::vector<SarObservation> observations;  ///< everything sent (obs_id 1..)
  std::vector<SarDecision> decisions;
  double total_target = 0;
  double t_half = -1;                   ///< minutes until half the targets were found (-1: never)
  double t_end = 0;
  double decide_s = 0;                  ///< wall seconds spent in exchange() (update + plan + link)
};

/// Runs one search. Throws sarrt_host::Error if the brain reports a failure.
RunResult run_search(const ScenarioSetup& s, const World& w, Brain& brain, const RunConfig& rc);

/// Targets found when the run ended.
int found_at_end(const RunResult& r);

/// The outcome key of a run: minutes to half (reached first), else
/// rc.t_max-censored runs by the targets found (more first). Returns true if
/// a is strictly better than b.
bool better_outcome(const RunResult& a, const RunResult& b);

/// The oracle bound: every OraclePlanner on the truth (kOraclePlanners), the
/// MCTS ones at kOracleBudgetFactor x rc.plan_iters plans per decision; returns
/// the best run by better_outcome (ties: the earlier in that order) and its planner.
/// Once a run has reached half at T minutes, the later planners' runs give
/// up at T (RunConfig::give_up_min): a run without half by T cannot be
/// strictly better, so the result, and every file written from it, is the
/// same as running each planner to its end (a circling MCTS on the truth
/// no longer runs to rc.t_max).
inline constexpr int kOracleBudgetFactor = 2;
RunResult run_oracle(const ScenarioSetup& s, const World& w, const RunConfig& rc, OraclePlanner* chosen = nullptr);
const char* oracle_planner_name(OraclePlanner p);

/// Writes per-cell maps after replaying the first `steps` observations of a
/// run in-process (observe + update only; the posterior does not depend on
/// the planner): truth lambda, r, q, persons, targets, posterior E[lambda r],
/// E[q], mu_c, explored. CSV columns: cell,i,j,lambda,r,q,persons,target,
/// expected_target,post_lambda_r,post_q,mu,explored.
void write_maps_csv(const std::string& path, const ScenarioSetup& s, const World& w, const RunResult& run,
                    int steps, std::int64_t update_iters);

/// Writes the path (step,cell,i,j,t_min) and the found events (t_min,cell,found,cum_found,proportion).
void write_path_csv(const std::string& path, const ScenarioSetup& s, const RunResult& run);
void write_events_csv(const std::string& path, const RunResult& run);

}  // namespace sarrt_hil
