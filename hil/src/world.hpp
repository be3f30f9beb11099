// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/src/world.hpp: scenarios and the world truth (host only).
//
// A scenario file (hil/scenarios/*.toml, format in docs/scenarios.md) names
// the map mission, the sites (Gaussian bumps), the truth model with the
// distributions its parameters are drawn from per replicate, and the
// covariates of the model the runtime gets (docs/model.md 7, Table 1). The truth
// is drawn at the level of persons (docs/model.md 2, 7): Gaussian fields sampled
// exactly from the GMRF Q(theta) of docs/model.md 3 by a sparse Cholesky factor
// (Eigen SimplicialLLT, AMD), persons per cell ~ Poisson(A_c lambda_c), each
// detectable with probability r_c and injured with probability q_c. The
// world has its own RNG; the runtime only ever sees the observations.
//
// Reproducibility: the engine is std::mt19937_64 (its output sequence is
// fixed by the C++ standard) and every variate is drawn by the samplers
// below, not by <random>'s distributions (whose algorithms the standard
// leaves to the library), so a world depends only on (scenario name,
// replicate, world seed) and the map, on every standard library.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "sarrt_host/mission.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace sarrt_hil {

using Rng = std::mt19937_64;

/// Samplers (docs/scenarios.md "Random numbers"), each a fixed function of
/// the engine's 64-bit outputs:
/// uniform01: (x >> 11) * 2^-53, in [0, 1) (one output);
double uniform01(Rng& rng);
/// standard normal by Marsaglia's polar method (pairs of uniform01 mapped to
/// [-1, 1), rejected outside the unit disc; one of the pair is returned, the
/// other discarded, so each call is independent of the previous ones);
double standard_normal(Rng& rng);
/// Poisson(mean) by inversion (sequential search from 0) on chunks of mean
/// at most 256 whose counts are summed, so exp(-chunk) never underflows.
/// O(mean) outputs. mean must be finite and >= 0 (0 gives 0).
std::int64_t poisson(Rng& rng, double mean);

/// The seed of replicate `replicate`'s world of the scenario named `name`
/// under the base `world_seed`, for redraw `attempt` (0 first): splitmix64
/// over FNV-1a-64(name), then world_seed, replicate and attempt. It does not
/// depend on which other scenarios a tool runs or in which order.
std::uint64_t world_seed_of(const std::string& name, int replicate, std::uint64_t world_seed, int attempt);

/// Largest expected number of persons a scenario may ask for
/// (truth.total_persons): the draw costs O(persons).
inline constexpr double kMaxTotalPersons = 1e7;

/// A parameter distribution: fixed value, normal, uniform or log-uniform.
struct Dist {
  enum Kind { kFixed, kNormal, kUniform, kLogUniform } kind = kFixed;
  double a = 0, b = 0;  ///< fixed: a; normal: mean a, sd b; (log)uniform: [a, b]
  double draw(Rng& rng) const;  ///< by the samplers above
  double lowest() const;        ///< fixed a; normal mean - 6 sd; (log)uniform a
  double highest() const;       ///< fixed a; normal mean + 6 sd; (log)uniform b
};

/// A field's hyperparameter distributions (range rho in metres, marginal sd).
struct FieldDist {
  bool present = false;
  Dist rho_m, sigma;
};

/// One truth linear predictor: intercept + sum beta_k x_k + field.
struct TruthPart {
  bool present = false;
  bool has_intercept = false;
  Dist intercept;
  std::vector<std::pair<std::string, Dist>> coef;  ///< covariate name -> beta distribution
  FieldDist field;
};

/// The model's use of covariates for one part (names, priors).
struct ModelPart {
  std::vector<sarrt_host::FixedSpec> fixed;  ///< intercept (if any) first, as in mission.toml
  bool field = true;
};

struct Scenario {
  std::string name;        ///< "A".."D"
  std::string title;
  std::string path;        ///< the scenario file
  std::string map_mission; ///< mission file of the map (absolute)
  bool persons_only = false;
  int replicates = 15;
  struct Site { std::string name; double x_m, y_m, width_m; int line; };  ///< line in the file (errors)
  std::vector<Site> sites;
  Dist total_persons;      ///< expected persons in the region: calibrates the population intercept
  TruthPart population, detection, injury;
  ModelPart m_population, m_detection, m_injury;
  bool m_injury_present = true;
  sarrt_host::PcPrior m_pc_population, m_pc_injury;
};

/// Parses a scenario file as strictly as mission.toml: unknown keys (at any
/// level), wrong types, non-finite or out-of-range values are errors.
/// Throws sarrt_host::Error "<file>:<line>: key '<a.b.c>': <what>".
Scenario load_scenario(const std::string& path);

/// The map and every covariate the truth or the model can use (map columns
/// plus the scenario's sites), and the model's mission spec and pack.
struct ScenarioSetup {
  Scenario sc;
  sarrt_host::MissionSpec map;         ///< map mission with the sites appended as covariates
  sarrt_host::MissionSpec model;       ///< what the device gets (only the model's covariates)
  sarrt_host::PackBytes pack;
  std::vector<double> explore_time;    ///< T_c (minutes) from the pack
};

/// Loads the map mission (once per process is enough: it is the slow part),
/// appends the sites and builds the model pack. Throws on error, also for a
/// site outside the map's region (file, line and key named).
ScenarioSetup setup_scenario(const Scenario& sc, const sarrt_host::MissionSpec* map_cache = nullptr);

/// Writes the map facts a picture needs (tools/plot_maps.py) as JSON: the
/// scenario and mission names, lattice, cell size, origin and CRS, the map
/// source and its attribution ("© OpenStreetMap contributors" for OSM
/// data), the sites, and the terrain fractions per cell. Throws on error.
void write_map_json(const std::string& path, const ScenarioSetup& s);

/// The truth of one replicate. Arrays have N = nx*ny entries.
struct World {
  int nx = 0, ny = 0;
  double hx = 0, hy = 0, area_km2 = 0;
  bool persons_only = false;
  std::vector<double> lambda, r, q;         ///< per km², probabilities
  std::vector<double> xi_pop, xi_inj;       ///< sampled fields (0 if absent)
  std::vector<int> persons, detectable, detectable_injured, injured;
  std::vector<double> expected_target;      ///< A_c lambda_c r_c q_c (persons only: A_c lambda_c r_c)
  double total_target = 0;                  ///< detectable injured (persons only: detectable persons)
  std::vector<std::pair<std::string, double>> params;  ///< drawn parameters, for the record
  int target(int c) const { return persons_only ? detectable[c] : detectable_injured[c]; }
};

/// Draws a replicate's truth with its own RNG seeded by `seed`.
World draw_world(const ScenarioSetup& s, std::uint64_t seed);

/// The world of replicate `replicate` (>= 0) as every tool draws it:
/// draw_world with world_seed_of(scenario name, replicate, world_seed,
/// attempt), redrawn (attempt + 1) while it has fewer than 10 targets so
/// that "half of them" is a meaningful measure, at most 50 redraws.
World replicate_world(const ScenarioSetup& s, int replicate, std::uint64_t world_seed = 0);

/// The planner seed sar-experiment uses for a replicate (sar-hil's default).
inline std::uint64_t replicate_planner_seed(int replicate) { return 1 + static_cast<std::uint64_t>(replicate); }

/// Samples x ~ N(0, Q(theta)^-1) on an nx x ny lattice (docs/model.md 3) by a
/// sparse Cholesky factor of Q. k samples, each of nx*ny values.
std::vector<std::vector<double>> sample_gmrf(int nx, int ny, double hx, double hy, double rho, double sigma,
                                             int k, Rng& rng);
/// Dense Q(theta) (row-major nx*ny squared) for small reference tests.
std::vector<double> dense_q(int nx, int ny, double hx, double hy, double rho, double sigma);

}  // namespace sarrt_hil
