// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// gis_raster.cpp: GIS rasters (categorical land cover + class table, or one
// fraction raster per class) -> per-class coverage on the source pixels ->
// exact area average onto the lattice (gis_core.cpp). Reprojection, when the
// lattice CRS differs from the raster's, goes through GDALReprojectImage.
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include <gdalwarper.h>
#include <fmt/format.h>

#include "gis_internal.hpp"

namespace sarrt_host {
using namespace gis_detail;

namespace {

struct OpenRaster {
  DatasetPtr ds;
  std::array<double, 6> gt{};
  OGRSpatialReference srs;
  std::string path;
};

OpenRaster open_raster(const RasterBand& b) {
  ensure_gdal();
  OpenRaster r;
  r.path = b.path;
  CPLErrorReset();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  r.ds.reset(static_cast<GDALDataset*>(GDALOpenEx(b.path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY,
                                                  nullptr, nullptr, nullptr)));
  CPLPopErrorHandler();
  if (!r.ds) throw Error(fmt::format("{}: cannot open as a raster{}", b.path, cpl_msg()));
  if (b.band < 1 || b.band > r.ds->GetRasterCount())
    throw Error(fmt::format("{}: band {} requested, the raster has {}", b.path, b.band,
                            r.ds->GetRasterCount()));
  if (r.ds->GetGeoTransform(r.gt.data()) != CE_None)
    throw Error(fmt::format("{}: raster has no geotransform (not georeferenced)", b.path));
  if (r.gt[2] != 0.0 || r.gt[4] != 0.0 || !(r.gt[1] > 0) || !(r.gt[5] < 0))
    throw Error(fmt::format("{}: rotated or south-up geotransform is not supported; run gdalwarp "
                            "first", b.path));
  const OGRSpatialReference* s = r.ds->GetSpatialRef();
  if (!s || s->IsEmpty()) throw Error(fmt::format("{}: raster has no CRS", b.path));
  r.srs = *s;
  r.srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return r;
}

// Pixel block of the raster that covers [xmin,xmax] x [ymin,ymax] (its CRS).
struct Block {
  int c0, r0, w, h;
};

Block block_for(const OpenRaster& r, double xmin, double ymin, double xmax, double ymax, int margin) {
  const int W = r.ds->GetRasterXSize(), H = r.ds->GetRasterYSize();
  const double ex0 = r.gt[0], ex1 = r.gt[0] + W * r.gt[1];
  const double ey1 = r.gt[3], ey0 = r.gt[3] + H * r.gt[5];
  const double tol = 1e-6 * std::max(r.gt[1], -r.gt[5]);
  if (xmin < ex0 - tol || xmax > ex1 + tol || ymin < ey0 - tol || ymax > ey1 + tol)
    throw Error(fmt::format("{}: window x {:.3f}..{:.3f}, y {:.3f}..{:.3f} is outside the raster "
                            "(x {:.3f}..{:.3f}, y {:.3f}..{:.3f})", r.path, xmin, xmax, ymin, ymax,
                            ex0, ex1, ey0, ey1));
  const double fc0 = (xmin - r.gt[0]) / r.gt[1], fc1 = (xmax - r.gt[0]) / r.gt[1];
  const double fr0 = (ymax - r.gt[3]) / r.gt[5], fr1 = (ymin - r.gt[3]) / r.gt[5];
  int c0 = static_cast<int>(std::floor(fc0 + 1e-9)) - margin;
  int c1 = static_cast<int>(std::ceil(fc1 - 1e-9)) + margin;
  int r0 = static_cast<int>(std::floor(fr0 + 1e-9)) - margin;
  int r1 = static_cast<int>(std::ceil(fr1 - 1e-9)) + margin;
  c0 = std::max(0, c0); r0 = std::max(0, r0);
  c1 = std::min(W, std::max(c1, c0 + 1)); r1 = std::min(H, std::max(r1, r0 + 1));
  return {c0, r0, c1 - c0, r1 - r0};
}

std::vector<double> read_block(const OpenRaster& r, int band, const Block& b, long* nodata) {
  GDALRasterBand* bd = r.ds->GetRasterBand(band);
  std::vector<double> buf(static_cast<std::size_t>(b.w) * b.h);
  if (bd->RasterIO(GF_Read, b.c0, b.r0, b.w, b.h, buf.data(), b.w, b.h, GDT_Float64, 0, 0, nullptr) !=
      CE_None)
    throw Error(fmt::format("{}: read error{}", r.path, cpl_msg()));
  int has = 0;
  const double nd = bd->GetNoDataValue(&has);
  long n = 0;
  for (double& v : buf)
    if (std::isnan(v) || (has && v == nd)) { v = std::nan(""); ++n; }
  *nodata = n;
  return buf;
}

// Resolve the lattice CRS against the raster's; returns true if they differ.
bool resolve_crs(const OpenRaster& r, LatticeWindow& win, OGRSpatialReference& lat_srs) {
  if (win.epsg == 0) {
    require_metric(r.srs, r.path + " (no lattice epsg given, so the lattice is in the raster's CRS)");
    lat_srs = r.srs;
    win.epsg = epsg_of(r.srs);
    return false;
  }
  lat_srs = srs_from_epsg(win.epsg, r.path);
  require_metric(lat_srs, fmt::format("{}: lattice EPSG:{}", r.path, win.epsg));
  return !r.srs.IsSame(&lat_srs);
}

void check_window(const LatticeWindow& w, const std::string& what) {
  if (w.nx < 1 || w.ny < 1 || !(w.xmax > w.xmin) || !(w.ymax > w.ymin))
    throw Error(fmt::format("{}: bad lattice window (nx {}, ny {}, x {}..{}, y {}..{})", what, w.nx,
                            w.ny, w.xmin, w.xmax, w.ymin, w.ymax));
}

// Nodata policy on a fine grid whose nodata pixels are flagged in g.nodata.
void apply_nodata(FineGrid& g, long n, long total, const MapOptions& opt, const std::string& path,
                  std::vector<std::string>& notes, bool reprojecting) {
  if (n == 0) { g.nodata.clear(); return; }
  const std::string count = fmt::format("{} of {} pixels ({:.3f} %) around the window are nodata or NaN",
                                        n, total, 100.0 * n / total);
  if (opt.nodata == "error")
    throw Error(fmt::format("{}: {}; set [map] nodata = \"unmapped\" (count them as unmapped area) "
                            "or \"exclude\" (leave them out of the cell averages)", path, count));
  if (opt.nodata == "unmapped") {
    notes.push_back(fmt::format("{}: {}; counted as unmapped area", path, count));
  } else if (opt.nodata == "exclude") {
    if (reprojecting)
      throw Error(fmt::format("{}: {}; nodata = \"exclude\" is not supported with reprojection", path, count));
    g.valid.assign(g.nodata.size(), 1);
    for (std::size_t i = 0; i < g.nodata.size(); ++i) g.valid[i] = g.nodata[i] ? 0 : 1;
    notes.push_back(fmt::format("{}: {}; left out of the cell averages", path, count));
  } else {
    throw Error(fmt::format("{}: nodata = \"{}\" unknown (error, unmapped, exclude)", path, opt.nodata));
  }
  for (auto& f : g.f)
    if (!f.empty())
      for (std::size_t i = 0; i < f.size(); ++i)
        if (g.nodata[i]) f[i] = 0.0f;
}

// Reprojects the fine grid (in src_srs) onto an 8x finer grid of the lattice.
FineGrid reproject(const FineGrid& g, const OGRSpatialReference& src_srs, const LatticeWindow& win,
                   const OGRSpatialReference& dst_srs, const std::string& path) {
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  DatasetPtr src(mem->Create("", g.w, g.h, kMapClasses, GDT_Float32, nullptr));
  const double sgt[6] = {g.x0, g.dx, 0, g.y0, 0, -g.dy};
  src->SetGeoTransform(const_cast<double*>(sgt));
  src->SetSpatialRef(&src_srs);
  std::vector<float> zero(static_cast<std::size_t>(g.w) * g.h, 0.0f);
  for (int k = 0; k < kMapClasses; ++k) {
    std::vector<float> v = g.f[k].empty() ? zero : g.f[k];
    if (src->GetRasterBand(k + 1)->RasterIO(GF_Write, 0, 0, g.w, g.h, v.data(), g.w, g.h, GDT_Float32,
                                            0, 0, nullptr) != CE_None)
      throw Error(path + ": MEM write failed" + cpl_msg());
  }
  const int os = 8;
  FineGrid d;
  d.w = win.nx * os;
  d.h = win.ny * os;
  d.x0 = win.xmin;
  d.y0 = win.ymax;
  d.dx = win.hx() / os;
  d.dy = win.hy() / os;
  DatasetPtr dst(mem->Create("", d.w, d.h, kMapClasses, GDT_Float32, nullptr));
  const double dgt[6] = {d.x0, d.dx, 0, d.y0, 0, -d.dy};
  dst->SetGeoTransform(const_cast<double*>(dgt));
  dst->SetSpatialRef(&dst_srs);
  char *swkt = nullptr, *dwkt = nullptr;
  src_srs.exportToWkt(&swkt);
  dst_srs.exportToWkt(&dwkt);
  const CPLErr e = GDALReprojectImage(src.get(), swkt, dst.get(), dwkt, GRA_Average, 0.0, 0.125,
                                      nullptr, nullptr, nullptr);
  CPLFree(swkt);
  CPLFree(dwkt);
  if (e != CE_None) throw Error(path + ": reprojection failed" + cpl_msg());
  for (int k = 0; k < kMapClasses; ++k) {
    if (g.f[k].empty()) continue;
    d.f[k].resize(static_cast<std::size_t>(d.w) * d.h);
    if (dst->GetRasterBand(k + 1)->RasterIO(GF_Read, 0, 0, d.w, d.h, d.f[k].data(), d.w, d.h,
                                            GDT_Float32, 0, 0, nullptr) != CE_None)
      throw Error(path + ": MEM read failed" + cpl_msg());
  }
  return d;
}

// Shared driver: `fill` turns the raster block into per-class coverage.
template <class Fill>
MapLayers run_raster(const OpenRaster& r, LatticeWindow win, const MapOptions& opt, Fill fill) {
  check_window(win, r.path);
  check_lattice_capacity(win.nx, win.ny, r.path);  // before reprojecting or aggregating
  OGRSpatialReference lat_srs;
  const bool differ = resolve_crs(r, win, lat_srs);
  double bx0 = win.xmin, by0 = win.ymin, bx1 = win.xmax, by1 = win.ymax;
  if (differ) {
    std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&lat_srs, &r.srs));
    if (!ct || !ct->TransformBounds(win.xmin, win.ymin, win.xmax, win.ymax, &bx0, &by0, &bx1, &by1, 21))
      throw Error(fmt::format("{}: cannot transform the window to the raster's CRS{}", r.path, cpl_msg()));
  }
  const Block b = block_for(r, bx0, by0, bx1, by1, differ ? 2 : 0);
  FineGrid g;
  g.w = b.w;
  g.h = b.h;
  g.x0 = r.gt[0] + b.c0 * r.gt[1];
  g.y0 = r.gt[3] + b.r0 * r.gt[5];
  g.dx = r.gt[1];
  g.dy = -r.gt[5];
  g.nodata.assign(static_cast<std::size_t>(b.w) * b.h, 0);
  const long nnd = fill(b, g);
  std::vector<std::string> notes;
  apply_nodata(g, nnd, static_cast<long>(b.w) * b.h, opt, r.path, notes, differ);
  MapLayers m;
  if (differ) {
    const FineGrid d = reproject(g, r.srs, win, lat_srs, r.path);
    m = aggregate(d, win, opt, true, r.path);
    notes.push_back(fmt::format("{}: reprojected to EPSG:{} (average resampling onto {} m pixels)",
                                r.path, win.epsg, d.dx));
  } else {
    m = aggregate(g, win, opt, true, r.path);
  }
  char* wkt = nullptr;
  lat_srs.exportToWkt(&wkt);
  m.wkt = wkt ? wkt : "";
  CPLFree(wkt);
  m.nodata_pixels = nnd;
  m.notes = std::move(notes);
  return m;
}

}  // namespace

MapLayers map_from_class_raster(const ClassRaster& src, const LatticeWindow& win, const MapOptions& opt) {
  const OpenRaster r = open_raster(src.src);
  if (src.table.empty()) throw Error(fmt::format("{}: empty class table", src.src.path));
  std::unordered_map<long, int> table;
  for (const auto& [code, cls] : src.table) {
    if (cls < 0 || cls > kUnmapped)
      throw Error(fmt::format("{}: class table: code {} has no valid class", src.src.path, code));
    table[code] = cls;
  }
  return run_raster(r, win, opt, [&](const Block& b, FineGrid& g) {
    long nnd = 0;
    const std::vector<double> v = read_block(r, src.src.band, b, &nnd);
    for (int k = 0; k < kMapClasses; ++k) g.f[k].assign(v.size(), 0.0f);
    std::map<long, long> missing;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (std::isnan(v[i])) { g.nodata[i] = 1; continue; }
      const long code = std::lround(v[i]);
      const auto it = table.find(code);
      if (it == table.end() || std::fabs(v[i] - static_cast<double>(code)) > 1e-9) {
        ++missing[code];
        continue;
      }
      if (it->second < kMapClasses) g.f[it->second][i] = 1.0f;
    }
    if (!missing.empty()) {
      std::string list;
      int shown = 0;
      for (const auto& [code, n] : missing) {
        if (shown++ == 10) { list += ", ..."; break; }
        list += fmt::format("{}{} ({} pixels)", list.empty() ? "" : ", ", code, n);
      }
      throw Error(fmt::format("{}: missing classes: codes in the window not in the class table "
                              "([map.classes]): {}", src.src.path, list));
    }
    return nnd;
  });
}

MapLayers map_from_fraction_rasters(const FractionRasters& src, const LatticeWindow& win,
                                    const MapOptions& opt) {
  std::string missing;
  for (int k = 0; k < kMapClasses; ++k)
    if (!src.given[k] && k != kUrban) missing += std::string(missing.empty() ? "" : ", ") + map_class_name(k);
  if (!missing.empty())
    throw Error(fmt::format("[map.fractions]: missing classes: {} (give a raster path or \"zero\")", missing));
  int first = -1;
  for (int k = 0; k < kMapClasses; ++k)
    if (src.given[k] && !src.src[k].path.empty()) { first = k; break; }
  if (first < 0) throw Error("[map.fractions]: every class is \"zero\"; give at least one raster");
  std::array<std::unique_ptr<OpenRaster>, kMapClasses> rs;
  const OpenRaster& ref = *(rs[first] = std::make_unique<OpenRaster>(open_raster(src.src[first])));
  for (int k = 0; k < kMapClasses; ++k) {
    if (k == first || !src.given[k] || src.src[k].path.empty()) continue;
    rs[k] = std::make_unique<OpenRaster>(open_raster(src.src[k]));
    const OpenRaster& o = *rs[k];
    bool same = o.ds->GetRasterXSize() == ref.ds->GetRasterXSize() &&
                o.ds->GetRasterYSize() == ref.ds->GetRasterYSize() && o.srs.IsSame(&ref.srs);
    for (int t = 0; t < 6; ++t) same = same && std::fabs(o.gt[t] - ref.gt[t]) <= 1e-9 * (1 + std::fabs(ref.gt[t]));
    if (!same)
      throw Error(fmt::format("{}: fraction rasters must share one grid (size, geotransform, CRS) with {}",
                              o.path, ref.path));
  }
  return run_raster(ref, win, opt, [&](const Block& b, FineGrid& g) {
    long nnd = 0;
    for (int k = 0; k < kMapClasses; ++k) {
      if (!rs[k]) continue;
      long n = 0;
      const std::vector<double> v = read_block(*rs[k], src.src[k].band, b, &n);
      g.f[k].resize(v.size());
      long bad = 0;
      double badv = 0;
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (std::isnan(v[i])) { g.nodata[i] = 1; g.f[k][i] = 0.0f; continue; }
        if (v[i] < -1e-6 || v[i] > 1.0 + 1e-6) { ++bad; badv = v[i]; }
        g.f[k][i] = static_cast<float>(std::min(1.0, std::max(0.0, v[i])));
      }
      if (bad > 0)
        throw Error(fmt::format("{}: {} pixels outside [0,1] (e.g. {}); fraction rasters hold "
                                "fractions, not percentages", rs[k]->path, bad, badv));
    }
    for (std::uint8_t f : g.nodata) nnd += f;
    return nnd;
  });
}

}  // namespace sarrt_host
