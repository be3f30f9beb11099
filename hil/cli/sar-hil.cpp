// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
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
#include "run_options.hpp"
#include "link.hpp"
#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/cli.hpp"
#include "sarrt_host/gis.hpp"
#include "transport.hpp"
#include "sarrt_host/limits.hpp"

using namespace sarrt_hil;

int main(int argc, char** argv) {
  CLI::App app{"sar-hil: one HIL search run (world truth + UAV emulator + runtime)"};
  std::string scenario, strategies = "mctsjump", out = "out/hil", node = default_node_path(), node_cmd, write_pack,
      connect;
  int replicate = 0, maps_after = 100;
  std::uint32_t retry_ms = 200;
  bool link = false;
  RunConfig rc;
  rc.stop_fraction = 0.5;
  sarrt_host::capture_defaults(app);
  app.add_option("--scenario", scenario, "scenario file (hil/scenarios/*.toml)")->required();
  app.add_option("--strategies", strategies, "comma list: lawnmower, greedy, mcts, mctsjump, oracle");
  app.add_option("--replicate", replicate, "replicate index (world seed)")->check(sarrt_host::within(0, 1000000));
  std::uint64_t world_seed = 0;
  app.add_option("--world-seed", world_seed, "base seed of the worlds (as sar-experiment --world-seed)");
  auto* seed_opt = app.add_option("--seed", rc.seed, "planner seed (default: 1 + replicate, as sar-experiment)");
  add_run_budget_options(app, rc);
  app.add_option("--realtime", rc.realtime, "pace against the wall clock (1 = real time; 0 = lockstep)")
      ->check(sarrt_host::within(0.0, 1e6));
  app.add_option("--maps-after", maps_after, "write posterior maps after N steps (-1: at the end)")
      ->check(sarrt_host::within(-1, 1000000000));
  app.add_flag("--link", link, "run the runtime in sar-node over MAVLink (stdin/stdout pipes)");
  app.add_option("--node", node, "sar-node executable");
  app.add_option("--node-cmd", node_cmd,
                 "node command line, split like a shell (quotes, backslashes), e.g. an emulator and its arguments; "
                 "implies --link");
  app.add_option("--connect", connect,
                 "talk to the node over this transport instead of its stdin/stdout: udp:HOST:PORT, udpin:HOST:PORT, "
                 "tcp:HOST:PORT, tcpin:HOST:PORT, serial:PATH:BAUD, pty:PATH:BAUD, ptymaster:LINK:BAUD "
                 "(with --node-cmd the node is started too, after the transport is open)");
  int sysid = 1, compid = 1;
  add_identity_options(app, sysid, compid);
  app.add_option("--retry-ms", retry_ms, "link retransmission timer (ms of silence)")
      ->check(sarrt_host::within(1, 600000));
  app.add_option("--max-decisions", rc.max_decisions, "stop after this many decisions")->check(sarrt_host::within(1, 1 << 30));
  app.add_option("--write-pack", write_pack, "write the scenario's model pack to FILE and exit");
  app.add_option("--out", out, "output directory");
  sarrt_host::apply_cli_conventions(app, "sar-hil");
  CLI11_PARSE(app, argc, argv);
  const bool seed_given = seed_opt->count() > 0;
  try {
    std::filesystem::create_directories(out);
    const Scenario sc = load_scenario(scenario);
    const ScenarioSetup setup = setup_scenario(sc);
    if (!write_pack.empty()) {
      sarrt_host::write_pack_file(write_pack, setup.pack);
      std::printf("%s: %zu bytes\n", write_pack.c_str(), static_cast<std::size_t>(setup.pack.size));
      return 0;
    }
    LinkOptions lo = link_identity(LinkOptions{}, sysid, compid);
    std::vector<std::string> node_argv = node_cmd.empty() ? std::vector<std::string>{node} : split_command(node_cmd);
    if (node_argv.empty()) throw std::runtime_error("empty --node-cmd");
    // The node this process starts from --node is paired with the harness's
    // ids; a --node-cmd or a node behind --connect is given them by its user.
    if (node_cmd.empty())
      for (const std::string& a : node_identity_args(lo)) node_argv.push_back(a);
    if (!node_cmd.empty()) link = true;
    if (link && (connect.empty() || !node_cmd.empty())) {  // a node this process starts
      const std::string why = sarrt_host::cannot_execute(node_argv[0]);
      if (!why.empty()) throw std::runtime_error("cannot start the node '" + node_argv[0] + "': " + why);
    }
    // A node reached over a transport: opened once, one mission per strategy.
    std::unique_ptr<HostStream> conn;
    std::unique_ptr<NodeProcess> conn_proc;
    if (!connect.empty()) {
      conn = open_transport(connect);
      if (!node_cmd.empty())
        conn_proc = std::make_unique<NodeProcess>(node_argv[0], std::vector<std::string>(node_argv.begin() + 1, node_argv.end()));
      link = true;
    }
    lo.retry_ms = retry_ms;
    // The emulated vehicle's local origin: the lattice's south-west corner
    // (GPS_GLOBAL_ORIGIN; docs/link-protocol.md).
    if (setup.model.epsg != 0) {
      const auto ll = sarrt_host::map_to_lonlat(setup.model.origin_x, setup.model.origin_y, setup.model.epsg);
      lo.origin_lon = ll.first, lo.origin_lat = ll.second;
    }
    const World w = replicate_world(setup, replicate, world_seed);
    if (!seed_given) rc.seed = replicate_planner_seed(replicate);
    std::printf("scenario %s (%s), replicate %d: %d persons, %d detectable, %.0f targets (%s)\n", sc.name.c_str(),
                sc.title.c_str(), replicate, [&] { int s = 0; for (int p : w.persons) s += p; return s; }(),
                [&] { int s = 0; for (int p : w.detectable) s += p; return s; }(), w.total_target,
                sc.persons_only ? "detectable persons" : "detectable injured");
    write_map_json(out + "/map.json", setup);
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
        r = run_oracle(setup, w, rc);
      } else if (link) {
        mode = conn ? "link " + connect : "link";
        std::unique_ptr<NodeProcess> proc;
        if (!conn) proc = std::make_unique<NodeProcess>(node_argv[0], std::vector<std::string>(node_argv.begin() + 1, node_argv.end()));
        ByteStream& io = conn ? static_cast<ByteStream&>(*conn) : proc->stream();
        const auto tp = std::chrono::steady_clock::now();
        LinkBrain b(io, setup.pack, cfg, lo);
        const double tpack = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
        r = run_search(setup, w, b, rc);
        std::printf("  link: pack %.1f s (%u chunks sent, %u retransmitted, from chunk %u), %u frames out (%llu bytes), "
                    "%u in, %u retransmissions, %u crc errors, dropped: %u v1, %u signed, %u unknown, %u foreign, "
                    "%u misaddressed; setpoints %u to %u/%u, %u elsewhere\n",
                    tpack, b.stats.chunks_sent, b.stats.chunks_retransmitted, b.stats.resumed_from_chunk,
                    b.stats.frames_out, static_cast<unsigned long long>(b.stats.bytes_out), b.stats.frames_in,
                    b.stats.retransmissions, b.crc_errors(), b.decoder().v1_frames, b.decoder().signed_frames,
                    b.decoder().unknown_msgs, b.stats.foreign, b.stats.misaddressed, b.stats.setpoints_to_us, sysid,
                    compid, b.stats.setpoints_elsewhere);
        std::printf("  link: node heartbeats %u while waiting (max gap %.0f ms; longest wait %.0f ms with %u), "
                    "%u node resets seen (holding%s after them)\n",
                    b.stats.node_heartbeats, b.stats.max_heartbeat_gap_ms, b.stats.longest_wait_ms,
                    b.stats.heartbeats_in_longest_wait, b.stats.node_resets_seen,
                    [&] {
                      std::string h;
                      for (std::uint32_t k : b.stats.held_after_resets) h += " " + std::to_string(k);
                      return h.empty() ? std::string(" -") : h;
                    }().c_str());
      } else {
        InProcessBrain b(setup.pack, cfg);
        r = run_search(setup, w, b, rc);
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double dms = r.decisions.empty() ? 0 : 1000.0 * r.decide_s / r.decisions.size();
      std::printf("  %-10s half-time %11s  (%zu decisions, %.1f ms per decision, %s, wall %.1f s)\n",
                  name.c_str(), sarrt_host::minutes_or_not_reached(r.t_half).c_str(), r.decisions.size(), dms,
                  mode.c_str(), wall);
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
