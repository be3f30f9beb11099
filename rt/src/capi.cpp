// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The C API (sarrt.h) over rt.hpp.
#include <cstddef>
#include <cstring>
#include <limits>
#include <new>

#include "sarrt/rt.hpp"
#include "sarrt/sarrt.h"

namespace {

using sarrt::Status;

// The C codes are the Status values (sarrt.h promises it).
static_assert(SARRT_OK == static_cast<int>(Status::kOk), "status code");
static_assert(SARRT_INVALID_ARGUMENT == static_cast<int>(Status::kInvalidArgument), "status code");
static_assert(SARRT_OUT_OF_RANGE == static_cast<int>(Status::kOutOfRange), "status code");
static_assert(SARRT_ALREADY_EXPLORED == static_cast<int>(Status::kAlreadyExplored), "status code");
static_assert(SARRT_BAD_MAGIC == static_cast<int>(Status::kBadMagic), "status code");
static_assert(SARRT_BAD_VERSION == static_cast<int>(Status::kBadVersion), "status code");
static_assert(SARRT_BAD_CHECKSUM == static_cast<int>(Status::kBadChecksum), "status code");
static_assert(SARRT_CORRUPT_PACK == static_cast<int>(Status::kCorruptPack), "status code");
static_assert(SARRT_MISALIGNED == static_cast<int>(Status::kMisaligned), "status code");
static_assert(SARRT_CAPACITY == static_cast<int>(Status::kCapacity), "status code");
static_assert(SARRT_LAYOUT_MISMATCH == static_cast<int>(Status::kLayoutMismatch), "status code");
static_assert(SARRT_NOT_POSITIVE_DEFINITE == static_cast<int>(Status::kNotPositiveDefinite), "status code");
static_assert(SARRT_NO_PROGRESS == static_cast<int>(Status::kNoProgress), "status code");
static_assert(SARRT_NOT_INITIALIZED == static_cast<int>(Status::kNotInitialized), "status code");
static_assert(SARRT_NO_UNEXPLORED == static_cast<int>(Status::kNoUnexplored), "status code");
static_assert(SARRT_CONVERGED == static_cast<int>(sarrt::Outcome::kConverged), "outcome code");
static_assert(SARRT_ITERATION_CAP == static_cast<int>(sarrt::Outcome::kIterationCap), "outcome code");
static_assert(SARRT_DEADLINE == static_cast<int>(sarrt::Outcome::kDeadline), "outcome code");
static_assert(SARRT_FAILED_KEPT_LAST == static_cast<int>(sarrt::Outcome::kFailedKeptLast), "outcome code");
static_assert(SARRT_MCTS == static_cast<int>(sarrt::Strategy::kMcts) &&
                  SARRT_MCTS_JUMP == static_cast<int>(sarrt::Strategy::kMctsJump) &&
                  SARRT_GREEDY == static_cast<int>(sarrt::Strategy::kGreedy) &&
                  SARRT_LAWNMOWER == static_cast<int>(sarrt::Strategy::kLawnmower),
              "strategy code");
static_assert(SARRT_EXPLORE == static_cast<int>(sarrt::ActionKind::kExplore) &&
                  SARRT_FLY_THROUGH == static_cast<int>(sarrt::ActionKind::kFlyThrough) &&
                  SARRT_JUMP == static_cast<int>(sarrt::ActionKind::kJump),
              "action kind");
static_assert(SARRT_MAX_HORIZON == sarrt::kMaxHorizon, "horizon capacity");
static_assert(SARRT_WORKSPACE_ALIGN == sarrt::kWorkspaceAlign, "workspace alignment");
static_assert(sizeof(sarrt::Workspace) == SARRT_WORKSPACE_SIZE, "SARRT_WORKSPACE_SIZE disagrees with this build");
// sarrt_options: fixed-width fields, later ones appended, the same layout on
// every target (32- and 64-bit).
static_assert(sizeof(sarrt_options) == 32 && offsetof(sarrt_options, seed) == 16 &&
                  offsetof(sarrt_options, simplified_laplace) == 24 && offsetof(sarrt_options, theta_integration) == 28,
              "sarrt_options layout");

sarrt::Workspace* ws_of(void* p) noexcept { return static_cast<sarrt::Workspace*>(p); }
const sarrt::Workspace& ws_ref(const void* p) noexcept { return *static_cast<const sarrt::Workspace*>(p); }

struct ClockBox {
  sarrt_clock_fn fn;
  void* ctx;
};
std::uint64_t clock_thunk(void* box) { return static_cast<ClockBox*>(box)->fn(static_cast<ClockBox*>(box)->ctx); }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int plan_common(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
                sarrt::Plan* p) noexcept {
  ClockBox box{clock, clock_ctx};
  const sarrt::Clock c{clock_thunk, &box};
  return static_cast<int>(
      sarrt::plan(*ws_of(ws), sarrt::Budget{max_iterations, deadline_ns}, clock != nullptr ? &c : nullptr, p));
}

void to_action(const sarrt::Plan& p, sarrt_action* out) noexcept {
  out->cell = p.action.cell;
  out->kind = static_cast<int32_t>(p.action.kind);
  out->expected_cost = p.expected_cost;
  out->iterations = p.diag.iterations;
}

}  // namespace

extern "C" {

size_t sarrt_workspace_size(void) { return sizeof(sarrt::Workspace); }
size_t sarrt_workspace_align(void) { return alignof(sarrt::Workspace); }
int32_t sarrt_max_horizon(void) { return sarrt::kMaxHorizon; }

void sarrt_default_options(sarrt_options* opt) {
  if (opt == nullptr) return;
  const sarrt::Options d = sarrt::default_options();
  opt->strategy = static_cast<int32_t>(d.strategy);
  opt->horizon = d.planner.horizon;
  opt->exploration = d.planner.exploration;
  opt->seed = d.seed;
  opt->simplified_laplace = d.simplified_laplace ? 1 : 0;
  opt->theta_integration = d.theta_integration ? 1 : 0;
}

const char* sarrt_status_name(int status) { return sarrt::status_name(static_cast<sarrt::Status>(status)); }

namespace {
int options_of(const sarrt_options* opt, sarrt::Options* o) noexcept {
  *o = sarrt::default_options();
  if (opt != nullptr) {
    if (opt->strategy < 0 || opt->strategy > 3) return SARRT_INVALID_ARGUMENT;
    if ((opt->simplified_laplace != 0 && opt->simplified_laplace != 1) ||
        (opt->theta_integration != 0 && opt->theta_integration != 1))
      return SARRT_INVALID_ARGUMENT;
    o->strategy = static_cast<sarrt::Strategy>(opt->strategy);
    o->planner.horizon = opt->horizon;
    o->planner.exploration = opt->exploration;
    o->seed = opt->seed;
    o->simplified_laplace = opt->simplified_laplace == 1;
    o->theta_integration = opt->theta_integration == 1;
  }
  return SARRT_OK;
}
}  // namespace

int sarrt_init_profile(void* mem, size_t mem_size, uint32_t profile_tag, size_t caller_workspace_size,
                       const void* pack, size_t pack_len, const sarrt_options* opt) {
  // A caller compiled with another profile (or other SARRT_MAX_* values)
  // than the library: its SARRT_WORKSPACE_SIZE or tag differs.
  if (profile_tag != sarrt::kProfileTag || caller_workspace_size != sizeof(sarrt::Workspace))
    return SARRT_LAYOUT_MISMATCH;
  if (mem == nullptr || mem_size < sizeof(sarrt::Workspace) ||
      reinterpret_cast<std::uintptr_t>(mem) % alignof(sarrt::Workspace) != 0)
    return SARRT_INVALID_ARGUMENT;
  sarrt::Options o;
  if (options_of(opt, &o) != SARRT_OK) return SARRT_INVALID_ARGUMENT;
  // The Workspace is an array of bytes: placement new (allowed: it does not
  // allocate) only begins its lifetime (no initialization, the bytes are unchanged).
  sarrt::Workspace* ws = ::new (mem) sarrt::Workspace;
  return static_cast<int>(sarrt::init(*ws, pack, pack_len, o));
}

int sarrt_memory_requirements(const void* pack, size_t pack_len, sarrt_piece_size out[SARRT_NUM_PIECES]) {
  if (out == nullptr) return SARRT_INVALID_ARGUMENT;
  sarrt::PieceSize p[sarrt::kNumPieces];
  const sarrt::Status s = sarrt::memory_requirements(pack, pack_len, p);
  if (s != sarrt::Status::kOk) return static_cast<int>(s);
  for (int k = 0; k < sarrt::kNumPieces; ++k) out[k] = sarrt_piece_size{p[k].bytes, p[k].align};
  return SARRT_OK;
}

int sarrt_memory_requirements_split(const void* pack, size_t pack_len, size_t seg0_bytes,
                                    sarrt_piece_size out[SARRT_NUM_PIECES]) {
  if (out == nullptr) return SARRT_INVALID_ARGUMENT;
  sarrt::PieceSize p[sarrt::kNumPieces];
  const sarrt::Status s = sarrt::memory_requirements_split(pack, pack_len, seg0_bytes, p);
  if (s != sarrt::Status::kOk) return static_cast<int>(s);
  for (int k = 0; k < sarrt::kNumPieces; ++k) out[k] = sarrt_piece_size{p[k].bytes, p[k].align};
  return SARRT_OK;
}

int sarrt_init_regions_profile(const sarrt_region regions[SARRT_NUM_PIECES], uint32_t profile_tag, const void* pack,
                               size_t pack_len, const sarrt_options* opt, void** ws) {
  if (profile_tag != sarrt::kProfileTag) return SARRT_LAYOUT_MISMATCH;
  if (regions == nullptr || ws == nullptr) return SARRT_INVALID_ARGUMENT;
  sarrt::Options o;
  if (options_of(opt, &o) != SARRT_OK) return SARRT_INVALID_ARGUMENT;
  sarrt::Memory m{};
  for (int k = 0; k < sarrt::kNumPieces; ++k) m.piece[k] = sarrt::Region{regions[k].base, regions[k].bytes};
  sarrt::Workspace* w = nullptr;
  const sarrt::Status s = sarrt::init_checked(m, profile_tag, pack, pack_len, o, &w);
  if (s == sarrt::Status::kOk) *ws = w;
  return static_cast<int>(s);
}

int sarrt_observe(void* ws, int32_t cell, double detected, double injured, double explored_fraction) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  return static_cast<int>(sarrt::observe(*ws_of(ws), sarrt::Observation{cell, detected, injured, explored_fraction}));
}

int sarrt_move_to(void* ws, int32_t cell) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  return static_cast<int>(sarrt::move_to(*ws_of(ws), cell));
}

int sarrt_update(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
                 sarrt_update_report* report) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  ClockBox box{clock, clock_ctx};
  const sarrt::Clock c{clock_thunk, &box};
  sarrt::UpdateReport rep{};
  const sarrt::Status s = sarrt::update(*ws_of(ws), sarrt::Budget{max_iterations, deadline_ns},
                                        clock != nullptr ? &c : nullptr, &rep);
  if (s == sarrt::Status::kOk && report != nullptr) {
    report->outcome = static_cast<int32_t>(rep.outcome);
    for (int k = 0; k < 2; ++k) {
      report->part_outcome[k] = static_cast<int32_t>(rep.part[k].outcome);
      report->factorizations[k] = rep.part[k].factorizations;
    }
    report->observations = rep.observations;
  }
  return static_cast<int>(s);
}

int sarrt_plan(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
               sarrt_action* out) {
  if (ws == nullptr || out == nullptr) return SARRT_INVALID_ARGUMENT;
  static_assert(sizeof(sarrt::Plan) < 4096, "Plan is returned on the stack");
  sarrt::Plan p;
  const int s = plan_common(ws, max_iterations, deadline_ns, clock, clock_ctx, &p);
  if (s != SARRT_OK) return s;
  to_action(p, out);
  return SARRT_OK;
}

int sarrt_plan_steps(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
                     sarrt_plan_result* out) {
  if (ws == nullptr || out == nullptr) return SARRT_INVALID_ARGUMENT;
  sarrt::Plan p;
  const int s = plan_common(ws, max_iterations, deadline_ns, clock, clock_ctx, &p);
  if (s != SARRT_OK) return s;
  to_action(p, &out->action);
  out->length = p.length;
  out->outcome = static_cast<int32_t>(p.diag.outcome);
  for (int32_t k = 0; k < SARRT_MAX_HORIZON; ++k) {
    const bool used = k < p.length;
    out->steps[k].cell = used ? p.steps[k].cell : -1;
    out->steps[k].kind = used ? static_cast<int32_t>(p.steps[k].kind) : 0;
    out->steps[k].t_start = used ? p.steps[k].t_start : 0.0;
    out->steps[k].t_end = used ? p.steps[k].t_end : 0.0;
  }
  return SARRT_OK;
}

int sarrt_is_initialized(const void* ws) { return ws != nullptr && sarrt::is_initialized(ws_ref(ws)) ? 1 : 0; }

int sarrt_verify_pack(void* ws, size_t max_bytes, uint32_t* passes) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  sarrt::ScrubReport rep{};
  const sarrt::Status s = sarrt::verify_pack(*ws_of(ws), max_bytes, &rep);
  if (passes != nullptr && s != sarrt::Status::kNotInitialized) *passes = rep.passes;
  return static_cast<int>(s);
}

int32_t sarrt_num_cells(const void* ws) { return ws == nullptr ? -1 : sarrt::num_cells(ws_ref(ws)); }

int32_t sarrt_num_parts(const void* ws) { return ws == nullptr ? 0 : sarrt::num_parts(ws_ref(ws)); }

double sarrt_belief(const void* ws, int32_t cell) {
  if (ws == nullptr) return kNaN;
  const double* mu = sarrt::belief(ws_ref(ws));
  if (mu == nullptr || cell < 0 || cell >= sarrt::num_cells(ws_ref(ws))) return kNaN;
  return mu[cell];
}

int sarrt_explored(const void* ws, int32_t cell) { return ws != nullptr && sarrt::explored(ws_ref(ws), cell) ? 1 : 0; }

double sarrt_eta_mean(const void* ws, int32_t part, int32_t cell) {
  return ws == nullptr ? kNaN : sarrt::eta_mean(ws_ref(ws), part, cell);
}

double sarrt_eta_sd(const void* ws, int32_t part, int32_t cell) {
  return ws == nullptr ? kNaN : sarrt::eta_sd(ws_ref(ws), part, cell);
}

double sarrt_log_ml(const void* ws, int32_t part) { return ws == nullptr ? kNaN : sarrt::log_ml(ws_ref(ws), part); }

double sarrt_remaining_expected(const void* ws) { return ws == nullptr ? kNaN : sarrt::remaining_expected(ws_ref(ws)); }

int32_t sarrt_uav_cell(const void* ws) { return ws == nullptr ? -1 : sarrt::uav_cell(ws_ref(ws)); }

int sarrt_theta(const void* ws, int32_t part, double out[2]) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  return static_cast<int>(sarrt::theta(ws_ref(ws), part, out));
}

int sarrt_last_outcome(const void* ws, int32_t part, int32_t* out) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  sarrt::Outcome o{};
  const sarrt::Status s = sarrt::last_outcome(ws_ref(ws), part, out != nullptr ? &o : nullptr);
  if (s == sarrt::Status::kOk) *out = static_cast<int32_t>(o);
  return static_cast<int>(s);
}

int sarrt_get_geometry(const void* ws, sarrt_geometry* out) {
  if (ws == nullptr || out == nullptr) return SARRT_INVALID_ARGUMENT;
  if (!sarrt::is_initialized(ws_ref(ws))) return SARRT_NOT_INITIALIZED;
  const sarrt::Geometry g = sarrt::geometry(ws_ref(ws));
  out->nx = g.nx;
  out->ny = g.ny;
  out->hx = g.hx;
  out->hy = g.hy;
  out->width_m = g.width_m;
  out->height_m = g.height_m;
  out->origin_x = g.origin_x;
  out->origin_y = g.origin_y;
  out->epsg = g.epsg;
  out->start_cell = g.start_cell;
  out->speed_mps = g.speed_mps;
  out->cell_area_km2 = g.cell_area_km2;
  return SARRT_OK;
}

}  // extern "C"
