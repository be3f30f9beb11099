// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/mission_toml.hpp: mission.toml -> MissionSpec (host only).
//
// The schema is documented with a full example in precompute/README.md.
// Covariates come from a [map] table (GIS/OSM, sarrt_host/gis.hpp), a CSV
// file (one row per cell: i, j, then named columns; path relative to the
// mission file) and synthetic Gaussian bumps, in that order. Every error is
// a sarrt_host::Error whose message starts with "<file>:" and names the key
// (or the CSV line): missing keys, wrong types, unknown keys, unknown
// covariates, a covariate in both population and detection, bad sizes.
#pragma once
#include <string>

#include "sarrt_host/mission.hpp"

namespace sarrt_host {

/// Parses the mission file at `path` (and the files it names).
MissionSpec parse_mission_file(const std::string& path);

/// Parses mission TOML text; `path` names it in messages and anchors the
/// relative paths of the files it names.
MissionSpec parse_mission_string(const std::string& text, const std::string& path);

}  // namespace sarrt_host
