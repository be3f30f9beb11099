// The C API (sarrt.h) over rt.hpp.
#include <limits>
#include <new>

#include "sarrt/rt.hpp"
#include "sarrt/sarrt.h"

namespace {

sarrt::Workspace* ws_of(void* p) noexcept { return static_cast<sarrt::Workspace*>(p); }
const sarrt::Workspace* ws_of(const void* p) noexcept { return static_cast<const sarrt::Workspace*>(p); }

struct ClockBox {
  sarrt_clock_fn fn;
  void* ctx;
};
std::uint64_t clock_thunk(void* box) { return static_cast<ClockBox*>(box)->fn(static_cast<ClockBox*>(box)->ctx); }

}  // namespace

extern "C" {

size_t sarrt_workspace_size(void) { return sizeof(sarrt::Workspace); }
size_t sarrt_workspace_align(void) { return alignof(sarrt::Workspace); }

void sarrt_default_options(sarrt_options* opt) {
  if (opt == nullptr) return;
  const sarrt::Options d = sarrt::default_options();
  opt->strategy = static_cast<int32_t>(d.strategy);
  opt->horizon = d.planner.horizon;
  opt->exploration = d.planner.exploration;
  opt->seed = d.seed;
}

const char* sarrt_status_name(int status) { return sarrt::status_name(static_cast<sarrt::Status>(status)); }

int sarrt_init(void* mem, size_t mem_size, const void* pack, size_t pack_len, const sarrt_options* opt) {
  if (mem == nullptr || mem_size < sizeof(sarrt::Workspace) ||
      reinterpret_cast<std::uintptr_t>(mem) % alignof(sarrt::Workspace) != 0)
    return SARRT_INVALID_ARGUMENT;
  sarrt::Options o = sarrt::default_options();
  if (opt != nullptr) {
    if (opt->strategy < 0 || opt->strategy > 3) return SARRT_INVALID_ARGUMENT;
    o.strategy = static_cast<sarrt::Strategy>(opt->strategy);
    o.planner.horizon = opt->horizon;
    o.planner.exploration = opt->exploration;
    o.seed = opt->seed;
  }
  // The Workspace is trivially constructible plain data: placement new
  // only begins its lifetime (no allocation, no initialization).
  sarrt::Workspace* ws = ::new (mem) sarrt::Workspace;
  return static_cast<int>(sarrt::init(*ws, pack, pack_len, o));
}

int sarrt_observe(void* ws, int32_t cell, double detected, double injured) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  return static_cast<int>(sarrt::observe(*ws_of(ws), sarrt::Observation{cell, detected, injured, 1.0}));
}

int sarrt_move_to(void* ws, int32_t cell) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  return static_cast<int>(sarrt::move_to(*ws_of(ws), cell));
}

int sarrt_update(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  ClockBox box{clock, clock_ctx};
  const sarrt::Clock c{clock_thunk, &box};
  return static_cast<int>(sarrt::update(*ws_of(ws), sarrt::Budget{max_iterations, deadline_ns},
                                        clock != nullptr ? &c : nullptr, nullptr));
}

int sarrt_plan(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
               sarrt_action* out) {
  if (ws == nullptr || out == nullptr) return SARRT_INVALID_ARGUMENT;
  ClockBox box{clock, clock_ctx};
  const sarrt::Clock c{clock_thunk, &box};
  static_assert(sizeof(sarrt::Plan) < 4096, "Plan is returned on the stack");
  sarrt::Plan p;
  const sarrt::Status s =
      sarrt::plan(*ws_of(ws), sarrt::Budget{max_iterations, deadline_ns}, clock != nullptr ? &c : nullptr, &p);
  if (s != sarrt::Status::kOk) return static_cast<int>(s);
  out->cell = p.action.cell;
  out->kind = static_cast<int32_t>(p.action.kind);
  out->expected_cost = p.expected_cost;
  out->iterations = p.diag.iterations;
  return SARRT_OK;
}

int sarrt_verify_pack(void* ws, size_t max_bytes, uint32_t* passes) {
  if (ws == nullptr) return SARRT_INVALID_ARGUMENT;
  sarrt::ScrubReport rep{};
  const sarrt::Status s = sarrt::verify_pack(*ws_of(ws), max_bytes, &rep);
  if (passes != nullptr && s != sarrt::Status::kNotInitialized) *passes = rep.passes;
  return static_cast<int>(s);
}

int32_t sarrt_num_cells(const void* ws) {
  if (ws == nullptr || !ws_of(ws)->initialized) return -1;
  return ws_of(ws)->pack.n_cells;
}

double sarrt_belief(const void* ws, int32_t cell) {
  if (ws == nullptr || !ws_of(ws)->initialized || cell < 0 || cell >= ws_of(ws)->pack.n_cells)
    return std::numeric_limits<double>::quiet_NaN();
  return ws_of(ws)->mu[cell];
}

}  // extern "C"
