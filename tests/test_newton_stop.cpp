// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// laplace_update's predicted Newton stop (laplace.hpp, issue 10): along a
// mission on a committed pack (both parts, warm posteriors, the default
// update options), the committed mode and marginals are compared with a
// tight Laplace fit (laplace_at_theta, newton_tol 1e-8) at the same theta
// and data: the mode within newton_tol SD, the variances of eta within
// 10 newton_tol (the factor is at most 10 newton_tol SD from the mode).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "pack_part.hpp"
#include "pack_problem.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"

namespace {

using sarrt::Status;

using Part = sarrt_test::PackPart;

TEST(NewtonStop, UpdateModeAndMarginalsMatchATightFitAlongAMission) {
  double worst_mean = 0.0, worst_var = 0.0;
  int updates = 0;
  for (int part = 0; part < 2; ++part) {
    const auto bp = sarrt_test::part_of("lap10x8", part);
    ASSERT_FALSE(::testing::Test::HasFailure());
    Part& b = *bp;
    const int N = b.view.n_cells;
    auto up = b.fresh();
    const auto opt = sarrt::laplace_update_options(b.model);
    for (int k = 0; k < 40; ++k) {
      const int cell = (k * 7 + 3) % N;
      const double n = static_cast<double>((k * 5 + 1) % 4);
      if (part == 0) ASSERT_EQ(sarrt::part_data_add(b.d.get(), cell, n, 1.0), Status::kOk);
      else ASSERT_EQ(sarrt::part_data_add(b.d.get(), cell, n > 0 && k % 3 == 0 ? 1.0 : 0.0, n), Status::kOk);
      sarrt::LaplaceReport rep{};
      ASSERT_EQ(sarrt::laplace_update(b.model, *b.d, opt, sarrt::Budget{100, 0}, nullptr, *b.s, up.get(), &rep),
                Status::kOk);
      ASSERT_EQ(rep.outcome, sarrt::Outcome::kConverged);
      auto tight = b.fresh();
      ASSERT_EQ(sarrt::laplace_at_theta(b.model, *b.d, up->theta, sarrt::laplace_fit_options(b.model), *b.s,
                                        tight.get(), nullptr),
                Status::kOk);
      for (int c = 0; c < N; ++c) {
        worst_mean = std::max(worst_mean, std::fabs(up->eta_mean[c] - tight->eta_mean[c]) / std::sqrt(tight->eta_var[c]));
        worst_var = std::max(worst_var, std::fabs(up->eta_var[c] / tight->eta_var[c] - 1.0));
      }
      ++updates;
    }
    EXPECT_LE(worst_mean, opt.newton_tol) << "part " << part;
    EXPECT_LE(worst_var, 10.0 * opt.newton_tol) << "part " << part;
  }
  std::printf("%d updates: worst |dmean|/sd %.3g, worst |var ratio - 1| %.3g against a tight fit at the same theta\n",
              updates, worst_mean, worst_var);
}

}  // namespace
