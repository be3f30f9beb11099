// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The runtime API (rt.hpp): init / observe / move_to / update / plan.
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include "laplace_internal.hpp"
#include "planner_internal.hpp"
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
  return h.magic == kWorkspaceMagic && h.check == header_check(h) && h.profile == kProfileTag &&
         h.impl_bytes == sizeof(WorkspaceImpl);
}
}  // namespace

WorkspaceImpl* checked(Workspace& ws) noexcept {
  if (!header_ok(ws)) return nullptr;
  WorkspaceImpl& w = raw(ws);
  // Relocation: the only pointers into the workspace itself are the models'.
  for (std::int32_t k = 0; k < w.n_parts; ++k) {
    w.model[k].pack = &w.pack;
    w.model[k].part = &w.pack.part[k];
    w.model[k].gmrf = &w.gmrf;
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

PlannerInput planner_input(const WorkspaceImpl& ws) noexcept {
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
  // The rules plan_mcts applies (options_ok), for every strategy: greedy and
  // lawnmower use the horizon too, and one rule for all is simpler to state.
  return planner_detail::options_ok(effective_planner(opt));
}

}  // namespace

Status init_checked(Workspace& wsp, std::size_t ws_bytes, std::uint32_t profile_tag, const void* pack,
                    std::size_t pack_len, const Options& opt) noexcept {
  if (ws_bytes != sizeof(Workspace) || profile_tag != kProfileTag) return Status::kLayoutMismatch;
  if (pack == nullptr) return Status::kInvalidArgument;
  if (!options_valid(opt)) return Status::kInvalidArgument;
  WorkspaceImpl& ws = detail::raw(wsp);

  // Validation writes only the scratch and a local view: on failure the
  // state is as it was (the scratch carries nothing between calls).
  // The guard sums (scrub.hpp) of what is about to be validated.
  std::uint64_t guard[2] = {0, 0};
  if (pack_len >= sizeof(PackHeader) && reinterpret_cast<std::uintptr_t>(pack) % 8 == 0) {
    PackHeader ph;
    std::memcpy(&ph, pack, sizeof ph);
    if (ph.total_bytes <= pack_len) pack_guard_sum(pack, ph.total_bytes, guard);
  }
  PackView view{};
  Status s = validate_pack(pack, pack_len, ws.scratch.pack, &view);
  if (s != Status::kOk) return s;
  // Nothing below can fail for a validated pack: gmrf_init and
  // laplace_model_init check only what validate_pack checked, theta_init is
  // clamped into the EB box, and the prior precision at a theta in the box
  // is positive definite with prior SDs validated to [1e-3, 1e3]. Should a
  // numerical failure happen anyway, the workspace is left uninitialized
  // (its magic is cleared first), never half built.
  std::memset(&ws.hdr, 0, sizeof ws.hdr);
  s = gmrf_init(view, &ws.gmrf);
  if (s != Status::kOk) return s;
  ws.opt = opt;
  ws.pack = view;
  ws.n_parts = view.mission->injury_enabled != 0u ? 2 : 1;
  const std::int32_t N = view.n_cells;
  ws.area_km2 = view.mission->hx * view.mission->hy * 1e-6;
  for (std::int32_t c = 0; c < N; ++c) ws.explored[c] = 0;
  ws.n_observed = 0;
  ws.n_in_posterior = 0;
  ws.uav_cell = static_cast<std::int32_t>(view.mission->start_cell);
  ws.last_plan = PlanDiagnostics{};
  for (std::int32_t k = 0; k < ws.n_parts; ++k) {
    s = laplace_model_init(ws.pack, k, ws.gmrf, &ws.model[k]);
    if (s != Status::kOk) return s;
    LaplaceOptions lo = laplace_update_options(ws.model[k]);
    detail::clamp_theta(lo, ws.model[k].theta_init);
    s = part_data_clear(&ws.data[k], ws.model[k].likelihood, N);
    if (s != Status::kOk) return s;
    laplace_posterior_clear(ws.model[k], &ws.post[k]);
    ws.dirty[k] = false;
    // The prior posterior at theta_init: the mode is the prior mean, one
    // factorization and one selected inverse give the marginals.
    LaplaceReport rep{};
    s = laplace_at_theta(ws.model[k], ws.data[k], ws.model[k].theta_init, lo, ws.scratch.laplace, &ws.post[k], &rep);
    if (s != Status::kOk) return s;
    // The prior fit is at theta_init, not an EB optimum: the first update runs.
    ws.last_outcome[k] = Outcome::kIterationCap;
  }
  refresh_belief(ws);
  planner_reset(ws.scratch.planner, opt.seed);
  planner_save(ws.scratch.planner, ws.planner_keep);
  scrub_arm(ws.scrub, pack, ws.pack, guard);
  detail::StateHeader h{};
  h.magic = detail::kWorkspaceMagic;
  h.profile = kProfileTag;
  h.impl_bytes = sizeof(WorkspaceImpl);
  h.pack_addr = reinterpret_cast<std::uintptr_t>(pack);
  h.pack_len = pack_len;
  h.n_cells = N;
  h.n_parts = ws.n_parts;
  h.check = detail::header_check(h);
  ws.hdr = h;
  return Status::kOk;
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
  for (std::int32_t k = 0; k < ws.n_parts; ++k) {
    if (!ws.dirty[k] && ws.last_outcome[k] == Outcome::kConverged) {
      rep.part[k].outcome = Outcome::kConverged;  // nothing new: the posterior stands
      continue;
    }
    LaplaceOptions lo = laplace_update_options(ws.model[k]);
    lo.max_eb_steps = ws.opt.max_eb_steps;
    lo.simplified_laplace = ws.opt.simplified_laplace;
    const Status s = laplace_update(ws.model[k], ws.data[k], lo, budget, clock, ws.scratch.laplace, &ws.post[k],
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
  const PlannerInput in = planner_input(ws);
  const PlannerOptions po = effective_planner(ws.opt);
  Status s = Status::kOk;
  switch (ws.opt.strategy) {
    case Strategy::kMcts:
    case Strategy::kMctsJump:
      planner_restore(ws.planner_keep, ws.scratch.planner);
      s = plan_mcts(in, po, ws.scratch.planner, budget, clock, out);
      planner_save(ws.scratch.planner, ws.planner_keep);
      break;
    case Strategy::kGreedy: s = plan_greedy(in, po, out); break;
    case Strategy::kLawnmower: s = plan_lawnmower(in, po, out); break;
  }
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
    d.theta[k][0] = ws.post[k].theta[0];
    d.theta[k][1] = ws.post[k].theta[1];
    d.log_ml[k] = ws.post[k].log_ml;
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
  return w != nullptr ? w->mu : nullptr;
}

bool explored(const Workspace& ws, std::int32_t cell) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  return w != nullptr && cell >= 0 && cell < w->pack.n_cells && w->explored[cell] != 0;
}

const double* eta_mean(const Workspace& ws, std::int32_t part) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  return w != nullptr ? w->post[part].eta_mean : nullptr;
}

const double* eta_var(const Workspace& ws, std::int32_t part) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  return w != nullptr ? w->post[part].eta_var : nullptr;
}

double eta_mean(const Workspace& ws, std::int32_t part, std::int32_t cell) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  if (w == nullptr || cell < 0 || cell >= w->pack.n_cells) return kNaN;
  return w->post[part].eta_mean[cell];
}

double eta_sd(const Workspace& ws, std::int32_t part, std::int32_t cell) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  if (w == nullptr || cell < 0 || cell >= w->pack.n_cells) return kNaN;
  return std::sqrt(w->post[part].eta_var[cell]);
}

Status theta(const Workspace& ws, std::int32_t part, double out[2]) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  if (w == nullptr) return Status::kNotInitialized;
  if (part < 0 || part >= w->n_parts) return Status::kOutOfRange;
  if (out == nullptr) return Status::kInvalidArgument;
  out[0] = w->post[part].theta[0];
  out[1] = w->post[part].theta[1];
  return Status::kOk;
}

double log_ml(const Workspace& ws, std::int32_t part) noexcept {
  const WorkspaceImpl* w = part_of(ws, part);
  return w != nullptr ? w->post[part].log_ml : kNaN;
}

double remaining_expected(const Workspace& ws) noexcept {
  const WorkspaceImpl* w = detail::checked(ws);
  if (w == nullptr) return kNaN;
  double r = 0.0;
  for (std::int32_t c = 0; c < w->pack.n_cells; ++c) r += w->mu[c];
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

void workspace_pieces(PieceSize out[kNumPieces]) noexcept {
  if (out == nullptr) return;
  constexpr std::size_t align[kNumPieces] = {alignof(WorkspaceImpl), alignof(PartData), alignof(PartPosterior),
                                             alignof(double), alignof(LaplaceScratch), alignof(double)};
  for (std::int32_t k = 0; k < kNumPieces; ++k) out[k] = PieceSize{detail::kPieceBytes[k], align[k]};
}

const char* piece_name(Piece p) noexcept {
  switch (p) {
    case Piece::kState: return "state";
    case Piece::kPartData: return "part data";
    case Piece::kPosteriors: return "posteriors";
    case Piece::kBelief: return "belief map";
    case Piece::kScratch: return "scratch";
    case Piece::kFactorValues: return "factor values";
  }
  return "unknown piece";
}

}  // namespace sarrt
