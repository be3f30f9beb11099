// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Mission pack validation (format in sarrt/pack.hpp). Reads in place, copies
// nothing, writes `out` only after every check passed.
#include <cstring>

#include "sarrt/pack.hpp"

namespace sarrt {

namespace {

// Nibble table of the reflected CRC-32 polynomial 0xEDB88320: 16 entries,
// small enough for flash-constrained targets.
constexpr std::uint32_t kCrcNibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
    0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
    0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};

struct Reader {
  const std::uint8_t* base;
  std::size_t len;
  const SectionEntry* table;
  std::uint32_t n_sections;

  // The entry with this id, or null.
  const SectionEntry* find(std::uint32_t id) const noexcept {
    for (std::uint32_t k = 0; k < n_sections; ++k)
      if (table[k].id == id) return &table[k];
    return nullptr;
  }
  // Typed pointer to section `id` with exactly `count` elements of `type`, or null.
  template <class T>
  const T* get(std::uint32_t id, ElemType type, std::uint64_t count) const noexcept {
    const SectionEntry* e = find(id);
    if (e == nullptr || e->type != static_cast<std::uint32_t>(type) || e->count != count) return nullptr;
    return reinterpret_cast<const T*>(base + e->offset);
  }
};

std::uint32_t elem_size(std::uint32_t type) noexcept {
  switch (static_cast<ElemType>(type)) {
    case ElemType::kBytes: return 1;
    case ElemType::kU16: return 2;
    case ElemType::kI32: return 4;
    case ElemType::kF64: return 8;
    case ElemType::kStruct: return 0;  // size implied by the id
  }
  return 0xFFFFFFFFu;
}

std::uint32_t struct_size(std::uint32_t id) noexcept {
  if (id == static_cast<std::uint32_t>(SectionId::kMission)) return sizeof(MissionInfo);
  for (std::uint32_t part = 0; part < 2; ++part) {
    if (id == static_cast<std::uint32_t>(SectionId::kPartInfo) + part) return sizeof(PartInfo);
    if (id == static_cast<std::uint32_t>(SectionId::kFixed) + part) return sizeof(FixedEffect);
  }
  return 0;
}

constexpr double kMaxAbsCovariate = 1.0e3;
// A prior SD below this makes the prior precision 1/s^2 overflow the
// factorization's range relative to the field (sd 1e-200 gave an infinite
// pivot and a failed init): refused, so a validated pack always initializes.
constexpr double kMinPriorSd = 1.0e-3;
// PC prior scales beyond these overflow l1 = -log(p) rho0 or l2 = -log(p) / sigma0.
constexpr double kMaxPcScale = 1.0e12;

bool finite(double x) noexcept { return x == x && x - x == 0.0; }

bool all_finite(const double* v, std::int64_t n) noexcept {
  for (std::int64_t k = 0; k < n; ++k)
    if (!finite(v[k])) return false;
  return true;
}

// Column of L that holds strictly-lower slot s (binary search on Lp).
std::int32_t column_of(const std::int32_t* Lp, std::int32_t n, std::int32_t s) noexcept {
  std::int32_t lo = 0, hi = n;  // Lp[lo] <= s < Lp[hi]
  while (hi - lo > 1) {
    const std::int32_t mid = lo + (hi - lo) / 2;
    if (Lp[mid] <= s) lo = mid; else hi = mid;
  }
  return lo;
}

// True if slot `slot` of a part holds the entry {a, b} (original latent
// indices): the diagonal D[ip] when a == b, else the L entry at row
// max(ip(a), ip(b)) of column min(ip(a), ip(b)).
bool slot_is(const PartView& pv, const std::int32_t* iperm, std::int32_t slot, std::int32_t a,
             std::int32_t b) noexcept {
  const std::int32_t n = pv.n;
  const std::int32_t pa = iperm[a], pb = iperm[b];
  if (a == b) return slot == pa;
  if (slot < n || slot >= n + pv.nnz_l) return false;
  const std::int32_t s = slot - n;
  const std::int32_t col = pa < pb ? pa : pb, row = pa < pb ? pb : pa;
  return column_of(pv.Lp, n, s) == col && static_cast<std::int32_t>(pv.Li[s]) == row;
}

// L (QL1) at (a, b) of the symmetric lattice Laplacian stored as its lower
// triangle in the Q pattern (0 outside it). O(log column length).
double laplacian_at(const PackView& v, std::int32_t a, std::int32_t b) noexcept {
  const std::int32_t col = a < b ? a : b, row = a < b ? b : a;
  std::int32_t lo = v.Qp[col], hi = v.Qp[col + 1];
  while (lo < hi) {
    const std::int32_t mid = lo + (hi - lo) / 2;
    if (v.Qi[mid] < row) lo = mid + 1;
    else hi = mid;
  }
  return lo < v.Qp[col + 1] && v.Qi[lo] == row ? v.QL1[lo] : 0.0;
}

// Q = tau^2 a (kappa^4 I + 2 kappa^2 L + L L) is positive definite for every
// theta if L is positive semidefinite and QL2 is L L. Checked here (found by
// fuzz_pack: a pack with one QL2 entry of -3.7e198 passed validation and made
// init's prior fit fail with kNotPositiveDefinite; tests/fuzz/repro/): L is
// a weighted graph Laplacian (off-diagonal <= 0, diagonally dominant, so
// PSD) with at most kMaxNeighbours neighbours per cell, and every stored
// QL2 entry equals (L L)_ij = sum_k L_ik L_kj within 1e-9 of
// sum_k |L_ik L_kj|. Row by row: cursor[j] (scratch) walks column j, so the
// entries of row i in the columns before it are found in one scan of Q's
// band. O(N * band + nnz_q * neighbours * log), once at validation.
constexpr std::int32_t kMaxNeighbours = 16;  // a lattice has 4 or 8; 448 bytes of stack
bool q_is_laplacian_square(const PackView& v, std::int32_t N, std::int32_t* cursor) noexcept {
  std::int32_t band = 0;
  for (std::int32_t c = 0; c < N; ++c) {
    cursor[c] = v.Qp[c];
    for (std::int32_t e = v.Qp[c]; e < v.Qp[c + 1]; ++e) {
      if (v.Qi[e] - c > band) band = v.Qi[e] - c;
      if (v.Qi[e] != c && v.QL1[e] > 0.0) return false;
    }
  }
  std::int32_t nb[kMaxNeighbours];  // L's neighbours of row i (k != i)
  double lv[kMaxNeighbours];
  std::int32_t qe[kMaxNeighbours * 4];  // Q entries (i, j), j <= i, of row i
  for (std::int32_t i = 0; i < N; ++i) {
    std::int32_t n_nb = 0, n_q = 0;
    for (std::int32_t j = i - band > 0 ? i - band : 0; j <= i; ++j) {
      const std::int32_t e = cursor[j];
      if (e >= v.Qp[j + 1] || v.Qi[e] != i) continue;
      ++cursor[j];
      if (n_q == kMaxNeighbours * 4) return false;
      qe[n_q++] = e;
      if (j != i && v.QL1[e] != 0.0) {
        if (n_nb == kMaxNeighbours) return false;
        nb[n_nb] = j;
        lv[n_nb++] = v.QL1[e];
      }
    }
    for (std::int32_t e = v.Qp[i] + 1; e < v.Qp[i + 1]; ++e)
      if (v.QL1[e] != 0.0) {
        if (n_nb == kMaxNeighbours) return false;
        nb[n_nb] = v.Qi[e];
        lv[n_nb++] = v.QL1[e];
      }
    const double d = v.QL1[v.Qp[i]];
    double off = 0.0;
    for (std::int32_t t = 0; t < n_nb; ++t) off += lv[t];
    if (!(d + off >= -1e-9 * d)) return false;
    for (std::int32_t q = 0; q < n_q; ++q) {  // (L L)_ij = L_ii L_ij + sum_k L_ik L_kj
      const std::int32_t e = qe[q], j = column_of(v.Qp, N, e);
      double sum = d * laplacian_at(v, i, j), mag = sum < 0.0 ? -sum : sum;
      for (std::int32_t t = 0; t < n_nb; ++t) {
        const double term = lv[t] * laplacian_at(v, nb[t], j);
        sum += term;
        mag += term < 0.0 ? -term : term;
      }
      const double err = v.QL2[e] - sum;
      if (!((err < 0.0 ? -err : err) <= 1e-9 * mag + 1e-300)) return false;
    }
  }
  return true;
}

Status validate_part(const Reader& r, std::uint32_t part, std::int32_t N, std::int32_t n_cov,
                     const std::int32_t* Qp, const std::int32_t* Qi, std::int32_t nnz_q,
                     PackScratch* scratch, PartView* pv) noexcept {
  const auto id = [part](SectionId s) { return static_cast<std::uint32_t>(s) + part; };
  const PartInfo* info = r.get<PartInfo>(id(SectionId::kPartInfo), ElemType::kStruct, 1);
  if (info == nullptr) return Status::kCorruptPack;
  if (info->n_fixed > static_cast<std::uint32_t>(kMaxFixed)) return Status::kCapacity;
  const std::int32_t p = static_cast<std::int32_t>(info->n_fixed);
  if (info->n_latent != static_cast<std::uint32_t>(N + p)) return Status::kCorruptPack;
  if (N + p > kMaxLatent) return Status::kCapacity;
  if (info->nnz_l > static_cast<std::uint32_t>(kMaxNnzL)) return Status::kCapacity;
  if (info->likelihood != part) return Status::kCorruptPack;
  const double pr[] = {info->rho0, info->p_rho, info->sigma0, info->p_sigma, info->log_rho_init,
                       info->log_sigma_init};
  if (!all_finite(pr, 6)) return Status::kCorruptPack;
  if (info->p_rho > 0.0 && (info->p_rho >= 1.0 || info->rho0 <= 0.0 || info->p_sigma <= 0.0 ||
                            info->p_sigma >= 1.0 || info->sigma0 <= 0.0 || info->rho0 > kMaxPcScale ||
                            info->sigma0 > kMaxPcScale || info->sigma0 < 1.0 / kMaxPcScale ||
                            info->p_rho < 1.0 / kMaxPcScale || info->p_sigma < 1.0 / kMaxPcScale))
    return Status::kCorruptPack;
  const std::int32_t n = N + p;
  const std::int32_t nnz_l = static_cast<std::int32_t>(info->nnz_l);

  PartView v{};
  v.present = true;
  v.info = info;
  v.n = n;
  v.p = p;
  v.nnz_l = nnz_l;
  v.fixed = r.get<FixedEffect>(id(SectionId::kFixed), ElemType::kStruct, static_cast<std::uint64_t>(p));
  v.perm = r.get<std::int32_t>(id(SectionId::kPerm), ElemType::kI32, static_cast<std::uint64_t>(n));
  v.Lp = r.get<std::int32_t>(id(SectionId::kLp), ElemType::kI32, static_cast<std::uint64_t>(n) + 1);
  v.Li = r.get<std::uint16_t>(id(SectionId::kLi), ElemType::kU16, static_cast<std::uint64_t>(nnz_l));
  v.q2l = r.get<std::int32_t>(id(SectionId::kQ2L), ElemType::kI32, static_cast<std::uint64_t>(nnz_q));
  v.b2l = r.get<std::int32_t>(id(SectionId::kB2L), ElemType::kI32,
                              static_cast<std::uint64_t>(N) * static_cast<std::uint64_t>(p));
  v.f2l = r.get<std::int32_t>(id(SectionId::kF2L), ElemType::kI32,
                              static_cast<std::uint64_t>(p) * static_cast<std::uint64_t>(p + 1) / 2);
  if ((p > 0 && v.fixed == nullptr) || v.perm == nullptr || v.Lp == nullptr ||
      (nnz_l > 0 && v.Li == nullptr) || v.q2l == nullptr ||
      (p > 0 && (v.b2l == nullptr || v.f2l == nullptr)))
    return Status::kCorruptPack;

  // Fixed effects: covariate index, role, prior.
  for (std::int32_t k = 0; k < p; ++k) {
    const FixedEffect& f = v.fixed[k];
    if (f.cov_index < -1 || f.cov_index >= n_cov) return Status::kCorruptPack;
    if (f.role > static_cast<std::uint32_t>(FixedRole::kInjury)) return Status::kCorruptPack;
    if (!finite(f.prior_mean) || !finite(f.prior_sd) || f.prior_sd < kMinPriorSd || f.prior_sd > kMaxAbsCovariate ||
        f.prior_mean < -kMaxAbsCovariate || f.prior_mean > kMaxAbsCovariate)
      return Status::kCorruptPack;
  }

  // Without scratch (pack_shape): only what needs none; the pattern is
  // checked by validate_pack.
  if (scratch == nullptr) {
    if (v.Lp[0] != 0 || v.Lp[n] != nnz_l) return Status::kCorruptPack;
    for (std::int32_t j = 0; j < n; ++j)
      if (v.Lp[j + 1] < v.Lp[j]) return Status::kCorruptPack;
    *pv = v;
    return Status::kOk;
  }
  PackScratch& sc = *scratch;
  // Permutation, fixed effects last.
  for (std::int32_t k = 0; k < n; ++k) sc.iperm[k] = -1;
  for (std::int32_t k = 0; k < n; ++k) {
    const std::int32_t o = v.perm[k];
    if (o < 0 || o >= n || sc.iperm[o] != -1) return Status::kCorruptPack;
    if ((k >= N) != (o >= N)) return Status::kCorruptPack;
    sc.iperm[o] = k;
  }

  // Column pointers, row indices, elimination tree, closure of the pattern:
  // struct(L_j) \ {parent(j)} must lie in struct(L_parent(j)) (then every
  // fill entry of the numeric factorization has a slot).
  if (v.Lp[0] != 0 || v.Lp[n] != nnz_l) return Status::kCorruptPack;
  for (std::int32_t j = 0; j < n; ++j) {
    if (v.Lp[j + 1] < v.Lp[j]) return Status::kCorruptPack;
    std::int32_t prev = j;
    for (std::int32_t s = v.Lp[j]; s < v.Lp[j + 1]; ++s) {
      const std::int32_t i = v.Li[s];
      if (i <= prev || i >= n) return Status::kCorruptPack;
      prev = i;
    }
  }
  for (std::int32_t k = 0; k < n; ++k) sc.mark[k] = -1;
  for (std::int32_t j = 0; j < n; ++j) {
    if (v.Lp[j + 1] == v.Lp[j]) continue;  // a root of the elimination tree
    const std::int32_t par = v.Li[v.Lp[j]];
    for (std::int32_t s = v.Lp[par]; s < v.Lp[par + 1]; ++s) sc.mark[v.Li[s]] = j;
    for (std::int32_t s = v.Lp[j] + 1; s < v.Lp[j + 1]; ++s)
      if (sc.mark[v.Li[s]] != j) return Status::kCorruptPack;
  }

  // Slot maps: every structurally non-zero entry of P has the slot its
  // permuted position implies.
  for (std::int32_t c = 0; c < N; ++c)
    for (std::int32_t e = Qp[c]; e < Qp[c + 1]; ++e)
      if (!slot_is(v, sc.iperm, v.q2l[e], Qi[e], c)) return Status::kCorruptPack;
  for (std::int32_t c = 0; c < N; ++c)
    for (std::int32_t k = 0; k < p; ++k)
      if (!slot_is(v, sc.iperm, v.b2l[c * p + k], N + k, c)) return Status::kCorruptPack;
  std::int32_t e = 0;
  for (std::int32_t l = 0; l < p; ++l)
    for (std::int32_t k = l; k < p; ++k, ++e)
      if (!slot_is(v, sc.iperm, v.f2l[e], N + k, N + l)) return Status::kCorruptPack;

  *pv = v;
  return Status::kOk;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t len, std::uint32_t crc) noexcept {
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t k = 0; k < len; ++k) {
    crc ^= p[k];
    crc = (crc >> 4) ^ kCrcNibble[crc & 15u];
    crc = (crc >> 4) ^ kCrcNibble[crc & 15u];
  }
  return ~crc;
}

namespace {
// |a - b| <= 1e-9 |a| (a > 0 finite).
bool near_rel(double a, double b) noexcept { return (a > b ? a - b : b - a) <= 1e-9 * a; }

Status validate(const void* bytes, std::size_t len, PackScratch* scratch, PackView* out) noexcept {
  if (bytes == nullptr || out == nullptr) return Status::kInvalidArgument;
  if ((reinterpret_cast<std::uintptr_t>(bytes) & 7u) != 0) return Status::kMisaligned;
  if (len < sizeof(PackHeader)) return Status::kCorruptPack;
  const auto* base = static_cast<const std::uint8_t*>(bytes);
  const auto* h = static_cast<const PackHeader*>(bytes);
  if (std::memcmp(h->magic, kPackMagic, sizeof(kPackMagic)) != 0) return Status::kBadMagic;
  if (h->version != kPackVersion) return Status::kBadVersion;
  if (h->header_bytes != sizeof(PackHeader) || h->total_bytes > len || h->total_bytes < sizeof(PackHeader))
    return Status::kCorruptPack;
  const std::size_t total = h->total_bytes;
  if (crc32(base + 24, total - 24) != h->crc32) return Status::kBadChecksum;

  // Section table: in bounds, aligned, known element types, unique ids.
  const std::uint64_t table_end = sizeof(PackHeader) + static_cast<std::uint64_t>(h->n_sections) * sizeof(SectionEntry);
  if (h->n_sections == 0 || h->n_sections > 256 || table_end > total) return Status::kCorruptPack;
  Reader r{base, total, reinterpret_cast<const SectionEntry*>(base + sizeof(PackHeader)), h->n_sections};
  for (std::uint32_t k = 0; k < r.n_sections; ++k) {
    const SectionEntry& e = r.table[k];
    if ((e.offset & 7u) != 0) return Status::kMisaligned;
    std::uint64_t esz = elem_size(e.type);
    if (esz == 0xFFFFFFFFu) return Status::kCorruptPack;
    if (esz == 0) esz = struct_size(e.id);
    if (esz == 0) return Status::kCorruptPack;
    if (e.offset < table_end || e.offset + esz * e.count > total) return Status::kCorruptPack;
    for (std::uint32_t k2 = 0; k2 < k; ++k2)
      if (r.table[k2].id == e.id) return Status::kCorruptPack;
  }

  PackView v{};
  v.mission = r.get<MissionInfo>(static_cast<std::uint32_t>(SectionId::kMission), ElemType::kStruct, 1);
  if (v.mission == nullptr) return Status::kCorruptPack;
  const MissionInfo& m = *v.mission;
  if (m.nx == 0 || m.ny == 0 || m.nx > 65535u || m.ny > 65535u) return Status::kCorruptPack;
  const std::uint64_t N64 = static_cast<std::uint64_t>(m.nx) * m.ny;
  if (N64 > static_cast<std::uint64_t>(kMaxCells)) return Status::kCapacity;
  if (m.n_cov > static_cast<std::uint32_t>(kMaxCovariates)) return Status::kCapacity;
  const std::int32_t N = static_cast<std::int32_t>(N64);
  const std::int32_t n_cov = static_cast<std::int32_t>(m.n_cov);
  const double geo[] = {m.width_m, m.height_m, m.hx, m.hy, m.speed_mps, m.origin_x, m.origin_y};
  if (!all_finite(geo, 7) || m.hx <= 0.0 || m.hy <= 0.0 || m.speed_mps <= 0.0 || m.width_m <= 0.0 ||
      m.height_m <= 0.0 || m.start_cell >= N64 || m.injury_enabled > 1u)
    return Status::kCorruptPack;
  // A cell size the prior's scaling (Q = tau^2 a (...), a = hx hy) survives in
  // double: an hx of 4.5e-307 with the Laplacian of 80 m cells validated and
  // then failed init (found by fuzz_pack_nocrc: tests/fuzz/repro/cell_size_4e-307.sarpack).
  if (m.hx < kMinCellSizeM || m.hy < kMinCellSizeM || m.hx > kMaxCellSizeM || m.hy > kMaxCellSizeM)
    return Status::kCorruptPack;
  // The region is the lattice, W = nx hx and H = ny hy (to 1e-9): the EB fit's
  // box for rho ends at 10 max(W, H); a height of 1.9e79 over two 2 m rows
  // validated, and Q at such a rho was numerically singular, so init failed
  // (found by fuzz_pack_nocrc: tests/fuzz/repro/region_not_the_lattice.sarpack).
  if (!near_rel(m.width_m, static_cast<double>(m.nx) * m.hx) || !near_rel(m.height_m, static_cast<double>(m.ny) * m.hy))
    return Status::kCorruptPack;
  v.n_cells = N;

  const auto sid = [](SectionId s) { return static_cast<std::uint32_t>(s); };
  v.covariates = r.get<double>(sid(SectionId::kCovariates), ElemType::kF64, N64 * m.n_cov);
  v.cov_names = r.get<char>(sid(SectionId::kCovNames), ElemType::kBytes, static_cast<std::uint64_t>(m.n_cov) * kPackNameLen);
  v.explore_time = r.get<double>(sid(SectionId::kExploreTime), ElemType::kF64, N64);
  v.Qp = r.get<std::int32_t>(sid(SectionId::kQp), ElemType::kI32, N64 + 1);
  if ((m.n_cov > 0 && (v.covariates == nullptr || v.cov_names == nullptr)) || v.explore_time == nullptr ||
      v.Qp == nullptr)
    return Status::kCorruptPack;
  // Covariates are fractions, bumps or standardized values: anything beyond
  // +-1e3 is corruption and would overflow exp(eta) downstream.
  for (std::uint64_t k = 0; v.covariates != nullptr && k < N64 * m.n_cov; ++k)
    if (!(v.covariates[k] >= -kMaxAbsCovariate && v.covariates[k] <= kMaxAbsCovariate)) return Status::kCorruptPack;
  if (!all_finite(v.covariates, static_cast<std::int64_t>(N64 * m.n_cov)))
    return Status::kCorruptPack;
  for (std::int32_t c = 0; c < N; ++c)
    if (!finite(v.explore_time[c]) || v.explore_time[c] <= 0.0) return Status::kCorruptPack;

  // Q pattern: lower triangle incl. diagonal, rows sorted, diagonal first.
  if (v.Qp[0] != 0) return Status::kCorruptPack;
  for (std::int32_t c = 0; c < N; ++c)
    if (v.Qp[c + 1] <= v.Qp[c]) return Status::kCorruptPack;
  v.nnz_q = v.Qp[N];
  v.Qi = r.get<std::int32_t>(sid(SectionId::kQi), ElemType::kI32, static_cast<std::uint64_t>(v.nnz_q));
  v.QL1 = r.get<double>(sid(SectionId::kQL1), ElemType::kF64, static_cast<std::uint64_t>(v.nnz_q));
  v.QL2 = r.get<double>(sid(SectionId::kQL2), ElemType::kF64, static_cast<std::uint64_t>(v.nnz_q));
  if (v.Qi == nullptr || v.QL1 == nullptr || v.QL2 == nullptr) return Status::kCorruptPack;
  for (std::int32_t c = 0; c < N; ++c) {
    if (v.Qi[v.Qp[c]] != c) return Status::kCorruptPack;
    for (std::int32_t e = v.Qp[c] + 1; e < v.Qp[c + 1]; ++e)
      if (v.Qi[e] <= v.Qi[e - 1] || v.Qi[e] >= N) return Status::kCorruptPack;
  }
  if (!all_finite(v.QL1, v.nnz_q) || !all_finite(v.QL2, v.nnz_q)) return Status::kCorruptPack;
  if (scratch != nullptr && !q_is_laplacian_square(v, N, scratch->mark)) return Status::kCorruptPack;

  for (std::uint32_t part = 0; part < 2; ++part) {
    const bool present = r.find(sid(SectionId::kPartInfo) + part) != nullptr;
    if (part == 0 && !present) return Status::kCorruptPack;
    if (part == 1 && present != (m.injury_enabled == 1u)) return Status::kCorruptPack;
    if (!present) continue;
    const Status s = validate_part(r, part, N, n_cov, v.Qp, v.Qi, v.nnz_q, scratch, &v.part[part]);
    if (s != Status::kOk) return s;
  }
  *out = v;
  return Status::kOk;
}
}  // namespace

Status validate_pack(const void* bytes, std::size_t len, PackScratch& scratch, PackView* out) noexcept {
  return validate(bytes, len, &scratch, out);
}

namespace detail {
Status pack_shape(const void* bytes, std::size_t len, PackView* out) noexcept {
  return validate(bytes, len, nullptr, out);
}
}  // namespace detail

}  // namespace sarrt
