// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bench_bounds PACK [REPS]: what bounds-safe index use would cost in the
// factorization (issue 14: "choose, with measured cost, between bounds-safe
// index use in the kernels and a check of the index sections"), for
// tools/scrub_cost, which runs it under callgrind. One left-looking
// simplicial LDL' (the algorithm of ldl_factor_reference) over the pack's
// part-0 pattern, compiled twice from one template: Checked = false reads
// every index as is; Checked = true compares every index taken from the
// pack or derived from it (Lp, Li, the column lists, the dense accumulator
// and D) with its bound before the access and returns kCorruptPack instead
// of reading out of bounds. The same input and the same work, so the
// instruction difference of factor_checked and factor_unchecked is the cost
// of the checks alone. The production kernel (supernodal ldl_factor) is
// run on the same values for scale. Not a Google Benchmark: callgrind counts.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "pack_file.hpp"

#include "sarrt/ldl.hpp"
#include "sarrt/pack.hpp"

namespace {

using sarrt::Status;

template <bool Checked>
struct Ix {
  // True if i is a valid index below n (always, unchecked).
  static bool ok(std::int64_t i, std::int64_t n) noexcept {
    return !Checked || static_cast<std::uint64_t>(i) < static_cast<std::uint64_t>(n);
  }
};

template <bool Checked>
Status factor(std::int32_t n, const std::int32_t* Lp, const std::uint16_t* Li, double* D, double* L, double* x,
              std::int32_t* iw) noexcept {
  using I = Ix<Checked>;
  std::int32_t* next_slot = iw;
  std::int32_t* head = iw + n;
  std::int32_t* link = iw + 2 * n;
  const std::int32_t nnz = Lp[n];
  for (std::int32_t i = 0; i < n; ++i) head[i] = -1;
  for (std::int32_t j = 0; j < n; ++j) {
    const std::int32_t p0 = Lp[j], p1 = Lp[j + 1];
    if (!I::ok(p0, nnz + 1) || !I::ok(p1, nnz + 1) || p1 < p0) return Status::kCorruptPack;
    for (std::int32_t s = p0; s < p1; ++s) {
      if (!I::ok(Li[s], n)) return Status::kCorruptPack;
      x[Li[s]] = L[s];
    }
    double d = D[j];
    std::int32_t k = head[j];
    while (k >= 0) {
      if (!I::ok(k, n)) return Status::kCorruptPack;
      const std::int32_t k_next = link[k], s = next_slot[k], e = Lp[k + 1];
      if (!I::ok(s, nnz) || !I::ok(e, nnz + 1)) return Status::kCorruptPack;
      const double ljk = L[s];
      const double t = ljk * D[k];
      d -= t * ljk;
      for (std::int32_t u = s + 1; u < e; ++u) {
        if (!I::ok(Li[u], n)) return Status::kCorruptPack;
        x[Li[u]] -= L[u] * t;
      }
      if (s + 1 < e) {
        const std::int32_t r = Li[s + 1];
        if (!I::ok(r, n)) return Status::kCorruptPack;
        next_slot[k] = s + 1;
        link[k] = head[r];
        head[r] = k;
      }
      k = k_next;
    }
    if (!(d > 1e-300)) return Status::kNotPositiveDefinite;
    D[j] = d;
    for (std::int32_t s = p0; s < p1; ++s) {
      const std::int32_t i = Li[s];
      L[s] = x[i] / d;
      x[i] = 0.0;
    }
    if (p0 < p1) {
      const std::int32_t r = Li[p0];
      next_slot[j] = p0;
      link[j] = head[r];
      head[r] = j;
    }
  }
  return Status::kOk;
}

__attribute__((noinline)) Status factor_unchecked(std::int32_t n, const std::int32_t* Lp, const std::uint16_t* Li,
                                                  double* D, double* L, double* x, std::int32_t* iw) {
  return factor<false>(n, Lp, Li, D, L, x, iw);
}
__attribute__((noinline)) Status factor_checked(std::int32_t n, const std::int32_t* Lp, const std::uint16_t* Li,
                                                double* D, double* L, double* x, std::int32_t* iw) {
  return factor<true>(n, Lp, Li, D, L, x, iw);
}

// A diagonally dominant matrix on the pattern (values do not change the work).
void fill(std::int32_t n, std::int32_t nnz, double* D, double* L) {
  for (std::int32_t j = 0; j < n; ++j) D[j] = 64.0 + j % 7;
  for (std::int32_t s = 0; s < nnz; ++s) L[s] = -0.01 * (1 + s % 5);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_bounds PACK [REPS]\n");
    return 2;
  }
  const int reps = argc > 2 ? std::atoi(argv[2]) : 10;
  std::vector<std::uint64_t> buf;
  const std::size_t len = read_pack_file(argv[1], buf);
  if (len == 0) return 1;
  auto scratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView v{};
  if (sarrt::validate_pack(buf.data(), len, *scratch, &v) != Status::kOk) {
    std::fprintf(stderr, "%s: not a valid pack\n", argv[1]);
    return 1;
  }
  const sarrt::PartView& p = v.part[0];
  const std::int32_t n = p.n, nnz = p.nnz_l;
  std::vector<double> vals(static_cast<std::size_t>(n + nnz)), x(static_cast<std::size_t>(n), 0.0);
  std::vector<std::int32_t> iw(static_cast<std::size_t>(3 * n));
  std::vector<std::int32_t> parent(static_cast<std::size_t>(n));
  for (std::int32_t j = 0; j < n; ++j) parent[static_cast<std::size_t>(j)] = p.Lp[j] < p.Lp[j + 1] ? p.Li[p.Lp[j]] : -1;
  double* D = vals.data();
  double* L = vals.data() + n;
  double sum[3] = {0, 0, 0};
  for (int r = 0; r < reps; ++r) {
    fill(n, nnz, D, L);
    if (factor_unchecked(n, p.Lp, p.Li, D, L, x.data(), iw.data()) != Status::kOk) return 1;
    sum[0] += D[n - 1];
    fill(n, nnz, D, L);
    if (factor_checked(n, p.Lp, p.Li, D, L, x.data(), iw.data()) != Status::kOk) return 1;
    sum[1] += D[n - 1];
    fill(n, nnz, D, L);
    const sarrt::LdlPattern pat{n, p.Lp, p.Li, parent.data()};
    if (sarrt::ldl_factor(pat, sarrt::ldl_one_segment(vals.data(), n + nnz),
                          sarrt::LdlWork{x.data(), iw.data()}, 1e-300, nullptr) != Status::kOk)
      return 1;
    sum[2] += D[n - 1];
  }
  // The same factorization three ways: the results agree.
  std::printf("n %d nnz(L) %d reps %d: D[n-1] unchecked %.17g checked %.17g ldl_factor %.17g\n", n, nnz, reps,
              sum[0] / reps, sum[1] / reps, sum[2] / reps);
  return sum[0] == sum[1] ? 0 : 1;
}
