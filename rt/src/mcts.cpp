// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// mcts.cpp: MCTS and MCTSJump (docs/model.md 6) on a caller-owned node pool.
//
// Certainty equivalence makes planning deterministic, so the search keeps the
// best complete plan it has costed and returns it; the tree (UCT with mean
// backups) decides which plans to cost. Costs enter UCT min-max normalized
// over the plans costed in this call, q = (c_max - mean) / (c_max - c_min)
// in [0, 1]: invariant to the scale of mu and of the explore times, so one
// exploration constant serves every scenario (bench_planner sweeps it).
// A subtree in which every plan has been costed is closed and skipped; when
// the root closes the returned plan is the exact optimum (kConverged).
#include <cmath>
#include <cstddef>
#include <cstring>
#include <type_traits>

#include "cost_to_go_internal.hpp"
#include "planner_internal.hpp"
#include "sarrt/planner.hpp"

namespace sarrt {

using namespace planner_detail;

namespace {

static_assert(kMaxNodes >= 1 + 9 + kMaxJumps, "node pool must hold the root and its children");

constexpr std::uint32_t kExploredMark = 0xFFFFFFFFu;
constexpr std::int32_t kMaxRoot = 9 + kMaxJumps;
static_assert(kMaxRoot < 64, "PlannerNode::flags holds the child count in 6 bits");
constexpr std::int32_t kRootSlots = 32;  ///< leaves of the root's tournament (select_root)
static_assert(kMaxRoot <= kRootSlots, "the root's tournament holds every root child");
// c sqrt(ln N) for the UCT bonus, from a per-call table filled in index order
// as far as the largest index used: exact for N < kBonusExact; above, N is
// rounded down to 5 significant bits (N's bucket [m, m + 2^(e-4)) with
// m = (16..31) << (e-4)), so the bonus is off by at most 0.5 % and no log
// runs per visit.
constexpr std::int32_t kBonusExact = 512;
static_assert(kBonusExact + 16 * 23 <= kBonusTable, "bonus table holds the exact part and the buckets");

/// Jump candidates of the nodes below the root (deep_jumps > 0).
constexpr std::int32_t kMaxCandidates = 32;

/// Children scores a depth's cache holds (select_inner): a cell's 8 neighbours.
constexpr std::uint32_t kCachedChildren = 8;

constexpr std::uint32_t kNoChild = 0xFFFFFFFFu;

/// select_inner's cache for the node last selected from at one depth: its
/// children's scores at bonus k, valid while the node's visit count stays
/// below `hi` (the same bonus bucket; a change of the cost range empties
/// every depth's cache). Only child `dirty` (the one chosen last) changed
/// since; `ru` is the choice among the others (kNoChild: none).
struct DepthCache {
  const PlannerNode* node;  ///< null: empty
  PlannerNode* first;       ///< its first child
  std::uint32_t hi;
  std::uint32_t n;          ///< its number of children
  std::uint32_t dirty;
  std::uint32_t ru;
  double k;
  double sc[kCachedChildren];
};

/// The first q != skip in [0, n) of the largest sc[q] (strictly larger wins), as
/// select's scan picks; kNoChild if every other scores -inf or NaN.
inline std::uint32_t best_except(const double* sc, std::uint32_t n, std::uint32_t skip) noexcept {
  std::uint32_t best = kNoChild;
  double best_score = -HUGE_VAL;
  for (std::uint32_t q = 0; q < n; ++q)
    if (q != skip && sc[q] > best_score) {
      best = q;
      best_score = sc[q];
    }
  return best;
}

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

/// Keeps the cap best cells by greedy_better on (mu, d) in cells/ds[0..n),
/// sorted best first (stable: an equal newcomer goes after): offers cell c.
inline void keep_best(const double* mu, std::int32_t c, double d, std::int32_t* cells, double* ds,
                      std::int32_t& n, std::int32_t cap) noexcept {
  const auto better = [&](std::int32_t k) { return greedy_better(mu[c], d, mu[cells[k]], ds[k]); };
  if (n == cap && !better(n - 1)) return;
  std::int32_t k = n < cap ? n++ : n - 1;
  while (k > 0 && better(k - 1)) {
    cells[k] = cells[k - 1];
    ds[k] = ds[k - 1];
    --k;
  }
  cells[k] = c;
  ds[k] = d;
}

/// One simulated plan in progress; its cells go to *cp++ (Search::cells_).
/// Small and passed by value, so the hot loops keep it in registers.
struct Walk {
  std::int32_t* cp;
  std::intptr_t pos;
  std::int32_t unexplored;
  double R, Trest, cost, t;
};

class Search {
 public:
  Search(const PlannerInput& in, const Lattice& lat, const Totals& tot, const PlannerOptions& o,
         PlannerState& st) noexcept
      : in_(in), lat_(lat), tot_(tot), mu_(in.mu), T_(in.explore_time), st_(st),
        nodes_(st.nodes), H_(o.horizon), c_(o.exploration),
        expand_visits_(static_cast<std::uint32_t>(o.expand_visits)),
        objective_(o.objective),
        rate_jumps_(o.jumps == JumpChoice::kBestRate), greedy_order_(o.child_order == ChildOrder::kGreedy),
        deep_jumps_(o.deep_jumps) {
    // rollout_random on 16 bits: a step is random when its 16-bit draw is below it
    rand_thresh_ = static_cast<std::uint32_t>(o.rollout_random * 65536.0);
    ui_ = in.uav_cell % in.nx;
    uj_ = in.uav_cell / in.nx;
    for (std::int32_t c = 0; c < lat.n; ++c) st.mark[c] = in.explored[c] ? kExploredMark : 0u;
    st.epoch = 0;
    build_toward();
    for (std::int32_t c = 0; c < lat.n; ++c) {
      const std::int32_t m = side_mask(c % lat.nx, c / lat.nx, lat.nx, lat.ny);
      st.toward[c] = static_cast<std::uint8_t>((st.toward[c] & 0x0Fu) | static_cast<std::uint32_t>(m << 4));
    }
    for (std::int32_t m = 0; m < 16; ++m) {
      dirlists_[m].n = 0;
      for (std::int32_t d = 0; d < 9; ++d) {
        const bool ok = d != 4 && (kDirDx[d] >= 0 || (m & 1)) && (kDirDx[d] <= 0 || (m & 2)) &&
                        (kDirDy[d] >= 0 || (m & 4)) && (kDirDy[d] <= 0 || (m & 8));
        if (ok) dirlists_[m].d[dirlists_[m].n++] = d;
      }
    }
    for (std::int32_t d = 0; d < 9; ++d) {
      off1_[d + 1] = lat.doff[d];
      fl1_[d + 1] = lat.fl[d];
    }
    build_neighbours();
    build_root(o.num_jumps);
    if (deep_jumps_ > 0) build_candidates();
    nodes_[0] = PlannerNode{0.0, 0u, -1, 0.0f, static_cast<std::uint16_t>(in.uav_cell), 4, 0};
    used_ = 1;
  }

  /// Costs one plan: forced[0..nforced) first (truncated at the first
  /// illegal move), then the tree policy, then the rollout policy.
  /// Returns the number of forced actions actually taken.
  std::int32_t iterate(const std::int32_t* forced, std::int32_t nforced, bool greedy_only) noexcept {
    // fewer unexplored cells than actions: a plan can run out of cells to explore
    return tot_.count < H_ ? iterate_t<true>(forced, nforced, greedy_only)
                           : iterate_t<false>(forced, nforced, greedy_only);
  }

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
  PlanObjective objective() const noexcept { return objective_; }
  const std::int32_t* root_cells() const noexcept { return root_cell_; }
  std::int32_t num_root() const noexcept { return nroot_; }
  /// Replaces the best plan (the root rollout's choice, cost_to_go.cpp).
  void force(const std::int32_t* cells, std::int32_t n) noexcept {
    best_len_ = n;
    for (std::int32_t k = 0; k < n; ++k) best_cells_[k] = cells[k];
  }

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

  std::int32_t sides(std::int32_t c) const noexcept { return st_.toward[c] >> 4; }

  static constexpr std::uint8_t kClosed = 0x80;
  static constexpr std::uint8_t kAllVisited = 0x40;  // every child visited at least once
  static bool closed(const PlannerNode& nd) noexcept { return (nd.flags & kClosed) != 0; }
  /// A child's UCT score, ranked as k / sqrt(n) - mean (select).
  static double uct_score(double k, const PlannerNode& c) noexcept {
    return k * static_cast<double>(c.inv_sqrt_visits) - c.mean_cost;
  }
  static std::int32_t num_children(const PlannerNode& nd) noexcept { return nd.flags & 0x3F; }

  void build_root(std::int32_t num_jumps) noexcept;
  void build_toward() noexcept;
  void build_neighbours() noexcept;
  void build_candidates() noexcept;
  std::int32_t deep_jump_targets(std::int32_t pos, std::int32_t* out) const noexcept;
  void greedy_sort(std::int32_t* cells, std::uint8_t* dirs, std::int32_t k, std::int32_t from) const noexcept;
  bool expand(std::int32_t node, std::int32_t pos) noexcept;
  [[gnu::always_inline]] PlannerNode* select(PlannerNode* p) noexcept;
  [[gnu::always_inline]] PlannerNode* select_inner(PlannerNode* p, std::int32_t depth, bool& fresh) noexcept;
  [[gnu::always_inline]] PlannerNode* select_root(double k) noexcept;
  [[gnu::noinline, gnu::cold]] void fill_bonus(std::uint32_t idx) noexcept;
  /// The bonus-table entry of visit count N (0 stands for 1): N below kBonusExact, else
  /// kBonusExact + (e - 9) 16 + (m - 16), e = floor(log2 N) (9..31), m = N >> (e - 4) (16..31).
  /// For N < 2^24 that is the top 9 bits of float(N) after the sign (exponent and 4 mantissa
  /// bits: exact, the conversion does not round), less a constant.
  static std::uint32_t bonus_index(std::uint32_t N) noexcept {
    if (N < static_cast<std::uint32_t>(kBonusExact)) return N;
    if (N < (1u << 24)) {
      const float f = static_cast<float>(N);
      std::uint32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      return (bits >> 19) - (127u * 16u - 16u - static_cast<std::uint32_t>(kBonusExact - 9 * 16 - 16));
    }
    const std::uint32_t e = static_cast<std::uint32_t>(31 - __builtin_clz(N));
    return 16u * e + (N >> (e - 4u)) + static_cast<std::uint32_t>(kBonusExact - 9 * 16 - 16);
  }
  template <bool kCountCells, bool kDraws>
  [[gnu::always_inline]] Walk rollout(Walk w, bool greedy_only) noexcept;
  /// iterate(); kCountCells: stop a plan when no unexplored cell is left (tot_.count < H_).
  template <bool kCountCells>
  std::int32_t iterate_t(const std::int32_t* forced, std::int32_t nforced, bool greedy_only) noexcept;

  // The step arithmetic (docs/model.md 6), in one place: w moves into cell c,
  // d minutes (flight, plus T_c if it explores c), leaving Rn expected
  // targets unfound.
  static void finish(Walk& w, std::intptr_t c, double d, double Rn) noexcept {
    w.cost += d * (w.R + Rn) * 0.5;
    w.t += d;
    w.R = Rn;
    w.pos = c;
    *w.cp++ = static_cast<std::int32_t>(c);
  }
  /// Into cell c, `flight` minutes away, which this plan has not explored: explores it.
  void step_fresh(Walk& w, std::intptr_t c, double flight, std::uint32_t ep) noexcept {
    const double d = flight + T_[c];
    const double Rn = w.R - mu_[c];
    w.Trest -= T_[c];
    --w.unexplored;
    st_.mark[c] = ep;
    finish(w, c, d, Rn);
  }
  /// Into cell c, `flight` minutes away: explores it unless this plan (or the search) has.
  void step_into(Walk& w, std::intptr_t c, double flight, std::uint32_t ep) noexcept {
    if (st_.mark[c] < ep) {
      step_fresh(w, c, flight, ep);
    } else {
      finish(w, c, flight, w.R);
    }
  }
  void step_dir(Walk& w, std::int32_t d, std::uint32_t ep) noexcept {
    step_into(w, w.pos + lat_.doff[d], lat_.fl[d], ep);
  }
  /// The action of child node c (its cell: a neighbour, the UAV's own cell (fl[4] = 0), or a jump).
  /// The root's children are nodes 1..nroot_ (the root is expanded first), their jump flights in root_jump_fl_.
  void take(Walk& w, const PlannerNode& c, std::uint32_t ep) noexcept {
    const std::int32_t cell = c.cell, pos = static_cast<std::int32_t>(w.pos);
    double fl;
    if (c.dir != kDirJump) {
      fl = lat_.fl[c.dir];
    } else if (&c - nodes_ <= nroot_) {
      fl = root_jump_fl_[&c - nodes_ - 1];
    } else {
      fl = lat_.flight_ij(cell % lat_.nx - pos % lat_.nx, cell / lat_.nx - pos / lat_.nx);
    }
    step_into(w, cell, fl, ep);
  }
  /// take() for a child of a node below the root; kJumps: it may be a jump (deep_jumps > 0).
  template <bool kJumps>
  void take_inner(Walk& w, const PlannerNode& c, std::uint32_t ep) noexcept {
    const std::int32_t cell = c.cell;
    double fl;
    if (!kJumps || c.dir != kDirJump) {
      fl = fl1_[c.dir + 1];
    } else {
      const std::int32_t pos = static_cast<std::int32_t>(w.pos);
      fl = lat_.flight_ij(cell % lat_.nx - pos % lat_.nx, cell / lat_.nx - pos / lat_.nx);
    }
    step_into(w, cell, fl, ep);
  }
  std::int32_t depth(const Walk& w) const noexcept { return static_cast<std::int32_t>(w.cp - cells_); }
  /// Direction from pos to c if c is one of its 8 neighbours, else -1.
  std::int32_t dir_to(std::intptr_t from, std::int32_t c) const noexcept {
    const std::int32_t pos = static_cast<std::int32_t>(from);
    const std::int32_t di = c % lat_.nx - pos % lat_.nx, dj = c / lat_.nx - pos / lat_.nx;
    if (di < -1 || di > 1 || dj < -1 || dj > 1 || (di == 0 && dj == 0)) return -1;
    return (dj + 1) * 3 + (di + 1);
  }

  const PlannerInput& in_;
  const Lattice& lat_;
  const Totals& tot_;
  const double* mu_;
  const double* T_;
  PlannerState& st_;
  PlannerNode* nodes_;
  std::int32_t used_ = 0;
  std::int32_t H_;
  double c_;
  std::uint32_t expand_visits_;
  PlanObjective objective_;
  bool rate_jumps_;
  bool greedy_order_;
  std::int32_t deep_jumps_;
  std::uint32_t rand_thresh_ = 0;
  std::uint64_t rbits_ = 0;  ///< rollout draws: 16 random bits at a time, four per xoshiro draw
  std::int32_t rleft_ = 0;
  std::int32_t ncand_ = 0;
  std::int32_t cand_[kMaxCandidates] = {};
  std::int32_t ui_ = 0, uj_ = 0;

  DirList dirlists_[16] = {};
  std::intptr_t off1_[10] = {};  ///< cell offset of direction e - 1 (e = 1..9, as in nbord)
  double fl1_[10] = {};          ///< flight time of direction e - 1
  std::int32_t nroot_ = 0;
  std::int32_t root_cell_[kMaxRoot] = {};
  std::uint8_t root_dir_[kMaxRoot] = {};
  double root_jump_fl_[kMaxRoot] = {};  ///< flight from the UAV to root child node q + 1
  std::int32_t greedy_root_ = 0;

  double cmin_ = 0.0, cmax_ = 0.0, range_ = 0.0;
  double krange_ = 1.0;  ///< range_ > 0 ? range_ : 1
  DepthCache dcache_[kMaxHorizon] = {};  ///< per depth below the root (select_inner)
  std::uint32_t bonus_filled_ = 0;  ///< st_.bonus[0, bonus_filled_) hold this call's values
  double root_sc_[kRootSlots + 1] = {};      ///< cached scores of the root's children (select_root)
  std::uint8_t root_win_[2 * kRootSlots] = {};  ///< tournament: winner per match, leaves at root_leaves_ + q
  std::int32_t root_leaves_ = 1;
  double root_k_ = 0.0;  ///< the k the scores were computed with
  bool root_valid_ = false;
  const PlannerNode* root_dirty_ = nullptr;  ///< the root child updated since, null: none
  bool have_cost_ = false;
  std::int32_t best_cells_[kMaxHorizon] = {};
  std::int32_t cells_[kMaxHorizon] = {};  ///< the plan being costed
  std::int32_t best_len_ = 0;
  double best_cost_ = 0.0;
};

// Rollouts that reach explored ground (no unexplored neighbour) follow a
// step toward the nearest unexplored cell instead of a random walk: 8-
// connected multi-source breadth-first search from the unexplored cells.
// toward[c]: low 4 bits that direction (4: c is unexplored, 15: none), high
// 4 bits c's side mask (which neighbours exist), filled by the constructor.
void Search::build_toward() noexcept {
  std::int32_t* q = st_.queue;
  std::uint8_t* tw = st_.toward;
  std::int32_t head = 0, tail = 0;
  for (std::int32_t c = 0; c < lat_.n; ++c) {
    tw[c] = in_.explored[c] ? 15 : 4;
    if (!in_.explored[c]) q[tail++] = c;
  }
  while (head < tail) {
    const std::int32_t u = q[head++];
    const std::int32_t ui = u % lat_.nx, uj = u / lat_.nx;
    for (std::int32_t d = 0; d < 9; ++d) {
      const std::int32_t i = ui + kDirDx[d], j = uj + kDirDy[d];
      if (d == 4 || i < 0 || i >= lat_.nx || j < 0 || j >= lat_.ny) continue;
      const std::int32_t v = u + lat_.doff[d];
      if (tw[v] != 15) continue;
      tw[v] = static_cast<std::uint8_t>(8 - d);  // from v, the opposite direction leads to u
      q[tail++] = v;
    }
  }
}

// The rollout's greedy step from c: the first neighbour, in the order of
// greedy_better over c's unexplored neighbours (stable: direction order on
// ties), that this plan has not explored yet. The order is built once per
// call (nbord: direction + 1 in 4 bits each, best first, 0 ends), so a step
// is a few mark tests instead of 8 ratio comparisons.
void Search::build_neighbours() noexcept {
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
    std::uint32_t w = 0;  // the 7 best (the 8th, the worst, is left to the fallback)
    for (std::int32_t q = (m < 7 ? m : 7) - 1; q >= 0; --q) w = (w << 4) | static_cast<std::uint32_t>(ord[q] + 1);
    st_.nbord[c] = w;
  }
}

void Search::build_root(std::int32_t num_jumps) noexcept {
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
    keep_best(mu_, c, rate_jumps_ ? lat_.flight(u, c) + T_[c] : 1.0, top, top_d, ntop, num_jumps);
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

// Jump candidates for the nodes below the root (deep_jumps > 0): the
// kMaxCandidates unexplored cells of largest mu / (flight from the UAV + T)
// (greedy's ranking from where the UAV is; ties: lower index). A node's jumps
// are the deep_jumps candidates of best rate from the node's cell that its
// plan has not explored and that are not its neighbours.
void Search::build_candidates() noexcept {
  double cd[kMaxCandidates];
  ncand_ = 0;
  for (std::int32_t c = 0; c < lat_.n; ++c) {
    if (in_.explored[c] || !(mu_[c] > 0.0)) continue;
    keep_best(mu_, c, lat_.flight(in_.uav_cell, c) + T_[c], cand_, cd, ncand_, kMaxCandidates);
  }
}

std::int32_t Search::deep_jump_targets(std::int32_t pos, std::int32_t* out) const noexcept {
  double od[kMaxJumps];
  std::int32_t n = 0;
  const std::uint32_t ep = st_.epoch;
  for (std::int32_t q = 0; q < ncand_; ++q) {
    const std::int32_t c = cand_[q];
    if (st_.mark[c] >= ep || lat_.adjacent_or_same(pos, c)) continue;
    keep_best(mu_, c, lat_.flight(pos, c) + T_[c], out, od, n, deep_jumps_);
  }
  return n;
}

// Greedy child order (ChildOrder::kGreedy): children the plan would explore
// first, by greedy_better on mu / (flight + T) from `from` (stable), then the
// fly-throughs in their order. Unvisited children are tried in this order.
void Search::greedy_sort(std::int32_t* cells, std::uint8_t* dirs, std::int32_t k,
                         std::int32_t from) const noexcept {
  const std::uint32_t ep = st_.epoch;
  double km[kMaxRoot], kd[kMaxRoot];
  bool ke[kMaxRoot];
  for (std::int32_t q = 0; q < k; ++q) {
    const std::int32_t c = cells[q];
    ke[q] = st_.mark[c] < ep;
    km[q] = mu_[c];
    kd[q] = lat_.flight(from, c) + T_[c];
  }
  for (std::int32_t q = 1; q < k; ++q) {  // insertion sort: at most 8 + kMaxJumps entries
    const std::int32_t c = cells[q];
    const std::uint8_t dr = dirs[q];
    const double m = km[q], d = kd[q];
    const bool e = ke[q];
    std::int32_t r = q;
    while (r > 0 && e && (!ke[r - 1] || greedy_better(m, d, km[r - 1], kd[r - 1]))) {
      cells[r] = cells[r - 1], dirs[r] = dirs[r - 1], km[r] = km[r - 1], kd[r] = kd[r - 1], ke[r] = ke[r - 1];
      --r;
    }
    cells[r] = c, dirs[r] = dr, km[r] = m, kd[r] = d, ke[r] = e;
  }
}

bool Search::expand(std::int32_t node, std::int32_t pos) noexcept {
  std::int32_t cells[kMaxRoot];
  std::uint8_t dirs[kMaxRoot];
  std::int32_t k = 0;
  if (node == 0) {
    for (; k < nroot_; ++k) {
      cells[k] = root_cell_[k];
      dirs[k] = root_dir_[k];
    }
  } else {
    const DirList& L = dirlists_[sides(pos)];
    for (; k < L.n; ++k) {
      cells[k] = pos + lat_.doff[L.d[k]];
      dirs[k] = static_cast<std::uint8_t>(L.d[k]);
    }
    if (deep_jumps_ > 0) {
      std::int32_t jt[kMaxJumps];
      const std::int32_t nj = deep_jump_targets(pos, jt);
      for (std::int32_t q = 0; q < nj; ++q) {
        cells[k] = jt[q];
        dirs[k++] = kDirJump;
      }
    }
  }
  if (k == 0 || used_ + k > kMaxNodes) return false;
  if (greedy_order_) greedy_sort(cells, dirs, k, pos);
  const std::int32_t first = used_;
  used_ += k;
  for (std::int32_t q = 0; q < k; ++q)
    nodes_[first + q] = PlannerNode{0.0, 0u, -1, 0.0f, static_cast<std::uint16_t>(cells[q]), dirs[q], 0};
  if (node == 0)  // what take() would compute from the UAV's cell
    for (std::int32_t q = 0; q < k; ++q) root_jump_fl_[q] = lat_.flight(pos, cells[q]);
  nodes_[node].first_child = first;
  nodes_[node].flags = static_cast<std::uint8_t>(k);  // k <= 9 + kMaxJumps < 64
  return true;
}


inline PlannerNode* Search::select(PlannerNode* node) noexcept {
  const PlannerNode& p = *node;
  const std::int32_t first = p.first_child;
  const std::uint32_t idx = bonus_index(p.visits);  // 0 visits (a fresh forced node, the first root) count as 1
  if (idx >= bonus_filled_) fill_bonus(idx);
  // score q = (c_max - mean) / (c_max - c_min) + c sqrt(ln N) / sqrt(n), ranked as
  // q * (c_max - c_min) - c_max = k / sqrt(n) - mean; closed children have mean +inf.
  const double k = st_.bonus[idx] * krange_;  // bonus: c sqrt(ln N)
  PlannerNode* ch = nodes_ + first;
  PlannerNode* const stop = ch + num_children(p);
  if ((p.flags & kAllVisited) == 0) {
    for (; ch != stop; ++ch)
      if (ch->visits == 0) return ch;  // unvisited first, in child order
    node->flags = static_cast<std::uint8_t>(p.flags | kAllVisited);
    ch = nodes_ + first;
  }
  if (node == nodes_) return select_root(k);
  // The first child of the largest score (strictly larger wins), four per pass.
  PlannerNode* best = nullptr;
  double best_score = -HUGE_VAL;
  const auto offer = [&](PlannerNode* c, double v) noexcept {
    if (v > best_score) {
      best = c;
      best_score = v;
    }
  };
  const auto score = [k](const PlannerNode& c) noexcept { return uct_score(k, c); };
  for (std::ptrdiff_t r = (stop - ch) & 3; r > 0; --r, ++ch) offer(ch, score(*ch));
  for (; ch != stop; ch += 4) {
    const double s0 = score(ch[0]), s1 = score(ch[1]), s2 = score(ch[2]), s3 = score(ch[3]);
    offer(ch, s0);
    offer(ch + 1, s1);
    offer(ch + 2, s2);
    offer(ch + 3, s3);
  }
  return best;
}

// select() for a node below the root (the same choice, fewer steps): the
// first unvisited child in child order, else the first child of the largest
// score (strictly larger wins), four per pass; null if every child scores
// -inf (closed) or NaN. fresh: the child returned has no visit yet. The bonus
// entry is read only once every child has a visit (the table's values do not
// depend on when they are filled). Eight children (a cell off the lattice's
// edges) go in one pass.
inline PlannerNode* Search::select_inner(PlannerNode* node, std::int32_t depth, bool& fresh) noexcept {
  const PlannerNode& p = *node;
  DepthCache& dc = dcache_[depth];
  if (dc.node == node && p.visits < dc.hi) {  // (filled only once every child has a visit)
    // The same k as when dc was filled: only child j (chosen then) has another
    // score. The scan's choice is the first child of the largest score over j
    // and r, the choice among the others, whose scores did not change.
    PlannerNode* const first = dc.first;
    const std::uint32_t j = dc.dirty, r = dc.ru;
    const double sj = uct_score(dc.k, first[j]);
    dc.sc[j] = sj;
    if (r == kNoChild) return sj > -HUGE_VAL ? first + j : nullptr;
    const double sr = dc.sc[r];
    if (sj > sr || (sj == sr && j < r)) return first + j;
    dc.dirty = r;
    dc.ru = best_except(dc.sc, dc.n, r);
    return first + r;
  }
  PlannerNode* ch = nodes_ + p.first_child;
  const std::uint32_t n = static_cast<std::uint32_t>(num_children(p));
  if ((p.flags & kAllVisited) == 0) {
    for (std::uint32_t q = 0; q < n; ++q)
      if (ch[q].visits == 0) {
        fresh = true;
        return ch + q;
      }
    node->flags = static_cast<std::uint8_t>(p.flags | kAllVisited);
  }
  PlannerNode* best = nullptr;
  double best_score = -HUGE_VAL;
  const auto offer = [&](PlannerNode* c, double v) noexcept {
    if (v > best_score) {
      best = c;
      best_score = v;
    }
  };
  const std::uint32_t N = p.visits;
  const std::uint32_t idx = bonus_index(N);
  if (idx >= bonus_filled_) fill_bonus(idx);
  const double k = st_.bonus[idx] * krange_;
  const auto score = [k](const PlannerNode& c) noexcept { return uct_score(k, c); };
  if (n <= kCachedChildren && N >= static_cast<std::uint32_t>(kBonusExact)) {
    // a bonus bucket: k stays for the counts up to the bucket's end (bonus_index)
    const std::uint32_t sh = static_cast<std::uint32_t>(31 - __builtin_clz(N)) - 4u;
    dc.node = node;
    dc.first = ch;
    dc.n = n;
    dc.hi = N >= (31u << 27) ? 0xFFFFFFFFu : ((N >> sh) + 1u) << sh;
    dc.k = k;
    for (std::uint32_t q = 0; q < n; ++q) {
      const double v = score(ch[q]);
      dc.sc[q] = v;
      offer(ch + q, v);
    }
    if (best != nullptr) {
      dc.dirty = static_cast<std::uint32_t>(best - ch);
      dc.ru = best_except(dc.sc, n, dc.dirty);
    } else {
      dc.node = nullptr;
    }
    return best;
  }
  if (n == 8) {
    const double s0 = score(ch[0]), s1 = score(ch[1]), s2 = score(ch[2]), s3 = score(ch[3]);
    const double s4 = score(ch[4]), s5 = score(ch[5]), s6 = score(ch[6]), s7 = score(ch[7]);
    offer(ch, s0);
    offer(ch + 1, s1);
    offer(ch + 2, s2);
    offer(ch + 3, s3);
    offer(ch + 4, s4);
    offer(ch + 5, s5);
    offer(ch + 6, s6);
    offer(ch + 7, s7);
    return best;
  }
  PlannerNode* const stop = ch + n;
  for (std::uint32_t r = n & 3u; r > 0; --r, ++ch) offer(ch, score(*ch));
  for (; ch != stop; ch += 4) {
    const double s0 = score(ch[0]), s1 = score(ch[1]), s2 = score(ch[2]), s3 = score(ch[3]);
    offer(ch, s0);
    offer(ch + 1, s1);
    offer(ch + 2, s2);
    offer(ch + 3, s3);
  }
  return best;
}

void Search::fill_bonus(std::uint32_t idx) noexcept {
  for (std::uint32_t q = bonus_filled_; q <= idx; ++q) {
    // the count entry q stands for: q itself (entry 0: 1), or bucket q's lowest count m << (e - 4)
    std::uint32_t base = q > 0 ? q : 1u;
    if (q >= static_cast<std::uint32_t>(kBonusExact)) {
      const std::uint32_t r = q - static_cast<std::uint32_t>(kBonusExact - 9 * 16 - 16);  // 16 e + m
      const std::uint32_t e = r / 16u - 1u, m = r % 16u + 16u;
      base = m << (e - 4u);
    }
    st_.bonus[q] = c_ * std::sqrt(std::log(static_cast<double>(base)));
  }
  bonus_filled_ = idx + 1;
}

// The root's children's scores, cached: k changes only when the root's visit
// count enters the next bonus bucket (every visit below kBonusExact) or the cost
// range changes, and between two root selections only the root child on the
// last path changed; so most selections rescore that one child (the same
// expression as in select: the same bits) and replay its matches in a
// tournament over the children. A match between the winners a (earlier
// children) and b (later ones) goes to b only if its score is strictly
// larger, which is what the scan in select does, so the winner is the same
// child. Slot kRootSlots holds -inf: "no child" (and children of score -inf
// or NaN, which the scan never takes).
inline PlannerNode* Search::select_root(double k) noexcept {
  const std::int32_t first = nodes_[0].first_child, n = num_children(nodes_[0]);
  const PlannerNode* const ch = nodes_ + first;
  const auto leaf = [&](std::int32_t q) noexcept {
    const double v = uct_score(k, ch[q]);
    root_sc_[q] = v;
    root_win_[root_leaves_ + q] = static_cast<std::uint8_t>(v > -HUGE_VAL ? q : kRootSlots);
  };
  const auto match = [&](std::size_t i) noexcept {
    const std::uint8_t a = root_win_[2 * i], b = root_win_[2 * i + 1];
    root_win_[i] = root_sc_[b] > root_sc_[a] ? b : a;
  };
  if (!(k == root_k_) || !root_valid_) {
    root_leaves_ = 1;
    while (root_leaves_ < n) root_leaves_ *= 2;
    root_sc_[kRootSlots] = -HUGE_VAL;
    for (std::int32_t q = 0; q < root_leaves_; ++q) root_win_[root_leaves_ + q] = kRootSlots;
    for (std::int32_t q = 0; q < n; ++q) leaf(q);
    for (std::size_t i = static_cast<std::size_t>(root_leaves_) - 1; i >= 1; --i) match(i);
    root_k_ = k;
    root_valid_ = true;
  } else if (root_dirty_ != nullptr) {
    const std::int32_t q = static_cast<std::int32_t>(root_dirty_ - ch);
    leaf(q);
    for (std::size_t i = static_cast<std::size_t>(root_leaves_ + q) >> 1; i >= 1; i >>= 1) match(i);
  }
  root_dirty_ = nullptr;
  const std::int32_t w = root_win_[1];  // the final (the only leaf if one child)
  return w < kRootSlots ? nodes_ + first + w : nullptr;
}

// The rollout policy from s to the horizon: per step one 16-bit draw (when
// rollout_random > 0); below rand_thresh_ a uniform neighbour, else the first
// neighbour in nbord order that the plan has not explored, else the step
// toward the nearest unexplored cell, else a uniform neighbour (a fresh draw).
// Its state lives in locals for the whole rollout. kCountCells: stop when no
// unexplored cell is left (only possible when fewer than H_ are unexplored).
// kDraws: rand_thresh_ > 0.
template <bool kCountCells, bool kDraws>
inline Walk Search::rollout(Walk w, bool greedy_only) noexcept {
  std::int32_t* const cend = cells_ + H_;
  if (w.cp >= cend || (kCountCells && w.unexplored <= 0)) return w;
  const std::uint32_t ep = st_.epoch, thresh = rand_thresh_;
  const std::uint32_t gthresh = greedy_only ? 0u : thresh;  // r >= gthresh: try the greedy step
  std::uint64_t rbits = rbits_;
  std::int32_t rleft = rleft_;
  const auto draw = [&]() noexcept {  // 16 random bits, four per xoshiro draw
    if (--rleft < 0) {
      rbits = next();
      rleft = 3;
    }
    const std::uint32_t r = static_cast<std::uint32_t>(rbits & 0xFFFFu);
    rbits >>= 16;
    return r;
  };
  do {
    const std::uint32_t r = kDraws ? draw() : 0xFFFFFFFFu;
    std::int32_t d = -1;
    if (r >= gthresh) {
      std::uint32_t nb = st_.nbord[w.pos];
      if (nb != 0) {
        std::uint32_t e;
        std::intptr_t c;
        for (;;) {  // at most 7 entries (direction + 1), then 0
          e = nb & 0xFu;
          c = w.pos + off1_[e];
          if (st_.mark[c] < ep) break;
          nb >>= 4;
          if (nb == 0) break;
        }
        if (nb != 0) {  // the greedy step: c unexplored in this plan
          step_fresh(w, c, fl1_[e], ep);
          continue;
        }
      }
      const std::uint32_t tw = st_.toward[w.pos] & 0x0Fu;
      if (tw < 9 && tw != 4) d = static_cast<std::int32_t>(tw);
    }
    if (d < 0) {
      const DirList& L = dirlists_[st_.toward[w.pos] >> 4];
      // uniform neighbour: r is uniform below thresh here; else a fresh draw
      const std::uint32_t u = r < thresh ? (r * 65536u) / thresh : draw();
      d = L.d[(u * static_cast<std::uint32_t>(L.n)) >> 16];
    }
    step_into(w, w.pos + off1_[d + 1], fl1_[d + 1], ep);
  } while (w.cp < cend && (!kCountCells || w.unexplored > 0));
  rbits_ = rbits;
  rleft_ = rleft;
  return w;
}

template <bool kCountCells>
std::int32_t Search::iterate_t(const std::int32_t* forced, std::int32_t nforced,
                               bool greedy_only) noexcept {
  if (st_.epoch >= kExploredMark - 1u) {  // wrap: restamp the marks
    for (std::int32_t c = 0; c < lat_.n; ++c)
      st_.mark[c] = in_.explored[c] ? kExploredMark : 0u;
    st_.epoch = 0;
  }
  const std::uint32_t ep = ++st_.epoch;
  Walk w{cells_, in_.uav_cell, tot_.count, tot_.R, tot_.T, 0.0, 0.0};
  std::int32_t* const cend = cells_ + H_;
  PlannerNode* path[kMaxHorizon + 1];
  std::int32_t plen = 0;
  path[plen++] = nodes_;
  PlannerNode* node = nodes_;
  // Tree policy, with the forced actions first (seed iterations) or without
  // (every other iteration: the same steps, fewer tests); then the rollout.
  // The root (expanded whatever its visits), then the nodes below it.
  if (nforced == 0 && w.cp < cend && (!kCountCells || w.unexplored > 0) &&
      (nodes_[0].first_child >= 0 || expand(0, static_cast<std::int32_t>(w.pos)))) {
    PlannerNode* ch = select(nodes_);
    if (ch != nullptr) {
      bool fresh = ch->visits == 0;
      take(w, *ch, ep);
      path[plen++] = ch;
      node = ch;
      // kJumps: deep_jumps > 0 (jump children below the root)
      const auto descend = [&](auto jumps) noexcept {
        while (!fresh && w.cp < cend && (!kCountCells || w.unexplored > 0)) {
          const PlannerNode& nd = *node;
          if (nd.first_child < 0 &&
              (nd.visits < expand_visits_ ||
               !expand(static_cast<std::int32_t>(node - nodes_), static_cast<std::int32_t>(w.pos))))
            break;
          ch = select_inner(node, plen - 1, fresh);
          if (ch == nullptr) break;
          take_inner<decltype(jumps)::value>(w, *ch, ep);
          path[plen++] = ch;
          node = ch;
        }
      };
      if (deep_jumps_ > 0) {
        descend(std::true_type{});
      } else {
        descend(std::false_type{});
      }
    }
  }
  bool in_tree = true;
  if (nforced > 0)  // forced steps change children behind select_inner's caches
    for (DepthCache& dc : dcache_) dc.node = nullptr;
  while (nforced > 0 && w.cp < cend && (!kCountCells || w.unexplored > 0) && (in_tree || depth(w) < nforced)) {
    const std::int32_t dep = depth(w);
    bool is_forced = dep < nforced;
    if (in_tree) {
      // Leaves get children once visited expand_visits times (forced paths at once): the
      // pool then lasts expand_visits times more iterations before the tree stops growing.
      if (node->first_child < 0 &&
          ((node != nodes_ && !is_forced && node->visits < expand_visits_) ||
           !expand(static_cast<std::int32_t>(node - nodes_), static_cast<std::int32_t>(w.pos))))
        in_tree = false;
    }
    if (in_tree) {
      PlannerNode* ch = nullptr;
      if (is_forced) {
        const PlannerNode& p = *node;
        for (std::int32_t q = p.first_child; q < p.first_child + num_children(p); ++q)
          if (nodes_[q].cell == forced[dep]) ch = nodes_ + q;
        if (ch == nullptr || closed(*ch)) {
          nforced = dep;
          is_forced = false;
          ch = nullptr;
        }
      }
      if (ch == nullptr) ch = select(node);
      if (ch != nullptr) {
        const bool fresh = ch->visits == 0;
        take(w, *ch, ep);
        path[plen++] = ch;
        node = ch;
        if (fresh && !is_forced) in_tree = false;
        continue;
      }
      in_tree = false;
    }
    if (is_forced) {
      const std::int32_t d = dir_to(w.pos, forced[dep]);
      if (d >= 0) {
        step_dir(w, d, ep);
        continue;
      }
      nforced = dep;
    }
    break;  // out of the tree, nothing forced left: the rollout takes over
  }
  w = rand_thresh_ > 0 ? rollout<kCountCells, true>(w, greedy_only) : rollout<kCountCells, false>(w, greedy_only);
  const std::int32_t len = depth(w);
  double total;
  if (objective_ == PlanObjective::kHorizonMean) {
    total = w.cost / w.t;
  } else if (objective_ == PlanObjective::kRate) {
    total = (w.R - tot_.R) / w.t;  // minus the expected targets found per minute
  } else {
    total = w.cost + w.R * w.Trest * 0.5;
  }
  bool closing = plen - 1 == len;  // the last node ends the plan: nothing below it
  const auto backup = [total](PlannerNode& nd) noexcept {
    const std::uint32_t v = ++nd.visits;
    const double dv = static_cast<double>(v);
    nd.mean_cost += (total - nd.mean_cost) / dv;
    nd.inv_sqrt_visits = static_cast<float>(1.0 / std::sqrt(dv));
  };
  // Closing goes from the last node up while every child of the node is
  // closed; once false it stays false (usually it is false from the start).
  std::int32_t k = plen - 1;
  for (; closing && k >= 0; --k) {
    PlannerNode& nd = *path[k];
    backup(nd);
    if (k < plen - 1) {
      const std::int32_t end = nd.first_child + num_children(nd);
      for (std::int32_t q = nd.first_child; q < end && closing; ++q) closing = closed(nodes_[q]);
    }
    if (closing) {
      nd.flags = static_cast<std::uint8_t>(nd.flags | kClosed);
      nd.mean_cost = HUGE_VAL;  // never selected again (select ranks k / sqrt(n) - mean)
    }
  }
  for (PlannerNode* const* q = path + (k + 1); q != path;) backup(**--q);  // the rest: path[k..0] (k = -1 when the root closed)
  if (plen > 1) {  // the root child on this path changed: one dirty score, two invalidate the cache
    if (root_dirty_ != nullptr && root_dirty_ != path[1]) root_valid_ = false;
    root_dirty_ = path[1];
  }
  if (!have_cost_ || total < best_cost_) {
    best_cost_ = total;
    best_len_ = len;
    for (std::int32_t q = 0; q < len; ++q) best_cells_[q] = cells_[q];
  }
  if (!have_cost_ || total < cmin_ || total > cmax_) {
    if (!have_cost_ || total < cmin_) cmin_ = total;
    if (!have_cost_ || total > cmax_) cmax_ = total;
    have_cost_ = true;
    range_ = cmax_ - cmin_;
    krange_ = range_ > 0.0 ? range_ : 1.0;
    for (DepthCache& dc : dcache_) dc.node = nullptr;  // k changes with krange_
  }
  return nforced;
}

/// Writes the best plan and the diagnostics, and keeps the plan for the next
/// call's warm start.
void finish(const Lattice& lat, const PlannerInput& in, const Totals& tot, const Search& search,
            Outcome outcome, std::int64_t iterations, std::int64_t plans, std::int32_t warm,
            PlannerState& state, Plan* out) noexcept {
  replay(lat, in, tot, search.best_cells(), search.best_length(), search.objective(), out);
  out->diag = PlanDiagnostics{iterations, plans, search.nodes_used(), warm, outcome};
  for (std::int32_t k = 0; k < out->length; ++k)
    state.prev[k] = Action{out->steps[k].cell, out->steps[k].kind};
  state.prev_length = out->length;
  state.nodes_used = search.nodes_used();
  ++state.calls;
  state.total_iterations += iterations;
}

}  // namespace

Status plan_mcts(const PlannerInput& in, const PlannerOptions& options, PlannerState& state,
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
    replay(lat, in, tot, gc, gn, options.objective, out);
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

  if (options.root_rollout > 0) {  // cost_to_go.cpp: the plan that finds greedy's L-step amount soonest
    std::int32_t cells[kMaxHorizon], nc = 0;
    // state.toward is scratch here: the search is done and the next call rebuilds it
    const std::int32_t n = root_rollout(lat, in, options.root_rollout, options.root_amount, tot.R, options.horizon,
                                        search.best_cells(), search.best_length(), search.root_cells(),
                                        search.num_root(), state.toward, cells, &nc);
    if (n > 0) search.force(cells, n);
    plans += nc;
  }
  finish(lat, in, tot, search, outcome, iterations, plans, warm, state, out);
  return Status::kOk;
}

}  // namespace sarrt
