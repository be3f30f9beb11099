// ldl.cpp: numeric LDL' on a precomputed pattern, solves, log-determinant
// and the selected inverse (Takahashi). Storage and contracts: ldl.hpp.
#include "sarrt/ldl.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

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

Status ldl_factor(const LdlPattern& pat, double* V, const LdlWork& work, double min_pivot,
                  int32_t* failed_col) noexcept {
  if (failed_col != nullptr) *failed_col = -1;
  const int32_t n = pat.n;
  if (n < 0) return Status::kInvalidArgument;
  if (n == 0) return Status::kOk;
  if (V == nullptr || pat.Lp == nullptr || work.x == nullptr || work.iw == nullptr ||
      (pat.Li == nullptr && pat.Lp[n] > 0)) {
    return Status::kInvalidArgument;
  }
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  double* const Lx = V + n;
  double* const x = work.x;
  int32_t* const next_slot = work.iw;
  int32_t* const head = work.iw + n;
  int32_t* const link = work.iw + 2 * static_cast<std::int64_t>(n);
  for (int32_t i = 0; i < n; ++i) head[i] = -1;

  for (int32_t j = 0; j < n; ++j) {
    const int32_t p0 = Lp[j];
    const int32_t p1 = Lp[j + 1];
    for (int32_t s = p0; s < p1; ++s) x[Li[s]] = Lx[s];
    double d = V[j];
    int32_t k = head[j];
    while (k >= 0) {
      const int32_t k_next = link[k];
      const int32_t s = next_slot[k];  // Li[s] == j
      const int32_t e = Lp[k + 1];
      const double ljk = Lx[s];
      const double t = ljk * V[k];  // L(j,k) d_k
      d -= t * ljk;
      for (int32_t q = s + 1; q < e; ++q) x[Li[q]] -= Lx[q] * t;
      if (s + 1 < e) push_column(k, s + 1, Li, next_slot, head, link);
      k = k_next;
    }
    // Also rejects NaN and +-Inf (NaN anywhere in the input reaches a pivot).
    if (!(d > min_pivot) || !(d <= kMaxFinite)) {
      for (int32_t s = p0; s < p1; ++s) x[Li[s]] = 0.0;
      if (failed_col != nullptr) *failed_col = j;
      return Status::kNotPositiveDefinite;
    }
    V[j] = d;
    for (int32_t s = p0; s < p1; ++s) {
      const int32_t i = Li[s];
      Lx[s] = x[i] / d;
      x[i] = 0.0;
    }
    if (p0 < p1) push_column(j, p0, Li, next_slot, head, link);
  }
  return Status::kOk;
}

void ldl_lsolve(const LdlPattern& pat, const double* V, double* b) noexcept {
  const int32_t n = pat.n;
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  const double* const Lx = V + n;
  for (int32_t j = 0; j < n; ++j) {
    const double bj = b[j];
    for (int32_t s = Lp[j]; s < Lp[j + 1]; ++s) b[Li[s]] -= Lx[s] * bj;
  }
}

void ldl_ltsolve(const LdlPattern& pat, const double* V, double* b) noexcept {
  const int32_t n = pat.n;
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  const double* const Lx = V + n;
  for (int32_t j = n - 1; j >= 0; --j) {
    double bj = b[j];
    for (int32_t s = Lp[j]; s < Lp[j + 1]; ++s) bj -= Lx[s] * b[Li[s]];
    b[j] = bj;
  }
}

void ldl_solve(const LdlPattern& pat, const double* V, double* b) noexcept {
  ldl_lsolve(pat, V, b);
  for (int32_t j = 0; j < pat.n; ++j) b[j] /= V[j];
  ldl_ltsolve(pat, V, b);
}

double ldl_logdet(const LdlPattern& pat, const double* V) noexcept {
  double s = 0.0;
  for (int32_t j = 0; j < pat.n; ++j) s += std::log(V[j]);
  return s;
}

// Takahashi: with P the pattern of column j and l = L(P,j),
//   S(P,j) = -S(P,P) l,   S(j,j) = 1/d_j - l' S(P,j).
// S(P,P) lies in the columns k in P (> j, already done): for k in P and
// i in P with i > k, S(i,k) is in column k (P is a clique of the filled
// graph). Walking column k once per k, merged with the rows of P past k,
// gives both S(i,k) l_k (to row i) and S(i,k) l_i (to row k). The slots of
// column j accumulate z = S(P,P) l and then receive S(P,j) = -z; l is kept
// dense in x meanwhile. Column j of L is not needed afterwards.
void ldl_selinv(const LdlPattern& pat, double* V, const LdlWork& work) noexcept {
  const int32_t n = pat.n;
  const int32_t* const Lp = pat.Lp;
  const std::uint16_t* const Li = pat.Li;
  double* const Lx = V + n;
  double* const x = work.x;
  for (int32_t j = n - 1; j >= 0; --j) {
    const int32_t p0 = Lp[j];
    const int32_t p1 = Lp[j + 1];
    for (int32_t s = p0; s < p1; ++s) {
      x[Li[s]] = Lx[s];
      Lx[s] = 0.0;
    }
    for (int32_t s = p0; s < p1; ++s) {
      const int32_t k = Li[s];
      const double lk = x[k];
      double zk = V[k] * lk;  // S(k,k) l_k
      const int32_t rest = p1 - (s + 1);
      const int32_t q0 = Lp[k];
      if (Lp[k + 1] - q0 == rest) {
        // Same rows past k (the common case inside a supernode): no search.
        for (int32_t t = 0; t < rest; ++t) {
          const double sik = Lx[q0 + t];
          zk += sik * x[Li[s + 1 + t]];
          Lx[s + 1 + t] += sik * lk;
        }
      } else {
        int32_t q = q0;
        for (int32_t s2 = s + 1; s2 < p1; ++s2) {
          const std::uint16_t i = Li[s2];
          while (Li[q] < i) ++q;  // i is in column k (closure): stops in it
          const double sik = Lx[q];
          zk += sik * x[i];
          Lx[s2] += sik * lk;
        }
      }
      Lx[s] += zk;
    }
    double sjj = 1.0 / V[j];
    for (int32_t s = p0; s < p1; ++s) {
      const int32_t i = Li[s];
      const double sij = -Lx[s];
      Lx[s] = sij;
      sjj -= x[i] * sij;
      x[i] = 0.0;
    }
    V[j] = sjj;
  }
}

}  // namespace sarrt
