// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/limits.hpp: input limits, checked before the work (while
// reading, not after), so that an oversized input is refused with an error
// naming the limit instead of exhausting memory (issue 14 item 9).
#pragma once
#include <cstddef>
#include <istream>
#include <string>

namespace sarrt_host {

/// Limits on what the host tools read. Defaults: 1 MiB per line, 64 MiB per
/// input file (CSV, TOML, pack). Each can be raised (or lowered) with an
/// environment variable: SARRT_MAX_LINE_BYTES, SARRT_MAX_FILE_BYTES (bytes,
/// a positive integer). Lattices are bounded by the build's kMaxCells
/// (rt/config.hpp), checked before anything is rasterized or allocated.
struct InputLimits {
  std::size_t max_line_bytes = std::size_t{1} << 20;
  std::size_t max_file_bytes = std::size_t{64} << 20;
};

/// The defaults with the environment's overrides (read at each call).
/// Throws Error if a variable is set but not a positive integer.
InputLimits input_limits();

/// Reads one line (without its '\n') into `line`, reading at most
/// max_line_bytes + 1 bytes of it: a longer line throws Error
/// "<source>:<lineno>: line longer than N bytes (limit SARRT_MAX_LINE_BYTES ...)".
/// Returns false at the end of the input.
bool read_line_bounded(std::istream& in, std::string& line, const std::string& source, int lineno,
                       const InputLimits& lim);

/// The whole file at `path` (`what` names it in messages, e.g. "mission
/// file"), after checking its size against max_file_bytes (before reading).
/// Throws Error naming the path and the limit.
std::string read_file_bounded(const std::string& path, const std::string& what, const InputLimits& lim);

/// Throws Error if nx * ny (computed without overflow) exceeds this build's
/// kMaxCells, naming `where`, the lattice and how to change it.
void check_lattice_capacity(long nx, long ny, const std::string& where);

}  // namespace sarrt_host

#include <exception>

namespace sarrt_host {

/// What a command-line tool prints for an exception that reached main():
/// e.what(), except that running out of memory (std::bad_alloc,
/// std::length_error) is never shown bare: it names the command line and
/// points at the limits above.
std::string failure_message(const std::exception& e, int argc, char** argv);

}  // namespace sarrt_host
