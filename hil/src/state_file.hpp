// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/src/state_file.hpp: the host node's persistent state (sar-node
// --state-dir DIR): DIR/journal through FileJournalStorage (appends reach the
// file with write() and fdatasync() before the node answers) and DIR/pack,
// the last transferred pack (written to a temporary file, synced, renamed).
#pragma once
#include <cstddef>
#include <string>

#include "journal.hpp"

namespace sarrt_hil {

class FileJournalStorage final : public JournalStorage {
 public:
  /// Opens (creates) the file; throws sarrt_host::Error on failure.
  /// sync: fdatasync after each append (power-cut safety; kill -9 needs only write()).
  explicit FileJournalStorage(const std::string& path, bool sync = true);
  ~FileJournalStorage();
  std::size_t size() const noexcept override { return size_; }
  std::size_t capacity() const noexcept override { return static_cast<std::size_t>(1) << 30; }
  bool read(std::size_t off, void* dst, std::size_t n) noexcept override;
  bool append(const void* src, std::size_t n) noexcept override;
  bool truncate(std::size_t n) noexcept override;
  bool erase() noexcept override { return truncate(0); }

 private:
  int fd_ = -1;
  std::size_t size_ = 0;
  bool sync_;
};

/// Writes bytes to path atomically: sarrt_host::write_file_atomic (temporary
/// file in the same directory, fsync, rename; the one writer of every host
/// output). Throws sarrt_host::Error on failure.
void write_file_atomically(const std::string& path, const void* data, std::size_t n);

}  // namespace sarrt_hil
