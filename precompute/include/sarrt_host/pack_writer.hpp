// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/pack_writer.hpp: MissionSpec -> mission pack bytes (host only).
#pragma once
#include "sarrt/config.hpp"
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sarrt_host/mission.hpp"

namespace sarrt_host {

/// Pack bytes in 8-byte aligned storage (rt reads packs in place).
struct PackBytes {
  std::vector<std::uint64_t> words;
  std::size_t size = 0;
  const void* data() const { return words.data(); }
  std::uint8_t* bytes() { return reinterpret_cast<std::uint8_t*>(words.data()); }
};

/// Builds the pack: Q pattern and Laplacian entries, per part the P pattern
/// (field cells first, fixed effects last), the fill-reducing ordering of the
/// field block by CHOLMOD (AMD and METIS; spec.ordering picks or keeps the
/// one with less fill), the symbolic factorization (Lp, Li, parent) and the
/// slot maps; then the header and CRC. Throws Error on an invalid spec
/// (sizes, covariate shared by population and detection, capacities of this
/// build's rt/config.hpp, bad priors). Fills *report if non-null.
PackBytes build_pack(const MissionSpec& spec, PackReport* report = nullptr);

/// Reads / writes a pack file (written atomically: sarrt_host/atomic_file.hpp).
/// Throws Error naming the path.
PackBytes read_pack_file(const std::string& path);
void write_pack_file(const std::string& path, const PackBytes& pack);

/// Why `pack` does not fit the capacity profile `cap` (rt/config.hpp:
/// kHostCapacity, kCortexM7Capacity): one sentence per exceeded capacity,
/// naming the value, the limit and its macro; empty if it fits. Throws Error
/// if the pack does not validate in this build.
std::vector<std::string> profile_misfit(const PackBytes& pack, const sarrt::Capacity& cap);

}  // namespace sarrt_host
