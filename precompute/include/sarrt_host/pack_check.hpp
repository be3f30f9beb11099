// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/pack_check.hpp: the device's own checks on a pack before a
// host tool writes it (host only).
#pragma once
#include "sarrt_host/pack_writer.hpp"

namespace sarrt_host {

/// Runs sarrt::validate_pack and a trial sarrt::init (both parts bound, the
/// prior posterior computed) on `pack`, the same calls a device makes.
/// Returns if both succeed. Otherwise throws Error naming the cause: the
/// pack's suspects are neutralized one at a time in a copy (each covariate
/// column set to 0; each fixed effect's prior set to N(0, 1); each part's
/// field prior to rho0 = a quarter of the region's longer side, sigma0 = 1,
/// with the initial theta that goes with it) and the first whose
/// neutralization makes the runtime accept the pack is named with its
/// mission-file key and value (e.g. "covariate 'elev': |x| up to 1e+05 at
/// cell (3, 0)", "population.intercept: prior sd 5000"); if none does, the
/// runtime's status alone. O(pack) per trial; the trials run only on failure.
void check_pack(const PackBytes& pack);

}  // namespace sarrt_host
