// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// World truth: exact GMRF sampling (sample variances and covariances vs the
// dense inverse of Q(theta); interior variance vs sigma², docs/model.md 3),
// persons per cell vs Poisson(A_c lambda_c), detection and injury rates,
// intercept calibration, scenario files, and a short run per scenario.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "harness.hpp"
#include "world.hpp"

using namespace sarrt_hil;

namespace {
Eigen::MatrixXd dense_cov(int nx, int ny, double hx, double hy, double rho, double sigma) {
  const std::vector<double> q = dense_q(nx, ny, hx, hy, rho, sigma);
  const int N = nx * ny;
  Eigen::MatrixXd Q(N, N);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) Q(r, c) = q[static_cast<size_t>(r * N + c)];
  return Q.inverse();
}
}  // namespace

TEST(WorldGmrf, SampleCovarianceMatchesDenseInverse) {
  const int nx = 12, ny = 9, N = nx * ny, K = 6000;
  const double hx = 80, hy = 82, rho = 300, sigma = 0.8;
  const Eigen::MatrixXd S = dense_cov(nx, ny, hx, hy, rho, sigma);
  std::mt19937_64 rng(1);
  const auto xs = sample_gmrf(nx, ny, hx, hy, rho, sigma, K, rng);
  int bad = 0;
  for (int c = 0; c < N; ++c) {
    double v = 0, cv = 0;
    const int e = (c % nx + 1 < nx) ? c + 1 : c - 1;
    for (const auto& x : xs) {
      v += x[static_cast<size_t>(c)] * x[static_cast<size_t>(c)];
      cv += x[static_cast<size_t>(c)] * x[static_cast<size_t>(e)];
    }
    v /= K, cv /= K;
    const double se = S(c, c) * std::sqrt(2.0 / K);
    if (std::abs(v - S(c, c)) > 4 * se) ++bad;
    const double se_c = std::sqrt((S(c, c) * S(e, e) + S(c, e) * S(c, e)) / K);
    if (std::abs(cv - S(c, e)) > 4 * se_c) ++bad;
  }
  EXPECT_LE(bad, 1) << "of " << 2 * N << " moments outside 4 SE";
}

TEST(WorldGmrf, InteriorVarianceIsSigmaSquaredForFineLattices) {
  // rho = 12 cells: the lattice SPDE approximation is close to the Matérn
  // field, whose marginal variance is sigma² (docs/model.md 3); boundaries larger.
  const int nx = 40, ny = 40;
  const double h = 50, rho = 600, sigma = 1.3;
  const Eigen::MatrixXd S = dense_cov(nx, ny, h, h, rho, sigma);
  const int mid = (ny / 2) * nx + nx / 2;
  EXPECT_NEAR(S(mid, mid) / (sigma * sigma), 1.0, 0.06);
  EXPECT_GT(S(0, 0), S(mid, mid));  // free boundary: the corner varies more
}

TEST(WorldTruth, PersonsArePoissonAndRatesMatch) {
  const ScenarioSetup s = setup_scenario(load_scenario(SARRT_HIL_SOURCE_DIR "/hil/scenarios/B.toml"));
  double sum_dev = 0, sum_mu = 0, chi2 = 0, det = 0, det_exp = 0, inj = 0, inj_exp = 0;
  int cells = 0;
  for (int rep = 0; rep < 6; ++rep) {
    const World w = draw_world(s, 1000 + rep);
    double total = 0;
    for (size_t c = 0; c < w.lambda.size(); ++c) {
      const double mu = w.area_km2 * w.lambda[c];
      total += mu;
      sum_dev += w.persons[c] - mu;
      sum_mu += mu;
      if (mu > 0.5) {
        chi2 += (w.persons[c] - mu) * (w.persons[c] - mu) / mu;
        ++cells;
      }
      det += w.detectable[c];
      det_exp += w.persons[c] * w.r[c];
      inj += w.injured[c];
      inj_exp += w.persons[c] * w.q[c];
    }
    // The intercept is calibrated to the drawn expected total (within [1500, 6000]).
    EXPECT_GE(total, 1500 * 0.999);
    EXPECT_LE(total, 6000 * 1.001);
  }
  EXPECT_LT(std::abs(sum_dev) / std::sqrt(sum_mu), 4.0);
  EXPECT_NEAR(chi2 / cells, 1.0, 5 * std::sqrt(2.0 / cells));  // Poisson dispersion
  EXPECT_LT(std::abs(det - det_exp) / std::sqrt(det_exp), 4.0);
  EXPECT_LT(std::abs(inj - inj_exp) / std::sqrt(inj_exp), 4.0);
}

TEST(WorldTruth, SameSeedSameWorldDifferentSeedDifferentWorld) {
  const ScenarioSetup s = setup_scenario(load_scenario(SARRT_HIL_SOURCE_DIR "/hil/scenarios/D.toml"));
  const World a = draw_world(s, 7), b = draw_world(s, 7), c = draw_world(s, 8);
  EXPECT_EQ(a.persons, b.persons);
  EXPECT_NE(a.persons, c.persons);
}

TEST(Scenarios, ModelCovariatesAsTable1) {
  auto names = [](const ScenarioSetup& s) {
    std::vector<std::string> v;
    for (const auto& f : s.model.population.fixed) v.push_back(f.name);
    v.push_back("|");
    for (const auto& f : s.model.injury.fixed) v.push_back(f.name);
    return v;
  };
  const std::string dir = SARRT_HIL_SOURCE_DIR "/hil/scenarios/";
  const ScenarioSetup a = setup_scenario(load_scenario(dir + "A.toml"));
  EXPECT_FALSE(a.model.injury.present);
  EXPECT_EQ(names(a), (std::vector<std::string>{"intercept", "|"}));
  EXPECT_EQ(a.sc.population.coef.size(), 1u);  // truth: buildings
  const ScenarioSetup d = setup_scenario(load_scenario(dir + "D.toml"));
  EXPECT_EQ(names(d), (std::vector<std::string>{"intercept", "building", "road", "water", "forest", "|", "intercept", "G2"}));
  for (const auto& n : d.model.cov_names) EXPECT_NE(n, "G3") << "the unknown site must not reach the device";
  EXPECT_EQ(d.sc.injury.coef.size(), 2u);  // truth: G2 + G3
}

TEST(Scenarios, ShortRunPerScenarioFindsTargets) {
  const std::string dir = SARRT_HIL_SOURCE_DIR "/hil/scenarios/";
  for (const char* n : {"A", "B", "C", "D"}) {
    const ScenarioSetup s = setup_scenario(load_scenario(dir + n + ".toml"));
    const World w = draw_world(s, 42);
    RunConfig rc;
    rc.strategy = HilStrategy::kMctsJump;
    rc.plan_iters = 500;
    rc.update_iters = 3;
    rc.max_decisions = 30;
    InProcessBrain b(s.pack, node_config(rc));
    const RunResult r = run_search(s, w, b, rc);
    EXPECT_EQ(r.decisions.size(), 31u) << n;  // the start + 30
    // Time advances by flight + explore time of each action.
    double t = 0;
    for (size_t k = 1; k < r.path.size(); ++k) EXPECT_GT(r.path_t[k], t - 1e-12), t = r.path_t[k];
    int found = 0;
    for (const auto& e : r.events) found += e.found;
    int truth = 0;
    for (size_t k = 0; k < r.observations.size(); ++k)
      if (r.observations[k].kind == 0) truth += w.target(r.observations[k].cell);
    EXPECT_EQ(found, truth) << n;
  }
}

// ---- Scenario files are parsed strictly (docs/scenarios.md) ----------------

namespace {
// D.toml with its map made absolute and `edit` applied (a textual replace or
// an appended line), written to a temporary file; returns the error text of
// setup_scenario(load_scenario(...)) or "" when it succeeds.
std::string scenario_error(const std::string& from, const std::string& to, const std::string& append = "") {
  std::ifstream in(SARRT_HIL_SOURCE_DIR "/hil/scenarios/D.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string map = "map = \"../../data/missions/bayreuth.toml\"";
  text.replace(text.find(map), map.size(), "map = \"" SARRT_HIL_SOURCE_DIR "/data/missions/bayreuth.toml\"");
  if (!from.empty()) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  // Prepended lines stay top-level keys.
  text = append + text;
  // One folder per process: CTest runs these cases in parallel processes,
  // which must not share the file (the messages name it).
  const std::string dir = ::testing::TempDir() + "/sarrt_scenario_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/scenario_strict.toml";
  std::ofstream(path) << text;
  try {
    (void)setup_scenario(load_scenario(path));
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ScenarioFile, TheUnmodifiedCopyLoads) { EXPECT_EQ(scenario_error("", ""), ""); }

TEST(ScenarioFile, UnknownTopLevelKeyIsAnErrorWithLine) {
  const std::string e = scenario_error("", "", "seed = 3\n");
  EXPECT_NE(e.find("scenario_strict.toml:1: key 'seed': unknown key"), std::string::npos) << e;
}

TEST(ScenarioFile, NestedTypoIsAnErrorWithLine) {
  const std::string e = scenario_error("[truth.injury]\nintercept", "[truth.injury]\ninterecpt");
  EXPECT_NE(e.find(":35: key 'truth.injury.interecpt': unknown key"), std::string::npos) << e;
  const std::string f = scenario_error("mean = -4.5, sd = 0.3", "mean = -4.5, sdd = 0.3");
  EXPECT_NE(f.find(":35: key 'truth.injury.intercept.sdd': unknown key"), std::string::npos) << f;
  const std::string g = scenario_error("rho0_m = 245.0, p_rho", "rho0m = 245.0, p_rho");
  EXPECT_NE(g.find("key 'model.population.field.rho0m': unknown key"), std::string::npos) << g;
}

TEST(ScenarioFile, SiteOutsideTheMapIsAnErrorWithLine) {
  const std::string e = scenario_error("x_m = 1840.0", "x_m = 99999");
  EXPECT_NE(e.find("scenario_strict.toml:12: key 'sites.G2': site 'G2' at (99999, 860) m is outside the map"),
            std::string::npos)
      << e;
  EXPECT_NE(scenario_error("y_m = 860.0", "y_m = -1").find("outside the map"), std::string::npos);
}

TEST(ScenarioFile, StringForANumberAndOutOfRangeValuesAreErrors) {
  const std::string e = scenario_error("x_m = 1840.0", "x_m = \"1840\"");
  EXPECT_NE(e.find(":14: key 'sites[0].x_m': expected a number"), std::string::npos) << e;
  const std::string p = scenario_error("min = 1500.0, max = 6000.0", "min = 1e12, max = 1e12");
  EXPECT_NE(p.find("key 'truth.total_persons': the expected number of persons must be at most 1e+07"),
            std::string::npos)
      << p;
  const std::string z = scenario_error("min = 1500.0, max = 6000.0", "min = 0.0, max = 6000.0");
  EXPECT_NE(z.find("loguniform needs min > 0"), std::string::npos) << z;
  const std::string y = scenario_error("{ dist = \"loguniform\", min = 1500.0, max = 6000.0 }", "0");
  EXPECT_NE(y.find("key 'truth.total_persons': the expected number of persons must be > 0"), std::string::npos) << y;
  EXPECT_NE(scenario_error("replicates = 15", "replicates = -2").find("key 'replicates': must be in 1..100000"),
            std::string::npos);
  EXPECT_NE(scenario_error("replicates = 15", "replicates = 1.5").find("key 'replicates': expected an integer"),
            std::string::npos);
  EXPECT_NE(scenario_error("sd = 0.5 }, road", "sd = -0.5 }, road").find("must be >= 0"), std::string::npos);
  EXPECT_NE(scenario_error("p_rho = 0.05, sigma0 = 2.0, p_sigma = 0.05 }\n\n[model.detection]",
                           "p_rho = 1.5, sigma0 = 2.0, p_sigma = 0.05 }\n\n[model.detection]")
                .find("key 'model.population.field.p_rho': must be in (0, 1)"),
            std::string::npos);
  EXPECT_NE(scenario_error("dist = \"loguniform\"", "dist = \"lognormal\"").find("unknown distribution 'lognormal'"),
            std::string::npos);
}

// ---- Samplers and world seeds ------------------------------------------------

TEST(Samplers, MomentsOfPoissonNormalUniform) {
  Rng rng(12345);
  for (double mean : {0.3, 4.0, 60.0, 900.0}) {  // 900: four chunks of <= 256
    const int n = 20000;
    double s = 0, s2 = 0;
    for (int k = 0; k < n; ++k) {
      const double x = static_cast<double>(poisson(rng, mean));
      s += x, s2 += x * x;
    }
    const double m = s / n, v = s2 / n - m * m;
    EXPECT_NEAR(m, mean, 5 * std::sqrt(mean / n)) << mean;
    EXPECT_NEAR(v / mean, 1.0, 0.06) << mean;
  }
  EXPECT_EQ(poisson(rng, 0.0), 0);
  double s = 0, s2 = 0, s4 = 0, u = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double z = standard_normal(rng);
    s += z, s2 += z * z, s4 += z * z * z * z;
    u += uniform01(rng);
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
  EXPECT_NEAR(s4 / n, 3.0, 0.06);  // kurtosis of a normal
  EXPECT_NEAR(u / n, 0.5, 0.003);
}

TEST(Samplers, OutputIsPinnedIndependentlyOfTheStandardLibrary) {
  // Fixed values of the documented algorithms on the standard's mt19937_64:
  // a change of algorithm or a use of <random>'s distributions fails here.
  Rng rng;  // the standard fixes mt19937_64: the 10000th output of the default seed
  rng.discard(9999);
  EXPECT_EQ(rng(), 9981545732273789042ull);
  Rng a(7);
  const double u = uniform01(a);
  Rng b(7);
  EXPECT_EQ(u, static_cast<double>(b() >> 11) / 9007199254740992.0);
  Rng c(7);
  std::int64_t p[6];
  for (auto& x : p) x = poisson(c, 3.5);
  Rng d(7);
  std::int64_t q[6];
  for (auto& x : q) {
    // Inversion by hand: smallest k with u < F(k).
    const double w = uniform01(d);
    double pk = std::exp(-3.5), cdf = pk;
    std::int64_t k = 0;
    while (w >= cdf) pk *= 3.5 / static_cast<double>(++k), cdf += pk;
    x = k;
  }
  for (int k = 0; k < 6; ++k) EXPECT_EQ(p[k], q[k]) << k;
  EXPECT_NE(world_seed_of("D", 0, 0, 0), world_seed_of("D", 1, 0, 0));
  EXPECT_NE(world_seed_of("D", 0, 0, 0), world_seed_of("C", 0, 0, 0));
  EXPECT_NE(world_seed_of("D", 0, 0, 0), world_seed_of("D", 0, 1, 0));
  EXPECT_NE(world_seed_of("D", 0, 0, 0), world_seed_of("D", 0, 0, 1));
}

TEST(Samplers, ReplicateWorldDependsOnNameReplicateAndSeedOnly) {
  const ScenarioSetup d = setup_scenario(load_scenario(SARRT_HIL_SOURCE_DIR "/hil/scenarios/D.toml"));
  const World a = replicate_world(d, 3), b = replicate_world(d, 3), c = replicate_world(d, 4);
  const World e = replicate_world(d, 3, 99);
  EXPECT_EQ(a.persons, b.persons);
  EXPECT_EQ(a.detectable_injured, b.detectable_injured);
  EXPECT_NE(a.persons, c.persons);
  EXPECT_NE(a.persons, e.persons);
  EXPECT_GE(a.total_target, 10);
}

TEST(ScenarioFile, TheTemplateLoadsAndDrawsAWorld) {
  const ScenarioSetup t = setup_scenario(load_scenario(SARRT_HIL_SOURCE_DIR "/hil/scenarios/template.toml"));
  EXPECT_EQ(t.sc.name, "T");
  const World w = replicate_world(t, 0);
  EXPECT_GE(w.total_target, 10);
  // The second bundled map's scenario and the walk-through's (docs/new-map.md) stay loadable.
  for (const char* f : {"/hil/scenarios/kotka.toml", "/docs/new-map-example/scenario.toml"}) {
    const ScenarioSetup k = setup_scenario(load_scenario(std::string(SARRT_HIL_SOURCE_DIR) + f));
    EXPECT_GE(replicate_world(k, 0).total_target, 10) << f;
  }
}
