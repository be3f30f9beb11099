// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// flash_journal.hpp: the node's crash-safe journal (hil/device/journal.hpp)
// in one flash sector of an STM32H743-like part: the `.journal` region of
// the Cortex-M7 image (the last 128 KiB sector of the 2 MiB flash, symbols
// __journal_start / __journal_end). Device code: no heap, no exceptions.
//
// Flash rules (FlashSector, enforced, every violation refused and counted):
//   - erase works on the whole sector and sets every byte to 0xFF;
//   - programming writes one 32-byte flash word at a 32-byte aligned offset,
//     once between erases (the H743's ECC forbids a second program of a
//     word; a program could only clear bits anyway); a word that is not
//     fully erased is refused (kNotErased), nothing is written;
//   - a power cut may stop a program after any byte (the test hook
//     set_power_budget): the word is then partly programmed.
// On QEMU mps2-an500 the "flash" is RAM: the region is loaded by no ELF
// segment, so it survives a system reset, and a cold start finds it zeroed
// (no valid header: treated as blank, erased and formatted).
//
// Layout of the sector (FlashJournalStorage):
//   word 0            header: 'SFJ1', version 1, sector bytes, slot bytes,
//                     record bytes, CRC-32 of those 20 bytes
//   words 1..63       truncation entries: 'SFJT', physical slot p, logical
//                     record count n, CRC-32 (a torn entry is ignored)
//   bytes 2048..      slots of 64 bytes (two flash words): one 48-byte
//                     journal record, then 16 bytes of 0x00
// A slot is empty iff both its words are erased; appends fill slots in
// order. Truncation cannot un-program a slot, so truncating to n records
// programs an entry "from physical slot p on, the logical record n" (p =
// the first empty slot); a read maps logical record L through the entries,
// newest first. A torn last record (a power cut mid-program) is a non-empty
// slot whose CRC fails: Journal::recover drops it through truncate().
#pragma once
#include <cstddef>
#include <cstdint>

#include "journal.hpp"

namespace sarrt_hil {

/// One flash sector with the H743's program/erase rules, over memory.
class FlashSector {
 public:
  static constexpr std::size_t kWord = 32;               ///< flash word (programming unit)
  static constexpr std::size_t kSectorBytes = 128u << 10;  ///< H743 sector
  enum class Result : std::uint8_t { kOk, kMisaligned, kOutOfRange, kNotErased, kPowerCut };

  /// base: the sector's bytes (kSectorBytes on the M7; tests may use less,
  /// a multiple of kWord).
  FlashSector(std::uint8_t* base, std::size_t bytes) noexcept : b_(base), n_(bytes - bytes % kWord) {}
  std::size_t size() const noexcept { return n_; }
  const std::uint8_t* data() const noexcept { return b_; }
  /// Every byte to 0xFF.
  Result erase() noexcept;
  /// Programs the flash word at off (a multiple of kWord) with src[0..31].
  Result program(std::size_t off, const std::uint8_t* src) noexcept;
  /// True when the word at off is erased (all 0xFF).
  bool erased(std::size_t off) const noexcept;
  /// Programs refused by the rules (misaligned, out of range, not erased).
  std::uint32_t violations() const noexcept { return violations_; }
  /// Test hook: the power fails after `bytes` more programmed bytes (the
  /// program in progress stops there, kPowerCut, and so does every later one).
  void set_power_budget(std::size_t bytes) noexcept { budget_ = bytes; }
  /// Test hook: called when the budget runs out, in the middle of the
  /// program (the M7 power-cut test resets the core there: SYSRESETREQ).
  void set_power_cut_hook(void (*hook)()) noexcept { hook_ = hook; }

 private:
  std::uint8_t* b_;
  std::size_t n_;
  std::size_t budget_ = static_cast<std::size_t>(-1);
  void (*hook_)() = nullptr;
  std::uint32_t violations_ = 0;
};

/// The journal's storage interface on a FlashSector (layout above).
/// append() takes whole journal records (kJournalRecord bytes) only.
class FlashJournalStorage final : public JournalStorage {
 public:
  static constexpr std::size_t kSlot = 64;
  static constexpr std::size_t kSlotsAt = 2048;
  static constexpr std::size_t kMaxCuts = kSlotsAt / FlashSector::kWord - 1;  ///< 63 truncations per erase

  explicit FlashJournalStorage(FlashSector& f) noexcept : f_(f) {}
  enum class Mount : std::uint8_t { kMounted, kFormatted, kFailed };
  /// Reads the header and the truncation entries and finds the end;
  /// formats a sector without a valid header (blank, zeroed RAM, a torn
  /// erase). Call before anything else.
  Mount mount() noexcept;

  std::size_t size() const noexcept override { return static_cast<std::size_t>(logical_) * kJournalRecord; }
  std::size_t capacity() const noexcept override;
  bool read(std::size_t off, void* dst, std::size_t n) noexcept override;
  bool append(const void* src, std::size_t n) noexcept override;
  bool truncate(std::size_t n) noexcept override;
  bool erase() noexcept override;

  std::uint32_t physical_slots_used() const noexcept { return phys_end_; }
  std::uint32_t cuts() const noexcept { return ncuts_; }
  std::uint32_t torn_entries() const noexcept { return torn_entries_; }

 private:
  struct Cut {
    std::uint32_t p, n;  // from physical slot p on, logical record n
  };
  bool format() noexcept;
  std::uint32_t slots() const noexcept { return static_cast<std::uint32_t>((f_.size() - kSlotsAt) / kSlot); }
  bool slot_empty(std::uint32_t p) const noexcept;
  bool tail_clean() const noexcept;
  bool cut_at(std::uint32_t recs) noexcept;
  bool physical(std::uint32_t rec, std::uint32_t* p) const noexcept;
  FlashSector& f_;
  bool mounted_ = false;
  Cut cut_[kMaxCuts + 1] = {};  // cut_[0] = {0, 0}
  std::uint32_t ncuts_ = 0;     // entries in use after cut_[0]
  std::uint32_t entry_words_ = 0;  // entry words programmed (valid or torn)
  std::uint32_t phys_end_ = 0;     // first empty slot
  std::uint32_t logical_ = 0;      // records
  std::uint32_t torn_entries_ = 0;
};

}  // namespace sarrt_hil
