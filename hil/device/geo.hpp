// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// hil/device/geo.hpp: the lattice-to-local mapping of the setpoints (device
// code: no heap). The vehicle's local NED frame (PX4/ArduPilot EKF) has its
// origin at the GPS_GLOBAL_ORIGIN the autopilot publishes; the lattice is in
// the mission's projected CRS (UTM on WGS84, EPSG 326zz / 327zz: MissionInfo
// origin_x/origin_y = its south-west corner). A lattice point at (north,
// east) metres from the corner is mapped to local NED by: UTM of the EKF
// origin (Krueger's series to n^3, sub-millimetre within a zone), the grid
// offset, the point scale factor and the rotation by the meridian
// convergence at the origin (about 2 degrees on the bundled map: 140 m at
// 4 km if it were ignored). Without an origin (or another CRS) the mapping
// is the identity: the lattice's south-west corner is the local origin.
#pragma once
#include <cstdint>

#include "sarrt/pack.hpp"

namespace sarrt_hil {

/// Lattice metres (north, east from the south-west corner) -> local NED.
struct LocalFrame {
  bool valid = false;
  double dn = 0, de = 0;   ///< grid offset of the EKF origin from the corner (m)
  double c = 1, s = 0;     ///< cos / sin of the meridian convergence at the origin
  double inv_k = 1;        ///< 1 / point scale factor
};

/// UTM (WGS84) of lat/lon (degrees) in `zone` (1..60), south: false-northing
/// 10,000 km. Also the meridian convergence (radians, positive east of the
/// central meridian) and the point scale factor. False outside |lat| < 84.
bool utm_forward(int zone, bool south, double lat_deg, double lon_deg, double* easting, double* northing,
                 double* convergence, double* scale) noexcept;

/// The frame of a mission for an EKF origin at lat/lon (degrees); invalid
/// (identity) if the mission's CRS is not UTM on WGS84.
LocalFrame local_frame(const sarrt::MissionInfo& m, double lat_deg, double lon_deg) noexcept;

/// Lattice (north, east) metres -> local NED x (north), y (east).
void lattice_to_local(const LocalFrame& f, double north, double east, float* x, float* y) noexcept;

}  // namespace sarrt_hil
