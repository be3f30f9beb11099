// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// gis_output.cpp: covariate rasters as a georeferenced GeoTIFF (for QGIS)
// and a PNG picture of the map classes (colour table, GDAL PNG driver).
#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "gis_internal.hpp"
#include "sarrt_host/atomic_file.hpp"

namespace sarrt_host {
using namespace gis_detail;

void write_covariate_geotiff(const std::string& path, const LatticeWindow& win, const std::string& wkt,
                             const std::vector<std::string>& names,
                             const std::vector<std::vector<double>>& cols) {
  ensure_gdal();
  const std::size_t n = static_cast<std::size_t>(win.nx) * win.ny;
  if (cols.empty() || names.size() != cols.size())
    throw Error(fmt::format("{}: need one name per column (and at least one column)", path));
  for (const auto& c : cols)
    if (c.size() != n) throw Error(fmt::format("{}: column size {} != nx*ny = {}", path, c.size(), n));
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!drv) throw Error(path + ": GDAL has no GTiff driver");
  const char* co[] = {"COMPRESS=DEFLATE", "INTERLEAVE=BAND", nullptr};
  write_atomically(path, [&](const std::string& file) {
    CPLErrorReset();
    DatasetPtr ds(drv->Create(file.c_str(), win.nx, win.ny, static_cast<int>(cols.size()), GDT_Float32,
                              const_cast<char**>(co)));
    if (!ds) throw Error(fmt::format("{}: cannot create GeoTIFF{}", path, cpl_msg()));
    double gt[6] = {win.xmin, win.hx(), 0, win.ymax, 0, -win.hy()};
    ds->SetGeoTransform(gt);
    if (!wkt.empty()) {
      ds->SetProjection(wkt.c_str());
    } else if (win.epsg > 0) {
      const OGRSpatialReference s = srs_from_epsg(win.epsg, path);
      ds->SetSpatialRef(&s);
    }
    std::vector<float> row(n);
    for (std::size_t k = 0; k < cols.size(); ++k) {
      // Raster row 0 is north: lattice row j = ny-1.
      for (int r = 0; r < win.ny; ++r)
        for (int i = 0; i < win.nx; ++i)
          row[static_cast<std::size_t>(r) * win.nx + i] =
              static_cast<float>(cols[k][static_cast<std::size_t>(win.ny - 1 - r) * win.nx + i]);
      GDALRasterBand* b = ds->GetRasterBand(static_cast<int>(k) + 1);
      b->SetDescription(names[k].c_str());
      if (b->RasterIO(GF_Write, 0, 0, win.nx, win.ny, row.data(), win.nx, win.ny, GDT_Float32, 0, 0,
                      nullptr) != CE_None)
        throw Error(fmt::format("{}: write failed{}", path, cpl_msg()));
    }
    ds->SetMetadataItem("SARRT_CELL_ORDER", "cell c = j*nx + i, i east, j north (raster row 0 = j ny-1)");
    ds->SetMetadataItem("SARRT_ATTRIBUTION", "map data: (c) OpenStreetMap contributors, ODbL 1.0, if from OSM");
    ds->FlushCache();
    ds.reset();  // closes the file: everything written before the rename
    if (CPLGetLastErrorType() >= CE_Failure) throw Error(fmt::format("{}: write failed{}", path, cpl_msg()));
  });
}

void write_class_png(const std::string& path, const MapLayers& m, int max_px) {
  ensure_gdal();
  int w = 0, h = 0;
  std::vector<std::uint8_t> img;
  if (!m.fine_label.empty() && m.fine_w > 0) {
    // Integer downsampling by majority vote over factor x factor blocks.
    const int f = std::max(1, (m.fine_w + max_px - 1) / std::max(1, max_px));
    w = m.fine_w / f;
    h = m.fine_h / f;
    img.assign(static_cast<std::size_t>(w) * h, 255);
    for (int r = 0; r < h; ++r)
      for (int cidx = 0; cidx < w; ++cidx) {
        int count[256] = {0};
        for (int a = 0; a < f; ++a)
          for (int b = 0; b < f; ++b)
            ++count[m.fine_label[static_cast<std::size_t>(r * f + a) * m.fine_w + cidx * f + b]];
        img[static_cast<std::size_t>(r) * w + cidx] =
            static_cast<std::uint8_t>(std::max_element(count, count + 256) - count);
      }
  } else {
    // Cells: the class of largest exclusive share, each cell drawn s x s.
    const int s = std::max(1, max_px / std::max(1, m.win.nx));
    w = m.win.nx * s;
    h = m.win.ny * s;
    img.resize(static_cast<std::size_t>(w) * h);
    for (int r = 0; r < h; ++r)
      for (int x = 0; x < w; ++x) {
        const std::size_t c = static_cast<std::size_t>(m.win.ny - 1 - r / s) * m.win.nx + x / s;
        int best = kUnmapped;
        for (int k = 0; k <= kUnmapped; ++k)
          if (m.exclusive[k][c] > m.exclusive[best][c]) best = k;
        img[static_cast<std::size_t>(r) * w + x] = static_cast<std::uint8_t>(best);
      }
  }
  if (w < 1 || h < 1) throw Error(path + ": nothing to draw");
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDriver* png = GetGDALDriverManager()->GetDriverByName("PNG");
  if (!png) throw Error(path + ": GDAL has no PNG driver");
  DatasetPtr ds(mem->Create("", w, h, 1, GDT_Byte, nullptr));
  GDALRasterBand* b = ds->GetRasterBand(1);
  if (b->RasterIO(GF_Write, 0, 0, w, h, img.data(), w, h, GDT_Byte, 0, 0, nullptr) != CE_None)
    throw Error(path + ": MEM write failed" + cpl_msg());
  // building, road, water, forest, field, urban, unmapped; 255 nodata.
  const short colours[7][3] = {{200, 30, 30},  {90, 90, 90},    {40, 110, 220}, {30, 120, 40},
                               {225, 210, 120}, {240, 160, 150}, {255, 255, 255}};
  GDALColorTable ct;
  for (int k = 0; k < 256; ++k) {
    GDALColorEntry e{0, 0, 0, 255};
    if (k < 7) e = {colours[k][0], colours[k][1], colours[k][2], 255};
    ct.SetColorEntry(k, &e);
  }
  b->SetColorTable(&ct);
  b->SetColorInterpretation(GCI_PaletteIndex);
  CPLErrorReset();
  CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", "NO");
  write_atomically(path, [&](const std::string& file) {
    DatasetPtr out(png->CreateCopy(file.c_str(), ds.get(), FALSE, nullptr, nullptr, nullptr));
    const bool ok = out != nullptr;
    out.reset();  // closes the file before the rename
    if (!ok || CPLGetLastErrorType() >= CE_Failure) {
      CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", nullptr);
      throw Error(fmt::format("{}: cannot write PNG{}", path, cpl_msg()));
    }
  });
  CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", nullptr);
}

}  // namespace sarrt_host
