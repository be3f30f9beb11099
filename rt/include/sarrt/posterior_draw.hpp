// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/posterior_draw.hpp: joint draws from the Gaussian (Laplace)
// posterior of the latent fields, and the belief map of one draw (posterior
// sampling for the planner, docs/planner.md section 8).
//
// One part at theta: the posterior is N(z*, P^-1), P = Qz + A'WA at the mode
// z* (laplace.hpp), P = Pi L D L' Pi' (pivot order Pi = the pack's perm). A
// draw is
//     z = z* + Pi L^-T D^-1/2 w,   w ~ N(0, I_n) (pivot order),
// so Cov(z) = Pi L^-T D^-1 L^-1 Pi' = P^-1: the field's correlation is
// kept (a draw from the marginals alone, cell by cell, is noise). The
// standard normals are the caller's or a fixed function of (seed, part,
// pivot index), so a caller who keeps the seed keeps w, and the draw then
// moves with the posterior (z*, L and D) as the data arrive instead of
// jumping at every call.
//
// Which factor: the runtime does not keep the factor of P between calls
// (its value buffer is shared by both parts, overwritten by the selected
// inverse at every update and by the planner's tree in plan), so a draw
// factors P afresh at the stored mode and theta of the posterior, with the
// data that posterior includes (its n_visited first observations): one
// assembly + factorization (ldl_factor) + one triangular solve (ldl_ltsolve)
// per part. The factor is then exactly the one of the posterior's mode, and
// valid whenever the posterior is (after init: the prior posterior). The
// draw is of the plain Laplace Gaussian at the EB theta: with
// Options::simplified_laplace or theta_integration the belief map's means
// and variances differ from the draw's (the draw's mean is the mode z*).
//
// Everything here is noexcept, does not allocate, and is deterministic
// (IEEE + - * / sqrt, exp and log only: bit-identical across targets).
#pragma once
#include <cstdint>

#include "sarrt/laplace.hpp"
#include "sarrt/status.hpp"

namespace sarrt {

struct Workspace;

/// The standard normal number of index `index` of stream `stream` under
/// `seed`: a fixed function of the three (splitmix64 of a hash of them,
/// then Marsaglia's polar method on its own splitmix64 stream, at most 64
/// trials; the probability that 64 trials fail is below 1e-42, and then 0 is
/// returned). Independent of any other index, so an array of them can be
/// regenerated in any order or length. O(1) (1.27 trials on average: two
/// uniforms, one log, one sqrt each). Cannot fail.
double standard_normal_at(std::uint64_t seed, std::uint32_t stream, std::uint32_t index) noexcept;

/// w[j] = standard_normal_at(seed, stream, j) for j < n. O(n). Cannot fail
/// (nothing happens for n <= 0 or a null w).
void standard_normals(std::uint64_t seed, std::uint32_t stream, std::int32_t n, double* w) noexcept;

/// One joint draw of part m's latent vector from a valid posterior:
/// z[i] = z*[i] + (Pi L^-T D^-1/2 w)[i], i < n = N + p, original latent
/// order (field, then fixed effects), w[n] standard normals in pivot order
/// (w[j] belongs to latent perm[j]). Factors P at post's mode and theta with
/// the first post.n_visited observations of d (d must be the data the
/// posterior was fitted on, or those plus later ones), in s's value buffer:
/// one factorization and one solve, O(flops(L) + n + nnz(Q) + visited p²).
/// Overwrites s's value buffer, s.z (the mode), s.t1, s.t2, s.eta, s.w and
/// s.g; z may be any other array (not s's z, t1, t2, g), and w may be s.g.
/// Fails with kInvalidArgument (null pointer, post not valid, post or d not
/// of model m's size or likelihood, fewer observations in d than in post),
/// kNotPositiveDefinite (the factorization failed; only scratch written);
/// then z is untouched.
[[nodiscard]] Status laplace_draw(const LaplaceModel& m, const PartData& d, const PartPosterior& post,
                                  const double* w, LaplaceScratch& s, double* z) noexcept;

/// eta[c] = (A z)_c = z_c + sum_k x_ck z_{N+k} for c < N, model m's design
/// (laplace.hpp). O(N p). Cannot fail.
void laplace_eta_of(const LaplaceModel& m, const double* z, double* eta) noexcept;

/// The belief map of one joint draw of the runtime's posterior:
///   mu[c] = A_c exp(eta0_c) logistic(eta1_c)   (unexplored cells; 0 explored),
/// eta_k = A z_k of a draw z_k of part k (laplace_draw), logistic dropped in
/// a persons-only mission: belief.hpp belief_map with zero variances, so
/// E[mu] over draws is the belief map of the plain Laplace posterior.
/// shrink = s in [0, 1) draws only a fraction 1 - s of the posterior
/// variance (z = z* + sqrt(1 - s) Pi L^-T D^-1/2 w) and leaves the rest to
/// the belief map's expectation: belief_map with variances s Var(eta_c), so
/// E[mu] is still the belief map for every s (s = 0: the map above; s -> 1:
/// the belief map). The
/// standard normals of part k are normals[k][0 .. posterior_draw_size(ws, k))
/// if normals is non-null and normals[k] non-null, else
/// standard_normals(seed, k, ...). If eta is non-null, eta[k * N + c] gets
/// eta_k (num_parts * N doubles; the drawn part, mean A z*). Cost: per part one factorization, one
/// solve and O(N p); plus belief_map's O(N) (O(32 N) exp with injury
/// part). Writes only the runtime's scratch and factor pieces (which carry
/// nothing between calls: the posterior, the belief map and the planner's
/// warm start are unchanged) and, on success, mu[N] and eta. Fails, with mu
/// and eta untouched, with kNotInitialized, kInvalidArgument (null mu, or
/// mu / eta overlapping the workspace's pieces, shrink outside [0, 1) or
/// NaN), kCorruptPack (the pack
/// changed since init, as plan), kNotPositiveDefinite (the factorization
/// failed: not seen with a posterior the runtime committed, since its own
/// factorization at that mode succeeded).
[[nodiscard]] Status posterior_draw(Workspace& ws, const double* const* normals, std::uint64_t seed, double shrink,
                                    double* mu, double* eta) noexcept;

/// n = N + p of part `part` (the length of its standard normals), or -1 for
/// a workspace that is not initialized or a bad part. O(1).
std::int32_t posterior_draw_size(const Workspace& ws, std::int32_t part) noexcept;

}  // namespace sarrt
