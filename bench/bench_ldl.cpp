// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bench_ldl: rt's numeric LDL' and selected inverse against CHOLMOD's numeric
// refactorization, on the same matrix and the same ordering.
//
// Matrix (DESIGN budgets: README.md "Speed"): the paper's lattice (4000 x 2700 m, 50 x 33
// cells, hx = 80, hy = 81.8 m; also 100 x 66), P = Q(theta) + diag(W) on the
// field block (docs/model.md 3, rho = 400 m, sigma = 1; W > 0 at 30 % random
// cells) plus a dense border of 6 fixed effects (intercept + 5 covariates,
// P_fb = W X, P_bb = X'W X + I), fixed effects last. Ordering: AMD (or
// METIS nested dissection, "nd") of the field block through CHOLMOD, fixed
// effects last, given to CHOLMOD (CHOLMOD_GIVEN, no postorder) so both
// factor exactly the same permuted matrix. Our pattern is read from CHOLMOD's
// simplicial LDL' factor (diagonal first in each column). The setup checks
// that log det and L D L' agree with CHOLMOD's to 1e-10 (relative).
//
// Run: build/<dir>/bench/bench_ldl [--small] [--benchmark_filter=...]
// Prints the medians of 15 repetitions and, at the end, the ratios
// ours/CHOLMOD, selinv/factor and ours/frozen (bench_ldl_frozen.hpp: the
// kernels at the start of the third kernel pass; the setup checks that
// ours give the same bits).
#include <benchmark/benchmark.h>
#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_ldl_frozen.hpp"
#include "icount.hpp"
#include "sarrt/ldl.hpp"

namespace {

[[noreturn]] void die(const char* what) {
  std::fprintf(stderr, "bench_ldl: %s\n", what);
  std::exit(1);
}

// Lower triangle of P (original order: cells then fixed effects), CSC.
struct Csc {
  int n = 0;
  std::vector<int> p, i;
  std::vector<double> x;
};

Csc make_matrix(int nx, int ny, int n_fixed, std::uint64_t seed) {
  const double W = 4000.0, H = 2700.0;
  const double hx = W / nx, hy = H / ny, a = hx * hy;
  const double rho = 400.0, sigma = 1.0;
  const double kappa = std::sqrt(8.0) / rho;
  const double tau = 1.0 / (sigma * kappa * std::sqrt(4.0 * M_PI));
  const int N = nx * ny, n = N + n_fixed;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> nd;

  // K = kappa^2 I + L (5-point, free boundary), dense rows as maps.
  auto kidx = [&](int i, int j) { return j * nx + i; };
  std::vector<std::map<int, double>> K(static_cast<std::size_t>(N));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = kidx(i, j);
      K[c][c] += kappa * kappa;
      auto nb = [&](int i2, int j2, double w) {
        if (i2 < 0 || i2 >= nx || j2 < 0 || j2 >= ny) return;
        K[c][kidx(i2, j2)] -= w;
        K[c][c] += w;
      };
      nb(i - 1, j, 1.0 / (hx * hx));
      nb(i + 1, j, 1.0 / (hx * hx));
      nb(i, j - 1, 1.0 / (hy * hy));
      nb(i, j + 1, 1.0 / (hy * hy));
    }
  // Q = tau^2 a K K (K symmetric), lower triangle per column.
  std::vector<std::map<int, double>> col(static_cast<std::size_t>(n));
  for (int c = 0; c < N; ++c)
    for (const auto& [m, kcm] : K[c])
      for (const auto& [r, kmr] : K[m])
        if (r >= c) col[c][r] += tau * tau * a * kcm * kmr;
  // Likelihood weights W = E exp(eta) at ~30 % visited cells.
  std::vector<double> w(static_cast<std::size_t>(N), 0.0);
  const double Ac = a / 1e6;
  for (int c = 0; c < N; ++c)
    if (u01(rng) < 0.3) w[c] = Ac * std::exp(4.0 + nd(rng));
  std::vector<double> X(static_cast<std::size_t>(N) * n_fixed);
  for (int c = 0; c < N; ++c) {
    X[c * n_fixed] = 1.0;
    for (int k = 1; k < n_fixed; ++k) X[c * n_fixed + k] = u01(rng);
    col[c][c] += w[c];
  }
  for (int k = 0; k < n_fixed; ++k) {
    for (int c = 0; c < N; ++c) col[c][N + k] = w[c] * X[c * n_fixed + k];  // dense border
    for (int l = k; l < n_fixed; ++l) {
      double s = (l == k) ? 1.0 : 0.0;
      for (int c = 0; c < N; ++c) s += X[c * n_fixed + k] * w[c] * X[c * n_fixed + l];
      col[N + k][N + l] = s;
    }
  }
  Csc A;
  A.n = n;
  A.p.push_back(0);
  for (int c = 0; c < n; ++c) {
    for (const auto& [r, v] : col[c]) {
      A.i.push_back(r);
      A.x.push_back(v);
    }
    A.p.push_back(static_cast<int>(A.i.size()));
  }
  return A;
}

// Everything one matrix size needs, built once.
struct Setup {
  std::string name;
  cholmod_common c{};
  cholmod_sparse* A = nullptr;
  cholmod_factor* Ls = nullptr;  // simplicial LDL'
  cholmod_factor* Lsn = nullptr; // supernodal LL'
  Csc P;
  std::vector<int> perm, iperm;
  // our pattern
  std::vector<std::int32_t> Lp, parent;
  std::vector<std::uint16_t> Li;
  std::vector<std::int32_t> slot;  // of each P entry
  std::vector<double> V0, Vf;      // filled / factored
  std::vector<double> x;
  std::vector<std::int32_t> iw;
  double flops = 0.0;
  sarrt::LdlPattern pat() const { return {P.n, Lp.data(), Li.data(), parent.data()}; }
  sarrt::LdlWork work() { return {x.data(), iw.data()}; }
  static sarrt::LdlValues one(std::vector<double>& V) {
    return sarrt::ldl_one_segment(V.data(), static_cast<std::int32_t>(V.size()));
  }
  void fill(double* V) const {
    std::memset(V, 0, sizeof(double) * V0.size());
    for (std::size_t q = 0; q < P.x.size(); ++q) V[slot[q]] += P.x[q];
  }
  ~Setup() {
    if (Ls) cholmod_free_factor(&Ls, &c);
    if (Lsn) cholmod_free_factor(&Lsn, &c);
    if (A) cholmod_free_sparse(&A, &c);
    cholmod_finish(&c);
  }
};

std::unique_ptr<Setup> make_setup(int nx, int ny, bool nested_dissection) {
  const int n_fixed = 6;
  auto S = std::make_unique<Setup>();
  S->name = std::to_string(nx) + "x" + std::to_string(ny) + (nested_dissection ? "/nd" : "/amd");
  cholmod_start(&S->c);
  cholmod_common* c = &S->c;
  S->P = make_matrix(nx, ny, n_fixed, 20190722u + static_cast<unsigned>(nx));
  const int n = S->P.n, N = n - n_fixed;

  S->A = cholmod_allocate_sparse(n, n, S->P.x.size(), 1, 1, -1, CHOLMOD_REAL, c);
  std::memcpy(S->A->p, S->P.p.data(), sizeof(int) * (n + 1));
  std::memcpy(S->A->i, S->P.i.data(), sizeof(int) * S->P.i.size());
  std::memcpy(S->A->x, S->P.x.data(), sizeof(double) * S->P.x.size());

  // Field block ordering.
  {
    Csc F;
    F.n = N;
    F.p.push_back(0);
    for (int col = 0; col < N; ++col) {
      for (int q = S->P.p[col]; q < S->P.p[col + 1]; ++q)
        if (S->P.i[q] < N) {
          F.i.push_back(S->P.i[q]);
          F.x.push_back(S->P.x[q]);
        }
      F.p.push_back(static_cast<int>(F.i.size()));
    }
    cholmod_sparse* Af = cholmod_allocate_sparse(N, N, F.i.size(), 1, 1, -1, CHOLMOD_REAL, c);
    std::memcpy(Af->p, F.p.data(), sizeof(int) * (N + 1));
    std::memcpy(Af->i, F.i.data(), sizeof(int) * F.i.size());
    std::memcpy(Af->x, F.x.data(), sizeof(double) * F.x.size());
    S->perm.resize(n);
    const int ok = nested_dissection ? cholmod_metis(Af, nullptr, 0, 1, S->perm.data(), c)
                                     : cholmod_amd(Af, nullptr, 0, S->perm.data(), c);
    if (!ok) die("ordering failed");
    cholmod_free_sparse(&Af, c);
    for (int k = 0; k < n_fixed; ++k) S->perm[N + k] = N + k;
  }

  auto analyze = [&](int supernodal) {
    c->nmethods = 1;
    c->method[0].ordering = CHOLMOD_GIVEN;
    c->postorder = 0;
    c->supernodal = supernodal;
    c->final_ll = 0;
    cholmod_factor* L = cholmod_analyze_p(S->A, S->perm.data(), nullptr, 0, c);
    if (!L || c->status != CHOLMOD_OK) die("cholmod_analyze_p failed");
    if (!cholmod_factorize(S->A, L, c) || c->status != CHOLMOD_OK) die("cholmod_factorize failed");
    const int* Lperm = static_cast<const int*>(L->Perm);
    for (int k = 0; k < n; ++k)
      if (Lperm[k] != S->perm[k]) die("CHOLMOD changed the given ordering");
    return L;
  };
  S->Ls = analyze(CHOLMOD_SIMPLICIAL);
  S->flops = c->fl;
  S->Lsn = analyze(CHOLMOD_SUPERNODAL);
  if (S->Ls->is_ll || S->Ls->is_super) die("expected a simplicial LDL' factor");

  // Our pattern from CHOLMOD's simplicial factor.
  const int* Lcp = static_cast<const int*>(S->Ls->p);
  const int* Lci = static_cast<const int*>(S->Ls->i);
  const int* Lcnz = static_cast<const int*>(S->Ls->nz);
  const double* Lcx = static_cast<const double*>(S->Ls->x);
  S->Lp.assign(n + 1, 0);
  S->parent.assign(n, -1);
  for (int j = 0; j < n; ++j) {
    if (Lci[Lcp[j]] != j) die("CHOLMOD column does not start with its diagonal");
    for (int q = Lcp[j] + 1; q < Lcp[j] + Lcnz[j]; ++q) {
      if (q > Lcp[j] + 1 && Lci[q] <= Lci[q - 1]) die("CHOLMOD rows not sorted");
      S->Li.push_back(static_cast<std::uint16_t>(Lci[q]));
    }
    S->Lp[j + 1] = static_cast<std::int32_t>(S->Li.size());
    if (Lcnz[j] > 1) S->parent[j] = Lci[Lcp[j] + 1];
  }
  S->iperm.assign(n, 0);
  for (int k = 0; k < n; ++k) S->iperm[S->perm[k]] = k;
  S->slot.resize(S->P.i.size());
  for (int col = 0; col < n; ++col)
    for (int q = S->P.p[col]; q < S->P.p[col + 1]; ++q) {
      int r = S->iperm[S->P.i[q]], b = S->iperm[col];
      if (r < b) std::swap(r, b);
      if (r == b) {
        S->slot[q] = b;
        continue;
      }
      const auto first = S->Li.begin() + S->Lp[b], last = S->Li.begin() + S->Lp[b + 1];
      const auto it = std::lower_bound(first, last, static_cast<std::uint16_t>(r));
      if (it == last || *it != r) die("entry of P outside the pattern of L");
      S->slot[q] = n + static_cast<std::int32_t>(it - S->Li.begin());
    }
  S->V0.resize(static_cast<std::size_t>(n) + S->Li.size());
  S->fill(S->V0.data());
  S->x.assign(n, 0.0);
  S->iw.assign(3 * static_cast<std::size_t>(n), 0);

  // Check: same D and L as CHOLMOD, same log det.
  S->Vf = S->V0;
  std::int32_t failed = -1;
  if (sarrt::ldl_factor(S->pat(), Setup::one(S->Vf), S->work(), 0.0, &failed) != sarrt::Status::kOk)
    die("ldl_factor failed");
  double ld_chol = 0.0, max_dd = 0.0, max_dl = 0.0, max_l = 0.0;
  for (int j = 0; j < n; ++j) {
    const double dj = Lcx[Lcp[j]];
    ld_chol += std::log(dj);
    max_dd = std::max(max_dd, std::abs(dj - S->Vf[j]) / std::abs(dj));
    for (int t = 1; t < Lcnz[j]; ++t) {
      max_dl = std::max(max_dl, std::abs(Lcx[Lcp[j] + t] - S->Vf[n + S->Lp[j] + t - 1]));
      max_l = std::max(max_l, std::abs(Lcx[Lcp[j] + t]));
    }
  }
  // Check: ldl_factor and ldl_selinv give the same bits as their frozen
  // copies (bench_ldl_frozen.hpp): the same operations in the same order.
  {
    std::vector<double> Fa = S->V0;
    if (ldl_frozen::ldl_factor(S->pat(), Setup::one(Fa), S->work(), 0.0, &failed) != sarrt::Status::kOk)
      die("frozen ldl_factor failed");
    if (std::memcmp(Fa.data(), S->Vf.data(), sizeof(double) * Fa.size()) != 0)
      die("ldl_factor differs from its frozen copy (bench_ldl_frozen.hpp) in some bit");
    std::vector<double> Sa = S->Vf, Sb = S->Vf;
    sarrt::ldl_selinv(S->pat(), Setup::one(Sa), S->work());
    ldl_frozen::ldl_selinv(S->pat(), Setup::one(Sb), S->work());
    if (std::memcmp(Sa.data(), Sb.data(), sizeof(double) * Sa.size()) != 0)
      die("ldl_selinv differs from its frozen copy (bench_ldl_frozen.hpp) in some bit");
  }
  // Check: the selected inverse agrees with the reference kernel's (they sum
  // in different orders) to 1e-10 of the largest entry.
  {
    std::vector<double> Sa = S->Vf, Sb = S->Vf;
    sarrt::ldl_selinv(S->pat(), Setup::one(Sa), S->work());
    sarrt::ldl_selinv_reference(S->pat(), Setup::one(Sb), S->work());
    double max_d = 0.0, max_s = 0.0;
    for (std::size_t t = 0; t < Sa.size(); ++t) {
      max_d = std::max(max_d, std::abs(Sa[t] - Sb[t]));
      max_s = std::max(max_s, std::abs(Sb[t]));
    }
    if (!(max_d <= 1e-10 * max_s)) die("ldl_selinv disagrees with ldl_selinv_reference");
  }
  // Inner-loop trips: factor (= selinv's updates), and the rows selinv's
  // offset passes walk (as in ldl_selinv: one pass per supernode chain).
  double pairs = 0.0, offset_rows = 0.0;
  for (int j = 0; j < n; ++j) {
    const int p1 = S->Lp[j + 1];
    for (int s = S->Lp[j]; s < p1; ++s) pairs += p1 - s - 1;
    for (int s = S->Lp[j]; s < p1;) {
      int k = S->Li[s];
      const int len = S->Lp[k + 1] - S->Lp[k];
      if (len == p1 - s - 1) {
        ++s;
        continue;
      }
      offset_rows += len;
      while (s + 1 < p1 && S->Li[s + 1] == k + 1 && S->Lp[k + 1] - S->Lp[k] == S->Lp[k + 2] - S->Lp[k + 1] + 1) {
        ++s;
        ++k;
      }
      ++s;
    }
  }
  std::printf("%-12s inner trips: %.0f updates; selinv offset passes over %.0f rows\n", S->name.c_str(), pairs,
              offset_rows);
  {
    // Supernodes as ldl_factor finds them, and the share of the updates by
    // panel width (columns of one supernode applied to one target column).
    int n_super = 0;
    double by_w[5] = {0, 0, 0, 0, 0};  // widths 1, 2-3, 4-7, 8-15, >= 16
    std::vector<int> first(static_cast<std::size_t>(n));
    for (int j = 0, j0 = 0; j < n; ++j) {
      first[static_cast<std::size_t>(j)] = j0;
      const bool joins = j + 1 < n && S->Lp[j + 1] > S->Lp[j] && S->Li[S->Lp[j]] == j + 1 &&
                         S->Lp[j + 1] - S->Lp[j] == S->Lp[j + 2] - S->Lp[j + 1] + 1;
      if (!joins) {
        ++n_super;
        j0 = j + 1;
      }
    }
    for (int j = 0; j < n; ++j)  // column j of L as a source: its rows r each get (len - pos - 1) updates
      for (int s = S->Lp[j]; s < S->Lp[j + 1]; ++s) {
        const int r = S->Li[s];
        const int k0 = first[static_cast<std::size_t>(j)];
        const int last = std::min(r - 1, j + 10000);
        (void)last;
        // width of the panel that holds column j when updating target r
        int k1 = j;
        while (k1 + 1 < n && first[static_cast<std::size_t>(k1 + 1)] == k0 && k1 + 1 < r) ++k1;
        const int w = k1 - k0 + 1;
        const double u = S->Lp[j + 1] - s - 1;
        by_w[w == 1 ? 0 : w < 4 ? 1 : w < 8 ? 2 : w < 16 ? 3 : 4] += u;
      }
    std::printf("%-12s %d supernodes; updates by panel width 1 / 2-3 / 4-7 / 8-15 / >=16: %.0f%% %.0f%% %.0f%% %.0f%% %.0f%%\n",
                S->name.c_str(), n_super, 100 * by_w[0] / pairs, 100 * by_w[1] / pairs, 100 * by_w[2] / pairs,
                100 * by_w[3] / pairs, 100 * by_w[4] / pairs);
  }
  const double ld = sarrt::ldl_logdet(S->pat(), Setup::one(S->Vf));
  const double rel_ld = std::abs(ld - ld_chol) / std::abs(ld_chol);
  std::printf("%-12s n=%d nnz(P lower)=%zu nnz(L)=%zu flops(CHOLMOD)=%.2fM  logdet ours=%.12g cholmod=%.12g "
              "rel=%.1e  max rel dD=%.1e  max |dL|/max|L|=%.1e\n",
              S->name.c_str(), n, S->P.x.size(), S->Li.size(), S->flops / 1e6, ld, ld_chol, rel_ld,
              max_dd, max_dl / max_l);
  if (!(rel_ld <= 1e-10) || !(max_dd <= 1e-10) || !(max_dl <= 1e-10 * max_l))
    die("our factor does not match CHOLMOD's");
  return S;
}

std::vector<std::unique_ptr<Setup>>& setups() {
  static std::vector<std::unique_ptr<Setup>> s;
  return s;
}

void register_all(Setup* S) {
  const int reps = 15;
  auto reg = [&](const std::string& what, auto fn) {
    benchmark::RegisterBenchmark((what + "/" + S->name).c_str(), fn)
        ->Unit(benchmark::kMillisecond)
        ->Repetitions(reps)
        ->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); })
        ->ReportAggregatesOnly(true);
  };
  reg("ours_factor", [S](benchmark::State& st) {
    std::vector<double> V = S->V0;
    for (auto _ : st) {
      st.PauseTiming();
      std::memcpy(V.data(), S->V0.data(), sizeof(double) * V.size());
      st.ResumeTiming();
      if (sarrt::ldl_factor(S->pat(), Setup::one(V), S->work(), 0.0, nullptr) != sarrt::Status::kOk) die("factor");
      benchmark::DoNotOptimize(V.data());
    }
  });
  reg("ref_factor", [S](benchmark::State& st) {
    std::vector<double> V = S->V0;
    for (auto _ : st) {
      st.PauseTiming();
      std::memcpy(V.data(), S->V0.data(), sizeof(double) * V.size());
      st.ResumeTiming();
      if (sarrt::ldl_factor_reference(S->pat(), Setup::one(V), S->work(), 0.0, nullptr) != sarrt::Status::kOk)
        die("factor");
      benchmark::DoNotOptimize(V.data());
    }
  });
  reg("frozen_factor", [S](benchmark::State& st) {
    std::vector<double> V = S->V0;
    for (auto _ : st) {
      st.PauseTiming();
      std::memcpy(V.data(), S->V0.data(), sizeof(double) * V.size());
      st.ResumeTiming();
      if (ldl_frozen::ldl_factor(S->pat(), Setup::one(V), S->work(), 0.0, nullptr) != sarrt::Status::kOk)
        die("factor");
      benchmark::DoNotOptimize(V.data());
    }
  });
  reg("ours_fill+factor", [S](benchmark::State& st) {
    std::vector<double> V = S->V0;
    for (auto _ : st) {
      S->fill(V.data());
      if (sarrt::ldl_factor(S->pat(), Setup::one(V), S->work(), 0.0, nullptr) != sarrt::Status::kOk) die("factor");
      benchmark::DoNotOptimize(V.data());
    }
  });
  reg("cholmod_simplicial", [S](benchmark::State& st) {
    for (auto _ : st) {
      if (!cholmod_factorize(S->A, S->Ls, &S->c)) die("cholmod_factorize");
      benchmark::DoNotOptimize(S->Ls->x);
    }
  });
  reg("cholmod_supernodal", [S](benchmark::State& st) {
    for (auto _ : st) {
      if (!cholmod_factorize(S->A, S->Lsn, &S->c)) die("cholmod_factorize");
      benchmark::DoNotOptimize(S->Lsn->x);
    }
  });
  reg("ours_selinv", [S](benchmark::State& st) {
    std::vector<double> V = S->Vf;
    for (auto _ : st) {
      st.PauseTiming();
      std::memcpy(V.data(), S->Vf.data(), sizeof(double) * V.size());
      st.ResumeTiming();
      sarrt::ldl_selinv(S->pat(), Setup::one(V), S->work());
      benchmark::DoNotOptimize(V.data());
    }
  });
  reg("ref_selinv", [S](benchmark::State& st) {
    std::vector<double> V = S->Vf;
    for (auto _ : st) {
      st.PauseTiming();
      std::memcpy(V.data(), S->Vf.data(), sizeof(double) * V.size());
      st.ResumeTiming();
      sarrt::ldl_selinv_reference(S->pat(), Setup::one(V), S->work());
      benchmark::DoNotOptimize(V.data());
    }
  });
  reg("frozen_selinv", [S](benchmark::State& st) {
    std::vector<double> V = S->Vf;
    for (auto _ : st) {
      st.PauseTiming();
      std::memcpy(V.data(), S->Vf.data(), sizeof(double) * V.size());
      st.ResumeTiming();
      ldl_frozen::ldl_selinv(S->pat(), Setup::one(V), S->work());
      benchmark::DoNotOptimize(V.data());
    }
  });
  reg("ours_solve", [S](benchmark::State& st) {
    std::vector<double> b(static_cast<std::size_t>(S->P.n), 1.0);
    for (auto _ : st) {
      sarrt::ldl_solve(S->pat(), Setup::one(S->Vf), b.data());
      benchmark::DoNotOptimize(b.data());
    }
  });
}

// --icount (under tools/icount): each routine 3 times in a callgrind region
// named "<routine>/<matrix>", no timing.
void icount_all(Setup* S) {
  const int calls = 3;
  std::vector<double> V = S->V0;
  // `what` `calls` times in one region; `from` (if non-null) is copied to V before each call.
  auto region = [&](const char* what, const std::vector<double>* from, auto fn) {
    const bench_icount::Region r(std::string(what) + "/" + S->name, calls);
    for (int i = 0; i < calls; ++i) {
      if (from != nullptr) std::memcpy(V.data(), from->data(), sizeof(double) * V.size());
      fn();
    }
  };
  region("ours_factor", &S->V0, [&] {
    if (sarrt::ldl_factor(S->pat(), Setup::one(V), S->work(), 0.0, nullptr) != sarrt::Status::kOk) die("factor");
  });
  region("ref_factor", &S->V0, [&] {
    if (sarrt::ldl_factor_reference(S->pat(), Setup::one(V), S->work(), 0.0, nullptr) != sarrt::Status::kOk)
      die("factor");
  });
  region("frozen_factor", &S->V0, [&] {
    if (ldl_frozen::ldl_factor(S->pat(), Setup::one(V), S->work(), 0.0, nullptr) != sarrt::Status::kOk)
      die("factor");
  });
  region("cholmod_simplicial", nullptr, [&] {
    if (!cholmod_factorize(S->A, S->Ls, &S->c)) die("cholmod_factorize");
  });
  region("cholmod_supernodal", nullptr, [&] {
    if (!cholmod_factorize(S->A, S->Lsn, &S->c)) die("cholmod_factorize");
  });
  region("ours_selinv", &S->Vf, [&] { sarrt::ldl_selinv(S->pat(), Setup::one(V), S->work()); });
  region("frozen_selinv", &S->Vf, [&] { ldl_frozen::ldl_selinv(S->pat(), Setup::one(V), S->work()); });
  region("ref_selinv", &S->Vf, [&] { sarrt::ldl_selinv_reference(S->pat(), Setup::one(V), S->work()); });
  std::vector<double> b(static_cast<std::size_t>(S->P.n), 1.0);
  region("ours_solve", nullptr, [&] { sarrt::ldl_solve(S->pat(), Setup::one(S->Vf), b.data()); });
}

// Console output plus the medians, for the ratios printed at the end.
class MedianReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> median_ms, median_cpu_ms, min_ms;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Aggregate) continue;
      if (r.aggregate_name == "median") {
        median_ms[r.run_name.function_name] = r.GetAdjustedRealTime();
        median_cpu_ms[r.run_name.function_name] = r.GetAdjustedCPUTime();
      } else if (r.aggregate_name == "min") {
        min_ms[r.run_name.function_name] = r.GetAdjustedRealTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  bool small = false;  // --small: 50 x 33 only (e.g. under callgrind)
  bool icount = false;  // --icount: instruction counts under tools/icount, no timing
  for (int a = 1; a < argc; ++a) {
    small |= std::strcmp(argv[a], "--small") == 0;
    icount |= std::strcmp(argv[a], "--icount") == 0;
  }
  setups().push_back(make_setup(50, 33, false));
  setups().push_back(make_setup(50, 33, true));
  if (!small) {
    setups().push_back(make_setup(100, 66, false));
    setups().push_back(make_setup(100, 66, true));
  }
  if (icount) {
    for (auto& s : setups()) icount_all(s.get());
    setups().clear();
    return 0;
  }
  for (auto& s : setups()) register_all(s.get());
  MedianReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  const char* what[3] = {"medians of wall", "medians of CPU", "minima of wall"};
  for (int v = 0; v < 3; ++v) {
    const auto& med = v == 0 ? rep.median_ms : v == 1 ? rep.median_cpu_ms : rep.min_ms;
    std::printf("\n%s time (ms) over the repetitions, and ratios\n", what[v]);
    std::printf("%-12s %9s %9s %9s %9s %9s %9s %9s  %13s %13s %13s %13s %13s %13s %13s\n", "matrix", "ours", "ref",
                "fill+ours", "ch.simpl", "ch.super", "selinv", "ref.sel", "ours/ch.simpl", "ref/ch.simpl",
                "ours/ch.best", "selinv/ours", "ref.sel/ref", "ours/frozen", "sel/frozen");
    for (auto& s : setups()) {
      auto get = [&](const char* what) {
        const auto it = med.find(std::string(what) + "/" + s->name);
        return it == med.end() ? NAN : it->second;
      };
      const double f = get("ours_factor"), fr = get("ref_factor"), ff = get("ours_fill+factor"),
                   cs = get("cholmod_simplicial"), cn = get("cholmod_supernodal"), si = get("ours_selinv"),
                   sr = get("ref_selinv"), fz = get("frozen_factor"), sz = get("frozen_selinv");
      std::printf("%-12s %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f %9.3f  %13.2f %13.2f %13.2f %13.2f %13.2f %13.2f %13.2f\n",
                  s->name.c_str(), f, fr, ff, cs, cn, si, sr, f / cs, fr / cs, f / std::min(cs, cn), si / f, sr / fr,
                  f / fz, si / sz);
    }
  }
  benchmark::Shutdown();
  setups().clear();
  return 0;
}
