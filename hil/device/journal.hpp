// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/device/journal.hpp: the node's crash-safe journal (device code: no
// heap, no exceptions). The node appends the mission's session (the BEGIN)
// and every accepted observation (explored or flown through) before it
// answers; after a restart it validates the journal, replays it through
// NodeCore::apply (observe/move_to, update, plan: the posterior, the belief
// and the planner's state come out bit for bit) and reports how many
// observations it holds (SAR_PACK_ACK.observations, HEARTBEAT custom_mode).
//
// Layout: fixed 48-byte records, record k at byte 48 k:
//   u32 magic 'SJR1' | u32 seq (= k) | u32 type (1 session, 2 observation) |
//   u32 body[8] | u32 crc32 of the 44 bytes before it
// Record 0 is the session; records 1.. are observations in order. A record
// whose magic, seq, type or CRC does not check (a power cut mid-write: a
// torn last record) ends the journal: it and everything after it are
// dropped (the storage is truncated there), never half-applied.
#pragma once
#include <cstddef>
#include <cstdint>

#include "mavlink.hpp"

namespace sarrt_hil {

/// Where the journal lives: a file on a host, flash pages on a
/// microcontroller. Offsets are bytes from the start.
class JournalStorage {
 public:
  virtual std::size_t size() const noexcept = 0;                                 ///< bytes written
  virtual std::size_t capacity() const noexcept = 0;                             ///< bytes available
  virtual bool read(std::size_t off, void* dst, std::size_t n) noexcept = 0;
  virtual bool append(const void* src, std::size_t n) noexcept = 0;             ///< durable when it returns true
  virtual bool truncate(std::size_t n) noexcept = 0;                             ///< drop bytes [n, size)
  virtual bool erase() noexcept = 0;                                             ///< size() = 0

 protected:
  ~JournalStorage() = default;
};

inline constexpr std::size_t kJournalRecord = 48;

class Journal {
 public:
  explicit Journal(JournalStorage& s) noexcept : s_(s) {}
  /// Validates the records, truncates the storage after the last valid one
  /// and returns the number of observations held. have_session() tells if
  /// record 0 is a valid session. O(size).
  std::uint32_t recover() noexcept;
  bool have_session() const noexcept { return have_session_; }
  const SarPackBegin& session() const noexcept { return session_; }
  std::uint32_t observations() const noexcept { return n_obs_; }
  std::uint32_t dropped_bytes() const noexcept { return dropped_; }
  /// The i-th observation (after recover()).
  bool observation(std::uint32_t i, SarObservation* o) noexcept;
  /// Starts a new mission: erases the journal and writes its session.
  bool begin_session(const SarPackBegin& b) noexcept;
  /// Appends an accepted observation (durable when true).
  bool append(const SarObservation& o) noexcept;
  /// Drops observations [i, ...) (a replay that could not apply them).
  bool truncate_observations(std::uint32_t i) noexcept;

 private:
  bool write_record(std::uint32_t type, const std::uint32_t body[8]) noexcept;
  JournalStorage& s_;
  bool have_session_ = false;
  SarPackBegin session_{};
  std::uint32_t n_obs_ = 0;
  std::uint32_t dropped_ = 0;
  bool stuck_ = false;  // a tail could not be dropped: appends refused until begin_session
};

/// A journal in caller memory (tests, and the layout a flash driver writes).
class MemJournalStorage final : public JournalStorage {
 public:
  MemJournalStorage(std::uint8_t* buf, std::size_t cap) noexcept : b_(buf), cap_(cap) {}
  std::size_t size() const noexcept override { return n_; }
  std::size_t capacity() const noexcept override { return cap_; }
  bool read(std::size_t off, void* dst, std::size_t n) noexcept override;
  bool append(const void* src, std::size_t n) noexcept override;
  bool truncate(std::size_t n) noexcept override;
  bool erase() noexcept override {
    n_ = 0;
    return true;
  }
  /// Tests: pretend only the first n bytes reached the medium (power cut).
  void cut(std::size_t n) noexcept { n_ = n < n_ ? n : n_; }

 private:
  std::uint8_t* b_;
  std::size_t cap_;
  std::size_t n_ = 0;
};

}  // namespace sarrt_hil
