// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// UAV emulator, brains and the search loop (see harness.hpp).
#include "harness.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "sarrt/belief.hpp"
#include "sarrt_host/atomic_file.hpp"

namespace sarrt_hil {

using sarrt_host::Error;

const char* strategy_name(HilStrategy s) {
  switch (s) {
    case HilStrategy::kLawnmower: return "lawnmower";
    case HilStrategy::kGreedy: return "greedy";
    case HilStrategy::kMcts: return "mcts";
    case HilStrategy::kMctsJump: return "mctsjump";
    case HilStrategy::kOracle: return "oracle";
    case HilStrategy::kMctsJumpRate: return "mctsjump-rate";
  }
  return "?";
}

HilStrategy strategy_from_name(const std::string& s) {
  for (HilStrategy k : {HilStrategy::kLawnmower, HilStrategy::kGreedy, HilStrategy::kMcts, HilStrategy::kMctsJump,
                        HilStrategy::kOracle, HilStrategy::kMctsJumpRate})
    if (s == strategy_name(k)) return k;
  throw Error("unknown strategy '" + s + "' (lawnmower, greedy, mcts, mctsjump, oracle, mctsjump-rate)");
}

NodeRunConfig node_config(const RunConfig& rc) {
  NodeRunConfig c{};
  switch (rc.strategy) {
    case HilStrategy::kLawnmower: c.strategy = sarrt::Strategy::kLawnmower; break;
    case HilStrategy::kGreedy: c.strategy = sarrt::Strategy::kGreedy; break;
    case HilStrategy::kMcts: c.strategy = sarrt::Strategy::kMcts; break;
    case HilStrategy::kMctsJump:
    case HilStrategy::kMctsJumpRate:
    case HilStrategy::kOracle: c.strategy = sarrt::Strategy::kMctsJump; break;
  }
  c.seed = rc.seed;
  c.plan_iters = rc.plan_iters > 0 ? rc.plan_iters : 1;
  // The lawnmower's decisions do not depend on the belief: skip the update.
  c.update_iters = rc.strategy == HilStrategy::kLawnmower ? 0 : rc.update_iters;
  return c;
}

const sarrt::PlannerOptions* strategy_planner(HilStrategy s) {
  static const sarrt::PlannerOptions rate = [] {
    sarrt::PlannerOptions o = sarrt::rate_mcts_options();
    o.num_jumps = 10;
    return o;
  }();
  return s == HilStrategy::kMctsJumpRate ? &rate : nullptr;
}

InProcessBrain::InProcessBrain(const sarrt_host::PackBytes& pack, const NodeRunConfig& cfg,
                               const sarrt::PlannerOptions* planner)
    : ws_(std::make_unique<sarrt::Workspace>()) {
  NodeRunConfig c = cfg;
  if (planner != nullptr) c.planner = planner;
  const sarrt::Status s = core_.start(ws_.get(), pack.data(), pack.size, c);
  if (s != sarrt::Status::kOk) throw Error(std::string("runtime init failed: ") + sarrt::status_name(s));
}

SarDecision InProcessBrain::exchange(const SarObservation& obs) {
  SarDecision d{};
  const NodeCore::Apply a = core_.apply(obs, nullptr, &d);
  if (a != NodeCore::Apply::kApplied) throw Error("in-process node refused observation " + std::to_string(obs.obs_id));
  return d;
}

OracleBrain::OracleBrain(const ScenarioSetup& s, const World& w, std::uint64_t seed, std::int64_t plan_iters,
                         OraclePlanner planner, const sarrt::PlannerOptions* options, bool half_target)
    : s_(s), planner_(planner), jump_options_(options != nullptr ? *options : sarrt::default_mcts_jump_options()),
      half_target_(half_target || planner == OraclePlanner::kMctsJumpHalf), mu_(w.expected_target),
      explored_(mu_.size(), 0),
      st_(std::make_unique<sarrt::PlannerState>()), iters_(plan_iters), uav_(s.model.start_cell) {
  if (planner == OraclePlanner::kGreedyRealised)
    for (size_t c = 0; c < mu_.size(); ++c) mu_[c] = static_cast<double>(w.target(static_cast<int>(c)));
  for (double m : mu_) half_ += 0.5 * m;
  if (planner == OraclePlanner::kMctsJumpHalf && options == nullptr) jump_options_.root_rollout = kOracleHalfRollout;
  sarrt::planner_reset(*st_, seed);
}

SarDecision OracleBrain::exchange(const SarObservation& obs) {
  if (obs.obs_id != next_id_) throw Error("oracle: observation out of order");
  ++next_id_;
  if (obs.obs_id > 0) {
    uav_ = obs.cell;
    if (obs.kind == 0) {
      explored_[static_cast<size_t>(obs.cell)] = 1;
      mu_[static_cast<size_t>(obs.cell)] = 0.0;
    }
  }
  const sarrt_host::MissionSpec& m = s_.model;
  sarrt::PlannerInput in{};
  in.nx = m.nx, in.ny = m.ny;
  in.hx = m.width_m / m.nx, in.hy = m.height_m / m.ny;
  in.mu = mu_.data();
  in.explore_time = s_.explore_time.data();
  in.explored = explored_.data();
  in.uav_cell = uav_;
  in.origin_cell = m.start_cell;
  in.speed_mps = m.speed_mps;
  sarrt::Plan plan;
  SarDecision d{};
  d.obs_id = obs.obs_id;
  sarrt::PlannerOptions po = jump_options_;
  if (half_target_ && po.root_rollout > 0) {
    double R = 0.0;
    for (double m : mu_) R += m;
    po.root_amount = R > half_ ? (R - half_) / R : 0.0;
  }
  if (planner_ == OraclePlanner::kMctsJumpRate) po = sarrt::rate_mcts_options(), po.num_jumps = 10;
  if (planner_ == OraclePlanner::kMcts) po = sarrt::default_mcts_options();
  const sarrt::Status st = planner_ == OraclePlanner::kGreedy || planner_ == OraclePlanner::kGreedyRealised
                               ? sarrt::plan_greedy(in, po, &plan)
                               : sarrt::plan_mcts(in, po, *st_, sarrt::Budget{iters_, 0}, nullptr, &plan);
  d.status = static_cast<std::uint8_t>(st);
  d.cell = st == sarrt::Status::kOk ? plan.action.cell : -1;
  d.kind = static_cast<std::uint8_t>(plan.action.kind);
  d.expected_cost = static_cast<float>(plan.expected_cost);
  d.iterations = static_cast<std::uint32_t>(plan.diag.iterations);
  return d;
}

RunResult run_search(const ScenarioSetup& s, const World& w, Brain& brain, const RunConfig& rc) {
  const sarrt_host::MissionSpec& m = s.model;
  const int N = m.nx * m.ny;
  const double hx = m.width_m / m.nx, hy = m.height_m / m.ny;
  RunResult res;
  res.total_target = w.total_target;
  std::vector<std::uint8_t> explored(static_cast<size_t>(N), 0);
  int cur = m.start_cell, n_explored = 0, cum = 0;
  double t = 0.0;
  res.path.push_back(cur);
  res.path_t.push_back(0.0);
  using clk = std::chrono::steady_clock;
  auto timed = [&](const SarObservation& o) {
    const auto t0 = clk::now();
    SarDecision d = brain.exchange(o);
    res.decide_s += std::chrono::duration<double>(clk::now() - t0).count();
    if (d.obs_id != o.obs_id) throw Error("decision answers observation " + std::to_string(d.obs_id));
    res.decisions.push_back(d);
    return d;
  };
  SarDecision d = timed(SarObservation{0, cur, 0, 0, 0.0f, 1.0f, 2});
  const auto wall0 = clk::now();
  for (std::uint32_t id = 1; static_cast<int>(id) <= rc.max_decisions; ++id) {
    if (d.status == static_cast<std::uint8_t>(sarrt::Status::kNoUnexplored)) break;
    if (d.status != 0 || d.cell < 0 || d.cell >= N)
      throw Error("node failed at decision " + std::to_string(d.obs_id) + ": status " +
                  sarrt::status_name(static_cast<sarrt::Status>(d.status)));
    const int target = d.cell;
    const double dx = (target % m.nx - cur % m.nx) * hx, dy = (target / m.nx - cur / m.nx) * hy;
    const double flight = std::sqrt(dx * dx + dy * dy) / m.speed_mps / 60.0;
    const bool explore = explored[static_cast<size_t>(target)] == 0 &&
                         d.kind != static_cast<std::uint8_t>(sarrt::ActionKind::kFlyThrough);
    const double dur = flight + (explore ? s.explore_time[static_cast<size_t>(target)] : 0.0);
    t += dur;
    if (rc.realtime > 0) {
      const auto due = wall0 + std::chrono::duration<double>(t * 60.0 / rc.realtime);
      std::this_thread::sleep_until(due);
    }
    cur = target;
    res.path.push_back(cur);
    res.path_t.push_back(t);
    SarObservation o{id, target, 0, 0, static_cast<float>(t), 1.0f, 1};
    if (explore) {
      explored[static_cast<size_t>(target)] = 1;
      ++n_explored;
      o.kind = 0;
      o.detected = static_cast<std::uint32_t>(w.detectable[static_cast<size_t>(target)]);
      o.injured = w.persons_only ? 0u : static_cast<std::uint32_t>(w.detectable_injured[static_cast<size_t>(target)]);
      const int found = w.target(target);
      if (found > 0) {
        cum += found;
        res.events.push_back({t, target, found, cum});
        if (res.t_half < 0 && cum >= 0.5 * w.total_target) res.t_half = t;
      }
    }
    res.observations.push_back(o);
    res.t_end = t;
    if (cum >= rc.stop_fraction * w.total_target || t >= rc.t_max_min || n_explored == N) break;
    if (rc.give_up_min > 0.0 && res.t_half < 0 && t >= rc.give_up_min) break;
    d = timed(o);
  }
  return res;
}

int found_at_end(const RunResult& r) { return r.events.empty() ? 0 : r.events.back().cum_found; }

bool better_outcome(const RunResult& a, const RunResult& b) {
  const bool ha = a.t_half >= 0, hb = b.t_half >= 0;
  if (ha != hb) return ha;
  if (ha) return a.t_half < b.t_half;
  return found_at_end(a) > found_at_end(b);
}

const char* oracle_planner_name(OraclePlanner p) {
  switch (p) {
    case OraclePlanner::kGreedy: return "greedy";
    case OraclePlanner::kMctsJump: return "mctsjump";
    case OraclePlanner::kMctsJumpRate: return "mctsjump-rate";
    case OraclePlanner::kMcts: return "mcts";
    case OraclePlanner::kMctsJumpHalf: return "mctsjump-half";
    case OraclePlanner::kGreedyRealised: return "greedy-realised";
  }
  return "?";
}

RunResult run_oracle(const ScenarioSetup& s, const World& w, const RunConfig& rc, OraclePlanner* chosen) {
  RunResult best;
  bool have = false;
  RunConfig rp = rc;
  for (OraclePlanner p : kOraclePlanners) {
    if (rc.oracle_expectation_only && p == OraclePlanner::kGreedyRealised) continue;
    OracleBrain b(s, w, rc.seed, rc.plan_iters * kOracleBudgetFactor, p);
    // A run that has not found half by the best run's half-time cannot be
    // strictly better (better_outcome): it gives up there.
    if (have && best.t_half >= 0 && rc.give_up_min == 0.0) rp.give_up_min = best.t_half;
    RunResult r = run_search(s, w, b, rp);
    if (!have || better_outcome(r, best)) {
      best = std::move(r);
      have = true;
      if (chosen != nullptr) *chosen = p;
    }
  }
  return best;
}

void write_maps_csv(const std::string& path, const ScenarioSetup& s, const World& w, const RunResult& run,
                    int steps, std::int64_t update_iters) {
  auto ws = std::make_unique<sarrt::Workspace>();
  sarrt::Options opt = sarrt::default_options();
  if (sarrt::init(*ws, s.pack.data(), s.pack.size, opt) != sarrt::Status::kOk) throw Error("maps: init failed");
  int k = 0;
  for (const SarObservation& o : run.observations) {
    if (k++ >= steps) break;
    if (o.kind == 0) {
      if (sarrt::observe(*ws, sarrt::Observation{o.cell, double(o.detected), double(o.injured), 1.0}) !=
          sarrt::Status::kOk)
        throw Error("maps: observe failed");
      sarrt::UpdateReport rep{};
      (void)sarrt::update(*ws, sarrt::Budget{update_iters > 0 ? update_iters : 20, 0}, nullptr, &rep);
    } else {
      (void)sarrt::move_to(*ws, o.cell);
    }
  }
  sarrt_host::write_stream_atomic(path, [&](std::ostream& f) {
  f << "cell,i,j,lambda,r,q,persons,target,expected_target,post_lambda_r,post_q,mu,explored\n";
  const bool inj = sarrt::num_parts(*ws) == 2;
  const double* m0 = sarrt::eta_mean(*ws, 0);
  const double* v0 = sarrt::eta_var(*ws, 0);
  const double* m1 = sarrt::eta_mean(*ws, 1);
  const double* v1 = sarrt::eta_var(*ws, 1);
  const double* mu = sarrt::belief(*ws);
  for (int c = 0; c < w.nx * w.ny; ++c) {
    const size_t u = static_cast<size_t>(c);
    const double lr = std::exp(m0[c] + 0.5 * v0[c]);
    const double q = inj ? sarrt::expected_logistic(m1[c], v1[c]) : 1.0;
    f << c << ',' << c % w.nx << ',' << c / w.nx << ',' << w.lambda[u] << ',' << w.r[u] << ',' << w.q[u] << ','
      << w.persons[u] << ',' << w.target(c) << ',' << w.expected_target[u] << ',' << lr << ',' << q << ','
      << mu[c] << ',' << int(sarrt::explored(*ws, c)) << '\n';
  }
  });
}

void write_path_csv(const std::string& path, const ScenarioSetup& s, const RunResult& run) {
  sarrt_host::write_stream_atomic(path, [&](std::ostream& f) {
    f << "step,cell,i,j,t_min\n";
    for (size_t k = 0; k < run.path.size(); ++k)
      f << k << ',' << run.path[k] << ',' << run.path[k] % s.model.nx << ',' << run.path[k] / s.model.nx << ','
        << run.path_t[k] << '\n';
  });
}

void write_events_csv(const std::string& path, const RunResult& run) {
  sarrt_host::write_stream_atomic(path, [&](std::ostream& f) {
    f << "t_min,cell,found,cum_found,proportion\n";
    for (const FoundEvent& e : run.events)
      f << e.t_min << ',' << e.cell << ',' << e.found << ',' << e.cum_found << ','
        << (run.total_target > 0 ? e.cum_found / run.total_target : 0.0) << '\n';
  });
}

}  // namespace sarrt_hil
