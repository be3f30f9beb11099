// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt/status.hpp: failure codes. Reaching an iteration cap or a deadline is
// not a failure: it is an Outcome in a report (see rt.hpp).
#pragma once
#include <cstdint>

namespace sarrt {

enum class Status : std::int32_t {
  kOk = 0,
  kInvalidArgument = 1,   ///< null pointer, NaN, negative count, m > n, bad option
  kOutOfRange = 2,        ///< cell index outside the lattice
  kAlreadyExplored = 3,   ///< observation of a cell already observed
  kBadMagic = 10,         ///< pack does not start with the sarrt magic
  kBadVersion = 11,       ///< pack format version not supported
  kBadChecksum = 12,      ///< CRC32 mismatch
  kCorruptPack = 13,      ///< sizes, offsets, indices or pattern inconsistent
  kMisaligned = 14,       ///< pack buffer or a section not 8-byte aligned
  kCapacity = 15,         ///< pack needs more than rt/config.hpp provides
  kLayoutMismatch = 16,   ///< caller compiled with another capacity profile or Workspace layout than the library
  kNotPositiveDefinite = 20,  ///< non-positive pivot in a factorization
  kNoProgress = 21,       ///< Newton could not improve the objective
  kNotInitialized = 30,   ///< call before a successful init()
  kNoUnexplored = 31,     ///< plan() with every cell explored
};

/// Short, static, human-readable name of a status ("ok", "bad checksum", ...).
/// Never returns null; does not allocate.
const char* status_name(Status s) noexcept;

}  // namespace sarrt
