// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Skewness-corrected marginal means (sarrt/marginals.hpp, issue 13) on the
// committed packs, so every target runs it: the correction against its
// dense formula (support/dense_laplace), its place in the budget, and the
// runtime's belief map using it along a mission. Its accuracy against the
// exact posterior (MCMC oracle, support/mcmc_oracle) is in
// test_host_laplace.cpp (Marginals.*AlongAMission*).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "alloc_guard.hpp"
#include "pack_part.hpp"
#include "pack_problem.hpp"
#include "sarrt/belief.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/marginals.hpp"
#include "sarrt/rt.hpp"

namespace {

using sarrt::Status;
using sarrt_test::NoAllocGuard;

using Part = sarrt_test::PackPart;
using sarrt_test::part_of;

// Visit k of a fixed mission: cell, persons, injured (small counts, many zeros).
struct Visit {
  int cell;
  double n, m;
};
Visit visit(int k, int N) {
  const int cell = (k * 7 + 3) % N;
  const double n = static_cast<double>((k * 5 + 1) % 4);
  return {cell, n, n > 0 && k % 3 == 0 ? 1.0 : 0.0};
}
void add_visit(Part& b, int part, const Visit& v, double area) {
  if (part == 0) ASSERT_EQ(sarrt::part_data_add(b.d.get(), v.cell, v.n, area), Status::kOk);
  else ASSERT_EQ(sarrt::part_data_add(b.d.get(), v.cell, v.m, v.n), Status::kOk);
}
// Part `part` of lap10x8 with the first `visits` visits of the mission.
std::unique_ptr<Part> observed(int part, int visits, double area) {
  auto b = part_of("lap10x8", part);
  for (int k = 0; k < visits; ++k) add_visit(*b, part, visit(k, b->view.n_cells), area);
  return b;
}

// The third derivative in eta of one visited cell's log likelihood with
// exposure e, by its definition (Poisson: -e exp(eta); Bernoulli:
// -e q (1 - q) (1 - 2 q), q = logistic(eta)).
double dense_g3(const sarrt_test::DenseProblem& pb, double eta, double e) {
  if (pb.likelihood == 0) return -e * std::exp(eta);
  const double q = 1.0 / (1.0 + std::exp(-eta));
  return -e * q * (1.0 - q) * (1.0 - 2.0 * q);
}

// The mean shift (A delta)_c of sarrt/marginals.hpp from the dense oracle:
// delta = Sigma A' h, h_c = 1/2 g'''_c Var(eta_c), g''' by its definition.
Eigen::VectorXd dense_shift(const sarrt_test::DenseProblem& pb, const sarrt_test::DenseResult& dr) {
  const int N = pb.nx * pb.ny, n = static_cast<int>(pb.X.cols()) + N;
  const Eigen::MatrixXd A = sarrt_test::dense_design(pb);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  for (size_t v = 0; v < pb.cells.size(); ++v) {
    const int c = pb.cells[v];
    const double eta = dr.eta_mean(c), e = pb.e[v];
    const double g3 = dense_g3(pb, eta, e);
    rhs += A.row(c).transpose() * (0.5 * g3 * dr.eta_var(c));
  }
  return A * (dr.cov * rhs);
}

TEST(Marginals, MeanCorrectionMatchesItsDenseFormula) {
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE(part);
    auto b = observed(part, 20, 0.8);
    const int N = b->view.n_cells;
    const double th[2] = {b->model.theta_init[0], b->model.theta_init[1] - 0.2};
    auto opt = sarrt::laplace_fit_options(b->model);
    auto plain = b->fresh(), corr = b->fresh();
    sarrt::LaplaceReport rp{}, rc{};
    {
      NoAllocGuard g;
      ASSERT_EQ(sarrt::laplace_at_theta(b->model, *b->d, th, opt, *b->s, plain.get(), &rp), Status::kOk);
      opt.simplified_laplace = true;
      ASSERT_EQ(sarrt::laplace_at_theta(b->model, *b->d, th, opt, *b->s, corr.get(), &rc), Status::kOk);
    }
    EXPECT_EQ(rp.corrections, 0);
    EXPECT_EQ(rc.corrections, 1);
    EXPECT_EQ(rc.factorizations, rp.factorizations + 1);  // the correction's own factorization, counted
    EXPECT_EQ(rc.selinvs, rp.selinvs);
    const auto pb = sarrt_test::dense_problem_from_pack(b->view, part, *b->d);
    const auto dr = sarrt_test::dense_laplace(pb, th[0], th[1]);
    ASSERT_TRUE(dr.ok);
    const Eigen::VectorXd shift = dense_shift(pb, dr);
    double err = 0.0, big = 0.0;
    for (int c = 0; c < N; ++c) {
      err = std::max(err, std::fabs((corr->eta_mean[c] - plain->eta_mean[c]) - shift(c)));
      big = std::max(big, std::fabs(shift(c)) / std::sqrt(dr.eta_var(c)));
      EXPECT_EQ(corr->eta_var[c], plain->eta_var[c]);  // only the means move
    }
    for (int i = 0; i < plain->n; ++i) EXPECT_EQ(corr->z[i], plain->z[i]);  // the mode stays (warm starts)
    std::printf("part %d: largest shift %.3f SD, rt vs dense %.2e\n", part, big, err);
    EXPECT_GT(big, 0.05);  // a correction worth checking
    EXPECT_LT(err, 1e-8);
  }
}

TEST(Marginals, CorrectionIsOptionalWorkInsideTheBudget) {
  // Along a mission of laplace_update calls: with the correction on, every
  // update costs the plain one's factorizations plus one; under a cap equal
  // to the plain cost the correction is refused (means stay plain, outcome
  // kIterationCap), never the committed posterior.
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE(part);
    auto b = part_of("lap10x8", part);
    const int N = b->view.n_cells;
    auto p_off = b->fresh(), p_on = b->fresh(), p_cap = b->fresh();
    auto o_off = sarrt::laplace_update_options(b->model), o_on = o_off;
    o_on.simplified_laplace = true;
    int applied = 0;
    for (int k = 0; k < 24; ++k) {
      add_visit(*b, part, visit(k, N), 1.0);
      sarrt::LaplaceReport r_off{}, r_on{}, r_cap{};
      NoAllocGuard g;
      ASSERT_EQ(sarrt::laplace_update(b->model, *b->d, o_off, sarrt::Budget{100, 0}, nullptr, *b->s, p_off.get(),
                                      &r_off), Status::kOk);
      ASSERT_EQ(sarrt::laplace_update(b->model, *b->d, o_on, sarrt::Budget{100, 0}, nullptr, *b->s, p_on.get(),
                                      &r_on), Status::kOk);
      // The correction touches eta_mean only: the EB path is the plain one, bit for bit.
      EXPECT_EQ(p_on->theta[0], p_off->theta[0]);
      EXPECT_EQ(p_on->theta[1], p_off->theta[1]);
      EXPECT_EQ(r_on.factorizations, r_off.factorizations + r_on.corrections);
      applied += r_on.corrections;
      const sarrt::Budget cap{r_off.factorizations, 0};
      ASSERT_EQ(sarrt::laplace_update(b->model, *b->d, o_on, cap, nullptr, *b->s, p_cap.get(), &r_cap), Status::kOk);
      EXPECT_LE(r_cap.factorizations, cap.max_iterations);
      if (r_cap.corrections == 0 && r_off.outcome == sarrt::Outcome::kConverged && b->d->n_visited > 0)
        EXPECT_EQ(r_cap.outcome, sarrt::Outcome::kIterationCap);
    }
    EXPECT_EQ(applied, 24);
  }
}

TEST(Marginals, RuntimeBeliefUsesTheCorrectedMeansAlongAMission) {
  const auto& f = sarrt_test::committed_pack("rt16x12");
  auto ws_off = std::make_unique<sarrt::Workspace>(), ws_on = std::make_unique<sarrt::Workspace>();
  sarrt::Options o = sarrt::default_options();
  ASSERT_FALSE(o.simplified_laplace);  // default off
  ASSERT_EQ(sarrt::init(*ws_off, f.data(), f.size, o), Status::kOk);
  o.simplified_laplace = true;
  ASSERT_EQ(sarrt::init(*ws_on, f.data(), f.size, o), Status::kOk);
  const int N = sarrt::num_cells(*ws_on);
  const int parts = sarrt::num_parts(*ws_on);
  ASSERT_EQ(parts, 2);
  const sarrt::PackView& pv = *sarrt::pack_view(*ws_on);
  const double area = pv.mission->hx * pv.mission->hy * 1e-6;
  double worst_shift = 0.0;
  for (int k = 0; k < 30; ++k) {
    const Visit v = visit(k, N);
    if (sarrt::explored(*ws_on, v.cell)) continue;
    for (auto* ws : {ws_off.get(), ws_on.get()}) {
      ASSERT_EQ(sarrt::observe(*ws, sarrt::Observation{v.cell, v.n, v.m, 1.0}), Status::kOk);
    }
    sarrt::UpdateReport r_off{}, r_on{};
    {
      NoAllocGuard g;
      ASSERT_EQ(sarrt::update(*ws_off, sarrt::Budget{200, 0}, nullptr, &r_off), Status::kOk);
      ASSERT_EQ(sarrt::update(*ws_on, sarrt::Budget{200, 0}, nullptr, &r_on), Status::kOk);
    }
    for (int part = 0; part < parts; ++part) {
      EXPECT_EQ(r_on.part[part].factorizations, r_off.part[part].factorizations + r_on.part[part].corrections);
      double t_on[2], t_off[2];
      ASSERT_EQ(sarrt::theta(*ws_on, part, t_on), Status::kOk);
      ASSERT_EQ(sarrt::theta(*ws_off, part, t_off), Status::kOk);
      EXPECT_EQ(t_on[0], t_off[0]);
      EXPECT_EQ(t_on[1], t_off[1]);
      for (int c = 0; c < N; ++c) {
        const double d = sarrt::eta_mean(*ws_on, part, c) - sarrt::eta_mean(*ws_off, part, c);
        worst_shift = std::max(worst_shift, std::fabs(d) / sarrt::eta_sd(*ws_on, part, c));
      }
    }
    // docs/model.md 5 with the corrected means.
    const double* mu = sarrt::belief(*ws_on);
    const double* m0 = sarrt::eta_mean(*ws_on, 0);
    const double* v0 = sarrt::eta_var(*ws_on, 0);
    const double* m1 = sarrt::eta_mean(*ws_on, 1);
    const double* v1 = sarrt::eta_var(*ws_on, 1);
    for (int c = 0; c < N; ++c) {
      const double want = sarrt::explored(*ws_on, c) ? 0.0
                                                     : area * std::exp(m0[c] + 0.5 * v0[c]) *
                                                           sarrt::expected_logistic(m1[c], v1[c]);
      EXPECT_NEAR(mu[c], want, 1e-12 * (1.0 + want)) << c;
    }
  }
  std::printf("largest correction of a mean along the mission: %.3f posterior SD\n", worst_shift);
  EXPECT_GT(worst_shift, 0.05);
}

}  // namespace

namespace {

TEST(Marginals, CcdDesignIntegratesAGaussianExactly) {
  // F(theta) = -1/2 (theta - t0)' B (theta - t0): the design with its
  // weights gives the Gaussian's mean and covariance B^-1 exactly.
  const double t0[2] = {5.5, -0.3};
  const double hess[3] = {-9.0, 4.0, -25.0};  // H
  double pts[2 * sarrt::kCcdPoints], delta[sarrt::kCcdPoints], F[sarrt::kCcdPoints], w[sarrt::kCcdPoints];
  ASSERT_EQ(sarrt::ccd_design(t0, hess, sarrt::kCcdF0, pts, delta), Status::kOk);
  double dsum = 0.0;
  for (int k = 0; k < sarrt::kCcdPoints; ++k) {
    const double a = pts[2 * k] - t0[0], b = pts[2 * k + 1] - t0[1];
    F[k] = 0.5 * (hess[0] * a * a + 2.0 * hess[1] * a * b + hess[2] * b * b);
    dsum += delta[k];
  }
  EXPECT_NEAR(dsum, 1.0, 1e-15);
  EXPECT_GT(delta[0], 0.0);
  EXPECT_NEAR(sarrt::ccd_weights(sarrt::kCcdPoints, delta, F, w) > 0.0, 1.0, 0.0);
  double m[2] = {0, 0}, c[3] = {0, 0, 0};
  for (int k = 0; k < sarrt::kCcdPoints; ++k) {
    m[0] += w[k] * pts[2 * k];
    m[1] += w[k] * pts[2 * k + 1];
  }
  for (int k = 0; k < sarrt::kCcdPoints; ++k) {
    const double a = pts[2 * k] - m[0], b = pts[2 * k + 1] - m[1];
    c[0] += w[k] * a * a;
    c[1] += w[k] * a * b;
    c[2] += w[k] * b * b;
  }
  const double det = 9.0 * 25.0 - 16.0;
  EXPECT_NEAR(m[0], t0[0], 1e-14);
  EXPECT_NEAR(m[1], t0[1], 1e-14);
  EXPECT_NEAR(c[0], 25.0 / det, 1e-14);
  EXPECT_NEAR(c[1], 4.0 / det, 1e-14);  // B = -H = [9 -4; -4 25], B^-1 = [25 4; 4 9] / det
  EXPECT_NEAR(c[2], 9.0 / det, 1e-14);
  // Not negative definite, or f0 <= 1 (centre weight <= 0): refused.
  const double bad[3] = {-1.0, 2.0, -1.0};
  EXPECT_EQ(sarrt::ccd_design(t0, bad, sarrt::kCcdF0, pts, delta), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::ccd_design(t0, hess, 1.0, pts, delta), Status::kInvalidArgument);
}

TEST(Marginals, ThetaIntegrationMixesTheDesignAndIsAnytime) {
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE(part);
    auto b = observed(part, 16, 1.0);
    const int N = b->view.n_cells;
    auto mode = b->fresh(), work = b->fresh(), at = b->fresh();
    const auto fo = sarrt::laplace_fit_options(b->model);
    ASSERT_EQ(sarrt::laplace_fit(b->model, *b->d, fo, *b->s, mode.get(), nullptr), Status::kOk);
    ASSERT_TRUE(mode->hess_valid);
    std::vector<double> m(static_cast<size_t>(N)), v(static_cast<size_t>(N));
    sarrt::ThetaIntegration ti{};
    sarrt::LaplaceReport rep{};
    {
      NoAllocGuard g;
      ASSERT_EQ(sarrt::laplace_integrate_theta(b->model, *b->d, fo, sarrt::Budget{1000, 0}, nullptr, *b->s, *mode,
                                               work.get(), m.data(), v.data(), &ti, &rep),
                Status::kOk);
    }
    ASSERT_EQ(ti.points, sarrt::kCcdPoints);
    EXPECT_EQ(rep.outcome, sarrt::Outcome::kConverged);
    EXPECT_EQ(rep.selinvs, sarrt::kCcdPoints - 1);
    // The mixture from its definition: a Laplace fit at each design point.
    std::vector<double> em(static_cast<size_t>(N), 0.0), e2(static_cast<size_t>(N), 0.0);
    double wsum = 0.0;
    for (int k = 0; k < ti.points; ++k) {
      wsum += ti.weight[k];
      ASSERT_EQ(sarrt::laplace_at_theta(b->model, *b->d, ti.theta[k], fo, *b->s, at.get(), nullptr), Status::kOk);
      EXPECT_NEAR(at->log_ml + at->log_prior, ti.F[k], 1e-6 * (1.0 + std::fabs(ti.F[k])));
      for (int c = 0; c < N; ++c) {
        em[static_cast<size_t>(c)] += ti.weight[k] * at->eta_mean[c];
        e2[static_cast<size_t>(c)] += ti.weight[k] * (at->eta_var[c] + at->eta_mean[c] * at->eta_mean[c]);
      }
    }
    EXPECT_NEAR(wsum, 1.0, 1e-12);
    double err = 0.0, widen = 0.0;
    for (int c = 0; c < N; ++c) {
      const size_t k = static_cast<size_t>(c);
      err = std::max(err, std::fabs(m[k] - em[k]) + std::fabs(v[k] - (e2[k] - em[k] * em[k])));
      widen = std::max(widen, v[k] / mode->eta_var[c]);
    }
    EXPECT_LT(err, 1e-6);
    EXPECT_GT(widen, 1.01);  // theta's uncertainty widens some marginal
    // Anytime: a cap cuts the design; the points done are mixed, the cap holds.
    for (std::int64_t cap : {1, 4, 9}) {
      sarrt::ThetaIntegration tc{};
      sarrt::LaplaceReport rc{};
      ASSERT_EQ(sarrt::laplace_integrate_theta(b->model, *b->d, fo, sarrt::Budget{cap, 0}, nullptr, *b->s, *mode,
                                               work.get(), m.data(), v.data(), &tc, &rc),
                Status::kOk);
      EXPECT_LE(rc.factorizations, cap);
      EXPECT_LT(tc.points, sarrt::kCcdPoints);
      EXPECT_EQ(rc.outcome, sarrt::Outcome::kIterationCap);
      for (int c = 0; c < N; ++c) ASSERT_TRUE(std::isfinite(m[static_cast<size_t>(c)]) && v[static_cast<size_t>(c)] > 0.0);
    }
    // No Hessian: refused, nothing written.
    auto nohess = b->fresh();
    *nohess = *mode;
    nohess->hess_valid = false;
    m[0] = 12345.0;
    sarrt::ThetaIntegration tn{};
    EXPECT_EQ(sarrt::laplace_integrate_theta(b->model, *b->d, fo, sarrt::Budget{100, 0}, nullptr, *b->s, *nohess,
                                             work.get(), m.data(), v.data(), &tn, nullptr),
              Status::kInvalidArgument);
    EXPECT_EQ(m[0], 12345.0);
    // work aliasing the mode: refused, the mode unchanged.
    auto same = b->fresh();
    *same = *mode;
    EXPECT_EQ(sarrt::laplace_integrate_theta(b->model, *b->d, fo, sarrt::Budget{100, 0}, nullptr, *b->s, *same,
                                             same.get(), m.data(), v.data(), &tn, nullptr),
              Status::kInvalidArgument);
    EXPECT_EQ(std::memcmp(static_cast<const void*>(same.get()), static_cast<const void*>(mode.get()),
                          sizeof(sarrt::PartPosterior)),
              0);
  }
}

}  // namespace

namespace {

// FNV-1a over the bytes of n doubles.
std::uint64_t fnv(const double* x, int n, std::uint64_t h) {
  const auto* b = reinterpret_cast<const unsigned char*>(x);
  for (std::size_t i = 0; i < sizeof(double) * static_cast<std::size_t>(n); ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

TEST(Marginals, CorrectedMeansAreTheSameBitsOnEveryTarget) {
  // The corrected means along a mission (both parts, laplace_update with the
  // simplified-Laplace correction) hash to one committed value on every
  // target that runs this test (x86-64, aarch64 under qemu): the correction
  // keeps the runtime's cross-target determinism (targets/README.md).
  std::uint64_t h = 1469598103934665603ull;
  for (int part = 0; part < 2; ++part) {
    auto b = part_of("lap10x8", part);
    auto post = b->fresh();
    auto opt = sarrt::laplace_update_options(b->model);
    opt.simplified_laplace = true;
    for (int k = 0; k < 24; ++k) {
      add_visit(*b, part, visit(k, b->view.n_cells), 1.0);
      sarrt::LaplaceReport rep{};
      ASSERT_EQ(sarrt::laplace_update(b->model, *b->d, opt, sarrt::Budget{100, 0}, nullptr, *b->s, post.get(), &rep),
                Status::kOk);
      ASSERT_EQ(rep.corrections, 1);
      h = fnv(post->eta_mean, b->view.n_cells, h);
    }
  }
  std::printf("hash of the corrected means: %016llx\n", static_cast<unsigned long long>(h));
  EXPECT_EQ(h, 0xc4244c2f8d4ae05aull);  // after the predicted Newton stop of laplace_update (issue 10)
}

}  // namespace

// ------------------------------------------------------------------ third cumulants and skew-normal

namespace {

// kappa3_c = sum_{c' visited} g'''_c' Cov(eta_c, eta_c')^3 from the dense oracle.
Eigen::VectorXd dense_kappa3(const sarrt_test::DenseProblem& pb, const sarrt_test::DenseResult& dr) {
  const int N = pb.nx * pb.ny;
  const Eigen::MatrixXd A = sarrt_test::dense_design(pb);
  const Eigen::MatrixXd C = A * dr.cov * A.transpose();
  Eigen::VectorXd k3 = Eigen::VectorXd::Zero(N);
  for (size_t v = 0; v < pb.cells.size(); ++v) {
    const int c2 = pb.cells[v];
    const double eta = dr.eta_mean(c2), e = pb.e[v];
    const double g3 = dense_g3(pb, eta, e);
    for (int c = 0; c < N; ++c) k3(c) += g3 * C(c, c2) * C(c, c2) * C(c, c2);
  }
  return k3;
}

}  // namespace

TEST(Marginals, ThirdCumulantsMatchTheirDenseFormula) {
  for (int part = 0; part < 2; ++part) {
    SCOPED_TRACE(part);
    auto b = observed(part, 20, 0.8);
    const int N = b->view.n_cells;
    const double th[2] = {b->model.theta_init[0], b->model.theta_init[1] - 0.2};
    const auto opt = sarrt::laplace_fit_options(b->model);
    auto post = b->fresh();
    ASSERT_EQ(sarrt::laplace_at_theta(b->model, *b->d, th, opt, *b->s, post.get(), nullptr), Status::kOk);
    const auto pb = sarrt_test::dense_problem_from_pack(b->view, part, *b->d);
    const auto dr = sarrt_test::dense_laplace(pb, th[0], th[1]);
    ASSERT_TRUE(dr.ok);
    const Eigen::VectorXd ref = dense_kappa3(pb, dr);
    std::vector<double> ex(static_cast<size_t>(N)), si(static_cast<size_t>(N));
    const std::vector<unsigned char> before(reinterpret_cast<const unsigned char*>(post.get()),
                                            reinterpret_cast<const unsigned char*>(post.get()) +
                                                sizeof(sarrt::PartPosterior));
    {
      NoAllocGuard g;
      ASSERT_EQ(sarrt::laplace_third_cumulants(b->model, *b->d, opt, *b->s, *post,
                                               sarrt::CumulantMethod::kExactSolves, ex.data()),
                Status::kOk);
      ASSERT_EQ(sarrt::laplace_third_cumulants(b->model, *b->d, opt, *b->s, *post,
                                               sarrt::CumulantMethod::kSelectedInverse, si.data()),
                Status::kOk);
    }
    EXPECT_EQ(std::memcmp(before.data(), post.get(), before.size()), 0);  // the posterior is not changed
    const double big = ref.cwiseAbs().maxCoeff();
    double err_ex = 0.0, err_si = 0.0, err_si_visited = 0.0;
    for (int c = 0; c < N; ++c) {
      err_ex = std::max(err_ex, std::fabs(ex[static_cast<size_t>(c)] - ref(c)));
      err_si = std::max(err_si, std::fabs(si[static_cast<size_t>(c)] - ref(c)));
      if (b->d->is_visited[c]) err_si_visited = std::max(err_si_visited, std::fabs(si[static_cast<size_t>(c)] - ref(c)));
    }
    std::printf("part %d: max |kappa3| %.3e; exact solves vs dense %.2e; selected inverse (stencil) vs dense %.3f "
                "of the max (visited cells %.3f)\n",
                part, big, err_ex, err_si / big, err_si_visited / big);
    EXPECT_GT(big, 1e-3);
    EXPECT_LT(err_ex, 1e-9 * std::max(1.0, big));
    // The stencil truncation leaves the far pairs' conditional part out.
    // Measured: population 0.217 of the max (visited cells 0.015), injury
    // 0.315 (0.148); without the fixed effects' term over all pairs
    // (stencil only) 0.439 (0.156) / 0.329 (0.168), which fails part 0.
    EXPECT_LT(err_si, (part == 0 ? 0.3 : 0.4) * big);
    EXPECT_LT(err_si_visited, (part == 0 ? 0.05 : 0.2) * big);
  }
  // Bad input changes nothing and says why.
  auto b = observed(0, 3, 1.0);
  auto post = b->fresh();
  std::vector<double> k3(static_cast<size_t>(b->view.n_cells), 7.0);
  const auto opt = sarrt::laplace_fit_options(b->model);
  EXPECT_EQ(sarrt::laplace_third_cumulants(b->model, *b->d, opt, *b->s, *post, sarrt::CumulantMethod::kExactSolves,
                                           k3.data()),
            Status::kInvalidArgument);  // never fitted
  EXPECT_EQ(k3[0], 7.0);
  EXPECT_EQ(sarrt::laplace_third_cumulants(b->model, *b->d, opt, *b->s, *post, sarrt::CumulantMethod::kExactSolves,
                                           nullptr),
            Status::kInvalidArgument);
}

TEST(Marginals, SkewNormalMomentsQuantilesAndMgf) {
  // Moments by quadrature of the fitted density, the CDF against the
  // integral, the quantile against the CDF, the MGF against the integral.
  for (double k3 : {0.0, 0.3, -0.3, -0.9, 5.0}) {
    SCOPED_TRACE(k3);
    const double mean = 0.4, var = 0.7;
    sarrt::SkewNormal sn{};
    ASSERT_EQ(sarrt::skewnormal_fit(mean, var, k3, &sn), Status::kOk);
    double m0 = 0, m1 = 0, m2 = 0, m3 = 0, ex = 0, cdf_at = 0;
    const double lo = mean - 15.0, hi = mean + 15.0;
    const int M = 200000;
    const double h = (hi - lo) / M;
    const double x_cdf = lo + 97000 * h;  // a cell boundary near mean - 0.45
    for (int i = 0; i < M; ++i) {
      const double x = lo + (i + 0.5) * h, z = (x - sn.xi) / sn.omega;
      const double f = 2.0 / sn.omega * std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI) *
                       0.5 * std::erfc(-sn.alpha * z / std::sqrt(2.0)) * h;
      m0 += f;
      m1 += f * x;
      ex += f * std::exp(x);
      if (x < x_cdf) cdf_at += f;
    }
    for (int i = 0; i < M; ++i) {
      const double x = lo + (i + 0.5) * h, z = (x - sn.xi) / sn.omega;
      const double f = 2.0 / sn.omega * std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI) *
                       0.5 * std::erfc(-sn.alpha * z / std::sqrt(2.0)) * h;
      m2 += f * (x - m1) * (x - m1);
      m3 += f * (x - m1) * (x - m1) * (x - m1);
    }
    EXPECT_NEAR(m0, 1.0, 1e-8);
    EXPECT_NEAR(m1, mean, 1e-8);
    EXPECT_NEAR(m2, var, 1e-8);
    const double k3_clamped = std::max(-sarrt::kMaxSkewness, std::min(sarrt::kMaxSkewness, k3 / std::pow(var, 1.5))) *
                              std::pow(var, 1.5);
    EXPECT_NEAR(m3, k3_clamped, 1e-7);
    EXPECT_NEAR(sarrt::skewnormal_cdf(sn, x_cdf), cdf_at, 1e-8);
    EXPECT_NEAR(std::exp(sarrt::skewnormal_log_mgf(sn, 1.0)), ex, 1e-8 * ex);
    for (double p : {0.025, 0.05, 0.5, 0.95, 0.975}) {
      const double q = sarrt::skewnormal_quantile(sn, p);
      EXPECT_NEAR(sarrt::skewnormal_cdf(sn, q), p, 1e-12);
    }
    if (k3 == 0.0) {
      EXPECT_NEAR(sarrt::skewnormal_quantile(sn, 0.95), mean + 1.6448536269514722 * std::sqrt(var), 1e-10);
    }
  }
  sarrt::SkewNormal sn{1, 2, 3, 0.5};
  EXPECT_EQ(sarrt::skewnormal_fit(0.0, 0.0, 0.1, &sn), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::skewnormal_fit(0.0, -1.0, 0.1, &sn), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::skewnormal_fit(std::nan(""), 1.0, 0.1, &sn), Status::kInvalidArgument);
  EXPECT_EQ(sn.xi, 1.0);  // not written
  EXPECT_TRUE(std::isnan(sarrt::skewnormal_quantile(sn, 0.0)));
}
