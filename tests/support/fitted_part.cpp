// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// fitted_part.cpp: see fitted_part.hpp.
#include "fitted_part.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "pack_problem.hpp"
#include "sarrt/laplace.hpp"

namespace sarrt_test {

namespace {

// A fixed mission's visits: cell, persons, injured.
void add_visits(PackPart& b, int part, int visits) {
  const int N = b.view.n_cells;
  for (int k = 0; k < visits; ++k) {
    const int cell = (k * 7 + 3) % N;
    const double n = static_cast<double>((k * 5 + 1) % 4);
    const double m = n > 0 && k % 3 == 0 ? 1.0 : 0.0;
    if (part == 0) ASSERT_EQ(sarrt::part_data_add(b.d.get(), cell, n, 0.8), sarrt::Status::kOk);
    else ASSERT_EQ(sarrt::part_data_add(b.d.get(), cell, m, n), sarrt::Status::kOk);
  }
}

}  // namespace

FittedPart fitted_lap6x5(int part) {
  FittedPart f;
  f.b = part_of("lap6x5", part);
  add_visits(*f.b, part, 12);
  f.post = f.b->fresh();
  f.latent_sd.assign(static_cast<size_t>(f.b->model.n), 0.0);
  f.post->latent_sd = f.latent_sd.data();
  const double th[2] = {f.b->model.theta_init[0] + 0.1, f.b->model.theta_init[1] - 0.2};
  sarrt::LaplaceReport rep{};
  EXPECT_EQ(sarrt::laplace_at_theta(f.b->model, *f.b->d, th, sarrt::laplace_fit_options(f.b->model), *f.b->s,
                                    f.post.get(), &rep),
            sarrt::Status::kOk);
  f.pb = dense_problem_from_pack(f.b->view, part, *f.b->d);
  f.dense = dense_laplace(f.pb, th[0], th[1]);
  EXPECT_TRUE(f.dense.ok);
  f.A = dense_design(f.pb);
  return f;
}

std::unique_ptr<sarrt::Workspace> rt16x12_mission(const sarrt::Options& opt, int visits) {
  auto ws = std::make_unique<sarrt::Workspace>();
  std::memset(static_cast<void*>(ws.get()), 0, sizeof(sarrt::Workspace));
  const auto& pk = committed_pack("rt16x12");
  EXPECT_EQ(sarrt::init(*ws, pk.data(), pk.size, opt), sarrt::Status::kOk);
  const int N = sarrt::num_cells(*ws);
  for (int k = 0; k < visits; ++k) {
    const int cell = (k * 37 + 5) % N;
    const double n = static_cast<double>((k * 5 + 2) % 4);
    EXPECT_EQ(sarrt::observe(*ws, sarrt::Observation{cell, n, n > 1 ? 1.0 : 0.0, 1.0}), sarrt::Status::kOk);
    sarrt::UpdateReport rep{};
    EXPECT_EQ(sarrt::update(*ws, sarrt::Budget{40, 0}, nullptr, &rep), sarrt::Status::kOk);
  }
  return ws;
}

}  // namespace sarrt_test
