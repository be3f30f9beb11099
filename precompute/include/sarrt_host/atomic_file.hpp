// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/atomic_file.hpp: every host output (pack, JSON, CSV, GeoTIFF,
// PNG) is written so that a failure leaves the previous file intact.
#pragma once
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <string>

namespace sarrt_host {

/// Writes `path` through a temporary file in the same directory:
/// produce(tmp) writes the temporary (<path>.tmp.<pid>.<n>), which is then
/// flushed to disk (fsync) and renamed over `path` (rename(2) replaces it
/// atomically within one file system). If produce throws, or writing,
/// flushing or renaming fails (file-size limit, full disk, permissions),
/// the temporary is removed, `path` is left as it was, and Error is thrown
/// naming `path` and the system's reason. A `path` that exists and is not a
/// regular file (a device such as /dev/full or /dev/stdout, a FIFO) is
/// written in place: there is no previous file to keep; errors still throw.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp)>& produce);

/// The common case: `size` bytes, or a text.
void write_file_atomic(const std::string& path, const void* data, std::size_t size);
void write_file_atomic(const std::string& path, const std::string& text);

/// A streamed text output: write(os) writes to an std::ofstream on the
/// temporary; a stream failure (os.fail() after flushing) throws Error.
void write_stream_atomic(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace sarrt_host
