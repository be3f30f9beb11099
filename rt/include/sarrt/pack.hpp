// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/pack.hpp: the mission pack, format version 2, and its validated view.
//
// Version 2 dropped what the device never reads: the terrain fractions
// (5 N doubles; the explore times derived from them stay) and the
// elimination tree (parent(j) = Li[Lp[j]], derived where needed). Version-1
// packs are refused with kBadVersion: rebuild them with sar-precompute.
//
// A pack is one contiguous byte buffer (a file, flash, or a generated const
// array), little-endian, 8-byte aligned in memory, read in place: validation
// produces a PackView of typed pointers into the buffer, nothing is copied.
//
// Layout
//   [0, 64)            PackHeader
//   [64, 64 + 16*n)    SectionEntry[n_sections]
//   sections           each at an 8-byte aligned offset, in any order
// crc32 is CRC-32/ISO-HDLC (zlib's crc32) over bytes [24, total_bytes).
//
// Indices. The lattice has N = nx*ny cells, cell c = j*nx + i (docs/model.md 1).
// Each model part has latent z = (xi[0..N), beta[0..p)) (field first, fixed
// effects last), n = N + p. The factorization works on the permuted matrix
// P~ = Perm' P Perm: perm[k] is the original latent index of pivot k (as
// CHOLMOD's L->Perm); the fixed effects are always the last p pivots
// (perm[N+k] == N+k), which keeps the dense border at the bottom of L.
//
// Values of one part live in one buffer V of n + nnz_l doubles: V[0..n) is
// the diagonal D (LDL') in pivot order, V[n + s] is the strictly-lower entry
// s of L (column pointers Lp, row indices Li, pivot order). A "slot" is an
// index into V. The maps Q2L, B2L, F2L give, for each structurally non-zero
// entry of P (original order), its slot.
#pragma once
#include <cstddef>
#include <cstdint>

#include "sarrt/config.hpp"
#include "sarrt/status.hpp"

namespace sarrt {

inline constexpr char kPackMagic[8] = {'S', 'A', 'R', 'P', 'A', 'C', 'K', '\0'};
inline constexpr std::uint32_t kPackVersion = 2;
inline constexpr std::uint32_t kPackNameLen = 32;

/// Section ids. Per-part sections are id + part (part 0 Poisson, 1 binomial).
enum class SectionId : std::uint32_t {
  kMission = 1,      ///< MissionInfo, count 1
  kCovariates = 2,   ///< f64[n_cov * N], covariate k of cell c at [k*N + c]
  kCovNames = 3,     ///< char[n_cov * kPackNameLen], NUL-padded
  kExploreTime = 4,  ///< f64[N], minutes to explore each cell (docs/model.md 6)
  // 5 was kTerrain (version 1): f64[5 * N] terrain fractions, not read on the device.
  kQp = 6,           ///< i32[N+1] column pointers of the lower triangle of Q (cells)
  kQi = 7,           ///< i32[nnz_q] row indices (original cell order, >= column, sorted)
  kQL1 = 8,          ///< f64[nnz_q] entries of the Laplacian L of docs/model.md 3
  kQL2 = 9,          ///< f64[nnz_q] entries of L*L, so Q = tau^2 a (kappa^4 I + 2 kappa^2 L + L L)
  kPartInfo = 16,    ///< PartInfo, count 1            (+part)
  kFixed = 18,       ///< FixedEffect[p]                (+part)
  kPerm = 20,        ///< i32[n]  pivot k -> original latent index (+part)
  kLp = 22,          ///< i32[n+1] column pointers of strict lower L (+part)
  kLi = 24,          ///< u16[nnz_l] row indices, pivot order, > column, sorted (+part)
  // 26 was kParent (version 1): the elimination tree, derivable from Lp/Li.
  kQ2L = 28,         ///< i32[nnz_q] slot of each Q entry (+part)
  kB2L = 30,         ///< i32[N*p] slot of border entry (cell c, fixed k) at [c*p + k] (+part)
  kF2L = 32,         ///< i32[p*(p+1)/2] slot of fixed-fixed (k >= l), column-major packed lower (+part)
};

/// Element type codes of SectionEntry::type.
enum class ElemType : std::uint32_t { kBytes = 0, kI32 = 1, kU16 = 2, kF64 = 3, kStruct = 4 };

struct PackHeader {            // 64 bytes
  char magic[8];               // kPackMagic
  std::uint32_t version;       // kPackVersion
  std::uint32_t header_bytes;  // sizeof(PackHeader)
  std::uint32_t total_bytes;   // size of the whole pack
  std::uint32_t crc32;         // over bytes [24, total_bytes)
  std::uint32_t n_sections;
  std::uint32_t flags;         // 0
  std::uint32_t writer_version;  // SARRT_VERSION_NUMBER (sarrt/version.h) of the writer; informational, not checked
  std::uint32_t reserved[7];
};
static_assert(sizeof(PackHeader) == 64, "pack header layout");

struct SectionEntry {          // 16 bytes
  std::uint32_t id;            // SectionId (+part)
  std::uint32_t type;          // ElemType
  std::uint32_t offset;        // from the pack start, multiple of 8
  std::uint32_t count;         // number of elements (structs for kStruct)
};
static_assert(sizeof(SectionEntry) == 16, "section entry layout");

/// Terrain classes of the terrain fractions and explore times (docs/model.md 6).
enum Terrain : std::uint32_t { kBuilding = 0, kRoad = 1, kWater = 2, kForest = 3, kField = 4, kNumTerrain = 5 };

/// The cell sizes validate_pack accepts (metres; 1 mm to 1,000 km).
inline constexpr double kMinCellSizeM = 1e-3;
inline constexpr double kMaxCellSizeM = 1e6;

struct MissionInfo {           // 96 bytes
  std::uint32_t nx, ny;        // lattice
  std::uint32_t n_cov;         // covariates stored per cell
  std::uint32_t start_cell;    // UAV start cell
  double width_m, height_m;    // region W x H (metres) = nx hx, ny hy (to 1e-9)
  double hx, hy;               // cell size (metres) = W/nx, H/ny, in [kMinCellSizeM, kMaxCellSizeM]
  double speed_mps;            // flight speed (docs/model.md 6: 10 m/s)
  double origin_x, origin_y;   // map coordinates of the south-west corner (metadata)
  std::uint32_t epsg;          // CRS of origin (0 = none)
  std::uint32_t injury_enabled;  // 0: persons-only mission (scenario A), part 1 absent
  char name[16];               // mission name, NUL-padded
};
static_assert(sizeof(MissionInfo) == 96, "mission info layout");

struct PartInfo {              // 64 bytes
  std::uint32_t n_fixed;       // p
  std::uint32_t n_latent;      // n = N + p
  std::uint32_t nnz_l;         // strictly-lower entries of L
  std::uint32_t likelihood;    // 0 Poisson, 1 binomial
  double rho0, p_rho;          // PC prior: P(rho < rho0) = p_rho (docs/model.md 3); p_rho <= 0: no prior
  double sigma0, p_sigma;      // PC prior: P(sigma > sigma0) = p_sigma (not read when p_rho <= 0)
  double log_rho_init;         // initial theta
  double log_sigma_init;
};
static_assert(sizeof(PartInfo) == 64, "part info layout");

/// Role of a fixed effect in the linear predictor (for reporting; all enter eta).
enum class FixedRole : std::uint32_t { kIntercept = 0, kPopulation = 1, kDetection = 2, kInjury = 3 };

struct FixedEffect {           // 56 bytes
  std::int32_t cov_index;      // column of kCovariates, -1 for the intercept (x = 1)
  std::uint32_t role;          // FixedRole
  double prior_mean;           // N(mu_k, s_k^2) (docs/model.md 3)
  double prior_sd;             // > 0
  char name[kPackNameLen];     // NUL-padded
};
static_assert(sizeof(FixedEffect) == 56, "fixed effect layout");

/// One model part, pointers into the pack. All lengths as in SectionId docs.
struct PartView {
  bool present;
  const PartInfo* info;
  const FixedEffect* fixed;    // [p]
  const std::int32_t* perm;    // [n]
  const std::int32_t* Lp;      // [n+1]
  const std::uint16_t* Li;     // [nnz_l]
  const std::int32_t* parent;  // always nullptr since version 2 (parent(j) = Li[Lp[j]], or -1 if column j is empty)
  const std::int32_t* q2l;     // [nnz_q]
  const std::int32_t* b2l;     // [N*p]
  const std::int32_t* f2l;     // [p*(p+1)/2]
  std::int32_t n;              // latent dimension
  std::int32_t p;              // fixed effects
  std::int32_t nnz_l;
};

/// A validated pack. Pointers alias the caller's buffer, which must outlive it.
struct PackView {
  const MissionInfo* mission;
  const double* covariates;    // [n_cov * N]
  const char* cov_names;       // [n_cov * kPackNameLen]
  const double* explore_time;  // [N]
  const std::int32_t* Qp;      // [N+1]
  const std::int32_t* Qi;      // [nnz_q]
  const double* QL1;           // [nnz_q]
  const double* QL2;           // [nnz_q]
  std::int32_t n_cells;        // N
  std::int32_t nnz_q;
  PartView part[2];
};

/// Scratch for validation: the caller provides it (it lives in the Workspace).
struct PackScratch {
  std::int32_t mark[kMaxLatent];   // marker per latent index
  std::int32_t iperm[kMaxLatent];  // inverse permutation
};

/// CRC-32/ISO-HDLC (polynomial 0xEDB88320 reflected, init and xorout
/// 0xFFFFFFFF) of len bytes, continuing from crc (pass 0 to start).
/// O(len), table-free nibble-wise. Does not allocate. Cannot fail.
std::uint32_t crc32(const void* data, std::size_t len, std::uint32_t crc = 0) noexcept;

/// Validates `bytes` (length `len`) as a version-2 pack and fills `out`.
/// Checks, in order: alignment, magic, version, sizes, CRC, section table
/// (bounds, alignment, types, duplicates), capacities (rt/config.hpp), every
/// value finite and covariates and prior means within +-1e3, prior SDs in
/// [1e-3, 1e3], PC prior scales and probabilities within [1e-12, 1e12], QL1 a
/// weighted graph Laplacian (off-diagonal <= 0, diagonally dominant, at most
/// 16 neighbours per cell) and QL2 its square within 1e-9, so that Q is
/// positive definite for every theta (so that a validated pack always
/// initializes: rt.hpp init), every
/// index in range, the permutation, the elimination tree and the closure of
/// the L pattern (each column's pattern minus its parent lies in the parent's
/// column), and that every slot of Q2L/B2L/F2L sits at the row and column the
/// permutation puts its entry. O(total_bytes + nnz_l + nnz_q log n + N *
/// band of Q). Does not
/// allocate. On any failure returns its Status and leaves `out` untouched.
[[nodiscard]] Status validate_pack(const void* bytes, std::size_t len, PackScratch& scratch,
                                   PackView* out) noexcept;

}  // namespace sarrt
