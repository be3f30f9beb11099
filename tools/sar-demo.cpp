// sar-demo: runs the on-board loop (plan -> fly -> observe -> update) on a
// mission pack against a simple stand-in world, and prints a posterior
// summary and decision times. The stand-in world draws counts from the
// pack's covariates (log lambda = log(base) + 2 * building, r = 0.9, q =
// 0.2); the real world simulator with truth drawn from the model is the
// HIL harness (hil/). Host tool: allocates freely; the runtime does not.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "sarrt/rt.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace {

std::uint64_t now_ns(void*) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sar-demo: the on-board search loop on a mission pack, against a stand-in world"};
  std::string pack_path;
  int steps = 60;
  long plan_iters = 20000;
  long update_iters = 12;
  double base = 150.0;
  std::uint64_t seed = 1;
  std::string strategy = "mctsjump";
  app.add_option("pack", pack_path, "mission pack (.sarpack)")->required();
  app.add_option("--steps", steps, "decisions to run");
  app.add_option("--plan-iters", plan_iters, "MCTS iterations per decision");
  app.add_option("--update-iters", update_iters, "factorizations per part per update");
  app.add_option("--base", base, "stand-in world: persons per km² outside buildings");
  app.add_option("--seed", seed, "planner and world seed");
  app.add_option("--strategy", strategy, "mcts | mctsjump | greedy | lawnmower");
  CLI11_PARSE(app, argc, argv);

  try {
    const sarrt_host::PackBytes pack = sarrt_host::read_pack_file(pack_path);
    auto ws = std::make_unique<sarrt::Workspace>();
    sarrt::Options opt = sarrt::default_options();
    opt.seed = seed;
    if (strategy == "mcts") opt.strategy = sarrt::Strategy::kMcts;
    else if (strategy == "greedy") opt.strategy = sarrt::Strategy::kGreedy;
    else if (strategy == "lawnmower") opt.strategy = sarrt::Strategy::kLawnmower;
    else if (strategy != "mctsjump") throw sarrt_host::Error("unknown --strategy " + strategy);
    const sarrt::Status s = sarrt::init(*ws, pack.data(), pack.size, opt);
    if (s != sarrt::Status::kOk) throw sarrt_host::Error(pack_path + ": init failed: " + sarrt::status_name(s));
    const sarrt::MissionInfo& m = *ws->pack.mission;
    const int N = ws->pack.n_cells;
    fmt::print("mission '{}': {} x {} cells, {} model part(s), workspace {} bytes, pack {} bytes\n", m.name, m.nx,
               m.ny, ws->n_parts, sizeof(sarrt::Workspace), pack.size);

    // Stand-in world: persons per cell, detectable and injured.
    std::mt19937_64 rng(seed * 7919u + 1u);
    std::vector<int> det(N), inj(N);
    long total_inj = 0;
    for (int c = 0; c < N; ++c) {
      const double bld = ws->pack.covariates[c];  // first covariate (building fraction in our missions)
      const int persons = std::poisson_distribution<int>(ws->area_km2 * base * std::exp(2.0 * bld))(rng);
      det[c] = std::binomial_distribution<int>(persons, 0.9)(rng);
      inj[c] = std::binomial_distribution<int>(det[c], 0.2)(rng);
      total_inj += inj[c];
    }
    const sarrt::Clock clock{now_ns, nullptr};
    std::vector<double> t_update, t_plan;
    double t_mission = 0.0;
    long found = 0;
    for (int k = 0; k < steps; ++k) {
      sarrt::Plan plan;
      const auto t0 = now_ns(nullptr);
      const sarrt::Status ps = sarrt::plan(*ws, sarrt::Budget{plan_iters, 0}, &clock, &plan);
      t_plan.push_back(double(now_ns(nullptr) - t0) * 1e-6);
      if (ps == sarrt::Status::kNoUnexplored) break;
      if (ps != sarrt::Status::kOk) throw sarrt_host::Error(std::string("plan failed: ") + sarrt::status_name(ps));
      const int c = plan.action.cell;
      t_mission += plan.steps[0].t_end - plan.steps[0].t_start;
      if (plan.action.kind == sarrt::ActionKind::kFlyThrough) {
        (void)sarrt::move_to(*ws, c);
        continue;
      }
      found += inj[c];
      if (sarrt::observe(*ws, sarrt::Observation{c, double(det[c]), double(inj[c]), 1.0}) != sarrt::Status::kOk)
        throw sarrt_host::Error("observe refused");
      sarrt::UpdateReport rep{};
      const auto t1 = now_ns(nullptr);
      (void)sarrt::update(*ws, sarrt::Budget{update_iters, 0}, &clock, &rep);
      t_update.push_back(double(now_ns(nullptr) - t1) * 1e-6);
    }
    const sarrt::Diagnostics d = sarrt::diagnostics(*ws);
    fmt::print("{} decisions, {} cells explored in {:.1f} min, injured found {} of {}\n", t_plan.size(),
               d.n_observed, t_mission, found, total_inj);
    for (int part = 0; part < ws->n_parts; ++part)
      fmt::print("part {}: rho {:.0f} m, sigma {:.3f}, log p(y|theta) {:.3f}\n", part, std::exp(d.theta[part][0]),
                 std::exp(d.theta[part][1]), d.log_ml[part]);
    fmt::print("expected unexplored injured (model) R = {:.2f}\n", d.remaining_expected);
    fmt::print("median update {:.2f} ms, median plan ({} iterations) {:.2f} ms\n", median(t_update), plan_iters,
               median(t_plan));
  } catch (const std::exception& e) {
    fmt::print(stderr, "sar-demo: {}\n", e.what());
    return 1;
  }
  return 0;
}
