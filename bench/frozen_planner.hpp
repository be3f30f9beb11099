// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// frozen_planner.hpp: a frozen copy of the planner as it was before issue 10's
// second speed pass (rt/src/mcts.cpp + planner_common.cpp at commit 917066c),
// kept in the bench only, under its own namespace and state type, so that
// bench_planner measures the planner's speed as a ratio to this reference in
// the same process (issue 10: "a frozen reference planner for plans/s").
// Do not edit: it is the yardstick. It uses only rt's public types.
#pragma once
#include <cmath>
#include <cstdint>

#include "sarrt/planner.hpp"

namespace frozen_planner {

using namespace sarrt;

/// The node and state layout of that planner (24-byte nodes).
struct Node {
  double mean_cost;
  std::uint32_t visits;
  std::int32_t first_child;
  float inv_sqrt_visits;
  std::uint16_t cell;
  std::uint8_t dir;
  std::uint8_t flags;
};

struct State {
  Node nodes[kMaxNodes];
  std::uint32_t mark[kMaxCells];
  std::int32_t queue[kMaxCells];
  std::uint8_t toward[kMaxCells];
  std::uint32_t nbord[kMaxCells];
  double bonus[kBonusTable];
  std::uint32_t epoch;
  std::uint64_t rng[4];
  Action prev[kMaxHorizon];
  std::int32_t prev_length;
  std::int32_t nodes_used;
  std::int64_t calls;
  std::int64_t total_iterations;
};

inline void reset(State& state, std::uint64_t seed) noexcept {
  std::uint64_t z = seed;
  for (std::int32_t k = 0; k < 4; ++k) {
    z += 0x9E3779B97F4A7C15ull;
    std::uint64_t x = z;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    state.rng[k] = x ^ (x >> 31);
  }
  state.epoch = 0;
  state.prev_length = 0;
  state.nodes_used = 0;
  state.calls = 0;
  state.total_iterations = 0;
}

namespace detail {

/// Direction d = (dj+1)*3 + (di+1); 4 is "stay".
inline constexpr std::int32_t kDirDx[9] = {-1, 0, 1, -1, 0, 1, -1, 0, 1};
inline constexpr std::int32_t kDirDy[9] = {-1, -1, -1, 0, 0, 0, 1, 1, 1};
inline constexpr std::uint8_t kDirJump = 255;

/// Lattice geometry and flight times (minutes). Every flight time, table or
/// not, goes through flight_ij so that the same move costs the same bits.
struct Lattice {
  std::int32_t nx, ny, n;
  double hx, hy;
  double inv_speed_min;  ///< 1 / (speed * 60): metres -> minutes
  double fl[9];          ///< flight time per direction
  std::int32_t doff[9];  ///< cell offset per direction

  double flight_ij(std::int32_t di, std::int32_t dj) const noexcept {
    const double dx = static_cast<double>(di) * hx;
    const double dy = static_cast<double>(dj) * hy;
    return std::sqrt(dx * dx + dy * dy) * inv_speed_min;
  }
  double flight(std::int32_t a, std::int32_t b) const noexcept {
    return flight_ij(b % nx - a % nx, b / nx - a / nx);
  }
  bool adjacent_or_same(std::int32_t a, std::int32_t b) const noexcept {
    const std::int32_t di = b % nx - a % nx, dj = b / nx - a / nx;
    return di >= -1 && di <= 1 && dj >= -1 && dj <= 1;
  }
};

/// Totals over the unexplored cells.
struct Totals {
  double R;             ///< sum of mu_c
  double T;             ///< sum of T_c
  std::int32_t count;   ///< number of unexplored cells
};

/// True if candidate (ratio mu/d) beats incumbent: larger mu/d, then smaller
/// d; equal: false (the earlier one stays). d > 0.
inline bool greedy_better(double mu_a, double d_a, double mu_b, double d_b) noexcept {
  const double lhs = mu_a * d_b, rhs = mu_b * d_a;
  if (lhs != rhs) return lhs > rhs;
  return d_a < d_b;
}

inline bool finite_pos(double x) noexcept { return std::isfinite(x) && x > 0.0; }

inline bool options_ok(const PlannerOptions& o) noexcept {
  return o.horizon >= 1 && o.horizon <= kMaxHorizon && o.num_jumps >= 0 &&
         o.num_jumps <= kMaxJumps && std::isfinite(o.exploration) && o.exploration >= 0.0 &&
         std::isfinite(o.rollout_random) && o.rollout_random >= 0.0 && o.rollout_random <= 1.0 &&
         o.expand_visits >= 1 && o.expand_visits <= 1000000 &&
         (o.objective == PlanObjective::kPaper || o.objective == PlanObjective::kHorizonMean) &&
         (o.jumps == JumpChoice::kLargestMu || o.jumps == JumpChoice::kBestRate);
}

inline Status validate(const PlannerInput& in, std::int32_t horizon, Lattice* lat, Totals* tot) noexcept {
  if (in.mu == nullptr || in.explore_time == nullptr || in.explored == nullptr)
    return Status::kInvalidArgument;
  if (in.nx < 1 || in.ny < 1 || in.nx > kMaxCells || in.ny > kMaxCells / in.nx)
    return Status::kInvalidArgument;
  if (!finite_pos(in.hx) || !finite_pos(in.hy) || !finite_pos(in.speed_mps))
    return Status::kInvalidArgument;
  if (horizon < 1 || horizon > kMaxHorizon) return Status::kInvalidArgument;
  const std::int32_t n = in.nx * in.ny;
  if (in.uav_cell < 0 || in.uav_cell >= n) return Status::kOutOfRange;
  if (in.origin_cell < -1 || in.origin_cell >= n) return Status::kOutOfRange;
  Totals t{0.0, 0.0, 0};
  for (std::int32_t c = 0; c < n; ++c) {
    if (!finite_pos(in.explore_time[c])) return Status::kInvalidArgument;
    if (in.explored[c]) continue;
    const double m = in.mu[c];
    if (!std::isfinite(m) || m < 0.0) return Status::kInvalidArgument;
    t.R += m;
    t.T += in.explore_time[c];
    ++t.count;
  }
  if (t.count == 0) return Status::kNoUnexplored;
  lat->nx = in.nx;
  lat->ny = in.ny;
  lat->n = n;
  lat->hx = in.hx;
  lat->hy = in.hy;
  lat->inv_speed_min = 1.0 / (in.speed_mps * 60.0);
  for (std::int32_t d = 0; d < 9; ++d) {
    lat->fl[d] = lat->flight_ij(kDirDx[d], kDirDy[d]);
    lat->doff[d] = kDirDy[d] * in.nx + kDirDx[d];
  }
  *tot = t;
  return Status::kOk;
}

inline std::int32_t greedy_target(const Lattice& lat, const PlannerInput& in, std::int32_t from,
                           const std::int32_t* skip_cells, std::int32_t nskip) noexcept {
  std::int32_t best = -1;
  double best_mu = 0.0, best_d = 1.0;
  const std::int32_t fi = from % lat.nx, fj = from / lat.nx;
  for (std::int32_t c = 0; c < lat.n; ++c) {
    if (in.explored[c]) continue;
    bool skip = false;
    for (std::int32_t k = 0; k < nskip; ++k) skip = skip || skip_cells[k] == c;
    if (skip) continue;
    const double d = lat.flight_ij(c % lat.nx - fi, c / lat.nx - fj) + in.explore_time[c];
    if (best < 0 || greedy_better(in.mu[c], d, best_mu, best_d)) {
      best = c;
      best_mu = in.mu[c];
      best_d = d;
    }
  }
  return best;
}

inline std::int32_t greedy_plan(const Lattice& lat, const PlannerInput& in, std::int32_t horizon,
                         std::int32_t* cells) noexcept {
  std::int32_t n = 0, pos = in.uav_cell;
  while (n < horizon) {
    // Cells chosen earlier in the plan count as explored (certainty equivalence).
    const std::int32_t c = greedy_target(lat, in, pos, cells, n);
    if (c < 0) break;
    cells[n++] = c;
    pos = c;
  }
  return n;
}

inline void replay(const Lattice& lat, const PlannerInput& in, const Totals& tot,
            const std::int32_t* cells, std::int32_t n, bool mean, Plan* out) noexcept {
  double R = tot.R, Trest = tot.T, cost = 0.0, t = 0.0;
  std::int32_t pos = in.uav_cell;
  for (std::int32_t k = 0; k < n; ++k) {
    const std::int32_t c = cells[k];
    bool unexplored = in.explored[c] == 0;
    for (std::int32_t q = 0; q < k && unexplored; ++q) unexplored = cells[q] != c;
    double d = lat.flight(pos, c);
    double Rn = R;
    ActionKind kind = ActionKind::kFlyThrough;
    if (unexplored) {
      d += in.explore_time[c];
      Rn = R - in.mu[c];
      Trest -= in.explore_time[c];
      kind = lat.adjacent_or_same(pos, c) ? ActionKind::kExplore : ActionKind::kJump;
    }
    cost += d * (R + Rn) * 0.5;
    out->steps[k] = PlanStep{c, kind, t, t + d};
    t += d;
    R = Rn;
    pos = c;
  }
  out->length = n;
  out->action = Action{out->steps[0].cell, out->steps[0].kind};
  out->horizon_cost = cost;
  out->cost_to_go = R * Trest * 0.5;
  out->expected_cost = cost + out->cost_to_go;
  out->search_cost = out->expected_cost;
  if (mean) out->search_cost = cost / t;
}


static_assert(kMaxNodes >= 1 + 9 + kMaxJumps, "node pool must hold the root and its children");

constexpr std::uint32_t kExploredMark = 0xFFFFFFFFu;
constexpr std::int32_t kMaxRoot = 9 + kMaxJumps;

inline std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }

/// The legal neighbour directions of a cell, by which sides it touches.
struct DirList {
  std::int32_t n;
  std::int32_t d[8];
};

/// Index into the DirList table: bit 0 west ok, 1 east ok, 2 south ok, 3 north ok.
inline std::int32_t side_mask(std::int32_t i, std::int32_t j, std::int32_t nx, std::int32_t ny) noexcept {
  return static_cast<std::int32_t>(i > 0) | (static_cast<std::int32_t>(i < nx - 1) << 1) |
         (static_cast<std::int32_t>(j > 0) << 2) | (static_cast<std::int32_t>(j < ny - 1) << 3);
}

/// One simulated plan in progress.
struct Sim {
  std::int32_t pos, pi, pj;
  double R, Trest, cost, t;
  std::int32_t unexplored;
  std::int32_t depth;
  std::int32_t cells[kMaxHorizon];
};

class Search {
 public:
  Search(const PlannerInput& in, const Lattice& lat, const Totals& tot, const PlannerOptions& o,
         State& st) noexcept
      : in_(in), lat_(lat), tot_(tot), mu_(in.mu), T_(in.explore_time), st_(st),
        nodes_(st.nodes), H_(o.horizon), c_(o.exploration),
        expand_visits_(static_cast<std::uint32_t>(o.expand_visits)),
        mean_(o.objective == PlanObjective::kHorizonMean),
        rate_jumps_(o.jumps == JumpChoice::kBestRate) {
    rand_thresh_ = static_cast<std::uint64_t>(o.rollout_random * 9007199254740992.0);
    ui_ = in.uav_cell % in.nx;
    uj_ = in.uav_cell / in.nx;
    for (std::int32_t c = 0; c < lat.n; ++c) st.mark[c] = in.explored[c] ? kExploredMark : 0u;
    st.epoch = 0;
    build_toward();
    for (std::int32_t k = 0; k < kBonusTable; ++k) st.bonus[k] = -1.0;
    for (std::int32_t m = 0; m < 16; ++m) {
      dirlists_[m].n = 0;
      for (std::int32_t d = 0; d < 9; ++d) {
        const bool ok = d != 4 && (kDirDx[d] >= 0 || (m & 1)) && (kDirDx[d] <= 0 || (m & 2)) &&
                        (kDirDy[d] >= 0 || (m & 4)) && (kDirDy[d] <= 0 || (m & 8));
        if (ok) dirlists_[m].d[dirlists_[m].n++] = d;
      }
    }
    build_neighbours();
    build_root(o.num_jumps);
    nodes_[0] = Node{0.0, 0u, -1, 0.0f, static_cast<std::uint16_t>(in.uav_cell), 4, 0};
    used_ = 1;
  }

  /// Costs one plan: forced[0..nforced) first (truncated at the first
  /// illegal move), then the tree policy, then the rollout policy.
  /// Returns the number of forced actions actually taken.
  std::int32_t iterate(const std::int32_t* forced, std::int32_t nforced, bool greedy_only) noexcept;

  std::int32_t greedy_root_cell() const noexcept { return root_cell_[greedy_root_]; }
  bool root_closed() const noexcept { return closed(nodes_[0]); }
  std::int32_t nodes_used() const noexcept { return used_; }
  const std::int32_t* best_cells() const noexcept { return best_cells_; }
  std::int32_t best_length() const noexcept { return best_len_; }
  /// Offers a plan costed outside the tree (same arithmetic: replay); kept if strictly cheaper.
  void offer(const std::int32_t* cells, std::int32_t n, double cost) noexcept {
    if (!have_cost_ || !(cost < best_cost_)) return;  // after the first iteration only
    best_cost_ = cost;
    best_len_ = n;
    for (std::int32_t k = 0; k < n; ++k) best_cells_[k] = cells[k];
  }
  bool mean() const noexcept { return mean_; }

 private:
  std::uint64_t next() noexcept {  // xoshiro256**
    std::uint64_t* s = st_.rng;
    const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }

  static constexpr std::uint8_t kClosed = 0x80;
  static bool closed(const Node& nd) noexcept { return (nd.flags & kClosed) != 0; }
  static std::int32_t num_children(const Node& nd) noexcept { return nd.flags & 0x7F; }

  void build_root(std::int32_t num_jumps) noexcept;
  void build_toward() noexcept;
  void build_neighbours() noexcept;
  bool expand(std::int32_t node, const Sim& s) noexcept;
  std::int32_t select(std::int32_t node) const noexcept;
  std::int32_t rollout_dir(const Sim& s, bool greedy_only) noexcept;

  void apply(Sim& s, std::int32_t c, double flight, std::int32_t ni, std::int32_t nj) noexcept {
    const std::uint32_t epoch = st_.epoch;
    double d = flight;
    double Rn = s.R;
    if (st_.mark[c] < epoch) {
      d += T_[c];
      Rn = s.R - mu_[c];
      s.Trest -= T_[c];
      --s.unexplored;
      st_.mark[c] = epoch;
    }
    s.cost += d * (s.R + Rn) * 0.5;
    s.t += d;
    s.R = Rn;
    s.pos = c;
    s.pi = ni;
    s.pj = nj;
    s.cells[s.depth++] = c;
  }
  void step_dir(Sim& s, std::int32_t d) noexcept {
    apply(s, s.pos + lat_.doff[d], lat_.fl[d], s.pi + kDirDx[d], s.pj + kDirDy[d]);
  }
  void step_jump(Sim& s, std::int32_t c) noexcept {
    const std::int32_t ci = c % lat_.nx, cj = c / lat_.nx;
    apply(s, c, lat_.flight_ij(ci - s.pi, cj - s.pj), ci, cj);
  }
  /// Direction from s.pos to c if c is one of its 8 neighbours, else -1.
  std::int32_t dir_to(const Sim& s, std::int32_t c) const noexcept {
    const std::int32_t di = c % lat_.nx - s.pi, dj = c / lat_.nx - s.pj;
    if (di < -1 || di > 1 || dj < -1 || dj > 1 || (di == 0 && dj == 0)) return -1;
    return (dj + 1) * 3 + (di + 1);
  }

  const PlannerInput& in_;
  const Lattice& lat_;
  const Totals& tot_;
  const double* mu_;
  const double* T_;
  State& st_;
  Node* nodes_;
  std::int32_t used_ = 0;
  std::int32_t H_;
  double c_;
  std::uint32_t expand_visits_;
  bool mean_;
  bool rate_jumps_;
  std::uint64_t rand_thresh_ = 0;
  std::int32_t ui_ = 0, uj_ = 0;

  DirList dirlists_[16] = {};
  std::int32_t nroot_ = 0;
  std::int32_t root_cell_[kMaxRoot] = {};
  std::uint8_t root_dir_[kMaxRoot] = {};
  std::int32_t greedy_root_ = 0;

  double cmin_ = 0.0, cmax_ = 0.0, inv_range_ = 0.0;
  bool have_cost_ = false;
  std::int32_t best_cells_[kMaxHorizon] = {};
  std::int32_t best_len_ = 0;
  double best_cost_ = 0.0;
};

// Rollouts that reach explored ground (no unexplored neighbour) follow a
// step toward the nearest unexplored cell instead of a random walk: 8-
// connected multi-source breadth-first search from the unexplored cells.
inline void Search::build_toward() noexcept {
  std::int32_t* q = st_.queue;
  std::uint8_t* tw = st_.toward;
  std::int32_t head = 0, tail = 0;
  for (std::int32_t c = 0; c < lat_.n; ++c) {
    tw[c] = in_.explored[c] ? 255 : 4;
    if (!in_.explored[c]) q[tail++] = c;
  }
  while (head < tail) {
    const std::int32_t u = q[head++];
    const std::int32_t ui = u % lat_.nx, uj = u / lat_.nx;
    for (std::int32_t d = 0; d < 9; ++d) {
      const std::int32_t i = ui + kDirDx[d], j = uj + kDirDy[d];
      if (d == 4 || i < 0 || i >= lat_.nx || j < 0 || j >= lat_.ny) continue;
      const std::int32_t v = u + lat_.doff[d];
      if (tw[v] != 255) continue;
      tw[v] = static_cast<std::uint8_t>(8 - d);  // from v, the opposite direction leads to u
      q[tail++] = v;
    }
  }
}

// The rollout's greedy step from c: the first neighbour, in the order of
// greedy_better over c's unexplored neighbours (stable: direction order on
// ties), that this plan has not explored yet. The order is built once per
// call (4 bits per direction in nbord), so a step is a few mark tests
// instead of 8 ratio comparisons.
inline void Search::build_neighbours() noexcept {
  for (std::int32_t c = 0; c < lat_.n; ++c) {
    const std::int32_t ci = c % lat_.nx, cj = c / lat_.nx;
    const DirList& L = dirlists_[side_mask(ci, cj, lat_.nx, lat_.ny)];
    std::int32_t ord[8];
    double om[8], od[8];
    std::int32_t m = 0;
    for (std::int32_t k = 0; k < L.n; ++k) {
      const std::int32_t d = L.d[k], v = c + lat_.doff[d];
      if (in_.explored[v]) continue;
      const double dd = lat_.fl[d] + T_[v];
      std::int32_t q = m++;
      while (q > 0 && greedy_better(mu_[v], dd, om[q - 1], od[q - 1])) {
        ord[q] = ord[q - 1], om[q] = om[q - 1], od[q] = od[q - 1];
        --q;
      }
      ord[q] = d, om[q] = mu_[v], od[q] = dd;
    }
    std::uint32_t w = 0xFFFFFFFFu;
    for (std::int32_t q = m - 1; q >= 0; --q) w = (w << 4) | static_cast<std::uint32_t>(ord[q]);
    st_.nbord[c] = w;
  }
}

inline void Search::build_root(std::int32_t num_jumps) noexcept {
  const std::int32_t u = in_.uav_cell;
  if (!in_.explored[u]) {
    root_cell_[nroot_] = u;
    root_dir_[nroot_++] = 4;
  }
  for (std::int32_t d = 0; d < 9; ++d) {
    const std::int32_t i = ui_ + kDirDx[d], j = uj_ + kDirDy[d];
    if (d == 4 || i < 0 || i >= lat_.nx || j < 0 || j >= lat_.ny) continue;
    root_cell_[nroot_] = u + lat_.doff[d];
    root_dir_[nroot_++] = static_cast<std::uint8_t>(d);
  }
  // Jumps: the num_jumps unexplored cells of largest mu (kLargestMu) or of
  // largest mu / (flight + T) (kBestRate), ties: lower index, kept sorted by
  // insertion; merged with the actions above (docs/model.md 6).
  std::int32_t top[kMaxJumps];
  double top_d[kMaxJumps];
  std::int32_t ntop = 0;
  for (std::int32_t c = 0; c < lat_.n && num_jumps > 0; ++c) {
    if (in_.explored[c]) continue;
    const double d = rate_jumps_ ? lat_.flight(u, c) + T_[c] : 1.0;
    const auto better = [&](std::int32_t k) { return greedy_better(mu_[c], d, mu_[top[k]], top_d[k]); };
    if (ntop == num_jumps && !better(ntop - 1)) continue;
    std::int32_t k = ntop < num_jumps ? ntop++ : ntop - 1;
    while (k > 0 && better(k - 1)) {
      top[k] = top[k - 1];
      top_d[k] = top_d[k - 1];
      --k;
    }
    top[k] = c;
    top_d[k] = d;
  }
  for (std::int32_t k = 0; k < ntop; ++k) {
    if (lat_.adjacent_or_same(u, top[k])) continue;
    root_cell_[nroot_] = top[k];
    root_dir_[nroot_++] = kDirJump;
  }
  // The greedy root action: best mu/d among the exploring actions; if none
  // gains anything, the action that gets nearest the global greedy target.
  std::int32_t best = -1;
  double best_mu = 0.0, best_d = 1.0;
  for (std::int32_t k = 0; k < nroot_; ++k) {
    const std::int32_t c = root_cell_[k];
    if (in_.explored[c] || !(mu_[c] > 0.0)) continue;
    const double d = lat_.flight(u, c) + T_[c];
    if (best < 0 || greedy_better(mu_[c], d, best_mu, best_d)) {
      best = k;
      best_mu = mu_[c];
      best_d = d;
    }
  }
  if (best < 0) {
    const std::int32_t target = greedy_target(lat_, in_, u, nullptr, 0);
    double best_f = 0.0;
    for (std::int32_t k = 0; k < nroot_; ++k) {
      const double f = lat_.flight(root_cell_[k], target);
      if (best < 0 || f < best_f) {
        best = k;
        best_f = f;
      }
    }
  }
  greedy_root_ = best;
}

inline bool Search::expand(std::int32_t node, const Sim& s) noexcept {
  std::int32_t cells[kMaxRoot];
  std::uint8_t dirs[kMaxRoot];
  std::int32_t k = 0;
  if (node == 0) {
    for (; k < nroot_; ++k) {
      cells[k] = root_cell_[k];
      dirs[k] = root_dir_[k];
    }
  } else {
    const DirList& L = dirlists_[side_mask(s.pi, s.pj, lat_.nx, lat_.ny)];
    for (; k < L.n; ++k) {
      cells[k] = s.pos + lat_.doff[L.d[k]];
      dirs[k] = static_cast<std::uint8_t>(L.d[k]);
    }
  }
  if (k == 0 || used_ + k > kMaxNodes) return false;
  const std::int32_t first = used_;
  used_ += k;
  for (std::int32_t q = 0; q < k; ++q)
    nodes_[first + q] = Node{0.0, 0u, -1, 0.0f, static_cast<std::uint16_t>(cells[q]), dirs[q], 0};
  nodes_[node].first_child = first;
  nodes_[node].flags = static_cast<std::uint8_t>(k);  // k <= 9 + kMaxJumps < 128
  return true;
}

inline std::int32_t Search::select(std::int32_t node) const noexcept {
  const Node& p = nodes_[node];
  const std::int32_t first = p.first_child, end = first + num_children(p);
  // exploration term c * sqrt(ln N / n) = (c sqrt(ln N)) * (1 / sqrt(n)), the latter cached per
  // node, sqrt(ln N) from the table (filled on first use in this call) below kBonusTable visits
  const std::uint32_t N = p.visits > 0 ? p.visits : 1u;
  double sl;
  if (N < static_cast<std::uint32_t>(kBonusTable)) {
    double& e = st_.bonus[N];
    if (e < 0.0) e = std::sqrt(std::log(static_cast<double>(N)));
    sl = e;
  } else {
    sl = std::sqrt(std::log(static_cast<double>(N)));
  }
  const double cs = c_ * sl;
  std::int32_t best = -1;
  double best_score = 0.0;
  for (std::int32_t q = first; q < end; ++q) {
    const Node& ch = nodes_[q];
    if (closed(ch)) continue;
    if (ch.visits == 0) return q;  // unvisited first, in action order
    const double score =
        (cmax_ - ch.mean_cost) * inv_range_ + cs * static_cast<double>(ch.inv_sqrt_visits);
    if (best < 0 || score > best_score) {
      best = q;
      best_score = score;
    }
  }
  return best;
}

inline std::int32_t Search::rollout_dir(const Sim& s, bool greedy_only) noexcept {
  const std::uint64_t r = next();
  if (greedy_only || (r >> 11) >= rand_thresh_) {
    const std::uint32_t ep = st_.epoch;
    std::uint32_t w = st_.nbord[s.pos];
    for (std::int32_t k = 0; k < 8 && (w & 0xFu) != 0xFu; ++k, w >>= 4) {  // 8 neighbours fill all 32 bits
      const std::int32_t d = static_cast<std::int32_t>(w & 0xFu);
      if (st_.mark[s.pos + lat_.doff[d]] < ep) return d;
    }
    const std::uint8_t t = st_.toward[s.pos];
    if (t < 9 && t != 4) return t;
  }
  const DirList& L = dirlists_[side_mask(s.pi, s.pj, lat_.nx, lat_.ny)];
  return L.d[((r & 0xFFFFFFFFull) * static_cast<std::uint64_t>(L.n)) >> 32];
}

inline std::int32_t Search::iterate(const std::int32_t* forced, std::int32_t nforced,
                             bool greedy_only) noexcept {
  if (st_.epoch >= kExploredMark - 1u) {  // wrap: restamp the marks
    for (std::int32_t c = 0; c < lat_.n; ++c)
      st_.mark[c] = in_.explored[c] ? kExploredMark : 0u;
    st_.epoch = 0;
  }
  ++st_.epoch;
  Sim s;
  s.pos = in_.uav_cell;
  s.pi = ui_;
  s.pj = uj_;
  s.R = tot_.R;
  s.Trest = tot_.T;
  s.cost = 0.0;
  s.t = 0.0;
  s.unexplored = tot_.count;
  s.depth = 0;
  std::int32_t path[kMaxHorizon + 1];
  std::int32_t plen = 0;
  path[plen++] = 0;
  std::int32_t node = 0;
  bool in_tree = true;
  while (s.depth < H_ && s.unexplored > 0) {
    bool is_forced = s.depth < nforced;
    if (in_tree) {
      // Leaves get children once visited expand_visits times (forced paths at once): the
      // pool then lasts expand_visits times more iterations before the tree stops growing.
      if (nodes_[node].first_child < 0 &&
          ((node != 0 && !is_forced && nodes_[node].visits < expand_visits_) || !expand(node, s)))
        in_tree = false;
    }
    if (in_tree) {
      std::int32_t ch = -1;
      if (is_forced) {
        const Node& p = nodes_[node];
        for (std::int32_t q = p.first_child; q < p.first_child + num_children(p); ++q)
          if (nodes_[q].cell == forced[s.depth]) ch = q;
        if (ch < 0 || closed(nodes_[ch])) {
          nforced = s.depth;
          is_forced = false;
          ch = -1;
        }
      }
      if (ch < 0) ch = select(node);
      if (ch >= 0) {
        const bool fresh = nodes_[ch].visits == 0;
        if (nodes_[ch].dir == kDirJump) {
          step_jump(s, nodes_[ch].cell);
        } else if (nodes_[ch].dir == 4) {
          apply(s, s.pos, 0.0, s.pi, s.pj);
        } else {
          step_dir(s, nodes_[ch].dir);
        }
        path[plen++] = ch;
        node = ch;
        if (fresh && !is_forced) in_tree = false;
        continue;
      }
      in_tree = false;
    }
    if (is_forced) {
      const std::int32_t d = dir_to(s, forced[s.depth]);
      if (d >= 0) {
        step_dir(s, d);
        continue;
      }
      nforced = s.depth;
    }
    step_dir(s, rollout_dir(s, greedy_only));
  }
  double total;
  if (mean_) {
    total = s.cost / s.t;
  } else {
    total = s.cost + s.R * s.Trest * 0.5;
  }
  bool closing = plen - 1 == s.depth;  // the last node ends the plan: nothing below it
  for (std::int32_t k = plen - 1; k >= 0; --k) {
    Node& nd = nodes_[path[k]];
    const std::uint32_t v = ++nd.visits;
    const double dv = static_cast<double>(v);
    nd.mean_cost += (total - nd.mean_cost) / dv;
    nd.inv_sqrt_visits = static_cast<float>(1.0 / std::sqrt(dv));
    if (closing && k < plen - 1) {
      const std::int32_t end = nd.first_child + num_children(nd);
      for (std::int32_t q = nd.first_child; q < end && closing; ++q) closing = closed(nodes_[q]);
    }
    if (closing) nd.flags = static_cast<std::uint8_t>(nd.flags | kClosed);
  }
  if (!have_cost_ || total < best_cost_) {
    best_cost_ = total;
    best_len_ = s.depth;
    for (std::int32_t k = 0; k < s.depth; ++k) best_cells_[k] = s.cells[k];
  }
  if (!have_cost_ || total < cmin_ || total > cmax_) {
    if (!have_cost_ || total < cmin_) cmin_ = total;
    if (!have_cost_ || total > cmax_) cmax_ = total;
    have_cost_ = true;
    inv_range_ = cmax_ > cmin_ ? 1.0 / (cmax_ - cmin_) : 0.0;
  }
  return nforced;
}

/// Writes the best plan and the diagnostics, and keeps the plan for the next
/// call's warm start.
inline void finish(const Lattice& lat, const PlannerInput& in, const Totals& tot, const Search& search,
            Outcome outcome, std::int64_t iterations, std::int64_t plans, std::int32_t warm,
            State& state, Plan* out) noexcept {
  replay(lat, in, tot, search.best_cells(), search.best_length(), search.mean(), out);
  out->diag = PlanDiagnostics{iterations, plans, search.nodes_used(), warm, outcome};
  for (std::int32_t k = 0; k < out->length; ++k)
    state.prev[k] = Action{out->steps[k].cell, out->steps[k].kind};
  state.prev_length = out->length;
  state.nodes_used = search.nodes_used();
  ++state.calls;
  state.total_iterations += iterations;
}


[[gnu::noinline]] inline Status plan_mcts(const PlannerInput& in, const PlannerOptions& options, State& state,
                 const Budget& budget, const Clock* clock, Plan* out) noexcept {
  if (out == nullptr || !options_ok(options)) return Status::kInvalidArgument;
  if (budget.max_iterations <= 0 && budget.deadline_ns == 0) return Status::kInvalidArgument;
  if (budget.deadline_ns != 0 && (clock == nullptr || clock->now_ns == nullptr))
    return Status::kInvalidArgument;
  Lattice lat;
  Totals tot;
  const Status s = validate(in, options.horizon, &lat, &tot);
  if (s != Status::kOk) return s;

  const bool timed = budget.deadline_ns != 0;
  std::uint64_t last = timed ? clock->now_ns(clock->ctx) : 0u;
  std::uint64_t pred = 0u;  // longest interval between two clock reads so far
  const bool expired = timed && last >= budget.deadline_ns;
  Search search(in, lat, tot, options, state);

  // Seed 1: the greedy plan (the answer at zero budget).
  const std::int32_t g = search.greedy_root_cell();
  search.iterate(&g, 1, true);
  std::int64_t plans = 1, iterations = 0;
  // Seed 1b (MCTSJump): the baseline greedy plan, which jumps at every step and so is not in
  // the tree; in most decisions it is cheaper than the tree's plans (docs/planner.md).
  if (options.num_jumps > 0) {
    std::int32_t gc[kMaxHorizon];
    const std::int32_t gn = greedy_plan(lat, in, options.horizon, gc);
    replay(lat, in, tot, gc, gn, options.objective == PlanObjective::kHorizonMean, out);
    search.offer(gc, gn, out->search_cost);
    ++plans;
  }
  std::int32_t warm = 0;
  Outcome outcome = Outcome::kIterationCap;
  if (expired) {  // zero budget: no further clock read, no search
    finish(lat, in, tot, search, Outcome::kDeadline, 0, plans, 0, state, out);
    return Status::kOk;
  }
  // Seed 2 (first iteration): the previous best plan shifted by one step.
  const bool have_warm = state.prev_length >= 2 && state.prev[0].cell == in.uav_cell;
  std::int32_t warm_cells[kMaxHorizon];
  for (std::int32_t k = 1; k < state.prev_length; ++k) warm_cells[k - 1] = state.prev[k].cell;

  for (;;) {
    if (search.root_closed()) {
      outcome = Outcome::kConverged;
      break;
    }
    if (budget.max_iterations > 0 && iterations >= budget.max_iterations) {
      outcome = Outcome::kIterationCap;
      break;
    }
    if (timed) {
      const std::uint64_t now = clock->now_ns(clock->ctx);
      const std::uint64_t dt = now >= last ? now - last : 0u;
      last = now;
      if (dt > pred) pred = dt;
      if (now >= budget.deadline_ns || pred > budget.deadline_ns - now) {
        outcome = Outcome::kDeadline;
        break;
      }
    }
    if (iterations == 0 && have_warm) {
      warm = search.iterate(warm_cells, state.prev_length - 1, false) > 0 ? 1 : 0;
    } else {
      search.iterate(nullptr, 0, false);
    }
    ++iterations;
    ++plans;
  }

  finish(lat, in, tot, search, outcome, iterations, plans, warm, state, out);
  return Status::kOk;
}


}  // namespace detail

using detail::plan_mcts;

}  // namespace frozen_planner
