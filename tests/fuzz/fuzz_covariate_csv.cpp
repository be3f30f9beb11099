// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// libFuzzer target: the covariate CSV of a mission ([covariates] csv = ...):
// the input is written as cells.csv next to a fixed 6 x 5 mission that
// names it and uses its columns, then parse_mission_string -> build_pack ->
// check_pack. Structure-aware CSV mutator (rows and fields): see
// fuzz_host_common.hpp. An Error is the expected refusal.
#include "fuzz_host_common.hpp"
#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/pack_check.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace {
const char kMission[] = R"(name = "fuzzcsv"
[region]
nx = 6
ny = 5
width_m = 480.0
height_m = 400.0
[covariates]
csv = "cells.csv"
[terrain]
building = "building"
road = "road"
water = "water"
forest = "forest"
field = "field"
[population]
covariates = ["building", "road"]
[detection]
covariates = ["forest"]
[injury]
covariates = ["building"]
)";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sarrt_fuzz::host_input(size, [&] {
    const std::string dir = sarrt_fuzz::scratch_dir();
    sarrt_fuzz::write_file(dir + "/cells.csv", data, size);
    const sarrt_host::MissionSpec spec = sarrt_host::parse_mission_string(kMission, dir + "/mission.toml");
    sarrt_host::check_pack(sarrt_host::build_pack(spec));
  });
}

SARRT_FUZZ_CUSTOM_MUTATOR(csv_mutate)
