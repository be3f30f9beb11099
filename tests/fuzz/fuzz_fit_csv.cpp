// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// libFuzzer target: sar-fit's cells.csv (parse_fit_csv), with the needs of
// the three part choices; a table that parses is turned into the mission
// spec sar-fit builds (fit_mission_spec) and, for small lattices, a pack
// checked by check_pack. The fit itself (bounded but long) is not run.
// Structure-aware CSV mutator (rows and fields): see fuzz_host_common.hpp.
#include "fuzz_host_common.hpp"
#include "sarrt_host/fit_csv.hpp"
#include "sarrt_host/pack_check.hpp"
#include "sarrt_host/pack_writer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sarrt_fuzz::host_input(size, [&] {
    sarrt_host::FitOptions opt;
    opt.population = {"building"};
    opt.injury = {"building"};
    opt.hx = 80.0;
    opt.hy = 70.0;
    opt.part = size % 3 == 0   ? sarrt_host::FitPart::kPopulation
               : size % 3 == 1 ? sarrt_host::FitPart::kInjury
                               : sarrt_host::FitPart::kBoth;
    const std::string text(reinterpret_cast<const char*>(data), size);
    const sarrt_host::FitTable t = sarrt_host::parse_fit_csv(text, "fuzz.csv", sarrt_host::fit_needs(opt));
    const sarrt_host::MissionSpec spec = sarrt_host::fit_mission_spec(t, opt);
    if (static_cast<long>(spec.nx) * spec.ny <= 64) sarrt_host::check_pack(sarrt_host::build_pack(spec));
  });
}

SARRT_FUZZ_CUSTOM_MUTATOR(csv_mutate)
