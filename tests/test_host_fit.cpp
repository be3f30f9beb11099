// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-fit's library (sarrt_host/fit_csv.hpp): CSV parsing and its errors,
// option handling, and an end-to-end fit of a 6 x 5 data set checked against
// the dense oracle (support/dense_laplace) at the fitted theta. The oracle is
// built here from the CSV table and the options alone (its own Laplacian,
// design matrix and priors), not from the pack.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dense_laplace.hpp"
#include "mcmc_oracle.hpp"
#include "sarrt_host/fit_csv.hpp"
#include "sarrt_host/mission.hpp"

namespace {

using sarrt_host::Error;
using sarrt_host::FitCsvNeeds;
using sarrt_host::FitTable;

const char* kHeader = "i,j,visited,n,m,E,building\n";

// A valid 2 x 2 table; `rows` replaces its data lines when given.
std::string csv2x2(const std::string& rows = "") {
  return std::string(kHeader) +
         (rows.empty() ? "0,0,1,3,1,0.5,0.2\n1,0,0,,,,0.4\n0,1,1,0,0,1,0.1\n1,1,0,,,,0.0\n" : rows);
}

FitCsvNeeds needs_building(bool need_m = true, bool need_E = true) {
  FitCsvNeeds n;
  n.covariates = {"building"};
  n.need_m = need_m;
  n.need_E = need_E;
  return n;
}

// Expects parse_fit_csv to throw an Error whose message contains every part.
void expect_csv_error(const std::string& text, const std::vector<std::string>& parts,
                      const FitCsvNeeds& needs = needs_building()) {
  try {
    (void)sarrt_host::parse_fit_csv(text, "cells.csv", needs);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

TEST(FitCsv, ParsesAValidTable) {
  const FitTable t = sarrt_host::parse_fit_csv(csv2x2(), "cells.csv", needs_building());
  EXPECT_EQ(t.nx, 2);
  EXPECT_EQ(t.ny, 2);
  EXPECT_EQ(t.n_visited(), 2);
  ASSERT_EQ(t.cov.size(), 1u);
  EXPECT_EQ(t.cov[0], (std::vector<double>{0.2, 0.4, 0.1, 0.0}));
  EXPECT_EQ(t.n, (std::vector<double>{3, 0, 0, 0}));
  EXPECT_EQ(t.m, (std::vector<double>{1, 0, 0, 0}));
  EXPECT_EQ(t.E, (std::vector<double>{0.5, 0, 1, 0}));
  EXPECT_EQ(t.line, (std::vector<int>{2, 3, 4, 5}));
}

TEST(FitCsv, AcceptsQuotesCrlfCommentsNaAnyOrderAndExtraColumns) {
  const std::string text =
      "# comment\r\n\"E\",\"visited\",\"building\",\"j\",\"i\",\"m\",\"n\",\"id\"\r\n"
      "NA,0,0.0,1,1,NA,NA,\"d, e\"\r\n\r\n# another\n0.5,1,0.2,0,0,1,3,a\n"
      "NA,0,0.4,0,1,,,b\n1,1,0.1,1,0,0,0,c\n";
  const FitTable t = sarrt_host::parse_fit_csv(text, "cells.csv", needs_building());
  EXPECT_EQ(t.nx, 2);
  EXPECT_EQ(t.ny, 2);
  EXPECT_EQ(t.cov[0], (std::vector<double>{0.2, 0.4, 0.1, 0.0}));
  EXPECT_EQ(t.n, (std::vector<double>{3, 0, 0, 0}));
  EXPECT_EQ(t.E, (std::vector<double>{0.5, 0, 1, 0}));
  EXPECT_EQ(t.visited, (std::vector<std::uint8_t>{1, 0, 1, 0}));
  EXPECT_EQ(t.line[3], 3);
}

TEST(FitCsv, HeaderErrors) {
  expect_csv_error("", {"cells.csv", "no header"});
  expect_csv_error("# only a comment\n", {"no header"});
  expect_csv_error(std::string(kHeader), {"no data rows"});
  expect_csv_error("i,j,visited,n,m,building\n0,0,0,,,1\n", {"cells.csv:1:", "missing column 'E'"});
  expect_csv_error("i,visited,n,m,E,building\n0,0,,,,1\n", {"cells.csv:1:", "missing column 'j'"});
  expect_csv_error("i,j,visited,n,m,E\n0,0,0,,,\n", {"cells.csv:1:", "missing column 'building'"});
  expect_csv_error("i,j,visited,n,m,E,building,n\n", {"cells.csv:1:", "duplicate column 'n'"});
  expect_csv_error("i,j,,n,m,E,building\n", {"cells.csv:1:", "header field 3 is empty"});
  expect_csv_error("\"i,j,visited\n", {"cells.csv:1:", "unterminated quote"});
}

TEST(FitCsv, ValueErrorsNameLineAndColumn) {
  const std::string ok1 = "1,0,0,,,,0.4\n0,1,1,0,0,1,0.1\n1,1,0,,,,0.0\n";
  auto bad_first = [&](const std::string& row, const std::vector<std::string>& parts) {
    expect_csv_error(csv2x2(row + "\n" + ok1), parts);
  };
  bad_first("0,0,1,3,1,0.5", {"cells.csv:2:", "6 fields, the header has 7"});
  bad_first("0,0,1,3,1,0.5,0.2,9", {"cells.csv:2:", "8 fields"});
  bad_first("0,0,1,three,1,0.5,0.2", {"cells.csv:2:", "column 'n'", "'three' is not a number"});
  bad_first("0,0,1,3,1,0.5,abc", {"cells.csv:2:", "column 'building'", "not a number"});
  bad_first("0,0,1,3,1,0.5,", {"cells.csv:2:", "column 'building'", "empty value"});
  bad_first("0,0,1,3,1,0.5,inf", {"cells.csv:2:", "column 'building'", "not finite"});
  bad_first("0,0,1,3,1,nan,0.2", {"cells.csv:2:", "column 'E'", "not finite"});
  bad_first("0,0,1,3.5,1,0.5,0.2", {"cells.csv:2:", "column 'n'", "not an integer"});
  bad_first("0,0,1,3,1x,0.5,0.2", {"cells.csv:2:", "column 'm'", "not a number"});
  bad_first("0.5,0,1,3,1,0.5,0.2", {"cells.csv:2:", "column 'i'", "not an integer"});
  bad_first("0,-1,1,3,1,0.5,0.2", {"cells.csv:2:", "column 'j'", "[0, 65535]"});
  bad_first("0,0,2,3,1,0.5,0.2", {"cells.csv:2:", "column 'visited'", "0 or 1"});
  bad_first("0,0,1,3,4,0.5,0.2", {"cells.csv:2:", "column 'm'", "m > n"});
  bad_first("0,0,1,-3,0,0.5,0.2", {"cells.csv:2:", "column 'n'", "n < 0"});
  bad_first("0,0,1,3,-1,0.5,0.2", {"cells.csv:2:", "column 'm'", "m < 0"});
  bad_first("0,0,1,2000000,1,0.5,0.2", {"cells.csv:2:", "column 'n'", "n > 1e6"});
  bad_first("0,0,1,,1,0.5,0.2", {"cells.csv:2:", "column 'n'", "visited = 1 needs n"});
  bad_first("0,0,1,NA,1,0.5,0.2", {"cells.csv:2:", "column 'n'", "visited = 1 needs n"});
  bad_first("0,0,1,3,,0.5,0.2", {"cells.csv:2:", "column 'm'", "injury part needs m"});
  bad_first("0,0,1,3,1,,0.2", {"cells.csv:2:", "column 'E'", "population part needs E"});
  bad_first("0,0,1,3,1,-0.5,0.2", {"cells.csv:2:", "column 'E'", "E < 0"});
  bad_first("0,0,1,3,1,0,0.2", {"cells.csv:2:", "column 'E'", "E = 0 with n > 0"});
  bad_first("0,0,0,3,,,0.2", {"cells.csv:2:", "column 'n'", "unvisited"});
  bad_first("0,0,0,,1,,0.2", {"cells.csv:2:", "column 'm'", "unvisited"});
}

TEST(FitCsv, DuplicateAndMissingCells) {
  expect_csv_error(csv2x2("0,0,1,3,1,0.5,0.2\n1,0,0,,,,0.4\n0,1,1,0,0,1,0.1\n0,0,0,,,,0.0\n"),
                   {"cells.csv:5:", "duplicate cell (i = 0, j = 0)", "first on line 2"});
  expect_csv_error(csv2x2("0,0,1,3,1,0.5,0.2\n1,0,0,,,,0.4\n0,1,1,0,0,1,0.1\n"),
                   {"cells.csv", "missing cell (i = 1, j = 1)", "2 x 2"});
  expect_csv_error(csv2x2("0,0,1,3,1,0.5,0.2\n1,0,0,,,,0.4\n0,1,1,0,0,1,0.1\n1,1,0,,,,0\n3,0,0,,,,0\n"),
                   {"missing cell (i = 2, j = 0)", "4 x 2"});
}

TEST(FitCsv, WhatIsRequiredDependsOnTheFittedParts) {
  // Population only: m may be empty, injury covariates are not read.
  auto t = sarrt_host::parse_fit_csv(csv2x2("0,0,1,3,,0.5,0.2\n1,0,0,,,,0.4\n0,1,1,0,0,1,0.1\n1,1,0,,,,0\n"),
                                     "cells.csv", needs_building(false, true));
  EXPECT_EQ(t.has_m[0], 0);
  // Injury only: E may be empty, and E = 0 with n > 0 is fine (not used).
  t = sarrt_host::parse_fit_csv(csv2x2("0,0,1,3,1,,0.2\n1,0,0,,,,0.4\n0,1,1,2,0,0,0.1\n1,1,0,,,,0\n"), "cells.csv",
                                needs_building(true, false));
  EXPECT_EQ(t.n[2], 2);
  expect_csv_error(csv2x2(), {"reserved column"}, [] {
    FitCsvNeeds n;
    n.covariates = {"E"};
    return n;
  }());
}

TEST(FitCsv, MissingFileIsAnError) {
  EXPECT_THROW((void)sarrt_host::read_fit_csv("/nonexistent/cells.csv", needs_building()), Error);
}

TEST(FitOptions, PriorOption) {
  auto p = sarrt_host::parse_prior_option("building=2,1");
  EXPECT_EQ(p.first, "building");
  EXPECT_EQ(p.second.mean, 2.0);
  EXPECT_EQ(p.second.sd, 1.0);
  p = sarrt_host::parse_prior_option("injury.intercept=-2.5, 3");
  EXPECT_EQ(p.first, "injury.intercept");
  EXPECT_EQ(p.second.mean, -2.5);
  EXPECT_EQ(p.second.sd, 3.0);
  for (const char* bad : {"building", "=1,2", "building=1", "building=x,1", "building=1,0", "building=1,-2",
                          "building=1,2,3", "building=0,1e4", "building=-2e3,1"})
    EXPECT_THROW(sarrt_host::parse_prior_option(bad), Error) << bad;
}

TEST(FitOptions, BadModelsAreRefused) {
  const FitTable t = sarrt_host::parse_fit_csv(csv2x2(), "cells.csv", needs_building());
  sarrt_host::FitOptions o;
  o.hx = o.hy = 10.0;
  o.population = {"building"};
  o.detection = {"building"};  // shared with population (docs/model.md 2)
  EXPECT_THROW((void)sarrt_host::fit_lattice(t, o), Error);
  o.detection.clear();
  o.priors["roads"] = {0.0, 1.0};  // no such coefficient
  EXPECT_THROW((void)sarrt_host::fit_mission_spec(t, o), Error);
  o.priors.clear();
  o.priors["population.building"] = {1.0, 2.0};
  o.priors["injury.intercept"] = {-1.0, 3.0};  // injury not configured with covariates, intercept exists
  o.priors["intercept"] = {0.0, 1e4};           // beyond the pack's limit
  EXPECT_THROW((void)sarrt_host::fit_mission_spec(t, o), Error);
  o.priors.erase("intercept");
  const auto spec = sarrt_host::fit_mission_spec(t, o);
  EXPECT_EQ(spec.population.fixed[1].prior.mean, 1.0);
  EXPECT_EQ(spec.injury.fixed[0].prior.sd, 3.0);
  o.hx = 0.0;
  EXPECT_THROW((void)sarrt_host::fit_mission_spec(t, o), Error);
  // Covariates beyond the pack's +-1e3 limit: a clear error naming the line.
  o.hx = 10.0;
  FitTable big = t;
  big.cov[0][2] = 1500.0;  // e.g. elevation in metres
  try {
    (void)sarrt_host::fit_mission_spec(big, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cells.csv:4: column 'building'"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- end to end

double err_vec(const std::vector<double>& a, const Eigen::VectorXd& b, int off = 0) {
  // Relative error, with the vector's magnitude as the floor of the scale
  // (field modes cross zero).
  double scale = 0.0, e = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) scale = std::max(scale, std::fabs(b(off + static_cast<int>(k))));
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double bk = b(off + static_cast<int>(k));
    e = std::max(e, std::fabs(a[k] - bk) / std::max(std::fabs(bk), 0.1 * scale + 1e-300));
  }
  return e;
}

// The dense oracle's problem, from the table and the options (not the pack).
sarrt_test::DenseProblem dense_from(const FitTable& t, const sarrt_host::FitOptions& o, int part) {
  sarrt_test::DenseProblem pb;
  pb.nx = t.nx;
  pb.ny = t.ny;
  pb.hx = o.hx;
  pb.hy = o.hy;
  pb.likelihood = part;
  std::vector<std::string> cols = {"intercept"};
  std::vector<std::string> qual = {part == 0 ? "population.intercept" : "injury.intercept"};
  const auto add = [&](const std::vector<std::string>& v) {
    for (const auto& c : v) {
      cols.push_back(c);
      qual.push_back((part == 0 ? "population." : "injury.") + c);
    }
  };
  if (part == 0) {
    add(o.population);
    add(o.detection);
  } else {
    add(o.injury);
  }
  const int N = t.nx * t.ny, p = static_cast<int>(cols.size());
  pb.X.resize(N, p);
  pb.beta_mean.resize(p);
  pb.beta_sd.resize(p);
  for (int k = 0; k < p; ++k) {
    const auto& nm = cols[static_cast<std::size_t>(k)];
    const auto it = std::find(t.cov_names.begin(), t.cov_names.end(), nm);
    for (int c = 0; c < N; ++c)
      pb.X(c, k) = nm == "intercept" ? 1.0 : t.cov[static_cast<std::size_t>(it - t.cov_names.begin())][static_cast<std::size_t>(c)];
    sarrt_host::CoefPrior pr;
    if (o.priors.count(nm)) pr = o.priors.at(nm);
    if (o.priors.count(qual[static_cast<std::size_t>(k)])) pr = o.priors.at(qual[static_cast<std::size_t>(k)]);
    pb.beta_mean(k) = pr.mean;
    pb.beta_sd(k) = pr.sd;
  }
  pb.pc_on = o.pc_prior;
  pb.rho0 = o.rho0 > 0 ? o.rho0 : 3.0 * std::max(o.hx, o.hy);
  pb.p_rho = o.p_rho;
  pb.sigma0 = o.sigma0;
  pb.p_sigma = o.p_sigma;
  for (int c = 0; c < N; ++c) {
    const auto cc = static_cast<std::size_t>(c);
    if (!t.visited[cc]) continue;
    pb.cells.push_back(c);
    pb.y.push_back(part == 0 ? t.n[cc] : t.m[cc]);
    pb.e.push_back(part == 0 ? t.E[cc] : t.n[cc]);  // exposure E as given; binomial trials n
  }
  return pb;
}

sarrt_host::FitOptions options_6x5() {
  sarrt_host::FitOptions o;
  o.hx = 80.0;
  o.hy = 70.0;
  o.population = {"building", "road"};
  o.detection = {"forest"};
  o.injury = {"bump"};
  o.priors["building"] = {1.0, 2.0};
  o.priors["injury.intercept"] = {-1.0, 3.0};
  return o;
}

const std::string kData6x5 = std::string(SARRT_SOURCE_DIR) + "/tests/data/fit/cells_6x5.csv";

TEST(FitEndToEnd, MatchesDenseOracleAtTheFittedTheta) {
  const auto o = options_6x5();
  const FitTable t = sarrt_host::read_fit_csv(kData6x5, sarrt_host::fit_needs(o));
  ASSERT_EQ(t.nx, 6);
  ASSERT_EQ(t.ny, 5);
  ASSERT_EQ(t.n_visited(), 12);
  const auto res = sarrt_host::fit_lattice(t, o);
  ASSERT_EQ(res.parts.size(), 2u);
  const int N = 30;
  for (int part = 0; part < 2; ++part) {
    const auto& r = res.parts[static_cast<std::size_t>(part)];
    SCOPED_TRACE(r.name);
    EXPECT_EQ(r.outcome, "converged");
    EXPECT_LT(std::max(std::fabs(r.grad[0]), std::fabs(r.grad[1])), 1e-5);
    const auto pb = dense_from(t, o, part);
    const auto d = sarrt_test::dense_laplace(pb, r.theta[0], r.theta[1]);
    ASSERT_TRUE(d.ok);
    EXPECT_LT(std::fabs(r.log_ml - d.log_ml) / std::fabs(d.log_ml), 1e-8) << r.log_ml << " vs " << d.log_ml;
    EXPECT_LT(std::fabs(r.log_prior - d.log_prior) / std::fabs(d.log_prior), 1e-10);
    const int p = static_cast<int>(r.fixed.size());
    ASSERT_EQ(p, static_cast<int>(pb.X.cols()));
    std::vector<double> fm, fs;
    for (const auto& f : r.fixed) {
      fm.push_back(f.mode);
      fs.push_back(f.sd);
    }
    EXPECT_LT(err_vec(fm, d.z, N), 1e-8);
    EXPECT_LT(err_vec(fs, d.sd, N), 1e-8);
    EXPECT_LT(err_vec(r.field_mode, d.z, 0), 1e-8);
    EXPECT_LT(err_vec(r.field_sd, d.sd, 0), 1e-8);
    EXPECT_LT(err_vec(r.eta_mean, d.eta_mean, 0), 1e-8);
    EXPECT_LT(err_vec(r.eta_sd, d.eta_var.cwiseSqrt(), 0), 1e-8);
    // Derived theta quantities (docs/model.md 3).
    EXPECT_DOUBLE_EQ(r.rho, std::exp(r.theta[0]));
    EXPECT_DOUBLE_EQ(r.sigma, std::exp(r.theta[1]));
    EXPECT_NEAR(r.kappa, std::sqrt(8.0) / r.rho, 1e-15 * r.kappa);
    EXPECT_NEAR(r.tau, 1.0 / (r.sigma * r.kappa * std::sqrt(4.0 * M_PI)), 1e-12 * r.tau);
    // The fitted theta maximizes the dense objective (independent of rt's gradient).
    const double f0 = sarrt_test::dense_objective(pb, r.theta[0], r.theta[1]);
    const double h = 1e-3;
    for (int k = 0; k < 2; ++k) {
      double tp[2] = {r.theta[0], r.theta[1]}, tm[2] = {r.theta[0], r.theta[1]};
      tp[k] += h;
      tm[k] -= h;
      const double fp = sarrt_test::dense_objective(pb, tp[0], tp[1]);
      const double fmn = sarrt_test::dense_objective(pb, tm[0], tm[1]);
      EXPECT_LT(std::fabs(fp - fmn) / (2 * h), 1e-4) << "theta " << k;
      EXPECT_LE(fp, f0 + 1e-12);
      EXPECT_LE(fmn, f0 + 1e-12);
    }
  }
  // The prior overrides reached the model.
  EXPECT_EQ(res.parts[0].fixed[1].name, "building");
  EXPECT_EQ(res.parts[0].fixed[1].prior.mean, 1.0);
  EXPECT_EQ(res.parts[1].fixed[0].prior.sd, 3.0);
  EXPECT_EQ(res.parts[0].fixed[3].role, "detection");
}

TEST(FitEndToEnd, ExposureIsTakenAsGiven) {
  // Scaling every E by s shifts the population intercept by -log s and
  // leaves log_ml unchanged (n log(sE e^(eta - log s)) = n log(E e^eta)),
  // up to the intercept prior's O(1e-6) pull: E goes in as given. (With the
  // cell area in place of E both fits would be equal and this would fail.)
  auto o = options_6x5();
  o.part = sarrt_host::FitPart::kPopulation;
  o.priors.clear();
  o.priors["intercept"] = {0.0, 1e3};  // nearly flat (the pack's widest), so the prior barely pulls the shift back
  FitTable t = sarrt_host::read_fit_csv(kData6x5, sarrt_host::fit_needs(o));
  const auto a = sarrt_host::fit_lattice(t, o);
  const double s = 1e3;
  for (auto& e : t.E) e *= s;
  const auto b = sarrt_host::fit_lattice(t, o);
  ASSERT_EQ(a.parts.size(), 1u);
  EXPECT_NEAR(b.parts[0].fixed[0].mode, a.parts[0].fixed[0].mode - std::log(s), 1e-4);
  EXPECT_NEAR(b.parts[0].log_ml, a.parts[0].log_ml, 2e-4);  // prior pull: about log(s)(log(s) + 2 alpha)/(2 sd²)
  EXPECT_NEAR(b.parts[0].theta[1], a.parts[0].theta[1], 1e-4);
}

TEST(FitEndToEnd, JsonHasTheDocumentedSchema) {
  auto o = options_6x5();
  o.part = sarrt_host::FitPart::kInjury;
  const FitTable t = sarrt_host::read_fit_csv(kData6x5, sarrt_host::fit_needs(o));
  const auto j = sarrt_host::fit_result_json(sarrt_host::fit_lattice(t, o));
  EXPECT_EQ(j.at("tool"), "sar-fit");
  EXPECT_EQ(j.at("lattice").at("nx"), 6);
  EXPECT_EQ(j.at("lattice").at("visited"), 12);
  ASSERT_TRUE(j.at("parts").contains("injury"));
  EXPECT_FALSE(j.at("parts").contains("population"));
  const auto& p = j.at("parts").at("injury");
  EXPECT_EQ(p.at("likelihood"), "binomial");
  for (const char* k : {"log_rho", "log_sigma", "rho", "sigma", "kappa", "tau"})
    EXPECT_TRUE(p.at("theta").contains(k)) << k;
  EXPECT_DOUBLE_EQ(p.at("objective").get<double>(), p.at("log_ml").get<double>() + p.at("log_prior").get<double>());
  ASSERT_EQ(p.at("fixed").size(), 2u);
  EXPECT_EQ(p.at("fixed")[0].at("name"), "intercept");
  EXPECT_EQ(p.at("fixed")[1].at("name"), "bump");
  EXPECT_EQ(p.at("field").at("mode").size(), 30u);
  EXPECT_EQ(p.at("field").at("sd").size(), 30u);
  EXPECT_EQ(p.at("eta").at("mean").size(), 30u);
  EXPECT_EQ(p.at("eta").at("sd").size(), 30u);
  EXPECT_GT(p.at("iterations").at("factorizations").get<int>(), 0);
  EXPECT_TRUE(p.at("pc_prior").contains("rho0"));
}

TEST(FitEndToEnd, SimplifiedLaplaceAndCcdAreWrittenBesideThePlainMarginals) {
  // --strategy simplified.laplace --int-strategy ccd: the plain fields are
  // those of a plain run; the corrected means are closer to the exact
  // posterior at the EB theta (MCMC oracle) than the plain ones; the CCD
  // block has the design (9 points, weights summing to 1, the EB theta at
  // its centre) and widens the marginals.
  const auto o_plain = options_6x5();
  auto o = o_plain;
  o.simplified_laplace = true;
  o.int_ccd = true;
  const FitTable t = sarrt_host::read_fit_csv(kData6x5, sarrt_host::fit_needs(o));
  const auto a = sarrt_host::fit_lattice(t, o_plain);
  const auto b = sarrt_host::fit_lattice(t, o);
  const auto j = sarrt_host::fit_result_json(b);
  for (int part = 0; part < 2; ++part) {
    const auto& ra = a.parts[static_cast<std::size_t>(part)];
    const auto& r = b.parts[static_cast<std::size_t>(part)];
    SCOPED_TRACE(r.name);
    EXPECT_EQ(r.eta_mean, ra.eta_mean);
    EXPECT_EQ(r.eta_sd, ra.eta_sd);
    EXPECT_EQ(r.theta[0], ra.theta[0]);
    EXPECT_TRUE(ra.eta_mean_sla.empty() && ra.eta_mean_ccd.empty());
    ASSERT_EQ(r.eta_mean_sla.size(), 30u);
    sarrt_test::McmcOptions mo;
    mo.samples = 20000;
    const auto mc = sarrt_test::mcmc_latent(dense_from(t, o, part), r.theta[0], r.theta[1], mo);
    ASSERT_TRUE(mc.ok);
    std::vector<double> e_plain, e_sla;
    for (int c = 0; c < 30; ++c) {
      e_plain.push_back(std::fabs(r.eta_mean[static_cast<std::size_t>(c)] - mc.eta_mean(c)) / mc.eta_sd(c));
      e_sla.push_back(std::fabs(r.eta_mean_sla[static_cast<std::size_t>(c)] - mc.eta_mean(c)) / mc.eta_sd(c));
    }
    std::sort(e_plain.begin(), e_plain.end());
    std::sort(e_sla.begin(), e_sla.end());
    std::printf("%s: median |mean - MCMC| / SD plain %.3f, simplified Laplace %.3f (MCMC max SE/SD %.3f)\n",
                r.name.c_str(), e_plain[15], e_sla[15], mc.max_se_over_sd);
    EXPECT_LT(e_sla[15], e_plain[15]);
    EXPECT_LT(e_sla[15], 0.1);
    ASSERT_EQ(r.ccd.size(), 9u);
    double wsum = 0.0;
    for (const auto& d : r.ccd) wsum += d.weight;
    EXPECT_NEAR(wsum, 1.0, 1e-12);
    EXPECT_EQ(r.ccd[0].theta[0], r.theta[0]);
    EXPECT_EQ(r.ccd[0].theta[1], r.theta[1]);
    int wider = 0;
    for (int c = 0; c < 30; ++c) wider += r.eta_sd_ccd[static_cast<std::size_t>(c)] > r.eta_sd[static_cast<std::size_t>(c)];
    EXPECT_GT(wider, 15);
    const auto& jp = j.at("parts").at(r.name);
    EXPECT_EQ(jp.at("eta_simplified_laplace").at("mean").size(), 30u);
    EXPECT_EQ(jp.at("eta_simplified_laplace").at("q05").size(), 30u);
    EXPECT_EQ(jp.at("eta_simplified_laplace").at("kappa3").size(), 30u);
    // Skew-normal endpoints: around the corrected mean, the longer side the
    // side of the cumulant's sign (visited cells: negative, left).
    int left = 0;
    for (int c = 0; c < 30; ++c) {
      const auto k = static_cast<std::size_t>(c);
      const double m = r.eta_mean_sla[k], lo = r.eta_q05_sla[k], hi = r.eta_q95_sla[k];
      EXPECT_LT(lo, m);
      EXPECT_GT(hi, m);
      if (r.eta_kappa3_sla[k] < -1e-6) {
        EXPECT_GT(m - lo, hi - m);
        ++left;
      }
    }
    EXPECT_GT(left, 0);
    EXPECT_EQ(jp.at("eta_ccd").at("design").size(), 9u);
    EXPECT_EQ(jp.at("eta_ccd").at("simplified_laplace"), true);
    EXPECT_GT(jp.at("eta_ccd").at("factorizations").get<int>(), 8);
  }
}

}  // namespace
