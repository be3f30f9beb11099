// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/fit_csv.hpp: the library behind `sar-fit` (host only).
//
// A lattice data set (cells.csv) -> mission pack (build_pack) -> the same rt
// inference the device runs (sarrt::laplace_fit, to convergence, from
// scratch) -> a FitResult and its JSON. The CLI (tools/sar-fit.cpp) and the
// tests (tests/test_host_fit.cpp) both call fit_lattice(), so what is tested
// is what users run. See tools/README_sar-fit.md for the CSV format, the
// options and the JSON schema.
//
// Host code: allocates; every failure is a sarrt_host::Error whose message
// names the source and line (and column) of the CSV, or the option.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sarrt_host/mission.hpp"

namespace sarrt_host {

/// What the CSV must provide besides the fixed columns i, j, visited, n, m, E.
struct FitCsvNeeds {
  std::vector<std::string> covariates;  ///< columns that must exist and be finite numbers in every row
  bool need_m = true;                   ///< m required (non-empty) where visited = 1 (injury fitted)
  bool need_E = true;                   ///< E required where visited = 1 (population fitted)
};

/// The parsed data set: one entry per cell c = i + nx*j.
struct FitTable {
  int nx = 0, ny = 0;                    ///< max i + 1, max j + 1
  std::vector<std::string> cov_names;    ///< the needed covariates, in FitCsvNeeds order
  std::vector<std::vector<double>> cov;  ///< cov[k][c]
  std::vector<std::uint8_t> visited;     ///< [N]
  std::vector<double> n, m, E;           ///< [N]; 0 where not visited (m: 0 where empty)
  std::vector<std::uint8_t> has_m;       ///< [N] 1 if m was given
  std::vector<int> line;                 ///< [N] CSV line of each cell (for messages)
  std::string source;                    ///< the file (or source name) it was parsed from, for messages
  int n_visited() const;
};

/// Parses cells.csv text. `source` names it in messages ("<source>:<line>:
/// column '<col>': ..."). Header (first non-comment line) names the columns,
/// in any order: i, j, visited, n, m, E, then covariates; extra columns are
/// ignored. Fields may be double-quoted; "" and NA are empty; lines that are
/// blank or start with '#' are skipped; CRLF is accepted. Errors: missing
/// header or column, duplicate column name, wrong field count, non-numeric or
/// non-finite value, i/j/visited/n/m not integers, visited not 0/1, i or j < 0,
/// duplicate cell, missing cell (the lattice is max i+1 x max j+1), visited
/// with empty n (or m, E when needed), n < 0, m < 0, m > n,
/// counts above 1e6, E < 0, E = 0 with n > 0, n or m given for an unvisited
/// cell, an empty needed covariate.
FitTable parse_fit_csv(const std::string& text, const std::string& source, const FitCsvNeeds& needs);
/// Reads and parses the file at `path` (messages name the path).
FitTable read_fit_csv(const std::string& path, const FitCsvNeeds& needs);

/// Which parts to fit.
enum class FitPart { kPopulation, kInjury, kBoth };

/// The model and the run: what the sar-fit options set.
struct FitOptions {
  double hx = 0.0, hy = 0.0;                  ///< cell size (> 0; rho is in these units)
  std::vector<std::string> population;        ///< covariates of log lambda (with intercept)
  std::vector<std::string> detection;         ///< covariates of log r (no intercept)
  std::vector<std::string> injury;            ///< covariates of logit q (with intercept)
  /// Prior overrides "<name>" or "<part>.<name>" (part: population, injury;
  /// detection covariates belong to population) -> N(mean, sd²). Default N(0, 10²).
  std::map<std::string, CoefPrior> priors;
  bool pc_prior = true;
  double rho0 = 0.0;                          ///< 0: three cell widths, 3 max(hx, hy)
  double p_rho = 0.05, sigma0 = 2.0, p_sigma = 0.05;
  double rho_init = 0.0, sigma_init = 1.0;    ///< initial theta (rho_init 0: 2 rho0)
  FitPart part = FitPart::kBoth;
  int max_eb_steps = 0;                       ///< 0: laplace_fit_options default
  double eb_grad_tol = 0.0;                   ///< 0: default
  std::string ordering = "best";
  /// Also the skewness-corrected marginal means (R-INLA strategy =
  /// "simplified.laplace"; sarrt/marginals.hpp), written beside the plain ones.
  bool simplified_laplace = false;
  /// Also the marginals with theta integrated over a central composite
  /// design around the EB mode (R-INLA int.strategy = "ccd";
  /// sarrt::laplace_integrate_theta), with the corrected means at every
  /// design point if simplified_laplace.
  bool int_ccd = false;
};

/// The CSV columns the options need (covariates of the fitted parts).
FitCsvNeeds fit_needs(const FitOptions& opt);

/// Parses a --prior value "NAME=MEAN,SD" into (NAME, prior). Throws Error
/// on bad syntax, sd <= 0, or mean / sd beyond +-1e3 (the pack's limit).
std::pair<std::string, CoefPrior> parse_prior_option(const std::string& s);

struct FitFixed {
  std::string name;   ///< "intercept" or covariate
  std::string role;   ///< intercept, population, detection, injury
  int cov = -1;       ///< column of FitTable::cov, -1 for the intercept
  CoefPrior prior;
  double mode = 0.0, sd = 0.0;
};

/// Result of one part (docs/model.md 4 at the EB estimate of theta).
struct FitPartResult {
  std::string name;          ///< "population" or "injury"
  std::string likelihood;    ///< "poisson" or "binomial"
  std::string outcome;       ///< "converged" or "iteration_cap"
  bool pc_prior = true;
  double rho0 = 0, p_rho = 0, sigma0 = 0, p_sigma = 0;
  double theta[2] = {0, 0};  ///< log rho, log sigma
  double rho = 0, sigma = 0, kappa = 0, tau = 0;
  double log_ml = 0;         ///< Laplace log p(y|theta), every constant included
  double log_prior = 0;      ///< log pi(theta) on the theta scale (Jacobian included); 0 without prior
  double grad[2] = {0, 0};   ///< d(log_ml + log_prior)/dtheta at theta
  double hess[3] = {0, 0, 0};
  std::vector<FitFixed> fixed;
  std::vector<double> field_mode, field_sd;  ///< [N]
  std::vector<double> eta_mean, eta_sd;      ///< [N] Gaussian (plain Laplace) at the EB theta
  std::vector<double> eta_mean_sla;          ///< [N] simplified-Laplace means at the EB theta (if asked)
  /// [N] with eta_mean_sla: third cumulants of eta_c (laplace_third_cumulants,
  /// selected inverse) and the 5 % / 95 % quantiles of the skew-normal with
  /// the corrected mean, the Gaussian variance and that cumulant.
  std::vector<double> eta_kappa3_sla, eta_q05_sla, eta_q95_sla;
  std::vector<double> eta_mean_ccd, eta_sd_ccd;  ///< [N] theta integrated (if asked)
  struct DesignPoint {
    double theta[2];
    double objective;  ///< log_ml + log_prior
    double weight;
  };
  std::vector<DesignPoint> ccd;              ///< the design of the theta integration (if asked)
  int ccd_factorizations = 0, ccd_selinvs = 0;
  int newton_iterations = 0, eb_steps = 0, eb_accepted = 0, factorizations = 0, selinvs = 0;
  double seconds = 0;        ///< wall time of laplace_fit
  int n_visited = 0;
};

struct FitResult {
  int nx = 0, ny = 0;
  double hx = 0, hy = 0;
  int n_visited = 0;
  long nnz_l[2] = {0, 0};
  std::vector<FitPartResult> parts;   ///< the fitted parts, population first
  double pack_seconds = 0;            ///< build_pack (ordering + symbolic)
};

/// The MissionSpec build_pack gets (fixed effects of part 0: intercept,
/// population, detection covariates; of part 1: intercept, injury
/// covariates). Throws Error on bad options (cell size, unused --prior
/// names) and on covariates outside +-1e3 (the pack's limit, naming the
/// line); build_pack checks the rest (shared covariates, capacities).
MissionSpec fit_mission_spec(const FitTable& t, const FitOptions& opt);

/// Fits the requested parts with sarrt::laplace_fit (rt code, from scratch,
/// to convergence). Poisson exposure is the CSV's E as given; binomial
/// trials are n. Throws Error on bad options or a numerical failure.
FitResult fit_lattice(const FitTable& t, const FitOptions& opt);

/// The JSON document of tools/README_sar-fit.md.
nlohmann::ordered_json fit_result_json(const FitResult& r);

}  // namespace sarrt_host
