// The runtime API (rt.hpp): init / observe / move_to / update / plan.
#include <cmath>
#include <cstring>

#include "sarrt/rt.hpp"
#include "scrub_internal.hpp"

namespace sarrt {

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

void refresh_belief(Workspace& ws) noexcept {
  const PartPosterior& pl = ws.post[0];
  const bool injury = ws.n_parts == 2;
  belief_map(ws.pack.n_cells, ws.area_km2, pl.eta_mean, pl.eta_var, injury ? ws.post[1].eta_mean : nullptr,
             injury ? ws.post[1].eta_var : nullptr, ws.explored, ws.mu);
}

PlannerInput planner_input(const Workspace& ws) noexcept {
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

void planner_save(const PlannerState& st, Workspace::PlannerKeep& k) noexcept {
  for (int i = 0; i < 4; ++i) k.rng[i] = st.rng[i];
  for (std::int32_t i = 0; i < kMaxHorizon; ++i) k.prev[i] = st.prev[i];
  k.prev_length = st.prev_length;
  k.nodes_used = st.nodes_used;
  k.calls = st.calls;
  k.total_iterations = st.total_iterations;
}

// The pool and the marks of PlannerState are rebuilt by every plan_mcts
// call; only these fields carry over (planner.hpp).
void planner_restore(const Workspace::PlannerKeep& k, PlannerState& st) noexcept {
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
  o.max_eb_steps = 1;
  return o;
}

Status init(Workspace& ws, const void* pack, std::size_t pack_len, const Options& opt) noexcept {
  if (pack == nullptr) return Status::kInvalidArgument;
  if (opt.planner.horizon < 1 || opt.planner.horizon > kMaxHorizon || opt.planner.num_jumps < 0 ||
      opt.planner.num_jumps > kMaxJumps || !(opt.planner.exploration >= 0.0) || opt.max_eb_steps < 0 ||
      static_cast<std::int32_t>(opt.strategy) < 0 || static_cast<std::int32_t>(opt.strategy) > 3)
    return Status::kInvalidArgument;

  // Validation writes only the scratch and a local view: on failure the
  // workspace is as it was.
  // The guard sums (scrub.hpp) of what is about to be validated.
  std::uint64_t guard[2] = {0, 0};
  if (pack_len >= sizeof(PackHeader) && reinterpret_cast<std::uintptr_t>(pack) % 8 == 0) {
    PackHeader h;
    std::memcpy(&h, pack, sizeof h);
    if (h.total_bytes <= pack_len) pack_guard_sum(pack, h.total_bytes, guard);
  }
  PackView view{};
  Status s = validate_pack(pack, pack_len, ws.scratch.pack, &view);
  if (s != Status::kOk) return s;
  GmrfTable* table = &ws.gmrf;
  s = gmrf_init(view, table);
  if (s != Status::kOk) return s;

  // From here the workspace is rebuilt; a numerical failure below leaves it
  // uninitialized (documented in rt.hpp).
  ws.initialized = false;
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
    s = part_data_clear(&ws.data[k], ws.model[k].likelihood, N);
    if (s != Status::kOk) return s;
    laplace_posterior_clear(ws.model[k], &ws.post[k]);
    ws.dirty[k] = false;
    // The prior posterior at theta_init: the mode is the prior mean, one
    // factorization and one selected inverse give the marginals.
    LaplaceOptions lo = laplace_update_options(ws.model[k]);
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
  ws.initialized = true;
  return Status::kOk;
}

Status observe(Workspace& ws, const Observation& obs) noexcept {
  if (!ws.initialized) return Status::kNotInitialized;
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

Status move_to(Workspace& ws, std::int32_t cell) noexcept {
  if (!ws.initialized) return Status::kNotInitialized;
  if (scrub_marked(ws.scrub)) return Status::kCorruptPack;
  if (cell < 0 || cell >= ws.pack.n_cells) return Status::kOutOfRange;
  ws.uav_cell = cell;
  return Status::kOk;
}

Status update(Workspace& ws, const Budget& budget, const Clock* clock, UpdateReport* report) noexcept {
  if (!ws.initialized) return Status::kNotInitialized;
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
    const Status s = laplace_update(ws.model[k], ws.data[k], lo, budget, clock, ws.scratch.laplace, &ws.post[k],
                                    &rep.part[k]);
    // A numerical failure keeps the last good posterior of the part.
    if (s != Status::kOk) rep.part[k].outcome = Outcome::kFailedKeptLast;
    ws.last_outcome[k] = rep.part[k].outcome;
    if (rep.part[k].outcome != Outcome::kFailedKeptLast) ws.dirty[k] = false;
    if (severity(rep.part[k].outcome) > severity(rep.outcome)) rep.outcome = rep.part[k].outcome;
  }
  ws.n_in_posterior = ws.post[0].n_visited;
  rep.observations = ws.n_in_posterior;
  refresh_belief(ws);
  if (report != nullptr) *report = rep;
  return Status::kOk;
}

Status plan(Workspace& ws, const Budget& budget, const Clock* clock, Plan* out) noexcept {
  if (!ws.initialized) return Status::kNotInitialized;
  if (out == nullptr) return Status::kInvalidArgument;
  if (scrub_guard_plan(ws.scrub) != Status::kOk) return Status::kCorruptPack;  // before the planner reads the pack
  const PlannerInput in = planner_input(ws);
  PlannerOptions po = ws.opt.planner;
  Status s = Status::kOk;
  switch (ws.opt.strategy) {
    case Strategy::kMcts:
    case Strategy::kMctsJump:
      if (ws.opt.strategy == Strategy::kMcts) po.num_jumps = 0;
      else if (po.num_jumps == 0) po.num_jumps = 10;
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

Diagnostics diagnostics(const Workspace& ws) noexcept {
  Diagnostics d{};
  d.workspace_bytes = sizeof(Workspace);
  d.initialized = ws.initialized;
  if (!ws.initialized) return d;
  d.n_cells = ws.pack.n_cells;
  d.n_observed = ws.n_observed;
  d.n_pending = ws.n_observed - ws.n_in_posterior;
  d.uav_cell = ws.uav_cell;
  double r = 0.0;
  for (std::int32_t c = 0; c < ws.pack.n_cells; ++c) r += ws.mu[c];
  d.remaining_expected = r;
  for (std::int32_t k = 0; k < ws.n_parts; ++k) {
    d.theta[k][0] = ws.post[k].theta[0];
    d.theta[k][1] = ws.post[k].theta[1];
    d.log_ml[k] = ws.post[k].log_ml;
  }
  d.last_plan = ws.last_plan;
  return d;
}

}  // namespace sarrt
