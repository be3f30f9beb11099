// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Inference of one model part (rt gmrf / Laplace / EB) on the committed packs
// lap6x5 and lap10x8 (tests/data/missions, tools/make_test_packs): no
// CHOLMOD, GDAL or pack writer at test time, so every target runs it (the
// aarch64 preset under qemu-aarch64). Oracles: the dense Laplace of
// support/dense_laplace (built from the pack's lattice, covariates and priors
// by support/pack_problem), finite differences, a brute-force EB grid and
// from-scratch fits. Every rt call on a posterior runs under NoAllocGuard.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "alloc_guard.hpp"
#include "pack_problem.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/pack.hpp"

namespace {

using sarrt::Status;
using sarrt_test::NoAllocGuard;

// A committed pack bound to both model parts, with empty data.
struct Bound {
  const sarrt_test::PackFile* file = nullptr;
  std::unique_ptr<sarrt::PackScratch> pscratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView view{};
  std::unique_ptr<sarrt::GmrfTableBuffer> gmrf = std::make_unique<sarrt::GmrfTableBuffer>();
  sarrt::LaplaceModel model[2]{};
  std::unique_ptr<sarrt::LaplaceScratchBuffer> scratch = std::make_unique<sarrt::LaplaceScratchBuffer>();
  std::unique_ptr<sarrt::PartDataBuffer> data[2] = {std::make_unique<sarrt::PartDataBuffer>(),
                                              std::make_unique<sarrt::PartDataBuffer>()};
  int N = 0;

  // n persons seen in `cell` with exposure E, m of them injured: both parts.
  void see(int cell, double n, double E, double m) {
    ASSERT_EQ(sarrt::part_data_add(data[0].get(), cell, n, E), Status::kOk);
    ASSERT_EQ(sarrt::part_data_add(data[1].get(), cell, m, n), Status::kOk);
  }
  std::unique_ptr<sarrt::PartPosterior> unfitted(int part) const {
    auto p = std::make_unique<sarrt::PartPosterior>();
    std::memset(static_cast<void*>(p.get()), 0, sizeof(sarrt::PartPosterior));
    sarrt::laplace_posterior_clear(model[part], p.get());
    return p;
  }
  sarrt_test::DenseProblem dense(int part) const {
    return sarrt_test::dense_problem_from_pack(view, part, *data[part]);
  }
};

std::unique_ptr<Bound> bind(const std::string& name) {
  auto b = std::make_unique<Bound>();
  b->file = &sarrt_test::committed_pack(name);
  EXPECT_EQ(sarrt::validate_pack(b->file->data(), b->file->size, *b->pscratch, &b->view), Status::kOk) << name;
  b->N = b->view.n_cells;
  EXPECT_TRUE(b->view.part[1].present) << name << ": the inference packs have both parts";
  EXPECT_EQ(sarrt::gmrf_init(b->view, b->gmrf.get()), Status::kOk);
  for (int part = 0; part < 2; ++part) {
    EXPECT_EQ(sarrt::laplace_model_init(b->view, part, *b->gmrf, &b->model[part]), Status::kOk);
    EXPECT_EQ(sarrt::part_data_clear(b->data[part].get(), part, b->N), Status::kOk);
  }
  return b;
}

// `count` visits at cells spread by a stride coprime with N, counts 0..7,
// injured a share of them, exposures 1 or 0.6.
void see_spread(Bound& b, int count, int stride) {
  for (int k = 0; k < count; ++k) {
    const int cell = (k * stride + 1) % b.N;
    const double n = static_cast<double>((k * 3 + 2) % 8);
    b.see(cell, n, k % 4 == 3 ? 0.6 : 1.0, std::floor(n * ((k % 3) / 3.0)));
  }
}

double rel_err(double a, double b) { return std::fabs(a - b) / (1.0 + std::fabs(b)); }

// Laplace at theta by rt vs the dense oracle: mode, SDs, eta marginals, log
// p(y|theta), log prior.
void check_against_dense(Bound& b, int part, double log_rho, double log_sigma) {
  SCOPED_TRACE("part " + std::to_string(part) + " theta (" + std::to_string(log_rho) + ", " +
               std::to_string(log_sigma) + ")");
  const double th[2] = {log_rho, log_sigma};
  auto post = b.unfitted(part);
  std::vector<double> latent_sd(sarrt::kMaxLatent);
  post->latent_sd = latent_sd.data();
  sarrt::LaplaceReport rep{};
  {
    NoAllocGuard g;
    ASSERT_EQ(sarrt::laplace_at_theta(b.model[part], *b.data[part], th, sarrt::laplace_fit_options(b.model[part]),
                                      *b.scratch, post.get(), &rep),
              Status::kOk);
  }
  EXPECT_EQ(rep.outcome, sarrt::Outcome::kConverged);
  const sarrt_test::DenseResult ref = sarrt_test::dense_laplace(b.dense(part), log_rho, log_sigma);
  ASSERT_TRUE(ref.ok);
  ASSERT_EQ(post->n, static_cast<int>(ref.z.size()));
  double worst[4] = {0, 0, 0, 0};  // z, sd, eta mean, eta var
  for (int i = 0; i < post->n; ++i) {
    worst[0] = std::max(worst[0], rel_err(post->z[i], ref.z(i)));
    worst[1] = std::max(worst[1], std::fabs(post->latent_sd[i] / ref.sd(i) - 1.0));
  }
  for (int c = 0; c < b.N; ++c) {
    worst[2] = std::max(worst[2], rel_err(post->eta_mean[c], ref.eta_mean(c)));
    worst[3] = std::max(worst[3], std::fabs(post->eta_var[c] / ref.eta_var(c) - 1.0));
  }
  for (int k = 0; k < 4; ++k) EXPECT_LT(worst[k], 1e-8) << "quantity " << k;
  EXPECT_LT(rel_err(post->log_ml, ref.log_ml), 1e-8) << post->log_ml << " vs " << ref.log_ml;
  EXPECT_LT(rel_err(post->log_prior, ref.log_prior), 1e-12);
}

// F(theta) = log_ml + log_prior by rt (tight Newton), and its gradient.
double objective(Bound& b, int part, double log_rho, double log_sigma, double grad[2]) {
  const double th[2] = {log_rho, log_sigma};
  auto post = b.unfitted(part);
  sarrt::LaplaceOptions o = sarrt::laplace_fit_options(b.model[part]);
  o.newton_tol = 1e-12;
  EXPECT_EQ(sarrt::laplace_at_theta(b.model[part], *b.data[part], th, o, *b.scratch, post.get(), nullptr),
            Status::kOk);
  if (grad != nullptr) std::copy(post->grad, post->grad + 2, grad);
  return post->log_ml + post->log_prior;
}

}  // namespace

TEST(LaplaceOnPacks, PackIsTheMissionsLattice) {
  auto b = bind("lap6x5");
  EXPECT_EQ(b->view.mission->nx, 6u);
  EXPECT_EQ(b->view.mission->ny, 5u);
  EXPECT_DOUBLE_EQ(b->view.mission->hx, 80.0);
  EXPECT_DOUBLE_EQ(b->view.mission->hy, 70.0);
  EXPECT_EQ(b->view.part[0].p, 4);  // intercept, building, road, forest
  EXPECT_EQ(b->view.part[1].p, 2);  // intercept, bump
}

TEST(LaplaceOnPacks, MatchesDenseOracleOnBothParts) {
  auto b = bind("lap6x5");
  see_spread(*b, 9, 7);
  for (int part = 0; part < 2; ++part) {
    check_against_dense(*b, part, std::log(240.0), 0.0);
    check_against_dense(*b, part, std::log(520.0), -0.7);
  }
}

TEST(LaplaceOnPacks, NoDataGivesThePrior) {
  auto b = bind("lap6x5");
  const double th[2] = {std::log(200.0), 0.2};
  for (int part = 0; part < 2; ++part) {
    check_against_dense(*b, part, th[0], th[1]);
    auto post = b->unfitted(part);
    ASSERT_EQ(sarrt::laplace_at_theta(b->model[part], *b->data[part], th, sarrt::laplace_fit_options(b->model[part]),
                                      *b->scratch, post.get(), nullptr),
              Status::kOk);
    EXPECT_NEAR(post->log_ml, 0.0, 1e-10);  // p(no data | theta) = 1
    const sarrt::PartView& pv = b->view.part[part];
    for (int k = 0; k < pv.p; ++k) {
      EXPECT_NEAR(post->z[b->N + k], pv.fixed[k].prior_mean, 1e-10) << "fixed effect " << k;
      EXPECT_NEAR(post->sd_fixed[k], pv.fixed[k].prior_sd, 1e-8 * pv.fixed[k].prior_sd) << "fixed effect " << k;
    }
  }
}

TEST(LaplaceOnPacks, GradientMatchesFiniteDifferencesAndDenseObjective) {
  auto b = bind("lap10x8");
  see_spread(*b, 14, 9);
  const double h = 1e-4;
  for (int part = 0; part < 2; ++part) {
    for (const double lr : {std::log(180.0), std::log(650.0)}) {
      const double ls = part == 0 ? -0.5 : 0.4;
      double g[2];
      const double F = objective(*b, part, lr, ls, g);
      const double d0 = (objective(*b, part, lr + h, ls, nullptr) - objective(*b, part, lr - h, ls, nullptr)) / (2 * h);
      const double d1 = (objective(*b, part, lr, ls + h, nullptr) - objective(*b, part, lr, ls - h, nullptr)) / (2 * h);
      EXPECT_NEAR(g[0], d0, 1e-6 * (1.0 + std::fabs(d0))) << "part " << part;
      EXPECT_NEAR(g[1], d1, 1e-6 * (1.0 + std::fabs(d1))) << "part " << part;
      EXPECT_LT(rel_err(F, sarrt_test::dense_objective(b->dense(part), lr, ls)), 1e-9) << "part " << part;
    }
  }
}

TEST(EmpiricalBayesOnPacks, FitIsTheMaximumOfABruteForceGrid) {
  // The EB optimizer (laplace_fit: trust-region Newton) against brute force:
  // F on a 13 x 13 grid, zoomed three times around the best point. F is rt's
  // Laplace objective (checked against the dense oracle by the tests above
  // and at both optima below), so the grid costs no dense solves: this test
  // runs under qemu-aarch64 in seconds.
  auto b = bind("lap6x5");
  see_spread(*b, 20, 7);
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE("part " + std::to_string(part));
    const sarrt_test::DenseProblem pb = b->dense(part);
    double best[2] = {std::log(240.0), 0.0}, best_F = -1e300, half[2] = {2.5, 3.0};
    for (int level = 0; level < 4; ++level) {
      const double c0 = best[0], c1 = best[1];
      for (int a = 0; a <= 12; ++a)
        for (int q = 0; q <= 12; ++q) {
          const double t0 = c0 + half[0] * (a / 6.0 - 1.0), t1 = c1 + half[1] * (q / 6.0 - 1.0);
          const double F = objective(*b, part, t0, t1, nullptr);
          if (F > best_F) best_F = F, best[0] = t0, best[1] = t1;
        }
      half[0] /= 3.0;
      half[1] /= 3.0;
    }
    EXPECT_LT(rel_err(best_F, sarrt_test::dense_objective(pb, best[0], best[1])), 1e-9);
    const double spacing = 3.0 * std::max(half[0], half[1]) / 6.0;  // of the last level
    auto post = b->unfitted(part);
    sarrt::LaplaceReport rep{};
    {
      NoAllocGuard g;
      ASSERT_EQ(sarrt::laplace_fit(b->model[part], *b->data[part], sarrt::laplace_fit_options(b->model[part]),
                                   *b->scratch, post.get(), &rep),
                Status::kOk);
    }
    EXPECT_EQ(rep.outcome, sarrt::Outcome::kConverged);
    EXPECT_LT(std::fabs(post->grad[0]) + std::fabs(post->grad[1]), 1e-5);
    const double F_rt = post->log_ml + post->log_prior;
    EXPECT_GE(F_rt, best_F - 1e-9) << "the grid found a higher F";
    EXPECT_NEAR(post->theta[0], best[0], 2 * spacing + 1e-3);
    EXPECT_NEAR(post->theta[1], best[1], 2 * spacing + 1e-3);
    EXPECT_LT(rel_err(F_rt, sarrt_test::dense_objective(pb, post->theta[0], post->theta[1])), 1e-9);
  }
}

namespace {

struct Drift {
  double theta = 0, mean_in_sd = 0, sd_ratio = 0;  // worst over steps 6.. and both parts
};

// 30 visits one at a time in a shuffled order with Poisson(2.5) counts; after
// each, laplace_update (max_eb_steps = eb_steps) on the warm posterior of
// both parts is compared with a from-scratch laplace_fit on the same data.
Drift warm_updates_vs_fits(Bound& b, int eb_steps) {
  std::mt19937_64 rng(11);
  std::vector<int> order(static_cast<std::size_t>(b.N));
  for (int c = 0; c < b.N; ++c) order[static_cast<std::size_t>(c)] = c;
  std::shuffle(order.begin(), order.end(), rng);
  std::poisson_distribution<int> persons(2.5);
  std::unique_ptr<sarrt::PartPosterior> warm[2] = {b.unfitted(0), b.unfitted(1)};
  Drift d;
  for (int k = 0; k < 30; ++k) {
    const double n = persons(rng);
    b.see(order[static_cast<std::size_t>(k)], n, 1.0, std::floor(0.3 * n));
    for (int part = 0; part < 2; ++part) {
      sarrt::LaplaceOptions o = sarrt::laplace_update_options(b.model[part]);
      o.max_eb_steps = eb_steps;
      sarrt::LaplaceReport rep{};
      {
        NoAllocGuard g;
        EXPECT_EQ(sarrt::laplace_update(b.model[part], *b.data[part], o, sarrt::Budget{40, 0}, nullptr, *b.scratch,
                                        warm[part].get(), &rep),
                  Status::kOk);
      }
      EXPECT_TRUE(warm[part]->valid);
      EXPECT_EQ(warm[part]->n_visited, k + 1);
      if (k < 5) continue;  // the first steps move theta by up to the step cap
      auto fit = b.unfitted(part);
      EXPECT_EQ(sarrt::laplace_fit(b.model[part], *b.data[part], sarrt::laplace_fit_options(b.model[part]), *b.scratch,
                                   fit.get(), nullptr),
                Status::kOk);
      for (int t = 0; t < 2; ++t) d.theta = std::max(d.theta, std::fabs(warm[part]->theta[t] - fit->theta[t]));
      for (int c = 0; c < b.N; ++c) {
        const double sd = std::sqrt(fit->eta_var[c]);
        d.mean_in_sd = std::max(d.mean_in_sd, std::fabs(warm[part]->eta_mean[c] - fit->eta_mean[c]) / sd);
        d.sd_ratio = std::max(d.sd_ratio, std::fabs(std::sqrt(warm[part]->eta_var[c]) / sd - 1.0));
      }
    }
  }
  std::printf("lap10x8, max_eb_steps %d: warm update vs fit: |dtheta| %.3g, |dmean|/sd %.3g, |sd ratio - 1| %.3g\n",
              eb_steps, d.theta, d.mean_in_sd, d.sd_ratio);
  return d;
}

}  // namespace

TEST(EmpiricalBayesOnPacks, WarmUpdatesTrackFromScratchFits) {
  // The default update (one EB step per observation, lagged gradient): theta
  // within 0.25 of the fit, means within 0.1 posterior SD, SDs within 15 %
  // (measured on this pack: 0.148, 0.079, 0.134; test_host_laplace's world
  // gives under 10 % for the SDs). Three EB steps: 0.02, 0.01, 1 %.
  {
    auto b = bind("lap10x8");
    const Drift one = warm_updates_vs_fits(*b, 1);
    EXPECT_LT(one.theta, 0.25);
    EXPECT_LT(one.mean_in_sd, 0.1);
    EXPECT_LT(one.sd_ratio, 0.15);
  }
  {
    auto b = bind("lap10x8");
    const Drift three = warm_updates_vs_fits(*b, 3);
    EXPECT_LT(three.theta, 0.02);
    EXPECT_LT(three.mean_in_sd, 0.01);
    EXPECT_LT(three.sd_ratio, 0.01);
  }
}

// laplace.hpp: max_iterations = k > 0 allows at most k factorizations, on
// every warm update (caps 1..3 here, including rejected EB trials).
TEST(EmpiricalBayesOnPacks, IterationCapHoldsOnEveryWarmUpdate) {
  auto b = bind("lap10x8");
  std::unique_ptr<sarrt::PartPosterior> post[2] = {b->unfitted(0), b->unfitted(1)};
  for (int k = 0; k < 12; ++k) {
    b->see((k * 9 + 4) % b->N, static_cast<double>(k % 5), 1.0, k % 5 > 1 ? 1.0 : 0.0);
    for (int part = 0; part < 2; ++part) {
      const std::int64_t cap = 1 + k % 3;
      sarrt::LaplaceReport rep{};
      ASSERT_EQ(sarrt::laplace_update(b->model[part], *b->data[part], sarrt::laplace_update_options(b->model[part]),
                                      sarrt::Budget{cap, 0}, nullptr, *b->scratch, post[part].get(), &rep),
                Status::kOk);
      EXPECT_LE(rep.factorizations, cap) << "step " << k << " part " << part;
      EXPECT_TRUE(post[part]->valid);
      if (rep.factorizations == cap && rep.outcome != sarrt::Outcome::kConverged)
        EXPECT_EQ(rep.outcome, sarrt::Outcome::kIterationCap);
    }
  }
}

TEST(EmpiricalBayesOnPacks, NumericalFailureKeepsTheWarmPosteriorBitForBit) {
  auto b = bind("lap6x5");
  see_spread(*b, 8, 7);
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE("part " + std::to_string(part));
    auto post = b->unfitted(part);
    ASSERT_EQ(sarrt::laplace_fit(b->model[part], *b->data[part], sarrt::laplace_fit_options(b->model[part]),
                                 *b->scratch, post.get(), nullptr),
              Status::kOk);
    b->see(part == 0 ? 27 : 26, 4, 1.0, 1);  // cells see_spread(8, 7) did not visit
    std::vector<unsigned char> before(sizeof(sarrt::PartPosterior));
    std::memcpy(before.data(), post.get(), before.size());
    sarrt::LaplaceOptions o = sarrt::laplace_update_options(b->model[part]);
    o.min_pivot = 1e300;  // every pivot "fails"
    sarrt::LaplaceReport rep{};
    {
      NoAllocGuard g;
      EXPECT_EQ(sarrt::laplace_update(b->model[part], *b->data[part], o, sarrt::Budget{20, 0}, nullptr, *b->scratch,
                                      post.get(), &rep),
                Status::kNotPositiveDefinite);
    }
    EXPECT_EQ(rep.outcome, sarrt::Outcome::kFailedKeptLast);
    EXPECT_EQ(std::memcmp(before.data(), post.get(), before.size()), 0);
    EXPECT_EQ(sarrt::laplace_fit(b->model[part], *b->data[part], o, *b->scratch, post.get(), &rep),
              Status::kNotPositiveDefinite);
    EXPECT_EQ(std::memcmp(before.data(), post.get(), before.size()), 0);
  }
}

TEST(EmpiricalBayesOnPacks, PcPriorKeepsTheFieldFromCollapsing) {
  // Three empty cells: without the PC prior EB would send sigma to 0.
  auto b = bind("lap10x8");
  for (int c : {0, 13, 26}) b->see(c, 0, 1.0, 0);
  auto warm = b->unfitted(0);
  for (int r = 0; r < 10; ++r)
    ASSERT_EQ(sarrt::laplace_update(b->model[0], *b->data[0], sarrt::laplace_update_options(b->model[0]),
                                    sarrt::Budget{40, 0}, nullptr, *b->scratch, warm.get(), nullptr),
              Status::kOk);
  EXPECT_GT(warm->theta[1], -2.5);
  auto fit = b->unfitted(0);
  ASSERT_EQ(sarrt::laplace_fit(b->model[0], *b->data[0], sarrt::laplace_fit_options(b->model[0]), *b->scratch,
                               fit.get(), nullptr),
            Status::kOk);
  EXPECT_GT(fit->theta[1], -2.5);
}
