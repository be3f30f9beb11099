// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// One part of a committed pack (pack_problem.hpp) set up for the Laplace
// layer's calls: validated view, GMRF tables, model, scratch and empty data,
// each buffer on the heap (test code). Shared by test_marginals.cpp and
// test_newton_stop.cpp.
#pragma once

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include "pack_problem.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"

namespace sarrt_test {

struct PackPart {
  std::unique_ptr<sarrt::PackScratch> pscratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView view{};
  std::unique_ptr<sarrt::GmrfTableBuffer> gmrf = std::make_unique<sarrt::GmrfTableBuffer>();
  sarrt::LaplaceModel model{};
  std::unique_ptr<sarrt::LaplaceScratchBuffer> s = std::make_unique<sarrt::LaplaceScratchBuffer>();
  std::unique_ptr<sarrt::PartDataBuffer> d = std::make_unique<sarrt::PartDataBuffer>();
  // A cleared posterior of this part (the prior's state).
  std::unique_ptr<sarrt::PartPosterior> fresh() const {
    auto p = std::make_unique<sarrt::PartPosterior>();
    std::memset(static_cast<void*>(p.get()), 0, sizeof(sarrt::PartPosterior));
    sarrt::laplace_posterior_clear(model, p.get());
    return p;
  }
};

// Part `part` (0 persons, 1 injury) of the committed pack `pack`, no data yet.
inline std::unique_ptr<PackPart> part_of(const char* pack, int part) {
  auto b = std::make_unique<PackPart>();
  const auto& f = committed_pack(pack);
  EXPECT_EQ(sarrt::validate_pack(f.data(), f.size, *b->pscratch, &b->view), sarrt::Status::kOk);
  EXPECT_EQ(sarrt::gmrf_init(b->view, b->gmrf.get()), sarrt::Status::kOk);
  EXPECT_EQ(sarrt::laplace_model_init(b->view, part, *b->gmrf, &b->model), sarrt::Status::kOk);
  EXPECT_EQ(sarrt::part_data_clear(b->d.get(), part, b->view.n_cells), sarrt::Status::kOk);
  return b;
}

}  // namespace sarrt_test
