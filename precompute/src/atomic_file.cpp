// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Atomic host outputs (sarrt_host/atomic_file.hpp): temporary file in the
// same directory, fsync, rename.
#include "sarrt_host/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "sarrt_host/mission.hpp"

namespace sarrt_host {

namespace {

std::string reason(int err) { return std::strerror(err); }

bool is_special(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
}

std::string temp_name(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

// Writes all of data to fd; the errno of the first failure, else 0.
int write_all(int fd, const void* data, std::size_t size) {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t w = ::write(fd, p, size);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return EIO;
    p += w;
    size -= static_cast<std::size_t>(w);
  }
  return 0;
}

// fsync of a file written by name.
int sync_file(const std::string& f) {
  const int fd = ::open(f.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int e = ::fsync(fd) != 0 && errno != EINVAL ? errno : 0;  // EINVAL: not syncable (some FS): nothing to flush
  ::close(fd);
  return e;
}

}  // namespace

void write_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& produce) {
  if (path.empty()) throw Error("output path is empty");
  if (is_special(path)) {
    produce(path);
    return;
  }
  const std::string tmp = temp_name(path);
  try {
    produce(tmp);
  } catch (const Error& e) {
    std::remove(tmp.c_str());
    const std::string what = e.what();
    // Name the destination, not the temporary.
    std::string msg = what;
    for (std::size_t at = msg.find(tmp); at != std::string::npos; at = msg.find(tmp, at + path.size()))
      msg.replace(at, tmp.size(), path);
    throw Error(msg + " (" + path + " left as it was)");
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (const int e = sync_file(tmp)) {
    std::remove(tmp.c_str());
    throw Error(path + ": cannot flush to disk: " + reason(e) + " (left as it was)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw Error(path + ": cannot replace: " + reason(e) + " (left as it was)");
  }
}

void write_file_atomic(const std::string& path, const void* data, std::size_t size) {
  write_atomically(path, [&](const std::string& f) {
    const bool special = f == path;  // a device or FIFO, written in place
    const int fd = ::open(f.c_str(), O_WRONLY | O_CLOEXEC | (special ? O_TRUNC : O_CREAT | O_EXCL), 0666);
    if (fd < 0) throw Error(path + ": cannot open for writing: " + reason(errno));
    int e = write_all(fd, data, size);
    if (::close(fd) != 0 && e == 0) e = errno;
    if (e != 0) throw Error(path + ": write error: " + reason(e));
  });
}

void write_file_atomic(const std::string& path, const std::string& text) {
  write_file_atomic(path, text.data(), text.size());
}

void write_stream_atomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  write_atomically(path, [&](const std::string& f) {
    std::ofstream os(f, std::ios::binary | std::ios::trunc);
    if (!os) throw Error(path + ": cannot open for writing: " + reason(errno));
    errno = 0;
    write(os);
    os.flush();
    const int e = errno;
    os.close();
    if (!os) throw Error(path + ": write error" + (e != 0 ? ": " + reason(e) : std::string()));
  });
}

}  // namespace sarrt_host
