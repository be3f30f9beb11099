// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Tests of rt/ldl: factor, solves, logdet and selected inverse against Eigen
// dense references on small random SPD lattice matrices (sparse_oracle.hpp).
#include "sarrt/ldl.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "../bench/bench_ldl_frozen.hpp"
#include "alloc_guard.hpp"
#include "sparse_oracle.hpp"

namespace {

using sarrt::Status;
using namespace sarrt_test;

constexpr double kTol = 1e-10;

// The value buffer as one segment.
sarrt::LdlValues one(double* V, std::size_t count) {
  return sarrt::ldl_one_segment(V, static_cast<std::int32_t>(count));
}
sarrt::LdlValues one(std::vector<double>& V) { return one(V.data(), V.size()); }

enum class Order { kIdentity, kRandom, kAmd };

struct Case {
  int nx, ny, p;
  Order order;
  std::uint64_t seed;
  std::string name() const {
    const char* o = order == Order::kIdentity ? "id" : order == Order::kRandom ? "rand" : "amd";
    return std::to_string(nx) + "x" + std::to_string(ny) + "+" + std::to_string(p) + "/" + o +
           "/seed" + std::to_string(seed);
  }
};

std::vector<Case> all_cases() {
  std::vector<Case> cs;
  const int sizes[][2] = {{1, 1}, {2, 1}, {3, 3}, {5, 4}, {7, 6}, {9, 8}};
  std::uint64_t seed = 1;
  for (const auto& s : sizes)
    for (int p : {0, 1, 3, 6})
      for (Order o : {Order::kIdentity, Order::kRandom, Order::kAmd}) cs.push_back({s[0], s[1], p, o, seed++});
  return cs;
}

// One prepared problem: A, its symbolic factorization, the pristine V and
// the permuted dense matrix.
struct Problem {
  SymLower A;
  Symbolic S;
  std::vector<double> V0;
  Eigen::MatrixXd Pt;  // Perm' A Perm
};

Problem make_problem(const Case& c, bool dense_pattern = false) {
  LatticeSpec spec;
  spec.nx = c.nx;
  spec.ny = c.ny;
  spec.n_border = c.p;
  Problem pr;
  pr.A = random_lattice_spd(spec, c.seed);
  const int nf = c.nx * c.ny;
  std::vector<std::int32_t> perm;
  std::mt19937_64 rng(c.seed * 7919u + 3u);
  switch (c.order) {
    case Order::kIdentity: perm = identity_perm(pr.A.n); break;
    case Order::kRandom: perm = random_perm(nf, c.p, rng); break;
    case Order::kAmd: perm = amd_perm(pr.A, c.p); break;
  }
  pr.S = dense_pattern ? dense_symbolic(pr.A, perm) : symbolic_factor(pr.A, perm);
  pr.V0 = fill_values(pr.S, pr.A);
  pr.Pt = permute(to_dense(pr.A), perm);
  return pr;
}

// The oracles themselves: the lattice pattern and a valid elimination tree.
TEST(SparseOracle, LatticeHas13PointPatternAndDenseBorder) {
  LatticeSpec spec;
  spec.nx = 6;
  spec.ny = 5;
  spec.n_border = 2;
  const SymLower A = random_lattice_spd(spec, 42);
  ASSERT_EQ(A.n, 32);
  const Eigen::MatrixXd M = to_dense(A);
  int interior = 2 * 6 + 2;  // cell (2,2)
  int nnz = 0;
  for (int r = 0; r < 30; ++r) nnz += M(r, interior) != 0.0;
  EXPECT_EQ(nnz, 13);
  for (int c = 0; c < 30; ++c) EXPECT_NE(M(30, c), 0.0);
  EXPECT_GT(Eigen::LLT<Eigen::MatrixXd>(M).info() == Eigen::Success, 0);
  const Symbolic S = symbolic_factor(A, amd_perm(A, 2));
  for (int j = 0; j < S.n; ++j) {
    if (S.Lp[j] == S.Lp[j + 1]) {
      EXPECT_EQ(S.parent[j], -1);
      continue;
    }
    EXPECT_EQ(S.parent[j], S.Li[S.Lp[j]]);
    // closure: column j minus its parent lies in the parent's column
    const int pj = S.parent[j];
    for (int s = S.Lp[j] + 1; s < S.Lp[j + 1]; ++s) {
      bool found = false;
      for (int q = S.Lp[pj]; q < S.Lp[pj + 1]; ++q) found |= S.Li[q] == S.Li[s];
      EXPECT_TRUE(found);
    }
  }
  EXPECT_EQ(S.perm[30], 30);
  EXPECT_EQ(S.perm[31], 31);
}

// The exact pattern holds every non-zero of the dense Cholesky factor.
TEST(SparseOracle, SymbolicPatternCoversDenseFactor) {
  for (Order o : {Order::kIdentity, Order::kRandom, Order::kAmd}) {
    const Problem pr = make_problem({7, 5, 3, o, 11});
    const Eigen::MatrixXd Ld = Eigen::LLT<Eigen::MatrixXd>(pr.Pt).matrixL();
    const Eigen::MatrixXd mask = pattern_mask(pr.S);
    for (int j = 0; j < pr.S.n; ++j)
      for (int i = j + 1; i < pr.S.n; ++i)
        if (mask(i, j) == 0.0) EXPECT_LT(std::abs(Ld(i, j)), 1e-13) << i << "," << j;
  }
}

TEST(Ldl, FactorMatchesDenseCholesky) {
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(c.name());
    Problem pr = make_problem(c);
    std::vector<double> V = pr.V0;
    LdlScratch ws(pr.S.n);
    std::int32_t failed = 7;
    Status st;
    {
      NoAllocGuard g;
      st = sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, &failed);
    }
    ASSERT_EQ(st, Status::kOk);
    EXPECT_EQ(failed, -1);
    EXPECT_TRUE(ws.x_is_zero());
    const Eigen::MatrixXd L = dense_L(pr.S, V.data());
    const Eigen::VectorXd d = dense_D(pr.S, V.data());
    // Against Eigen's LLT: L_llt = L sqrt(D).
    const Eigen::LLT<Eigen::MatrixXd> llt(pr.Pt);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const Eigen::MatrixXd Lc = llt.matrixL();
    EXPECT_LE(rel_err(L * d.cwiseSqrt().asDiagonal(), Lc), kTol);
    EXPECT_LE(rel_err(L * d.asDiagonal() * L.transpose(), pr.Pt), kTol);
  }
}

// The supernodal kernel against the first (simplicial) kernel, kept as
// ldl_factor_reference: same D and L to rounding, on every random case, the
// dense superset pattern (one supernode) and the mid-size lattice.
TEST(Ldl, FactorMatchesReferenceKernel) {
  std::vector<Case> cs = all_cases();
  cs.push_back({20, 15, 6, Order::kAmd, 77});
  cs.push_back({20, 15, 6, Order::kRandom, 78});
  int widest = 0;
  for (const Case& c : cs) {
    for (bool dense : {false, true}) {
      SCOPED_TRACE(c.name() + (dense ? " dense" : ""));
      Problem pr = make_problem(c, dense);
      std::vector<double> V = pr.V0, R = pr.V0;
      LdlScratch ws(pr.S.n);
      ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
      ASSERT_EQ(sarrt::ldl_factor_reference(pr.S.pattern(), one(R), ws.work(), 0.0, nullptr), Status::kOk);
      EXPECT_LE(rel_err(dense_L(pr.S, V.data()), dense_L(pr.S, R.data())), kTol);
      EXPECT_LE(rel_err(dense_D(pr.S, V.data()), dense_D(pr.S, R.data())), kTol);
      EXPECT_TRUE(ws.x_is_zero());
      int w = 1;  // widest supernode (as ldl_factor finds them): the test must reach wide panels
      for (int j = 0, run = 1; j + 1 < pr.S.n; ++j) {
        const bool joins = pr.S.Lp[j + 1] > pr.S.Lp[j] && pr.S.Li[pr.S.Lp[j]] == j + 1 &&
                           pr.S.Lp[j + 1] - pr.S.Lp[j] == pr.S.Lp[j + 2] - pr.S.Lp[j + 1] + 1;
        run = joins ? run + 1 : 1;
        w = std::max(w, run);
      }
      widest = std::max(widest, w);
    }
  }
  EXPECT_GE(widest, 20);  // widths 1..3 (head only), 4, 5-7 (head + group), >= 12 (paired groups)
}

// The supernodal selected inverse against the column kernel kept as
// ldl_selinv_reference, entry by entry (relative to each entry's own size,
// so that a wrong small entry cannot hide behind the large ones), on every
// random case, the dense superset pattern (one supernode: groups of 8, 4, 2
// and 1 columns and the width halved to fit) and the mid-size lattices.
TEST(Ldl, SelectedInverseMatchesReferenceKernelEntryByEntry) {
  std::vector<Case> cs = all_cases();
  cs.push_back({20, 15, 6, Order::kAmd, 77});
  cs.push_back({20, 15, 6, Order::kRandom, 78});
  for (const Case& c : cs) {
    for (bool dense : {false, true}) {
      SCOPED_TRACE(c.name() + (dense ? " dense" : ""));
      Problem pr = make_problem(c, dense);
      std::vector<double> V = pr.V0;
      LdlScratch ws(pr.S.n);
      ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
      std::vector<double> R = V;
      sarrt::ldl_selinv(pr.S.pattern(), one(V), ws.work());
      EXPECT_TRUE(ws.x_is_zero());
      sarrt::ldl_selinv_reference(pr.S.pattern(), one(R), ws.work());
      double worst = 0.0;
      for (std::size_t t = 0; t < V.size(); ++t)
        worst = std::max(worst, std::abs(V[t] - R[t]) / std::max(std::abs(R[t]), 1e-300));
      EXPECT_LE(worst, 1e-9);
    }
  }
}

// ldl_factor and ldl_selinv against their frozen copies (bench/
// bench_ldl_frozen.hpp, the kernels before the third speed pass): the same
// floating-point operations in the same order, so the same bits, on every
// random case, the dense superset pattern and the mid-size lattices (long
// columns reached through the row -> offset map, chains of every length).
TEST(Ldl, FactorAndSelectedInverseAreTheFrozenKernelsBitForBit) {
  std::vector<Case> cs = all_cases();
  cs.push_back({20, 15, 6, Order::kAmd, 77});
  cs.push_back({20, 15, 6, Order::kRandom, 78});
  cs.push_back({30, 20, 6, Order::kAmd, 79});
  for (const Case& c : cs) {
    for (bool dense : {false, true}) {
      SCOPED_TRACE(c.name() + (dense ? " dense" : ""));
      Problem pr = make_problem(c, dense);
      std::vector<double> V = pr.V0, F = pr.V0;
      LdlScratch ws(pr.S.n);
      ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
      ASSERT_EQ(ldl_frozen::ldl_factor(pr.S.pattern(), one(F), ws.work(), 0.0, nullptr), Status::kOk);
      EXPECT_TRUE(V == F);  // operator== on doubles: bit for bit here (no NaN, no signed zeros differ)
      EXPECT_EQ(std::memcmp(V.data(), F.data(), sizeof(double) * V.size()), 0);
      sarrt::ldl_selinv(pr.S.pattern(), one(V), ws.work());
      EXPECT_TRUE(ws.x_is_zero());
      ldl_frozen::ldl_selinv(pr.S.pattern(), one(F), ws.work());
      EXPECT_EQ(std::memcmp(V.data(), F.data(), sizeof(double) * V.size()), 0);
    }
  }
}

TEST(Ldl, WorksOnClosedSupersetPattern) {
  for (Order o : {Order::kIdentity, Order::kRandom}) {
    Problem pr = make_problem({5, 4, 2, o, 5}, /*dense_pattern=*/true);
    std::vector<double> V = pr.V0;
    LdlScratch ws(pr.S.n);
    ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
    const Eigen::MatrixXd L = dense_L(pr.S, V.data());
    const Eigen::VectorXd d = dense_D(pr.S, V.data());
    EXPECT_LE(rel_err(L * d.asDiagonal() * L.transpose(), pr.Pt), kTol);
    ldl_selinv(pr.S.pattern(), one(V), ws.work());
    EXPECT_LE(rel_err(dense_on_pattern(pr.S, V.data()), pr.Pt.inverse()), kTol);
    EXPECT_TRUE(ws.x_is_zero());
  }
}

TEST(Ldl, SolvesMatchDense) {
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(c.name());
    Problem pr = make_problem(c);
    std::vector<double> V = pr.V0;
    LdlScratch ws(pr.S.n);
    ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
    const int n = pr.S.n;
    std::mt19937_64 rng(c.seed);
    std::normal_distribution<double> nd;
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) b(i) = nd(rng);
    const Eigen::MatrixXd L = dense_L(pr.S, V.data());
    const Eigen::VectorXd d = dense_D(pr.S, V.data());

    std::vector<double> y(b.data(), b.data() + n), z = y, w = y;
    {
      NoAllocGuard g;
      sarrt::ldl_lsolve(pr.S.pattern(), one(V), y.data());
      sarrt::ldl_ltsolve(pr.S.pattern(), one(V), z.data());
      sarrt::ldl_solve(pr.S.pattern(), one(V), w.data());
    }
    const Eigen::VectorXd y_ref = L.triangularView<Eigen::UnitLower>().solve(b);
    const Eigen::VectorXd z_ref = L.transpose().triangularView<Eigen::UnitUpper>().solve(b);
    const Eigen::VectorXd w_ref = pr.Pt.llt().solve(b);
    EXPECT_LE(rel_err(Eigen::Map<Eigen::VectorXd>(y.data(), n), y_ref), kTol);
    EXPECT_LE(rel_err(Eigen::Map<Eigen::VectorXd>(z.data(), n), z_ref), kTol);
    EXPECT_LE(rel_err(Eigen::Map<Eigen::VectorXd>(w.data(), n), w_ref), kTol);

    // In the original order: Pt = Perm' P Perm, so P^-1 b = Perm Pt^-1 Perm' b.
    const Eigen::MatrixXd P = to_dense(pr.A);
    const Eigen::VectorXd bo = b;  // original order right-hand side
    std::vector<double> u(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) u[k] = bo(pr.S.perm[k]);
    sarrt::ldl_solve(pr.S.pattern(), one(V), u.data());
    Eigen::VectorXd xo(n);
    for (int k = 0; k < n; ++k) xo(pr.S.perm[k]) = u[k];
    EXPECT_LE(rel_err(xo, P.llt().solve(bo)), kTol);
  }
}

TEST(Ldl, LogdetMatchesDense) {
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(c.name());
    Problem pr = make_problem(c);
    std::vector<double> V = pr.V0;
    LdlScratch ws(pr.S.n);
    ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
    double ld;
    {
      NoAllocGuard g;
      ld = sarrt::ldl_logdet(pr.S.pattern(), one(V));
    }
    const Eigen::MatrixXd P = to_dense(pr.A);
    const Eigen::LLT<Eigen::MatrixXd> llt(P);
    const double ref = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    EXPECT_LE(std::abs(ld - ref), kTol * std::max(1.0, std::abs(ref)));
  }
}

TEST(Ldl, SelectedInverseMatchesDenseInverse) {
  for (const Case& c : all_cases()) {
    SCOPED_TRACE(c.name());
    Problem pr = make_problem(c);
    std::vector<double> V = pr.V0;
    LdlScratch ws(pr.S.n);
    ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
    {
      NoAllocGuard g;
      sarrt::ldl_selinv(pr.S.pattern(), one(V), ws.work());
    }
    EXPECT_TRUE(ws.x_is_zero());
    const Eigen::MatrixXd Sinv = pr.Pt.inverse();
    const Eigen::MatrixXd mask = pattern_mask(pr.S);
    EXPECT_LE(rel_err_masked(dense_on_pattern(pr.S, V.data()), Sinv, mask), kTol);
    // Marginal variances in the original order (what the runtime reports).
    const Eigen::MatrixXd Pinv = to_dense(pr.A).inverse();
    for (int k = 0; k < pr.S.n; ++k) {
      const double ref = Pinv(pr.S.perm[k], pr.S.perm[k]);
      EXPECT_LE(std::abs(V[k] - ref), kTol * std::abs(ref));
    }
  }
}

// A mid-size case (20 x 15 lattice, 6 fixed effects, AMD): long supernode
// chains in the selected inverse, fill like the paper's lattice.
TEST(Ldl, MidSizeAmdWithBorderMatchesDense) {
  for (Order o : {Order::kAmd, Order::kRandom}) {
    Problem pr = make_problem({20, 15, 6, o, 77});
    std::vector<double> V = pr.V0;
    LdlScratch ws(pr.S.n);
    {
      NoAllocGuard g;
      ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
    }
    const Eigen::MatrixXd L = dense_L(pr.S, V.data());
    const Eigen::VectorXd d = dense_D(pr.S, V.data());
    EXPECT_LE(rel_err(L * d.asDiagonal() * L.transpose(), pr.Pt), kTol);
    const Eigen::LLT<Eigen::MatrixXd> llt(pr.Pt);
    EXPECT_LE(std::abs(sarrt::ldl_logdet(pr.S.pattern(), one(V)) -
                       2.0 * llt.matrixLLT().diagonal().array().log().sum()),
              kTol * std::abs(sarrt::ldl_logdet(pr.S.pattern(), one(V))));
    {
      NoAllocGuard g;
      sarrt::ldl_selinv(pr.S.pattern(), one(V), ws.work());
    }
    EXPECT_LE(rel_err_masked(dense_on_pattern(pr.S, V.data()), pr.Pt.inverse(), pattern_mask(pr.S)), kTol);
    EXPECT_TRUE(ws.x_is_zero());
  }
}

TEST(Ldl, FactorIsRepeatableWithSameWork) {
  Problem pr = make_problem({6, 5, 3, Order::kAmd, 3});
  LdlScratch ws(pr.S.n);
  std::vector<double> V1 = pr.V0, V2 = pr.V0;
  ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V1), ws.work(), 0.0, nullptr), Status::kOk);
  for (auto& v : ws.iw) v = 12345;  // garbage integer work is fine
  ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V2), ws.work(), 0.0, nullptr), Status::kOk);
  EXPECT_EQ(V1, V2);  // bit for bit
}

// The value buffer split into two segments at column split_col (ldl.hpp
// LdlValues): every routine gives bit-identical results to one segment.
struct Split {
  std::vector<double> a, b;
  sarrt::LdlValues v;
  Split(const std::vector<double>& V, const Symbolic& S, int split_col) {
    const std::size_t cut = static_cast<std::size_t>(S.n + S.Lp[static_cast<std::size_t>(split_col)]);
    a.assign(V.begin(), V.begin() + static_cast<std::ptrdiff_t>(cut));
    b.assign(V.begin() + static_cast<std::ptrdiff_t>(cut), V.end());
    b.push_back(0.0);  // never empty, so that seg[1] is non-null
    v = {{a.data(), b.data()}, static_cast<std::int32_t>(cut)};
  }
  std::vector<double> joined() const {
    std::vector<double> V = a;
    V.insert(V.end(), b.begin(), b.end() - 1);
    return V;
  }
};

TEST(Ldl, SplitValueBufferIsBitIdentical) {
  std::vector<Case> cs = {{20, 15, 6, Order::kAmd, 77}, {9, 8, 3, Order::kRandom, 5}, {7, 6, 0, Order::kIdentity, 2},
                          {1, 1, 1, Order::kAmd, 4}};
  int splits = 0;
  for (const Case& c : cs) {
    SCOPED_TRACE(c.name());
    Problem pr = make_problem(c);
    const int n = pr.S.n;
    LdlScratch ws(n);
    std::vector<double> V = pr.V0;
    ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, nullptr), Status::kOk);
    const double ld = sarrt::ldl_logdet(pr.S.pattern(), one(V));
    std::vector<double> b0(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) b0[static_cast<std::size_t>(i)] = std::sin(1.0 + i);
    std::vector<double> bs = b0, bl = b0, bt = b0;
    sarrt::ldl_solve(pr.S.pattern(), one(V), bs.data());
    sarrt::ldl_lsolve(pr.S.pattern(), one(V), bl.data());
    sarrt::ldl_ltsolve(pr.S.pattern(), one(V), bt.data());
    const std::vector<double> F = V;
    sarrt::ldl_selinv(pr.S.pattern(), one(V), ws.work());
    const std::vector<double> Sinv = V;
    for (int split_col : {0, 1, n / 3, n / 2, n - 1, n}) {
      if (split_col < 0 || split_col > n) continue;
      SCOPED_TRACE("split at column " + std::to_string(split_col));
      Split sp(pr.V0, pr.S, split_col);
      {
        NoAllocGuard g;
        ASSERT_EQ(sarrt::ldl_factor(pr.S.pattern(), sp.v, ws.work(), 0.0, nullptr), Status::kOk);
      }
      EXPECT_TRUE(sp.joined() == F);  // operator== on doubles: bit for bit here (no NaN)
      EXPECT_EQ(sarrt::ldl_logdet(pr.S.pattern(), sp.v), ld);
      std::vector<double> cs_ = b0, cl = b0, ct = b0;
      sarrt::ldl_solve(pr.S.pattern(), sp.v, cs_.data());
      sarrt::ldl_lsolve(pr.S.pattern(), sp.v, cl.data());
      sarrt::ldl_ltsolve(pr.S.pattern(), sp.v, ct.data());
      EXPECT_TRUE(cs_ == bs);
      EXPECT_TRUE(cl == bl);
      EXPECT_TRUE(ct == bt);
      sarrt::ldl_selinv(pr.S.pattern(), sp.v, ws.work());
      EXPECT_TRUE(sp.joined() == Sinv);
      EXPECT_TRUE(ws.x_is_zero());
      // ldl_slot sees the same slots.
      const std::vector<double> J = sp.joined();
      for (int q = 0; q < n + pr.S.nnz_l(); ++q) ASSERT_EQ(sarrt::ldl_slot(sp.v, q), J[static_cast<std::size_t>(q)]);
      ++splits;
    }
  }
  EXPECT_GE(splits, 20);
}

// A cut inside a column, outside [n, n + nnz], or a missing segment: rejected, nothing written.
TEST(Ldl, RejectsBadSplit) {
  Problem pr = make_problem({5, 4, 2, Order::kAmd, 3});
  const int n = pr.S.n;
  LdlScratch ws(n);
  int col = 0;
  while (col < n && pr.S.Lp[col + 1] - pr.S.Lp[col] < 2) ++col;
  ASSERT_LT(col, n);
  const std::int32_t inside = n + pr.S.Lp[col] + 1;
  const std::int32_t total = n + pr.S.nnz_l();
  for (std::int32_t cut : {inside, n - 1, total + 1}) {
    std::vector<double> a = pr.V0, b = pr.V0;
    const sarrt::LdlValues v{{a.data(), b.data()}, cut};
    EXPECT_EQ(sarrt::ldl_factor(pr.S.pattern(), v, ws.work(), 0.0, nullptr), Status::kInvalidArgument) << cut;
    EXPECT_TRUE(a == pr.V0 && b == pr.V0);
  }
  std::vector<double> a = pr.V0;
  const sarrt::LdlValues v{{a.data(), nullptr}, n + pr.S.Lp[col]};
  EXPECT_EQ(sarrt::ldl_factor(pr.S.pattern(), v, ws.work(), 0.0, nullptr), Status::kInvalidArgument);
  const sarrt::LdlValues w{{nullptr, a.data()}, n};
  EXPECT_EQ(sarrt::ldl_factor(pr.S.pattern(), w, ws.work(), 0.0, nullptr), Status::kInvalidArgument);
}

TEST(Ldl, EmptyMatrix) {
  const std::int32_t Lp[1] = {0};
  const sarrt::LdlPattern pat{0, Lp, nullptr, nullptr};
  std::int32_t failed = 3;
  const sarrt::LdlValues none{{nullptr, nullptr}, 0};
  EXPECT_EQ(sarrt::ldl_factor(pat, none, {nullptr, nullptr}, 0.0, &failed), Status::kOk);
  EXPECT_EQ(failed, -1);
  EXPECT_EQ(sarrt::ldl_logdet(pat, none), 0.0);
}

TEST(Ldl, RejectsNullArguments) {
  const std::int32_t Lp[2] = {0, 0};
  const std::int32_t parent[1] = {-1};
  const sarrt::LdlPattern pat{1, Lp, nullptr, parent};
  double V[1] = {2.0};
  double x[1] = {0.0};
  std::int32_t iw[3];
  EXPECT_EQ(sarrt::ldl_factor(pat, one(nullptr, 1), {x, iw}, 0.0, nullptr), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::ldl_factor(pat, one(V, 1), {nullptr, iw}, 0.0, nullptr), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::ldl_factor(pat, one(V, 1), {x, nullptr}, 0.0, nullptr), Status::kInvalidArgument);
  const sarrt::LdlPattern neg{-1, Lp, nullptr, parent};
  EXPECT_EQ(sarrt::ldl_factor(neg, one(V, 1), {x, iw}, 0.0, nullptr), Status::kInvalidArgument);
  EXPECT_EQ(sarrt::ldl_factor(pat, one(V, 1), {x, iw}, 0.0, nullptr), Status::kOk);
  EXPECT_EQ(V[0], 2.0);
}

// A 3x3 tridiagonal [[a,1,0],[1,b,1],[0,1,c]]: identity order, pattern of L
// is the sub-diagonal.
struct Tri {
  std::int32_t Lp[4] = {0, 1, 2, 2};
  std::uint16_t Li[2] = {1, 2};
  std::int32_t parent[3] = {1, 2, -1};
  double V[5];
  double x[3] = {0, 0, 0};
  std::int32_t iw[9];
  Tri(double a, double b, double c) : V{a, b, c, 1.0, 1.0} {}
  sarrt::LdlPattern pat() const { return {3, Lp, Li, parent}; }
  sarrt::LdlWork work() { return {x, iw}; }
};

TEST(Ldl, RejectsZeroPivot) {
  {
    Tri t(0.0, 2.0, 2.0);
    std::int32_t failed = -5;
    EXPECT_EQ(sarrt::ldl_factor(t.pat(), one(t.V, 5), t.work(), 0.0, &failed), Status::kNotPositiveDefinite);
    EXPECT_EQ(failed, 0);
  }
  {
    // d0 = 1, d1 = 1 - 1 = 0: the zero pivot arises in elimination.
    Tri t(1.0, 1.0, 2.0);
    std::int32_t failed = -5;
    EXPECT_EQ(sarrt::ldl_factor(t.pat(), one(t.V, 5), t.work(), 0.0, &failed), Status::kNotPositiveDefinite);
    EXPECT_EQ(failed, 1);
    EXPECT_EQ(t.x[0] + t.x[1] + t.x[2], 0.0);
  }
  {
    // d2 = 2 - 1/(2 - 1/2) = 1.333..: passes min_pivot 1, fails min_pivot 1.5.
    Tri ok(2.0, 2.0, 2.0), bad(2.0, 2.0, 2.0);
    EXPECT_EQ(sarrt::ldl_factor(ok.pat(), one(ok.V, 5), ok.work(), 1.0, nullptr), Status::kOk);
    std::int32_t failed = -5;
    EXPECT_EQ(sarrt::ldl_factor(bad.pat(), one(bad.V, 5), bad.work(), 1.5, &failed), Status::kNotPositiveDefinite);
    EXPECT_EQ(failed, 1);  // d1 = 1.5 is not > 1.5
  }
}

// Shifting an SPD matrix makes it indefinite; the failed column must be the
// first pivot k whose leading (k+1) x (k+1) block of Perm' P Perm is not PD.
TEST(Ldl, DetectsNonPositiveDefiniteWithFailedColumn) {
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    Problem pr = make_problem({6, 5, seed % 2 ? 3 : 0, seed % 3 ? Order::kAmd : Order::kRandom, seed});
    const int n = pr.S.n;
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(pr.Pt).eigenvalues();
    // Shift between the 2nd and 3rd smallest eigenvalues: two negative ones.
    const double shift = 0.5 * (ev(1) + ev(2));
    std::vector<double> V = pr.V0;
    for (int k = 0; k < n; ++k) V[k] -= shift;
    Eigen::MatrixXd Ps = pr.Pt - shift * Eigen::MatrixXd::Identity(n, n);
    int expect = -1;
    for (int k = 0; k < n && expect < 0; ++k) {
      if (Eigen::LLT<Eigen::MatrixXd>(Ps.topLeftCorner(k + 1, k + 1)).info() != Eigen::Success) expect = k;
    }
    ASSERT_GE(expect, 0);
    // Skip the (measure-zero) case of a leading minor within rounding of 0.
    const double dk = Ps.topLeftCorner(expect + 1, expect + 1).determinant();
    if (std::abs(dk) < 1e-8) continue;
    LdlScratch ws(n);
    std::int32_t failed = -5;
    Status st;
    {
      NoAllocGuard g;
      st = sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, &failed);
    }
    EXPECT_EQ(st, Status::kNotPositiveDefinite);
    EXPECT_EQ(failed, expect) << "seed " << seed;
    EXPECT_TRUE(ws.x_is_zero());
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

// A NaN entry (i, j), i > j in pivot order, reaches pivot i first.
TEST(Ldl, RejectsNaNInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Problem pr = make_problem({5, 5, 2, Order::kAmd, 9});
  const int n = pr.S.n;
  int tried = 0;
  for (int q = 0; q < pr.A.nnz(); q += 7) {
    for (double bad : {nan, inf}) {
      std::vector<double> V = pr.V0;
      const int slot = pr.S.slot[q];
      V[slot] = bad;
      int expect;
      if (slot < n) {
        expect = slot;
      } else {
        expect = pr.S.Li[slot - n];
      }
      LdlScratch ws(n);
      std::int32_t failed = -5;
      EXPECT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, &failed),
                Status::kNotPositiveDefinite);
      EXPECT_EQ(failed, expect) << "entry " << q;
      EXPECT_TRUE(ws.x_is_zero());
      ++tried;
    }
  }
  EXPECT_GT(tried, 20);
  // NaN in a fill slot (should be 0) is caught too.
  for (int s = 0; s < pr.S.nnz_l(); s += 11) {
    std::vector<double> V = pr.V0;
    V[n + s] = nan;
    LdlScratch ws(n);
    std::int32_t failed = -5;
    EXPECT_EQ(sarrt::ldl_factor(pr.S.pattern(), one(V), ws.work(), 0.0, &failed),
              Status::kNotPositiveDefinite);
    EXPECT_EQ(failed, pr.S.Li[s]);
  }
}

TEST(Ldl, DiagonalMatrix) {
  const std::int32_t Lp[4] = {0, 0, 0, 0};
  const std::int32_t parent[3] = {-1, -1, -1};
  const sarrt::LdlPattern pat{3, Lp, nullptr, parent};
  double V[3] = {2.0, 4.0, 0.5};
  double x[3] = {0, 0, 0};
  std::int32_t iw[9];
  ASSERT_EQ(sarrt::ldl_factor(pat, one(V, 3), {x, iw}, 0.0, nullptr), Status::kOk);
  EXPECT_DOUBLE_EQ(sarrt::ldl_logdet(pat, one(V, 3)), std::log(4.0));
  double b[3] = {1.0, 1.0, 1.0};
  sarrt::ldl_solve(pat, one(V, 3), b);
  EXPECT_DOUBLE_EQ(b[0], 0.5);
  EXPECT_DOUBLE_EQ(b[1], 0.25);
  EXPECT_DOUBLE_EQ(b[2], 2.0);
  sarrt::ldl_selinv(pat, one(V, 3), {x, iw});
  EXPECT_DOUBLE_EQ(V[1], 0.25);
}

}  // namespace
