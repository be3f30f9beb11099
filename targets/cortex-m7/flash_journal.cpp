// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The journal in a flash sector (see flash_journal.hpp). Device code: no heap.
#include "flash_journal.hpp"

#include <cstring>

#include "sarrt/pack.hpp"

namespace sarrt_hil {

namespace {
constexpr std::uint32_t kHeaderMagic = 0x314A4653u;  // "SFJ1"
constexpr std::uint32_t kCutMagic = 0x544A4653u;     // "SFJT"
constexpr std::uint32_t kVersion = 1;
}  // namespace

// ---- FlashSector -------------------------------------------------------------
FlashSector::Result FlashSector::erase() noexcept {
  std::memset(b_, 0xFF, n_);
  return Result::kOk;
}

bool FlashSector::erased(std::size_t off) const noexcept {
  if (off % kWord != 0 || off > n_ - kWord) return false;
  for (std::size_t i = 0; i < kWord; ++i)
    if (b_[off + i] != 0xFFu) return false;
  return true;
}

FlashSector::Result FlashSector::program(std::size_t off, const std::uint8_t* src) noexcept {
  if (off % kWord != 0) {
    ++violations_;
    return Result::kMisaligned;
  }
  if (off > n_ - kWord) {
    ++violations_;
    return Result::kOutOfRange;
  }
  if (!erased(off)) {  // programmed once already since the last erase
    ++violations_;
    return Result::kNotErased;
  }
  for (std::size_t i = 0; i < kWord; ++i) {
    if (budget_ == 0) {
      if (hook_ != nullptr) hook_();
      return Result::kPowerCut;
    }
    if (budget_ != static_cast<std::size_t>(-1)) --budget_;
    b_[off + i] = static_cast<std::uint8_t>(b_[off + i] & src[i]);  // programming only clears bits
  }
  return Result::kOk;
}

// ---- FlashJournalStorage -------------------------------------------------------
bool FlashJournalStorage::format() noexcept {
  mounted_ = false;
  if (f_.size() < kSlotsAt + kSlot || f_.erase() != FlashSector::Result::kOk) return false;
  std::uint8_t w[FlashSector::kWord];
  std::memset(w, 0xFF, sizeof w);
  put_u32(w, 0, kHeaderMagic);
  put_u32(w, 4, kVersion);
  put_u32(w, 8, static_cast<std::uint32_t>(f_.size()));
  put_u32(w, 12, static_cast<std::uint32_t>(kSlot));
  put_u32(w, 16, static_cast<std::uint32_t>(kJournalRecord));
  put_u32(w, 20, sarrt::crc32(w, 20));
  if (f_.program(0, w) != FlashSector::Result::kOk) return false;
  cut_[0] = Cut{0, 0};
  ncuts_ = entry_words_ = phys_end_ = logical_ = torn_entries_ = 0;
  mounted_ = true;
  return true;
}

bool FlashJournalStorage::slot_empty(std::uint32_t p) const noexcept {
  const std::size_t off = kSlotsAt + static_cast<std::size_t>(p) * kSlot;
  return f_.erased(off) && f_.erased(off + FlashSector::kWord);
}

FlashJournalStorage::Mount FlashJournalStorage::mount() noexcept {
  mounted_ = false;
  const std::uint8_t* h = f_.data();
  const bool valid = f_.size() >= kSlotsAt + kSlot && get_u32(h, 0) == kHeaderMagic && get_u32(h, 4) == kVersion &&
                     get_u32(h, 8) == f_.size() && get_u32(h, 12) == kSlot && get_u32(h, 16) == kJournalRecord &&
                     get_u32(h, 20) == sarrt::crc32(h, 20);
  if (!valid) return format() ? Mount::kFormatted : Mount::kFailed;
  cut_[0] = Cut{0, 0};
  ncuts_ = entry_words_ = torn_entries_ = 0;
  for (std::uint32_t k = 1; k <= kMaxCuts; ++k) {
    const std::size_t off = static_cast<std::size_t>(k) * FlashSector::kWord;
    if (f_.erased(off)) break;
    entry_words_ = k;
    const std::uint8_t* e = h + off;
    const Cut c{get_u32(e, 4), get_u32(e, 8)};
    const Cut& prev = cut_[ncuts_];
    // A torn (or inconsistent) entry is ignored: its truncation never returned.
    if (get_u32(e, 0) != kCutMagic || get_u32(e, 12) != sarrt::crc32(e, 12) || c.p < prev.p || c.p > slots() ||
        c.n > prev.n + (c.p - prev.p)) {
      ++torn_entries_;
      continue;
    }
    cut_[++ncuts_] = c;
  }
  phys_end_ = cut_[ncuts_].p;
  while (phys_end_ < slots() && !slot_empty(phys_end_)) ++phys_end_;
  logical_ = cut_[ncuts_].n + (phys_end_ - cut_[ncuts_].p);
  mounted_ = true;
  return Mount::kMounted;
}

std::size_t FlashJournalStorage::capacity() const noexcept {
  return mounted_ ? size() + static_cast<std::size_t>(slots() - phys_end_) * kJournalRecord : 0u;
}

bool FlashJournalStorage::physical(std::uint32_t rec, std::uint32_t* p) const noexcept {
  for (std::uint32_t i = ncuts_ + 1; i-- > 0;) {
    const Cut& c = cut_[i];
    const std::uint32_t end = i == ncuts_ ? phys_end_ : cut_[i + 1].p;
    if (rec < c.n) continue;  // kept from an earlier segment
    if (rec - c.n >= end - c.p) return false;
    *p = c.p + (rec - c.n);
    return true;
  }
  return false;
}

bool FlashJournalStorage::read(std::size_t off, void* dst, std::size_t n) noexcept {
  if (!mounted_ || off > size() || n > size() - off) return false;
  std::uint8_t* d = static_cast<std::uint8_t*>(dst);
  while (n > 0) {
    const std::uint32_t rec = static_cast<std::uint32_t>(off / kJournalRecord);
    const std::size_t in = off % kJournalRecord;
    const std::size_t k = n < kJournalRecord - in ? n : kJournalRecord - in;
    std::uint32_t p = 0;
    if (!physical(rec, &p)) return false;
    std::memcpy(d, f_.data() + kSlotsAt + static_cast<std::size_t>(p) * kSlot + in, k);
    d += k;
    off += k;
    n -= k;
  }
  return true;
}

bool FlashJournalStorage::append(const void* src, std::size_t n) noexcept {
  if (!mounted_ || n != kJournalRecord || phys_end_ >= slots()) return false;
  std::uint8_t w[2][FlashSector::kWord];
  std::memset(w, 0, sizeof w);
  std::memcpy(w, src, kJournalRecord);
  const std::size_t off = kSlotsAt + static_cast<std::size_t>(phys_end_) * kSlot;
  // The slot is used from the first programmed byte on (a torn one too).
  // A slot is used from its first programmed byte on: a failed append
  // leaves it outside the journal (an entry skips it, so the next record
  // keeps its logical place; after a power cut, the next mount's recover does).
  const bool ok = f_.program(off, w[0]) == FlashSector::Result::kOk &&
                  f_.program(off + FlashSector::kWord, w[1]) == FlashSector::Result::kOk &&
                  std::memcmp(f_.data() + off, src, kJournalRecord) == 0;  // read back
  if (ok) {
    ++phys_end_;
    ++logical_;
    return true;
  }
  if (!slot_empty(phys_end_)) {
    ++phys_end_;
    cut_at(logical_);
  }
  return false;
}

bool FlashJournalStorage::tail_clean() const noexcept {
  return phys_end_ == cut_[ncuts_].p + (logical_ - cut_[ncuts_].n);
}

bool FlashJournalStorage::truncate(std::size_t n) noexcept {
  if (!mounted_ || n % kJournalRecord != 0) return false;
  const std::uint32_t recs = static_cast<std::uint32_t>(n / kJournalRecord);
  // Nothing to drop, and no torn slot past the end: nothing to record.
  if (recs > logical_ || (recs == logical_ && tail_clean())) return true;
  return cut_at(recs);
}

bool FlashJournalStorage::cut_at(std::uint32_t recs) noexcept {
  if (entry_words_ >= kMaxCuts) return false;  // full: only an erase (a new mission) frees it
  std::uint8_t w[FlashSector::kWord];
  std::memset(w, 0xFF, sizeof w);
  put_u32(w, 0, kCutMagic);
  put_u32(w, 4, phys_end_);
  put_u32(w, 8, recs);
  put_u32(w, 12, sarrt::crc32(w, 12));
  const std::size_t off = static_cast<std::size_t>(entry_words_ + 1) * FlashSector::kWord;
  const FlashSector::Result r = f_.program(off, w);
  if (!f_.erased(off)) ++entry_words_;  // used, whether complete or torn
  if (r != FlashSector::Result::kOk) return false;
  cut_[++ncuts_] = Cut{phys_end_, recs};
  logical_ = recs;
  return true;
}

bool FlashJournalStorage::erase() noexcept { return format(); }

}  // namespace sarrt_hil
