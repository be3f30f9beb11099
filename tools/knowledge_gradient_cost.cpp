// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// tools/knowledge_gradient_cost's driver: 40 rounds of observe / update / plan on a
// pack, greedy with Options::knowledge_gradient = K (docs/planner.md section 9).
//   knowledge_gradient_cost PACK K   (K: 0 greedy, 1 knowledge gradient, 2 its certainty-equivalent twin)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>
#include "sarrt/rt.hpp"
#include "sarrt/knowledge_gradient.hpp"
extern "C" void __attribute__((noinline)) region_plan(sarrt::Workspace& ws) {
  sarrt::Plan p{};
  if (sarrt::plan(ws, sarrt::Budget{2000, 0}, nullptr, &p) != sarrt::Status::kOk) std::puts("plan failed");
}
extern "C" void __attribute__((noinline)) region_update(sarrt::Workspace& ws) {
  sarrt::UpdateReport r{};
  if (sarrt::update(ws, sarrt::Budget{5, 0}, nullptr, &r) != sarrt::Status::kOk) std::puts("update failed");
}
int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: knowledge_gradient_cost PACK K\n");
    return 2;
  }
  std::ifstream f(argv[1], std::ios::binary);
  std::vector<char> raw((std::istreambuf_iterator<char>(f)), {});
  std::vector<std::uint64_t> pk((raw.size() + 7) / 8);
  std::memcpy(pk.data(), raw.data(), raw.size());
  sarrt::Options o = sarrt::default_options();
  o.strategy = sarrt::Strategy::kGreedy;
  o.knowledge_gradient = std::atoi(argv[2]);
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
