// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// dense_laplace.hpp: an independent dense reference of docs/model.md 3-4 for one
// model part (the oracle of tests/test_host_laplace.cpp).
//
// Everything is built from scratch with dynamic Eigen: the 5-point Neumann
// Laplacian from nx, ny, hx, hy (not from the pack's QL1/QL2), Q = tau² a K K,
// dense Newton with step halving, log det by dense Cholesky (not the closed
// form), marginals from the dense inverse of P, normalizing constants with
// std::lgamma. Host code, small sizes only; allocates.
#pragma once
#include <vector>

#include <Eigen/Dense>

namespace sarrt_test {

struct DenseProblem {
  int nx = 0, ny = 0;
  double hx = 1.0, hy = 1.0;
  int likelihood = 0;               ///< 0 Poisson, 1 binomial
  Eigen::MatrixXd X;                ///< N x p fixed-effect design (column of ones = intercept)
  Eigen::VectorXd beta_mean, beta_sd;  ///< [p] Gaussian priors
  std::vector<int> cells;           ///< visited cells
  std::vector<double> y, e;         ///< per visited cell: Poisson n, E; binomial m, n
  bool pc_on = true;
  double rho0 = 1.0, p_rho = 0.05, sigma0 = 2.0, p_sigma = 0.05;
};

struct DenseResult {
  bool ok = false;
  Eigen::VectorXd z;         ///< mode (field, fixed)
  Eigen::VectorXd sd;        ///< marginal SDs
  Eigen::VectorXd eta_mean;  ///< [N]
  Eigen::VectorXd eta_var;   ///< [N]
  Eigen::MatrixXd cov;       ///< P^-1
  double log_ml = 0.0;       ///< Laplace log p(y|theta)
  double log_prior = 0.0;    ///< PC prior on the theta scale
  int newton_iterations = 0;
};

/// Dense Neumann 5-point Laplacian (docs/model.md 3).
Eigen::MatrixXd dense_laplacian(int nx, int ny, double hx, double hy);
/// Q(theta) = tau² a (kappa² I + L)² from theta = (log rho, log sigma).
Eigen::MatrixXd dense_q(const DenseProblem& pb, double log_rho, double log_sigma);
/// PC prior incl. Jacobian, from its definition in (rho, sigma).
double dense_log_prior(const DenseProblem& pb, double log_rho, double log_sigma);
/// Laplace approximation at theta: Newton from the prior mean to |dz| < 1e-13.
DenseResult dense_laplace(const DenseProblem& pb, double log_rho, double log_sigma);
/// F(theta) = log_ml + log_prior.
double dense_objective(const DenseProblem& pb, double log_rho, double log_sigma);
/// A = [I X] (N x (N + p)): eta = A z for the latent vector z = (x, beta).
Eigen::MatrixXd dense_design(const DenseProblem& pb);

}  // namespace sarrt_test
