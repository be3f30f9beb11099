// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The driver of tools/posterior_draw_cost and tools/knowledge_gradient_cost:
// 40 rounds of observe / update / plan on a pack, with
// Options::posterior_draw_hold = H (docs/planner.md section 8) and
// Options::knowledge_gradient = K (section 9; default 0).
//   posterior_draw_cost PACK g|m H [K]   (g: greedy, m: MCTSJump at 2,000 plans)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>
#include "sarrt/rt.hpp"
#include "sarrt/posterior_draw.hpp"
extern "C" void __attribute__((noinline)) region_plan(sarrt::Workspace& ws) {
  sarrt::Plan p{};
  if (sarrt::plan(ws, sarrt::Budget{2000, 0}, nullptr, &p) != sarrt::Status::kOk) std::puts("plan failed");
}
extern "C" void __attribute__((noinline)) region_update(sarrt::Workspace& ws) {
  sarrt::UpdateReport r{};
  if (sarrt::update(ws, sarrt::Budget{5, 0}, nullptr, &r) != sarrt::Status::kOk) std::puts("update failed");
}
int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr, "usage: posterior_draw_cost PACK g|m H [K]\n");
    return 2;
  }
  std::ifstream f(argv[1], std::ios::binary);
  std::vector<char> raw((std::istreambuf_iterator<char>(f)), {});
  std::vector<std::uint64_t> pk((raw.size() + 7) / 8);
  std::memcpy(pk.data(), raw.data(), raw.size());
  sarrt::Options o = sarrt::default_options();
  o.strategy = argv[2][0] == 'g' ? sarrt::Strategy::kGreedy : sarrt::Strategy::kMctsJump;
  o.posterior_draw_hold = std::atoi(argv[3]);
  o.knowledge_gradient = argc == 5 ? std::atoi(argv[4]) : 0;
  auto ws = std::make_unique<sarrt::Workspace>();
  if (sarrt::init(*ws, pk.data(), raw.size(), o) != sarrt::Status::kOk) return 1;
  const int N = sarrt::num_cells(*ws);
  for (int k = 0; k < 40; ++k) {
    const int c = (k * 37 + 11) % N;
    if (sarrt::explored(*ws, c)) continue;
    (void)sarrt::observe(*ws, sarrt::Observation{c, double(k % 3), k % 3 == 2 ? 1.0 : 0.0, 1.0});
    region_update(*ws);
    region_plan(*ws);
  }
  std::printf("N %d\n", N);
}
