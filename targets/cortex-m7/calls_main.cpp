// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// calls_main.cpp: instructions per API call on the Cortex-M7 (QEMU
// mps2-an500, -icount shift=0: deterministic), for the worst-case table of
// targets/README.md (tools/footprint --icount-m7) and its check (CTest
// icount_bounds_m7_*). The protocol is bench/bench_calls.cpp's over the same
// observation sequence (targets/common/replay_obs.cpp):
//   for each cap k in 1..SARRT_M7_CALLS_CAPS: init, then per step observe +
//   update(Budget{k, 0});
//   then init, per step observe + update(kFullUpdateIterations) + plan(N)
//   for each N of SARRT_M7_CALLS_PLANS, the largest only on the first
//   SARRT_M7_CALLS_PLAN_STEPS steps.
// One semihosting line per call: "icount call <name> <instructions>", the
// count from the virtual timer (ticks * 40 under -icount shift=0, to within
// 40 instructions). Exit code 0 if every call returned kOk.
// The runtime's memory: the pieces on the H743 layout (h743_memory.cpp).
#include "h743_memory.hpp"
#include "replay.hpp"
#include "semihost.hpp"

extern "C" const unsigned char sarrt_pack[];
extern "C" const std::size_t sarrt_pack_len;

namespace {
sarrt::Workspace* g_ws = nullptr;  // the state piece, set by init
constexpr std::int64_t kPlans[] = {SARRT_M7_CALLS_PLANS};

struct Call {
  const char* name;
  std::int64_t arg;  // cap or iterations; < 0: none
  std::uint32_t t0;
  Call(const char* n, std::int64_t a) noexcept : name(n), arg(a), t0(m7::timer_ticks()) {}
  ~Call() {
    const std::uint32_t t = m7::timer_ticks();
    m7::Line l;
    l.str("icount call ").str(name);
    if (arg >= 0) l.i64(arg);
    l.str(" ").u64(40ull * (t - t0));
    l.emit();
  }
};

bool ok(sarrt::Status st, const char* what) noexcept {
  if (st == sarrt::Status::kOk) return true;
  m7::Line l;
  l.str("FAIL ").str(what).str(": ").str(sarrt::status_name(st));
  l.emit();
  return false;
}
}  // namespace

int main() {
  const bool paper = sarrt_pack_len > 500000;  // the 50 x 33 pack
  const sarrt_targets::ReplayObs* const obs = paper ? sarrt_targets::kReplayObsBayreuth : sarrt_targets::kReplayObsDemo;
  const std::int32_t n_obs = paper ? sarrt_targets::kReplayObsBayreuthCount : sarrt_targets::kReplayObsDemoCount;
  const std::int32_t steps = SARRT_M7_CALLS_STEPS < n_obs ? SARRT_M7_CALLS_STEPS : n_obs;
  const sarrt::Options opt = sarrt::default_options();
  bool good = true;
  auto observe = [&](std::int32_t t) {
    const sarrt_targets::ReplayObs& o = obs[t];
    const sarrt::Observation ob{o.cell, static_cast<double>(o.detected), static_cast<double>(o.injured), 1.0};
    const Call c("observe", -1);
    good = ok(sarrt::observe(*g_ws, ob), "observe") && good;
  };
  for (std::int64_t k = 1; k <= SARRT_M7_CALLS_CAPS; ++k) {
    {
      const Call c("init", -1);
      good = ok(sarrt::init(m7::h743_memory(), sarrt_pack, sarrt_pack_len, opt, &g_ws), "init") && good;
    }
    if (g_ws == nullptr) return 1;
    for (std::int32_t t = 0; t < steps; ++t) {
      observe(t);
      sarrt::UpdateReport rep{};
      const Call c("update cap=", k);
      good = ok(sarrt::update(*g_ws, sarrt::Budget{k, 0}, nullptr, &rep), "update") && good;
    }
  }
  good = ok(sarrt::init(m7::h743_memory(), sarrt_pack, sarrt_pack_len, opt, &g_ws), "init") && good;
  if (!good) return 1;
  std::int64_t n_max = 0;
  for (const std::int64_t n : kPlans) n_max = n > n_max ? n : n_max;
  constexpr std::size_t kNumPlans = sizeof(kPlans) / sizeof(kPlans[0]);
  for (std::int32_t t = 0; t < steps; ++t) {
    observe(t);
    sarrt::UpdateReport rep{};
    good = ok(sarrt::update(*g_ws, sarrt::Budget{sarrt_targets::kFullUpdateIterations, 0}, nullptr, &rep), "update") &&
           good;
    for (const std::int64_t n : kPlans) {
      if (n == n_max && kNumPlans > 1 && t >= SARRT_M7_CALLS_PLAN_STEPS) continue;
      sarrt::Plan p{};
      const Call c("plan n=", n);
      good = ok(sarrt::plan(*g_ws, sarrt::Budget{n, 0}, nullptr, &p), "plan") && good;
    }
  }
  m7::Line l;
  l.str("icount done ").str(good ? "ok" : "FAILED");
  l.emit();
  return good ? 0 : 1;
}
