// World truth: exact GMRF sampling (sample variances and covariances vs the
// dense inverse of Q(theta); interior variance vs sigma², MODEL.md 3),
// persons per cell vs Poisson(A_c lambda_c), detection and injury rates,
// intercept calibration, scenario files, and a short run per scenario.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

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
  // field, whose marginal variance is sigma² (MODEL.md 3); boundaries larger.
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
