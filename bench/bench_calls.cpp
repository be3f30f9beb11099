// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bench_calls: instructions per call of the runtime's API over the
// cross-target replay's observation sequence (targets/common/replay_obs.cpp),
// for the worst-case table of targets/README.md (tools/footprint --icount)
// and its check (CTest icount_bounds*). Run it under tools/icount
// (callgrind): every call is one region, named
//   "init", "observe", "update cap=<k>" (k = factorizations per part),
//   "plan n=<N>" (N planner iterations).
// For each cap k: init, then for each step observe + update(k). For the
// plans: init, then for each step observe + update(20) (the replay's cap)
// + plan(N) for each N, the largest N only on the first --plan-steps steps.
// Outside valgrind the regions cost a few instructions and nothing is timed.
//
// Usage: bench_calls --pack FILE [--obs demo|bayreuth] [--steps S]
//                    [--caps K1,K2,..] [--plans N1,N2,..] [--plan-steps P]
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "icount.hpp"
#include "replay.hpp"
#include "sarrt/rt.hpp"

namespace {

[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "bench_calls: %s\n", what.c_str());
  std::exit(1);
}

std::vector<long> list_of(const std::string& s) {
  std::vector<long> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const long x = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || x <= 0) die("bad list item '" + item + "'");
    v.push_back(x);
  }
  return v;
}

void check(sarrt::Status st, const char* what) {
  if (st != sarrt::Status::kOk) die(std::string(what) + ": " + sarrt::status_name(st));
}

}  // namespace

int main(int argc, char** argv) {
  std::string pack_path, obs_name = "bayreuth";
  long steps = 40, plan_steps = 8;
  std::vector<long> caps = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, plans = {1000, 10000, 100000};
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    if (a + 1 >= argc) die("missing value after " + k);
    const std::string v = argv[++a];
    if (k == "--pack") {
      pack_path = v;
    } else if (k == "--obs") {
      obs_name = v;
    } else if (k == "--steps") {
      steps = list_of(v).at(0);
    } else if (k == "--plan-steps") {
      plan_steps = list_of(v).at(0);
    } else if (k == "--caps") {
      caps = list_of(v);
    } else if (k == "--plans") {
      plans = list_of(v);
    } else {
      die("unknown option " + k);
    }
  }
  if (pack_path.empty()) die("--pack FILE is required");
  std::ifstream in(pack_path, std::ios::binary);
  if (!in) die("cannot read " + pack_path);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::uint64_t> pack((bytes.size() + 7) / 8);  // 8-byte aligned copy
  std::memcpy(pack.data(), bytes.data(), bytes.size());
  const sarrt_targets::ReplayObs* obs = nullptr;
  long n_obs = 0;
  if (obs_name == "bayreuth") {
    obs = sarrt_targets::kReplayObsBayreuth;
    n_obs = sarrt_targets::kReplayObsBayreuthCount;
  } else if (obs_name == "demo") {
    obs = sarrt_targets::kReplayObsDemo;
    n_obs = sarrt_targets::kReplayObsDemoCount;
  } else {
    die("--obs must be demo or bayreuth");
  }
  if (steps > n_obs) steps = n_obs;

  auto ws = std::make_unique<sarrt::Workspace>();
  const sarrt::Options opt = sarrt::default_options();
  auto observe = [&](long t) {
    const sarrt_targets::ReplayObs& o = obs[t];
    const sarrt::Observation ob{o.cell, static_cast<double>(o.detected), static_cast<double>(o.injured), 1.0};
    const bench_icount::Region r("observe", 1);
    check(sarrt::observe(*ws, ob), "observe");
  };
  for (const long k : caps) {
    {
      const bench_icount::Region r("init", 1);
      check(sarrt::init(*ws, pack.data(), bytes.size(), opt), "init");
    }
    const std::string name = "update cap=" + std::to_string(k);
    for (long t = 0; t < steps; ++t) {
      observe(t);
      sarrt::UpdateReport rep{};
      const bench_icount::Region r(name, 1);
      check(sarrt::update(*ws, sarrt::Budget{k, 0}, nullptr, &rep), "update");
    }
  }
  if (!plans.empty()) {
    check(sarrt::init(*ws, pack.data(), bytes.size(), opt), "init");
    long n_max = 0;
    for (const long n : plans) n_max = n > n_max ? n : n_max;
    for (long t = 0; t < steps; ++t) {
      observe(t);
      sarrt::UpdateReport rep{};
      check(sarrt::update(*ws, sarrt::Budget{sarrt_targets::kFullUpdateIterations, 0}, nullptr, &rep), "update");
      for (const long n : plans) {
        if (n == n_max && plans.size() > 1 && t >= plan_steps) continue;
        sarrt::Plan p{};
        const bench_icount::Region r("plan n=" + std::to_string(n), 1);
        check(sarrt::plan(*ws, sarrt::Budget{n, 0}, nullptr, &p), "plan");
      }
    }
  }
  std::printf("bench_calls: %ld steps, %zu caps, %zu plan budgets done\n", steps, caps.size(), plans.size());
  return 0;
}
