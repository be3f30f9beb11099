// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Joint draws of the Laplace posterior and their belief map
// (sarrt/posterior_draw.hpp).
#include "sarrt/posterior_draw.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "laplace_internal.hpp"
#include "posterior_draw_internal.hpp"
#include "sarrt/belief.hpp"
#include "planner_internal.hpp"
#include "sarrt/ldl.hpp"
#include "scrub_internal.hpp"

namespace sarrt {
namespace {

std::uint64_t splitmix64(std::uint64_t& s) noexcept {
  s += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = s;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Uniform on (-1, 1) from the top 53 bits (never exactly -1 or 1).
double symmetric_uniform(std::uint64_t& s) noexcept {
  const double u = (static_cast<double>(splitmix64(s) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  return 2.0 * u - 1.0;
}

}  // namespace

double standard_normal_at(std::uint64_t seed, std::uint32_t stream, std::uint32_t index) noexcept {
  std::uint64_t h = seed ^ (static_cast<std::uint64_t>(stream) * 0xD6E8FEB86659FD93ull);
  std::uint64_t s = splitmix64(h) ^ (static_cast<std::uint64_t>(index) * 0xA0761D6478BD642Full);
  (void)splitmix64(s);
  for (int trial = 0; trial < 64; ++trial) {
    const double u = symmetric_uniform(s), v = symmetric_uniform(s);
    const double r = u * u + v * v;
    if (r > 0.0 && r < 1.0) return u * std::sqrt(-2.0 * std::log(r) / r);
  }
  return 0.0;
}

void standard_normals(std::uint64_t seed, std::uint32_t stream, std::int32_t n, double* w) noexcept {
  if (w == nullptr) return;
  for (std::int32_t j = 0; j < n; ++j) w[j] = standard_normal_at(seed, stream, static_cast<std::uint32_t>(j));
}

Status laplace_draw(const LaplaceModel& m, const PartData& d, const PartPosterior& post, const double* w,
                    LaplaceScratch& s, double* z) noexcept {
  if (w == nullptr || z == nullptr || z == s.z || z == s.t1 || z == s.t2 || z == s.g) return Status::kInvalidArgument;
  const Status st = detail::factor_posterior(m, d, post, s);
  if (st != Status::kOk) return st;
  const LdlValues V = laplace_values(m, s);
  const std::int32_t n = m.n;
  // y = D^-1/2 w, then x = L^-T y (pivot order); z = z* + Pi x.
  for (std::int32_t j = 0; j < n; ++j) s.g[j] = w[j] / std::sqrt(ldl_slot(V, j));
  ldl_ltsolve(m.pat, V, s.g);
  const std::int32_t* perm = m.part->perm;
  for (std::int32_t j = 0; j < n; ++j) z[perm[j]] = post.z[perm[j]] + s.g[j];
  return Status::kOk;
}

namespace detail {

Status factor_posterior(const LaplaceModel& m, const PartData& d, const PartPosterior& post,
                        LaplaceScratch& s) noexcept {
  if (!post.valid || post.n != m.n || post.n_cells != m.n_cells || d.n_cells != m.n_cells ||
      d.likelihood != m.likelihood || post.n_visited < 0 || post.n_visited > d.n_visited)
    return Status::kInvalidArgument;
  PartData seen = d;  // the observations the posterior includes (visit order)
  seen.n_visited = post.n_visited;
  return factor_at(m, seen, post.theta, post.z, 0.0, s);
}

std::uint64_t draw_seed(std::uint64_t seed, std::int64_t k) noexcept {
  std::uint64_t s = seed ^ (static_cast<std::uint64_t>(k) * 0xC2B2AE3D27D4EB4Full + 0x165667B19E3779F9ull);
  return splitmix64(s);
}

Status draw_belief(WorkspaceImpl& ws, const double* const* normals, std::uint64_t seed, double shrink,
                   const Budget* budget, const Clock* clock, double* mu) noexcept {
  if (!(shrink >= 0.0 && shrink < 1.0)) return Status::kInvalidArgument;
  bind_values(ws);
  const double kappa = std::sqrt(1.0 - shrink);
  LaplaceScratch& s = *ws.laplace;
  const std::int32_t N = ws.pack.n_cells;
  const bool timed = budget != nullptr && budget->deadline_ns != 0 && clock != nullptr && clock->now_ns != nullptr;
  for (std::int32_t k = 0; k < ws.n_parts; ++k) {
    if (timed && clock->now_ns(clock->ctx) >= budget->deadline_ns) return Status::kNoProgress;
    const LaplaceModel& m = ws.model[k];
    // The normals in s.dz[k] (unless the caller's), the draw in s.z_try,
    // its eta in s.dz[k] (z_try and dz are not touched by laplace_draw).
    const double* w = normals != nullptr ? normals[k] : nullptr;
    if (w == nullptr) standard_normals(seed, static_cast<std::uint32_t>(k), m.n, s.dz[k]);
    else
      for (std::int32_t j = 0; j < m.n; ++j) s.dz[k][j] = w[j];
    if (shrink != 0.0)
      for (std::int32_t j = 0; j < m.n; ++j) s.dz[k][j] *= kappa;
    const Status st = laplace_draw(m, ws.data[k], ws.post[k], s.dz[k], s, s.z_try);
    if (st != Status::kOk) return st;
    laplace_eta_of(m, s.z_try, s.dz[k]);
  }
  // The variance not drawn, shrink * Var(eta_c), integrated by the belief
  // map (0 for a full draw: the map of the draw itself).
  const bool injury = ws.n_parts == 2;
  for (std::int32_t c = 0; c < N; ++c) s.t1[c] = shrink * ws.post[0].eta_var[c];
  if (injury)
    for (std::int32_t c = 0; c < N; ++c) s.t2[c] = shrink * ws.post[1].eta_var[c];
  belief_map(N, ws.area_km2, s.dz[0], s.t1, injury ? s.dz[1] : nullptr, injury ? s.t2 : nullptr, ws.explored, mu);
  return Status::kOk;
}

}  // namespace detail

namespace {
struct Span {
  const void* base;
  std::size_t bytes;
};
bool overlaps(const Span& a, const Span& b) noexcept {
  if (a.base == nullptr || b.base == nullptr || a.bytes == 0 || b.bytes == 0) return false;
  const std::uintptr_t a0 = reinterpret_cast<std::uintptr_t>(a.base), b0 = reinterpret_cast<std::uintptr_t>(b.base);
  return a0 < b0 + b.bytes && b0 < a0 + a.bytes;
}
}  // namespace

Status posterior_draw(Workspace& wsp, const double* const* normals, std::uint64_t seed, double shrink, double* mu,
                      double* eta) noexcept {
  detail::WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr) return Status::kNotInitialized;
  if (mu == nullptr || !(shrink >= 0.0 && shrink < 1.0)) return Status::kInvalidArgument;
  detail::WorkspaceImpl& ws = *w;
  const std::size_t N8 = sizeof(double) * static_cast<std::size_t>(ws.pack.n_cells);
  const Span out[2] = {{mu, N8}, {eta, eta != nullptr ? N8 * static_cast<std::size_t>(ws.n_parts) : 0u}};
  const Span pieces[] = {
      {w, sizeof(detail::WorkspaceImpl)},
      {ws.data, detail::part_data_bytes(ws.pack.n_cells, ws.n_parts)},
      {ws.post, sizeof(PartPosterior) * static_cast<std::size_t>(ws.n_parts)},
      {ws.mu, N8 + static_cast<std::size_t>(ws.pack.n_cells)},
      {ws.laplace, sizeof(LaplaceScratch)},
      {ws.seg[0], sizeof(double) * static_cast<std::size_t>(ws.seg_slots[0])},
      {ws.seg[1], sizeof(double) * static_cast<std::size_t>(ws.seg_slots[1])},
      {ws.planner, sizeof(PlannerState)}};
  for (const Span& o : out)
    for (const Span& p : pieces)
      if (overlaps(o, p)) return Status::kInvalidArgument;
  if (eta != nullptr && overlaps(out[0], out[1])) return Status::kInvalidArgument;
  if (scrub_guard_plan(ws.scrub) != Status::kOk) return Status::kCorruptPack;
  // The map goes to the scratch first: mu is written only on success.
  const Status st = detail::draw_belief(ws, normals, seed, shrink, nullptr, nullptr, ws.laplace->z_keep);
  if (st != Status::kOk) return st;
  const std::int32_t N = ws.pack.n_cells;
  if (eta != nullptr)
    for (std::int32_t k = 0; k < ws.n_parts; ++k)
      for (std::int32_t c = 0; c < N; ++c)
        eta[static_cast<std::size_t>(k) * static_cast<std::size_t>(N) + static_cast<std::size_t>(c)] =
            ws.laplace->dz[k][c];
  for (std::int32_t c = 0; c < N; ++c) mu[c] = ws.laplace->z_keep[c];
  return Status::kOk;
}

std::int32_t posterior_draw_size(const Workspace& wsp, std::int32_t part) noexcept {
  const detail::WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr || part < 0 || part >= w->n_parts) return -1;
  return w->model[part].n;
}

}  // namespace sarrt
