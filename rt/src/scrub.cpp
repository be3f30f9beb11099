// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Pack scrubbing and the per-call guard (sarrt/scrub.hpp).
#include <cstring>

#include "sarrt/pack.hpp"
#include "sarrt/rt.hpp"
#include "scrub_internal.hpp"
#include "workspace_internal.hpp"

namespace sarrt {

namespace {
constexpr std::uint32_t kCrcStart = 24;  // the header's CRC covers [24, total)

// The guard sums of what plan() reads from the pack.
void plan_sum(const ScrubState& st, std::uint64_t out[2]) noexcept {
  out[0] = out[1] = 0;
  pack_guard_sum(st.plan_mission, sizeof(MissionInfo), out);
  pack_guard_sum(st.plan_explore, sizeof(double) * st.plan_cells, out);
}

bool same(const std::uint64_t a[2], const std::uint64_t b[2]) noexcept { return a[0] == b[0] && a[1] == b[1]; }
}  // namespace

void pack_guard_sum(const void* data, std::size_t len, std::uint64_t out[2]) noexcept {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint64_t a = out[0], b = out[1];
  const std::size_t words = len / 8;
  for (std::size_t k = 0; k < words; ++k) {
    std::uint64_t w;
    std::memcpy(&w, p + 8 * k, 8);
    a += w;
    b += a;
  }
  if (len % 8 != 0) {
    std::uint64_t w = 0;
    std::memcpy(&w, p + 8 * words, len % 8);
    a += w;
    b += a;
  }
  out[0] = a;
  out[1] = b;
}

void scrub_arm(ScrubState& st, const void* pack, const PackView& view, const std::uint64_t guard[2]) noexcept {
  ScrubState s{};
  s.base = static_cast<const std::uint8_t*>(pack);
  PackHeader h;
  std::memcpy(&h, s.base, sizeof h);
  s.total = h.total_bytes;
  s.crc_expected = h.crc32;
  s.head_crc = crc32(s.base, kCrcStart);
  s.cursor = kCrcStart;
  s.crc_running = 0;
  s.passes = 0;
  s.guard[0] = guard[0];
  s.guard[1] = guard[1];
  s.plan_mission = view.mission;
  s.plan_explore = view.explore_time;
  s.plan_cells = static_cast<std::uint32_t>(view.n_cells);
  plan_sum(s, s.plan_guard);
  // The pack as validated (guard taken before validation) is the pack now:
  // else it changed during init, and the plan guard was taken on changed bytes.
  std::uint64_t now[2] = {0, 0};
  pack_guard_sum(s.base, s.total, now);
  s.finding = now[0] == guard[0] && now[1] == guard[1] ? ScrubFinding::kNone : ScrubFinding::kGuardMismatch;
  st = s;
}

Status scrub_guard(ScrubState& st) noexcept {
  if (scrub_marked(st)) return Status::kCorruptPack;
  std::uint64_t g[2] = {0, 0};
  pack_guard_sum(st.base, st.total, g);
  if (!same(g, st.guard)) {
    st.finding = ScrubFinding::kGuardMismatch;
    return Status::kCorruptPack;
  }
  return Status::kOk;
}

Status scrub_guard_plan(ScrubState& st) noexcept {
  if (scrub_marked(st)) return Status::kCorruptPack;
  std::uint64_t g[2];
  plan_sum(st, g);
  if (!same(g, st.plan_guard)) {
    st.finding = ScrubFinding::kGuardMismatch;
    return Status::kCorruptPack;
  }
  return Status::kOk;
}

Status verify_pack(Workspace& ws, std::size_t max_bytes, ScrubReport* report) noexcept {
  detail::WorkspaceImpl* w = detail::checked(ws);
  if (w == nullptr) return Status::kNotInitialized;
  ScrubState& st = w->scrub;
  ScrubReport rep{};
  if (!scrub_marked(st)) {
    const std::size_t left = st.total - st.cursor;
    const std::size_t n = max_bytes < left ? max_bytes : left;
    st.crc_running = crc32(st.base + st.cursor, n, st.crc_running);
    st.cursor += static_cast<std::uint32_t>(n);
    rep.bytes_checked = static_cast<std::uint32_t>(n);
    if (st.cursor == st.total) {
      rep.pass_completed = true;
      const bool ok = st.crc_running == st.crc_expected && crc32(st.base, kCrcStart) == st.head_crc;
      if (ok) ++st.passes;
      else st.finding = ScrubFinding::kCrcMismatch;
      st.cursor = kCrcStart;
      st.crc_running = 0;
    }
  }
  rep.position = st.cursor;
  rep.passes = st.passes;
  rep.finding = st.finding;
  if (report != nullptr) *report = rep;
  return scrub_marked(st) ? Status::kCorruptPack : Status::kOk;
}

}  // namespace sarrt
