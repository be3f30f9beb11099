// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/mission.hpp: the in-memory mission description (host only).
//
// A MissionSpec is what mission.toml (plus its covariate sources) becomes
// after parsing; build_pack() turns it into a mission pack. Host code: may
// allocate and throw (sarrt_host::Error, with a message naming file and key).
#pragma once
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace sarrt_host {

/// Every host-side failure: the message names the file, key or line.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Gaussian prior N(mean, sd^2) of one fixed effect (docs/model.md 3).
struct CoefPrior {
  double mean = 0.0;
  double sd = 10.0;
};

/// One fixed effect: a covariate column (by name) or the intercept.
struct FixedSpec {
  std::string name;          ///< "intercept" or a covariate name
  bool intercept = false;    ///< true: x = 1
  int role = 0;              ///< sarrt::FixedRole value
  CoefPrior prior;
  bool prior_mean_given = false, prior_sd_given = false;  ///< false: the default of CoefPrior (reported)
};

/// PC prior of a field (docs/model.md 3). enabled=false: flat (not recommended).
struct PcPrior {
  bool enabled = true;
  double rho0 = 240.0, p_rho = 0.05;    ///< P(rho < rho0) = p_rho (metres)
  double sigma0 = 2.0, p_sigma = 0.05;  ///< P(sigma > sigma0) = p_sigma
};

/// One latent Gaussian model part (docs/model.md 2): its fixed effects (in
/// order: population/injury intercept first if any, then betas) and field.
struct PartSpec {
  bool present = true;
  std::vector<FixedSpec> fixed;
  PcPrior pc;
  double log_rho_init = 0.0;    ///< 0 = take log(rho0 * 2)
  double log_sigma_init = 0.0;  ///< 0 = take log(1)
};

/// [checks] of mission.toml: ranges for the prior predictive medians
/// (sarrt_host/prior_check.hpp; sar-precompute refuses a mission outside them).
struct PriorChecks {
  bool enabled = true;
  int samples = 1000;
  std::uint64_t seed = 1;
  double persons_min = 1.0, persons_max = 1.0e5;  ///< expected persons in the region
  double targets_min = 0.1, targets_max = 1.0e5;  ///< expected detectable targets (the belief's total)
  double max_share = 0.5;                         ///< largest single-cell share of the persons
  double max_belief_ratio = 10.0;  ///< device prior belief total / targets median within [1/r, r]
};

/// The whole mission.
struct MissionSpec {
  std::string name = "mission";
  int nx = 0, ny = 0;
  double width_m = 0, height_m = 0;     ///< region W x H
  double origin_x = 0, origin_y = 0;    ///< south-west corner, map CRS (metadata)
  int epsg = 0;
  int start_cell = 0;
  double speed_mps = 10.0;
  /// Covariates: names and values, cov[k][c] for cell c = j*nx + i.
  std::vector<std::string> cov_names;
  std::vector<std::vector<double>> cov;
  /// Terrain fractions B,R,W,F,G per cell (sum to 1 after normalization).
  std::array<std::vector<double>, 5> terrain;
  /// Explore minutes per terrain class (docs/model.md 6 defaults).
  std::array<double, 5> explore_min = {1.0, 0.5, 0.75, 2.0, 0.5};
  PartSpec population;          ///< part 0: Poisson (population + detection fixed effects)
  PartSpec injury;              ///< part 1: binomial; present=false in persons-only missions
  std::string ordering = "best";  ///< "amd", "metis" or "best" (less fill)
  PriorChecks checks;           ///< [checks]
  /// From a [map] (for the report): share of the window's area covered by no
  /// map class (-1: no map) and the class it was counted as ("none": left out).
  double map_unmapped_share = -1;
  std::string map_unmapped_as;
  std::string map_source;  ///< [map] source: "osm", "classes", "fractions"; "" without a map
};

/// Figures printed by sar-precompute and returned by build_pack.
struct PackReport {
  int cells = 0;
  long nnz_q = 0;                 ///< lower triangle incl. diagonal
  std::array<long, 2> nnz_l{};    ///< strictly lower, per part
  std::array<double, 2> flops{};  ///< per numeric factorization, per part
  std::array<std::string, 2> ordering;  ///< chosen ("amd" / "metis")
  long pack_bytes = 0;
  long workspace_bytes = 0;       ///< sizeof(sarrt::Workspace) of this build
};

}  // namespace sarrt_host
