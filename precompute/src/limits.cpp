// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Input limits (sarrt_host/limits.hpp).
#include "sarrt_host/limits.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <stdexcept>

#include "sarrt/config.hpp"
#include "sarrt_host/mission.hpp"

namespace sarrt_host {

namespace {

std::size_t env_limit(const char* name, std::size_t def) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return def;
  char* end = nullptr;
  errno = 0;
  const unsigned long long x = std::strtoull(v, &end, 10);
  if (errno != 0 || end == v || *end != '\0' || x == 0 || v[0] == '-')
    throw Error(std::string("environment ") + name + "='" + v + "': expected a positive number of bytes");
  return static_cast<std::size_t>(x);
}

}  // namespace

InputLimits input_limits() {
  InputLimits l;
  l.max_line_bytes = env_limit("SARRT_MAX_LINE_BYTES", l.max_line_bytes);
  l.max_file_bytes = env_limit("SARRT_MAX_FILE_BYTES", l.max_file_bytes);
  return l;
}

bool read_line_bounded(std::istream& in, std::string& line, const std::string& source, int lineno,
                       const InputLimits& lim) {
  line.clear();
  std::istream::sentry ok(in, true);
  if (!ok) return false;
  std::streambuf* sb = in.rdbuf();
  bool any = false;
  for (;;) {
    int ch = 0;
    try {
      ch = sb->sbumpc();
    } catch (const std::exception& e) {  // e.g. a directory: underflow fails with EISDIR
      in.setstate(std::ios::badbit);
      throw Error(source + ":" + std::to_string(lineno) + ": read error: " + e.what());
    }
    if (ch == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return any;
    }
    any = true;
    if (ch == '\n') return true;
    if (line.size() >= lim.max_line_bytes)
      throw Error(source + ":" + std::to_string(lineno) + ": line longer than " + std::to_string(lim.max_line_bytes) +
                  " bytes (limit SARRT_MAX_LINE_BYTES; set that environment variable to raise it)");
    line.push_back(static_cast<char>(ch));
  }
}

std::string read_file_bounded(const std::string& path, const std::string& what, const InputLimits& lim) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open " + what);
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
      static_cast<unsigned long long>(st.st_size) > lim.max_file_bytes)
    throw Error(path + ": " + what + " of " + std::to_string(st.st_size) + " bytes exceeds the limit of " +
                std::to_string(lim.max_file_bytes) +
                " bytes (SARRT_MAX_FILE_BYTES; set that environment variable to raise it)");
  // Not a regular file (a pipe): read in chunks, stopping past the limit.
  std::string out;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    out.append(buf, static_cast<std::size_t>(in.gcount()));
    if (out.size() > lim.max_file_bytes)
      throw Error(path + ": " + what + " exceeds the limit of " + std::to_string(lim.max_file_bytes) +
                  " bytes (SARRT_MAX_FILE_BYTES; set that environment variable to raise it)");
  }
  if (in.bad()) throw Error(path + ": read error");
  return out;
}

void check_lattice_capacity(long nx, long ny, const std::string& where) {
  const long long N = static_cast<long long>(nx) * static_cast<long long>(ny);
  if (N > sarrt::kMaxCells)
    throw Error(where + ": lattice " + std::to_string(nx) + " x " + std::to_string(ny) + " = " + std::to_string(N) +
                " cells exceeds this build's capacity kMaxCells = " + std::to_string(sarrt::kMaxCells) +
                " (rt/config.hpp: SARRT_MAX_CELLS at build time; or use larger cells)");
}

}  // namespace sarrt_host

namespace sarrt_host {

std::string failure_message(const std::exception& e, int argc, char** argv) {
  const bool oom = dynamic_cast<const std::bad_alloc*>(&e) != nullptr || dynamic_cast<const std::length_error*>(&e) != nullptr;
  if (!oom) return e.what();
  std::string cmd;
  for (int k = 0; k < argc; ++k) cmd += std::string(k ? " " : "") + argv[k];
  return std::string("out of memory (") + e.what() + ") running '" + cmd +
         "': an input is larger than this machine can hold; check the lattice size (nx * ny against kMaxCells) "
         "and the input sizes (SARRT_MAX_LINE_BYTES, SARRT_MAX_FILE_BYTES; sarrt_host/limits.hpp)";
}

}  // namespace sarrt_host
