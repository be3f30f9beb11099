// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-replay PACK [steps] [update_iterations] [plan_iterations]
// Mission replay (targets/common/replay.hpp) on Linux: the decision log on
// stdout, then the corrected replay's (replay_run_corrected); exit 0 if
// every step of both ran. Defaults: the CI budgets.
#include <cstdio>
#include <cstdlib>

#include "linux_io.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sar-replay PACK [steps] [update_iterations] [plan_iterations]\n");
    return 2;
  }
  const auto pack = sarrt_host_targets::read_pack(argv[1]);
  const sarrt_targets::ReplayObs* obs = nullptr;
  std::int32_t count = 0;
  sarrt_host_targets::pick_obs(sarrt_host_targets::pack_cells(pack), &obs, &count);
  sarrt_targets::ReplayConfig cfg{pack.data(), pack.len, obs, sarrt_targets::kCiSteps,
                                  sarrt_targets::kCiUpdateIterations, sarrt_targets::kCiPlanIterations, 1};
  if (argc > 2) cfg.n_steps = std::atoi(argv[2]);
  if (argc > 3) cfg.update_iterations = std::atoll(argv[3]);
  if (argc > 4) cfg.plan_iterations = std::atoll(argv[4]);
  if (cfg.n_steps > count) cfg.n_steps = count;
  auto ws = std::make_unique<sarrt::Workspace>();
  const sarrt_targets::ReplaySink print = [](void*, const char* line) { std::printf("%s\n", line); };
  const auto r = sarrt_targets::replay_run(*ws, cfg, print, nullptr, nullptr);
  if (r.status != sarrt::Status::kOk) return 1;
  // Then with the corrections on (replay.hpp replay_run_corrected).
  const auto rc = sarrt_targets::replay_run_corrected(*ws, cfg, print, nullptr);
  return rc.status == sarrt::Status::kOk ? 0 : 1;
}
