// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// fuzz_host_common.hpp: what the host-input fuzz targets share (mission.toml,
// the covariate CSV, the sar-fit CSV): the depth reached (for replay_main's
// --expect-valid), a scratch directory, and the structure-aware mutators.
//
// Structure-aware: a CSV input is mutated as rows and fields (a field
// replaced by an interesting token, a row duplicated, dropped or swapped, a
// column duplicated, a header name changed), a TOML input as a document
// (parsed with toml++, a value replaced by an interesting one of another
// type or range, a key removed, a known mission key inserted, then
// serialized again), so that mutations keep the input well-formed enough
// to reach the checks past the tokenizer. One mutation in four is left to
// libFuzzer's byte-level mutator (LLVMFuzzerMutate), and an input that no
// longer parses falls back to it. Host test code (may allocate and throw).
#pragma once
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#ifdef SARRT_FUZZ_TOML_MUTATOR
#include <toml++/toml.h>
#endif

#include "sarrt_host/mission.hpp"

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace sarrt_fuzz {

/// 0: the input was refused with an Error (fine); 3: accepted through the end.
inline int g_host_depth = 0;

/// An expected refusal; printed with SARRT_FUZZ_VERBOSE=1 (replay debugging).
inline void refused(const std::exception& e) {
  if (std::getenv("SARRT_FUZZ_VERBOSE") != nullptr) std::fprintf(stderr, "refused: %s\n", e.what());
}

/// Runs one input: body() throwing sarrt_host::Error is the expected
/// refusal (depth 0); returning is depth 3; anything else escapes (a bug:
/// the fuzzer reports it).
template <class Body>
int host_input(std::size_t size, Body&& body) {
  g_host_depth = 0;
  if (size > (std::size_t{1} << 16)) return 0;
  try {
    body();
    g_host_depth = 3;
  } catch (const sarrt_host::Error& e) {
    refused(e);
  }
  return 0;
}

/// Defines libFuzzer's custom mutator as `fn` (csv_mutate or toml_mutate).
#define SARRT_FUZZ_CUSTOM_MUTATOR(fn)                                                                   \
  extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size, \
                                                 unsigned int seed) {                                   \
    return sarrt_fuzz::fn(data, size, max_size, seed);                                                \
  }

/// A per-process scratch directory (removed by the OS's tmp cleaning; the
/// files in it are rewritten per input). In memory (/dev/shm) where there is
/// one: fuzz_covariate_csv writes its input there per execution, and on the
/// disk of the shared machine that write waited for I/O (3,000 executions:
/// 15.9 s wall, 1.67 s CPU; 5.95 s, 1.10 s in /dev/shm; tests/fuzz/README.md).
inline const std::string& scratch_dir() {
  static const std::string d = [] {
    std::error_code ec;
    const std::filesystem::path shm = "/dev/shm";
    const std::filesystem::path base =
        std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
    const auto p = base / ("sarrt_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p.string();
  }();
  // Removed at a normal exit (memory, not disk: do not leave it behind).
  static const struct Remove {
    ~Remove() {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  } remove_at_exit;
  (void)remove_at_exit;
  return d;
}

inline void write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

// Values that sit on the edges of what the parsers and the runtime accept.
inline const std::vector<std::string>& interesting_tokens() {
  static const std::vector<std::string> t = {
      "", "0", "-0", "1", "-1", "2", "0.5", "1e308", "-1e308", "1e-320", "1e5", "1e300", "nan", "NaN", "inf",
      "-inf", "NA", "\"\"", "\"1\"", "0x10", "1e", "+", "-", ".", "1.", " 3 ", "65535", "65536", "2147483647",
      "2147483648", "-2147483649", "4294967296", "9223372036854775807", "18446744073709551616", "1e6", "1000001",
      "3.5", "00", "1,2", "\"a,b\"", "i", "j", "visited", "n", "m", "E", "#", "\r", "\xff\xfe",
      "99999999999999999999999999999999999999"};
  return t;
}

// ---------------------------------------------------------------- CSV
inline std::vector<std::vector<std::string>> split_rows(const std::string& s) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream is(s);
  std::string line;
  while (std::getline(is, line)) {
    std::vector<std::string> f;
    std::string cur;
    std::istringstream ls(line);
    while (std::getline(ls, cur, ',')) f.push_back(cur);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    if (line.empty()) f.emplace_back();
    rows.push_back(f);
  }
  return rows;
}

inline std::string join_rows(const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < r.size(); ++k) out += (k ? "," : "") + r[k];
    out += '\n';
  }
  return out;
}

inline std::size_t csv_mutate(std::uint8_t* data, std::size_t size, std::size_t max_size, unsigned seed) {
  std::mt19937 rng(seed);
  auto pick = [&](std::size_t n) { return n == 0 ? std::size_t{0} : std::size_t{rng()} % n; };
  if (rng() % 4 == 0 || size == 0) return LLVMFuzzerMutate(data, size, max_size);
  auto rows = split_rows(std::string(reinterpret_cast<const char*>(data), size));
  if (rows.empty()) return LLVMFuzzerMutate(data, size, max_size);
  const auto& tok = interesting_tokens();
  switch (rng() % 7) {
    case 0:
    case 1: {  // a field
      auto& r = rows[pick(rows.size())];
      if (!r.empty()) r[pick(r.size())] = tok[pick(tok.size())];
      break;
    }
    case 2: rows.insert(rows.begin() + static_cast<long>(pick(rows.size())), rows[pick(rows.size())]); break;
    case 3:
      if (rows.size() > 1) rows.erase(rows.begin() + static_cast<long>(pick(rows.size())));
      break;
    case 4: std::swap(rows[pick(rows.size())], rows[pick(rows.size())]); break;
    case 5: {  // duplicate or drop a column everywhere
      const std::size_t col = pick(rows[0].size());
      const bool dup = rng() % 2 == 0;
      for (auto& r : rows)
        if (col < r.size()) {
          if (dup) r.insert(r.begin() + static_cast<long>(col), r[col]);
          else r.erase(r.begin() + static_cast<long>(col));
        }
      break;
    }
    case 6: {  // a numeric field scaled into another range
      auto& r = rows[pick(rows.size())];
      if (!r.empty()) {
        std::string& f = r[pick(r.size())];
        char* end = nullptr;
        const double x = std::strtod(f.c_str(), &end);
        const double scale[] = {-1.0, 1e3, 1e-3, 1e100, 0.0};
        if (end != f.c_str()) {
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.17g", x * scale[pick(5)]);
          f = buf;
        }
      }
      break;
    }
  }
  const std::string out = join_rows(rows);
  if (out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}

// ---------------------------------------------------------------- TOML
#ifdef SARRT_FUZZ_TOML_MUTATOR
// Keys of mission.toml (precompute/README.md), inserted into random tables.
inline const std::vector<std::string>& mission_keys() {
  static const std::vector<std::string> k = {
      "name", "ordering", "nx", "ny", "width_m", "height_m", "start", "speed_mps", "origin_x", "origin_y", "epsg",
      "csv", "bump", "x_m", "y_m", "mean", "sd", "covariates", "intercept", "field", "rho0_m", "p_rho", "sigma0",
      "p_sigma", "building", "road", "water", "forest", "field", "explore_minutes", "enabled", "log_rho_init",
      "log_sigma_init", "region", "population", "detection", "injury", "terrain", "map"};
  return k;
}

inline void collect(toml::node& n, std::vector<toml::node*>& out) {
  out.push_back(&n);
  if (auto* t = n.as_table())
    for (auto&& [k, v] : *t) collect(v, out);
  else if (auto* a = n.as_array())
    for (auto& v : *a) collect(v, out);
}

template <class Put>
inline void interesting_value(std::mt19937& rng, Put put) {
  switch (rng() % 12) {
    case 0: put(std::int64_t{0}); break;
    case 1: put(std::int64_t{-1}); break;
    case 2: put(std::int64_t{65536}); break;
    case 3: put(std::int64_t{9223372036854775807}); break;
    case 4: put(1e308); break;
    case 5: put(-1e-320); break;
    case 6: put(std::numeric_limits<double>::quiet_NaN()); break;
    case 7: put(std::numeric_limits<double>::infinity()); break;
    case 8: put(std::string("")); break;
    case 9: put(std::string("cells.csv")); break;
    case 10: put(toml::array{}); break;
    default: put(toml::table{}); break;
  }
}

inline std::size_t toml_mutate(std::uint8_t* data, std::size_t size, std::size_t max_size, unsigned seed) {
  std::mt19937 rng(seed);
  if (rng() % 4 == 0 || size == 0) return LLVMFuzzerMutate(data, size, max_size);
  toml::table root;
  try {
    root = toml::parse(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const toml::parse_error&) {
    return LLVMFuzzerMutate(data, size, max_size);
  }
  std::vector<toml::node*> nodes;
  collect(root, nodes);
  std::vector<toml::table*> tables;
  for (auto* n : nodes)
    if (auto* t = n->as_table()) tables.push_back(t);
  toml::table& t = *tables[rng() % tables.size()];
  const auto& keys = mission_keys();
  const int op = static_cast<int>(rng() % 3);
  if (op == 0 || t.empty()) {  // insert or overwrite a known key
    const std::string& k = keys[rng() % keys.size()];
    interesting_value(rng, [&](auto v) { t.insert_or_assign(k, v); });
  } else {
    auto it = t.begin();
    std::advance(it, static_cast<long>(rng() % t.size()));
    const std::string k(it->first.str());
    if (op == 1) t.erase(k);
    else interesting_value(rng, [&](auto v) { t.insert_or_assign(k, v); });
  }
  std::ostringstream os;
  os << toml::toml_formatter(root);
  const std::string out = os.str();
  if (out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}
#endif

}  // namespace sarrt_fuzz

extern "C" int sarrt_fuzz_last_depth() { return sarrt_fuzz::g_host_depth; }
