// sar-hil: one search run of a scenario with one or more strategies, in
// process or through the link (sar-node as a separate process), printing the
// half-time of each and writing events, path and maps (CSV) to --out.
//   sar-hil --scenario hil/scenarios/D.toml --strategies mctsjump,lawnmower --link --out out/demo
// A target build as the node: --node-cmd "qemu-aarch64 -L /usr/aarch64-linux-gnu build/aarch64/targets/sar-node"
// (targets/README.md). decisions_<strategy>.csv: every decision (decide_us last: the node's own clock).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness.hpp"
#include "link.hpp"
#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/limits.hpp"

using namespace sarrt_hil;

int main(int argc, char** argv) {
  CLI::App app{"sar-hil: one HIL search run (world truth + UAV emulator + runtime)"};
  std::string scenario, strategies = "mctsjump", out = "out/hil", node = default_node_path(), node_cmd, write_pack;
  int replicate = 0, maps_after = 100;
  std::uint32_t retry_ms = 200;
  bool link = false;
  RunConfig rc;
  rc.stop_fraction = 0.5;
  app.add_option("--scenario", scenario, "scenario file (hil/scenarios/*.toml)")->required();
  app.add_option("--strategies", strategies, "comma list: lawnmower, greedy, mcts, mctsjump, oracle");
  app.add_option("--replicate", replicate, "replicate index (world seed)");
  app.add_option("--seed", rc.seed, "planner seed");
  app.add_option("--plan-iters", rc.plan_iters, "MCTS iterations (plans) per decision");
  app.add_option("--update-iters", rc.update_iters, "factorizations per part per update");
  app.add_option("--stop-fraction", rc.stop_fraction, "stop when this fraction of the targets is found");
  app.add_option("--t-max", rc.t_max_min, "stop at this mission time (minutes)");
  app.add_option("--realtime", rc.realtime, "pace against the wall clock (1 = real time; 0 = lockstep)");
  app.add_option("--maps-after", maps_after, "write posterior maps after N steps (-1: at the end; default 100)");
  app.add_flag("--link", link, "run the runtime in sar-node over MAVLink (stdin/stdout pipes)");
  app.add_option("--node", node, "sar-node executable");
  app.add_option("--node-cmd", node_cmd, "node command line (blank-separated, e.g. an emulator and its arguments); implies --link");
  app.add_option("--retry-ms", retry_ms, "link retransmission timer (ms of silence)");
  app.add_option("--max-decisions", rc.max_decisions, "stop after this many decisions");
  app.add_option("--write-pack", write_pack, "write the scenario's model pack to FILE and exit");
  app.add_option("--out", out, "output directory");
  CLI11_PARSE(app, argc, argv);
  try {
    std::filesystem::create_directories(out);
    const Scenario sc = load_scenario(scenario);
    const ScenarioSetup setup = setup_scenario(sc);
    if (!write_pack.empty()) {
      sarrt_host::write_pack_file(write_pack, setup.pack);
      std::printf("%s: %zu bytes\n", write_pack.c_str(), static_cast<std::size_t>(setup.pack.size));
      return 0;
    }
    std::vector<std::string> node_argv = node_cmd.empty() ? std::vector<std::string>{node} : split_command(node_cmd);
    if (node_argv.empty()) throw std::runtime_error("empty --node-cmd");
    if (!node_cmd.empty()) link = true;
    const World w = draw_world(setup, 1000003ull * static_cast<std::uint64_t>(replicate + 1) + 17);
    std::printf("scenario %s (%s), replicate %d: %d persons, %d detectable, %.0f targets (%s)\n", sc.name.c_str(),
                sc.title.c_str(), replicate, [&] { int s = 0; for (int p : w.persons) s += p; return s; }(),
                [&] { int s = 0; for (int p : w.detectable) s += p; return s; }(), w.total_target,
                sc.persons_only ? "detectable persons" : "detectable injured");
    std::ostringstream summary;  // written atomically after the runs
    summary << "scenario,replicate,strategy,mode,total,t_half,t_end,decisions,decide_ms_mean\n";
    std::stringstream ss(strategies);
    std::string name;
    while (std::getline(ss, name, ',')) {
      rc.strategy = strategy_from_name(name);
      const NodeRunConfig cfg = node_config(rc);
      RunResult r;
      const auto t0 = std::chrono::steady_clock::now();
      std::string mode = "in-process";
      if (rc.strategy == HilStrategy::kOracle) {
        OracleBrain b(setup, w, rc.seed, rc.plan_iters);
        r = run_search(setup, w, b, rc);
      } else if (link) {
        mode = "link";
        NodeProcess proc(node_argv[0], std::vector<std::string>(node_argv.begin() + 1, node_argv.end()));
        LinkBrain b(proc.stream(), setup.pack, cfg, retry_ms);
        r = run_search(setup, w, b, rc);
        std::printf("  link: %u frames out, %u in, %u retransmissions, %u crc errors\n", b.stats.frames_out,
                    b.stats.frames_in, b.stats.retransmissions, b.crc_errors());
      } else {
        InProcessBrain b(setup.pack, cfg);
        r = run_search(setup, w, b, rc);
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double dms = r.decisions.empty() ? 0 : 1000.0 * r.decide_s / r.decisions.size();
      std::printf("  %-10s half-time %7.1f min  (%zu decisions, %.1f ms per decision, %s, wall %.1f s)\n",
                  name.c_str(), r.t_half, r.decisions.size(), dms, mode.c_str(), wall);
      summary << sc.name << ',' << replicate << ',' << name << ',' << mode << ',' << r.total_target << ','
              << r.t_half << ',' << r.t_end << ',' << r.decisions.size() << ',' << dms << '\n';
      write_events_csv(out + "/events_" + name + ".csv", r);
      sarrt_host::write_stream_atomic(out + "/decisions_" + name + ".csv", [&](std::ostream& dc) {
        dc << "obs_id,cell,kind,expected_cost,remaining_expected,iterations,status,decide_us\n";
        char line[160];
        for (const SarDecision& d : r.decisions) {
          std::snprintf(line, sizeof line, "%u,%d,%u,%.9g,%.9g,%u,%u,%u\n", d.obs_id, d.cell, d.kind,
                        d.expected_cost, d.remaining_expected, d.iterations, d.status, d.decide_us);
          dc << line;
        }
      });
      write_path_csv(out + "/path_" + name + ".csv", setup, r);
      const int steps = maps_after < 0 ? static_cast<int>(r.observations.size()) : maps_after;
      write_maps_csv(out + "/maps_" + name + ".csv", setup, w, r, steps, rc.update_iters);
    }
    sarrt_host::write_file_atomic(out + "/summary.csv", summary.str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sar-hil: error: %s\n", sarrt_host::failure_message(e, argc, argv).c_str());
    return 1;
  }
  return 0;
}
