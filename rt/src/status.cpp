// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
#include "sarrt/status.hpp"

namespace sarrt {

const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kOutOfRange: return "cell out of range";
    case Status::kAlreadyExplored: return "cell already explored";
    case Status::kBadMagic: return "bad pack magic";
    case Status::kBadVersion: return "unsupported pack version";
    case Status::kBadChecksum: return "pack checksum mismatch";
    case Status::kCorruptPack: return "corrupt pack";
    case Status::kMisaligned: return "pack not 8-byte aligned";
    case Status::kCapacity: return "pack exceeds runtime capacity";
    case Status::kLayoutMismatch: return "workspace layout or capacity profile differs from the library";
    case Status::kNotPositiveDefinite: return "matrix not positive definite";
    case Status::kNoProgress: return "no numerical progress";
    case Status::kNotInitialized: return "not initialized";
    case Status::kNoUnexplored: return "no unexplored cell";
  }
  return "unknown status";
}

}  // namespace sarrt
