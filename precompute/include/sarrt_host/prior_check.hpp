// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/prior_check.hpp: prior predictive checks of a mission (host only).
//
// sar-precompute samples the mission's prior (docs/model.md 2-3) and summarises
// three quantities per draw:
//   persons      sum_c A_c lambda_c            expected persons in the region
//                (log lambda = intercept + population covariates + field)
//   targets      sum_c A_c lambda_c r_c [q_c]  expected detectable persons,
//                times the injury probability q_c if the mission has an
//                injury part: what the device's belief map counts (its
//                "remaining expected targets" before any observation)
//   max_share    max_c A_c lambda_c / persons  largest single-cell share
// Draw: every fixed effect from its N(mean, sd^2) prior; theta of each field
// from its PC prior (1/rho ~ Exp(l1), sigma ~ Exp(l2); docs/model.md 3), or at the
// pack's initial theta if the PC prior is off, clamped to the runtime's theta
// box; the field from N(0, Q(theta)^-1) with Q from rt's gmrf (sparse
// Cholesky, Eigen). The checks compare the prior predictive MEDIANS with the
// mission's [checks] table (precompute/README.md) and name the term that
// drives a violation: the term whose removal (coefficient and field set to 0,
// same draws) moves the median furthest back into range. A further check:
// the device's prior belief map (E[lambda r q] per cell at the pack's
// initial theta, summed) within a factor max_belief_ratio of the targets'
// median (E[exp(eta)] = exp(m + v/2) blows up with a large prior variance v;
// the term with the largest variance is named).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "sarrt_host/mission.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace sarrt_host {

/// Quantiles of one prior predictive quantity over the draws.
struct PredictiveSummary {
  double q05 = 0, median = 0, q95 = 0;
};

/// One term of the linear predictors: a fixed effect or a field.
struct PriorTerm {
  std::string name;              ///< "population.intercept", "detection.forest", "injury.field", ...
  double persons_median = 0;     ///< median of persons without this term
  double targets_median = 0;     ///< median of targets without this term
  double max_share_median = 0;   ///< median of max_share without this term
  double eta_var = 0;            ///< its largest prior variance in eta over cells (x² sd²; sigma_init² for a field)
};

struct PriorPredictive {
  int samples = 0;
  bool injury = false;           ///< targets include q_c
  PredictiveSummary persons, targets, max_share;
  double init_belief_total = 0;  ///< the device's prior belief map summed (init(): theta_init, no data)
  std::vector<PriorTerm> terms;
};

/// Samples the prior of `spec` (spec.checks.samples draws, seed
/// spec.checks.seed; deterministic). Throws Error if a field precision is
/// not positive definite.
PriorPredictive prior_predictive(const MissionSpec& spec);
/// The same on `pack`, the mission's pack already built by build_pack(spec)
/// (so that sar-precompute does not build it twice).
PriorPredictive prior_predictive(const MissionSpec& spec, const PackBytes& pack);

/// The violated checks of spec.checks, one message each naming the
/// quantity, its median, the stated range and the driving term; empty if
/// the mission passes (or spec.checks.enabled is false).
std::vector<std::string> prior_check_failures(const MissionSpec& spec, const PriorPredictive& pp);

/// Human-readable summary (several lines, each starting with two spaces).
std::string prior_predictive_text(const MissionSpec& spec, const PriorPredictive& pp);

}  // namespace sarrt_host
