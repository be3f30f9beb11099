// sarrt_host/pack_writer.hpp: MissionSpec -> mission pack bytes (host only).
#pragma once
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

}  // namespace sarrt_host
