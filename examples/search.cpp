// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// examples/search.cpp: the search loop from C++17 through rt.hpp.
//
//   search_cpp PACK [DECISIONS]
//
// The same program as examples/search.c (same stand-in sensor, budgets and
// output lines: each decision and its whole plan), against the C++ API.
// Build from the installed package with CMake (examples/CMakeLists.txt):
//   find_package(sarrt 0.2 REQUIRED)
//   target_link_libraries(search_cpp PRIVATE sarrt::rt)
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include "sarrt/rt.hpp"
#include "sarrt/version.h"

namespace {

// The whole runtime state (sizeof is the RAM footprint): static, not on the stack.
sarrt::Workspace ws;

// Reads a whole file into 8-byte aligned storage (the pack is read in place).
bool read_pack(const char* path, std::vector<std::uint64_t>* words, std::size_t* len) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  const std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  words->assign(bytes.size() / 8 + 1, 0);
  std::copy(bytes.begin(), bytes.end(), reinterpret_cast<char*>(words->data()));
  *len = bytes.size();
  return !bytes.empty();
}

// Stand-in sensor (as in search.c): persons detected, and injured among them.
sarrt::Observation sense(std::int32_t cell) {
  const double detected = static_cast<double>((cell * 7) % 4);
  const double injured = (detected > 0.0 && cell % 3 == 0) ? 1.0 : 0.0;
  return sarrt::Observation{cell, detected, injured, 1.0};
}

char kind_letter(sarrt::ActionKind k) {
  return k == sarrt::ActionKind::kExplore ? 'E' : k == sarrt::ActionKind::kFlyThrough ? 'F' : 'J';
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: search_cpp PACK [DECISIONS]\n");
    return 2;
  }
  const int decisions = argc > 2 ? std::atoi(argv[2]) : 8;
  std::vector<std::uint64_t> pack;
  std::size_t pack_len = 0;
  if (!read_pack(argv[1], &pack, &pack_len)) {
    std::fprintf(stderr, "search_cpp: cannot read %s\n", argv[1]);
    return 2;
  }
  std::printf("sarrt %s\n", SARRT_VERSION_STRING);

  sarrt::Status s = sarrt::init(ws, pack.data(), pack_len, sarrt::default_options());  // MCTSJump, horizon 20, seed 1
  if (s != sarrt::Status::kOk) {
    std::fprintf(stderr, "init: %s\n", sarrt::status_name(s));  // the pack was refused: nothing changed
    return 1;
  }
  const sarrt::Geometry geo = sarrt::geometry(ws);
  int k = 0;
  for (; k < decisions; ++k) {
    sarrt::Plan plan;
    s = sarrt::plan(ws, sarrt::Budget{2000, 0}, nullptr, &plan);  // 2000 planner iterations, no clock
    if (s != sarrt::Status::kOk) break;                          // kNoUnexplored: all searched
    const std::int32_t cell = plan.action.cell;
    std::printf("decision %d: %c cell %d (i %d, j %d), expected cost %.6g person-min\n  plan:", k,
                kind_letter(plan.action.kind), static_cast<int>(cell), static_cast<int>(cell % geo.nx),
                static_cast<int>(cell / geo.nx), plan.expected_cost);
    for (std::int32_t t = 0; t < plan.length; ++t)
      std::printf(" %c%d", kind_letter(plan.steps[t].kind), static_cast<int>(plan.steps[t].cell));
    std::printf("\n");
    // ... fly to plan.action.cell (your autopilot) ...
    if (plan.action.kind == sarrt::ActionKind::kFlyThrough) {
      if ((s = sarrt::move_to(ws, cell)) != sarrt::Status::kOk) break;
      continue;
    }
    if ((s = sarrt::observe(ws, sense(cell))) != sarrt::Status::kOk) break;  // refused: nothing changed
    sarrt::UpdateReport report;
    s = sarrt::update(ws, sarrt::Budget{12, 0}, nullptr, &report);  // Laplace + EB, <= 12 factorizations per part
    if (s != sarrt::Status::kOk) break;
    if (report.outcome == sarrt::Outcome::kFailedKeptLast) std::printf("  update failed: kept the last posterior\n");
  }
  if (s != sarrt::Status::kOk && s != sarrt::Status::kNoUnexplored) {
    std::fprintf(stderr, "search_cpp: %s\n", sarrt::status_name(s));
    return 1;
  }
  std::printf("%d decisions, %d cells, %.6g persons expected in the rest\n", k, static_cast<int>(sarrt::num_cells(ws)),
              sarrt::remaining_expected(ws));
  return 0;
}
