// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// fitted_part.hpp: one part of the committed lap6x5 pack with a fixed
// mission's 12 visits, fitted by rt at a fixed theta (theta_init + (0.1,
// -0.2)) with its latent SDs (the selected inverse), and the dense oracle
// of support/dense_laplace at the same theta: the common fixture of the
// posterior-draw and knowledge-gradient oracle tests.
#pragma once
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "dense_laplace.hpp"
#include "pack_part.hpp"
#include "sarrt/rt.hpp"

namespace sarrt_test {

struct FittedPart {
  std::unique_ptr<PackPart> b;
  std::unique_ptr<sarrt::PartPosterior> post;
  std::vector<double> latent_sd;  ///< [n]: post->latent_sd points here
  DenseProblem pb;                ///< the dense oracle's problem, read back from the pack
  DenseResult dense;              ///< the dense Laplace at the same theta
  Eigen::MatrixXd A;              ///< [I X] (dense_design)
};

/// Part `part` (0 persons, 1 injured) of lap6x5, fitted as above; a failed
/// fit or dense oracle is a test failure (EXPECT), the fixture still returned.
FittedPart fitted_lap6x5(int part);

/// A runtime on the committed rt16x12 pack (zeroed workspace, options
/// `opt`) after a fixed mission's `visits` observe + update(40) rounds;
/// a failed call is a test failure (EXPECT).
std::unique_ptr<sarrt::Workspace> rt16x12_mission(const sarrt::Options& opt, int visits);

}  // namespace sarrt_test
