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

struct WorkspaceImpl {
  StateHeader hdr;
  Options opt;
  PackView pack;
  GmrfTable gmrf;
  LaplaceModel model[kNumParts];
  PartData data[kNumParts];
  PartPosterior post[kNumParts];
  std::int32_t n_parts;             ///< 1 (persons only) or 2
  std::int32_t n_observed;
  std::int32_t n_in_posterior;
  std::int32_t uav_cell;
  bool dirty[kNumParts];            ///< part has information not yet in its posterior
  Outcome last_outcome[kNumParts];  ///< of the part's last update
  std::uint8_t explored[kMaxCells];
  double mu[kMaxCells];             ///< belief map (docs/model.md 5), 0 at explored cells
  double area_km2;                  ///< A_c
  PlanDiagnostics last_plan;
  /// What the planner keeps between calls (PRNG, previous best plan for the
  /// warm start, counters); its node pool and marks are rebuilt per call and
  /// live in the scratch union, so they cost no RAM beyond the inference's.
  PlannerKeep planner_keep;
  ScrubState scrub;                 ///< pack scrub and guard (scrub.hpp), armed by init
  union {                           ///< scratch: validation in init, inference in update, the tree in plan
    PackScratch pack;
    LaplaceScratch laplace;
    PlannerState planner;
  } scratch;
};

/// Bytes of each piece (rt.hpp Piece) in this layout; workspace_pieces() and
/// targets/footprint/sizes.cpp read them from here.
inline constexpr std::size_t kPieceBytes[kNumPieces] = {
    offsetof(WorkspaceImpl, scratch) - sizeof(WorkspaceImpl::data) - sizeof(WorkspaceImpl::post) -
        sizeof(WorkspaceImpl::explored) - sizeof(WorkspaceImpl::mu),
    sizeof(WorkspaceImpl::data),
    sizeof(WorkspaceImpl::post),
    sizeof(WorkspaceImpl::explored) + sizeof(WorkspaceImpl::mu),
    sizeof(WorkspaceImpl::scratch) - sizeof(LaplaceScratch::V),
    sizeof(LaplaceScratch::V),
};

static_assert(sizeof(WorkspaceImpl) <= sizeof(Workspace), "rt.hpp's kWorkspaceBytes is too small");
static_assert(alignof(WorkspaceImpl) <= alignof(Workspace), "rt.hpp's kWorkspaceAlign is too small");

std::uint32_t header_check(const StateHeader& h) noexcept;

/// The implementation if `ws` holds a state that init() built (magic and
/// header checksum verified from a byte copy, so garbage memory is never read
/// as typed fields), else nullptr. Rebinds the model's internal pointers, so
/// a workspace copied to another address works (rt.hpp: relocation rule).
WorkspaceImpl* checked(Workspace& ws) noexcept;
const WorkspaceImpl* checked(const Workspace& ws) noexcept;

/// The implementation's storage, initialized or not (init and internal tests).
inline WorkspaceImpl& raw(Workspace& ws) noexcept {
  return *std::launder(reinterpret_cast<WorkspaceImpl*>(static_cast<void*>(&ws)));
}

}  // namespace detail
}  // namespace sarrt
