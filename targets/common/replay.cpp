// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Mission replay (replay.hpp). Formatting is done by hand (no stdio on the
// device); doubles are logged as their IEEE bit patterns so that equality of
// logs is equality of bits.
#include "replay.hpp"

#include <cstring>

namespace sarrt_targets {
namespace {

class Buf {
 public:
  Buf& s(const char* t) noexcept {
    while (*t) c(*t++);
    return *this;
  }
  Buf& u(std::uint64_t v) noexcept {
    char t[24];
    int k = 0;
    do {
      t[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v);
    while (k) c(t[--k]);
    return *this;
  }
  Buf& i(std::int64_t v) noexcept {
    if (v < 0) {
      c('-');
      return u(static_cast<std::uint64_t>(-(v + 1)) + 1u);
    }
    return u(static_cast<std::uint64_t>(v));
  }
  Buf& x(std::uint64_t v) noexcept {
    for (int sh = 60; sh >= 0; sh -= 4) c("0123456789abcdef"[(v >> sh) & 0xFu]);
    return *this;
  }
  Buf& d(double v) noexcept {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return x(b);
  }
  void flush(ReplaySink sink, void* ctx) noexcept {
    b_[n_] = '\0';
    sink(ctx, b_);
    n_ = 0;
  }

 private:
  void c(char ch) noexcept {
    if (n_ + 1 < sizeof(b_)) b_[n_++] = ch;
  }
  char b_[512];
  std::size_t n_ = 0;
};

std::uint64_t hash_doubles(const double* v, std::int32_t n, std::uint64_t h) noexcept {
  return fnv1a64(v, static_cast<std::size_t>(n) * sizeof(double), h);
}

ReplayResult fail(Buf& b, ReplaySink sink, void* ctx, ReplayResult r, sarrt::Status st, const char* what) noexcept {
  r.status = st;
  b.s("error ").s(what).s(" ").s(sarrt::status_name(st)).s(" at step ").i(r.steps_done);
  b.flush(sink, ctx);
  return r;
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t len, std::uint64_t h) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < len; ++k) {
    h ^= p[k];
    h *= 1099511628211ull;
  }
  return h;
}

namespace {

sarrt::Options replay_options(const ReplayConfig& cfg, bool corrected) noexcept {
  sarrt::Options opt = sarrt::default_options();
  opt.seed = cfg.seed;
  opt.simplified_laplace = corrected;
  opt.theta_integration = corrected;
  return opt;
}

// The corrected replay's config: the first kCorrectedSteps steps, an update
// cap of at least kCorrectedUpdateIterations.
ReplayConfig corrected_config(const ReplayConfig& cfg) noexcept {
  ReplayConfig c = cfg;
  if (c.n_steps > kCorrectedSteps) c.n_steps = kCorrectedSteps;
  if (c.update_iterations < kCorrectedUpdateIterations) c.update_iterations = kCorrectedUpdateIterations;
  return c;
}

// The replay on a workspace that init gave (status init_st; ws used only if kOk).
ReplayResult replay_after_init(sarrt::Workspace* wsp, sarrt::Status st, const ReplayConfig& cfg, ReplaySink sink,
                               void* ctx, const ReplayHooks* hooks, bool corrected = false) noexcept {
  ReplayResult r{sarrt::Status::kOk, 0, kFnvOffset};
  Buf b;
  if (st != sarrt::Status::kOk || wsp == nullptr) return fail(b, sink, ctx, r, st, "init");
  sarrt::Workspace& ws = *wsp;
  const std::int32_t n_cells = sarrt::num_cells(ws), n_parts = sarrt::num_parts(ws);
  b.s(corrected ? "replay corrected (simplified Laplace, theta integration) cells " : "replay cells ");
  b.i(n_cells).s(" parts ").i(n_parts).s(" steps ").i(cfg.n_steps);
  b.s(" update_iters ").i(cfg.update_iterations).s(" plan_iters ").i(cfg.plan_iterations);
  b.s(" seed ").u(cfg.seed);
  b.flush(sink, ctx);

  const sarrt::Budget ub{cfg.update_iterations, 0};
  const sarrt::Budget pb{cfg.plan_iterations, 0};
  for (std::int32_t k = 0; k < cfg.n_steps; ++k) {
    const ReplayObs& o = cfg.obs[k];
    const sarrt::Observation obs{o.cell, static_cast<double>(o.detected), static_cast<double>(o.injured), 1.0};
    st = sarrt::observe(ws, obs);
    if (st != sarrt::Status::kOk) return fail(b, sink, ctx, r, st, "observe");

    sarrt::UpdateReport rep{};
    if (hooks && hooks->begin) hooks->begin(hooks->ctx, k, 0);
    st = sarrt::update(ws, ub, nullptr, &rep);
    if (hooks && hooks->end) hooks->end(hooks->ctx, k, 0);
    if (st != sarrt::Status::kOk) return fail(b, sink, ctx, r, st, "update");

    sarrt::Plan plan{};
    if (hooks && hooks->begin) hooks->begin(hooks->ctx, k, 1);
    st = sarrt::plan(ws, pb, nullptr, &plan);
    if (hooks && hooks->end) hooks->end(hooks->ctx, k, 1);
    if (st != sarrt::Status::kOk) return fail(b, sink, ctx, r, st, "plan");

    // Step hash: posterior of every part, then the decision.
    std::uint64_t h = kFnvOffset;
    double theta[sarrt::kNumParts][2] = {};
    for (std::int32_t p = 0; p < n_parts; ++p) {
      (void)sarrt::theta(ws, p, theta[p]);
      h = hash_doubles(theta[p], 2, h);
      h = hash_doubles(sarrt::eta_mean(ws, p), n_cells, h);
      h = hash_doubles(sarrt::eta_var(ws, p), n_cells, h);
    }
    h = hash_doubles(sarrt::belief(ws), n_cells, h);
    for (std::int32_t s = 0; s < plan.length; ++s) {
      const std::int32_t cell = plan.steps[s].cell;
      const auto kind = static_cast<std::int32_t>(plan.steps[s].kind);
      h = fnv1a64(&cell, sizeof cell, h);
      h = fnv1a64(&kind, sizeof kind, h);
    }
    h = hash_doubles(&plan.expected_cost, 1, h);
    r.checksum = fnv1a64(&h, sizeof h, r.checksum);
    r.steps_done = k + 1;

    b.s("step ").i(k).s(" obs ").i(o.cell).s(" ").i(o.detected).s(" ").i(o.injured);
    b.s(" upd ").i(static_cast<std::int32_t>(rep.outcome));
    for (std::int32_t p = 0; p < n_parts; ++p) {
      b.s(" p").i(p).s(" nt ").i(rep.part[p].newton_iterations).s(" eb ").i(rep.part[p].eb_steps);
      if (corrected) b.s(" sla ").i(rep.part[p].corrections).s(" ccd ").i(rep.part[p].design_points);
    }
    for (std::int32_t p = 0; p < n_parts; ++p) b.s(" theta").i(p).s(" ").d(theta[p][0]).s(" ").d(theta[p][1]);
    b.s(" post ").x(h);
    b.s(" act ").i(plan.action.cell).s(" ").i(static_cast<std::int32_t>(plan.action.kind));
    b.s(" len ").i(plan.length).s(" cost ").d(plan.expected_cost);
    b.s(" it ").i(plan.diag.iterations).s(" nodes ").i(plan.diag.nodes_used);
    b.s(" sum ").x(r.checksum);
    b.flush(sink, ctx);
  }
  b.s("checksum ").x(r.checksum).s(" steps ").i(r.steps_done);
  b.flush(sink, ctx);
  return r;
}

}  // namespace

ReplayResult replay_run(sarrt::Workspace& ws, const ReplayConfig& cfg, ReplaySink sink, void* ctx,
                        const ReplayHooks* hooks) noexcept {
  return replay_after_init(&ws, sarrt::init(ws, cfg.pack, cfg.pack_len, replay_options(cfg, false)), cfg, sink, ctx,
                           hooks);
}

ReplayResult replay_run(const sarrt::Memory& mem, const ReplayConfig& cfg, ReplaySink sink, void* ctx,
                        const ReplayHooks* hooks) noexcept {
  sarrt::Workspace* ws = nullptr;
  const sarrt::Status st = sarrt::init(mem, cfg.pack, cfg.pack_len, replay_options(cfg, false), &ws);
  return replay_after_init(ws, st, cfg, sink, ctx, hooks);
}

ReplayResult replay_run_corrected(sarrt::Workspace& ws, const ReplayConfig& cfg, ReplaySink sink,
                                  void* ctx) noexcept {
  const ReplayConfig c = corrected_config(cfg);
  return replay_after_init(&ws, sarrt::init(ws, c.pack, c.pack_len, replay_options(c, true)), c, sink, ctx, nullptr,
                           true);
}

ReplayResult replay_run_corrected(const sarrt::Memory& mem, const ReplayConfig& cfg, ReplaySink sink,
                                  void* ctx) noexcept {
  const ReplayConfig c = corrected_config(cfg);
  sarrt::Workspace* ws = nullptr;
  const sarrt::Status st = sarrt::init(mem, c.pack, c.pack_len, replay_options(c, true), &ws);
  return replay_after_init(ws, st, c, sink, ctx, nullptr, true);
}

}  // namespace sarrt_targets
