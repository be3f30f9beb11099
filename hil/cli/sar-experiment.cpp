// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-experiment: the paper's experiment (Tables 1-2, Figure 3): replicates
// x strategies x scenarios, in parallel over worker processes (-j), with a
// progress bar. Writes to --out:
//   runs.csv     one row per (run, found event): scenario,replicate,strategy,t_min,cell,found,cum_found,total,proportion
//   summary.csv  one row per run: scenario,replicate,strategy,total,t_half,t_end,decisions,found
//   timing.csv   one row per run: scenario,replicate,strategy,decide_ms_mean,wall_s (the only non-reproducible file)
//   config.txt   the options used
// runs.csv and summary.csv depend only on the options (not on -j, the
// machine or how the replicates were split): shards run with --replicate K
// (or --first-replicate / --max-replicates) and joined with --merge give the
// same two files byte for byte (docs/results/README.md: GNU parallel, Slurm).
// --check DIR tests the ordering MCTSJump < greedy < lawnmower and the
// oracle bound on DIR/summary.csv (see check_ordering).
// Protocol (paper): 30 replicates for A, 15 for B-D (the scenario files'
// `replicates`); measure = minutes until half of the detectable injured
// (persons in A) are found. Runs stop at --stop-fraction of the targets or
// --t-max minutes. The same world (seeded by scenario and replicate) is
// searched by every strategy; `sar-hil --replicate k` draws the same world as
// run k (replicate_world, hil/src/world.hpp).
#include <CLI/CLI.hpp>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <tuple>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "harness.hpp"
#include "run_options.hpp"
#include "link.hpp"
#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/cli.hpp"
#include "sarrt_host/limits.hpp"
#include "sarrt_host/mission_toml.hpp"

using namespace sarrt_hil;

namespace {

struct Job {
  int scenario;
  int replicate;
  HilStrategy strategy;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ','))
    if (!x.empty()) out.push_back(x);
  return out;
}

std::string g_link_transport = "pipe";  // --link-transport
std::string g_planner_spec;             // --planner
sarrt::PlannerOptions g_planner{};      // the planner of mcts / mctsjump when --planner is given

// --planner KEY=VALUE,...: the planner options of the mcts and mctsjump
// strategies (from default_mcts_jump_options; mcts runs without jumps), e.g.
// child_order=greedy,deep_jumps=4 (docs/planner.md). The oracle keeps its own.
sarrt::PlannerOptions parse_planner(const std::string& spec) {
  sarrt::PlannerOptions o = sarrt::default_mcts_jump_options();
  for (const std::string& kv : split(spec)) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) throw sarrt_host::Error("--planner wants KEY=VALUE pairs, got '" + kv + "'");
    const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    auto num = [&](double lo, double hi) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(x >= lo && x <= hi))
        throw sarrt_host::Error("--planner " + k + ": '" + v + "' is not a number in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]");
      return x;
    };
    if (k == "horizon") o.horizon = static_cast<std::int32_t>(num(1, sarrt::kMaxHorizon));
    else if (k == "num_jumps") o.num_jumps = static_cast<std::int32_t>(num(0, sarrt::kMaxJumps));
    else if (k == "deep_jumps") o.deep_jumps = static_cast<std::int32_t>(num(0, sarrt::kMaxJumps));
    else if (k == "root_amount") o.root_amount = num(0, 1);
    else if (k == "root_rollout") o.root_rollout = static_cast<std::int32_t>(num(0, sarrt::kMaxRootRollout));
    else if (k == "exploration") o.exploration = num(0, 1e6);
    else if (k == "rollout_random") o.rollout_random = num(0, 1);
    else if (k == "expand_visits") o.expand_visits = static_cast<std::int32_t>(num(1, 1000000));
    else if (k == "objective" && (v == "paper" || v == "mean" || v == "rate"))
      o.objective = v == "paper"  ? sarrt::PlanObjective::kPaper
                    : v == "mean" ? sarrt::PlanObjective::kHorizonMean
                                  : sarrt::PlanObjective::kRate;
    else if (k == "jumps" && (v == "mu" || v == "rate"))
      o.jumps = v == "mu" ? sarrt::JumpChoice::kLargestMu : sarrt::JumpChoice::kBestRate;
    else if (k == "child_order" && (v == "direction" || v == "greedy"))
      o.child_order = v == "direction" ? sarrt::ChildOrder::kDirection : sarrt::ChildOrder::kGreedy;
    else
      throw sarrt_host::Error("--planner: unknown key or value '" + kv +
                              "' (horizon, num_jumps, deep_jumps, root_rollout, root_amount, exploration, rollout_random, expand_visits, "
                              "objective=paper|mean|rate, jumps=mu|rate, child_order=direction|greedy)");
  }
  return o;
}
LinkOptions g_link_ids;                 // --sysid, --compid (the harness's MAVLink identity)
bool g_diagnose = false;                // --diagnose
std::string g_oracle_planner;           // --oracle-planner
bool g_oracle_full_runs = false;        // --oracle-full-runs
bool g_oracle_expectation = false;      // --oracle-expectation
bool g_oracle_half = false;             // --oracle-half-target
bool g_half = false;                    // --half-target
double g_optimism = 0.0;                // --optimism
bool g_thompson = false;                // --thompson
std::int32_t g_draw_hold = 0;           // --posterior-draw
double g_draw_shrink = 0.0;             // --posterior-draw-shrink
std::int32_t g_kg = 0;                  // --knowledge-gradient

// The planner's view of an in-process run: the runtime's belief and explored
// flags (copied into ex) with the UAV at uav.
sarrt::PlannerInput belief_input(const InProcessBrain& b, const ScenarioSetup& s, int uav, std::vector<std::uint8_t>& ex) {
  const sarrt_host::MissionSpec& m = s.model;
  const int n = m.nx * m.ny;
  ex.assign(static_cast<size_t>(n), 0);
  for (int c = 0; c < n; ++c) ex[static_cast<size_t>(c)] = sarrt::explored(b.workspace(), c) ? 1 : 0;
  sarrt::PlannerInput in{};
  in.nx = m.nx, in.ny = m.ny;
  in.hx = m.width_m / m.nx, in.hy = m.height_m / m.ny;
  in.mu = sarrt::belief(b.workspace());
  in.explore_time = s.explore_time.data();
  in.explored = ex.data();
  in.uav_cell = uav;
  in.origin_cell = m.start_cell;
  in.speed_mps = m.speed_mps;
  return in;
}

// The harness's own planner on the runtime's belief (prototypes of
// docs/planner.md 7; the runtime's own plan is discarded):
// --half-target: MCTSJump with --planner's options (root_rollout = L > 0) and
//   the root rollout's amount set at every decision to what is left to find
//   until half of the expected total, X = (found + R) / 2 - found (found: the
//   targets observed so far, R: the belief's sum over unexplored cells), so
//   that every decision ranks plans by the same goal as the half-time (needs
//   the count of found targets, which PlannerInput does not carry).
// --optimism K: greedy or MCTSJump on an optimistic belief mu_c * exp(K sd_c),
//   sd_c the posterior sd of the cell's log intensity summed over the parts
//   (a value-of-information proxy: uncertain cells look better).
// --thompson: greedy or MCTSJump on one draw per decision of the belief,
//   mu_c * exp(sd_c z_c - sd_c^2 / 2), z_c independent N(0, 1) (posterior
//   sampling from the marginals; seeded by the run's planner seed).
class HarnessPlanBrain final : public Brain {
 public:
  HarnessPlanBrain(InProcessBrain& inner, const ScenarioSetup& s, const World& w, bool greedy, std::uint64_t seed,
                   std::int64_t iters, const sarrt::PlannerOptions& po, bool half_target, double optimism,
                   bool thompson)
      : inner_(inner), s_(s), w_(w), greedy_(greedy), po_(po), st_(std::make_unique<sarrt::PlannerState>()),
        iters_(iters), half_(half_target), k_(optimism), thompson_(thompson), gen_(seed) {
    sarrt::planner_reset(*st_, seed);
  }
  SarDecision exchange(const SarObservation& obs) override {
    SarDecision d = inner_.exchange(obs);
    if (d.status != 0) return d;
    if (obs.obs_id > 0 && obs.kind == 0) found_ += w_.persons_only ? obs.detected : obs.injured;
    std::vector<std::uint8_t> ex;
    sarrt::PlannerInput in = belief_input(inner_, s_, obs.cell, ex);
    sarrt::PlannerOptions po = po_;
    if (half_) {
      double R = 0.0;
      for (size_t c = 0; c < ex.size(); ++c) R += ex[c] ? 0.0 : in.mu[c];
      const double x = 0.5 * (found_ + R) - found_;
      po.root_amount = R > 0.0 && x > 0.0 ? std::min(1.0, x / R) : 0.0;
    }
    if (k_ != 0.0 || thompson_) {
      const sarrt::Workspace& ws = inner_.workspace();
      std::normal_distribution<double> z;
      opt_.assign(ex.size(), 0.0);
      for (size_t c = 0; c < ex.size(); ++c) {
        double v = 0.0;
        for (std::int32_t p = 0; p < sarrt::num_parts(ws); ++p) v += sarrt::eta_var(ws, p)[c];
        const double e = thompson_ ? std::sqrt(v) * z(gen_) - 0.5 * v : k_ * std::sqrt(v);
        opt_[c] = in.mu[c] * std::exp(e);
      }
      in.mu = opt_.data();
    }
    sarrt::Plan plan;
    const sarrt::Status st = greedy_ ? sarrt::plan_greedy(in, po, &plan)
                                     : sarrt::plan_mcts(in, po, *st_, sarrt::Budget{iters_, 0}, nullptr, &plan);
    if (st != sarrt::Status::kOk) return d;
    d.cell = plan.action.cell;
    d.kind = static_cast<std::uint8_t>(plan.action.kind);
    d.expected_cost = static_cast<float>(plan.expected_cost);
    return d;
  }

 private:
  InProcessBrain& inner_;
  const ScenarioSetup& s_;
  const World& w_;
  bool greedy_;
  sarrt::PlannerOptions po_;
  std::unique_ptr<sarrt::PlannerState> st_;
  std::int64_t iters_;
  bool half_;
  double k_;
  bool thompson_;
  std::mt19937_64 gen_;
  double found_ = 0.0;
  std::vector<double> opt_;
};

// --diagnose: an in-process run that, at every decision, also asks plan_greedy
// on the very belief the strategy planned on, and writes one row per decision
// to decisions/job_N.csv beside the summary (docs/planner.md section 7):
//   scenario,replicate,strategy,step,uav,cell,kind,J,g_cell,g_J,rate,g_rate,true_rate,g_true_rate
// J: the chosen plan's expected cost (the planner's own objective, as sent in
// the decision), g_J: greedy's 20-step plan's; rate / true_rate: the first
// action's expected targets per minute, mu_c / (flight + T_c) on the belief and
// on the truth's expected targets (0 for a fly-through).
class DiagBrain final : public Brain {
 public:
  DiagBrain(InProcessBrain& inner, const ScenarioSetup& s, const World& w, std::ostream& out, const std::string& tag)
      : inner_(inner), s_(s), w_(w), out_(out), tag_(tag) {}
  SarDecision exchange(const SarObservation& obs) override {
    const SarDecision d = inner_.exchange(obs);
    if (d.status != 0) return d;
    const sarrt_host::MissionSpec& m = s_.model;
    std::vector<std::uint8_t> ex;
    const sarrt::PlannerInput in = belief_input(inner_, s_, obs.cell, ex);
    sarrt::Plan g;
    if (sarrt::plan_greedy(in, sarrt::default_mcts_jump_options(), &g) != sarrt::Status::kOk) return d;
    auto rate = [&](int c, int kind, const double* mu) {
      if (kind == static_cast<int>(sarrt::ActionKind::kFlyThrough) || ex[static_cast<size_t>(c)]) return 0.0;
      const double dx = (c % m.nx - obs.cell % m.nx) * in.hx, dy = (c / m.nx - obs.cell / m.nx) * in.hy;
      return mu[c] / (std::sqrt(dx * dx + dy * dy) / m.speed_mps / 60.0 + s_.explore_time[static_cast<size_t>(c)]);
    };
    const int gk = static_cast<int>(g.action.kind);
    out_ << std::setprecision(10) << tag_ << ',' << obs.obs_id << ',' << obs.cell << ',' << d.cell << ',' << int(d.kind) << ','
         << d.expected_cost << ',' << g.action.cell << ',' << g.expected_cost << ',' << rate(d.cell, d.kind, in.mu)
         << ',' << rate(g.action.cell, gk, in.mu) << ',' << rate(d.cell, d.kind, w_.expected_target.data()) << ','
         << rate(g.action.cell, gk, w_.expected_target.data()) << '\n';
    return d;
  }

 private:
  InProcessBrain& inner_;
  const ScenarioSetup& s_;
  const World& w_;
  std::ostream& out_;
  std::string tag_;
};

void run_job(const Job& job, const std::vector<ScenarioSetup>& setups, const RunConfig& base,
             std::uint64_t world_seed, bool link, const std::string& node, const std::string& dir, int idx) {
  const ScenarioSetup& s = setups[static_cast<size_t>(job.scenario)];
  const World w = replicate_world(s, job.replicate, world_seed);
  RunConfig rc = base;
  rc.strategy = job.strategy;
  rc.seed = replicate_planner_seed(job.replicate);
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r;
  if (job.strategy == HilStrategy::kOracle && !g_oracle_planner.empty()) {
    // --oracle-planner: one planner on the truth at the strategies' budget (diagnosis, docs/planner.md 7)
    OraclePlanner p = OraclePlanner::kGreedy;
    bool ok = false;
    for (OraclePlanner q : kOraclePlanners)
      if (g_oracle_planner == oracle_planner_name(q)) p = q, ok = true;
    if (!ok) throw sarrt_host::Error("--oracle-planner: unknown planner '" + g_oracle_planner + "'");
    OracleBrain b(s, w, rc.seed, rc.plan_iters, p, g_planner_spec.empty() ? nullptr : &g_planner, g_oracle_half);
    r = run_search(s, w, b, rc);
  } else if (job.strategy == HilStrategy::kOracle) {
    RunConfig ro = rc;
    if (g_oracle_full_runs) ro.give_up_min = -1.0;  // every planner to its end (the same result, slower)
    ro.oracle_expectation_only = g_oracle_expectation;
    r = run_oracle(s, w, ro);
  } else if (link) {
    std::vector<std::string> argv{node};
    for (const std::string& a : node_identity_args(g_link_ids)) argv.push_back(a);
    NodeConnection c = connect_node(argv, g_link_transport, 20000 + (idx + 97 * static_cast<int>(::getpid() % 100)) % 30000);
    LinkBrain b(c.stream(), s.pack, node_config(rc), g_link_ids);
    r = run_search(s, w, b, rc);
  } else {
    const bool mine = !g_planner_spec.empty() && (job.strategy == HilStrategy::kMcts || job.strategy == HilStrategy::kMctsJump);
    NodeRunConfig nc = node_config(rc);
    // --posterior-draw H: the runtime plans on a joint posterior draw kept for H decisions (greedy, mctsjump).
    if (job.strategy == HilStrategy::kGreedy || job.strategy == HilStrategy::kMctsJump) {
      nc.posterior_draw_hold = g_draw_hold;
      nc.posterior_draw_shrink = g_draw_shrink;
    }
    // --knowledge-gradient K: greedy chooses its next cell by V(c) / V_CE(c), MCTSJump its first cell among the
    // candidates and its own (Options::knowledge_gradient).
    if (job.strategy == HilStrategy::kGreedy || job.strategy == HilStrategy::kMctsJump) nc.knowledge_gradient = g_kg;
    InProcessBrain b(s.pack, nc, mine ? &g_planner : strategy_planner(job.strategy));
    const bool harness_plans = ((g_optimism != 0.0 || g_thompson) && (job.strategy == HilStrategy::kMctsJump ||
                                                      job.strategy == HilStrategy::kGreedy)) ||
                               (g_half && job.strategy == HilStrategy::kMctsJump);
    if (harness_plans) {
      HarnessPlanBrain hb(b, s, w, job.strategy == HilStrategy::kGreedy, rc.seed, rc.plan_iters,
                          g_planner_spec.empty() ? sarrt::default_mcts_jump_options() : g_planner, g_half, g_optimism,
                          g_thompson);
      r = run_search(s, w, hb, rc);
    } else if (g_diagnose) {
      std::ostringstream rows;
      const std::string tag = s.sc.name + "," + std::to_string(job.replicate) + "," + strategy_name(job.strategy);
      DiagBrain db(b, s, w, rows, tag);
      r = run_search(s, w, db, rc);
      const std::filesystem::path dd = std::filesystem::path(dir).parent_path() / "decisions";
      std::filesystem::create_directories(dd);
      sarrt_host::write_file_atomic((dd / ("job_" + std::to_string(idx) + ".csv")).string(), rows.str());
      // A lower bound on any strategy's minutes to half in this world: the
      // cells in descending order of realised targets per explore minute, no
      // flight, the last cell counted fractionally (fractional knapsack).
      std::vector<int> order;
      for (int c = 0; c < w.nx * w.ny; ++c)
        if (w.target(c) > 0) order.push_back(c);
      std::sort(order.begin(), order.end(), [&](int a, int b2) {
        const double ra = w.target(a) / s.explore_time[static_cast<size_t>(a)];
        const double rb = w.target(b2) / s.explore_time[static_cast<size_t>(b2)];
        return ra != rb ? ra > rb : a < b2;
      });
      double need = 0.5 * w.total_target, t_lb = 0.0;
      for (int c : order) {
        const double g = w.target(c), tc = s.explore_time[static_cast<size_t>(c)];
        if (g >= need) {
          t_lb += tc * need / g;
          break;
        }
        need -= g;
        t_lb += tc;
      }
      sarrt_host::write_file_atomic((dd / ("bound_" + std::to_string(idx) + ".csv")).string(),
                                    tag + "," + std::to_string(t_lb) + "\n");
    } else {
      r = run_search(s, w, b, rc);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string tag = s.sc.name + "," + std::to_string(job.replicate) + "," + strategy_name(job.strategy);
  sarrt_host::write_stream_atomic(dir + "/job_" + std::to_string(idx) + ".events", [&](std::ostream& ev) {
    for (const FoundEvent& e : r.events)
      ev << tag << ',' << e.t_min << ',' << e.cell << ',' << e.found << ',' << e.cum_found << ',' << r.total_target
         << ',' << e.cum_found / r.total_target << '\n';
  });
  sarrt_host::write_stream_atomic(dir + "/job_" + std::to_string(idx) + ".timing", [&](std::ostream& tm) {
    tm << tag << ',' << (r.decisions.empty() ? 0.0 : 1000.0 * r.decide_s / r.decisions.size()) << ',' << wall << '\n';
  });
  // The summary last: the merge takes a job as done when its summary exists.
  sarrt_host::write_stream_atomic(dir + "/job_" + std::to_string(idx) + ".summary", [&](std::ostream& sm) {
    sm << tag << ',' << r.total_target << ',' << r.t_half << ',' << r.t_end << ',' << r.decisions.size() << ','
       << found_at_end(r) << '\n';
  });
}

const char* const kRunsHeader = "scenario,replicate,strategy,t_min,cell,found,cum_found,total,proportion\n";
const char* const kSummaryHeader = "scenario,replicate,strategy,total,t_half,t_end,decisions,found\n";
const char* const kTimingHeader = "scenario,replicate,strategy,decide_ms_mean,wall_s\n";

int index_of(const std::vector<std::string>& v, const std::string& x) {
  for (size_t k = 0; k < v.size(); ++k)
    if (v[k] == x) return static_cast<int>(k);
  throw sarrt_host::Error("merge: '" + x + "' is not in --scenarios / --strategies");
}

// The run order of a single invocation: replicate, then the scenario's
// position in --scenarios, then the strategy's in --strategies.
struct RowKey {
  int replicate, scenario, strategy;
  bool operator<(const RowKey& o) const {
    return std::tie(replicate, scenario, strategy) < std::tie(o.replicate, o.scenario, o.strategy);
  }
};

// Joins the shards' files (header once) in the single-invocation order; a run
// present in two shards is an error.
void merge_file(const std::vector<std::string>& dirs, const std::string& file, const char* header,
                const std::vector<std::string>& scen, const std::vector<std::string>& strat, const std::string& out,
                bool unique) {
  std::map<RowKey, std::string> rows;
  std::map<RowKey, std::string> owner;
  for (const std::string& d : dirs) {
    std::ifstream f(d + "/" + file);
    if (!f) throw sarrt_host::Error("merge: cannot read " + d + "/" + file);
    std::string line;
    if (!std::getline(f, line) || line + "\n" != header) throw sarrt_host::Error("merge: bad header in " + d + "/" + file);
    std::map<RowKey, bool> seen_here;
    while (std::getline(f, line)) {
      const std::vector<std::string> c = split(line);
      if (c.size() < 3) throw sarrt_host::Error("merge: bad row in " + d + "/" + file + ": " + line);
      const RowKey k{std::stoi(c[1]), index_of(scen, c[0]), index_of(strat, c[2])};
      auto o = owner.find(k);
      if (o != owner.end() && o->second != d) throw sarrt_host::Error("merge: run " + c[0] + "," + c[1] + "," + c[2] + " is in " + o->second + " and " + d);
      if (unique && seen_here[k]) throw sarrt_host::Error("merge: run " + c[0] + "," + c[1] + "," + c[2] + " twice in " + d);
      seen_here[k] = true;
      owner[k] = d;
      rows[k] += line + "\n";
    }
  }
  sarrt_host::write_stream_atomic(out, [&](std::ostream& o) {
    o << header;
    for (const auto& kv : rows) o << kv.second;
  });
}

// The reduced protocol's check (CI). Score of a run: t_half, or when the run
// ended (t-max) before half, t_end * (total / 2) / max(found, 0.5): the time
// half would take at the run's own rate (never below t_end). Checks, on the
// geometric mean of the scores over all (scenario, replicate) cells present:
// the --order pairs (default mctsjump < greedy < lawnmower); and per cell: no strategy strictly better
// than the oracle (reached half sooner, or found more by t-max). Prints the
// means; returns the number of violations.
int check_ordering(const std::string& dir, const std::string& order_spec) {
  std::ifstream f(dir + "/summary.csv");
  if (!f) throw sarrt_host::Error("check: cannot read " + dir + "/summary.csv");
  std::string line;
  std::getline(f, line);
  if (line + "\n" != kSummaryHeader) throw sarrt_host::Error("check: bad header in " + dir + "/summary.csv");
  struct Cell { double t_half, t_end, total; int found; };
  std::map<std::string, std::map<std::string, Cell>> by_cell;  // "scenario,replicate" -> strategy -> run
  while (std::getline(f, line)) {
    const std::vector<std::string> c = split(line);
    if (c.size() != 8) throw sarrt_host::Error("check: bad row: " + line);
    by_cell[c[0] + "," + c[1]][c[2]] = Cell{std::stod(c[4]), std::stod(c[5]), std::stod(c[3]), std::stoi(c[7])};
  }
  auto score = [](const Cell& r) {
    return r.t_half >= 0 ? r.t_half : r.t_end * std::max(1.0, 0.5 * r.total / std::max(0.5, double(r.found)));
  };
  std::map<std::string, double> logsum;
  std::map<std::string, int> n;
  int bad = 0;
  for (const auto& cell : by_cell) {
    for (const auto& kv : cell.second) {
      logsum[kv.first] += std::log(score(kv.second));
      ++n[kv.first];
    }
    auto o = cell.second.find("oracle");
    if (o == cell.second.end()) continue;
    for (const auto& kv : cell.second) {
      const Cell &a = kv.second, &b = o->second;
      const bool beats = (a.t_half >= 0) != (b.t_half >= 0) ? a.t_half >= 0
                         : a.t_half >= 0                   ? a.t_half < b.t_half
                                                           : a.found > b.found;
      if (beats) {
        std::printf("check: %s beats the oracle in %s (t_half %g vs %g, found %d vs %d)\n", kv.first.c_str(),
                    cell.first.c_str(), a.t_half, b.t_half, a.found, b.found);
        ++bad;
      }
    }
  }
  auto gm = [&](const std::string& st) { return n[st] ? std::exp(logsum[st] / n[st]) : -1.0; };
  for (const auto& kv : n) std::printf("check: %-10s geometric mean score %.1f min over %d runs\n", kv.first.c_str(), gm(kv.first), kv.second);
  for (const std::string& pair : split(order_spec)) {
    const size_t lt = pair.find('<');
    if (lt == std::string::npos) throw sarrt_host::Error("check: --order wants a<b pairs, got '" + pair + "'");
    const std::string a = pair.substr(0, lt), b = pair.substr(lt + 1);
    if (!n[a] || !n[b]) throw sarrt_host::Error("check: no runs of " + (n[a] ? b : a) + " in " + dir);
    if (!(gm(a) < gm(b))) {
      std::printf("check: ordering violated: %s (%.1f) not sooner than %s (%.1f)\n", a.c_str(), gm(a), b.c_str(), gm(b));
      ++bad;
    }
  }
  std::printf("check: %s\n", bad ? "FAILED" : "ok");
  return bad;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sar-experiment: replicates x strategies x scenarios (the paper's Table 2 / Figure 3)"};
  std::string scen = "A,B,C,D", strat = "lawnmower,greedy,mcts,mctsjump,oracle", out = "out/experiment";
  std::string scen_dir = std::string(SARRT_HIL_SOURCE_DIR) + "/hil/scenarios", node = default_node_path();
  int jobs = 2, replicates = 0, max_replicates = 0, first_replicate = 0, only_replicate = -1;
  bool reduced = false, link = false, quiet = false, check = false;
  std::vector<std::string> merge_dirs;
  std::string check_dir, order = "mctsjump<greedy,greedy<lawnmower";
  std::uint64_t world_seed = 0;
  RunConfig rc;
  rc.stop_fraction = 0.5;
  rc.t_max_min = 3000;
  sarrt_host::capture_defaults(app);
  app.add_option("--scenarios", scen, "comma list of scenario names (files <scenario-dir>/<name>.toml)");
  app.add_option("--scenario-dir", scen_dir, "directory of the scenario files");
  app.add_option("--strategies", strat, "comma list: lawnmower, greedy, mcts, mctsjump, oracle");
  app.add_option("--replicates", replicates, "replicates per scenario (0: the scenario file's, 30 for A, 15 B-D)")
      ->check(sarrt_host::within(0, 100000));
  app.add_option("--max-replicates", max_replicates,
                 "cap the replicates per scenario (e.g. 20: A 20 of its 30, B-D their 15; 0: no cap)")
      ->check(sarrt_host::within(0, 100000));
  app.add_option("--first-replicate", first_replicate,
                 "skip the replicates below this index (the rest of a protocol in a second part: a run depends "
                 "only on the scenario, the replicate, --world-seed and the strategy)")
      ->check(sarrt_host::within(0, 100000));
  app.add_option("--world-seed", world_seed,
                 "base seed of the worlds: replicate k of a scenario is the same world in sar-hil --replicate k");
  add_run_budget_options(app, rc);
  app.add_option("-j,--jobs", jobs, "worker processes")->check(sarrt_host::within(1, 256));
  app.add_option("--replicate", only_replicate,
                 "run only this replicate (a shard: --first-replicate K --max-replicates K+1)")->check(sarrt_host::within(-1, 100000));
  app.add_option("--merge", merge_dirs,
                 "join the summary.csv/runs.csv/timing.csv of these shard directories into --out (same --scenarios "
                 "and --strategies as the shards; no run) ")->expected(1, 1 << 20);
  app.add_flag("--check-ordering", check,
               "after the run (or the merge): fail (exit 3) unless mctsjump < greedy < lawnmower and no strategy "
               "beats the oracle (see sar-experiment.cpp check_ordering)");
  app.add_option("--check", check_dir, "only check DIR/summary.csv as --check-ordering does (no run)");
  app.add_option("--order", order, "the orderings --check-ordering / --check enforce: comma list of a<b");
  app.add_option("--planner", g_planner_spec,
                 "planner options of mcts and mctsjump, KEY=VALUE,... (e.g. child_order=greedy,deep_jumps=4; "
                 "keys in docs/planner.md; in-process runs only)");
  app.add_flag("--reduced", reduced, "CI size: 1 replicate, 2000 plans, 3 factorizations, stop at 0.5, t-max 150 min");
  app.add_flag("--link", link, "run every runtime in its own sar-node process through the MAVLink link");
  app.add_option("--node", node, "sar-node executable");
  app.add_option("--link-transport", g_link_transport, "with --link: pipe, udp, tcp (loopback) or pty:BAUD (emulated)")
      ->capture_default_str();
  int sysid = 1, compid = 1;
  add_identity_options(app, sysid, compid);
  app.add_flag("-q,--quiet", quiet, "no progress output (a bar on a terminal, else a line per 10 % of the runs)");
  app.add_flag("--diagnose", g_diagnose,
               "in-process runs also write decisions/job_N.csv: per decision the chosen and greedy's first cell "
               "and plan cost on the same belief (docs/planner.md 7)");
  app.add_flag("--oracle-full-runs", g_oracle_full_runs,
               "the oracle runs every planner to its end instead of giving up a run once it cannot beat the best "
               "so far (the same files, slower; CTest hil_oracle_give_up)");
  app.add_flag("--oracle-expectation", g_oracle_expectation,
               "the oracle is the best of its planners on the truth's expected targets only, without greedy on the "
               "realised targets (the oracle before the seventh session; not a bound in every world: docs/results)");
  app.add_option("--oracle-planner", g_oracle_planner,
                 "the oracle runs only this planner on the truth, at --plan-iters (greedy, mctsjump, mctsjump-rate, "
                 "mcts, mctsjump-half, greedy-realised; mctsjump with --planner's options; diagnosis: docs/planner.md 7)");
  app.add_flag("--oracle-half-target", g_oracle_half,
               "with --oracle-planner mctsjump and --planner root_rollout=L: the rollout's amount is what is left "
               "until half of the truth's expected targets (docs/planner.md 7)");
  app.add_flag("--half-target", g_half,
               "prototype: mctsjump plans in the harness on the runtime's belief with --planner's root_rollout and "
               "the amount left until half of the expected total (docs/planner.md 7)");
  app.add_option("--optimism", g_optimism,
                 "prototype: greedy and mctsjump plan in the harness on mu * exp(K * posterior sd) (docs/planner.md 7)");
  app.add_flag("--thompson", g_thompson,
               "prototype: greedy and mctsjump plan in the harness on a posterior draw of the belief per decision "
               "(docs/planner.md 7)");
  app.add_option("--posterior-draw", g_draw_hold,
                 "greedy and mctsjump plan in the runtime on the belief map of a joint posterior draw whose "
                 "standard normals are kept for H decisions (Options::posterior_draw_hold; 0: off; docs/planner.md 8)")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--posterior-draw-shrink", g_draw_shrink,
                 "with --posterior-draw: the fraction s in [0, 1) of the posterior variance left to the belief "
                 "map's expectation (the draw has 1 - s of it; Options::posterior_draw_shrink)")
      ->check(CLI::Range(0.0, 0.999999));
  app.add_option("--knowledge-gradient", g_kg,
                 "greedy and mctsjump choose their next cell in the runtime by the knowledge gradient (mctsjump: "
                 "among the candidates and its own first cell): 1 the expected two-step rate after the observation, "
                 "2 its certainty-equivalent twin (Options::knowledge_gradient; 0: off; docs/planner.md 9, 11)")
      ->check(CLI::Range(0, 2));
  app.add_option("--out", out, "output directory");
  sarrt_host::apply_cli_conventions(app, "sar-experiment");
  CLI11_PARSE(app, argc, argv);
  if (reduced) {
    replicates = 1;
    rc.plan_iters = 2000;
    rc.update_iters = 3;
    rc.stop_fraction = 0.5;
    rc.t_max_min = 150;
  }
  if (only_replicate >= 0) {
    first_replicate = only_replicate;
    max_replicates = only_replicate + 1;
  }
  try {
    if (!check_dir.empty()) return check_ordering(check_dir, order) == 0 ? 0 : 3;
    if (!g_planner_spec.empty()) {
      if (link) throw sarrt_host::Error("--planner works on in-process runs only (not with --link)");
      g_planner = parse_planner(g_planner_spec);
    }
    if (g_kg > 0 && link) throw sarrt_host::Error("--knowledge-gradient works on in-process runs only (not with --link)");
    if (g_kg > 0 && g_draw_hold > 0) throw sarrt_host::Error("--knowledge-gradient and --posterior-draw exclude each other");
    if (g_kg > 0 && (g_half || g_optimism != 0.0 || g_thompson))
      throw sarrt_host::Error("--knowledge-gradient is the runtime's choice: not with the harness-planned prototypes "
                              "(--half-target, --optimism, --thompson)");
    if (g_draw_hold > 0 && link) throw sarrt_host::Error("--posterior-draw works on in-process runs only (not with --link)");
    if (!merge_dirs.empty()) {
      std::filesystem::create_directories(out);
      const std::vector<std::string> sc = split(scen), st = split(strat);
      merge_file(merge_dirs, "summary.csv", kSummaryHeader, sc, st, out + "/summary.csv", true);
      merge_file(merge_dirs, "runs.csv", kRunsHeader, sc, st, out + "/runs.csv", false);
      merge_file(merge_dirs, "timing.csv", kTimingHeader, sc, st, out + "/timing.csv", true);
      std::printf("sar-experiment: merged %zu shards -> %s/{runs,summary,timing}.csv\n", merge_dirs.size(), out.c_str());
      return check && check_ordering(out, order) != 0 ? 3 : 0;
    }
    g_link_ids = link_identity(LinkOptions{}, sysid, compid);
    if (link) {
      const std::string why = sarrt_host::cannot_execute(node);
      if (!why.empty()) throw sarrt_host::Error("cannot start the node '" + node + "' (--node): " + why);
    }
    const auto t_start = std::chrono::steady_clock::now();
    std::filesystem::create_directories(out + "/parts");
    std::vector<ScenarioSetup> setups;
    std::vector<sarrt_host::MissionSpec> maps;
    std::vector<std::string> map_paths;
    for (const std::string& name : split(scen)) {
      const Scenario sc = load_scenario(scen_dir + "/" + name + ".toml");
      size_t k = 0;
      while (k < map_paths.size() && map_paths[k] != sc.map_mission) ++k;
      if (k == map_paths.size()) {
        maps.push_back(sarrt_host::parse_mission_file(sc.map_mission));
        map_paths.push_back(sc.map_mission);
      }
      setups.push_back(setup_scenario(sc, &maps[k]));
    }
    std::vector<Job> list;
    auto n_rep = [&](const ScenarioSetup& s) {
      const int n = replicates > 0 ? replicates : s.sc.replicates;
      return max_replicates > 0 ? std::min(n, max_replicates) : n;
    };
    int max_rep = 0;
    for (const ScenarioSetup& s : setups) max_rep = std::max(max_rep, n_rep(s));
    // Replicate-major order: partial results cover every cell of the table.
    for (int r = std::max(0, first_replicate); r < max_rep; ++r)
      for (size_t k = 0; k < setups.size(); ++k) {
        if (r >= n_rep(setups[k])) continue;
        for (const std::string& st : split(strat)) list.push_back({static_cast<int>(k), r, strategy_from_name(st)});
      }
    std::ostringstream cfg;  // config.txt, written atomically (again with wall_s at the end)
    {
      cfg << "scenarios " << scen << "\nstrategies " << strat << "\nreplicates " << replicates << " (0: file)\nmax_replicates " << max_replicates
          << " (0: no cap)\nfirst_replicate " << first_replicate << "\n"
          << "plan_iters " << rc.plan_iters << "\nupdate_iters " << rc.update_iters << "\nstop_fraction "
          << rc.stop_fraction << "\nt_max_min " << rc.t_max_min << "\njobs " << jobs << "\nlink " << link
          << "\nplanner " << (g_planner_spec.empty() ? "default" : g_planner_spec)
          << (g_draw_hold > 0 ? "\nposterior_draw " + std::to_string(g_draw_hold) + " shrink " + std::to_string(g_draw_shrink)
                              : std::string())
          << (g_kg > 0 ? "\nknowledge_gradient " + std::to_string(g_kg) : std::string())
          << "\nruns " << list.size() << "\n";
      sarrt_host::write_file_atomic(out + "/config.txt", cfg.str());
    }
    // Workers take jobs from a shared counter; each finished job writes one
    // byte to the progress pipe.
    auto* next = static_cast<std::atomic<int>*>(
        mmap(nullptr, sizeof(std::atomic<int>), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
    new (next) std::atomic<int>(0);
    int prog[2];
    if (pipe(prog) != 0) throw sarrt_host::Error("pipe failed");
    std::vector<pid_t> pids;
    const std::string parts = out + "/parts";
    for (int w = 0; w < std::max(1, jobs); ++w) {
      const pid_t pid = fork();
      if (pid == 0) {
        close(prog[0]);
        int rc_exit = 0;
        for (;;) {
          const int i = next->fetch_add(1);
          if (i >= static_cast<int>(list.size())) break;
          try {
            run_job(list[static_cast<size_t>(i)], setups, rc, world_seed, link, node, parts, i);
          } catch (const std::exception& e) {
            std::fprintf(stderr, "\nsar-experiment: job %d failed: %s\n", i, e.what());
            rc_exit = 1;
          }
          const char b = 1;
          if (write(prog[1], &b, 1) != 1) break;
        }
        _exit(rc_exit);
      }
      pids.push_back(pid);
    }
    close(prog[1]);
    size_t done = 0, last_line = 0;
    char b;
    const bool tty = sarrt_host::is_terminal(stderr);
    while (read(prog[0], &b, 1) == 1) {
      ++done;
      if (!quiet && !tty) {
        // Not a terminal (a log file, a pipe): plain lines, one per 10 % of the runs.
        if (done == list.size() || done * 10 / list.size() > last_line * 10 / list.size()) {
          const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
          std::fprintf(stderr, "sar-experiment: %zu/%zu runs, %.0f s elapsed, ~%.0f s left\n", done, list.size(),
                       el, el / done * (list.size() - done));
          last_line = done;
        }
      } else if (!quiet) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        const int width = 40, fill = static_cast<int>(width * done / list.size());
        std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu runs  %.0f s elapsed, ~%.0f s left ", fill,
                     "########################################", width - fill, "", done, list.size(), el,
                     el / done * (list.size() - done));
      }
    }
    int failed = 0;
    for (pid_t p : pids) {
      int st = 0;
      waitpid(p, &st, 0);
      if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) ++failed;
    }
    if (!quiet && tty) std::fprintf(stderr, "\n");
    size_t missing = 0;
    sarrt_host::write_stream_atomic(out + "/runs.csv", [&](std::ostream& runs) {
      sarrt_host::write_stream_atomic(out + "/summary.csv", [&](std::ostream& sum) {
        sarrt_host::write_stream_atomic(out + "/timing.csv", [&](std::ostream& tim) {
          runs << kRunsHeader;
          sum << kSummaryHeader;
          tim << kTimingHeader;
          for (size_t i = 0; i < list.size(); ++i) {
            const std::string base = parts + "/job_" + std::to_string(i);
            std::ifstream e(base + ".events"), s(base + ".summary"), tm(base + ".timing");
            if (!s) {
              ++missing;
              continue;
            }
            // (<< of an empty streambuf sets failbit: a job with no find has an empty events file)
            if (e.peek() != std::ifstream::traits_type::eof()) runs << e.rdbuf();
            sum << s.rdbuf();
            if (tm.peek() != std::ifstream::traits_type::eof()) tim << tm.rdbuf();
          }
        });
      });
    });
    std::filesystem::remove_all(parts);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    std::printf("sar-experiment: %zu runs in %.1f s (%d workers) -> %s/{runs,summary}.csv\n", list.size(), wall,
                jobs, out.c_str());
    cfg << "wall_s " << wall << "\n";
    sarrt_host::write_file_atomic(out + "/config.txt", cfg.str());
    if (missing > 0 || failed > 0) {
      std::fprintf(stderr, "sar-experiment: %zu runs missing, %d workers failed\n", missing, failed);
      return 1;
    }
    if (check && check_ordering(out, order) != 0) return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sar-experiment: error: %s\n", sarrt_host::failure_message(e, argc, argv).c_str());
    return 1;
  }
  return 0;
}
