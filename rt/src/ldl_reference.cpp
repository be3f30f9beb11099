// ldl_reference.cpp: the first numeric LDL' kernel of rt (simplicial,
// left-looking, one scatter per entry of L per update), kept as the
// reference that tests and bench_ldl compare ldl_factor with. Contracts:
// ldl.hpp.
#include <cmath>
#include <cstdint>
#include <limits>

#include "sarrt/ldl.hpp"

namespace sarrt {
namespace {

using std::int32_t;

constexpr double kMaxFinite = std::numeric_limits<double>::max();

// Left-looking: column j is A(:,j) minus the contributions of the columns k
// with L(j,k) != 0. Those k are found without searching: every column k
// keeps the slot of its first row not yet reached (next_slot[k]) and sits in
// the singly linked list of that row (head[r] / link[k]); after column k
// updates column j it moves to the list of its next row. Closure of the
// pattern (ldl.hpp) guarantees that the rows of L(:,k) below j lie in the
// pattern of column j, so the dense accumulator x is non-zero only there.
inline void push_column(int32_t k, int32_t slot, const std::uint16_t* Li, int32_t* next_slot,
                        int32_t* head, int32_t* link) noexcept {
  const int32_t r = Li[slot];
  next_slot[k] = slot;
  link[k] = head[r];
  head[r] = k;
}

}  // namespace

Status ldl_factor_reference(const LdlPattern& pat, const LdlValues& V, const LdlWork& work, double min_pivot,
                  int32_t* failed_col) noexcept {
  if (failed_col != nullptr) *failed_col = -1;
  const int32_t n = pat.n;
  if (n < 0) return Status::kInvalidArgument;
  if (n == 0) return Status::kOk;
  if (pat.Lp == nullptr || work.x == nullptr || work.iw == nullptr || (pat.Li == nullptr && pat.Lp[n] > 0) ||
      !ldl_values_valid(pat, V)) {
    return Status::kInvalidArgument;
  }
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  double* const D = V.seg[0];
  double* const x = work.x;
  int32_t* const next_slot = work.iw;
  int32_t* const head = work.iw + n;
  int32_t* const link = work.iw + 2 * static_cast<std::int64_t>(n);
  for (int32_t i = 0; i < n; ++i) head[i] = -1;

  for (int32_t j = 0; j < n; ++j) {
    const int32_t p0 = Lp[j];
    const int32_t p1 = Lp[j + 1];
    double* const lj = ldl_column(V, pat, j);
    for (int32_t s = p0; s < p1; ++s) x[Li[s]] = lj[s - p0];
    double d = D[j];
    int32_t k = head[j];
    while (k >= 0) {
      const int32_t k_next = link[k];
      const int32_t s = next_slot[k];  // Li[s] == j
      const int32_t e = Lp[k + 1];
      const double* const a = ldl_column(V, pat, k) + (s - Lp[k]);  // a[0] = L(j,k)
      const double ljk = a[0];
      const double t = ljk * D[k];  // L(j,k) d_k
      d -= t * ljk;
      const std::uint16_t* const r = Li + s;
      const int32_t m = e - s;
      for (int32_t u = 1; u < m; ++u) x[r[u]] -= a[u] * t;
      if (s + 1 < e) push_column(k, s + 1, Li, next_slot, head, link);
      k = k_next;
    }
    // Also rejects NaN and +-Inf (NaN anywhere in the input reaches a pivot).
    if (!(d > min_pivot) || !(d <= kMaxFinite)) {
      for (int32_t s = p0; s < p1; ++s) x[Li[s]] = 0.0;
      if (failed_col != nullptr) *failed_col = j;
      return Status::kNotPositiveDefinite;
    }
    D[j] = d;
    for (int32_t s = p0; s < p1; ++s) {
      const int32_t i = Li[s];
      lj[s - p0] = x[i] / d;
      x[i] = 0.0;
    }
    if (p0 < p1) push_column(j, p0, Li, next_slot, head, link);
  }
  return Status::kOk;
}


}  // namespace sarrt
