// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// linux_io.hpp: host-side helpers of the targets/host programs (may allocate).
#pragma once
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "replay.hpp"

namespace sarrt_host_targets {

/// Reads a whole file into an 8-byte aligned buffer (exits on error).
struct PackFile {
  std::vector<std::uint64_t> words;
  std::size_t len = 0;
  const void* data() const { return words.data(); }
};
inline PackFile read_pack(const char* path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", path);
    std::exit(2);
  }
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  PackFile f;
  f.len = bytes.size();
  f.words.resize((f.len + 7) / 8);
  std::memcpy(f.words.data(), bytes.data(), f.len);
  return f;
}

/// The observation sequence for a pack: the Bayreuth one for 50 x 33, else the demo one.
inline void pick_obs(std::int32_t n_cells, const sarrt_targets::ReplayObs** obs, std::int32_t* count) {
  if (n_cells == 50 * 33) {
    *obs = sarrt_targets::kReplayObsBayreuth;
    *count = sarrt_targets::kReplayObsBayreuthCount;
  } else {
    *obs = sarrt_targets::kReplayObsDemo;
    *count = sarrt_targets::kReplayObsDemoCount;
  }
}

/// n_cells from the pack's MissionInfo (first section of kind 1), 0 if absent.
inline std::int32_t pack_cells(const PackFile& f) {
  sarrt::PackScratch* scratch = new sarrt::PackScratch;
  sarrt::PackView view{};
  const sarrt::Status st = sarrt::validate_pack(f.data(), f.len, *scratch, &view);
  delete scratch;
  return st == sarrt::Status::kOk ? view.n_cells : 0;
}

}  // namespace sarrt_host_targets
