// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// pack_problem.hpp: the committed test packs (tests/data/packs/, made by
// tools/make_test_packs from tests/data/missions/) and the dense oracle's
// problem read back from a validated pack, so that the rt tests on them need
// no CHOLMOD, GDAL or pack writer and run on every target.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dense_laplace.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/pack.hpp"

namespace sarrt_test {

/// A pack file's bytes in 8-byte aligned storage.
struct PackFile {
  std::vector<std::uint64_t> words;
  std::size_t size = 0;
  const void* data() const { return words.data(); }
  unsigned char* bytes() { return reinterpret_cast<unsigned char*>(words.data()); }
};

/// tests/data/packs/NAME.sarpack, read once per process (ADD_FAILURE and an
/// empty pack if it cannot be read).
const PackFile& committed_pack(const std::string& name);

/// The dense problem of model part `part` of a validated pack with the data
/// of `d`: lattice and cell size from MissionInfo, design X from the fixed
/// effects' covariate columns, their priors, the PC prior of PartInfo
/// (p_rho <= 0: none), the visited cells of `d`.
DenseProblem dense_problem_from_pack(const sarrt::PackView& v, int part, const sarrt::PartData& d);

}  // namespace sarrt_test
