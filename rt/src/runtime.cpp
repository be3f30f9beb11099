// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The runtime API (rt.hpp): init / observe / move_to / update / plan.
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include "laplace_internal.hpp"
#include "planner_internal.hpp"
#include "knowledge_gradient_internal.hpp"
#include "posterior_draw_internal.hpp"
#include "sarrt/rt.hpp"
#include "workspace_internal.hpp"

namespace sarrt {

using detail::WorkspaceImpl;

namespace detail {

std::uint32_t header_check(const StateHeader& h) noexcept {
  constexpr std::size_t kSkip = offsetof(StateHeader, check) + sizeof(std::uint32_t);
  return crc32(reinterpret_cast<const unsigned char*>(&h) + kSkip, sizeof(StateHeader) - kSkip);
}

namespace {
bool header_ok(const Workspace& ws) noexcept {
  StateHeader h;  // a byte copy: garbage memory is never read as typed fields
  std::memcpy(&h, ws.opaque, sizeof h);
  if (h.magic != kWorkspaceMagic || h.check != header_check(h) || h.profile != kProfileTag ||
      h.impl_bytes != sizeof(WorkspaceImpl))
    return false;
  // A Memory state is bound to its regions: at another address it is not ours.
  std::uint64_t addr;
  std::memcpy(&addr, ws.opaque + offsetof(WorkspaceImpl, state_addr), sizeof addr);
  return addr == 0u || addr == reinterpret_cast<std::uintptr_t>(&ws);
}
}  // namespace

void bind_part_data(PartData* hdr, std::int32_t n_cells, std::int32_t n_parts) noexcept {
  const std::size_t N = static_cast<std::size_t>(n_cells);
  unsigned char* base = reinterpret_cast<unsigned char*>(hdr) + kPartDataHeaderBytes;
  auto* visited = std::launder(reinterpret_cast<std::int32_t*>(base));
  std::uint8_t* flags = base + round8(4u * N);
  auto* d = std::launder(reinterpret_cast<double*>(base + round8(4u * N) + round8(static_cast<std::size_t>(n_parts) * N)));
  hdr[0].visited = visited;
  hdr[0].is_visited = flags;
  hdr[0].y = d;
  hdr[0].e = d + N;
  if (n_parts == 2) {
    hdr[1].visited = visited;    // both parts see every observation in the same order
    hdr[1].is_visited = flags + N;
    hdr[1].y = d + 2 * N;
    hdr[1].e = d;                // the binomial trials n_c are the Poisson counts
  }
}

std::size_t part_data_bytes(std::int32_t n_cells, std::int32_t n_parts) noexcept {
  const std::size_t N = static_cast<std::size_t>(n_cells);
  return kPartDataHeaderBytes + round8(4u * N) + round8(static_cast<std::size_t>(n_parts) * N) +
         sizeof(double) * N * (n_parts == 2 ? 3u : 2u);
}

void bind_self(WorkspaceImpl& w) noexcept {
  w.gmrf.lam = self_piece<double>(w, 0) + kStateFixedBytes / sizeof(double);
  w.gmrf.lam_capacity = kMaxCells + 1;
  w.data = self_piece<PartData>(w, 1);
  bind_part_data(w.data, w.hdr.n_cells, w.n_parts);
  w.post = self_piece<PartPosterior>(w, 2);
  w.mu = self_piece<double>(w, 3);
  w.explored = reinterpret_cast<std::uint8_t*>(w.mu + w.hdr.n_cells);
  w.laplace = self_piece<LaplaceScratch>(w, 4);
  w.seg[0] = self_piece<double>(w, 5);
  w.seg[1] = nullptr;
  w.seg_slots[0] = static_cast<std::int64_t>(kWorkspaceValueBytes / sizeof(double));
  w.seg_slots[1] = 0;
  w.planner = self_piece<PlannerState>(w, 5);
  w.pack_scratch = self_piece<PackScratch>(w, 5);
}

WorkspaceImpl* checked(Workspace& ws) noexcept {
  if (!header_ok(ws)) return nullptr;
  WorkspaceImpl& w = raw(ws);
  // Relocation: the pointers into the workspace itself are the models' and,
  // for a self-contained Workspace, the pieces' (a Memory state does not
  // move: header_ok refuses it elsewhere).
  if (w.bound_at != static_cast<const void*>(&w)) {
    for (std::int32_t k = 0; k < w.n_parts; ++k) {
      w.model[k].pack = &w.pack;
      w.model[k].part = &w.pack.part[k];
      w.model[k].gmrf = &w.gmrf;
    }
    if (w.self_contained != 0u) bind_self(w);
    w.bound_at = &w;
  }
  return &w;
}

const WorkspaceImpl* checked(const Workspace& ws) noexcept {
  if (!header_ok(ws)) return nullptr;
  return std::launder(reinterpret_cast<const WorkspaceImpl*>(static_cast<const void*>(&ws)));
}

}  // namespace detail

namespace {

bool is_count(double x) noexcept { return std::isfinite(x) && x >= 0.0 && x <= kMaxCount && std::floor(x) == x; }

bool budget_ok(const Budget& b, const Clock* clock) noexcept {
  if (b.max_iterations <= 0 && b.deadline_ns == 0) return false;
  if (b.deadline_ns != 0 && (clock == nullptr || clock->now_ns == nullptr)) return false;
  return true;
}

// Severity order of outcomes for the combined report.
int severity(Outcome o) noexcept {
  switch (o) {
    case Outcome::kConverged: return 0;
    case Outcome::kIterationCap: return 1;
    case Outcome::kDeadline: return 2;
    case Outcome::kFailedKeptLast: return 3;
  }
  return 3;
}

void refresh_belief(WorkspaceImpl& ws) noexcept {
  const PartPosterior& pl = ws.post[0];
  const bool injury = ws.n_parts == 2;
  belief_map(ws.pack.n_cells, ws.area_km2, pl.eta_mean, pl.eta_var, injury ? ws.post[1].eta_mean : nullptr,
             injury ? ws.post[1].eta_var : nullptr, ws.explored, ws.mu);
}

}  // namespace

void detail::bind_values(WorkspaceImpl& ws) noexcept {
  ws.laplace->vseg[0] = ws.seg[0];
  ws.laplace->vseg[1] = ws.seg[1];
  ws.laplace->vseg_slots[0] = ws.seg_slots[0];
  ws.laplace->vseg_slots[1] = ws.seg_slots[1];
}

PlannerInput detail::planner_input(const WorkspaceImpl& ws) noexcept {
  const MissionInfo& m = *ws.pack.mission;
  PlannerInput in{};
  in.nx = static_cast<std::int32_t>(m.nx);
  in.ny = static_cast<std::int32_t>(m.ny);
  in.hx = m.hx;
  in.hy = m.hy;
  in.mu = ws.mu;
  in.explore_time = ws.pack.explore_time;
  in.explored = ws.explored;
  in.uav_cell = ws.uav_cell;
  in.origin_cell = static_cast<std::int32_t>(m.start_cell);
  in.speed_mps = m.speed_mps;
  return in;
}

namespace {
using detail::bind_values;
using detail::planner_input;

void planner_save(const PlannerState& st, detail::PlannerKeep& k) noexcept {
  for (int i = 0; i < 4; ++i) k.rng[i] = st.rng[i];
  for (std::int32_t i = 0; i < kMaxHorizon; ++i) k.prev[i] = st.prev[i];
  k.prev_length = st.prev_length;
  k.nodes_used = st.nodes_used;
  k.calls = st.calls;
  k.total_iterations = st.total_iterations;
}

// The pool and the marks of PlannerState are rebuilt by every plan_mcts
// call; only these fields carry over (planner.hpp).
void planner_restore(const detail::PlannerKeep& k, PlannerState& st) noexcept {
  for (int i = 0; i < 4; ++i) st.rng[i] = k.rng[i];
  for (std::int32_t i = 0; i < kMaxHorizon; ++i) st.prev[i] = k.prev[i];
  st.prev_length = k.prev_length;
  st.nodes_used = k.nodes_used;
  st.calls = k.calls;
  st.total_iterations = k.total_iterations;
  st.epoch = 0;
}

}  // namespace

Options default_options() noexcept {
  Options o{};
  o.strategy = Strategy::kMctsJump;
  o.planner = default_mcts_jump_options();
  o.seed = 1;
  o.max_eb_steps = 6;  // laplace_update_options: trials only while theta still moves (tracking)
  o.simplified_laplace = false;
  o.theta_integration = false;
  o.posterior_draw_hold = 0;
  o.posterior_draw_shrink = 0.0;
  o.knowledge_gradient = 0;
  return o;
}

namespace {

// The planner options plan() will use for the strategy (MCTSJump gets 10
// jumps when none are configured, MCTS none).
PlannerOptions effective_planner(const Options& o) noexcept {
  PlannerOptions po = o.planner;
  if (o.strategy == Strategy::kMcts) po.num_jumps = 0;
  else if (o.strategy == Strategy::kMctsJump && po.num_jumps == 0) po.num_jumps = 10;
  return po;
}

bool options_valid(const Options& opt) noexcept {
  const std::int32_t st = static_cast<std::int32_t>(opt.strategy);
  if (st < 0 || st > 3 || opt.max_eb_steps < 0) return false;
  if (opt.posterior_draw_hold < 0 || opt.posterior_draw_hold > 1000000) return false;
  if (!(opt.posterior_draw_shrink >= 0.0 && opt.posterior_draw_shrink < 1.0)) return false;
  if (opt.knowledge_gradient < 0 || opt.knowledge_gradient > 2) return false;
  if (opt.knowledge_gradient != 0 && opt.posterior_draw_hold != 0) return false;  // both plan on the scratch
  // The rules plan_mcts applies (options_ok), for every strategy: greedy and
  // lawnmower use the horizon too, and one rule for all is simpler to state.
  return planner_detail::options_ok(effective_planner(opt));
}

}  // namespace

namespace {

// Where init puts each piece (the state's pointers, or the caller's regions).
struct Binding {
  bool self_contained;
  std::size_t state_bytes;
  PartData* data;
  PartPosterior* post;
  double* mu;
  LaplaceScratch* laplace;
  double* seg[2];
  std::int64_t seg_slots[2];
  void* seg0;  // where the planner's tree and the validation scratch go
};


// The common part of both inits: `state` is where the state goes, `b` the
// other pieces (checked by the caller up to the sizes that need the pack).
// `mem_sizes`: the region sizes to check against the pack (Memory), or null.
Status init_core(unsigned char* state, const Binding& b, const Region* regions, const void* pack,
                 std::size_t pack_len, const Options& opt) noexcept {
  if (pack == nullptr) return Status::kInvalidArgument;
  if (!options_valid(opt)) return Status::kInvalidArgument;
  WorkspaceImpl& ws = *std::launder(reinterpret_cast<WorkspaceImpl*>(static_cast<void*>(state)));

  // Validation writes only segment 0 (scratch) and a local view: on failure
  // the state is as it was (the scratch carries nothing between calls).
  // The guard sums (scrub.hpp) of what is about to be validated.
  std::uint64_t guard[2] = {0, 0};
  if (pack_len >= sizeof(PackHeader) && reinterpret_cast<std::uintptr_t>(pack) % 8 == 0) {
    PackHeader ph;
    std::memcpy(&ph, pack, sizeof ph);
    if (ph.total_bytes <= pack_len) pack_guard_sum(pack, ph.total_bytes, guard);
  }
  PackView view{};
  Status s = validate_pack(pack, pack_len, *std::launder(reinterpret_cast<PackScratch*>(b.seg0)), &view);
  if (s != Status::kOk) return s;
  const std::int32_t n_parts = view.mission->injury_enabled != 0u ? 2 : 1;
  const std::int32_t N = view.n_cells;
  if (regions != nullptr) {
    // The sizes this pack needs (the pack is known only now).
    PieceSize need[kNumPieces];
    detail::requirements_of(view, need);
    for (std::int32_t k = 0; k < kNumPieces; ++k)
      if (k != static_cast<std::int32_t>(Piece::kFactorSeg0) && k != static_cast<std::int32_t>(Piece::kFactorSeg1) &&
          regions[k].bytes < need[k].bytes)
        return Status::kInvalidArgument;
    for (std::int32_t k = 0; k < n_parts; ++k) {
      LaplaceModel m{};
      m.n = view.part[k].n;
      m.part = &view.part[k];
      m.pat = LdlPattern{view.part[k].n, view.part[k].Lp, view.part[k].Li, nullptr};
      if (!laplace_values_fit_in(m, b.seg[0], b.seg[1], b.seg_slots[0], b.seg_slots[1])) return Status::kInvalidArgument;
    }
  }
  // Nothing below can fail for a validated pack: gmrf_init and
  // laplace_model_init check only what validate_pack checked, theta_init is
  // clamped into the EB box, and the prior precision at a theta in the box
  // is positive definite with prior SDs validated to [1e-3, 1e3]. Should a
  // numerical failure happen anyway, the workspace is left uninitialized
  // (its magic is cleared first), never half built.
  std::memset(&ws.hdr, 0, sizeof ws.hdr);
  ws.gmrf.lam = std::launder(reinterpret_cast<double*>(state + detail::kStateFixedBytes));
  ws.gmrf.lam_capacity = static_cast<std::int32_t>((b.state_bytes - detail::kStateFixedBytes) / sizeof(double));
  s = gmrf_init(view, &ws.gmrf);
  if (s != Status::kOk) return s;
  ws.opt = opt;
  ws.pack = view;
  ws.n_parts = n_parts;
  ws.data = b.data;
  detail::bind_part_data(ws.data, N, n_parts);
  ws.post = b.post;
  ws.mu = b.mu;
  ws.explored = reinterpret_cast<std::uint8_t*>(b.mu + N);
  ws.laplace = b.laplace;
  ws.seg[0] = b.seg[0];
  ws.seg[1] = b.seg[1];
  ws.seg_slots[0] = b.seg_slots[0];
  ws.seg_slots[1] = b.seg_slots[1];
  ws.planner = std::launder(reinterpret_cast<PlannerState*>(b.seg0));
  ws.pack_scratch = std::launder(reinterpret_cast<PackScratch*>(b.seg0));
  bind_values(ws);
  ws.area_km2 = view.mission->hx * view.mission->hy * 1e-6;
  for (std::int32_t c = 0; c < N; ++c) ws.explored[c] = 0;
  ws.n_observed = 0;
  ws.n_in_posterior = 0;
  ws.uav_cell = static_cast<std::int32_t>(view.mission->start_cell);
  ws.last_plan = PlanDiagnostics{};
  ws.draw_calls = 0;
  for (std::int32_t k = 0; k < ws.n_parts; ++k) {
    s = laplace_model_init(ws.pack, k, ws.gmrf, &ws.model[k]);
    if (s != Status::kOk) return s;
    LaplaceOptions lo = laplace_update_options(ws.model[k]);
    detail::clamp_theta(lo, ws.model[k].theta_init);
    s = part_data_clear(&ws.data[k], ws.model[k].likelihood, N);
    if (s != Status::kOk) return s;
    ws.post[k].latent_sd = nullptr;  // the device keeps no latent SDs
    laplace_posterior_clear(ws.model[k], &ws.post[k]);
    ws.dirty[k] = false;
    // The prior posterior at theta_init: the mode is the prior mean, one
    // factorization and one selected inverse give the marginals.
    LaplaceReport rep{};
    s = laplace_at_theta(ws.model[k], ws.data[k], ws.model[k].theta_init, lo, *ws.laplace, &ws.post[k], &rep);
    if (s != Status::kOk) return s;
    // The prior fit is at theta_init, not an EB optimum: the first update runs.
    ws.last_outcome[k] = Outcome::kIterationCap;
  }
  refresh_belief(ws);
  planner_reset(*ws.planner, opt.seed);
  planner_save(*ws.planner, ws.planner_keep);
  scrub_arm(ws.scrub, pack, ws.pack, guard);
  detail::StateHeader h{};
  h.magic = detail::kWorkspaceMagic;
  h.profile = kProfileTag;
  h.impl_bytes = sizeof(WorkspaceImpl);
  h.pack_addr = reinterpret_cast<std::uintptr_t>(pack);
  h.pack_len = pack_len;
  h.n_cells = N;
  h.n_parts = ws.n_parts;
  ws.self_contained = b.self_contained ? 1u : 0u;
  ws.state_addr = b.self_contained ? 0u : reinterpret_cast<std::uintptr_t>(state);
  h.check = detail::header_check(h);
  ws.hdr = h;
  ws.bound_at = &ws;
  return Status::kOk;
}

bool overlap(const Region& a, const Region& b) noexcept {
  if (a.bytes == 0 || b.bytes == 0) return false;
  const std::uintptr_t a0 = reinterpret_cast<std::uintptr_t>(a.base), b0 = reinterpret_cast<std::uintptr_t>(b.base);
  return a0 < b0 + b.bytes && b0 < a0 + a.bytes;
}

}  // namespace

Status init_checked(Workspace& wsp, std::size_t ws_bytes, std::uint32_t profile_tag, const void* pack,
                    std::size_t pack_len, const Options& opt) noexcept {
  if (ws_bytes != sizeof(Workspace) || profile_tag != kProfileTag) return Status::kLayoutMismatch;
  unsigned char* base = wsp.opaque;
  Binding b{};
  b.self_contained = true;
  b.state_bytes = detail::kStatePieceBytes;
  b.data = std::launder(reinterpret_cast<PartData*>(base + detail::piece_offset(1)));
  b.post = std::launder(reinterpret_cast<PartPosterior*>(base + detail::piece_offset(2)));
  b.mu = std::launder(reinterpret_cast<double*>(base + detail::piece_offset(3)));
  b.laplace = std::launder(reinterpret_cast<LaplaceScratch*>(base + detail::piece_offset(4)));
  b.seg0 = base + detail::piece_offset(5);
  b.seg[0] = std::launder(reinterpret_cast<double*>(base + detail::piece_offset(5)));
  b.seg[1] = nullptr;
  b.seg_slots[0] = static_cast<std::int64_t>(detail::kWorkspaceValueBytes / sizeof(double));
  b.seg_slots[1] = 0;
  return init_core(base, b, nullptr, pack, pack_len, opt);
}

Status init_checked(const Memory& mem, std::uint32_t profile_tag, const void* pack, std::size_t pack_len,
                    const Options& opt, Workspace** wsp) noexcept {
  if (profile_tag != kProfileTag) return Status::kLayoutMismatch;
  if (wsp == nullptr) return Status::kInvalidArgument;
  const Region* r = mem.piece;
  constexpr std::int32_t kSeg1 = static_cast<std::int32_t>(Piece::kFactorSeg1);
  for (std::int32_t k = 0; k < kNumPieces; ++k) {
    const bool may_be_empty = k == kSeg1 && r[k].bytes == 0;
    if (may_be_empty) continue;
    if (r[k].base == nullptr || reinterpret_cast<std::uintptr_t>(r[k].base) % kPieceAlign != 0)
      return Status::kInvalidArgument;
    if (reinterpret_cast<std::uintptr_t>(r[k].base) > UINTPTR_MAX - r[k].bytes) return Status::kInvalidArgument;
  }
  for (std::int32_t k = 0; k < kNumPieces; ++k)
    for (std::int32_t l = k + 1; l < kNumPieces; ++l)
      if (overlap(r[k], r[l])) return Status::kInvalidArgument;
  // Sizes that do not depend on the pack (the rest after validation). The
  // planner's tree and the validation scratch go into segment 0, or into
  // segment 1 if segment 0 is too small for them.
  if (r[0].bytes < detail::kStateFixedBytes || r[1].bytes < detail::kPartDataHeaderBytes ||
      r[4].bytes < sizeof(LaplaceScratch))
    return Status::kInvalidArgument;
  void* tree = r[5].bytes >= detail::kSeg0MinBytes ? r[5].base : r[kSeg1].bytes >= detail::kSeg0MinBytes ? r[kSeg1].base : nullptr;
  if (tree == nullptr) return Status::kInvalidArgument;
  Binding b{};
  b.self_contained = false;
  b.state_bytes = r[0].bytes;
  b.data = static_cast<PartData*>(r[1].base);
  b.post = static_cast<PartPosterior*>(r[2].base);
  b.mu = static_cast<double*>(r[3].base);
  b.laplace = static_cast<LaplaceScratch*>(r[4].base);
  b.seg0 = tree;
  b.seg[0] = static_cast<double*>(r[5].base);
  b.seg[1] = r[kSeg1].bytes != 0 ? static_cast<double*>(r[kSeg1].base) : nullptr;
  b.seg_slots[0] = static_cast<std::int64_t>(r[5].bytes / sizeof(double));
  b.seg_slots[1] = static_cast<std::int64_t>(r[kSeg1].bytes / sizeof(double));
  unsigned char* state = static_cast<unsigned char*>(r[0].base);
  const Status s = init_core(state, b, r, pack, pack_len, opt);
  if (s == Status::kOk) *wsp = std::launder(reinterpret_cast<Workspace*>(static_cast<void*>(state)));
  return s;
}

Status observe(Workspace& wsp, const Observation& obs) noexcept {
  WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr) return Status::kNotInitialized;
  WorkspaceImpl& ws = *w;
  if (scrub_marked(ws.scrub)) return Status::kCorruptPack;
  if (obs.cell < 0 || obs.cell >= ws.pack.n_cells) return Status::kOutOfRange;
  if (ws.explored[obs.cell] != 0) return Status::kAlreadyExplored;
  if (!is_count(obs.detected) || !is_count(obs.injured) || obs.injured > obs.detected ||
      !(obs.explored_fraction > 0.0 && obs.explored_fraction <= 1.0))
    return Status::kInvalidArgument;
  // Both parts accept or neither does: part_data_add validates before it
  // writes, and the arguments were checked above, so part 1 cannot fail
  // after part 0 succeeded except by a contract violation we check first.
  Status s = part_data_add(&ws.data[0], obs.cell, obs.detected, obs.explored_fraction * ws.area_km2);
  if (s != Status::kOk) return s;
  if (ws.n_parts == 2) {
    s = part_data_add(&ws.data[1], obs.cell, obs.injured, obs.detected);
    if (s != Status::kOk) return s;  // unreachable: same cell, same checks
  }
  ws.dirty[0] = true;
  if (obs.detected > 0.0) ws.dirty[1] = true;
  ws.explored[obs.cell] = 1;
  ws.mu[obs.cell] = 0.0;
  ws.uav_cell = obs.cell;
  ++ws.n_observed;
  return Status::kOk;
}

Status move_to(Workspace& wsp, std::int32_t cell) noexcept {
  WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr) return Status::kNotInitialized;
  WorkspaceImpl& ws = *w;
  if (scrub_marked(ws.scrub)) return Status::kCorruptPack;
  if (cell < 0 || cell >= ws.pack.n_cells) return Status::kOutOfRange;
  ws.uav_cell = cell;
  return Status::kOk;
}

Status update(Workspace& wsp, const Budget& budget, const Clock* clock, UpdateReport* report) noexcept {
  WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr) return Status::kNotInitialized;
  WorkspaceImpl& ws = *w;
  if (!budget_ok(budget, clock)) return Status::kInvalidArgument;
  if (scrub_guard(ws.scrub) != Status::kOk) return Status::kCorruptPack;  // before any kernel reads the pack
  UpdateReport rep{};
  rep.outcome = Outcome::kConverged;
  bind_values(ws);
  for (std::int32_t k = 0; k < ws.n_parts; ++k) {
    if (!ws.dirty[k] && ws.last_outcome[k] == Outcome::kConverged) {
      rep.part[k].outcome = Outcome::kConverged;  // nothing new: the posterior stands
      continue;
    }
    LaplaceOptions lo = laplace_update_options(ws.model[k]);
    lo.max_eb_steps = ws.opt.max_eb_steps;
    lo.simplified_laplace = ws.opt.simplified_laplace;
    lo.theta_integration = ws.opt.theta_integration;
    const Status s = laplace_update(ws.model[k], ws.data[k], lo, budget, clock, *ws.laplace, &ws.post[k],
                                    &rep.part[k]);
    // A numerical failure keeps the last good posterior of the part.
    if (s != Status::kOk) rep.part[k].outcome = Outcome::kFailedKeptLast;
    ws.last_outcome[k] = rep.part[k].outcome;
    // Clean only once the posterior includes every observation (a deadline
    // can end a part before its commit point: the data stay pending).
    if (rep.part[k].outcome != Outcome::kFailedKeptLast && ws.post[k].n_visited == ws.data[k].n_visited)
      ws.dirty[k] = false;
    if (severity(rep.part[k].outcome) > severity(rep.outcome)) rep.outcome = rep.part[k].outcome;
  }
  // The guard again, after the kernels: a pack changed DURING the call gives
  // kCorruptPack, not a result computed on changed bytes returned as good
  // (the belief is not refreshed from it; scrub.hpp).
  if (scrub_guard(ws.scrub) != Status::kOk) return Status::kCorruptPack;
  ws.n_in_posterior = ws.post[0].n_visited;
  rep.observations = ws.n_in_posterior;
  refresh_belief(ws);
  if (report != nullptr) *report = rep;
  return Status::kOk;
}

Status plan(Workspace& wsp, const Budget& budget, const Clock* clock, Plan* out) noexcept {
  WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr) return Status::kNotInitialized;
  WorkspaceImpl& ws = *w;
  // One budget rule for every strategy (and for update): Budget{0, 0} is no
  // budget and refused; an expired deadline is a zero budget (a valid action).
  if (out == nullptr || !budget_ok(budget, clock)) return Status::kInvalidArgument;
  if (scrub_guard_plan(ws.scrub) != Status::kOk) return Status::kCorruptPack;  // before the planner reads the pack
  PlannerInput in = planner_input(ws);
  const PlannerOptions po = effective_planner(ws.opt);
  if (ws.opt.posterior_draw_hold > 0) {  // posterior sampling: plan on one joint draw (posterior_draw.hpp)
    const std::int64_t k = ws.draw_calls++ / ws.opt.posterior_draw_hold;
    if (detail::draw_belief(ws, nullptr, detail::draw_seed(ws.opt.seed, k), ws.opt.posterior_draw_shrink, &budget,
                            clock, ws.laplace->z_keep) ==
        Status::kOk)
      in.mu = ws.laplace->z_keep;
  }
  Status s = Status::kOk;
  switch (ws.opt.strategy) {
    case Strategy::kMcts:
    case Strategy::kMctsJump:
      planner_restore(ws.planner_keep, *ws.planner);
      s = plan_mcts(in, po, *ws.planner, budget, clock, out);
      // MCTSJump's first cell against the knowledge-gradient candidates
      // (rt.hpp, Options::knowledge_gradient): the cell of largest V is
      // explored first, then greedy; the search's plan stays when its own
      // first cell wins. A passed deadline or a failed factorization keeps
      // the search's plan.
      if (s == Status::kOk && ws.opt.knowledge_gradient != 0 && ws.opt.strategy == Strategy::kMctsJump) {
        const std::int32_t own = out->action.kind != ActionKind::kFlyThrough ? out->action.cell : -1;
        KgScores sc{};
        if (detail::kg_scores(ws, in, ws.opt.knowledge_gradient, &budget, clock, &sc, own) == Status::kOk &&
            sc.cell[sc.best] != own) {
          const PlanDiagnostics searched = out->diag;
          s = detail::kg_plan(in, po, sc.cell[sc.best], out);
          out->diag = searched;
        }
      }
      break;
    case Strategy::kGreedy: {
      // The knowledge-gradient choice of the first cell (knowledge_gradient.hpp);
      // a passed deadline or a failed factorization plans as greedy.
      KgScores sc{};
      if (ws.opt.knowledge_gradient != 0 &&
          detail::kg_scores(ws, in, ws.opt.knowledge_gradient, &budget, clock, &sc) == Status::kOk)
        s = detail::kg_plan(in, po, sc.cell[sc.best], out);
      else
        s = plan_greedy(in, po, out);
      break;
    }
    case Strategy::kLawnmower: s = plan_lawnmower(in, po, out); break;
  }
  // The guard again, after the planner: a plan made on a pack changed during
  // the call is refused, not returned as good, and the search tree is not
  // kept (the previous best plan stays; scrub.hpp).
  if (scrub_guard_plan(ws.scrub) != Status::kOk) return Status::kCorruptPack;
  if (ws.opt.strategy == Strategy::kMcts || ws.opt.strategy == Strategy::kMctsJump)
    planner_save(*ws.planner, ws.planner_keep);
  if (s == Status::kOk) ws.last_plan = out->diag;
  return s;
}

Diagnostics diagnostics(const Workspace& wsp) noexcept {
  Diagnostics d{};
  d.workspace_bytes = sizeof(Workspace);
  const WorkspaceImpl* w = detail::checked(wsp);
  if (w == nullptr) return d;
  const WorkspaceImpl& ws = *w;
  d.initialized = true;
  d.n_cells = ws.pack.n_cells;
  d.n_observed = ws.n_observed;
  d.n_pending = ws.n_observed - ws.n_in_posterior;
  d.uav_cell = ws.uav_cell;
  d.remaining_expected = remaining_expected(wsp);
  for (std::int32_t k = 0; k < ws.n_parts; ++k) {
    d.theta[k][0] = detail::posteriors_of(ws)[k].theta[0];
    d.theta[k][1] = detail::posteriors_of(ws)[k].theta[1];
    d.log_ml[k] = detail::posteriors_of(ws)[k].log_ml;
  }
  d.last_plan = ws.last_plan;
  return d;
}

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const WorkspaceImpl* part_of(const Workspace& wsp, std::int32_t part) noexcept {
  const WorkspaceImpl* w = detail::checked(wsp);
  return (w != nullptr && part >= 0 && part < w->n_parts) ? w : nullptr;
}
}  // namespace

bool is_initialized(const Workspace& ws) noexcept { return detail::checked(ws) != nullptr; }

std::int32_t num_cells(const Workspace& ws) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  return w != nullptr ? w->pack.n_cells : -1;
}

std::int32_t num_parts(const Workspace& ws) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  return w != nullptr ? w->n_parts : 0;
}

const double* belief(const Workspace& ws) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  return w != nullptr ? detail::mu_of(*w) : nullptr;
}

bool explored(const Workspace& ws, std::int32_t cell) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  return w != nullptr && cell >= 0 && cell < w->pack.n_cells && detail::explored_of(*w)[cell] != 0;
}

const double* eta_mean(const Workspace& ws, std::int32_t part) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  return w != nullptr ? detail::posteriors_of(*w)[part].eta_mean : nullptr;
}

const double* eta_var(const Workspace& ws, std::int32_t part) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  return w != nullptr ? detail::posteriors_of(*w)[part].eta_var : nullptr;
}

double eta_mean(const Workspace& ws, std::int32_t part, std::int32_t cell) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  if (w == nullptr || cell < 0 || cell >= w->pack.n_cells) return kNaN;
  return detail::posteriors_of(*w)[part].eta_mean[cell];
}

double eta_sd(const Workspace& ws, std::int32_t part, std::int32_t cell) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  if (w == nullptr || cell < 0 || cell >= w->pack.n_cells) return kNaN;
  return std::sqrt(detail::posteriors_of(*w)[part].eta_var[cell]);
}

Status theta(const Workspace& ws, std::int32_t part, double out[2]) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  if (w == nullptr) return Status::kNotInitialized;
  if (part < 0 || part >= w->n_parts) return Status::kOutOfRange;
  if (out == nullptr) return Status::kInvalidArgument;
  out[0] = detail::posteriors_of(*w)[part].theta[0];
  out[1] = detail::posteriors_of(*w)[part].theta[1];
  return Status::kOk;
}

double log_ml(const Workspace& ws, std::int32_t part) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  return w != nullptr ? detail::posteriors_of(*w)[part].log_ml : kNaN;
}

double remaining_expected(const Workspace& ws) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  if (w == nullptr) return kNaN;
  double r = 0.0;
  const double* mu = detail::mu_of(*w);
  for (std::int32_t c = 0; c < w->pack.n_cells; ++c) r += mu[c];
  return r;
}

Status last_outcome(const Workspace& ws, std::int32_t part, Outcome* out) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  if (w == nullptr) return Status::kNotInitialized;
  if (part < 0 || part >= w->n_parts) return Status::kOutOfRange;
  if (out == nullptr) return Status::kInvalidArgument;
  *out = w->last_outcome[part];
  return Status::kOk;
}

std::int32_t uav_cell(const Workspace& ws) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  return w != nullptr ? w->uav_cell : -1;
}

Geometry geometry(const Workspace& ws) noexcept {
  Geometry g{};
  const WorkspaceImpl* w = detail::checked(ws);
  if (w == nullptr) return g;
  const MissionInfo& m = *w->pack.mission;
  g.nx = static_cast<std::int32_t>(m.nx);
  g.ny = static_cast<std::int32_t>(m.ny);
  g.hx = m.hx;
  g.hy = m.hy;
  g.width_m = m.width_m;
  g.height_m = m.height_m;
  g.origin_x = m.origin_x;
  g.origin_y = m.origin_y;
  g.epsg = m.epsg;
  g.start_cell = static_cast<std::int32_t>(m.start_cell);
  g.speed_mps = m.speed_mps;
  g.cell_area_km2 = w->area_km2;
  return g;
}

const PackView* pack_view(const Workspace& ws) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  return w != nullptr ? &w->pack : nullptr;
}

namespace detail {
void requirements_of(const PackView& view, PieceSize out[kNumPieces]) noexcept {
  const std::int32_t n_parts = view.mission->injury_enabled != 0u ? 2 : 1;
  const std::int32_t N = view.n_cells;
  std::int64_t slots = 0;  // the larger part's factor values
  for (std::int32_t k = 0; k < n_parts; ++k) {
    const std::int64_t c = static_cast<std::int64_t>(view.part[k].n) + view.part[k].nnz_l;
    if (c > slots) slots = c;
  }
  const std::size_t values = static_cast<std::size_t>(slots) * sizeof(double);
  const std::size_t span = static_cast<std::size_t>(view.mission->nx) + view.mission->ny;
  out[0] = PieceSize{kStateFixedBytes + sizeof(double) * span, kPieceAlign};
  out[1] = PieceSize{part_data_bytes(N, n_parts), kPieceAlign};
  out[2] = PieceSize{round8(static_cast<std::size_t>(n_parts) * sizeof(PartPosterior)), kPieceAlign};
  out[3] = PieceSize{round8(static_cast<std::size_t>(N) * (sizeof(double) + 1u)), kPieceAlign};
  out[4] = PieceSize{round8(sizeof(LaplaceScratch)), kPieceAlign};
  const std::size_t seg0 = cmax(kSeg0MinBytes, values <= kSeg0SplitBytes ? values : kSeg0SplitBytes);
  out[5] = PieceSize{seg0, kPieceAlign};
  out[6] = PieceSize{0, kPieceAlign};
}

namespace {
// What segment 1 needs for the split init chooses from seg0_bytes.
std::size_t seg1_need(const PackView& view, std::size_t seg0_bytes) noexcept {
  const std::int32_t n_parts = view.mission->injury_enabled != 0u ? 2 : 1;
  const auto slots0 = static_cast<std::int64_t>(seg0_bytes / sizeof(double));
  std::int64_t need = 0;
  for (std::int32_t k = 0; k < n_parts; ++k) {
    LaplaceModel m{};
    m.n = view.part[k].n;
    m.part = &view.part[k];
    m.pat = LdlPattern{view.part[k].n, view.part[k].Lp, view.part[k].Li, nullptr};
    const LdlValues v = laplace_values_in(m, nullptr, nullptr, slots0);
    const std::int64_t rest = static_cast<std::int64_t>(m.n) + view.part[k].nnz_l - v.cut;
    if (rest > need) need = rest;
  }
  return static_cast<std::size_t>(need) * sizeof(double);
}
}  // namespace
}  // namespace detail

Status memory_requirements(const void* pack, std::size_t pack_len, PieceSize out[kNumPieces]) noexcept {
  if (out == nullptr) return Status::kInvalidArgument;
  if (pack == nullptr) {
    for (std::int32_t k = 0; k < kNumPieces; ++k) out[k] = PieceSize{detail::kCapacityPieceBytes[k], kPieceAlign};
    return Status::kOk;
  }
  PackView view{};
  const Status s = detail::pack_shape(pack, pack_len, &view);
  if (s != Status::kOk) return s;
  PieceSize r[kNumPieces];
  detail::requirements_of(view, r);
  r[6].bytes = detail::seg1_need(view, r[5].bytes);
  for (std::int32_t k = 0; k < kNumPieces; ++k) out[k] = r[k];
  return Status::kOk;
}

Status memory_requirements_split(const void* pack, std::size_t pack_len, std::size_t seg0_bytes,
                                 PieceSize out[kNumPieces]) noexcept {
  if (out == nullptr || pack == nullptr) return Status::kInvalidArgument;
  PackView view{};
  const Status s = detail::pack_shape(pack, pack_len, &view);
  if (s != Status::kOk) return s;
  std::int32_t n_max = 0;
  for (std::int32_t k = 0; k < 2; ++k)
    if (view.part[k].present && view.part[k].n > n_max) n_max = view.part[k].n;
  if (seg0_bytes < static_cast<std::size_t>(n_max) * sizeof(double)) return Status::kInvalidArgument;
  PieceSize r[kNumPieces];
  detail::requirements_of(view, r);
  r[5].bytes = seg0_bytes;
  r[6].bytes = detail::seg1_need(view, seg0_bytes);
  if (seg0_bytes < detail::kSeg0MinBytes) r[6].bytes = detail::cmax(r[6].bytes, detail::kSeg0MinBytes);
  for (std::int32_t k = 0; k < kNumPieces; ++k) out[k] = r[k];
  return Status::kOk;
}

void workspace_pieces(PieceSize out[kNumPieces]) noexcept {
  if (out != nullptr) (void)memory_requirements(nullptr, 0, out);
}

const char* piece_name(Piece p) noexcept {
  switch (p) {
    case Piece::kState: return "state";
    case Piece::kPartData: return "part data";
    case Piece::kPosteriors: return "posteriors";
    case Piece::kBelief: return "belief map";
    case Piece::kScratch: return "scratch";
    case Piece::kFactorSeg0: return "factor values 0";
    case Piece::kFactorSeg1: return "factor values 1";
  }
  return "unknown piece";
}

}  // namespace sarrt
