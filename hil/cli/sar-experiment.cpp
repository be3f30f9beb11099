// sar-experiment: the paper's experiment (Tables 1-2, Figure 3): replicates
// x strategies x scenarios, in parallel over worker processes (-j), with a
// progress bar. Writes to --out:
//   runs.csv     one row per (run, found event): scenario,replicate,strategy,t_min,cell,found,cum_found,total,proportion
//   summary.csv  one row per run: scenario,replicate,strategy,total,t_half,t_end,decisions,decide_ms_mean,wall_s
//   config.txt   the options used
// Protocol (paper): 30 replicates for A, 15 for B-D (the scenario files'
// `replicates`); measure = minutes until half of the detectable injured
// (persons in A) are found. Runs stop at --stop-fraction of the targets or
// --t-max minutes. The same world (seeded by scenario and replicate) is
// searched by every strategy.
#include <CLI/CLI.hpp>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness.hpp"
#include "link.hpp"
#include "sarrt_host/atomic_file.hpp"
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

// World seed of a replicate; redrawn (next seed) while the world has fewer
// than 10 targets, so that "half of them" is a meaningful measure.
World replicate_world(const ScenarioSetup& s, int scenario_idx, int replicate) {
  for (std::uint64_t k = 0;; ++k) {
    const std::uint64_t seed = 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(scenario_idx) + 1) +
                               1000003ull * static_cast<std::uint64_t>(replicate + 1) + 7919ull * k;
    World w = draw_world(s, seed);
    if (w.total_target >= 10 || k >= 50) return w;
  }
}

void run_job(const Job& job, const std::vector<ScenarioSetup>& setups, const RunConfig& base, bool link,
             const std::string& node, const std::string& dir, int idx) {
  const ScenarioSetup& s = setups[static_cast<size_t>(job.scenario)];
  const World w = replicate_world(s, job.scenario, job.replicate);
  RunConfig rc = base;
  rc.strategy = job.strategy;
  rc.seed = 1 + static_cast<std::uint64_t>(job.replicate);
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r;
  if (job.strategy == HilStrategy::kOracle) {
    OracleBrain b(s, w, rc.seed, rc.plan_iters);
    r = run_search(s, w, b, rc);
  } else if (link) {
    NodeProcess proc(node, {});
    LinkBrain b(proc.stream(), s.pack, node_config(rc));
    r = run_search(s, w, b, rc);
  } else {
    InProcessBrain b(s.pack, node_config(rc));
    r = run_search(s, w, b, rc);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string tag = s.sc.name + "," + std::to_string(job.replicate) + "," + strategy_name(job.strategy);
  sarrt_host::write_stream_atomic(dir + "/job_" + std::to_string(idx) + ".events", [&](std::ostream& ev) {
    for (const FoundEvent& e : r.events)
      ev << tag << ',' << e.t_min << ',' << e.cell << ',' << e.found << ',' << e.cum_found << ',' << r.total_target
         << ',' << e.cum_found / r.total_target << '\n';
  });
  // The summary last: the merge takes a job as done when its summary exists.
  sarrt_host::write_stream_atomic(dir + "/job_" + std::to_string(idx) + ".summary", [&](std::ostream& sm) {
    sm << tag << ',' << r.total_target << ',' << r.t_half << ',' << r.t_end << ',' << r.decisions.size() << ','
       << (r.decisions.empty() ? 0.0 : 1000.0 * r.decide_s / r.decisions.size()) << ',' << wall << '\n';
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sar-experiment: replicates x strategies x scenarios (the paper's Table 2 / Figure 3)"};
  std::string scen = "A,B,C,D", strat = "lawnmower,greedy,mcts,mctsjump,oracle", out = "out/experiment";
  std::string scen_dir = std::string(SARRT_HIL_SOURCE_DIR) + "/hil/scenarios", node = default_node_path();
  int jobs = 2, replicates = 0, max_replicates = 0, first_replicate = 0;
  bool reduced = false, link = false, quiet = false;
  RunConfig rc;
  rc.stop_fraction = 0.5;
  rc.t_max_min = 3000;
  app.add_option("--scenarios", scen, "comma list of scenario names (files <scenario-dir>/<name>.toml)");
  app.add_option("--scenario-dir", scen_dir, "directory of the scenario files");
  app.add_option("--strategies", strat, "comma list: lawnmower, greedy, mcts, mctsjump, oracle");
  app.add_option("--replicates", replicates, "replicates per scenario (0: the scenario file's, 30 for A, 15 B-D)");
  app.add_option("--max-replicates", max_replicates,
                 "cap the replicates per scenario (e.g. 20: A 20 of its 30, B-D their 15; 0: no cap)");
  app.add_option("--first-replicate", first_replicate,
                 "skip the replicates below this index (the rest of a protocol in a second part: a run depends "
                 "only on the scenario's position in --scenarios, the replicate and the strategy)");
  app.add_option("--plan-iters", rc.plan_iters, "planner budget: MCTS iterations (plans) per decision");
  app.add_option("--update-iters", rc.update_iters, "update budget: factorizations per part per update");
  app.add_option("--stop-fraction", rc.stop_fraction, "stop a run when this fraction of the targets is found");
  app.add_option("--t-max", rc.t_max_min, "stop a run at this mission time (minutes)");
  app.add_option("-j,--jobs", jobs, "worker processes");
  app.add_flag("--reduced", reduced, "CI size: 1 replicate, 2000 plans, 3 factorizations, stop at 0.5, t-max 150 min");
  app.add_flag("--link", link, "run every runtime in its own sar-node process through the MAVLink link");
  app.add_option("--node", node, "sar-node executable");
  app.add_flag("-q,--quiet", quiet, "no progress bar");
  app.add_option("--out", out, "output directory");
  CLI11_PARSE(app, argc, argv);
  if (reduced) {
    replicates = 1;
    rc.plan_iters = 2000;
    rc.update_iters = 3;
    rc.stop_fraction = 0.5;
    rc.t_max_min = 150;
  }
  try {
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
            run_job(list[static_cast<size_t>(i)], setups, rc, link, node, parts, i);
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
    size_t done = 0;
    char b;
    while (read(prog[0], &b, 1) == 1) {
      ++done;
      if (!quiet) {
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
    if (!quiet) std::fprintf(stderr, "\n");
    size_t missing = 0;
    sarrt_host::write_stream_atomic(out + "/runs.csv", [&](std::ostream& runs) {
      sarrt_host::write_stream_atomic(out + "/summary.csv", [&](std::ostream& sum) {
        runs << "scenario,replicate,strategy,t_min,cell,found,cum_found,total,proportion\n";
        sum << "scenario,replicate,strategy,total,t_half,t_end,decisions,decide_ms_mean,wall_s\n";
        for (size_t i = 0; i < list.size(); ++i) {
          std::ifstream e(parts + "/job_" + std::to_string(i) + ".events"),
              s(parts + "/job_" + std::to_string(i) + ".summary");
          if (!s) {
            ++missing;
            continue;
          }
          // (<< of an empty streambuf sets failbit: a job with no find has an empty events file)
          if (e.peek() != std::ifstream::traits_type::eof()) runs << e.rdbuf();
          sum << s.rdbuf();
        }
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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sar-experiment: error: %s\n", sarrt_host::failure_message(e, argc, argv).c_str());
    return 1;
  }
  return 0;
}
