// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// replay_main.cpp: the mission replay on the Cortex-M7 (QEMU mps2-an500):
// the decision log over semihosting (QEMU's stderr), one line per step, the
// same as sar-replay's on Linux (then the corrected replay's). Steps and
// budgets are compile-time
// (SARRT_M7_REPLAY_STEPS, _UPDATE_ITERS, _PLAN_ITERS). Exit code 0 if every
// step ran. With -icount shift=0 each step also reports the instructions of
// update and plan ("icount" lines, to stderr too but filtered by the compare).
// The runtime's memory: the pieces on the H743 layout (h743_memory.cpp).
#include "h743_memory.hpp"
#include "replay.hpp"
#include "semihost.hpp"

extern "C" const unsigned char sarrt_pack[];
extern "C" const std::size_t sarrt_pack_len;

namespace {
std::uint32_t g_t0;
}  // namespace

int main() {
  if (!m7::h743_memory_fits(sarrt_pack, sarrt_pack_len)) return 1;
  const bool paper = sarrt_pack_len > 500000;  // the 50 x 33 pack
  const sarrt_targets::ReplayConfig cfg{sarrt_pack,
                                        sarrt_pack_len,
                                        paper ? sarrt_targets::kReplayObsBayreuth : sarrt_targets::kReplayObsDemo,
                                        SARRT_M7_REPLAY_STEPS,
                                        SARRT_M7_REPLAY_UPDATE_ITERS,
                                        SARRT_M7_REPLAY_PLAN_ITERS,
                                        1};
  sarrt_targets::ReplayHooks hooks{
      [](void*, std::int32_t, std::int32_t) { g_t0 = m7::timer_ticks(); },
      [](void*, std::int32_t step, std::int32_t phase) {
        const std::uint32_t t = m7::timer_ticks();
        m7::Line l;
        l.str("icount step ").i64(step).str(phase ? " plan " : " update ").u64(40ull * (t - g_t0));
        l.emit();
      },
      nullptr};
  const sarrt_targets::ReplaySink sink = [](void*, const char* line) {
    m7::write0(line);
    m7::write0("\n");
  };
  auto r = sarrt_targets::replay_run(m7::h743_memory(), cfg, sink, nullptr, &hooks);
  // Then with the corrections on, as sar-replay does (replay.hpp).
  if (r.status == sarrt::Status::kOk) r = sarrt_targets::replay_run_corrected(m7::h743_memory(), cfg, sink, nullptr);
  m7::Line l;
  l.str("icount stack high-water ").u64(m7::stack_high_water()).str(" of ").u64(m7::stack_size()).str(" bytes");
  l.emit();
  return r.status == sarrt::Status::kOk ? 0 : 1;
}
