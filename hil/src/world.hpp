// hil/src/world.hpp: scenarios and the world truth (host only).
//
// A scenario file (hil/scenarios/*.toml, format in hil/README.md) names the
// map mission, the sites (Gaussian bumps), the truth model with the
// distributions its parameters are drawn from per replicate, and the
// covariates of the model the runtime gets (MODEL.md 7, Table 1). The truth
// is drawn at the level of persons (MODEL.md 2, 7): Gaussian fields sampled
// exactly from the GMRF Q(theta) of MODEL.md 3 by a sparse Cholesky factor
// (Eigen SimplicialLLT, AMD), persons per cell ~ Poisson(A_c lambda_c), each
// detectable with probability r_c and injured with probability q_c. The
// world has its own RNG (std::mt19937_64 seeded per replicate); the runtime
// only ever sees the observations.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "sarrt_host/mission.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace sarrt_hil {

/// A parameter distribution: fixed value, normal, uniform or log-uniform.
struct Dist {
  enum Kind { kFixed, kNormal, kUniform, kLogUniform } kind = kFixed;
  double a = 0, b = 0;  ///< fixed: a; normal: mean a, sd b; (log)uniform: [a, b]
  double draw(std::mt19937_64& rng) const;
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
  struct Site { std::string name; double x_m, y_m, width_m; };
  std::vector<Site> sites;
  Dist total_persons;      ///< expected persons in the region: calibrates the population intercept
  TruthPart population, detection, injury;
  ModelPart m_population, m_detection, m_injury;
  bool m_injury_present = true;
  sarrt_host::PcPrior m_pc_population, m_pc_injury;
};

/// Parses a scenario file. Throws sarrt_host::Error naming file and key.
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
/// appends the sites and builds the model pack. Throws on error.
ScenarioSetup setup_scenario(const Scenario& sc, const sarrt_host::MissionSpec* map_cache = nullptr);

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

/// Samples x ~ N(0, Q(theta)^-1) on an nx x ny lattice (MODEL.md 3) by a
/// sparse Cholesky factor of Q. k samples, each of nx*ny values.
std::vector<std::vector<double>> sample_gmrf(int nx, int ny, double hx, double hy, double rho, double sigma,
                                             int k, std::mt19937_64& rng);
/// Dense Q(theta) (row-major nx*ny squared) for small reference tests.
std::vector<double> dense_q(int nx, int ny, double hx, double hy, double rho, double sigma);

}  // namespace sarrt_hil
