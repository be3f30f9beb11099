// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// libFuzzer target: mission.toml text -> parse_mission_string -> (small
// lattices) build_pack -> check_pack (validate_pack + a trial init). The
// scratch directory holds cells.csv (a valid 6 x 5 covariate CSV) so that
// missions naming `csv = "cells.csv"` reach the CSV reader too. Any crash,
// sanitizer report or exception other than sarrt_host::Error is a bug; an
// Error is the expected refusal. Structure-aware TOML mutator: see
// fuzz_host_common.hpp.
#define SARRT_FUZZ_TOML_MUTATOR 1
#include "fuzz_host_common.hpp"
#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/pack_check.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace {
const std::string& mission_path() {
  static const std::string p = [] {
    std::string csv = "i,j,building,road,water,forest,field\n";
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 6; ++i) csv += std::to_string(i) + "," + std::to_string(j) + ",0.1,0.1,0.1,0.2,0.5\n";
    const std::string d = sarrt_fuzz::scratch_dir();
    sarrt_fuzz::write_file(d + "/cells.csv", reinterpret_cast<const std::uint8_t*>(csv.data()), csv.size());
    return d + "/mission.toml";
  }();
  return p;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sarrt_fuzz::host_input(size, [&] {
    const sarrt_host::MissionSpec spec =
        sarrt_host::parse_mission_string(std::string(reinterpret_cast<const char*>(data), size), mission_path());
    if (static_cast<long>(spec.nx) * spec.ny <= 64) sarrt_host::check_pack(sarrt_host::build_pack(spec));
  });
}

SARRT_FUZZ_CUSTOM_MUTATOR(toml_mutate)
