// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The node's journal (see journal.hpp). Device code: no heap.
#include "journal.hpp"

#include <cstring>

#include "sarrt/pack.hpp"

namespace sarrt_hil {

namespace {
constexpr std::uint32_t kMagic = 0x31524A53u;  // "SJR1"
constexpr std::uint32_t kSession = 1, kObservation = 2;

std::uint32_t f2u(float f) noexcept {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
float u2f(std::uint32_t u) noexcept {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
}  // namespace

bool MemJournalStorage::read(std::size_t off, void* dst, std::size_t n) noexcept {
  if (off > n_ || n > n_ - off) return false;
  std::memcpy(dst, b_ + off, n);
  return true;
}
bool MemJournalStorage::append(const void* src, std::size_t n) noexcept {
  if (n > cap_ - n_) return false;
  std::memcpy(b_ + n_, src, n);
  n_ += n;
  return true;
}
bool MemJournalStorage::truncate(std::size_t n) noexcept {
  if (n < n_) n_ = n;
  return true;
}

bool Journal::write_record(std::uint32_t type, const std::uint32_t body[8]) noexcept {
  const std::uint32_t seq = static_cast<std::uint32_t>(s_.size() / kJournalRecord);
  std::uint8_t r[kJournalRecord];
  put_u32(r, 0, kMagic);
  put_u32(r, 4, seq);
  put_u32(r, 8, type);
  for (int i = 0; i < 8; ++i) put_u32(r, 12 + 4 * i, body[i]);
  put_u32(r, 44, sarrt::crc32(r, 44));
  return s_.append(r, kJournalRecord);
}

std::uint32_t Journal::recover() noexcept {
  have_session_ = false;
  n_obs_ = 0;
  dropped_ = 0;
  const std::size_t total = s_.size();
  std::size_t good = 0;
  for (std::size_t k = 0; (k + 1) * kJournalRecord <= total; ++k) {
    std::uint8_t r[kJournalRecord];
    if (!s_.read(k * kJournalRecord, r, kJournalRecord)) break;
    const std::uint32_t type = get_u32(r, 8);
    if (get_u32(r, 0) != kMagic || get_u32(r, 4) != k || get_u32(r, 44) != sarrt::crc32(r, 44)) break;
    if ((k == 0) != (type == kSession) || (type != kSession && type != kObservation)) break;
    if (k == 0) {
      session_ = SarPackBegin{get_u64(r, 12), get_u32(r, 20), get_u32(r, 24), get_u32(r, 28), get_u32(r, 32),
                              get_u8(r, 36)};
      have_session_ = true;
    } else {
      ++n_obs_;
    }
    good = (k + 1) * kJournalRecord;
  }
  dropped_ = static_cast<std::uint32_t>(total - good);
  // A tail that cannot be dropped would hide every later record behind it:
  // then nothing more is appended until a new session erases the storage.
  stuck_ = good < total && !s_.truncate(good);
  return n_obs_;
}

bool Journal::observation(std::uint32_t i, SarObservation* o) noexcept {
  if (i >= n_obs_) return false;
  std::uint8_t r[kJournalRecord];
  if (!s_.read((static_cast<std::size_t>(i) + 1) * kJournalRecord, r, kJournalRecord)) return false;
  *o = SarObservation{get_u32(r, 12), static_cast<std::int32_t>(get_u32(r, 16)), get_u32(r, 20), get_u32(r, 24),
                      u2f(get_u32(r, 28)), u2f(get_u32(r, 32)), static_cast<std::uint8_t>(get_u32(r, 36))};
  return true;
}

bool Journal::begin_session(const SarPackBegin& b) noexcept {
  if (!s_.erase()) return false;
  const std::uint32_t body[8] = {static_cast<std::uint32_t>(b.seed), static_cast<std::uint32_t>(b.seed >> 32),
                                 b.size, b.crc32, b.plan_iters, b.update_iters, b.strategy, 0};
  session_ = b;
  session_.target_system = session_.target_component = 0;
  stuck_ = false;
  have_session_ = write_record(kSession, body);
  n_obs_ = 0;
  return have_session_;
}

bool Journal::append(const SarObservation& o) noexcept {
  if (!have_session_ || stuck_) return false;
  const std::uint32_t body[8] = {o.obs_id, static_cast<std::uint32_t>(o.cell), o.detected, o.injured,
                                 f2u(o.time_min), f2u(o.explored_fraction), o.kind, 0};
  if (!write_record(kObservation, body)) return false;
  ++n_obs_;
  return true;
}

bool Journal::truncate_observations(std::uint32_t i) noexcept {
  if (i >= n_obs_) return true;
  n_obs_ = i;
  if (s_.truncate((static_cast<std::size_t>(i) + 1) * kJournalRecord)) return true;
  stuck_ = true;
  return false;
}

}  // namespace sarrt_hil
