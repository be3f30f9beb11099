// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Inference of one model part (rt/gmrf, rt/laplace, rt/eb) against the dense
// oracle (support/dense_laplace), finite differences, a brute-force EB grid,
// from-scratch fits, and a calibration study on data simulated from the model.
// Packs come from sarrt_host::build_pack; every rt call runs under NoAllocGuard.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "dense_laplace.hpp"
#include "mcmc_oracle.hpp"
#include "sarrt/belief.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/pack.hpp"
#include "sarrt/rt.hpp"
#include "sarrt_host/mission.hpp"
#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace {

using sarrt::Status;
using sarrt_test::NoAllocGuard;

sarrt_host::FixedSpec fixed(const std::string& name, sarrt::FixedRole role, double mean, double sd) {
  sarrt_host::FixedSpec f;
  f.name = name;
  f.intercept = role == sarrt::FixedRole::kIntercept;
  f.role = static_cast<int>(role);
  f.prior.mean = mean;
  f.prior.sd = sd;
  return f;
}

// A lattice mission with covariates building, road, forest, bump; part 0:
// intercept + building + road (population) + forest (detection); part 1:
// intercept + bump. Everything the rt side needs, with stable addresses.
struct World {
  int nx = 0, ny = 0, N = 0;
  double hx = 80.0, hy = 70.0;
  sarrt_host::MissionSpec spec;
  sarrt_host::PackBytes bytes;
  std::unique_ptr<sarrt::PackScratch> pscratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView view{};
  std::unique_ptr<sarrt::GmrfTableBuffer> tab = std::make_unique<sarrt::GmrfTableBuffer>();
  sarrt::LaplaceModel model[2]{};
  std::unique_ptr<sarrt::LaplaceScratchBuffer> s = std::make_unique<sarrt::LaplaceScratchBuffer>();
  std::unique_ptr<sarrt::PartDataBuffer> data[2] = {std::make_unique<sarrt::PartDataBuffer>(),
                                              std::make_unique<sarrt::PartDataBuffer>()};
  std::vector<int> fixed_cov[2];  // covariate index per fixed effect, -1 intercept
};

std::unique_ptr<World> make_world(int nx, int ny, bool pc_on = true) {
  auto w = std::make_unique<World>();
  w->nx = nx;
  w->ny = ny;
  w->N = nx * ny;
  auto& s = w->spec;
  s.name = "lap";
  s.nx = nx;
  s.ny = ny;
  s.width_m = w->hx * nx;
  s.height_m = w->hy * ny;
  s.cov_names = {"building", "road", "forest", "bump"};
  s.cov.assign(4, std::vector<double>(static_cast<size_t>(w->N)));
  for (int c = 0; c < w->N; ++c) {
    const int i = c % nx, j = c / nx;
    s.cov[0][static_cast<size_t>(c)] = 0.5 + 0.5 * std::sin(0.9 * i + 0.4 * j);
    s.cov[1][static_cast<size_t>(c)] = (i + 2 * j) % 4 == 0 ? 0.6 : 0.1;
    s.cov[2][static_cast<size_t>(c)] = j < ny / 2 ? 0.7 : 0.0;
    s.cov[3][static_cast<size_t>(c)] = std::exp(-((i - 2.0) * (i - 2.0) + (j - 2.0) * (j - 2.0)) / 8.0);
  }
  for (int t = 0; t < 5; ++t) s.terrain[static_cast<size_t>(t)].assign(static_cast<size_t>(w->N), 0.2);
  using R = sarrt::FixedRole;
  s.population.fixed = {fixed("intercept", R::kIntercept, 0.5, 3.0), fixed("building", R::kPopulation, 1.0, 2.0),
                        fixed("road", R::kPopulation, 0.0, 2.0), fixed("forest", R::kDetection, -0.5, 1.5)};
  s.injury.fixed = {fixed("intercept", R::kIntercept, -1.0, 3.0), fixed("bump", R::kInjury, 0.0, 2.0)};
  w->fixed_cov[0] = {-1, 0, 1, 2};
  w->fixed_cov[1] = {-1, 3};
  for (auto* ps : {&s.population, &s.injury}) {
    ps->pc.enabled = pc_on;
    ps->pc.rho0 = 3.0 * w->hx;
    ps->pc.p_rho = 0.05;
    ps->pc.sigma0 = 2.0;
    ps->pc.p_sigma = 0.05;
  }
  w->bytes = sarrt_host::build_pack(s);
  EXPECT_EQ(sarrt::validate_pack(w->bytes.data(), w->bytes.size, *w->pscratch, &w->view), Status::kOk);
  EXPECT_EQ(sarrt::gmrf_init(w->view, w->tab.get()), Status::kOk);
  for (int part = 0; part < 2; ++part) {
    EXPECT_EQ(sarrt::laplace_model_init(w->view, part, *w->tab, &w->model[part]), Status::kOk);
    EXPECT_EQ(sarrt::part_data_clear(w->data[part].get(), part, w->N), Status::kOk);
  }
  return w;
}

sarrt_test::DenseProblem dense_problem(const World& w, int part) {
  sarrt_test::DenseProblem pb;
  pb.nx = w.nx;
  pb.ny = w.ny;
  pb.hx = w.hx;
  pb.hy = w.hy;
  pb.likelihood = part;
  const auto& fx = part == 0 ? w.spec.population.fixed : w.spec.injury.fixed;
  const int p = static_cast<int>(fx.size());
  pb.X.resize(w.N, p);
  pb.beta_mean.resize(p);
  pb.beta_sd.resize(p);
  for (int k = 0; k < p; ++k) {
    const int ci = w.fixed_cov[part][static_cast<size_t>(k)];
    for (int c = 0; c < w.N; ++c) pb.X(c, k) = ci < 0 ? 1.0 : w.spec.cov[static_cast<size_t>(ci)][static_cast<size_t>(c)];
    pb.beta_mean(k) = fx[static_cast<size_t>(k)].prior.mean;
    pb.beta_sd(k) = fx[static_cast<size_t>(k)].prior.sd;
  }
  const auto& pc = part == 0 ? w.spec.population.pc : w.spec.injury.pc;
  pb.pc_on = pc.enabled;
  pb.rho0 = pc.rho0;
  pb.p_rho = pc.p_rho;
  pb.sigma0 = pc.sigma0;
  pb.p_sigma = pc.p_sigma;
  const sarrt::PartData& d = *w.data[part];
  for (int v = 0; v < d.n_visited; ++v) {
    const int c = d.visited[v];
    pb.cells.push_back(c);
    pb.y.push_back(d.y[c]);
    pb.e.push_back(d.e[c]);
  }
  return pb;
}

// Adds an observation to both parts: n persons (exposure E), m injured.
void observe(World& w, int cell, double n, double E, double m) {
  ASSERT_EQ(sarrt::part_data_add(w.data[0].get(), cell, n, E), Status::kOk);
  ASSERT_EQ(sarrt::part_data_add(w.data[1].get(), cell, m, n), Status::kOk);
}

// Fixed, varied observations at `count` cells spread over the lattice.
void observe_some(World& w, int count) {
  for (int v = 0; v < count; ++v) {
    const int c = (v * 11 + 3) % w.N;  // 11 is coprime with every N used here
    const double n = static_cast<double>((v * 5) % 7 + (v % 3 == 0 ? 0 : 1));
    const double m = std::floor(n * ((v % 4) / 4.0));
    observe(w, c, n, v % 5 == 0 ? 0.5 : 1.0, m);
  }
}

std::unique_ptr<sarrt::PartPosterior> new_post(const World& w, int part) {
  auto p = std::make_unique<sarrt::PartPosterior>();
  std::memset(static_cast<void*>(p.get()), 0, sizeof(sarrt::PartPosterior));
  sarrt::laplace_posterior_clear(w.model[part], p.get());
  return p;
}

double rel(double a, double b) { return std::fabs(a - b) / (1.0 + std::fabs(b)); }

// ------------------------------------------------------------------ gmrf

TEST(Gmrf, OwnSineMatchesLibm) {
  for (int k = 0; k <= 1000; ++k) {
    const double x = 1.5707963267948966 * k / 1000.0;
    EXPECT_NEAR(sarrt::sarrt_sin_quadrant(x), std::sin(x), 4e-16) << x;
  }
}

TEST(Gmrf, QValuesLogdetAndDerivativesMatchDense) {
  auto w = make_world(6, 5);
  const auto pb = dense_problem(*w, 0);
  for (double lr : {std::log(100.0), std::log(300.0), std::log(900.0)}) {
    for (double ls : {-1.0, 0.3}) {
      const sarrt::GmrfTheta t = sarrt::gmrf_theta(lr, ls);
      const Eigen::MatrixXd Qd = sarrt_test::dense_q(pb, lr, ls);
      // Q via matvec on unit vectors.
      std::vector<double> x(static_cast<size_t>(w->N)), y(static_cast<size_t>(w->N));
      const sarrt::QCoef q = sarrt::gmrf_coef(t, w->tab->a, -1);
      double maxerr = 0.0;
      for (int c = 0; c < w->N; ++c) {
        std::fill(x.begin(), x.end(), 0.0);
        x[static_cast<size_t>(c)] = 1.0;
        sarrt::gmrf_matvec(w->view, q, x.data(), y.data());
        for (int r = 0; r < w->N; ++r) maxerr = std::max(maxerr, std::fabs(y[static_cast<size_t>(r)] - Qd(r, c)));
      }
      EXPECT_LT(maxerr, 1e-12 * Qd.cwiseAbs().maxCoeff());
      double g[2];
      const double ld = sarrt::gmrf_logdet(*w->tab, t, g);
      const double ldd = 2.0 * Eigen::LLT<Eigen::MatrixXd>(Qd).matrixLLT().diagonal().array().log().sum();
      EXPECT_LT(rel(ld, ldd), 1e-11);
      const double h = 1e-5;
      for (int k = 0; k < 2; ++k) {
        const double a = k == 0 ? h : 0.0, b = k == 1 ? h : 0.0;
        const double fp = sarrt::gmrf_logdet(*w->tab, sarrt::gmrf_theta(lr + a, ls + b), nullptr);
        const double fm = sarrt::gmrf_logdet(*w->tab, sarrt::gmrf_theta(lr - a, ls - b), nullptr);
        EXPECT_LT(rel(g[k], (fp - fm) / (2 * h)), 1e-7);
        // dQ/dtheta_k vs finite differences of the dense Q.
        const Eigen::MatrixXd dQd =
            (sarrt_test::dense_q(pb, lr + a, ls + b) - sarrt_test::dense_q(pb, lr - a, ls - b)) / (2 * h);
        const sarrt::QCoef dq = sarrt::gmrf_coef(t, w->tab->a, k);
        double e2 = 0.0;
        for (int c = 0; c < w->N; ++c) {
          std::fill(x.begin(), x.end(), 0.0);
          x[static_cast<size_t>(c)] = 1.0;
          sarrt::gmrf_matvec(w->view, dq, x.data(), y.data());
          for (int r = 0; r < w->N; ++r) e2 = std::max(e2, std::fabs(y[static_cast<size_t>(r)] - dQd(r, c)));
        }
        EXPECT_LT(e2, 1e-6 * dQd.cwiseAbs().maxCoeff());
      }
    }
  }
}

TEST(Gmrf, PcPriorMatchesDefinition) {
  auto w = make_world(6, 5);
  const auto pb = dense_problem(*w, 0);
  const double th[2] = {std::log(250.0), -0.4};
  double g[2], hd[2];
  const double lp = sarrt::pc_log_prior(w->model[0].pc, th, g, hd);
  EXPECT_LT(rel(lp, sarrt_test::dense_log_prior(pb, th[0], th[1])), 1e-13);
  const double h = 1e-5;
  EXPECT_LT(rel(g[0], (sarrt_test::dense_log_prior(pb, th[0] + h, th[1]) -
                       sarrt_test::dense_log_prior(pb, th[0] - h, th[1])) / (2 * h)), 1e-8);
  EXPECT_LT(rel(g[1], (sarrt_test::dense_log_prior(pb, th[0], th[1] + h) -
                       sarrt_test::dense_log_prior(pb, th[0], th[1] - h)) / (2 * h)), 1e-8);
}

// ------------------------------------------------------------------ data

TEST(PartData, RefusesBadObservationsAndChangesNothing) {
  auto w = make_world(4, 3);
  sarrt::PartData& p = *w->data[0];
  sarrt::PartData& b = *w->data[1];
  EXPECT_EQ(sarrt::part_data_add(&p, -1, 1, 1), Status::kOutOfRange);
  EXPECT_EQ(sarrt::part_data_add(&p, 12, 1, 1), Status::kOutOfRange);
  EXPECT_EQ(sarrt::part_data_add(&p, 0, 1.5, 1), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::part_data_add(&p, 0, -1, 1), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::part_data_add(&p, 0, 2, 0), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::part_data_add(&p, 0, NAN, 1), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::part_data_add(&b, 0, 3, 2), Status::kInvalidArgument);
  EXPECT_EQ(p.n_visited, 0);
  EXPECT_EQ(b.n_visited, 0);
  EXPECT_EQ(sarrt::part_data_add(&p, 0, 40, 1), Status::kOk);
  EXPECT_EQ(sarrt::part_data_add(&p, 0, 1, 1), Status::kAlreadyExplored);
  EXPECT_NEAR(p.log_const_sum, -std::lgamma(41.0), 1e-12);  // Stirling branch
  EXPECT_EQ(sarrt::part_data_add(&b, 1, 3, 7), Status::kOk);
  EXPECT_NEAR(b.log_const_sum, std::log(35.0), 1e-13);
}

// ------------------------------------------------------------------ Laplace vs dense

void expect_matches_dense(World& w, int part, const double th[2]) {
  SCOPED_TRACE("part " + std::to_string(part));
  auto post = new_post(w, part);
  std::vector<double> latent_sd(sarrt::kMaxLatent);
  post->latent_sd = latent_sd.data();
  const auto opt = sarrt::laplace_fit_options(w.model[part]);
  sarrt::LaplaceReport rep{};
  {
    NoAllocGuard g;
    ASSERT_EQ(sarrt::laplace_at_theta(w.model[part], *w.data[part], th, opt, *w.s, post.get(), &rep), Status::kOk);
  }
  EXPECT_EQ(rep.outcome, sarrt::Outcome::kConverged);
  const auto pb = dense_problem(w, part);
  const auto dr = sarrt_test::dense_laplace(pb, th[0], th[1]);
  ASSERT_TRUE(dr.ok);
  const int n = post->n;
  double ez = 0, esd = 0, em = 0, ev = 0;
  for (int i = 0; i < n; ++i) {
    ez = std::max(ez, rel(post->z[i], dr.z(i)));
    esd = std::max(esd, std::fabs(post->latent_sd[i] - dr.sd(i)) / dr.sd(i));
  }
  for (int c = 0; c < w.N; ++c) {
    em = std::max(em, rel(post->eta_mean[c], dr.eta_mean(c)));
    ev = std::max(ev, std::fabs(post->eta_var[c] - dr.eta_var(c)) / dr.eta_var(c));
  }
  EXPECT_LT(ez, 1e-8);
  EXPECT_LT(esd, 1e-8);
  EXPECT_LT(em, 1e-8);
  EXPECT_LT(ev, 1e-8);
  EXPECT_LT(rel(post->log_ml, dr.log_ml), 1e-8)
      << post->log_ml << " vs " << dr.log_ml;
  EXPECT_LT(rel(post->log_prior, dr.log_prior), 1e-12);
}

TEST(Laplace, MatchesDenseOracleBothParts) {
  auto w = make_world(6, 5);
  observe_some(*w, 9);
  for (int part = 0; part < 2; ++part) {
    const double thetas[2][2] = {{std::log(240.0), 0.0}, {std::log(500.0), -0.7}};
    for (const auto& th : thetas) expect_matches_dense(*w, part, th);
  }
}

TEST(Laplace, NoDataGivesThePrior) {
  auto w = make_world(5, 4);
  const double th[2] = {std::log(200.0), 0.2};
  expect_matches_dense(*w, 0, th);
  auto post = new_post(*w, 1);
  const auto opt = sarrt::laplace_fit_options(w->model[1]);
  ASSERT_EQ(sarrt::laplace_at_theta(w->model[1], *w->data[1], th, opt, *w->s, post.get(), nullptr), Status::kOk);
  EXPECT_NEAR(post->log_ml, 0.0, 1e-10);  // no data: p(y|theta) = 1
  EXPECT_NEAR(post->z[w->N], -1.0, 1e-12);
}

// F(theta) at fixed theta via rt (converged fit options).
double rt_objective(World& w, int part, double lr, double ls, double grad[2] = nullptr) {
  auto post = new_post(w, part);
  const double th[2] = {lr, ls};
  auto opt = sarrt::laplace_fit_options(w.model[part]);
  opt.newton_tol = 1e-12;
  EXPECT_EQ(sarrt::laplace_at_theta(w.model[part], *w.data[part], th, opt, *w.s, post.get(), nullptr), Status::kOk);
  if (grad) {
    grad[0] = post->grad[0];
    grad[1] = post->grad[1];
  }
  return post->log_ml + post->log_prior;
}

TEST(Laplace, GradientMatchesFiniteDifferences) {
  auto w = make_world(7, 6);
  observe_some(*w, 14);
  for (int part = 0; part < 2; ++part) {
    for (const auto& th : {std::vector<double>{std::log(200.0), -0.5}, std::vector<double>{std::log(600.0), 0.4}}) {
      double g[2];
      rt_objective(*w, part, th[0], th[1], g);
      const double h = 1e-4;
      const double f0 = (rt_objective(*w, part, th[0] + h, th[1]) - rt_objective(*w, part, th[0] - h, th[1])) / (2 * h);
      const double f1 = (rt_objective(*w, part, th[0], th[1] + h) - rt_objective(*w, part, th[0], th[1] - h)) / (2 * h);
      EXPECT_NEAR(g[0], f0, 1e-6 * (1.0 + std::fabs(f0))) << "part " << part;
      EXPECT_NEAR(g[1], f1, 1e-6 * (1.0 + std::fabs(f1))) << "part " << part;
      // the same objective from the dense oracle
      const auto pb = dense_problem(*w, part);
      EXPECT_LT(rel(rt_objective(*w, part, th[0], th[1]), sarrt_test::dense_objective(pb, th[0], th[1])), 1e-9);
    }
  }
}

// ------------------------------------------------------------------ EB

TEST(EmpiricalBayes, FitMatchesBruteForceGrid) {
  auto w = make_world(6, 5);
  observe_some(*w, 20);
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE("part " + std::to_string(part));
    const auto pb = dense_problem(*w, part);
    // coarse grid, then three refinements around the best point (13 x 13
    // points per level: the dense oracle is slow, under ASan especially)
    double best[2] = {0, 0}, bestF = -1e300;
    double c0 = std::log(240.0), c1 = 0.0, half0 = 2.5, half1 = 3.0;
    for (int level = 0; level < 4; ++level) {
      const int K = 12;
      const double lc0 = c0, lc1 = c1;
      for (int a = 0; a <= K; ++a)
        for (int b = 0; b <= K; ++b) {
          const double t0 = lc0 - half0 + 2 * half0 * a / K, t1 = lc1 - half1 + 2 * half1 * b / K;
          const double F = sarrt_test::dense_objective(pb, t0, t1);
          if (F > bestF) {
            bestF = F;
            best[0] = t0;
            best[1] = t1;
          }
        }
      c0 = best[0];
      c1 = best[1];
      half0 *= 2.0 / K * 2.0;
      half1 *= 2.0 / K * 2.0;
    }
    const double grid_step = 0.5 * std::max(half0, half1);  // spacing of the last level
    auto post = new_post(*w, part);
    const auto opt = sarrt::laplace_fit_options(w->model[part]);
    sarrt::LaplaceReport rep{};
    {
      NoAllocGuard g;
      ASSERT_EQ(sarrt::laplace_fit(w->model[part], *w->data[part], opt, *w->s, post.get(), &rep), Status::kOk);
    }
    EXPECT_EQ(rep.outcome, sarrt::Outcome::kConverged);
    EXPECT_LT(std::fabs(post->grad[0]) + std::fabs(post->grad[1]), 1e-5);
    const double Frt = post->log_ml + post->log_prior;
    EXPECT_GE(Frt, bestF - 1e-9) << "grid found a better theta";
    EXPECT_NEAR(post->theta[0], best[0], 2 * grid_step + 1e-3);
    EXPECT_NEAR(post->theta[1], best[1], 2 * grid_step + 1e-3);
    EXPECT_LT(rel(Frt, sarrt_test::dense_objective(pb, post->theta[0], post->theta[1])), 1e-9);
  }
}

// The EB optimum put on each of the four bounds of the theta box (the box
// cut 0.7 log units inside the unconstrained optimum): laplace_fit must end
// on that bound, converged (projected gradient small), with F at least the
// best of a brute-force grid of the dense oracle along the bound.
TEST(EmpiricalBayes, OptimumOnEachBoundMatchesGridAlongTheBound) {
  auto w = make_world(6, 5);
  observe_some(*w, 20);
  for (int part = 0; part < 2; ++part) {
    const auto pb = dense_problem(*w, part);
    auto free_fit = new_post(*w, part);
    ASSERT_EQ(sarrt::laplace_fit(w->model[part], *w->data[part], sarrt::laplace_fit_options(w->model[part]), *w->s,
                                 free_fit.get(), nullptr),
              Status::kOk);
    std::printf("part %d free optimum theta %.4f %.4f grad %.2g %.2g\n", part, free_fit->theta[0], free_fit->theta[1],
                free_fit->grad[0], free_fit->grad[1]);
    for (int which = 0; which < 4; ++which) {  // rho max, rho min, sigma max, sigma min
      SCOPED_TRACE("part " + std::to_string(part) + " bound " + std::to_string(which));
      auto opt = sarrt::laplace_fit_options(w->model[part]);
      const int k = which / 2, other = 1 - k;
      const bool upper = which % 2 == 0;
      const double b = free_fit->theta[k] + (upper ? -0.7 : 0.7);
      double* lo[2] = {&opt.log_rho_min, &opt.log_sigma_min};
      double* hi[2] = {&opt.log_rho_max, &opt.log_sigma_max};
      (upper ? *hi[k] : *lo[k]) = b;
      auto post = new_post(*w, part);
      sarrt::LaplaceReport rep{};
      {
        NoAllocGuard g;
        ASSERT_EQ(sarrt::laplace_fit(w->model[part], *w->data[part], opt, *w->s, post.get(), &rep), Status::kOk);
      }
      std::printf("  bound %d at %.4f: theta %.4f %.4f grad %.3g %.3g outcome %d eb %d\n", which, b, post->theta[0],
                  post->theta[1], post->grad[0], post->grad[1], static_cast<int>(rep.outcome), rep.eb_steps);
      EXPECT_EQ(rep.outcome, sarrt::Outcome::kConverged);
      EXPECT_EQ(post->theta[k], b);
      EXPECT_LT(std::fabs(post->grad[other]), 1e-5);
      EXPECT_GT(upper ? post->grad[k] : -post->grad[k], 0.0) << "the bound is not active";
      // grid along the bound: 3 levels of 21 points
      double c = free_fit->theta[other], half = 3.0, best = -1e300, arg = c;
      for (int level = 0; level < 3; ++level) {
        const double lc = c;
        for (int a = 0; a <= 20; ++a) {
          const double t = lc - half + 2 * half * a / 20.0;
          double th[2];
          th[k] = b;
          th[other] = t;
          const double F = sarrt_test::dense_objective(pb, th[0], th[1]);
          if (F > best) {
            best = F;
            arg = t;
          }
        }
        c = arg;
        half /= 5.0;
      }
      const double Frt = post->log_ml + post->log_prior;
      EXPECT_GE(Frt, best - 1e-8) << "the grid along the bound found a better theta";
      EXPECT_NEAR(post->theta[other], arg, 2 * half + 1e-3);
      EXPECT_LT(rel(Frt, sarrt_test::dense_objective(pb, post->theta[0], post->theta[1])), 1e-9);
    }
  }
}

struct Tracking {
  double theta, eta, sd;
};

// Observes 30 cells one by one, runs laplace_update (options with
// max_eb_steps = eb_steps) on both parts after each, compares with a
// from-scratch laplace_fit from the 6th observation on.
Tracking track_incremental(int eb_steps) {
  Tracking tr{1e9, 1e9, 1e9};
  auto w = make_world(10, 8);
  std::mt19937_64 rng(7);
  std::vector<int> order(static_cast<size_t>(w->N));
  for (int c = 0; c < w->N; ++c) order[static_cast<size_t>(c)] = c;
  std::shuffle(order.begin(), order.end(), rng);
  std::poisson_distribution<int> pois(2.5);
  std::unique_ptr<sarrt::PartPosterior> up[2] = {new_post(*w, 0), new_post(*w, 1)};
  double worst_theta = 0, worst_eta = 0, worst_sd = 0;
  const int steps = 30;
  for (int k = 0; k < steps; ++k) {
    const int c = order[static_cast<size_t>(k)];
    const double n = pois(rng);
    observe(*w, c, n, 1.0, std::floor(n * 0.3));
    for (int part = 0; part < 2; ++part) {
      auto opt = sarrt::laplace_update_options(w->model[part]);
      opt.max_eb_steps = eb_steps;
      const sarrt::Budget budget{40, 0};
      sarrt::LaplaceReport rep{};
      {
        NoAllocGuard g;
        EXPECT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt, budget, nullptr, *w->s,
                                        up[part].get(), &rep),
                  Status::kOk);
      }
      EXPECT_TRUE(up[part]->valid);
      EXPECT_EQ(up[part]->n_visited, k + 1);
      if (k < 5) continue;  // the first few steps move theta by up to the step cap
      auto fit = new_post(*w, part);
      EXPECT_EQ(sarrt::laplace_fit(w->model[part], *w->data[part], sarrt::laplace_fit_options(w->model[part]), *w->s,
                                   fit.get(), nullptr),
                Status::kOk);
      for (int t = 0; t < 2; ++t) worst_theta = std::max(worst_theta, std::fabs(up[part]->theta[t] - fit->theta[t]));
      for (int cc = 0; cc < w->N; ++cc) {
        worst_eta = std::max(worst_eta, std::fabs(up[part]->eta_mean[cc] - fit->eta_mean[cc]) /
                                            std::sqrt(fit->eta_var[cc]));
        worst_sd = std::max(worst_sd, std::fabs(std::sqrt(up[part]->eta_var[cc] / fit->eta_var[cc]) - 1.0));
      }
    }
  }
  std::printf("max_eb_steps %d: incremental vs fit: worst |dtheta| %.3g, worst |dmean|/sd %.3g, worst |sd ratio - 1| %.3g\n",
              eb_steps, worst_theta, worst_eta, worst_sd);
  tr = Tracking{worst_theta, worst_eta, worst_sd};
  // With the data fixed, repeated updates converge to the fit: in theta when
  // trials are never skipped (eb_gain_tol = 0), and in the objective F to
  // within the default gain threshold otherwise.
  for (int part = 0; part < 2; ++part) {
    auto fit = new_post(*w, part);
    EXPECT_EQ(sarrt::laplace_fit(w->model[part], *w->data[part], sarrt::laplace_fit_options(w->model[part]), *w->s,
                                 fit.get(), nullptr),
              Status::kOk);
    const double F_fit = fit->log_ml + fit->log_prior;
    sarrt::LaplaceReport rep{};
    auto defaults = sarrt::laplace_update_options(w->model[part]);
    for (int r = 0; r < 10; ++r)
      EXPECT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], defaults, sarrt::Budget{40, 0}, nullptr, *w->s,
                                      up[part].get(), &rep),
                Status::kOk);
    EXPECT_GE(up[part]->log_ml + up[part]->log_prior, F_fit - 10 * defaults.eb_gain_tol);
    auto exact = defaults;
    exact.eb_gain_tol = 0.0;
    for (int r = 0; r < 10; ++r)
      EXPECT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], exact, sarrt::Budget{40, 0}, nullptr, *w->s,
                                      up[part].get(), &rep),
                Status::kOk);
    EXPECT_NEAR(up[part]->theta[0], fit->theta[0], 2e-3);
    EXPECT_NEAR(up[part]->theta[1], fit->theta[1], 2e-3);
  }
  return tr;
}

// A mission replay on a 20 x 15 lattice: the UAV explores cells along a
// boustrophedon path from a corner (each cell's counts simulated), one
// update of both parts after every observation (laplace_update with the
// default update options and max_eb_steps = eb_steps, budget `cap`), each
// compared with a from-scratch laplace_fit on the same data, from the first
// observation on. Returns the worst differences and the mean cost.
struct Replay {
  double theta = 0, eta = 0, sd = 0;
  double facts = 0, selinvs = 0;   // per update, both parts
  int max_facts = 0;               // per part and update
};

Replay replay_tracking(int eb_steps, std::int64_t cap, int steps) {
  Replay out;
  auto w = make_world(20, 15);
  std::mt19937_64 rng(7);
  std::poisson_distribution<int> pois(2.5);
  std::unique_ptr<sarrt::PartPosterior> up[2] = {new_post(*w, 0), new_post(*w, 1)};
  // the device starts from the prior posterior at theta_init (as init() does)
  for (int part = 0; part < 2; ++part)
    EXPECT_EQ(sarrt::laplace_at_theta(w->model[part], *w->data[part], w->model[part].theta_init,
                                      sarrt::laplace_update_options(w->model[part]), *w->s, up[part].get(), nullptr),
              Status::kOk);
  auto fit = new_post(*w, 0);
  for (int k = 0; k < steps; ++k) {
    const int row = k / w->nx, col = k % w->nx;
    const int c = row * w->nx + (row % 2 == 0 ? col : w->nx - 1 - col);
    const double n = pois(rng);
    observe(*w, c, n, 1.0, std::floor(n * 0.3));
    for (int part = 0; part < 2; ++part) {
      auto opt = sarrt::laplace_update_options(w->model[part]);
      opt.max_eb_steps = eb_steps;
      sarrt::LaplaceReport rep{};
      {
        NoAllocGuard g;
        EXPECT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt, sarrt::Budget{cap, 0}, nullptr, *w->s,
                                        up[part].get(), &rep),
                  Status::kOk);
      }
      EXPECT_TRUE(up[part]->valid);
      EXPECT_EQ(up[part]->n_visited, k + 1);
      out.facts += rep.factorizations;
      out.selinvs += rep.selinvs;
      out.max_facts = std::max(out.max_facts, rep.factorizations);
      sarrt::laplace_posterior_clear(w->model[part], fit.get());
      EXPECT_EQ(sarrt::laplace_fit(w->model[part], *w->data[part], sarrt::laplace_fit_options(w->model[part]), *w->s,
                                   fit.get(), nullptr),
                Status::kOk);
      if (std::getenv("SARRT_REPLAY_TRACE") != nullptr)
        std::printf("  obs %2d part %d: facts %d selinvs %d eb %d/%d outcome %d dtheta %.4f %.4f  theta %.3f %.3f\n", k + 1,
                    part, rep.factorizations, rep.selinvs, rep.eb_accepted, rep.eb_steps, static_cast<int>(rep.outcome),
                    up[part]->theta[0] - fit->theta[0], up[part]->theta[1] - fit->theta[1], fit->theta[0], fit->theta[1]);
      for (int t = 0; t < 2; ++t) out.theta = std::max(out.theta, std::fabs(up[part]->theta[t] - fit->theta[t]));
      for (int cc = 0; cc < w->N; ++cc) {
        out.eta = std::max(out.eta, std::fabs(up[part]->eta_mean[cc] - fit->eta_mean[cc]) / std::sqrt(fit->eta_var[cc]));
        out.sd = std::max(out.sd, std::fabs(std::sqrt(up[part]->eta_var[cc] / fit->eta_var[cc]) - 1.0));
      }
    }
  }
  out.facts /= steps;
  out.selinvs /= steps;
  std::printf("replay %d obs, max_eb_steps %d, cap %lld: worst |dtheta| %.3g, |dmean|/sd %.3g, |sd ratio - 1| %.3g; "
              "per update (both parts) %.2f factorizations, %.2f selected inverses, max %d per part\n",
              steps, eb_steps, static_cast<long long>(cap), out.theta, out.eta, out.sd, out.facts, out.selinvs,
              out.max_facts);
  return out;
}

TEST(EmpiricalBayes, ReplayTracksFromScratchFit) {
  // The default update (max_eb_steps 6, a trial while the predicted theta
  // step is >= eb_track_step) along the whole replay: theta within 0.01 of
  // the from-scratch fit, posterior means of eta within 0.005 posterior SD.
  const Replay r = replay_tracking(sarrt::laplace_update_options(make_world(4, 4)->model[0]).max_eb_steps, 40, 60);
  EXPECT_LE(r.theta, 0.01);
  EXPECT_LE(r.eta, 0.005);
  EXPECT_LE(r.sd, 0.005);
  // The same check fails with one EB trial per update (the old default).
  const Replay one = replay_tracking(1, 40, 60);
  EXPECT_GT(one.theta, 0.01);
  EXPECT_GT(one.eta, 0.005);
}

// A fake clock that advances by one tick per reading and counts readings.
struct TickClock {
  std::uint64_t t = 0;
  std::uint64_t deadline = 0;
  int readings = 0;
  int below = 0;  // readings < deadline
  static std::uint64_t now(void* ctx) {
    auto* c = static_cast<TickClock*>(ctx);
    ++c->readings;
    ++c->t;
    if (c->t < c->deadline) ++c->below;
    return c->t;
  }
};

// Along a 40-observation replay (both parts, warm posteriors updated with
// the default options and a large cap), each update is also run from a copy
// of the warm posterior under Budget{k, 0} for k = 1..12 and under a
// deadline hit at every possible step of a fake clock. Checks: at most k
// factorizations; selected inverses <= factorizations and <= 3 +
// max_eb_steps; the new data committed with at least one factorization;
// with the deadline, no factorization or selected inverse starts once the
// clock has read >= deadline, the report says kDeadline when it stopped
// anything, and the posterior is either committed (valid, new data) or
// bit-for-bit unchanged.
// sla: with the simplified-Laplace correction (issue 13), whose extra
// factorization is optional work under the same rules.
// Step k of the sweeps' replay: a boustrophedon walk from a corner, counts
// from `pois`, one injured at every third cell.
void observe_walk(World& w, int k, std::poisson_distribution<int>& pois, std::mt19937_64& rng) {
  const int row = k / w.nx, col = k % w.nx;
  const double n = pois(rng);
  observe(w, row * w.nx + (row % 2 == 0 ? col : w.nx - 1 - col), n, 1.0, k % 3 == 0 ? std::min(n, 1.0) : 0.0);
}

// The device's start: the prior posterior at theta_init (as init() does).
void prior_posterior(World& w, int part, sarrt::PartPosterior* post) {
  ASSERT_EQ(sarrt::laplace_at_theta(w.model[part], *w.data[part], w.model[part].theta_init,
                                    sarrt::laplace_update_options(w.model[part]), *w.s, post, nullptr),
            Status::kOk);
}

// ti: with the theta integration (issue 13) as well, 8 more design points
// of optional work (one selected inverse each) under the same rules.
void cap_and_deadline_sweeps(bool sla, bool ti = false) {
  auto w = make_world(16, 12);
  std::mt19937_64 rng(3);
  std::poisson_distribution<int> pois(2.0);
  std::unique_ptr<sarrt::PartPosterior> up[2] = {new_post(*w, 0), new_post(*w, 1)};
  for (int part = 0; part < 2; ++part) prior_posterior(*w, part, up[part].get());
  auto trial = new_post(*w, 0);
  int deadline_stops = 0, uncommitted = 0, cap_stops = 0, max_units = 0, mixed = 0;
  for (int k = 0; k < 40; ++k) {
    observe_walk(*w, k, pois, rng);
    for (int part = 0; part < 2; ++part) {
      SCOPED_TRACE("obs " + std::to_string(k + 1) + " part " + std::to_string(part));
      auto opt = sarrt::laplace_update_options(w->model[part]);
      opt.simplified_laplace = sla;
      opt.theta_integration = ti;
      const int max_selinv = 3 + opt.max_eb_steps + (ti ? sarrt::kCcdPoints - 1 : 0);
      sarrt::LaplaceReport rep{};
      for (std::int64_t cap = 1; cap <= 12; ++cap) {
        *trial = *up[part];
        {
          NoAllocGuard g;
          ASSERT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt, sarrt::Budget{cap, 0}, nullptr, *w->s,
                                          trial.get(), &rep),
                    Status::kOk);
        }
        EXPECT_GE(rep.factorizations, 1);
        EXPECT_LE(rep.factorizations, cap);
        EXPECT_LE(rep.selinvs, rep.factorizations);
        EXPECT_LE(rep.selinvs, max_selinv);
        EXPECT_EQ(trial->n_visited, k + 1);
        if (rep.outcome == sarrt::Outcome::kIterationCap) ++cap_stops;
        if (ti && rep.design_points > 1) ++mixed;
      }
      // the unhurried run: how many clock readings it makes
      TickClock probe;
      probe.deadline = ~0ull;
      const sarrt::Clock pclk{&TickClock::now, &probe};
      *trial = *up[part];
      ASSERT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt, sarrt::Budget{0, ~0ull}, &pclk, *w->s,
                                      trial.get(), &rep),
                Status::kOk);
      for (int j = 1; j <= probe.readings + 2; ++j) {
        TickClock tc;
        tc.deadline = static_cast<std::uint64_t>(j);
        const sarrt::Clock clk{&TickClock::now, &tc};
        *trial = *up[part];
        {
          NoAllocGuard g;
          ASSERT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt, sarrt::Budget{0, tc.deadline}, &clk,
                                          *w->s, trial.get(), &rep),
                    Status::kOk);
        }
        const int units = rep.factorizations + rep.selinvs;
        max_units = std::max(max_units, units);
        EXPECT_LE(units, tc.below) << "a unit started after the clock read the deadline (j " << j << ")";
        if (tc.readings > tc.below) {
          EXPECT_EQ(rep.outcome, sarrt::Outcome::kDeadline) << "j " << j;
          ++deadline_stops;
        }
        EXPECT_LE(rep.selinvs, rep.factorizations);
        if (trial->n_visited == k + 1) {
          EXPECT_TRUE(trial->valid);
          EXPECT_GE(rep.selinvs, 1);
        } else {
          ++uncommitted;
          EXPECT_EQ(rep.outcome, sarrt::Outcome::kDeadline) << "not committed, j " << j;
          EXPECT_EQ(std::memcmp(static_cast<const void*>(trial.get()), static_cast<const void*>(up[part].get()),
                                sizeof(sarrt::PartPosterior)),
                    0);
        }
      }
      ASSERT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt, sarrt::Budget{40, 0}, nullptr, *w->s,
                                      up[part].get(), &rep),
                Status::kOk);
    }
  }
  std::printf("sweeps%s%s: %d cap stops, %d deadline stops (%d uncommitted), at most %d units per update, %d capped "
              "updates mixed design points\n",
              sla ? " (simplified Laplace)" : "", ti ? " (theta integration)" : "", cap_stops, deadline_stops,
              uncommitted, max_units, mixed);
  EXPECT_GT(cap_stops, 0);
  EXPECT_GT(deadline_stops, 0);
  if (ti) EXPECT_GT(mixed, 0);  // the integration ran inside some of the caps
}

TEST(EmpiricalBayes, CapAndDeadlineSweepsOnWarmPosteriorsAlongAReplay) { cap_and_deadline_sweeps(false); }

TEST(EmpiricalBayes, CapAndDeadlineSweepsWithSimplifiedLaplaceAlongAReplay) { cap_and_deadline_sweeps(true); }

TEST(EmpiricalBayes, CapAndDeadlineSweepsWithThetaIntegrationAlongAReplay) { cap_and_deadline_sweeps(true, true); }

// The theta integration of laplace_update (LaplaceOptions::theta_integration)
// along a 40-observation replay (both parts, warm posteriors, Budget{200, 0}):
// after every update the posterior's eta marginals are the mixture over the
// CCD around its theta, from the definition (a laplace_at_theta fit with the
// same options at each design point of ccd_design(post.theta, post.hess),
// weights delta_k exp(F_k - F_0), the centre the same update without the
// integration): eta_var the mixture's variance, and exp(eta_mean + eta_var
// / 2) (population) / E[logistic] (injury) the mixture's expectation of
// exp(eta) / logistic(eta), what the belief map reads; z, theta, log ML
// and the Hessian are bit for bit those of a run without it; the mixture
// widens the marginals on average.
// SARRT_TI_CHECK_OFF=1 runs the on-side with the option off (the check
// against the definition then fails).
TEST(EmpiricalBayes, ThetaIntegrationInUpdateIsTheMixtureAlongAReplay) {
  auto w = make_world(16, 12);
  std::mt19937_64 rng(11);
  std::poisson_distribution<int> pois(2.0);
  std::unique_ptr<sarrt::PartPosterior> on[2] = {new_post(*w, 0), new_post(*w, 1)};
  std::unique_ptr<sarrt::PartPosterior> off[2] = {new_post(*w, 0), new_post(*w, 1)};
  for (int part = 0; part < 2; ++part) {
    prior_posterior(*w, part, on[part].get());
    *off[part] = *on[part];
  }
  auto at = new_post(*w, 0);
  const int N = w->N;
  std::vector<double> em(static_cast<size_t>(N)), e2(static_cast<size_t>(N));
  int checked = 0, full = 0;
  double worst = 0.0, widen_sum = 0.0;
  std::vector<double> moment_gap[2];
  for (int k = 0; k < 40; ++k) {
    observe_walk(*w, k, pois, rng);
    for (int part = 0; part < 2; ++part) {
      SCOPED_TRACE("obs " + std::to_string(k + 1) + " part " + std::to_string(part));
      for (const bool sla : {false, true}) {
        if (sla != (k % 2 == 1)) continue;  // the correction on every other observation
        auto opt = sarrt::laplace_update_options(w->model[part]);
        opt.simplified_laplace = sla;
        auto opt_on = opt;
        opt_on.theta_integration = std::getenv("SARRT_TI_CHECK_OFF") == nullptr;
        sarrt::LaplaceReport r_on{}, r_off{};
        {
          NoAllocGuard g;
          ASSERT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt_on, sarrt::Budget{200, 0}, nullptr, *w->s,
                                          on[part].get(), &r_on),
                    Status::kOk);
        }
        ASSERT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt, sarrt::Budget{200, 0}, nullptr, *w->s,
                                        off[part].get(), &r_off),
                  Status::kOk);
        // the EB path does not see the integration
        EXPECT_EQ(std::memcmp(on[part]->z, off[part]->z, sizeof(double) * static_cast<size_t>(on[part]->n)), 0);
        EXPECT_EQ(on[part]->theta[0], off[part]->theta[0]);
        EXPECT_EQ(on[part]->theta[1], off[part]->theta[1]);
        EXPECT_EQ(on[part]->log_ml, off[part]->log_ml);
        EXPECT_EQ(std::memcmp(on[part]->hess, off[part]->hess, sizeof on[part]->hess), 0);
        EXPECT_EQ(r_on.eb_steps, r_off.eb_steps);
        if (!off[part]->hess_valid) continue;
        // the mixture from its definition
        double pts[2 * sarrt::kCcdPoints], delta[sarrt::kCcdPoints], F[sarrt::kCcdPoints], wk[sarrt::kCcdPoints];
        ASSERT_EQ(sarrt::ccd_design(off[part]->theta, off[part]->hess, sarrt::kCcdF0, pts, delta), Status::kOk);
        F[0] = off[part]->log_ml + off[part]->log_prior;
        std::fill(em.begin(), em.end(), 0.0);
        std::fill(e2.begin(), e2.end(), 0.0);
        std::vector<std::vector<double>> pm(sarrt::kCcdPoints), pv(sarrt::kCcdPoints);
        pm[0].assign(off[part]->eta_mean, off[part]->eta_mean + N);
        pv[0].assign(off[part]->eta_var, off[part]->eta_var + N);
        for (int q = 1; q < sarrt::kCcdPoints; ++q) {
          double th[2] = {pts[2 * q], pts[2 * q + 1]};
          th[0] = std::min(std::max(th[0], opt.log_rho_min), opt.log_rho_max);
          th[1] = std::min(std::max(th[1], opt.log_sigma_min), opt.log_sigma_max);
          *at = *off[part];
          sarrt::LaplaceReport ra{};
          ASSERT_EQ(sarrt::laplace_at_theta(w->model[part], *w->data[part], th, opt, *w->s, at.get(), &ra), Status::kOk);
          F[q] = ra.outcome == sarrt::Outcome::kConverged ? at->log_ml + at->log_prior
                                                           : -std::numeric_limits<double>::infinity();
          pm[static_cast<size_t>(q)].assign(at->eta_mean, at->eta_mean + N);
          pv[static_cast<size_t>(q)].assign(at->eta_var, at->eta_var + N);
        }
        (void)sarrt::ccd_weights(sarrt::kCcdPoints, delta, F, wk);
        for (int q = 0; q < sarrt::kCcdPoints; ++q)
          sarrt::mix_accumulate(N, wk[q], pm[static_cast<size_t>(q)].data(), pv[static_cast<size_t>(q)].data(),
                                em.data(), e2.data());
        // The posterior holds the mixture's variance and the location whose
        // Gaussian has the mixture's E[exp(eta)] / E[logistic(eta)] (what
        // the belief map reads); beside it, how far the Gaussian of the
        // mixture's two moments would be from that expectation.
        double err = 0.0, widen = 0.0;
        for (int c = 0; c < N; ++c) {
          const size_t i = static_cast<size_t>(c);
          double exact = 0.0;
          for (int q = 0; q < sarrt::kCcdPoints; ++q) {
            const double mq = pm[static_cast<size_t>(q)][i], vq = pv[static_cast<size_t>(q)][i];
            exact += wk[q] * (part == 0 ? std::exp(std::min(mq + 0.5 * vq, 100.0)) : sarrt::expected_logistic(mq, vq));
          }
          const double v = e2[i] - em[i] * em[i];
          const double mm = on[part]->eta_mean[c], vv = on[part]->eta_var[c];
          const double belief = part == 0 ? std::exp(mm + 0.5 * vv) : sarrt::expected_logistic(mm, vv);
          const double two = part == 0 ? std::exp(em[i] + 0.5 * v) : sarrt::expected_logistic(em[i], v);
          moment_gap[part].push_back(two / exact - 1.0);
          err = std::max(err, std::fabs(belief / exact - 1.0) + std::fabs(vv - v) / off[part]->eta_var[c]);
          widen += vv / off[part]->eta_var[c] / N;
        }
        worst = std::max(worst, err);
        widen_sum += widen;
        ++checked;
        if (r_on.design_points == sarrt::kCcdPoints) ++full;
        EXPECT_LT(err, 1e-9) << "design points " << r_on.design_points;
        EXPECT_LE(r_on.selinvs, r_on.factorizations);
      }
    }
  }
  std::printf("theta integration in laplace_update: %d updates checked (%d with the whole design), worst "
              "|E[exp or logistic] error| (relative) + |var error|/var %.2e, mean variance ratio mixed / plain %.4f\n",
              checked, full, worst, widen_sum / std::max(checked, 1));
  for (int part = 0; part < 2; ++part) {
    auto& g = moment_gap[part];
    std::sort(g.begin(), g.end());
    std::printf("  part %d: E[%s] of the Gaussian of the mixture's two moments / the mixture's - 1: min %+.4f, "
                "median %+.4f, max %+.4f (the belief uses the mixture's)\n",
                part, part == 0 ? "exp(eta)" : "logistic(eta)", g.front(), g[g.size() / 2], g.back());
  }
  EXPECT_GT(checked, 40);
  EXPECT_GT(full, checked / 2);
  EXPECT_GT(widen_sum / checked, 1.01);  // theta's uncertainty widens the marginals on average
}

// update() (rt.hpp) on the demo mission along a 20-observation replay (6 with
// the theta integration and the simplified-Laplace means on): from
// a copy of the warm workspace, a deadline hit at every possible step of the
// fake clock: no factorization or selected inverse of either part starts
// after the clock read the deadline; when the population part did not reach
// its commit point it reports kDeadline, its posterior (theta, log ML, eta)
// is unchanged, report.observations and diagnostics' n_pending say the data
// are pending, and the next update with a cap commits them.
void update_deadline_sweep(const sarrt::Options& opt, int steps = 20) {
  const auto pack = sarrt_host::build_pack(
      sarrt_host::parse_mission_file(std::string(SARRT_SOURCE_DIR) + "/data/missions/demo.toml"));
  auto ws = std::make_unique<sarrt::Workspace>();
  ASSERT_EQ(sarrt::init(*ws, pack.data(), pack.size, opt), Status::kOk);
  auto copy = std::make_unique<sarrt::Workspace>();
  const int N = sarrt::num_cells(*ws), parts = sarrt::num_parts(*ws);
  std::mt19937_64 rng(5);
  int stops = 0, pending = 0;
  for (int k = 0; k < steps; ++k) {
    const int cell = (k * 37 + 11) % N;
    const double n = std::poisson_distribution<int>(2.0)(rng);
    ASSERT_EQ(sarrt::observe(*ws, sarrt::Observation{cell, n, std::floor(n / 3), 1.0}), Status::kOk);
    TickClock probe;
    probe.deadline = ~0ull;
    const sarrt::Clock pclk{&TickClock::now, &probe};
    sarrt::UpdateReport rep{};
    std::memcpy(static_cast<void*>(copy.get()), ws.get(), sizeof(sarrt::Workspace));
    ASSERT_EQ(sarrt::update(*copy, sarrt::Budget{0, ~0ull}, &pclk, &rep), Status::kOk);
    const sarrt::Diagnostics before = sarrt::diagnostics(*ws);
    for (int j = 1; j <= probe.readings + 2; ++j) {
      SCOPED_TRACE("obs " + std::to_string(k + 1) + " j " + std::to_string(j));
      std::memcpy(static_cast<void*>(copy.get()), ws.get(), sizeof(sarrt::Workspace));
      TickClock tc;
      tc.deadline = static_cast<std::uint64_t>(j);
      const sarrt::Clock clk{&TickClock::now, &tc};
      {
        NoAllocGuard g;
        ASSERT_EQ(sarrt::update(*copy, sarrt::Budget{0, tc.deadline}, &clk, &rep), Status::kOk);
      }
      int units = 0;
      for (int part = 0; part < parts; ++part) units += rep.part[part].factorizations + rep.part[part].selinvs;
      EXPECT_LE(units, tc.below);
      if (tc.readings > tc.below) {
        EXPECT_EQ(rep.outcome, sarrt::Outcome::kDeadline);
        ++stops;
      }
      const sarrt::Diagnostics d = sarrt::diagnostics(*copy);
      EXPECT_EQ(d.n_pending, d.n_observed - rep.observations);
      if (rep.observations != k + 1) {
        ++pending;
        EXPECT_EQ(rep.part[0].outcome, sarrt::Outcome::kDeadline);
        EXPECT_EQ(d.theta[0][0], before.theta[0][0]);
        EXPECT_EQ(d.theta[0][1], before.theta[0][1]);
        EXPECT_EQ(d.log_ml[0], before.log_ml[0]);
        EXPECT_EQ(std::memcmp(sarrt::eta_mean(*copy, 0), sarrt::eta_mean(*ws, 0), sizeof(double) * N), 0);
        EXPECT_EQ(std::memcmp(sarrt::eta_var(*copy, 0), sarrt::eta_var(*ws, 0), sizeof(double) * N), 0);
      }
      if (j % 5 == 0) {  // pending data are committed by the next capped update
        ASSERT_EQ(sarrt::update(*copy, sarrt::Budget{40, 0}, nullptr, &rep), Status::kOk);
        EXPECT_EQ(rep.observations, k + 1);
        EXPECT_EQ(sarrt::diagnostics(*copy).n_pending, 0);
      }
    }
    ASSERT_EQ(sarrt::update(*ws, sarrt::Budget{40, 0}, nullptr, &rep), Status::kOk);
  }
  std::printf("update() deadline sweep%s: %d deadline stops, %d with the population part pending\n",
              opt.theta_integration ? " (theta integration)" : "", stops, pending);
  EXPECT_GT(stops, 0);
  EXPECT_GT(pending, 0);
}

TEST(Runtime, UpdateDeadlineSweepAlongAReplay) { update_deadline_sweep(sarrt::default_options()); }

TEST(Runtime, UpdateDeadlineSweepWithThetaIntegrationAlongAReplay) {
  auto opt = sarrt::default_options();
  opt.theta_integration = true;
  opt.simplified_laplace = true;
  update_deadline_sweep(opt, 6);  // 6 observations: about 4 x the clock readings of an update without it
}

// update() with Options::theta_integration on the demo mission along a
// 30-observation replay, beside a workspace with the option off (same
// observations, Budget{60, 0}): theta and log ML are the same bit for bit;
// the belief map is belief_map of the mixed eta marginals (the accessors)
// and differs from the plain one (relative L1 distance > 1 % after every
// update); from a copy of the warm workspace, caps 1..24: at most k
// factorizations per part, selected inverses <= factorizations, the data
// committed, and the design cut (kIterationCap) when the cap is short.
// SARRT_TI_CHECK_OFF=1 runs the on-side with the option off (the belief
// checks then fail).
TEST(Runtime, ThetaIntegrationChangesTheBeliefAlongAMission) {
  const auto pack = sarrt_host::build_pack(
      sarrt_host::parse_mission_file(std::string(SARRT_SOURCE_DIR) + "/data/missions/demo.toml"));
  auto opt_on = sarrt::default_options();
  opt_on.theta_integration = std::getenv("SARRT_TI_CHECK_OFF") == nullptr;
  auto on = std::make_unique<sarrt::Workspace>(), off = std::make_unique<sarrt::Workspace>();
  auto copy = std::make_unique<sarrt::Workspace>();
  ASSERT_EQ(sarrt::init(*on, pack.data(), pack.size, opt_on), Status::kOk);
  ASSERT_EQ(sarrt::init(*off, pack.data(), pack.size, sarrt::default_options()), Status::kOk);
  const int N = sarrt::num_cells(*on), parts = sarrt::num_parts(*on);
  const double area = sarrt::geometry(*on).cell_area_km2;
  std::vector<double> mu(static_cast<size_t>(N));
  std::vector<std::uint8_t> expl(static_cast<size_t>(N));
  std::mt19937_64 rng(8);
  double min_dist = 1e300;
  int cut = 0, mixed = 0;
  for (int k = 0; k < 30; ++k) {
    SCOPED_TRACE("obs " + std::to_string(k + 1));
    const int cell = (k * 41 + 7) % N;
    const double n = std::poisson_distribution<int>(1.5)(rng);
    const sarrt::Observation ob{cell, n, std::floor(n / 2), 1.0};
    ASSERT_EQ(sarrt::observe(*on, ob), Status::kOk);
    ASSERT_EQ(sarrt::observe(*off, ob), Status::kOk);
    if (k % 6 == 3) {  // cap sweep from a copy of the warm workspace
      for (std::int64_t cap = 1; cap <= 24; cap += (cap < 4 ? 1 : 5)) {
        std::memcpy(static_cast<void*>(copy.get()), on.get(), sizeof(sarrt::Workspace));
        sarrt::UpdateReport rc{};
        {
          NoAllocGuard g;
          ASSERT_EQ(sarrt::update(*copy, sarrt::Budget{cap, 0}, nullptr, &rc), Status::kOk);
        }
        EXPECT_EQ(rc.observations, k + 1);
        for (int part = 0; part < parts; ++part) {
          EXPECT_LE(rc.part[part].factorizations, cap);
          EXPECT_LE(rc.part[part].selinvs, rc.part[part].factorizations);
          if (rc.part[part].design_points > 0 && rc.part[part].design_points < sarrt::kCcdPoints) {
            ++cut;
            EXPECT_NE(rc.part[part].outcome, sarrt::Outcome::kConverged);
          }
        }
      }
    }
    sarrt::UpdateReport r_on{}, r_off{};
    {
      NoAllocGuard g;
      ASSERT_EQ(sarrt::update(*on, sarrt::Budget{60, 0}, nullptr, &r_on), Status::kOk);
    }
    ASSERT_EQ(sarrt::update(*off, sarrt::Budget{60, 0}, nullptr, &r_off), Status::kOk);
    for (int part = 0; part < parts; ++part) {
      double t_on[2], t_off[2];
      ASSERT_EQ(sarrt::theta(*on, part, t_on), Status::kOk);
      ASSERT_EQ(sarrt::theta(*off, part, t_off), Status::kOk);
      EXPECT_EQ(t_on[0], t_off[0]);
      EXPECT_EQ(t_on[1], t_off[1]);
      EXPECT_EQ(sarrt::log_ml(*on, part), sarrt::log_ml(*off, part));
      if (r_on.part[part].design_points == sarrt::kCcdPoints) ++mixed;
    }
    // the belief is the map of the mixed marginals
    for (int c = 0; c < N; ++c) expl[static_cast<size_t>(c)] = sarrt::explored(*on, c) ? 1 : 0;
    sarrt::belief_map(N, area, sarrt::eta_mean(*on, 0), sarrt::eta_var(*on, 0),
                      parts == 2 ? sarrt::eta_mean(*on, 1) : nullptr, parts == 2 ? sarrt::eta_var(*on, 1) : nullptr,
                      expl.data(), mu.data());
    EXPECT_EQ(std::memcmp(mu.data(), sarrt::belief(*on), sizeof(double) * static_cast<size_t>(N)), 0);
    double dist = 0.0, tot = 0.0;
    for (int c = 0; c < N; ++c) {
      dist += std::fabs(sarrt::belief(*on)[c] - sarrt::belief(*off)[c]);
      tot += sarrt::belief(*off)[c];
    }
    min_dist = std::min(min_dist, dist / tot);
  }
  std::printf("update() with theta integration: min relative L1 distance of the belief to the plain one %.4f; "
              "%d part updates mixed the whole design, %d capped ones a part of it\n",
              min_dist, mixed, cut);
  EXPECT_GT(min_dist, 0.01);
  EXPECT_GT(mixed, 30);
  EXPECT_GT(cut, 0);
}

TEST(EmpiricalBayes, BudgetZeroZeroIsInvalid) {
  auto w = make_world(6, 5);
  observe_some(*w, 4);
  auto post = new_post(*w, 0);
  sarrt::LaplaceReport rep{};
  const auto opt = sarrt::laplace_update_options(w->model[0]);
  EXPECT_EQ(sarrt::laplace_update(w->model[0], *w->data[0], opt, sarrt::Budget{0, 0}, nullptr, *w->s, post.get(), &rep),
            Status::kInvalidArgument);
  EXPECT_EQ(sarrt::laplace_update(w->model[0], *w->data[0], opt, sarrt::Budget{0, 5}, nullptr, *w->s, post.get(), &rep),
            Status::kInvalidArgument);
  EXPECT_FALSE(post->valid);
}

TEST(EmpiricalBayes, IncrementalUpdatesTrackFromScratchFit) {
  // Default update (one EB step per observation, with the gradient lagged by
  // one observation: one selected inverse per update). Stated tolerance:
  // theta within 0.25 (log units) of the from-scratch fit, posterior means of
  // eta within 0.1 posterior SD, posterior SDs of eta within 10 %.
  const Tracking fast = track_incremental(1);
  EXPECT_LT(fast.theta, 0.25);
  EXPECT_LT(fast.eta, 0.1);
  EXPECT_LT(fast.sd, 0.10);
  // Three EB steps per observation (two with fresh gradients): theta within
  // 0.02, means within 0.01 SD, SDs within 1 %.
  const Tracking slow = track_incremental(3);
  EXPECT_LT(slow.theta, 0.02);
  EXPECT_LT(slow.eta, 0.01);
  EXPECT_LT(slow.sd, 0.01);
}

TEST(EmpiricalBayes, BudgetCapsFactorizations) {
  auto w = make_world(8, 6);
  observe_some(*w, 12);
  auto post = new_post(*w, 0);
  sarrt::LaplaceReport rep{};
  ASSERT_EQ(sarrt::laplace_update(w->model[0], *w->data[0], sarrt::laplace_update_options(w->model[0]),
                                  sarrt::Budget{2, 0}, nullptr, *w->s, post.get(), &rep),
            Status::kOk);
  EXPECT_LE(rep.factorizations, 2);
  EXPECT_EQ(rep.outcome, sarrt::Outcome::kIterationCap);
  EXPECT_TRUE(post->valid);
}

TEST(EmpiricalBayes, FailureKeepsPreviousPosteriorBitForBit) {
  auto w = make_world(6, 5);
  observe_some(*w, 8);
  for (int part = 0; part < 2; ++part) {
    auto post = new_post(*w, part);
    ASSERT_EQ(sarrt::laplace_fit(w->model[part], *w->data[part], sarrt::laplace_fit_options(w->model[part]), *w->s,
                                 post.get(), nullptr),
              Status::kOk);
    observe(*w, part == 0 ? 29 : 27, 3, 1.0, 1);  // a new cell (observe adds to both parts)
    std::vector<unsigned char> before(sizeof(sarrt::PartPosterior));
    std::memcpy(before.data(), post.get(), before.size());
    auto opt = sarrt::laplace_update_options(w->model[part]);
    opt.min_pivot = 1e300;  // every pivot "fails"
    sarrt::LaplaceReport rep{};
    Status st;
    {
      NoAllocGuard g;
      st = sarrt::laplace_update(w->model[part], *w->data[part], opt, sarrt::Budget{20, 0}, nullptr, *w->s,
                                 post.get(), &rep);
    }
    EXPECT_EQ(st, Status::kNotPositiveDefinite);
    EXPECT_EQ(rep.outcome, sarrt::Outcome::kFailedKeptLast);
    EXPECT_EQ(std::memcmp(before.data(), post.get(), before.size()), 0);
    st = sarrt::laplace_fit(w->model[part], *w->data[part], opt, *w->s, post.get(), &rep);
    EXPECT_EQ(st, Status::kNotPositiveDefinite);
    EXPECT_EQ(std::memcmp(before.data(), post.get(), before.size()), 0);
  }
}

TEST(EmpiricalBayes, PriorPreventsFieldCollapseEarly) {
  // Three empty cells only: without a prior EB would drive sigma to 0.
  auto w = make_world(8, 6);
  for (int c : {0, 9, 18}) observe(*w, c, 0, 1.0, 0);
  auto post = new_post(*w, 0);
  for (int r = 0; r < 10; ++r)
    ASSERT_EQ(sarrt::laplace_update(w->model[0], *w->data[0], sarrt::laplace_update_options(w->model[0]),
                                    sarrt::Budget{40, 0}, nullptr, *w->s, post.get(), nullptr),
              Status::kOk);
  EXPECT_GT(post->theta[1], -2.5);  // sigma stays away from 0
  auto fit = new_post(*w, 0);
  ASSERT_EQ(sarrt::laplace_fit(w->model[0], *w->data[0], sarrt::laplace_fit_options(w->model[0]), *w->s, fit.get(),
                               nullptr),
            Status::kOk);
  EXPECT_GT(fit->theta[1], -2.5);
}

// ------------------------------------------------------------------ calibration

// Coverage of the 90 % intervals m_c +- 1.645 sd_c of eta_c over unvisited
// cells, on data simulated from the model: 12 x 10 lattice, 40 % of cells
// visited, E = 1, beta fixed; theta fixed at (4 cells, 0.8) or drawn per
// replicate from the part's PC prior (restricted to the EB box). Intervals
// from the EB plug-in, at the true theta, and with theta integrated (CCD,
// laplace_integrate_theta), without and with the simplified-Laplace means.
struct Coverage {
  double eb = 0, at_true = 0, ccd = 0, ccd_sla = 0, grid = 0, se = 0;
  // method variants (variants = true): INLA's asymmetric CCD axes (without,
  // with the stretch's Jacobian in the weights), the CCD's SDs x 1.03 / 1.06
  // / 1.09 (what a variance correction of that size could give), and the
  // CCD with corrected means and skew-normal intervals (third cumulant of
  // eta_c from sum_c' g'''_c' Cov(eta_c, eta_c')^3, marginals.hpp).
  double asym = 0, asym_jac = 0, infl[3] = {0, 0, 0};
  double dtheta[2] = {0, 0};  // mean theta_hat - theta_true
  int cells = 0, reps = 0;
};

// One replicate of the calibration study (part 0 of a 12 x 10 world): theta
// (the truth (4 cells, 0.8), or drawn from the PC prior, docs/model.md 3:
// P(rho < x) = exp(-l1 / x), sigma ~ Exp(l2), inside the EB box), the field
// eta = xi + X beta with xi ~ N(0, Q(theta)^-1), and Poisson counts at
// visited_per_10 tenths of the cells in a random order, written into
// w.data[0]. Returns eta; lr, ls are the replicate's log rho, log sigma.
Eigen::VectorXd calibration_replicate(World& w, const sarrt_test::DenseProblem& pb0, const sarrt::LaplaceOptions& box,
                                      bool theta_from_prior, int visited_per_10, std::mt19937_64& rng,
                                      std::normal_distribution<double>& nd,
                                      std::uniform_real_distribution<double>& ud, double* lr, double* ls) {
  const double beta[4] = {0.8, 0.5, -0.3, -0.4};
  const int N = w.N;
  *lr = std::log(4.0 * w.hx);
  *ls = std::log(0.8);
  if (theta_from_prior) {
    const double l1 = -std::log(pb0.p_rho) * pb0.rho0, l2 = -std::log(pb0.p_sigma) / pb0.sigma0;
    do {
      *lr = std::log(-l1 / std::log(ud(rng)));
      *ls = std::log(-std::log(ud(rng)) / l2);
    } while (*lr < box.log_rho_min || *lr > std::log(4.0 * w.hx * w.nx) || *ls < box.log_sigma_min ||
             *ls > box.log_sigma_max);
  }
  const Eigen::MatrixXd Q = sarrt_test::dense_q(pb0, *lr, *ls);
  const Eigen::LLT<Eigen::MatrixXd> llt(Q);
  EXPECT_EQ(llt.info(), Eigen::Success);
  const Eigen::MatrixXd Lc = llt.matrixL();
  Eigen::VectorXd u(N);
  for (int c = 0; c < N; ++c) u(c) = nd(rng);
  const Eigen::VectorXd xi = Lc.transpose().triangularView<Eigen::Upper>().solve(u);  // Cov = Q^-1
  Eigen::VectorXd eta = xi + pb0.X * Eigen::Map<const Eigen::Vector4d>(beta);
  EXPECT_EQ(sarrt::part_data_clear(w.data[0].get(), 0, N), Status::kOk);
  std::vector<int> cells(static_cast<size_t>(N));
  for (int c = 0; c < N; ++c) cells[static_cast<size_t>(c)] = c;
  std::shuffle(cells.begin(), cells.end(), rng);
  for (int v = 0; v < (N * visited_per_10) / 10; ++v) {
    const int c = cells[static_cast<size_t>(v)];
    std::poisson_distribution<int> pd(std::exp(std::min(eta(c), 12.0)));
    EXPECT_EQ(sarrt::part_data_add(w.data[0].get(), c, pd(rng), 1.0), Status::kOk);
  }
  return eta;
}

// grid: also a 7 x 7 grid over +-3 SD of the CCD's standardization (the
// Laplace objective as weights), a reference for the integral over theta.
Coverage calibration(int reps, std::uint64_t seed, bool theta_from_prior, int visited_per_10 = 4,
                     bool grid = false, bool variants = false) {
  auto w = make_world(12, 10);
  const int N = w->N;
  const auto pb0 = dense_problem(*w, 0);
  const auto box = sarrt::laplace_fit_options(w->model[0]);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const double z90 = 1.6448536269514722;
  Coverage cv;
  cv.reps = reps;
  int n_eb = 0, n_true = 0, n_ccd = 0, n_sla = 0, n_grid = 0, n_asym = 0, n_asym_jac = 0, n_infl[3] = {0, 0, 0};
  double stretch_sum[4] = {0, 0, 0, 0};
  std::vector<double> per_rep;
  auto work = new_post(*w, 0);
  std::vector<double> im(static_cast<size_t>(N)), iv(static_cast<size_t>(N));
  for (int r = 0; r < reps; ++r) {
    double lr = 0, ls = 0;
    const Eigen::VectorXd eta = calibration_replicate(*w, pb0, box, theta_from_prior, visited_per_10, rng, nd, ud, &lr, &ls);
    auto post = new_post(*w, 0), at_true = new_post(*w, 0), post_sla = new_post(*w, 0);
    auto fo = sarrt::laplace_fit_options(w->model[0]);
    const double th_true[2] = {lr, ls};
    auto fs = fo;
    fs.simplified_laplace = true;
    sarrt::ThetaIntegration ti{}, ts{};
    sarrt::LaplaceReport irep{};
    {
      NoAllocGuard g;
      EXPECT_EQ(sarrt::laplace_fit(w->model[0], *w->data[0], fo, *w->s, post.get(), nullptr), Status::kOk);
      EXPECT_EQ(sarrt::laplace_at_theta(w->model[0], *w->data[0], th_true, fo, *w->s, at_true.get(), nullptr),
                Status::kOk);
      EXPECT_EQ(sarrt::laplace_integrate_theta(w->model[0], *w->data[0], fo, sarrt::Budget{1000, 0}, nullptr, *w->s,
                                               *post, work.get(), im.data(), iv.data(), &ti, &irep),
                Status::kOk);
    }
    EXPECT_EQ(ti.points, sarrt::kCcdPoints);
    EXPECT_EQ(irep.outcome, sarrt::Outcome::kConverged);
    int cov_r = 0, tot_r = 0;
    for (int c = 0; c < N; ++c) {
      if (w->data[0]->is_visited[c]) continue;
      const size_t k = static_cast<size_t>(c);
      cov_r += std::fabs(eta(c) - post->eta_mean[c]) <= z90 * std::sqrt(post->eta_var[c]);
      n_true += std::fabs(eta(c) - at_true->eta_mean[c]) <= z90 * std::sqrt(at_true->eta_var[c]);
      n_ccd += std::fabs(eta(c) - im[k]) <= z90 * std::sqrt(iv[k]);
      for (int q = 0; q < 3; ++q) n_infl[q] += std::fabs(eta(c) - im[k]) <= z90 * (1.0 + 0.03 * (q + 1)) * std::sqrt(iv[k]);
      ++tot_r;
    }
    if (variants) {
      // INLA's asymmetric axes (Rue, Martino & Chopin 2009 section 6.5, R-INLA's
      // stdev_corr_pos/neg): along each standardized axis z_j of the design,
      // F(theta* + L (+-sqrt2 e_j)) gives the stretch s = sqrt(1 / (F0 - F));
      // each design coordinate is scaled by the stretch of its sign.
      const double a = sarrt::kCcdF0 * std::sqrt(2.0);
      const double L0[2] = {(ti.theta[1][0] - ti.theta[0][0]) / a, (ti.theta[1][1] - ti.theta[0][1]) / a};
      const double L1[2] = {(ti.theta[3][0] - ti.theta[0][0]) / a, (ti.theta[3][1] - ti.theta[0][1]) / a};
      const double F0 = post->log_ml + post->log_prior;
      auto at = new_post(*w, 0);
      auto eval = [&](const double zz[2], double* F) {
        double th[2] = {post->theta[0] + L0[0] * zz[0] + L1[0] * zz[1], post->theta[1] + L0[1] * zz[0] + L1[1] * zz[1]};
        th[0] = std::min(std::max(th[0], box.log_rho_min), box.log_rho_max);
        th[1] = std::min(std::max(th[1], box.log_sigma_min), box.log_sigma_max);
        *at = *post;
        sarrt::LaplaceReport ra{};
        const bool ok = sarrt::laplace_at_theta(w->model[0], *w->data[0], th, fo, *w->s, at.get(), &ra) == Status::kOk &&
                        ra.outcome == sarrt::Outcome::kConverged;
        *F = ok ? at->log_ml + at->log_prior : -std::numeric_limits<double>::infinity();
        return ok;
      };
      double sp[2], sn[2];
      for (int j = 0; j < 2; ++j) {
        double zz[2] = {0, 0}, F = 0;
        zz[j] = std::sqrt(2.0);
        sp[j] = eval(zz, &F) && F0 - F > 0 ? std::sqrt(1.0 / (F0 - F)) : 1.0;
        zz[j] = -std::sqrt(2.0);
        sn[j] = eval(zz, &F) && F0 - F > 0 ? std::sqrt(1.0 / (F0 - F)) : 1.0;
        stretch_sum[2 * j] += sp[j] / reps;
        stretch_sum[2 * j + 1] += sn[j] / reps;
      }
      const double zd[sarrt::kCcdPoints][2] = {{0, 0}, {a, 0}, {-a, 0}, {0, a}, {0, -a}, {sarrt::kCcdF0, sarrt::kCcdF0},
                                              {sarrt::kCcdF0, -sarrt::kCcdF0}, {-sarrt::kCcdF0, sarrt::kCcdF0},
                                              {-sarrt::kCcdF0, -sarrt::kCcdF0}};
      const double f2 = sarrt::kCcdF0 * sarrt::kCcdF0;
      const double dw = 1.0 / ((sarrt::kCcdPoints - 1) * (1.0 + std::exp(-f2) * (f2 - 1.0)));  // marginals.hpp
      std::vector<double> am[2], av[2];
      double tot[2] = {0, 0};
      for (int v = 0; v < 2; ++v) {
        am[v].assign(static_cast<size_t>(N), 0.0);
        av[v].assign(static_cast<size_t>(N), 0.0);
      }
      for (int q = 0; q < sarrt::kCcdPoints; ++q) {
        double zz[2], jac = 1.0;
        for (int j = 0; j < 2; ++j) {
          const double st = zd[q][j] > 0 ? sp[j] : zd[q][j] < 0 ? sn[j] : 1.0;
          zz[j] = zd[q][j] * st;
          jac *= zd[q][j] == 0 ? std::sqrt(sp[j] * sn[j]) : st;
        }
        double F = 0;
        if (q == 0) {
          *at = *post;
          F = F0;
        } else if (!eval(zz, &F)) {
          continue;
        }
        const double dq = q == 0 ? 1.0 - (sarrt::kCcdPoints - 1) * dw : dw;
        const double wk = dq * std::exp(std::min(F - F0, 50.0));
        sarrt::mix_accumulate(N, wk, at->eta_mean, at->eta_var, am[0].data(), av[0].data());
        sarrt::mix_accumulate(N, wk * jac, at->eta_mean, at->eta_var, am[1].data(), av[1].data());
        tot[0] += wk;
        tot[1] += wk * jac;
      }
      for (int v = 0; v < 2; ++v) sarrt::mix_finish(N, tot[v], am[v].data(), av[v].data());
      for (int c = 0; c < N; ++c) {
        if (w->data[0]->is_visited[c]) continue;
        const size_t k = static_cast<size_t>(c);
        n_asym += std::fabs(eta(c) - am[0][k]) <= z90 * std::sqrt(av[0][k]);
        n_asym_jac += std::fabs(eta(c) - am[1][k]) <= z90 * std::sqrt(av[1][k]);
      }
    }
    {
      NoAllocGuard g;
      EXPECT_EQ(sarrt::laplace_fit(w->model[0], *w->data[0], fs, *w->s, post_sla.get(), nullptr), Status::kOk);
      EXPECT_EQ(sarrt::laplace_integrate_theta(w->model[0], *w->data[0], fs, sarrt::Budget{1000, 0}, nullptr, *w->s,
                                               *post_sla, work.get(), im.data(), iv.data(), &ts, nullptr),
                Status::kOk);
    }
    for (int c = 0; c < N; ++c)
      if (!w->data[0]->is_visited[c])
        n_sla += std::fabs(eta(c) - im[static_cast<size_t>(c)]) <= z90 * std::sqrt(iv[static_cast<size_t>(c)]);
    if (grid) {
      // theta* + L z from the design: axial points 1 and 3 are L (a, 0) and L (0, a).
      const double a = sarrt::kCcdF0 * std::sqrt(2.0);
      const double L0[2] = {(ti.theta[1][0] - ti.theta[0][0]) / a, (ti.theta[1][1] - ti.theta[0][1]) / a};
      const double L1[2] = {(ti.theta[3][0] - ti.theta[0][0]) / a, (ti.theta[3][1] - ti.theta[0][1]) / a};
      std::vector<double> gm(static_cast<size_t>(N), 0.0), gv(static_cast<size_t>(N), 0.0);
      auto at = new_post(*w, 0);
      const double F0 = post->log_ml + post->log_prior;
      double tot = 0.0;
      for (int u = -3; u <= 3; ++u)
        for (int v = -3; v <= 3; ++v) {
          double th[2] = {post->theta[0] + L0[0] * u + L1[0] * v, post->theta[1] + L0[1] * u + L1[1] * v};
          th[0] = std::min(std::max(th[0], box.log_rho_min), box.log_rho_max);
          th[1] = std::min(std::max(th[1], box.log_sigma_min), box.log_sigma_max);
          *at = *post;
          if (sarrt::laplace_at_theta(w->model[0], *w->data[0], th, fo, *w->s, at.get(), nullptr) != Status::kOk)
            continue;
          const double wk = std::exp(std::min(at->log_ml + at->log_prior - F0, 50.0));
          tot += wk;
          sarrt::mix_accumulate(N, wk, at->eta_mean, at->eta_var, gm.data(), gv.data());
        }
      sarrt::mix_finish(N, tot, gm.data(), gv.data());
      for (int c = 0; c < N; ++c)
        if (!w->data[0]->is_visited[c])
          n_grid += std::fabs(eta(c) - gm[static_cast<size_t>(c)]) <= z90 * std::sqrt(gv[static_cast<size_t>(c)]);
    }
    n_eb += cov_r;
    cv.cells += tot_r;
    per_rep.push_back(static_cast<double>(cov_r) / tot_r);
    cv.dtheta[0] += (post->theta[0] - lr) / reps;
    cv.dtheta[1] += (post->theta[1] - ls) / reps;
  }
  double mean = 0, var = 0;
  for (double v : per_rep) mean += v / reps;
  for (double v : per_rep) var += (v - mean) * (v - mean) / (reps - 1);
  cv.se = std::sqrt(var / reps);
  cv.eb = static_cast<double>(n_eb) / cv.cells;
  cv.at_true = static_cast<double>(n_true) / cv.cells;
  cv.ccd = static_cast<double>(n_ccd) / cv.cells;
  cv.ccd_sla = static_cast<double>(n_sla) / cv.cells;
  cv.grid = static_cast<double>(n_grid) / cv.cells;
  cv.asym = static_cast<double>(n_asym) / cv.cells;
  cv.asym_jac = static_cast<double>(n_asym_jac) / cv.cells;
  for (int q = 0; q < 3; ++q) cv.infl[q] = static_cast<double>(n_infl[q]) / cv.cells;
  if (variants)
    std::printf("method variants (%s): asymmetric CCD %.4f (with the Jacobian %.4f; mean stretches +/- axis 1 "
                "%.3f / %.3f, axis 2 %.3f / %.3f); CCD with SDs x 1.03 %.4f, x 1.06 %.4f, x 1.09 %.4f\n",
                theta_from_prior ? "theta from the PC prior" : "theta fixed", cv.asym, cv.asym_jac, stretch_sum[0],
                stretch_sum[1], stretch_sum[2], stretch_sum[3], cv.infl[0], cv.infl[1], cv.infl[2]);
  if (grid) std::printf("coverage with theta integrated on a 7 x 7 grid over +-3 SD: %.4f\n", cv.grid);
  std::printf("coverage (%s): EB %.4f, at the true theta %.4f, theta integrated (CCD) %.4f, CCD + simplified "
              "Laplace %.4f, over %d cells in %d replicates (replicate SE %.4f); mean theta_hat - theta_true = "
              "(%.3f, %.3f)\n",
              theta_from_prior ? "theta from the PC prior" : "theta fixed", cv.eb, cv.at_true, cv.ccd, cv.ccd_sla,
              cv.cells, reps, cv.se, cv.dtheta[0], cv.dtheta[1]);
  return cv;
}

TEST(Calibration, NinetyPercentIntervalsOfEtaCoverTheTruth) {
  const Coverage cv = calibration(120, 2024, false, 4, true);
  // At the true theta only the Laplace approximation stands between the
  // intervals and exact Bayesian calibration (fixed effects integrated):
  EXPECT_NEAR(cv.at_true, 0.90, 3 * cv.se + 0.01);
  // Tolerance: cells of one replicate share one field draw, so the
  // replicate-level SE (measured: about 0.009) sets the noise. With theta
  // plugged in by EB the intervals ignore the uncertainty of theta and EB
  // overestimates rho on average here (+0.2 in log rho with 48 visited cells,
  // the PC prior pulls to long ranges), which smooths and narrows them:
  // measured coverage 0.85. We accept [0.80, 0.93]; a bug in Var(eta_c)
  // (missing the fixed-effect terms, or the wrong W) moves it far outside.
  EXPECT_GT(cv.eb, 0.80);
  EXPECT_LT(cv.eb, 0.93);
  // Integrating theta (CCD) carries its uncertainty into the intervals:
  // measured 0.855, with the simplified-Laplace means 0.862; a 7 x 7 grid
  // over +-3 SD gives 0.853, so the CCD is the integral over theta and
  // issue 13's target 0.88 is beyond any integration under this prior (the
  // truth sits at its 11 % quantile of rho; see the test below).
  EXPECT_GT(cv.ccd, cv.eb);
  EXPECT_NEAR(cv.ccd, cv.grid, 0.01);
  EXPECT_GT(cv.ccd_sla, cv.eb);
}

// The method variants of issue 13's coverage study (not run by default: 2 x
// 120 replicates with 13 more Laplace fits each; figures in
// tools/README_sar-fit.md): build/release/tests/test_host_laplace
// --gtest_also_run_disabled_tests --gtest_filter='Calibration.DISABLED_*'
TEST(Calibration, DISABLED_MethodVariants) {
  (void)calibration(120, 2024, false, 4, false, true);
  (void)calibration(120, 99, true, 4, false, true);
}

// Where the fixed-theta shortfall comes from (issue 13; not run by default,
// about 3 min each; figures in tools/README_sar-fit.md):
// build/release/tests/test_host_laplace --gtest_also_run_disabled_tests
//   --gtest_filter='Calibration.DISABLED_ShortfallDiagnosis*'
// The same replicates as calibration() (same seed, same draws), and per
// replicate a wide grid over theta in its own coordinates (log rho_hat +-3,
// log sigma_hat +-2.4, step 0.4, 16 x 13 points inside the EB box, i.e. the
// support of the truncated prior): the posterior of theta there (prior x
// Laplace marginal likelihood) and the mixture of the grid's marginals, a
// reference for any integration design; beside it the same grid with a flat
// prior on (log rho, log sigma) over the box. Per replicate: coverage of the
// EB plug-in, at the true theta and of the wide-grid mixture, EB's error in
// log rho, the grid posterior's mean and SD of log rho against the CCD's SD.
void shortfall_diagnosis(int reps, std::uint64_t seed, bool theta_from_prior) {
  auto w = make_world(12, 10);
  const int N = w->N;
  const auto pb0 = dense_problem(*w, 0);
  const auto box = sarrt::laplace_fit_options(w->model[0]);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const double z90 = 1.6448536269514722;
  const double l1 = -std::log(pb0.p_rho) * pb0.rho0;
  long n_eb = 0, n_true = 0, n_grid = 0, n_flat = 0, n_ccd = 0, n_sla = 0, n_sn = 0, cells = 0;
  // bins: by EB's error in log rho (< -0.25, [-0.25, 0.25], > 0.25), or, with
  // theta from the prior, by the prior quantile of rho_true (quintiles).
  long bin_cells[5] = {0, 0, 0, 0, 0}, bin_grid[5] = {0, 0, 0, 0, 0}, bin_eb[5] = {0, 0, 0, 0, 0};
  int bin_reps[5] = {0, 0, 0, 0, 0};
  double sum_dlr = 0, sum_post_dlr = 0, sum_sd_ratio = 0, sum_cov_x_dlr = 0, sum_cov = 0, sum_dlr2 = 0, sum_cov2 = 0;
  auto work = new_post(*w, 0);
  std::vector<double> im(static_cast<size_t>(N)), iv(static_cast<size_t>(N));
  std::vector<double> gm(static_cast<size_t>(N)), gv(static_cast<size_t>(N)), fm(static_cast<size_t>(N)),
      fv(static_cast<size_t>(N));
  for (int r = 0; r < reps; ++r) {
    double lr = 0, ls = 0;
    const Eigen::VectorXd eta = calibration_replicate(*w, pb0, box, theta_from_prior, 4, rng, nd, ud, &lr, &ls);
    auto post = new_post(*w, 0), at_true = new_post(*w, 0), at = new_post(*w, 0);
    const auto fo = sarrt::laplace_fit_options(w->model[0]);
    const double th_true[2] = {lr, ls};
    sarrt::ThetaIntegration ti{};
    EXPECT_EQ(sarrt::laplace_fit(w->model[0], *w->data[0], fo, *w->s, post.get(), nullptr), Status::kOk);
    EXPECT_EQ(sarrt::laplace_at_theta(w->model[0], *w->data[0], th_true, fo, *w->s, at_true.get(), nullptr),
              Status::kOk);
    EXPECT_EQ(sarrt::laplace_integrate_theta(w->model[0], *w->data[0], fo, sarrt::Budget{1000, 0}, nullptr, *w->s,
                                             *post, work.get(), im.data(), iv.data(), &ti, nullptr),
              Status::kOk);
    // Skew-normal intervals at the EB theta (corrected means, third cumulants).
    auto sla = new_post(*w, 0);
    auto fs = fo;
    fs.simplified_laplace = true;
    std::vector<double> k3(static_cast<size_t>(N));
    EXPECT_EQ(sarrt::laplace_at_theta(w->model[0], *w->data[0], post->theta, fs, *w->s, sla.get(), nullptr),
              Status::kOk);
    EXPECT_EQ(sarrt::laplace_third_cumulants(w->model[0], *w->data[0], fs, *w->s, *sla,
                                             sarrt::CumulantMethod::kSelectedInverse, k3.data()),
              Status::kOk);
    for (int c = 0; c < N; ++c) {
      if (w->data[0]->is_visited[c]) continue;
      n_sla += std::fabs(eta(c) - sla->eta_mean[c]) <= z90 * std::sqrt(sla->eta_var[c]);
      sarrt::SkewNormal sn{};
      EXPECT_EQ(sarrt::skewnormal_fit(sla->eta_mean[c], sla->eta_var[c], k3[static_cast<size_t>(c)], &sn),
                Status::kOk);
      n_sn += eta(c) >= sarrt::skewnormal_quantile(sn, 0.05) && eta(c) <= sarrt::skewnormal_quantile(sn, 0.95);
    }
    // The CCD's SD of log rho: (-H)^-1 from the design's axis 1 (marginals.hpp).
    const double a = sarrt::kCcdF0 * std::sqrt(2.0);
    const double L00 = (ti.theta[1][0] - ti.theta[0][0]) / a;
    const double F0 = post->log_ml + post->log_prior;
    double tot = 0, tot_f = 0, m_lr = 0, m2_lr = 0;
    bool first = true, first_f = true;
    for (int i = 0; i < 16; ++i)
      for (int j = 0; j < 13; ++j) {
        const double th[2] = {post->theta[0] - 3.0 + 0.4 * i, post->theta[1] - 2.4 + 0.4 * j};
        if (th[0] < box.log_rho_min || th[0] > box.log_rho_max || th[1] < box.log_sigma_min ||
            th[1] > box.log_sigma_max)
          continue;
        *at = *post;
        sarrt::LaplaceReport ra{};
        if (sarrt::laplace_at_theta(w->model[0], *w->data[0], th, fo, *w->s, at.get(), &ra) != Status::kOk ||
            ra.outcome != sarrt::Outcome::kConverged)
          continue;
        const double wk = std::exp(std::min(at->log_ml + at->log_prior - F0, 50.0));
        const double wf = std::exp(std::min(at->log_ml - post->log_ml, 50.0));
        if (first) sarrt::mix_start(N, wk, at->eta_mean, at->eta_var, gm.data(), gv.data());
        else sarrt::mix_accumulate(N, wk, at->eta_mean, at->eta_var, gm.data(), gv.data());
        if (first_f) sarrt::mix_start(N, wf, at->eta_mean, at->eta_var, fm.data(), fv.data());
        else sarrt::mix_accumulate(N, wf, at->eta_mean, at->eta_var, fm.data(), fv.data());
        first = first_f = false;
        tot += wk;
        tot_f += wf;
        m_lr += wk * th[0];
        m2_lr += wk * th[0] * th[0];
      }
    sarrt::mix_finish(N, tot, gm.data(), gv.data());
    sarrt::mix_finish(N, tot_f, fm.data(), fv.data());
    m_lr /= tot;
    const double sd_lr = std::sqrt(std::max(m2_lr / tot - m_lr * m_lr, 0.0));
    long c_eb = 0, c_grid = 0, c_tot = 0;
    for (int c = 0; c < N; ++c) {
      if (w->data[0]->is_visited[c]) continue;
      const size_t k = static_cast<size_t>(c);
      c_eb += std::fabs(eta(c) - post->eta_mean[c]) <= z90 * std::sqrt(post->eta_var[c]);
      n_true += std::fabs(eta(c) - at_true->eta_mean[c]) <= z90 * std::sqrt(at_true->eta_var[c]);
      c_grid += std::fabs(eta(c) - gm[k]) <= z90 * std::sqrt(gv[k]);
      n_flat += std::fabs(eta(c) - fm[k]) <= z90 * std::sqrt(fv[k]);
      n_ccd += std::fabs(eta(c) - im[k]) <= z90 * std::sqrt(iv[k]);
      ++c_tot;
    }
    n_eb += c_eb;
    n_grid += c_grid;
    cells += c_tot;
    const double dlr = post->theta[0] - lr, cov = static_cast<double>(c_grid) / c_tot;
    sum_dlr += dlr;
    sum_dlr2 += dlr * dlr;
    sum_cov += cov;
    sum_cov2 += cov * cov;
    sum_cov_x_dlr += cov * dlr;
    sum_post_dlr += m_lr - lr;
    sum_sd_ratio += sd_lr / L00;
    int b;
    if (theta_from_prior) {
      b = std::min(4, static_cast<int>(5.0 * std::exp(-l1 / std::exp(lr))));
    } else {
      b = dlr < -0.25 ? 0 : dlr <= 0.25 ? 1 : 2;
    }
    bin_cells[b] += c_tot;
    bin_grid[b] += c_grid;
    bin_eb[b] += c_eb;
    ++bin_reps[b];
  }
  const double corr = (sum_cov_x_dlr / reps - sum_cov / reps * sum_dlr / reps) /
                      std::sqrt((sum_cov2 / reps - std::pow(sum_cov / reps, 2)) *
                                (sum_dlr2 / reps - std::pow(sum_dlr / reps, 2)));
  std::printf("shortfall (%s, %d replicates, %ld cells): EB %.4f, at the true theta %.4f, CCD %.4f, wide grid "
              "(prior) %.4f, wide grid (flat prior on log theta) %.4f, EB + simplified Laplace %.4f, + skew-normal "
              "%.4f | mean EB error in log rho %+.3f, mean "
              "posterior-mean error %+.3f, mean SD(log rho) grid / CCD %.3f | corr(grid coverage, EB log-rho "
              "error) %+.3f\n",
              theta_from_prior ? "theta from the PC prior" : "theta fixed", reps, cells,
              static_cast<double>(n_eb) / cells, static_cast<double>(n_true) / cells,
              static_cast<double>(n_ccd) / cells, static_cast<double>(n_grid) / cells,
              static_cast<double>(n_flat) / cells, static_cast<double>(n_sla) / cells,
              static_cast<double>(n_sn) / cells, sum_dlr / reps, sum_post_dlr / reps, sum_sd_ratio / reps, corr);
  for (int b = 0; b < (theta_from_prior ? 5 : 3); ++b)
    if (bin_reps[b] > 0)
      std::printf("  %s %d: %d replicates, coverage EB %.4f, wide grid %.4f\n",
                  theta_from_prior ? "prior quintile of rho_true" : "EB log-rho error bin (<-0.25, mid, >0.25)", b,
                  bin_reps[b], static_cast<double>(bin_eb[b]) / bin_cells[b],
                  static_cast<double>(bin_grid[b]) / bin_cells[b]);
}

TEST(Calibration, DISABLED_ShortfallDiagnosisThetaFixed) { shortfall_diagnosis(120, 2024, false); }
TEST(Calibration, DISABLED_ShortfallDiagnosisThetaFromPrior) { shortfall_diagnosis(300, 99, true); }

TEST(Calibration, ThetaIntegratedIntervalsAreCalibratedOverThePrior) {
  // Bayesian calibration: with theta drawn from the PC prior the fully
  // Bayesian intervals cover 90 % on average over the draws; the EB plug-in
  // ignores the uncertainty of theta and covers less.
  // Measured: EB 0.894, CCD 0.904 (SE 0.010); with 10 % or 20 % of the
  // cells visited EB 0.908 / 0.898, CCD 0.924 / 0.913. The shortfall of the
  // fixed-theta study above (truth at the prior's 11 % quantile of rho) is
  // the prior's pull, which no integration over theta removes.
  const Coverage cv = calibration(120, 99, true);
  EXPECT_GE(cv.ccd, 0.88);
  EXPECT_LE(cv.ccd, 0.93);
  EXPECT_GT(cv.ccd, cv.eb);
}

}  // namespace

// ------------------------------------------------------------------ marginals vs MCMC (issue 13)

namespace {

struct MargFigures {
  double mean_err_med = 0, mean_err_max = 0;  // |E_LA(eta) - E_MC(eta)| / SD_MC(eta), over all cells
  double sd_ratio_min = 0;                    // min SD_LA / SD_MC
  double exp_bias_med = 0, exp_abs_med = 0;   // E[exp(eta)] (Poisson) or E[logistic(eta)] (binomial): (LA / MC - 1)
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

MargFigures marg_figures(const sarrt::PartPosterior& post, const sarrt_test::McmcResult& mc, int part) {
  MargFigures f;
  std::vector<double> me, eb, ea;
  f.sd_ratio_min = 1e300;
  for (int c = 0; c < post.n_cells; ++c) {
    const double m = post.eta_mean[c], v = post.eta_var[c];
    me.push_back(std::fabs(m - mc.eta_mean(c)) / mc.eta_sd(c));
    f.sd_ratio_min = std::min(f.sd_ratio_min, std::sqrt(v) / mc.eta_sd(c));
    const double la = part == 0 ? std::exp(m + 0.5 * v) : sarrt::expected_logistic(m, v);
    const double ref = part == 0 ? mc.exp_mean(c) : mc.logistic_mean(c);
    eb.push_back(la / ref - 1.0);
    ea.push_back(std::fabs(la / ref - 1.0));
  }
  f.mean_err_med = median(me);
  f.mean_err_max = *std::max_element(me.begin(), me.end());
  f.exp_bias_med = median(eb);
  f.exp_abs_med = median(ea);
  return f;
}

// A mission on make_world(nx, ny): truth simulated from the model (theta
// = (log 4 cells, log 0.8), E = 1 per visited cell, injury intercept q0),
// cells visited in a random order, both parts updated by laplace_update
// (warm state) with the simplified-Laplace correction after every
// observation; at 10 % and 50 % visited each part is compared with the
// MCMC oracle at the posterior's theta, plain Laplace at the same theta beside.
struct MargCheck {
  double frac;
  int part;
  MargFigures plain, sla;
  sarrt_test::McmcResult mc;
};

// The true fields of a simulated mission at theta = (4 cells, 0.8):
// eta[part] = xi + X beta with xi ~ N(0, Q(theta)^-1) from rng (population
// beta {0.3, 0.5, -0.3, -0.4}, injury {q0, 0.8}).
void draw_true_eta(const World& w, std::mt19937_64& rng, double q0, Eigen::VectorXd eta[2]) {
  const double th_true[2] = {std::log(4.0 * w.hx), std::log(0.8)};
  std::normal_distribution<double> nd;
  const double beta0[4] = {0.3, 0.5, -0.3, -0.4}, beta1[2] = {q0, 0.8};
  for (int part = 0; part < 2; ++part) {
    const auto pb = dense_problem(w, part);
    const Eigen::MatrixXd Q = sarrt_test::dense_q(pb, th_true[0], th_true[1]);
    const Eigen::MatrixXd Lc = Eigen::LLT<Eigen::MatrixXd>(Q).matrixL();
    Eigen::VectorXd u(w.N);
    for (int c = 0; c < w.N; ++c) u(c) = nd(rng);
    const Eigen::VectorXd xi = Lc.transpose().triangularView<Eigen::Upper>().solve(u);
    const Eigen::VectorXd beta = part == 0 ? Eigen::VectorXd(Eigen::Map<const Eigen::Vector4d>(beta0))
                                           : Eigen::VectorXd(Eigen::Map<const Eigen::Vector2d>(beta1));
    eta[part] = xi + pb.X * beta;
  }
}

std::vector<MargCheck> marg_mission(int nx, int ny, std::uint64_t seed, double q0, int samples) {
  auto w = make_world(nx, ny);
  const int N = w->N;
  std::mt19937_64 rng(seed);
  Eigen::VectorXd eta[2];
  draw_true_eta(*w, rng, q0, eta);
  std::vector<int> cells(static_cast<size_t>(N));
  for (int c = 0; c < N; ++c) cells[static_cast<size_t>(c)] = c;
  std::shuffle(cells.begin(), cells.end(), rng);
  std::unique_ptr<sarrt::PartPosterior> post[2] = {new_post(*w, 0), new_post(*w, 1)};
  std::vector<MargCheck> out;
  const int n10 = static_cast<int>(std::lround(0.1 * N)), n50 = static_cast<int>(std::lround(0.5 * N));
  for (int v = 0; v < n50; ++v) {
    const int c = cells[static_cast<size_t>(v)];
    std::poisson_distribution<int> pd(std::exp(eta[0](c)));
    const int n = pd(rng);
    std::binomial_distribution<int> bd(n, 1.0 / (1.0 + std::exp(-eta[1](c))));
    observe(*w, c, n, 1.0, n > 0 ? bd(rng) : 0);
    for (int part = 0; part < 2; ++part) {
      auto opt = sarrt::laplace_update_options(w->model[part]);
      // SARRT_MARG_CORRECTION_OFF=1 runs the mission without the correction
      // (to show that the targets then fail).
      opt.simplified_laplace = std::getenv("SARRT_MARG_CORRECTION_OFF") == nullptr;
      sarrt::LaplaceReport rep{};
      NoAllocGuard g;
      EXPECT_EQ(sarrt::laplace_update(w->model[part], *w->data[part], opt, sarrt::Budget{100, 0}, nullptr, *w->s,
                                      post[part].get(), &rep),
                Status::kOk);
      EXPECT_EQ(rep.corrections, opt.simplified_laplace ? 1 : 0);
    }
    if (v + 1 != n10 && v + 1 != n50) continue;
    for (int part = 0; part < 2; ++part) {
      MargCheck mk;
      mk.frac = static_cast<double>(v + 1) / N;
      mk.part = part;
      sarrt_test::McmcOptions mo;
      mo.samples = samples;
      mo.seed = seed + 17u * static_cast<unsigned>(v + part);
      mk.mc = sarrt_test::mcmc_latent(dense_problem(*w, part), post[part]->theta[0], post[part]->theta[1], mo);
      EXPECT_TRUE(mk.mc.ok);
      mk.sla = marg_figures(*post[part], mk.mc, part);  // the warm posterior of the mission
      auto plain = new_post(*w, part);
      auto opt = sarrt::laplace_fit_options(w->model[part]);
      EXPECT_EQ(sarrt::laplace_at_theta(w->model[part], *w->data[part], post[part]->theta, opt, *w->s, plain.get(),
                                        nullptr),
                Status::kOk);
      mk.plain = marg_figures(*plain, mk.mc, part);
      out.push_back(mk);
    }
  }
  return out;
}

void check_marg(const char* name, const std::vector<MargCheck>& res) {
  ASSERT_EQ(res.size(), 4u);
  for (const auto& k : res) {
    std::printf("%s %2.0f%% visited, part %d: MCMC max SE/SD %.4f (min ESS %.0f, %.1f evals/step), "
                "max rel SE of E[%s] %.4f | median |mean err|/SD plain %.3f, corrected %.3f (max %.3f / %.3f) | "
                "min SD ratio LA/MCMC %.3f | E[%s] median bias plain %+.3f, corrected %+.3f "
                "(median |bias| %.3f / %.3f)\n",
                name, 100 * k.frac, k.part, k.mc.max_se_over_sd, k.mc.min_ess, k.mc.evals_per_sample,
                k.part == 0 ? "exp" : "logistic", k.mc.max_rel_se_exp, k.plain.mean_err_med, k.sla.mean_err_med,
                k.plain.mean_err_max, k.sla.mean_err_max, k.plain.sd_ratio_min,
                k.part == 0 ? "exp(eta)" : "logistic(eta)", k.plain.exp_bias_med, k.sla.exp_bias_med,
                k.plain.exp_abs_med, k.sla.exp_abs_med);
    SCOPED_TRACE(std::string(name) + " part " + std::to_string(k.part) + " at " + std::to_string(k.frac));
    // The oracle's Monte Carlo error is small beside the tolerances below.
    EXPECT_LT(k.mc.max_se_over_sd, 0.05);
    EXPECT_LT(k.mc.max_rel_se_exp, 0.08);
    // Targets of issue 13 (corrected, warm posterior of the mission).
    EXPECT_LE(k.sla.mean_err_med, 0.1);
    EXPECT_LE(std::fabs(k.sla.exp_bias_med), 0.05);
    // ... which plain Laplace misses on these data (so the check has power:
    // switching the correction off fails the two lines above).
    EXPECT_GT(k.plain.mean_err_med, 0.1);
    EXPECT_GT(std::fabs(k.plain.exp_bias_med), 0.05);
  }
}

}  // namespace

TEST(Marginals, SimplifiedLaplaceMatchesMcmcAlongAMission15x10) {
  check_marg("15x10", marg_mission(15, 10, 77, -2.5, 20000));
}

TEST(Marginals, SimplifiedLaplaceMatchesMcmcAlongAMission30x20) {
#if defined(__SANITIZE_ADDRESS__)
  // About 4 min under ASan on a loaded machine; the 15 x 10 case runs the
  // same code paths there.
  GTEST_SKIP() << "30 x 20 MCMC comparison skipped under ASan (the release build runs it)";
#endif
  check_marg("30x20", marg_mission(30, 20, 78, -2.5, 30000));
}

// ------------------------------------------------------------------ skew-normal marginals vs MCMC (issue 13)

namespace {

struct SkewFigures {
  double q_err_gauss = 0, q_err_sn = 0;      // median over visited cells of |q - q_MC| / SD_MC, both 5 % and 95 %
  double q_err_gauss_all = 0, q_err_sn_all = 0;  // the same over all cells
  double k3_ratio_med = 0;                   // median kappa3 / MCMC third central moment, visited cells
  double k3_trunc_max = 0;                   // max |kappa3 - exact sum| / |exact| over cells with |exact| > 1e-3
  double lo_gauss = 0, lo_sn = 0;            // median (q05_LA - q05_MC) / SD_MC at visited cells (signed)
  double hi_gauss = 0, hi_sn = 0;            // the same at 95 %
  double exp_bias_gauss = 0, exp_bias_sn = 0;  // Poisson: median E[exp(eta)] / MCMC - 1 at visited cells
};

// The 15 x 10 lattice of the MCMC comparison above at 10 % visited (same
// truth and visiting order, seed 77, injury intercept -2.5): each part fitted
// to convergence with the simplified-Laplace means, the 5 % and 95 %
// quantiles of eta_c from the Gaussian N(mean, var) and from the
// skew-normal with the third cumulants of laplace_third_cumulants, against
// the MCMC oracle's quantiles at the same theta. SARRT_SKEW_OFF=1 sets the
// cumulants to 0 (the skew-normal is then the Gaussian).
SkewFigures skew_check(int part, int samples, sarrt::CumulantMethod method, std::uint64_t seed = 77, double frac = 0.1,
                       int nx = 15, int ny = 10) {
  auto w = make_world(nx, ny);
  const int N = w->N;
  std::mt19937_64 rng(seed);
  Eigen::VectorXd eta[2];
  draw_true_eta(*w, rng, -2.5, eta);
  std::vector<int> cells(static_cast<size_t>(N));
  for (int c = 0; c < N; ++c) cells[static_cast<size_t>(c)] = c;
  std::shuffle(cells.begin(), cells.end(), rng);
  const int n10 = static_cast<int>(std::lround(frac * N));
  for (int v = 0; v < n10; ++v) {
    const int c = cells[static_cast<size_t>(v)];
    std::poisson_distribution<int> pd(std::exp(eta[0](c)));
    const int n = pd(rng);
    std::binomial_distribution<int> bd(n, 1.0 / (1.0 + std::exp(-eta[1](c))));
    observe(*w, c, n, 1.0, n > 0 ? bd(rng) : 0);
  }
  auto post = new_post(*w, part);
  auto opt = sarrt::laplace_fit_options(w->model[part]);
  opt.simplified_laplace = true;
  EXPECT_EQ(sarrt::laplace_fit(w->model[part], *w->data[part], opt, *w->s, post.get(), nullptr), Status::kOk);
  std::vector<double> k3(static_cast<size_t>(N));
  {
    NoAllocGuard g;
    EXPECT_EQ(sarrt::laplace_third_cumulants(w->model[part], *w->data[part], opt, *w->s, *post, method, k3.data()),
              Status::kOk);
  }
  if (std::getenv("SARRT_SKEW_OFF") != nullptr) std::fill(k3.begin(), k3.end(), 0.0);
  const auto pb = dense_problem(*w, part);
  sarrt_test::McmcOptions mo;
  mo.samples = samples;
  mo.seed = seed + 5u;
  mo.quantiles = true;
  const auto mc = sarrt_test::mcmc_latent(pb, post->theta[0], post->theta[1], mo);
  EXPECT_TRUE(mc.ok);
  // The exact (untruncated) first-order sum, from the dense covariance at the mode.
  const auto dl = sarrt_test::dense_laplace(pb, post->theta[0], post->theta[1]);
  const int p = static_cast<int>(pb.X.cols());
  Eigen::MatrixXd A(N, N + p);
  A << Eigen::MatrixXd::Identity(N, N), pb.X;
  const Eigen::MatrixXd C = A * dl.cov * A.transpose();
  Eigen::VectorXd exact = Eigen::VectorXd::Zero(N);
  for (size_t v = 0; v < pb.cells.size(); ++v) {
    const int cv = pb.cells[v];
    const double e = dl.eta_mean(cv);
    double g3;
    if (part == 0) {
      g3 = -pb.e[v] * std::exp(e);
    } else {
      const double q = 1.0 / (1.0 + std::exp(-e));
      g3 = -pb.e[v] * q * (1.0 - q) * (1.0 - 2.0 * q);
    }
    for (int c = 0; c < N; ++c) exact(c) += g3 * std::pow(C(c, cv), 3);
  }
  SkewFigures f;
  std::vector<double> eg, es, ega, esa, kr, lg, ls, kx, sr, hg, hs, xg, xs;
  const double exact_max = exact.cwiseAbs().maxCoeff();
  const double z90 = 1.6448536269514722;
  for (int c = 0; c < N; ++c) {
    const double m = post->eta_mean[c], sd = std::sqrt(post->eta_var[c]), sdm = mc.eta_sd(c);
    sarrt::SkewNormal sn{};
    EXPECT_EQ(sarrt::skewnormal_fit(m, post->eta_var[c], k3[static_cast<size_t>(c)], &sn), Status::kOk);
    const double g05 = m - z90 * sd, g95 = m + z90 * sd;
    const double s05 = sarrt::skewnormal_quantile(sn, 0.05), s95 = sarrt::skewnormal_quantile(sn, 0.95);
    const double e_g = 0.5 * (std::fabs(g05 - mc.eta_q05(c)) + std::fabs(g95 - mc.eta_q95(c))) / sdm;
    const double e_s = 0.5 * (std::fabs(s05 - mc.eta_q05(c)) + std::fabs(s95 - mc.eta_q95(c))) / sdm;
    ega.push_back(e_g);
    esa.push_back(e_s);
    f.k3_trunc_max = std::max(f.k3_trunc_max, std::fabs(k3[static_cast<size_t>(c)] - exact(c)) / exact_max);
    if (!w->data[part]->is_visited[c]) continue;
    eg.push_back(e_g);
    es.push_back(e_s);
    lg.push_back((g05 - mc.eta_q05(c)) / sdm);
    ls.push_back((s05 - mc.eta_q05(c)) / sdm);
    kr.push_back(k3[static_cast<size_t>(c)] / mc.eta_skew(c));
    kx.push_back(exact(c) / mc.eta_skew(c));
    sr.push_back(sd / sdm);
    hg.push_back((g95 - mc.eta_q95(c)) / sdm);
    hs.push_back((s95 - mc.eta_q95(c)) / sdm);
    if (part == 0) {
      xg.push_back(std::exp(m + 0.5 * post->eta_var[c]) / mc.exp_mean(c) - 1.0);
      xs.push_back(std::exp(sarrt::skewnormal_log_mgf(sn, 1.0)) / mc.exp_mean(c) - 1.0);
    }
  }
  if (part == 0) {
    f.exp_bias_gauss = median(xg);
    f.exp_bias_sn = median(xs);
  }
  f.q_err_gauss = median(eg);
  f.q_err_sn = median(es);
  f.q_err_gauss_all = median(ega);
  f.q_err_sn_all = median(esa);
  f.k3_ratio_med = median(kr);
  f.lo_gauss = median(lg);
  f.lo_sn = median(ls);
  f.hi_gauss = median(hg);
  f.hi_sn = median(hs);
  std::printf("skew-normal [%s] %dx%d %.0f%% visited (seed %d), part %d (%zu visited cells): median |quantile error|/SD at "
              "visited cells Gaussian %.3f, skew-normal %.3f (all cells %.3f / %.3f); median signed 5%% / 95%% error "
              "Gaussian %+.3f / %+.3f, skew-normal %+.3f / %+.3f; median kappa3 / MCMC third moment %.3f (untruncated "
              "%.3f); truncation max error / max |kappa3| %.3f; median SD ratio LA/MCMC %.3f; MCMC max SE/SD %.4f; E[exp] bias Gaussian %+.4f, skew-normal %+.4f\n",
              method == sarrt::CumulantMethod::kExactSolves ? "solves" : "selinv", nx, ny, 100 * frac,
              static_cast<int>(seed), part, eg.size(), f.q_err_gauss, f.q_err_sn,
              f.q_err_gauss_all, f.q_err_sn_all, f.lo_gauss, f.hi_gauss, f.lo_sn, f.hi_sn, f.k3_ratio_med,
              median(kx), f.k3_trunc_max, median(sr), mc.max_se_over_sd, f.exp_bias_gauss, f.exp_bias_sn);
  return f;
}

}  // namespace

TEST(Marginals, SkewNormalIntervalsMatchMcmcQuantiles15x10) {
  // Four missions (seeds 77-80) at 10 % and 50 % visited, third cumulants
  // from the selected inverse. Population part (Poisson): the Gaussian's 5 %
  // quantile sits too high at visited cells (the marginal's long left tail;
  // measured median +0.07 to +0.12 MCMC SD, mean 0.097), the skew-normal's
  // measured +0.02 to +0.05 (mean 0.032), and its median |error| of both
  // endpoints is smaller in every case. Injury part (binomial): the 5 %
  // endpoint moves the right way (measured mean |median error| 0.092 against
  // 0.147), but the 95 % one overshoots (-0.05 to -0.20) because the Gaussian
  // SD is also too small there (SD ratio 0.90-0.99), which the skew-normal
  // with the Gaussian variance does not correct: no endpoint check there.
  // SARRT_SKEW_OFF=1 (cumulants 0: the Gaussian) fails the population
  // checks and the injury 5 % check.
  double lo[2][2] = {{0, 0}, {0, 0}};  // [part][gauss, sn] mean |median signed 5 % error|
  int n = 0;
  for (std::uint64_t seed : {77u, 78u, 79u, 80u})
    for (double frac : {0.1, 0.5}) {
      ++n;
      for (int part = 0; part < 2; ++part) {
        SCOPED_TRACE("part " + std::to_string(part) + " seed " + std::to_string(seed) + " at " + std::to_string(frac));
        const SkewFigures f = skew_check(part, 20000, sarrt::CumulantMethod::kSelectedInverse, seed, frac);
        lo[part][0] += std::fabs(f.lo_gauss);
        lo[part][1] += std::fabs(f.lo_sn);
        if (part == 0) EXPECT_LT(f.q_err_sn, f.q_err_gauss);
      }
    }
  for (int part = 0; part < 2; ++part)
    std::printf("part %d: mean over %d missions of |median signed 5%% endpoint error| / SD: Gaussian %.3f, "
                "skew-normal %.3f\n",
                part, n, lo[part][0] / n, lo[part][1] / n);
  EXPECT_LE(lo[0][1] / n, 0.05);
  EXPECT_GT(lo[0][0] / n, 0.05);  // power: the Gaussian misses it
  EXPECT_LT(lo[1][1], 0.75 * lo[1][0]);
}

// The same comparison with the whole first-order sum (one solve per visited
// cell), more missions and the 30 x 20 lattice (not run by default; figures in
// tools/README_sar-fit.md): build/release/tests/test_host_laplace
// --gtest_also_run_disabled_tests --gtest_filter='Marginals.DISABLED_SkewNormalSweep'
TEST(Marginals, DISABLED_SkewNormalSweep) {
  for (auto method : {sarrt::CumulantMethod::kSelectedInverse, sarrt::CumulantMethod::kExactSolves})
    for (int part = 0; part < 2; ++part)
      for (std::uint64_t seed : {77u, 78u, 79u, 80u, 81u, 82u})
        for (double frac : {0.1, 0.5}) (void)skew_check(part, 20000, method, seed, frac);
  for (int part = 0; part < 2; ++part)
    for (double frac : {0.1, 0.5})
      (void)skew_check(part, 30000, sarrt::CumulantMethod::kSelectedInverse, 78, frac, 30, 20);
}
