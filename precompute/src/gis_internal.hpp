// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// gis_internal.hpp: pieces shared by the gis_*.cpp files (not installed).
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include "sarrt_host/gis.hpp"
#include "sarrt_host/limits.hpp"

namespace sarrt_host::gis_detail {

/// Per-class coverage on a north-up pixel grid (row 0 north).
struct FineGrid {
  int w = 0, h = 0;
  double x0 = 0, y0 = 0;        ///< west and north edges
  double dx = 0, dy = 0;        ///< pixel size (> 0)
  std::array<std::vector<float>, kMapClasses> f;  ///< empty vector = class absent (0)
  std::vector<std::uint8_t> valid;  ///< empty = all valid; 0 = excluded (nodata, "exclude")
  std::vector<std::uint8_t> nodata; ///< empty or 1 = nodata pixel (label 255 in the picture)
};

/// Exact area average of the fine grid onto the lattice + exclusive shares,
/// terrain and (if keep_label) the fine label. `what` names the source in errors.
MapLayers aggregate(const FineGrid& g, const LatticeWindow& win, const MapOptions& opt,
                    bool keep_label, const std::string& what);

/// EPSG:code with the traditional x=east (lon), y=north (lat) axis order.
OGRSpatialReference srs_from_epsg(int epsg, const std::string& what);
/// EPSG code of a CRS (0 if none identified).
int epsg_of(const OGRSpatialReference& srs);
/// Throws unless the CRS is projected with metre units.
void require_metric(const OGRSpatialReference& srs, const std::string& what);

struct GdalDatasetCloser {
  void operator()(GDALDataset* d) const { if (d) GDALClose(d); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, GdalDatasetCloser>;

/// GDALAllRegister once.
void ensure_gdal();
/// Last CPL error message or "".
std::string cpl_msg();

}  // namespace sarrt_host::gis_detail
