// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// posterior_draw_internal.hpp: the runtime's joint posterior draw
// (sarrt/posterior_draw.hpp) on the runtime's own state, shared by
// posterior_draw() and plan() with Options::posterior_draw_hold. Not installed.
#pragma once
#include <cstdint>

#include "sarrt/budget.hpp"
#include "sarrt/laplace.hpp"
#include "workspace_internal.hpp"

namespace sarrt {
namespace detail {

/// The factor of part m's Laplace precision P at post's mode and theta,
/// with the first post.n_visited observations of d (the data the posterior
/// includes), into s's value buffer (detail::factor_at: s.z, s.t1, s.t2,
/// s.eta, s.w written; z_try, z_keep and dz untouched). laplace_draw's and
/// knowledge_gradient.hpp's factor. kInvalidArgument (post not valid, post
/// or d not of m's size or likelihood, fewer observations in d than in
/// post; nothing written), else ldl_factor's status.
Status factor_posterior(const LaplaceModel& m, const PartData& d, const PartPosterior& post,
                        LaplaceScratch& s) noexcept;

/// The seed of draw k of a mission whose Options::seed is `seed`
/// (splitmix64 of a mix of both). O(1).
std::uint64_t draw_seed(std::uint64_t seed, std::int64_t k) noexcept;

/// posterior_draw's work (posterior_draw.hpp) on an initialized, checked
/// workspace: the draw's belief map into mu[N] (may be the scratch's z_keep:
/// written last), each part's eta of the draw left in the scratch's dz[k]
/// (the normals of a part without caller normals are generated there
/// first). With a budget
/// whose deadline is set (and a clock), the clock is read before each
/// part's factorization and kDeadline returned (mu, eta untouched) once it
/// reads >= the deadline: kNoProgress (mu untouched); budget may be null.
/// shrink in [0, 1) as posterior_draw's (else kInvalidArgument).
Status draw_belief(WorkspaceImpl& ws, const double* const* normals, std::uint64_t seed, double shrink,
                   const Budget* budget, const Clock* clock, double* mu) noexcept;

}  // namespace detail
}  // namespace sarrt
