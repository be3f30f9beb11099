// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// gis_core.cpp: class names, CRS helpers, the exact area average onto the
// lattice, exclusive shares and terrain, bumps and standardization.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>

#include <cpl_error.h>
#include <fmt/format.h>

#include "gis_internal.hpp"

namespace sarrt_host {

const char* map_class_name(int k) {
  static const char* const names[] = {"building", "road", "water", "forest", "field", "urban", "unmapped"};
  return (k >= 0 && k <= kUnmapped) ? names[k] : "?";
}

int map_class_from_name(const std::string& name) {
  for (int k = 0; k <= kUnmapped; ++k)
    if (name == map_class_name(k)) return k;
  if (name == "open") return kField;
  return -1;
}

namespace gis_detail {

void ensure_gdal() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

std::string cpl_msg() {
  const char* m = CPLGetLastErrorMsg();
  return (m && *m) ? std::string(": ") + m : std::string();
}

OGRSpatialReference srs_from_epsg(int epsg, const std::string& what) {
  ensure_gdal();
  OGRSpatialReference srs;
  if (epsg <= 0 || srs.importFromEPSG(epsg) != OGRERR_NONE)
    throw Error(fmt::format("{}: unknown CRS EPSG:{}", what, epsg));
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return srs;
}

int epsg_of(const OGRSpatialReference& srs) {
  const char* name = srs.GetAuthorityName(nullptr);
  const char* code = srs.GetAuthorityCode(nullptr);
  if (name && code && std::string(name) == "EPSG") return std::atoi(code);
  OGRSpatialReference copy(srs);
  if (copy.AutoIdentifyEPSG() == OGRERR_NONE) {
    name = copy.GetAuthorityName(nullptr);
    code = copy.GetAuthorityCode(nullptr);
    if (name && code && std::string(name) == "EPSG") return std::atoi(code);
  }
  return 0;
}

void require_metric(const OGRSpatialReference& srs, const std::string& what) {
  if (srs.IsGeographic() || !srs.IsProjected())
    throw Error(fmt::format("{}: CRS is geographic (degrees), not a projected metric CRS; give the "
                            "lattice in a metric CRS ([map] epsg = ..., window = [...])", what));
  const double unit = srs.GetLinearUnits();
  if (std::fabs(unit - 1.0) > 1e-9)
    throw Error(fmt::format("{}: CRS linear unit is {} m, not metres", what, unit));
}

namespace {

// For each fine pixel along one axis, the lattice cells it overlaps and the
// overlap length / cell length. Pixel p covers [a0 + p*d, a0 + (p+1)*d] in
// "lattice axis" coordinates t (increasing with the cell index).
struct Spans {
  std::vector<int> start;   // size n+1 (CSR)
  std::vector<int> cell;
  std::vector<double> w;
};

Spans make_spans(int n, double t0, double d, double lo, double h, int ncell) {
  Spans s;
  s.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int p = 0; p < n; ++p) {
    const double a = t0 + p * d, b = a + d;
    const int c0 = std::max(0, static_cast<int>(std::floor((a - lo) / h)));
    const int c1 = std::min(ncell - 1, static_cast<int>(std::floor((b - lo) / h)));
    for (int c = c0; c <= c1; ++c) {
      const double ca = lo + c * h, cb = lo + (c + 1) * h;
      const double ov = std::min(b, cb) - std::max(a, ca);
      if (ov > 1e-12 * h) {
        s.cell.push_back(c);
        s.w.push_back(ov / h);
      }
    }
    s.start[static_cast<std::size_t>(p) + 1] = static_cast<int>(s.cell.size());
  }
  return s;
}

}  // namespace

MapLayers aggregate(const FineGrid& g, const LatticeWindow& win, const MapOptions& opt,
                    bool keep_label, const std::string& what) {
  const int nx = win.nx, ny = win.ny;
  const std::size_t ncell = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  // x: pixel column p -> cell i. y: pixel row q covers y in [y0-(q+1)dy, y0-q dy];
  // in "north index" coordinates (t = y) the row's cell j counts from the south.
  const Spans sx = make_spans(g.w, g.x0, g.dx, win.xmin, win.hx(), nx);
  Spans sy;
  sy.start.assign(static_cast<std::size_t>(g.h) + 1, 0);
  for (int q = 0; q < g.h; ++q) {
    const double b = g.y0 - q * g.dy, a = b - g.dy;
    const Spans one = make_spans(1, a, g.dy, win.ymin, win.hy(), ny);
    sy.cell.insert(sy.cell.end(), one.cell.begin(), one.cell.end());
    sy.w.insert(sy.w.end(), one.w.begin(), one.w.end());
    sy.start[static_cast<std::size_t>(q) + 1] = static_cast<int>(sy.cell.size());
  }
  constexpr int kL = 2 * kMapClasses + 1;  // coverage 0..5, exclusive 6..12
  std::vector<double> acc(ncell * kL, 0.0), wsum(ncell, 0.0);

  MapLayers m;
  m.win = win;
  if (keep_label) {
    m.fine_w = g.w;
    m.fine_h = g.h;
    m.fine_gt = {g.x0, g.dx, 0.0, g.y0, 0.0, -g.dy};
    m.fine_label.assign(static_cast<std::size_t>(g.w) * g.h, 255);
  }
  const int u = opt.unmapped_as;
  double v[kL];
  for (int q = 0; q < g.h; ++q) {
    for (int p = 0; p < g.w; ++p) {
      const std::size_t px = static_cast<std::size_t>(q) * g.w + p;
      if (!g.valid.empty() && !g.valid[px]) continue;
      double taken = 0.0;
      for (int k = 0; k < kMapClasses; ++k) {
        const double f = g.f[k].empty() ? 0.0 : static_cast<double>(g.f[k][px]);
        v[k] = f;
      }
      for (int r = 0; r < kMapClasses; ++r) {
        const int k = opt.priority[r];
        const double share = std::max(0.0, std::min(v[k], 1.0 - taken));
        v[kMapClasses + k] = share;
        taken += share;
      }
      const double rest = std::max(0.0, 1.0 - taken);
      v[2 * kMapClasses] = rest;
      if (u >= 0 && u < kMapClasses) v[u] = std::min(1.0, v[u] + rest);
      if (keep_label && (g.nodata.empty() || !g.nodata[px])) {
        int best = kUnmapped;
        double bv = rest;
        for (int r = 0; r < kMapClasses; ++r) {
          const int k = opt.priority[r];
          if (v[kMapClasses + k] > bv) { bv = v[kMapClasses + k]; best = k; }
        }
        m.fine_label[px] = static_cast<std::uint8_t>(best);
      }
      for (int a = sy.start[q]; a < sy.start[q + 1]; ++a) {
        const std::size_t row = static_cast<std::size_t>(sy.cell[a]) * nx;
        for (int b = sx.start[p]; b < sx.start[p + 1]; ++b) {
          const double wt = sy.w[a] * sx.w[b];
          const std::size_t c = row + sx.cell[b];
          wsum[c] += wt;
          double* dst = &acc[c * kL];
          for (int l = 0; l < kL; ++l) dst[l] += wt * v[l];
        }
      }
    }
  }
  for (auto& c : m.coverage) c.assign(ncell, 0.0);
  for (auto& c : m.exclusive) c.assign(ncell, 0.0);
  for (auto& c : m.terrain) c.assign(ncell, 0.0);
  long empty = 0;
  for (std::size_t c = 0; c < ncell; ++c) {
    if (wsum[c] <= 1e-12) { ++empty; continue; }
    if (g.valid.empty() && wsum[c] < 1.0 - 1e-6)
      throw Error(fmt::format("{}: internal: cell {} only {:.6f} covered by data", what, c, wsum[c]));
    const double inv = 1.0 / wsum[c];
    for (int k = 0; k < kMapClasses; ++k) m.coverage[k][c] = std::min(1.0, acc[c * kL + k] * inv);
    for (int k = 0; k <= kMapClasses; ++k) m.exclusive[k][c] = acc[c * kL + kMapClasses + k] * inv;
    double t[5] = {0, 0, 0, 0, 0};
    for (int k = 0; k < kMapClasses; ++k) t[opt.terrain_of[k]] += m.exclusive[k][c];
    const int tu = (u >= 0 && u < kMapClasses) ? opt.terrain_of[u] : kField;
    t[tu] += m.exclusive[kUnmapped][c];
    const double s = t[0] + t[1] + t[2] + t[3] + t[4];
    for (int k = 0; k < 5; ++k) m.terrain[k][c] = s > 0 ? t[k] / s : (k == kField ? 1.0 : 0.0);
  }
  if (empty > 0)
    throw Error(fmt::format("{}: {} lattice cell(s) contain no valid pixel (all nodata, nodata = "
                            "\"exclude\"); use nodata = \"unmapped\" or another window", what, empty));
  return m;
}

}  // namespace gis_detail

using namespace gis_detail;

std::pair<double, double> lonlat_to_map(double lon, double lat, int epsg) {
  OGRSpatialReference wgs = srs_from_epsg(4326, "lon/lat"), dst = srs_from_epsg(epsg, "lon/lat");
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&wgs, &dst));
  double x = lon, y = lat;
  if (!ct || !ct->Transform(1, &x, &y))
    throw Error(fmt::format("cannot transform lon/lat ({}, {}) to EPSG:{}{}", lon, lat, epsg, cpl_msg()));
  return {x, y};
}

std::pair<double, double> map_to_lonlat(double x, double y, int epsg) {
  OGRSpatialReference wgs = srs_from_epsg(4326, "lon/lat"), src = srs_from_epsg(epsg, "lon/lat");
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&src, &wgs));
  double a = x, b = y;
  if (!ct || !ct->Transform(1, &a, &b))
    throw Error(fmt::format("cannot transform ({}, {}) of EPSG:{} to lon/lat{}", x, y, epsg, cpl_msg()));
  return {a, b};
}

int utm_epsg_of(double lon, double lat) {
  int zone = static_cast<int>(std::floor((lon + 180.0) / 6.0)) + 1;
  zone = std::min(60, std::max(1, zone));
  return (lat >= 0 ? 32600 : 32700) + zone;
}

LatticeWindow window_from_lonlat(double lon_min, double lat_min, double lon_max, double lat_max,
                                 int epsg, int nx, int ny) {
  if (!(lon_min < lon_max && lat_min < lat_max))
    throw Error("window_lonlat: need lon_min < lon_max and lat_min < lat_max");
  OGRSpatialReference wgs = srs_from_epsg(4326, "window_lonlat");
  OGRSpatialReference dst = srs_from_epsg(epsg, "window_lonlat");
  require_metric(dst, fmt::format("window_lonlat (EPSG:{})", epsg));
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&wgs, &dst));
  LatticeWindow w;
  w.epsg = epsg;
  w.nx = nx;
  w.ny = ny;
  if (!ct || !ct->TransformBounds(lon_min, lat_min, lon_max, lat_max, &w.xmin, &w.ymin, &w.xmax,
                                  &w.ymax, 21))
    throw Error(fmt::format("window_lonlat: cannot transform to EPSG:{}{}", epsg, cpl_msg()));
  return w;
}

std::vector<double> gaussian_bump(const LatticeWindow& win, double x0, double y0, double width_m) {
  if (!(width_m > 0)) throw Error("bump: width_m must be > 0");
  std::vector<double> out(static_cast<std::size_t>(win.nx) * win.ny);
  for (int j = 0; j < win.ny; ++j)
    for (int i = 0; i < win.nx; ++i) {
      const double x = win.xmin + (i + 0.5) * win.hx(), y = win.ymin + (j + 0.5) * win.hy();
      const double d2 = (x - x0) * (x - x0) + (y - y0) * (y - y0);
      out[static_cast<std::size_t>(j) * win.nx + i] = std::exp(-d2 / (2.0 * width_m * width_m));
    }
  return out;
}

void standardize_column(std::vector<double>& x, const std::string& how) {
  if (how == "none" || x.empty()) return;
  const double n = static_cast<double>(x.size());
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / n;
  if (how == "center") {
    for (double& v : x) v -= mean;
  } else if (how == "zscore") {
    double ss = 0;
    for (double v : x) ss += (v - mean) * (v - mean);
    const double sd = std::sqrt(ss / n);
    for (double& v : x) v = sd > 1e-12 ? (v - mean) / sd : v - mean;
  } else if (how == "minmax") {
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    const double a = *lo, r = *hi - *lo;
    for (double& v : x) v = r > 1e-12 ? (v - a) / r : 0.0;
  } else {
    throw Error(fmt::format("standardize: unknown \"{}\" (none, center, zscore, minmax)", how));
  }
}

}  // namespace sarrt_host
