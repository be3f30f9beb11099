// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Pack scrubbing and the update/plan guard (sarrt/scrub.hpp): a pack changed
// after init is refused, never read by the kernels, and the last good belief
// stays readable. Packs: the committed fuzz seeds (tests/fuzz/corpus_pack).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "sarrt/rt.hpp"
#include "sarrt/sarrt.h"
#include "sarrt/scrub.hpp"

namespace {

using sarrt::Status;

// An 8-byte aligned copy of a committed pack.
struct Pack {
  std::vector<std::uint64_t> words;
  std::size_t size = 0;
  std::uint8_t* bytes() { return reinterpret_cast<std::uint8_t*>(words.data()); }
};

Pack load(const std::string& name) {
  Pack p;
  const std::string path = std::string(SARRT_SOURCE_DIR) + "/tests/fuzz/corpus_pack/" + name;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr) << path;
  if (f == nullptr) return p;
  std::vector<std::uint8_t> tmp(1 << 22);
  p.size = std::fread(tmp.data(), 1, tmp.size(), f);
  std::fclose(f);
  p.words.assign((p.size + 7) / 8, 0);
  std::memcpy(p.words.data(), tmp.data(), p.size);
  return p;
}

// Byte ranges [begin, end) of the pack by what they hold.
struct Range {
  std::size_t begin, end;
};
struct Layout {
  std::vector<Range> index;   // header, section table, structs (sizes, priors), i32/u16 sections
  std::vector<Range> values;  // f64 sections and byte strings
};

Layout layout(Pack& p) {
  Layout l;
  sarrt::PackHeader h;
  std::memcpy(&h, p.bytes(), sizeof h);
  l.index.push_back({0, sizeof h + 16u * h.n_sections});
  for (std::uint32_t k = 0; k < h.n_sections; ++k) {
    sarrt::SectionEntry e;
    std::memcpy(&e, p.bytes() + sizeof h + 16u * k, sizeof e);
    std::size_t elem = 1;
    const auto t = static_cast<sarrt::ElemType>(e.type);
    if (t == sarrt::ElemType::kI32) elem = 4;
    if (t == sarrt::ElemType::kU16) elem = 2;
    if (t == sarrt::ElemType::kF64) elem = 8;
    if (t == sarrt::ElemType::kStruct)
      elem = e.id == 1 ? sizeof(sarrt::MissionInfo) : (e.id < 18 ? sizeof(sarrt::PartInfo) : sizeof(sarrt::FixedEffect));
    const Range r{e.offset, e.offset + elem * e.count};
    if (t == sarrt::ElemType::kF64 || t == sarrt::ElemType::kBytes) l.values.push_back(r);
    else l.index.push_back(r);
  }
  return l;
}

sarrt::Options test_options() {
  sarrt::Options o = sarrt::default_options();
  o.planner.horizon = 4;
  return o;
}

const sarrt::Budget kUpdate{8, 0};
const sarrt::Budget kPlan{64, 0};

// init, then a short warm mission: observe the start cell, update, plan,
// observe the planned cell, update, plan.
void warm_start(sarrt::Workspace& ws, Pack& p) {
  ASSERT_EQ(sarrt::init(ws, p.bytes(), p.size, test_options()), Status::kOk);
  const std::int32_t start = sarrt::uav_cell(ws);
  ASSERT_EQ(sarrt::observe(ws, {start, 1, 0, 1.0}), Status::kOk);
  ASSERT_EQ(sarrt::update(ws, kUpdate, nullptr, nullptr), Status::kOk);
  sarrt::Plan plan{};
  const Status ps = sarrt::plan(ws, kPlan, nullptr, &plan);
  if (ps == Status::kNoUnexplored) return;
  ASSERT_EQ(ps, Status::kOk);
  if (plan.action.kind == sarrt::ActionKind::kExplore && !sarrt::explored(ws, plan.action.cell))
    ASSERT_EQ(sarrt::observe(ws, {plan.action.cell, 0, 0, 1.0}), Status::kOk);
  ASSERT_EQ(sarrt::update(ws, kUpdate, nullptr, nullptr), Status::kOk);
}

// What the scrub found so far (a report-only call).
sarrt::ScrubFinding finding(sarrt::Workspace& ws) {
  sarrt::ScrubReport sr{};
  (void)sarrt::verify_pack(ws, 0, &sr);
  return sr.finding;
}

bool all_finite(const double* v, std::int32_t n) {
  for (std::int32_t k = 0; k < n; ++k)
    if (!std::isfinite(v[k])) return false;
  return true;
}

// After the pack changed: update, plan, observe, move_to refuse with
// kCorruptPack, the belief and the last plan stay as they were.
void expect_refused_and_kept(sarrt::Workspace& ws, const std::vector<double>& mu_before,
                             const sarrt::PlanDiagnostics& last_plan, const std::string& what) {
  const std::int32_t N = sarrt::num_cells(ws);
  sarrt::UpdateReport rep{};
  sarrt::Plan plan{};
  EXPECT_EQ(sarrt::update(ws, kUpdate, nullptr, &rep), Status::kCorruptPack) << what;
  EXPECT_EQ(sarrt::plan(ws, kPlan, nullptr, &plan), Status::kCorruptPack) << what;
  EXPECT_EQ(sarrt::observe(ws, {N - 1, 0, 0, 1.0}), Status::kCorruptPack) << what;
  EXPECT_EQ(sarrt::move_to(ws, 0), Status::kCorruptPack) << what;
  EXPECT_EQ(std::memcmp(sarrt::belief(ws), mu_before.data(), sizeof(double) * static_cast<std::size_t>(N)), 0)
      << what;
  EXPECT_TRUE(all_finite(sarrt::belief(ws), N)) << what;
  const sarrt::PlanDiagnostics now = sarrt::diagnostics(ws).last_plan;
  EXPECT_EQ(std::memcmp(&now, &last_plan, sizeof last_plan), 0) << what;
  sarrt::ScrubReport sr{};
  EXPECT_EQ(sarrt::verify_pack(ws, 1u << 30, &sr), Status::kCorruptPack) << what;
  EXPECT_NE(sr.finding, sarrt::ScrubFinding::kNone) << what;
}

// Flips each byte of `ranges` (every `stride`-th), one at a time, after a
// warm start; returns the number of flips.
int flip_campaign(const std::string& name, bool index, std::size_t stride) {
  Pack p = load(name);
  const Layout l = layout(p);
  auto ws = std::make_unique<sarrt::Workspace>();
  int flips = 0;
  for (const Range& r : index ? l.index : l.values)
    for (std::size_t b = r.begin; b < r.end; b += stride) {
      warm_start(*ws, p);
      if (::testing::Test::HasFatalFailure()) return flips;
      const std::int32_t N = sarrt::num_cells(*ws);
      const std::vector<double> mu(sarrt::belief(*ws), sarrt::belief(*ws) + N);
      const sarrt::PlanDiagnostics last = sarrt::diagnostics(*ws).last_plan;
      const std::string what = name + " byte " + std::to_string(b);
      p.bytes()[b] ^= 0xFFu;
      {
        sarrt_test::NoAllocGuard guard;
        expect_refused_and_kept(*ws, mu, last, what);
      }
      EXPECT_EQ(finding(*ws), sarrt::ScrubFinding::kGuardMismatch);
      p.bytes()[b] ^= 0xFFu;
      ++flips;
      if (::testing::Test::HasFailure()) return flips;
    }
  return flips;
}

}  // namespace

// A clean pack along a whole mission: every pass matches, every call is
// within its byte budget, scrubbing never disturbs the mission.
TEST(Scrub, CleanPackAlongAMissionInBudgetedSteps) {
  Pack p = load("wide_demo_csv.sarpack");
  auto ws = std::make_unique<sarrt::Workspace>();
  ASSERT_EQ(sarrt::init(*ws, p.bytes(), p.size, test_options()), Status::kOk);
  sarrt::ScrubReport sr{};
  EXPECT_EQ(sarrt::verify_pack(*ws, 0, &sr), Status::kOk);
  EXPECT_EQ(sr.bytes_checked, 0u);
  EXPECT_EQ(sr.position, 24u);
  const std::size_t budget = 1000;
  std::size_t bytes = 0;
  std::uint32_t passes = 0;
  sarrt::Plan plan{};
  sarrt_test::NoAllocGuard guard;
  for (int step = 0; step < 40; ++step) {
    const Status ps = sarrt::plan(*ws, kPlan, nullptr, &plan);
    if (ps == Status::kNoUnexplored) break;
    ASSERT_EQ(ps, Status::kOk);
    const std::int32_t c = plan.action.cell;
    if (plan.action.kind == sarrt::ActionKind::kExplore && !sarrt::explored(*ws, c))
      ASSERT_EQ(sarrt::observe(*ws, {c, static_cast<double>(step % 2), 0, 1.0}), Status::kOk);
    else
      ASSERT_EQ(sarrt::move_to(*ws, c), Status::kOk);
    ASSERT_EQ(sarrt::update(*ws, kUpdate, nullptr, nullptr), Status::kOk);
    for (int k = 0; k < 3; ++k) {  // idle time: three scrub slices per decision
      ASSERT_EQ(sarrt::verify_pack(*ws, budget, &sr), Status::kOk) << "step " << step;
      ASSERT_LE(sr.bytes_checked, budget);
      bytes += sr.bytes_checked;
      if (sr.pass_completed) {
        ++passes;
        EXPECT_EQ(sr.position, 24u);
      }
      EXPECT_EQ(sr.passes, passes);
      EXPECT_EQ(sr.finding, sarrt::ScrubFinding::kNone);
    }
  }
  EXPECT_GE(passes, 2u);
  // Each pass reads [24, total) exactly once.
  EXPECT_EQ(passes, bytes / (p.size - 24));
}

// A change the guard cannot see until the next update (no update runs):
// the scrub alone finds it within two passes; then every call refuses and
// the last belief and plan stay; putting the byte back does not clear the
// mark; a new init does.
TEST(Scrub, FullPassFindsAChangeAndEveryCallRefuses) {
  Pack p = load("small_bumps.sarpack");
  const Layout l = layout(p);
  auto ws = std::make_unique<sarrt::Workspace>();
  for (const std::size_t where : {l.values.front().begin + 3, p.size - 1, std::size_t{2}, std::size_t{30}}) {
    warm_start(*ws, p);
    ASSERT_FALSE(HasFatalFailure());
    const std::int32_t N = sarrt::num_cells(*ws);
    const std::vector<double> mu(sarrt::belief(*ws), sarrt::belief(*ws) + N);
    const sarrt::PlanDiagnostics last = sarrt::diagnostics(*ws).last_plan;
    // Start a pass, then change a byte (maybe behind the cursor).
    sarrt::ScrubReport sr{};
    ASSERT_EQ(sarrt::verify_pack(*ws, p.size / 2, &sr), Status::kOk);
    p.bytes()[where] ^= 0x10u;
    const std::size_t budget = 512;
    std::size_t read = 0;
    Status s = Status::kOk;
    while ((s = sarrt::verify_pack(*ws, budget, &sr)) == Status::kOk) {
      read += sr.bytes_checked;
      ASSERT_LE(read, 2 * p.size) << "not found within two passes, byte " << where;
    }
    EXPECT_EQ(s, Status::kCorruptPack);
    EXPECT_TRUE(sr.pass_completed);
    EXPECT_EQ(sr.finding, sarrt::ScrubFinding::kCrcMismatch);
    EXPECT_EQ(finding(*ws), sarrt::ScrubFinding::kCrcMismatch);
    p.bytes()[where] ^= 0x10u;  // the mark is sticky: the pack was seen changed
    expect_refused_and_kept(*ws, mu, last, "byte " + std::to_string(where));
    EXPECT_EQ(sarrt::verify_pack(*ws, 0, &sr), Status::kCorruptPack);
    EXPECT_EQ(sarrt::init(*ws, p.bytes(), p.size, test_options()), Status::kOk);
    EXPECT_EQ(sarrt::verify_pack(*ws, 1u << 30, &sr), Status::kOk);
    EXPECT_EQ(sr.passes, 1u);
  }
}

// Every byte of the index sections (header, section table, mission and
// part structs, all i32/u16 sections), flipped one at a time after a warm
// start: no crash, the belief unchanged and finite, kCorruptPack.
TEST(Scrub, EveryIndexByteFlippedAfterInit) {
  int flips = 0;
  for (const char* name : {"tiny_persons.sarpack", "strip.sarpack", "small_bumps.sarpack"})
    flips += flip_campaign(name, true, 1);
  EXPECT_GT(flips, 5000);
  std::printf("index bytes flipped: %d\n", flips);
}

// A sample of the value sections (f64, names): every 7th byte.
TEST(Scrub, SampledValueBytesFlippedAfterInit) {
  int flips = 0;
  for (const char* name : {"strip.sarpack", "small_bumps.sarpack"}) flips += flip_campaign(name, false, 7);
  EXPECT_GT(flips, 500);
  std::printf("value bytes flipped: %d\n", flips);
}

// The values of the issue: an explore time set to NaN, a covariate to 1e308.
TEST(Scrub, NanExploreTimeAndHugeCovariateAfterInit) {
  Pack p = load("small_bumps.sarpack");
  auto ws = std::make_unique<sarrt::Workspace>();
  for (int which = 0; which < 2; ++which) {
    warm_start(*ws, p);
    ASSERT_FALSE(HasFatalFailure());
    const std::int32_t N = sarrt::num_cells(*ws);
    const std::vector<double> mu(sarrt::belief(*ws), sarrt::belief(*ws) + N);
    const sarrt::PlanDiagnostics last = sarrt::diagnostics(*ws).last_plan;
    const sarrt::PackView* view = sarrt::pack_view(*ws);
    double* target = const_cast<double*>(which == 0 ? view->explore_time + 1 : view->covariates + 2);
    const double saved = *target;
    *target = which == 0 ? std::nan("") : 1e308;
    if (which == 0) {  // plan reads the explore times: its own guard sees the change
      sarrt::Plan plan{};
      EXPECT_EQ(sarrt::plan(*ws, kPlan, nullptr, &plan), Status::kCorruptPack);
      EXPECT_EQ(finding(*ws), sarrt::ScrubFinding::kGuardMismatch);
    }
    expect_refused_and_kept(*ws, mu, last, which == 0 ? "NaN explore time" : "covariate 1e308");
    *target = saved;
  }
}

namespace {
// A clock that changes one pack byte at its flip_at-th reading: a change
// DURING an update or plan call (after the guard at its start). The clock is
// read before each factorization (update) and each planner iteration (plan).
struct FlipClock {
  std::uint8_t* byte = nullptr;
  std::uint64_t reads = 0, flip_at = 0, t = 0;
};
std::uint64_t flip_now(void* ctx) {
  auto* c = static_cast<FlipClock*>(ctx);
  if (++c->reads == c->flip_at) *c->byte ^= 0x01u;
  return c->t += 1000;
}
constexpr std::uint64_t kFarDeadline = std::uint64_t{1} << 60;  // never reached: the caps end the calls

// Warm start, then an observation of an unexplored cell (so that update has work).
void warm_with_pending(sarrt::Workspace& ws, Pack& p) {
  warm_start(ws, p);
  for (std::int32_t c = 0; c < sarrt::num_cells(ws); ++c)
    if (!sarrt::explored(ws, c)) {
      ASSERT_EQ(sarrt::observe(ws, {c, 0, 0, 1.0}), Status::kOk);
      return;
    }
}
}  // namespace

// A pack byte changed in the middle of an update or a plan call (from the
// clock callback, after the guard at the call's start): the call's result,
// computed on changed bytes, is not returned as good: kCorruptPack, the
// belief and the last plan as before the call, the workspace marked, every
// later call refused. The number of clock readings of a clean call (same
// warm state) places the change in its middle.
TEST(Scrub, ChangeDuringUpdateOrPlanIsRefusedAtTheEnd) {
  Pack p = load("small_bumps.sarpack");
  auto ws = std::make_unique<sarrt::Workspace>();
  auto clean = std::make_unique<sarrt::Workspace>();
  for (const bool in_plan : {false, true}) {
    warm_with_pending(*clean, p);
    warm_with_pending(*ws, p);
    ASSERT_FALSE(HasFatalFailure());
    const sarrt::PackView* view = sarrt::pack_view(*ws);
    // The lowest byte of a covariate (update) / of an explore time (plan): one ulp.
    auto* byte = reinterpret_cast<std::uint8_t*>(const_cast<double*>(in_plan ? view->explore_time + 1 : view->covariates + 2));
    const sarrt::Budget b{in_plan ? kPlan.max_iterations : kUpdate.max_iterations, kFarDeadline};
    FlipClock count;
    const sarrt::Clock counting{flip_now, &count};
    sarrt::Plan plan{};
    if (in_plan) ASSERT_EQ(sarrt::plan(*clean, b, &counting, &plan), Status::kOk);
    else ASSERT_EQ(sarrt::update(*clean, b, &counting, nullptr), Status::kOk);
    ASSERT_GE(count.reads, 4u) << (in_plan ? "plan" : "update");
    const std::int32_t N = sarrt::num_cells(*ws);
    const std::vector<double> mu(sarrt::belief(*ws), sarrt::belief(*ws) + N);
    const sarrt::PlanDiagnostics last = sarrt::diagnostics(*ws).last_plan;
    FlipClock flip;
    flip.byte = byte;
    flip.flip_at = count.reads / 2;
    const sarrt::Clock flipping{flip_now, &flip};
    const Status s = in_plan ? sarrt::plan(*ws, b, &flipping, &plan) : sarrt::update(*ws, b, &flipping, nullptr);
    const std::string what = in_plan ? "changed during plan" : "changed during update";
    EXPECT_GE(flip.reads, flip.flip_at) << what;  // the byte was changed inside the call
    EXPECT_EQ(s, Status::kCorruptPack) << what;
    EXPECT_EQ(finding(*ws), sarrt::ScrubFinding::kGuardMismatch) << what;
    *byte ^= 0x01u;  // put back: the mark is sticky
    expect_refused_and_kept(*ws, mu, last, what);
  }
}

// The C twin.
TEST(Scrub, CApi) {
  Pack p = load("tiny_persons.sarpack");
  std::vector<std::uint64_t> mem(sarrt_workspace_size() / 8 + 1);
  std::uint32_t passes = 99;
  EXPECT_EQ(sarrt_verify_pack(nullptr, 10, &passes), SARRT_INVALID_ARGUMENT);
  ASSERT_EQ(sarrt_init(mem.data(), mem.size() * 8, p.bytes(), p.size, nullptr), SARRT_OK);
  EXPECT_EQ(sarrt_verify_pack(mem.data(), p.size, &passes), SARRT_OK);
  EXPECT_EQ(passes, 1u);
  EXPECT_EQ(sarrt_verify_pack(mem.data(), 0, nullptr), SARRT_OK);
  const double mu0 = sarrt_belief(mem.data(), 0);
  p.bytes()[p.size - 3] ^= 1u;
  EXPECT_EQ(sarrt_verify_pack(mem.data(), p.size, &passes), SARRT_CORRUPT_PACK);
  EXPECT_EQ(passes, 1u);
  EXPECT_EQ(sarrt_update(mem.data(), 4, 0, nullptr, nullptr, nullptr), SARRT_CORRUPT_PACK);
  sarrt_action a{};
  EXPECT_EQ(sarrt_plan(mem.data(), 4, 0, nullptr, nullptr, &a), SARRT_CORRUPT_PACK);
  EXPECT_EQ(sarrt_observe(mem.data(), 0, 0, 0, 1.0), SARRT_CORRUPT_PACK);
  EXPECT_EQ(sarrt_belief(mem.data(), 0), mu0);
}

// Before init: kNotInitialized.
TEST(Scrub, NotInitialized) {
  auto ws = std::make_unique<sarrt::Workspace>();  // zeroed: not a workspace init() built
  sarrt::ScrubReport sr{};
  EXPECT_EQ(sarrt::verify_pack(*ws, 100, &sr), Status::kNotInitialized);
}

// The guard sum sees any single-word change (and a zero-padded tail).
TEST(Scrub, GuardSumSeesEveryWordAndTheTail) {
  alignas(8) std::uint8_t buf[67] = {};
  std::uint64_t g0[2] = {0, 0};
  sarrt::pack_guard_sum(buf, sizeof buf, g0);
  for (std::size_t k = 0; k < sizeof buf; ++k) {
    buf[k] = 0x80;
    std::uint64_t g1[2] = {0, 0};
    sarrt::pack_guard_sum(buf, sizeof buf, g1);
    EXPECT_NE(g0[0], g1[0]) << k;
    buf[k] = 0;
  }
}
