// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// rt-private: the real layout of sarrt::Workspace (rt.hpp keeps it opaque).
// Only rt/src and tests of rt's internals (test names containing "Internal")
// include this header.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>

#include "sarrt/rt.hpp"
#include "scrub_internal.hpp"

namespace sarrt {
namespace detail {

/// "SARRTWS1": marks a workspace that a successful init() built.
inline constexpr std::uint64_t kWorkspaceMagic = 0x3153575452524153ull;

/// The state header: integers only (no bool that garbage memory could fake),
/// checked by magic and a CRC-32 of its other fields before any other field
/// is read (issue 14 item 3).
struct StateHeader {
  std::uint64_t magic;        ///< kWorkspaceMagic
  std::uint32_t check;        ///< crc32 of the bytes after this field up to sizeof(StateHeader)
  std::uint32_t profile;      ///< kProfileTag
  std::uint64_t impl_bytes;   ///< sizeof(WorkspaceImpl)
  std::uint64_t pack_addr;    ///< address of the pack (which must not move)
  std::uint64_t pack_len;
  std::int32_t n_cells;
  std::int32_t n_parts;
};

struct PlannerKeep {
  std::uint64_t rng[4];
  Action prev[kMaxHorizon];
  std::int32_t prev_length;
  std::int32_t nodes_used;
  std::int64_t calls;
  std::int64_t total_iterations;
};

/// The state piece. The other pieces are reached through the pointers
/// below: into the Workspace itself after init(Workspace&) (rebound at every
/// call, so the Workspace may move), into the caller's regions after
/// init(const Memory&) (which must not move).
struct WorkspaceImpl {
  StateHeader hdr;
  // Read (by byte copy) only after the header checked: outside its checksum,
  // which every call computes, so that it costs no more than before.
  std::uint64_t state_addr;         ///< address of the state piece (Memory: must not move); 0 if self-contained
  std::uint32_t self_contained;     ///< 1: init(Workspace&), the pieces inside the Workspace; 0: Memory
  Options opt;
  PackView pack;
  GmrfTable gmrf;
  LaplaceModel model[kNumParts];
  PartData* data;                   ///< piece kPartData: [n_parts]
  PartPosterior* post;              ///< piece kPosteriors: [n_parts]
  double* mu;                       ///< piece kBelief: belief map (docs/model.md 5), 0 at explored cells, [N]
  std::uint8_t* explored;           ///< piece kBelief, after mu: [N]
  LaplaceScratch* laplace;          ///< piece kScratch
  PlannerState* planner;            ///< piece kFactorSeg0 (overlaps the values): the tree in plan
  PackScratch* pack_scratch;        ///< piece kFactorSeg0 (overlaps the values): validation in init
  double* seg[2];                   ///< pieces kFactorSeg0, kFactorSeg1: the factor values (laplace.hpp vseg)
  std::int64_t seg_slots[2];        ///< their capacity in doubles
  std::int32_t n_parts;             ///< 1 (persons only) or 2
  std::int32_t n_observed;
  std::int32_t n_in_posterior;
  std::int32_t uav_cell;
  bool dirty[kNumParts];            ///< part has information not yet in its posterior
  Outcome last_outcome[kNumParts];  ///< of the part's last update
  double area_km2;                  ///< A_c
  PlanDiagnostics last_plan;
  /// What the planner keeps between calls (PRNG, previous best plan for the
  /// warm start, counters); its node pool and marks are rebuilt per call and
  /// live in segment 0 of the factor values, so they cost no RAM beyond the
  /// inference's.
  PlannerKeep planner_keep;
  std::int64_t draw_calls;          ///< plan() calls with Options::posterior_draw_hold > 0
  ScrubState scrub;                 ///< pack scrub and guard (scrub.hpp), armed by init
  /// Where the pointers into the state (models, and for a self-contained
  /// Workspace the pieces) were last bound: checked() rebinds them only
  /// after the Workspace was copied elsewhere.
  const void* bound_at;
};

/// Offsets of the pieces inside a Workspace (init(Workspace&)): the
/// capacity pieces one after the other, in Piece order.
constexpr std::size_t piece_offset(std::int32_t k) noexcept {
  return k == 0 ? 0u : piece_offset(k - 1) + kCapacityPieceBytes[k - 1];
}

/// Bytes of each piece (rt.hpp Piece) at capacity; workspace_pieces() and
/// targets/footprint/sizes.cpp read them from here.
inline constexpr const std::size_t (&kPieceBytes)[kNumPieces] = kCapacityPieceBytes;

// capacity.h's piece formulas against the real layout (exact where the
// struct has no pointer; the state is an upper bound).
static_assert(round8(sizeof(WorkspaceImpl)) <= kStateFixedBytes, "capacity.h's SARRT_STATE_FIXED_BYTES is too small");
static_assert(kStatePieceBytes == kStateFixedBytes + sizeof(double) * (kMaxCells + 1u),
              "SARRT_PIECE_STATE_BYTES_FOR disagrees");
static_assert(round8(kNumParts * sizeof(PartData)) <= kPartDataHeaderBytes, "SARRT_PART_DATA_HEADER_BYTES too small");
static_assert(kCapacityPieceBytes[2] == round8(kNumParts * sizeof(PartPosterior)),
              "SARRT_PIECE_POSTERIORS_BYTES_FOR disagrees");
static_assert(kCapacityPieceBytes[3] == round8(static_cast<std::size_t>(kMaxCells) * 9u),
              "SARRT_PIECE_BELIEF_BYTES_FOR disagrees");
static_assert(sizeof(LaplaceScratch) <= kCapacityPieceBytes[4] && sizeof(LaplaceScratch) + 16u > kCapacityPieceBytes[4],
              "SARRT_PIECE_SCRATCH_BYTES_FOR disagrees");
static_assert(kSeg0MinBytes == round8(sizeof(PlannerState)) && sizeof(PackScratch) <= kSeg0MinBytes,
              "SARRT_SEG0_MIN_BYTES_FOR disagrees");
static_assert(kFactorValueBytes == static_cast<std::size_t>(kMaxLatent + kMaxNnzL) * sizeof(double),
              "SARRT_FACTOR_VALUE_BYTES_FOR disagrees");
static_assert(alignof(WorkspaceImpl) <= kPieceAlign && alignof(PartData) <= kPieceAlign &&
                  alignof(PartPosterior) <= kPieceAlign && alignof(LaplaceScratch) <= kPieceAlign &&
                  alignof(PlannerState) <= kPieceAlign && alignof(PackScratch) <= kPieceAlign,
              "rt.hpp's kPieceAlign is too small");
static_assert(sizeof(WorkspaceImpl) <= sizeof(Workspace), "rt.hpp's kWorkspaceBytes is too small");
static_assert(alignof(WorkspaceImpl) <= alignof(Workspace), "rt.hpp's kWorkspaceAlign is too small");
static_assert(kCapacityPieceBytes[5] + kCapacityPieceBytes[6] >= kFactorValueBytes, "factor pieces too small");

std::uint32_t header_check(const StateHeader& h) noexcept;

/// The checks of validate_pack that need no scratch (header, CRC, section
/// table, capacities, values, column pointers; not the permutation, the
/// closure of the pattern or the slot maps) and the view they give
/// (pack.cpp; memory_requirements reads the sizes from it).
[[nodiscard]] Status pack_shape(const void* bytes, std::size_t len, PackView* out) noexcept;

/// The pieces of a self-contained Workspace, computed from its address
/// (const accessors: a copied Workspace needs no write to be read).
template <class T>
T* self_piece(const WorkspaceImpl& w, std::int32_t k) noexcept {
  return std::launder(reinterpret_cast<T*>(
      const_cast<unsigned char*>(reinterpret_cast<const unsigned char*>(&w)) + piece_offset(k)));
}
inline const PartPosterior* posteriors_of(const WorkspaceImpl& w) noexcept {
  return w.self_contained != 0u ? self_piece<PartPosterior>(w, 2) : w.post;
}
inline const double* mu_of(const WorkspaceImpl& w) noexcept {
  return w.self_contained != 0u ? self_piece<double>(w, 3) : w.mu;
}
inline const std::uint8_t* explored_of(const WorkspaceImpl& w) noexcept {
  return w.self_contained != 0u
             ? reinterpret_cast<const std::uint8_t*>(self_piece<double>(w, 3) + w.hdr.n_cells)
             : w.explored;
}

/// The implementation if `ws` holds a state that init() built (magic and
/// header checksum verified from a byte copy, so garbage memory is never read
/// as typed fields; a Memory state at another address than init gave it is
/// refused), else nullptr. Rebinds the model's internal pointers, and for a
/// self-contained Workspace the piece pointers, so a workspace copied to
/// another address works (rt.hpp: relocation rule).
WorkspaceImpl* checked(Workspace& ws) noexcept;
/// Points the parts' PartData arrays into the part data piece that starts
/// with the headers `hdr` (the layout of part_data_bytes).
void bind_part_data(PartData* hdr, std::int32_t n_cells, std::int32_t n_parts) noexcept;
/// Bytes of the part data piece for a pack.
std::size_t part_data_bytes(std::int32_t n_cells, std::int32_t n_parts) noexcept;
/// Points a self-contained Workspace's piece pointers into itself.
void bind_self(WorkspaceImpl& w) noexcept;
/// The factor segments into the scratch's value buffer address (the scratch
/// piece carries nothing between calls, so this is set before every use).
void bind_values(WorkspaceImpl& ws) noexcept;
/// The sizes of the pieces for a pack (its shape: pack_shape or validate_pack).
void requirements_of(const PackView& view, PieceSize out[kNumPieces]) noexcept;
const WorkspaceImpl* checked(const Workspace& ws) noexcept;

/// The implementation's storage, initialized or not (init and internal tests).
inline WorkspaceImpl& raw(Workspace& ws) noexcept {
  return *std::launder(reinterpret_cast<WorkspaceImpl*>(static_cast<void*>(&ws)));
}

}  // namespace detail
}  // namespace sarrt
