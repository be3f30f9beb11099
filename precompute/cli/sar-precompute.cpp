// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-precompute: mission.toml -> mission pack (.sarpack), with a report.
//
//   sar-precompute mission.toml -o out.sarpack [--ordering amd|metis|best] [--report report.json]
//                  [--profile cortex_m7|host|both]   (default both: report whether the pack fits each
//                  capacity profile and why not; a named profile the pack does not fit is an error
//                  and nothing is written)
//   sar-precompute --compare 50x33 [--fixed 6]     (AMD vs METIS fill on a bare lattice)
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/cli.hpp"
#include "sarrt_host/limits.hpp"
#include "sarrt_host/mission.hpp"
#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/ordering.hpp"
#include "sarrt_host/pack_check.hpp"
#include "sarrt_host/pack_writer.hpp"
#include "sarrt_host/prior_check.hpp"

namespace {

using sarrt_host::Error;

struct Fill {
  long amd = 0, metis = 0;  // strictly-lower nnz(L) of the field block
};

Fill compare_fill(const sarrt_host::QPattern& q) {
  return {sarrt_host::order_field(q, "amd").nnz_l_field, sarrt_host::order_field(q, "metis").nnz_l_field};
}

// nnz(L) of the whole P with p fixed effects ordered last (dense border rows).
long full_nnz(long field_nnz, long N, long p) { return field_nnz + N * p + p * (p - 1) / 2; }

int run_compare(const std::string& lattice, int p) {
  int nx = 0, ny = 0;
  char x = 0;
  if (std::sscanf(lattice.c_str(), "%d%c%d", &nx, &x, &ny) != 3 || x != 'x' || nx < 1 || ny < 1)
    throw Error("--compare: expected NXxNY, e.g. 50x33 (got '" + lattice + "')");
  // Cell size does not change the pattern; 80 m cells as in the paper.
  const auto q = sarrt_host::build_q_pattern(nx, ny, 80.0, 80.0);
  const long N = static_cast<long>(nx) * ny;
  fmt::print("lattice {} x {} = {} cells, nnz(Q) lower = {}, {} fixed effects (last)\n", nx, ny, N, q.nnz(), p);
  long best = -1;
  std::string best_name;
  for (const char* m : {"amd", "metis"}) {
    const auto ord = sarrt_host::order_field(q, m);
    const auto sym = sarrt_host::symbolic_factor(q, p, ord.perm);
    fmt::print("  {:<5} ({:<14}): nnz(L) field block {:>9}, full P {:>9}, {:8.2f} MFLOP per LDL'\n", m, ord.variant,
               ord.nnz_l_field, sym.nnz_l, sym.flops / 1e6);
    if (best < 0 || sym.nnz_l < best) best = sym.nnz_l, best_name = m;
  }
  fmt::print("  best: {}\n", best_name);
  return 0;
}

// The human report's checks of the inputs (docs/new-map.md): cell shape, the
// share of the window no map class covers, and every coefficient prior
// with its value, saying which ones are defaults.
void print_map_and_priors(const sarrt_host::MissionSpec& spec, double hx, double hy) {
  const double aspect = std::max(hx, hy) / std::min(hx, hy);
  if (aspect > 1.1)
    fmt::print("  warning: cells are not square ({:.1f} x {:.1f} m, aspect {:.2f}); choose nx, ny so that "
               "width/nx ~ height/ny, or give [map] cell_m\n", hx, hy, aspect);
  if (spec.map_unmapped_share >= 0) {
    fmt::print("  map: {:.1f} % of the window is unmapped (covered by no map class), counted as {}\n",
               100.0 * spec.map_unmapped_share, spec.map_unmapped_as);
    if (spec.map_unmapped_share > 0.25)
      fmt::print("  warning: more than a quarter of the window is unmapped: check [map] unmapped_as (the terrain "
                 "and explore times of that area follow it) or choose a better-mapped window (sar-map shows it)\n");
  }
  int defaults = 0;
  for (int part = 0; part < 2; ++part) {
    const sarrt_host::PartSpec& ps = part == 0 ? spec.population : spec.injury;
    if (!ps.present) continue;
    std::string line;
    for (const auto& f : ps.fixed) {
      const bool dflt = !f.prior_mean_given || !f.prior_sd_given;
      defaults += dflt ? 1 : 0;
      line += fmt::format("{}{} ~ N({:g}, {:g}^2){}", line.empty() ? "" : ", ", f.name, f.prior.mean, f.prior.sd,
                          dflt ? (f.prior_mean_given || f.prior_sd_given ? " (partly default)" : " (default)") : "");
    }
    fmt::print("  priors, part {} ({}): {}\n", part, part == 0 ? "population + detection" : "injury", line);
  }
  if (defaults > 0)
    fmt::print("  note: {} coefficient prior(s) not given in the mission use the default N(0, 10^2): so wide a prior "
               "can make the first decisions' expected costs absurd until the first updates; give mean and sd\n",
               defaults);
}

int run(int argc, char** argv) {
  CLI::App app{"sar-precompute: mission.toml -> sarrt mission pack"};
  std::string mission, out, ordering, report_path, compare, profile = "both";
  int fixed = 6;
  sarrt_host::capture_defaults(app);
  app.add_option("mission", mission, "mission.toml");
  app.add_option("-o,--output", out, "output pack (.sarpack)");
  app.add_option("--ordering", ordering, "fill-reducing ordering (overrides the mission's)")
      ->check(CLI::IsMember({"amd", "metis", "best"}));
  app.add_option("--report", report_path, "also write the report as JSON");
  app.add_option("--compare", compare, "only compare AMD and METIS fill on an NXxNY lattice");
  app.add_option("--fixed", fixed, "fixed effects for --compare")->check(sarrt_host::within(0, 64));
  app.add_option("--profile", profile,
                 "capacity profile the pack must fit (cortex_m7, host), or both: only report")
      ->check(CLI::IsMember({"cortex_m7", "host", "both"}));
  sarrt_host::apply_cli_conventions(app, "sar-precompute");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!compare.empty()) return run_compare(compare, fixed);
  if (mission.empty() || out.empty()) {
    fmt::print(stderr, "sar-precompute: need a mission file and -o out.sarpack (see --help)\n");
    return 2;
  }

  sarrt_host::MissionSpec spec = sarrt_host::parse_mission_file(mission);
  if (!ordering.empty()) spec.ordering = ordering;
  sarrt_host::PackReport rep;
  const sarrt_host::PackBytes pack = sarrt_host::build_pack(spec, &rep);
  try {
    sarrt_host::check_pack(pack);  // what the device will do with it, before anything is written
  } catch (const Error& e) {
    throw Error(mission + ": " + e.what() + "; nothing written to " + out);
  }
  // Prior predictive checks ([checks] of mission.toml): refuse before writing
  // (after check_pack, which names the value the runtime would refuse).
  const sarrt_host::PriorPredictive prior = sarrt_host::prior_predictive(spec, pack);
  const std::vector<std::string> prior_bad = sarrt_host::prior_check_failures(spec, prior);
  if (!prior_bad.empty()) {
    fmt::print(stderr, "{}", sarrt_host::prior_predictive_text(spec, prior));
    std::string msg = mission + ": prior predictive check failed";
    for (const auto& b : prior_bad) msg += "\n  " + b;
    throw Error(msg + "\n  (fix the priors or state the range in [checks]; precompute/README.md)");
  }
  // Capacity profiles: which the pack fits, and why not.
  nlohmann::json profiles = nlohmann::json::object();
  std::vector<std::string> fit_lines;
  for (const sarrt::Capacity* cap : {&sarrt::kCortexM7Capacity, &sarrt::kHostCapacity}) {
    const std::vector<std::string> why = sarrt_host::profile_misfit(pack, *cap);
    std::string reasons;
    for (const auto& w : why) reasons += (reasons.empty() ? "" : "; ") + w;
    fit_lines.push_back(why.empty() ? fmt::format("  profile {}: fits (workspace <= {} bytes of RAM)", cap->name,
                                                  cap->workspace_bytes)
                                    : fmt::format("  profile {}: does not fit: {}", cap->name, reasons));
    profiles[cap->name] = {{"fits", why.empty()}, {"why_not", why}, {"workspace_bytes_max", cap->workspace_bytes}};
    if (profile == cap->name && !why.empty())
      throw Error(mission + ": pack does not fit the " + std::string(cap->name) + " profile: " + reasons +
                  "; nothing written to " + out);
  }
  sarrt_host::write_pack_file(out, pack);

  const long N = rep.cells;
  const auto q = sarrt_host::build_q_pattern(spec.nx, spec.ny, spec.width_m / spec.nx, spec.height_m / spec.ny);
  const Fill f = compare_fill(q);
  const double hx = spec.width_m / spec.nx, hy = spec.height_m / spec.ny;
  fmt::print("mission '{}': {} x {} = {} cells of {:.1f} x {:.1f} m, {} covariates\n", spec.name, spec.nx, spec.ny, N,
             hx, hy, spec.cov.size());
  print_map_and_priors(spec, hx, hy);
  fmt::print("  nnz(Q) lower triangle: {}\n", rep.nnz_q);
  fmt::print("  ordering ({}): chose {}; field-block nnz(L) AMD {} vs METIS {}\n", spec.ordering, rep.ordering[0],
             f.amd, f.metis);
  nlohmann::json parts = nlohmann::json::array();
  for (int part = 0; part < 2; ++part) {
    const sarrt_host::PartSpec& ps = part == 0 ? spec.population : spec.injury;
    if (!ps.present) {
      fmt::print("  part {} (injury): absent (persons-only mission)\n", part);
      continue;
    }
    const long p = static_cast<long>(ps.fixed.size());
    std::string names;
    for (const auto& fx : ps.fixed) names += (names.empty() ? "" : " ") + fx.name;
    fmt::print("  part {} ({}): n = {} ({} fixed: {})\n", part, part == 0 ? "Poisson" : "binomial", N + p, p, names);
    fmt::print("    nnz(L) = {} (AMD {}, METIS {}), {:.2f} MFLOP per numeric LDL'\n", rep.nnz_l[static_cast<size_t>(part)],
               full_nnz(f.amd, N, p), full_nnz(f.metis, N, p), rep.flops[static_cast<size_t>(part)] / 1e6);
    parts.push_back({{"part", part},
                     {"likelihood", part == 0 ? "poisson" : "binomial"},
                     {"n_latent", N + p},
                     {"n_fixed", p},
                     {"nnz_l", rep.nnz_l[static_cast<size_t>(part)]},
                     {"nnz_l_amd", full_nnz(f.amd, N, p)},
                     {"nnz_l_metis", full_nnz(f.metis, N, p)},
                     {"flops", rep.flops[static_cast<size_t>(part)]},
                     {"ordering", rep.ordering[static_cast<size_t>(part)]}});
  }
  fmt::print("{}", sarrt_host::prior_predictive_text(spec, prior));
  fmt::print("  pack: {} bytes -> {}\n", rep.pack_bytes, out);
  for (const auto& l : fit_lines) fmt::print("{}\n", l);
  if (rep.workspace_bytes > 0)
    fmt::print("  sizeof(sarrt::Workspace) of this build: {} bytes (pack + workspace = {:.2f} MiB)\n",
               rep.workspace_bytes, static_cast<double>(rep.workspace_bytes + rep.pack_bytes) / (1024.0 * 1024.0));
  if (!report_path.empty()) {
    const nlohmann::json j = {{"mission", spec.name},
                              {"nx", spec.nx},
                              {"ny", spec.ny},
                              {"cells", rep.cells},
                              {"nnz_q", rep.nnz_q},
                              {"ordering_requested", spec.ordering},
                              {"field_nnz_l_amd", f.amd},
                              {"field_nnz_l_metis", f.metis},
                              {"parts", parts},
                              {"pack_bytes", rep.pack_bytes},
                              {"workspace_bytes", rep.workspace_bytes},
                              {"profiles", profiles},
                              {"flops_formula", "sum_j c_j (c_j + 2), c_j = strictly-lower count of column j"}};
    sarrt_host::write_file_atomic(report_path, j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sar-precompute: error: %s\n", sarrt_host::failure_message(e, argc, argv).c_str());
    return 1;
  }
}
