// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bench_scrub PACK [STEPS]: a mission on PACK (observe the planned cell,
// update, plan with 1,000 MCTS iterations, one scrub slice of 4 KiB), for
// tools/scrub_cost, which runs it under callgrind and compares the
// instructions of the guard (scrub_guard) with those of update() and
// plan() in the same run. Not a Google Benchmark: the counts come from
// callgrind, and wall time on a loaded machine would mean nothing.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "pack_file.hpp"

#include "sarrt/rt.hpp"
#include "sarrt/scrub.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_scrub PACK [STEPS]\n");
    return 2;
  }
  const int steps = argc > 2 ? std::atoi(argv[2]) : 20;
  std::vector<std::uint64_t> buf;
  const std::size_t len = read_pack_file(argv[1], buf);
  if (len == 0) return 1;
  auto ws = std::make_unique<sarrt::Workspace>();
  sarrt::Status s = sarrt::init(*ws, buf.data(), len, sarrt::default_options());
  if (s != sarrt::Status::kOk) {
    std::fprintf(stderr, "init: %s\n", sarrt::status_name(s));
    return 1;
  }
  sarrt::Plan plan{};
  int updates = 0, plans = 0;
  for (int k = 0; k < steps; ++k) {
    s = sarrt::plan(*ws, sarrt::Budget{1000, 0}, nullptr, &plan);
    if (s != sarrt::Status::kOk) break;
    ++plans;
    const std::int32_t c = plan.action.cell;
    if (plan.action.kind != sarrt::ActionKind::kFlyThrough && !sarrt::explored(*ws, c))
      s = sarrt::observe(*ws, {c, static_cast<double>(k % 3), 0, 1.0});
    else
      s = sarrt::move_to(*ws, c);
    if (s != sarrt::Status::kOk) break;
    if (sarrt::update(*ws, sarrt::Budget{20, 0}, nullptr, nullptr) != sarrt::Status::kOk) break;
    ++updates;
    sarrt::ScrubReport sr{};
    if (sarrt::verify_pack(*ws, 4096, &sr) != sarrt::Status::kOk) return 1;
  }
  std::printf("pack_bytes %zu updates %d plans %d\n", len, updates, plans);
  return updates == steps && plans == steps ? 0 : 1;
}
