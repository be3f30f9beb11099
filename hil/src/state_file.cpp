// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The host node's persistent state (see state_file.hpp).
#include "state_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/mission.hpp"

namespace sarrt_hil {

using sarrt_host::Error;

FileJournalStorage::FileJournalStorage(const std::string& path, bool sync) : sync_(sync) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error("journal " + path + ": " + std::strerror(errno));
  struct stat st{};
  ::fstat(fd_, &st);
  size_ = static_cast<std::size_t>(st.st_size);
}

FileJournalStorage::~FileJournalStorage() {
  if (fd_ >= 0) ::close(fd_);
}

bool FileJournalStorage::read(std::size_t off, void* dst, std::size_t n) noexcept {
  if (off > size_ || n > size_ - off) return false;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t k = ::pread(fd_, static_cast<char*>(dst) + done, n - done, static_cast<off_t>(off + done));
    if (k <= 0) {
      if (k < 0 && errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(k);
  }
  return true;
}

bool FileJournalStorage::append(const void* src, std::size_t n) noexcept {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t k = ::pwrite(fd_, static_cast<const char*>(src) + done, n - done, static_cast<off_t>(size_ + done));
    if (k < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(k);
  }
  if (sync_ && ::fdatasync(fd_) != 0) return false;
  size_ += n;
  return true;
}

bool FileJournalStorage::truncate(std::size_t n) noexcept {
  if (n > size_) return false;
  if (::ftruncate(fd_, static_cast<off_t>(n)) != 0) return false;
  if (sync_) ::fdatasync(fd_);
  size_ = n;
  return true;
}

// One implementation of the atomic writer for every host output
// (sarrt_host/atomic_file.hpp: temporary in the same directory, fsync, rename).
void write_file_atomically(const std::string& path, const void* data, std::size_t n) {
  sarrt_host::write_file_atomic(path, data, n);
}

}  // namespace sarrt_hil
