// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-bench-replay PACK [steps] [update_iterations] [plan_iterations]
// Times update() and plan() of every step of a mission replay (thread CPU
// time, so a shared machine or QEMU's other threads count less) and prints
// median and maximum of each, in ms.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "linux_io.hpp"

namespace {
struct Timer {
  std::vector<double> t[2];
  timespec start{};
};
double ms(const timespec& a, const timespec& b) {
  return (static_cast<double>(b.tv_sec - a.tv_sec) * 1e9 + static_cast<double>(b.tv_nsec - a.tv_nsec)) * 1e-6;
}
void report(const char* name, std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const double med = v.empty() ? 0.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
  std::printf("%-6s n %zu median %.3f ms max %.3f ms\n", name, v.size(), med, v.empty() ? 0.0 : v.back());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: sar-bench-replay PACK [steps] [update_iterations] [plan_iterations]\n");
    return 2;
  }
  const auto pack = sarrt_host_targets::read_pack(argv[1]);
  const sarrt_targets::ReplayObs* obs = nullptr;
  std::int32_t count = 0;
  sarrt_host_targets::pick_obs(sarrt_host_targets::pack_cells(pack), &obs, &count);
  sarrt_targets::ReplayConfig cfg{pack.data(), pack.len, obs, count,
                                  sarrt_targets::kFullUpdateIterations, sarrt_targets::kFullPlanIterations, 1};
  if (argc > 2) cfg.n_steps = std::min(count, std::atoi(argv[2]));
  if (argc > 3) cfg.update_iterations = std::atoll(argv[3]);
  if (argc > 4) cfg.plan_iterations = std::atoll(argv[4]);
  Timer tm;
  sarrt_targets::ReplayHooks hooks{
      [](void* c, std::int32_t, std::int32_t) { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &static_cast<Timer*>(c)->start); },
      [](void* c, std::int32_t, std::int32_t phase) {
        auto* t = static_cast<Timer*>(c);
        timespec now{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
        t->t[phase].push_back(ms(t->start, now));
      },
      &tm};
  auto ws = std::make_unique<sarrt::Workspace>();
  const auto r = sarrt_targets::replay_run(*ws, cfg, [](void*, const char*) {}, nullptr, &hooks);
  std::printf("replay: %d steps, update_iterations %lld, plan_iterations %lld, checksum %016llx\n", r.steps_done,
              static_cast<long long>(cfg.update_iterations), static_cast<long long>(cfg.plan_iterations),
              static_cast<unsigned long long>(r.checksum));
  report("update", tm.t[0]);
  report("plan", tm.t[1]);
  if (!tm.t[1].empty()) {
    std::vector<double> v = tm.t[1];
    std::sort(v.begin(), v.end());
    std::printf("plan   %.3f us per iteration (median)\n", v[v.size() / 2] * 1e3 / static_cast<double>(cfg.plan_iterations));
  }
  return r.status == sarrt::Status::kOk ? 0 : 1;
}
