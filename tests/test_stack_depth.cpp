// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Stack depth of the runtime's calls, on the host (issue 9): the first
// caller-provided-memory commit put a 166 KB LaplaceScratch on the stack,
// and only the Cortex-M7's m7_stack_fits saw it. Here every call of a
// mission (init in both forms, observe, move_to, update, plan, diagnostics,
// the C API's twins) runs on a thread of its own whose stack is a painted
// region of kRegionBytes with an inaccessible guard below it; the deepest
// byte the call wrote, measured from the thread function's own frame, must
// stay within the budget: the M7 images' 12 KiB stack (targets/cortex-m7/
// h743.ld STACK_SIZE; the deepest call, plan, takes 8,359 bytes on x86-64
// and 6,831 on aarch64 with the planner's depth caches; 6,360 were measured
// on the M7 before them, about 1.9 KB less), more in sanitizer builds
// (redzones around the locals). The
// region is much larger than the budget, so a large local is measured and
// reported, not a crash. On the committed pack rt16x12 (both parts), warm
// state along a whole mission; no CHOLMOD or GDAL, so every target runs it.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "pack_problem.hpp"
#include "sarrt/rt.hpp"
#include "sarrt/sarrt.h"

namespace {

using sarrt::Status;

// The M7 images' stack (h743.ld: STACK_SIZE = 0x3000).
constexpr std::size_t kM7StackBytes = 12u * 1024u;
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr std::size_t kBudget = 2u * kM7StackBytes;  // redzones around every local (asan preset: 8,280 bytes)
#else
constexpr std::size_t kBudget = kM7StackBytes;  // x86-64 release 8,359 bytes, aarch64 6,831 (plan)
#endif
constexpr std::size_t kRegionBytes = 1024u * 1024u;  // the thread's stack: room to measure a large frame
constexpr std::size_t kGuardBytes = 64u * 1024u;     // PROT_NONE below it
constexpr unsigned char kPaint = 0xA5;

template <class F>
struct Job {
  F* fn;
  std::uintptr_t entry_sp;
};

template <class F>
void* run_job(void* arg) {
  auto* job = static_cast<Job<F>*>(arg);
  volatile unsigned char here = 0;  // the thread function's frame: depth is measured from it
  job->entry_sp = reinterpret_cast<std::uintptr_t>(&here);
  (*job->fn)();
  return nullptr;
}

// Runs fn() on a fresh thread whose stack is a painted region and returns
// the bytes of stack that fn used below the thread function's frame.
template <class F>
std::size_t stack_used(F fn) {
  const std::size_t total = kGuardBytes + kRegionBytes;
  void* map = mmap(nullptr, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (map == MAP_FAILED) {
    ADD_FAILURE() << "mmap failed";
    return 0;
  }
  auto* base = static_cast<unsigned char*>(map);
  EXPECT_EQ(mprotect(base, kGuardBytes, PROT_NONE), 0);
  unsigned char* stack = base + kGuardBytes;
  std::memset(stack, kPaint, kRegionBytes);
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  EXPECT_EQ(pthread_attr_setstack(&attr, stack, kRegionBytes), 0);
  Job<F> job{&fn, 0};
  pthread_t t;
  const int rc = pthread_create(&t, &attr, &run_job<F>, &job);
  EXPECT_EQ(rc, 0);
  if (rc == 0) pthread_join(t, nullptr);
  pthread_attr_destroy(&attr);
  std::size_t lowest = 0;  // first byte from the bottom that is no longer paint
  while (lowest < kRegionBytes && stack[lowest] == kPaint) ++lowest;
  const std::uintptr_t deepest = reinterpret_cast<std::uintptr_t>(stack + lowest);
  const std::size_t used = job.entry_sp > deepest ? static_cast<std::size_t>(job.entry_sp - deepest) : 0u;
  munmap(map, total);
  return used;
}

struct Deepest {
  std::size_t bytes = 0;
  std::string call;
  void note(const char* call_name, std::size_t b) {
    if (b > bytes) {
      bytes = b;
      call = call_name;
    }
    EXPECT_LE(b, kBudget) << call_name << " used " << b << " bytes of stack, budget " << kBudget;
  }
};

// The pieces of a mission's Memory on the heap, sized by memory_requirements.
struct HeapMemory {
  std::vector<std::unique_ptr<std::uint64_t[]>> blocks;
  sarrt::Memory mem{};
  explicit HeapMemory(const sarrt::PieceSize (&p)[sarrt::kNumPieces]) {
    for (std::int32_t k = 0; k < sarrt::kNumPieces; ++k) {
      const std::size_t words = (p[k].bytes + 7u) / 8u;
      blocks.emplace_back(words != 0 ? new std::uint64_t[words] : nullptr);
      mem.piece[k] = sarrt::Region{blocks.back().get(), p[k].bytes};
    }
  }
};

sarrt::Observation sense(std::int32_t cell) {
  const double n = static_cast<double>((cell * 7 + 3) % 5);
  return sarrt::Observation{cell, n, (n > 0.0 && cell % 3 == 0) ? 1.0 : 0.0, cell % 4 == 1 ? 0.5 : 1.0};
}

// A mission on `ws`, every call measured: plan, then move_to or observe +
// update, 24 decisions, with the C API's twins on every fourth.
void fly(sarrt::Workspace& ws, Deepest& d) {
  for (int k = 0; k < 24; ++k) {
    sarrt::Plan plan{};
    Status s = Status::kOk;
    d.note("plan", stack_used([&] { s = sarrt::plan(ws, sarrt::Budget{1500, 0}, nullptr, &plan); }));
    if (s == Status::kNoUnexplored) return;
    ASSERT_EQ(s, Status::kOk);
    const std::int32_t cell = plan.action.cell;
    if (plan.action.kind == sarrt::ActionKind::kFlyThrough) {
      d.note("move_to", stack_used([&] { s = sarrt::move_to(ws, cell); }));
      ASSERT_EQ(s, Status::kOk);
      continue;
    }
    d.note("observe", stack_used([&] { s = sarrt::observe(ws, sense(cell)); }));
    ASSERT_EQ(s, Status::kOk);
    sarrt::UpdateReport rep{};
    if (k % 4 == 3) {
      int cs = 0;
      sarrt_update_report crep{};
      d.note("sarrt_update", stack_used([&] { cs = sarrt_update(&ws, 1 + k % 4, 0, nullptr, nullptr, &crep); }));
      ASSERT_EQ(cs, SARRT_OK);
      sarrt_plan_result cp{};
      d.note("sarrt_plan_steps", stack_used([&] { cs = sarrt_plan_steps(&ws, 500, 0, nullptr, nullptr, &cp); }));
      ASSERT_EQ(cs, SARRT_OK);
    } else {
      d.note("update", stack_used([&] { s = sarrt::update(ws, sarrt::Budget{1 + k % 4, 0}, nullptr, &rep); }));
      ASSERT_EQ(s, Status::kOk);
    }
    sarrt::Diagnostics diag{};
    d.note("diagnostics", stack_used([&] { diag = sarrt::diagnostics(ws); }));
    ASSERT_EQ(diag.n_pending, 0);
  }
}

TEST(StackDepth, EveryCallOfAMissionFitsTheM7Stack) {
  const auto& pack = sarrt_test::committed_pack("rt16x12");
  ASSERT_GT(pack.size, 0u);
  Deepest d;

  // init(const Memory&) with the pieces this pack needs, then the mission.
  sarrt::PieceSize p[sarrt::kNumPieces];
  ASSERT_EQ(sarrt::memory_requirements(pack.data(), pack.size, p), Status::kOk);
  HeapMemory hm(p);
  sarrt::Workspace* ws = nullptr;
  Status s = Status::kOk;
  d.note("init(Memory)", stack_used([&] { s = sarrt::init(hm.mem, pack.data(), pack.size, sarrt::default_options(), &ws); }));
  ASSERT_EQ(s, Status::kOk);
  ASSERT_NE(ws, nullptr);
  fly(*ws, d);

  // The one-Workspace init and the C API's init (the Workspace is large: heap).
  auto whole = std::make_unique<sarrt::Workspace>();
  d.note("init(Workspace)", stack_used([&] { s = sarrt::init(*whole, pack.data(), pack.size, sarrt::default_options()); }));
  ASSERT_EQ(s, Status::kOk);
  int cs = 0;
  d.note("sarrt_init", stack_used([&] { cs = sarrt_init(whole.get(), sizeof(sarrt::Workspace), pack.data(), pack.size, nullptr); }));
  ASSERT_EQ(cs, SARRT_OK);
  fly(*whole, d);
  std::printf("deepest call: %s, %zu bytes of stack (budget %zu)\n", d.call.c_str(), d.bytes, kBudget);
  EXPECT_GT(d.bytes, 256u) << "the measurement saw no stack use at all";
}

}  // namespace
