// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/gis.hpp: real maps -> per-cell covariate fractions (host only).
//
// Two inputs, both read through GDAL (C++ API, never hand-written parsing):
//  * GIS rasters in a projected metric CRS: one fraction raster per class, or
//    one categorical land-cover raster with a class table (code -> class);
//  * OpenStreetMap extracts (.osm / .osm.pbf, GDAL's OSM driver), rasterized
//    in process at a fine resolution (default 2 m) by a tag-rule table.
// Either becomes a "fine grid" of per-class coverage in [0,1] per pixel,
// which is area-averaged exactly onto the lattice (docs/model.md 1): the weight
// of a pixel in a cell is |pixel ∩ cell| / |cell|, so windows need not be
// aligned to pixels. The [map] keys of mission.toml are documented in
// precompute/README_map.md. Everything here may allocate and throws Error
// (message names the file and, where it applies, the key).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "sarrt_host/mission.hpp"

namespace sarrt_host {

/// Map classes: the covariate columns made from a map. The first five are
/// the terrain classes B,R,W,F,G of docs/model.md 6 (same order as
/// MissionSpec::terrain); "urban" is other built-up landuse (residential,
/// industrial, ...) outside buildings and roads.
enum MapClass : int { kBuilding = 0, kRoad, kWater, kForest, kField, kUrban };
inline constexpr int kMapClasses = 6;
/// Index of "unmapped" in MapLayers::exclusive (area covered by no class).
inline constexpr int kUnmapped = 6;

/// "building", "road", "water", "forest", "field", "urban"; k = kUnmapped
/// gives "unmapped".
const char* map_class_name(int k);
/// Inverse of map_class_name for the six classes (also accepts "open" for
/// field and "unmapped" -> kUnmapped); -1 if unknown.
int map_class_from_name(const std::string& name);

/// The lattice: a north-up rectangle in a projected metric CRS split into
/// nx x ny cells (cell c = j*nx + i, i east, j north: j = 0 is the south row).
struct LatticeWindow {
  int epsg = 0;                 ///< CRS of the window (0 = the raster's own CRS)
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
  int nx = 0, ny = 0;
  double hx() const { return (xmax - xmin) / nx; }
  double hy() const { return (ymax - ymin) / ny; }
};

/// Rule of the OSM tag table: features of `layer` ("polygons" = GDAL's
/// multipolygons layer, "lines") whose tag `key` has one of `values` (empty
/// or "*" = any value), and none of `except`, are burnt into class `cls`.
/// Lines are buffered to a width (metres): widths[value] if listed, else
/// width_m. Tags not among the layer's fields are looked up in other_tags.
struct OsmRule {
  int cls = kBuilding;
  bool lines = false;
  std::string key;
  std::vector<std::string> values;
  std::vector<std::string> except;
  double width_m = 2.0;
  std::vector<std::pair<std::string, double>> widths;
};

/// The default tag table: equal to the recipe of
/// tools/gis/osm_covariates.sh (see README_map.md for the list).
std::vector<OsmRule> default_osm_rules();
/// The table as TOML ([[map.osm.rules]] array), for docs and overriding.
std::string osm_rules_toml(const std::vector<OsmRule>& rules);

/// How pixels are turned into fractions and terrain.
struct MapOptions {
  /// Exclusive label priority, highest first (the recipe's label.tif:
  /// building > road > water > forest > urban > field). A pixel's area goes
  /// to the classes in this order: class k gets min(f_k, 1 - share taken by
  /// higher ones); for 0/1 masks this is "the highest-priority class wins".
  std::array<int, kMapClasses> priority = {kBuilding, kRoad, kWater, kForest, kUrban, kField};
  /// Map class that unmapped area is counted as (default field), or -1:
  /// kept apart (covariates do not count it; terrain counts it as field).
  int unmapped_as = kField;
  /// Terrain class (0..4 = B,R,W,F,G) of each map class; urban -> field.
  std::array<int, kMapClasses> terrain_of = {0, 1, 2, 3, 4, 4};
  /// Nodata / NaN pixels inside the window: "error" (default), "unmapped"
  /// (counted as unmapped area) or "exclude" (left out of the cell average;
  /// a cell without any valid pixel is an error).
  std::string nodata = "error";
};

/// The map on the lattice. All arrays have nx*ny entries, cell c = j*nx + i.
struct MapLayers {
  LatticeWindow win;            ///< with epsg resolved (0 only if the CRS has no EPSG code)
  std::string wkt;              ///< the lattice CRS
  /// Coverage fraction of each class (classes may overlap, e.g. buildings
  /// inside residential landuse), plus unmapped area if options.unmapped_as.
  std::array<std::vector<double>, kMapClasses> coverage;
  /// Exclusive shares by label priority (sum to 1 per cell), incl. kUnmapped.
  std::array<std::vector<double>, kMapClasses + 1> exclusive;
  /// Terrain B,R,W,F,G from the exclusive shares (sum to 1 per cell).
  std::array<std::vector<double>, 5> terrain;
  /// Fine exclusive label (0..5 = class, 6 = unmapped, 255 = nodata), row 0
  /// north, for the PNG; fine_gt = its GDAL geotransform in the lattice CRS
  /// (after reprojection: the 8x-finer warped grid).
  int fine_w = 0, fine_h = 0;
  std::array<double, 6> fine_gt{};
  std::vector<std::uint8_t> fine_label;
  long nodata_pixels = 0;       ///< nodata/NaN pixels met inside the window
  std::vector<std::string> notes;  ///< warnings worth printing
};

/// A raster band.
struct RasterBand {
  std::string path;
  int band = 1;
};

/// Categorical land cover: code -> map class (or kUnmapped). Codes met in the
/// window but not in the table are an error ("missing classes").
struct ClassRaster {
  RasterBand src;
  std::vector<std::pair<long, int>> table;
};

/// One fraction raster per class (values in [0,1]; percentages 0..100 are
/// rejected). A class with an empty path is zero everywhere (said
/// explicitly in the mission: "zero"); building, road, water, forest and
/// field must be given (path or "zero"), urban may be absent.
struct FractionRasters {
  std::array<RasterBand, kMapClasses> src;
  std::array<bool, kMapClasses> given{};
};

/// OSM input.
struct OsmSource {
  std::string path;
  double fine_m = 2.0;          ///< rasterization pixel (metres, adjusted to divide the window)
  std::vector<OsmRule> rules = default_osm_rules();
};

/// Window given in lon/lat (WGS84): its bounding box in the lattice CRS
/// (densified edges, OGRCoordinateTransformation::TransformBounds).
LatticeWindow window_from_lonlat(double lon_min, double lat_min, double lon_max, double lat_max,
                                 int epsg, int nx, int ny);
/// lon/lat -> map coordinates of `epsg` (and back). Throws on failure.
std::pair<double, double> lonlat_to_map(double lon, double lat, int epsg);
std::pair<double, double> map_to_lonlat(double x, double y, int epsg);
/// UTM zone EPSG (326zz / 327zz) of a lon/lat point.
int utm_epsg_of(double lon, double lat);

/// Raster inputs. win.epsg = 0: the lattice is in the raster's CRS (which
/// must be projected and metric, else Error "geographic CRS without a
/// lattice definition"). win.epsg != raster CRS: the per-class fractions are
/// reprojected with GDAL's warper (average resampling) onto a grid 8x finer
/// than the lattice, then averaged exactly (no longer exact to 1e-6).
/// Throws Error naming the file: unreadable, no CRS, rotated geotransform,
/// window outside the raster, codes missing from the table, nodata pixels
/// (per options.nodata), values outside [0,1].
MapLayers map_from_class_raster(const ClassRaster& src, const LatticeWindow& win,
                                const MapOptions& opt = {});
MapLayers map_from_fraction_rasters(const FractionRasters& src, const LatticeWindow& win,
                                    const MapOptions& opt = {});

/// OSM input: features of the lines and multipolygons layers, reprojected
/// from WGS84 to win.epsg (required, projected), polygons repaired with
/// MakeValid, lines buffered, burnt (pixel centre inside) into one 0/1 mask
/// per class at fine_m, then averaged onto the lattice. Water = polygons OR
/// buffered water lines. Throws Error naming the file: unreadable / not OSM,
/// window outside the extent of the data, no feature of any rule inside.
MapLayers map_from_osm(const OsmSource& src, const LatticeWindow& win, const MapOptions& opt = {});

/// Gaussian bump covariate exp(-|s_c - s0|^2 / (2 w^2)) at cell centres.
std::vector<double> gaussian_bump(const LatticeWindow& win, double x0, double y0, double width_m);

/// Standardizes a column in place: "none", "center" (x - mean), "zscore"
/// ((x - mean) / sd; a constant column is only centred) or "minmax" (to [0,1]).
void standardize_column(std::vector<double>& x, const std::string& how);

/// The hook of the mission parser: reads the [map] table (keys in
/// precompute/README_map.md; paths relative to mission_path's directory),
/// runs the pipeline and fills spec: nx, ny, width_m, height_m, origin_x,
/// origin_y, epsg (when the mission left them 0; else they must agree with
/// the window), terrain, and appends the map covariates (building, road,
/// water, forest, field, urban, then the bumps) to cov_names / cov.
void load_map_covariates(const toml::table& map, const std::string& mission_path, MissionSpec& spec);

/// Same as load_map_covariates but also returns the MapLayers (for sar-map).
MapLayers run_map_table(const toml::table& map, const std::string& mission_path, MissionSpec& spec);

/// Writes a georeferenced Float32 GeoTIFF, one band per column (band
/// description = name; DEFLATE), row 0 north. cols[k] has nx*ny values,
/// cell c = j*nx + i.
void write_covariate_geotiff(const std::string& path, const LatticeWindow& win, const std::string& wkt,
                             const std::vector<std::string>& names,
                             const std::vector<std::vector<double>>& cols);
/// Writes a PNG of the exclusive classes with a colour table (GDAL PNG
/// driver via CreateCopy of a MEM dataset): the fine label if present
/// (downsampled by an integer factor to at most max_px pixels wide), else
/// each cell's largest share. A .aux.xml-free, world-file-free picture.
void write_class_png(const std::string& path, const MapLayers& m, int max_px = 1600);

}  // namespace sarrt_host
