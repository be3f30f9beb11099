// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// fuzz_pack_common.hpp: the body shared by the pack fuzz targets.
//
// fuzz_pack_one(data, size, fix_crc): copies the input into an 8-byte
// aligned buffer (packs are read in place), optionally rewrites total_bytes
// and the CRC-32 so that mutations get past the checksum and reach the
// structural checks, runs sarrt::validate_pack and, if the pack validates,
// sarrt::init on a static Workspace followed by a few observe / move_to /
// update / plan calls with tiny budgets. Any crash, hang, sanitizer report
// or broken contract (abort) is a bug in rt. Host test code.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "fuzz_check.hpp"
#include "sarrt/rt.hpp"

namespace sarrt_fuzz {

inline constexpr std::size_t kMaxInput = std::size_t{4} << 20;  // larger inputs are skipped

// A contract of rt.hpp that does not hold: make the fuzzer report it.
#define SARRT_FUZZ_CHECK(cond) SARRT_FUZZ_REQUIRE("fuzz_pack", "contract", cond)

/// How far the last input got: 0 refused by validate_pack, 1 validated,
/// 2 init succeeded, 3 every call after init ran (for the replay driver).
inline int g_last_depth = 0;

// plan() returns a valid action with kOk; kNoUnexplored only when every
// cell is explored. (Found by this target and fixed in e965054: a validated
// pack with a covariate of 1e246 gave an infinite Var(eta), UB in
// expected_logistic and a non-finite belief that plan() refused; see
// tests/fuzz/repro/.)
inline void check_plan(const sarrt::Workspace& ws, sarrt::Status ps, const sarrt::Plan& plan, std::int32_t N,
                       const sarrt::Options& opt) {
  if (ps == sarrt::Status::kOk) {
    SARRT_FUZZ_CHECK(plan.action.cell >= 0 && plan.action.cell < N);
    SARRT_FUZZ_CHECK(plan.length >= 1 && plan.length <= sarrt::kMaxHorizon);
    return;
  }
  bool all_explored = true;
  for (std::int32_t c = 0; c < N; ++c)
    if (!sarrt::explored(ws, c)) all_explored = false;
  if (ps == sarrt::Status::kNoUnexplored && all_explored) return;
  std::fprintf(stderr, "fuzz_pack: plan: %s (N = %d, strategy %d)\n", sarrt::status_name(ps), N,
               static_cast<int>(opt.strategy));
  SARRT_FUZZ_CHECK(false);
}

inline int fuzz_pack_one(const std::uint8_t* data, std::size_t size, bool fix_crc) {
  g_last_depth = 0;
  alignas(8) static std::uint8_t buf[kMaxInput];
  static sarrt::Workspace ws;
  static sarrt::PackScratch scratch;
  if (size > kMaxInput) return 0;
  if (size > 0) std::memcpy(buf, data, size);
  if (fix_crc && size >= sizeof(sarrt::PackHeader)) {
    sarrt::PackHeader h;
    std::memcpy(&h, buf, sizeof h);
    h.total_bytes = static_cast<std::uint32_t>(size);
    std::memcpy(buf, &h, sizeof h);
    h.crc32 = sarrt::crc32(buf + 24, size - 24);
    std::memcpy(buf, &h, sizeof h);
  }
  sarrt::PackView view{};
  const sarrt::Status vs = sarrt::validate_pack(buf, size, scratch, &view);
  if (vs != sarrt::Status::kOk) return 0;
  SARRT_FUZZ_CHECK(view.n_cells >= 1 && view.n_cells <= sarrt::kMaxCells);
  g_last_depth = 1;

  sarrt::Options opt = sarrt::default_options();
  opt.strategy = static_cast<sarrt::Strategy>(buf[20] % 4u);  // a CRC byte: varies with the input
  opt.planner.horizon = 1 + buf[21] % static_cast<std::uint8_t>(sarrt::kMaxHorizon);
  opt.max_eb_steps = 1;
  // rt.hpp: a pack that passes validate_pack always initializes.
  const sarrt::Status is = sarrt::init(ws, buf, size, opt);
  if (is != sarrt::Status::kOk) std::fprintf(stderr, "fuzz_pack: init: %s\n", sarrt::status_name(is));
  SARRT_FUZZ_CHECK(is == sarrt::Status::kOk);
  g_last_depth = 2;
  const std::int32_t N = view.n_cells;
  const std::int32_t start = static_cast<std::int32_t>(view.mission->start_cell);
  const sarrt::Budget up{3, 0}, pl{16, 0};
  sarrt::UpdateReport rep{};
  static sarrt::Plan plan;

  // Refused observations change nothing.
  SARRT_FUZZ_CHECK(sarrt::observe(ws, {N, 1, 0, 1.0}) == sarrt::Status::kOutOfRange);
  SARRT_FUZZ_CHECK(sarrt::observe(ws, {start, 1, 2, 1.0}) == sarrt::Status::kInvalidArgument);
  SARRT_FUZZ_CHECK(sarrt::observe(ws, {start, 2, 1, 1.0}) == sarrt::Status::kOk);
  SARRT_FUZZ_CHECK(sarrt::update(ws, up, nullptr, &rep) == sarrt::Status::kOk);
  sarrt::Status ps = sarrt::plan(ws, pl, nullptr, &plan);
  check_plan(ws, ps, plan, N, opt);
  const std::int32_t other = N - 1 - start;
  if (other != start && other >= 0) {
    SARRT_FUZZ_CHECK(sarrt::move_to(ws, other) == sarrt::Status::kOk);
    SARRT_FUZZ_CHECK(sarrt::observe(ws, {other, 0, 0, 0.5}) == sarrt::Status::kOk);
    SARRT_FUZZ_CHECK(sarrt::update(ws, up, nullptr, &rep) == sarrt::Status::kOk);
    ps = sarrt::plan(ws, pl, nullptr, &plan);
    check_plan(ws, ps, plan, N, opt);
  }
  const sarrt::Diagnostics d = sarrt::diagnostics(ws);
  SARRT_FUZZ_CHECK(d.initialized && d.n_cells == N);
  g_last_depth = 3;
  return 0;
}

}  // namespace sarrt_fuzz

/// For replay_main.cpp: depth reached by the last input (see g_last_depth).
/// (Not inline: this header is included by exactly one translation unit per binary.)
extern "C" int sarrt_fuzz_last_depth() { return sarrt_fuzz::g_last_depth; }
