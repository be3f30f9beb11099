// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// mcmc_oracle.hpp: an exact-posterior reference for one model part at a
// fixed theta (docs/model.md 2-4), by MCMC, to judge the Laplace
// approximation and its corrections (issue 13).
//
// Elliptical slice sampling (Murray, Adams & MacKay 2010) with the Laplace
// Gaussian N(z*, P^-1) of the dense oracle (dense_laplace.hpp) as its
// reference: the target p(z | y, theta) is written as
//     N(z; z*, P^-1) * L~(z),   log L~(z) = log p(y | A z) - 1/2 (z-mu)'Qz(z-mu) + 1/2 (z-z*)'P(z-z*),
// which is exact for any reference Gaussian; with the Laplace one L~ is
// nearly flat, so the chain mixes in a few steps. The Gaussian is only the
// proposal device: the chain's stationary law is the exact posterior.
// Sparse Cholesky of P (Eigen SimplicialLLT) for the reference draws, Qz
// sparse for the target. Monte Carlo error by batch means (the chain is
// cut into `batches` consecutive batches; SE = sd of batch means /
// sqrt(batches)); ESS = posterior variance / SE².
// Host code; allocates.
#pragma once
#include <cstdint>

#include <Eigen/Dense>

#include "dense_laplace.hpp"

namespace sarrt_test {

struct McmcOptions {
  int samples = 20000;   ///< kept iterations
  int burn_in = 500;     ///< started at the mode, so a short burn-in
  int batches = 40;      ///< batch means for the MC error
  std::uint64_t seed = 1;
  bool quantiles = false;  ///< keep the eta samples for eta_q05 / eta_q95 (N x samples doubles)
};

struct McmcResult {
  bool ok = false;
  Eigen::VectorXd z_mean, z_sd;        ///< [n] latent means and SDs
  Eigen::VectorXd eta_mean, eta_sd;    ///< [N] E(eta_c), SD(eta_c)
  Eigen::VectorXd eta_skew;            ///< [N] third central moment of eta_c
  Eigen::VectorXd exp_mean;            ///< [N] E[exp(eta_c)]
  Eigen::VectorXd logistic_mean;       ///< [N] E[logistic(eta_c)]
  Eigen::VectorXd eta_mean_se;         ///< [N] MC SE of eta_mean (batch means)
  Eigen::VectorXd exp_mean_se;         ///< [N] MC SE of exp_mean
  Eigen::VectorXd logistic_mean_se;    ///< [N] MC SE of logistic_mean
  Eigen::VectorXd eta_q05, eta_q95;    ///< [N] 5 % / 95 % quantiles of eta_c (if McmcOptions::quantiles)
  double max_se_over_sd = 0.0;         ///< max_c eta_mean_se / eta_sd
  double min_ess = 0.0;                ///< min_c ESS of eta_c
  double max_rel_se_exp = 0.0;         ///< max_c exp_mean_se / exp_mean
  double evals_per_sample = 0.0;       ///< likelihood evaluations per ESS step
};

/// Samples p(z | y, theta) of the part `pb` at theta = (log_rho, log_sigma).
McmcResult mcmc_latent(const DenseProblem& pb, double log_rho, double log_sigma, const McmcOptions& opt = {});

}  // namespace sarrt_test
