// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Lattice-to-local mapping (see geo.hpp). Device code: no heap.
#include "geo.hpp"

#include <cmath>

namespace sarrt_hil {

bool utm_forward(int zone, bool south, double lat_deg, double lon_deg, double* easting, double* northing,
                 double* convergence, double* scale) noexcept {
  if (zone < 1 || zone > 60 || !(std::fabs(lat_deg) < 84.0) || !std::isfinite(lon_deg)) return false;
  constexpr double kPi = 3.14159265358979323846;
  constexpr double a = 6378137.0, f = 1.0 / 298.257223563, k0 = 0.9996;
  const double n = f / (2.0 - f), n2 = n * n, n3 = n2 * n;
  const double A = a / (1.0 + n) * (1.0 + n2 / 4.0 + n2 * n2 / 64.0);
  const double al[3] = {n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0, 13.0 * n2 / 48.0 - 3.0 * n3 / 5.0, 61.0 * n3 / 240.0};
  const double phi = lat_deg * kPi / 180.0;
  double dl = (lon_deg - (zone * 6.0 - 183.0)) * kPi / 180.0;
  if (dl > kPi) dl -= 2 * kPi;
  if (dl < -kPi) dl += 2 * kPi;
  const double e2n = 2.0 * std::sqrt(n) / (1.0 + n);  // the eccentricity e
  const double t = std::sinh(std::atanh(std::sin(phi)) - e2n * std::atanh(e2n * std::sin(phi)));
  const double xi = std::atan2(t, std::cos(dl)), eta = std::atanh(std::sin(dl) / std::sqrt(1.0 + t * t));
  double x = xi, y = eta, sp = 1.0, tp = 0.0;  // sigma', tau' for convergence and scale
  for (int j = 1; j <= 3; ++j) {
    const double a2 = 2.0 * j;
    x += al[j - 1] * std::sin(a2 * xi) * std::cosh(a2 * eta);
    y += al[j - 1] * std::cos(a2 * xi) * std::sinh(a2 * eta);
    sp += a2 * al[j - 1] * std::cos(a2 * xi) * std::cosh(a2 * eta);
    tp += a2 * al[j - 1] * std::sin(a2 * xi) * std::sinh(a2 * eta);
  }
  *easting = 500000.0 + k0 * A * y;
  *northing = (south ? 10000000.0 : 0.0) + k0 * A * x;
  // Krueger: convergence and point scale from the series' derivatives.
  const double gp = std::atan(tp / sp), gpp = std::atan(t / std::sqrt(1.0 + t * t) * std::tan(dl));
  *convergence = gp + gpp;
  const double sph = std::sin(phi), e2 = e2n * e2n;
  const double kp =
      std::sqrt(1.0 - e2 * sph * sph) / std::cos(phi) / std::sqrt(t * t + std::cos(dl) * std::cos(dl));
  *scale = k0 * A / a * std::sqrt(sp * sp + tp * tp) * kp;
  return true;
}

LocalFrame local_frame(const sarrt::MissionInfo& m, double lat_deg, double lon_deg) noexcept {
  LocalFrame f;
  const bool north = m.epsg >= 32601 && m.epsg <= 32660, south = m.epsg >= 32701 && m.epsg <= 32760;
  if (!north && !south) return f;
  const int zone = static_cast<int>(m.epsg % 100);
  double e = 0, n = 0, g = 0, k = 1;
  if (!utm_forward(zone, south, lat_deg, lon_deg, &e, &n, &g, &k) || !(k > 0.9)) return f;
  f.valid = true;
  f.dn = n - m.origin_y;
  f.de = e - m.origin_x;
  f.c = std::cos(g);
  f.s = std::sin(g);
  f.inv_k = 1.0 / k;
  return f;
}

void lattice_to_local(const LocalFrame& f, double north, double east, float* x, float* y) noexcept {
  if (!f.valid) {
    *x = static_cast<float>(north);
    *y = static_cast<float>(east);
    return;
  }
  // Grid vector from the EKF origin, to ground metres, rotated from grid
  // north to true north (grid north is clockwise of true north by gamma).
  const double gn = (north - f.dn) * f.inv_k, ge = (east - f.de) * f.inv_k;
  *x = static_cast<float>(gn * f.c - ge * f.s);
  *y = static_cast<float>(gn * f.s + ge * f.c);
}

}  // namespace sarrt_hil
