// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// gis_osm.cpp: OpenStreetMap extract -> 0/1 class masks at a fine
// resolution (GDAL OSM driver, OGR reprojection + MakeValid + Buffer,
// GDALRasterizeGeometries into a MEM dataset) -> exact area average onto
// the lattice (gis_core.cpp). The default tag table equals the recipe
// tools/gis/osm_covariates.sh, so the two can be compared cell by cell.
#include <fstream>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include <gdal_alg.h>
#include <ogrsf_frmts.h>
#include <fmt/format.h>

#include "gis_internal.hpp"

namespace sarrt_host {
using namespace gis_detail;

std::vector<OsmRule> default_osm_rules() {
  std::vector<OsmRule> r;
  auto poly = [&](int cls, std::string key, std::vector<std::string> values,
                  std::vector<std::string> except = {}) {
    OsmRule x;
    x.cls = cls;
    x.key = std::move(key);
    x.values = std::move(values);
    x.except = std::move(except);
    r.push_back(std::move(x));
  };
  poly(kBuilding, "building", {}, {"no"});
  poly(kForest, "landuse", {"forest"});
  poly(kForest, "natural", {"wood", "scrub"});
  poly(kWater, "natural", {"water", "bay"});
  poly(kWater, "landuse", {"reservoir", "basin"});
  poly(kWater, "waterway", {"riverbank"});
  poly(kWater, "water", {});
  poly(kField, "landuse", {"farmland", "meadow", "grass", "farmyard", "orchard", "vineyard", "allotments",
                           "village_green", "greenfield", "recreation_ground", "plant_nursery"});
  poly(kField, "natural", {"grassland", "heath", "wetland", "bare_rock", "scree", "sand"});
  poly(kField, "leisure", {"park", "pitch", "golf_course", "common"});
  poly(kUrban, "landuse", {"residential", "industrial", "commercial", "retail", "railway", "construction",
                           "cemetery", "brownfield", "garages", "greenhouse_horticulture"});
  OsmRule road;
  road.cls = kRoad;
  road.lines = true;
  road.key = "highway";
  road.except = {"proposed", "construction", "platform", "raceway", "elevator", "bus_stop"};
  road.width_m = 2.0;
  for (const char* v : {"motorway", "trunk"}) road.widths.emplace_back(v, 14.0);
  for (const char* v : {"primary", "secondary"}) road.widths.emplace_back(v, 10.0);
  for (const char* v : {"tertiary", "motorway_link", "trunk_link", "primary_link", "secondary_link"})
    road.widths.emplace_back(v, 8.0);
  for (const char* v : {"residential", "unclassified", "living_street", "road", "tertiary_link"})
    road.widths.emplace_back(v, 6.0);
  for (const char* v : {"service", "track"}) road.widths.emplace_back(v, 4.0);
  r.push_back(road);
  OsmRule wl;
  wl.cls = kWater;
  wl.lines = true;
  wl.key = "waterway";
  wl.values = {"river", "canal", "stream", "ditch", "drain"};
  wl.width_m = 2.0;
  wl.widths = {{"river", 20.0}, {"canal", 8.0}};
  r.push_back(wl);
  return r;
}

std::string osm_rules_toml(const std::vector<OsmRule>& rules) {
  auto list = [](const std::vector<std::string>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}\"{}\"", i ? ", " : "", v[i]);
    return s + "]";
  };
  std::string out;
  for (const OsmRule& r : rules) {
    out += "[[map.osm.rules]]\n";
    out += fmt::format("class = \"{}\"\nlayer = \"{}\"\nkey = \"{}\"\n", map_class_name(r.cls),
                       r.lines ? "lines" : "polygons", r.key);
    if (!r.values.empty()) out += "values = " + list(r.values) + "\n";
    if (!r.except.empty()) out += "except = " + list(r.except) + "\n";
    if (r.lines) {
      out += fmt::format("width_m = {}\n", r.width_m);
      if (!r.widths.empty()) {
        out += "widths = { ";
        for (std::size_t i = 0; i < r.widths.size(); ++i)
          out += fmt::format("{}{} = {}", i ? ", " : "", r.widths[i].first, r.widths[i].second);
        out += " }\n";
      }
    }
    out += "\n";
  }
  return out;
}

namespace {

// Tag access on one OSM layer: a field of that name, else other_tags
// ("k"=>"v","k2"=>"v2", the OSM driver's HSTORE text).
class TagReader {
 public:
  explicit TagReader(OGRLayer* layer) : defn_(layer->GetLayerDefn()) {
    other_ = defn_->GetFieldIndex("other_tags");
  }
  bool get(const OGRFeature& f, const std::string& key, std::string& value) {
    auto it = idx_.find(key);
    if (it == idx_.end()) it = idx_.emplace(key, defn_->GetFieldIndex(key.c_str())).first;
    if (it->second >= 0) {
      if (!f.IsFieldSetAndNotNull(it->second)) return false;
      value = f.GetFieldAsString(it->second);
      return true;
    }
    if (other_ < 0 || !f.IsFieldSetAndNotNull(other_)) return false;
    const std::string tags = f.GetFieldAsString(other_);
    const std::string pat = "\"" + key + "\"=>\"";
    for (std::size_t pos = tags.find(pat); pos != std::string::npos; pos = tags.find(pat, pos + 1)) {
      if (pos != 0 && tags[pos - 1] != ',') continue;
      value.clear();
      for (std::size_t i = pos + pat.size(); i < tags.size() && tags[i] != '"'; ++i) {
        if (tags[i] == '\\' && i + 1 < tags.size()) ++i;
        value += tags[i];
      }
      return true;
    }
    return false;
  }

 private:
  OGRFeatureDefn* defn_;
  int other_ = -1;
  std::map<std::string, int> idx_;
};

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// Width (metres) if the rule matches, 0 for a polygon match, -1 no match.
double match(const OsmRule& r, TagReader& tags, const OGRFeature& f) {
  std::string v;
  if (!tags.get(f, r.key, v)) return -1;
  const bool any = r.values.empty() || contains(r.values, "*");
  if (!any && !contains(r.values, v)) return -1;
  if (contains(r.except, v)) return -1;
  if (!r.lines) return 0;
  for (const auto& [val, w] : r.widths)
    if (val == v) return w;
  return r.width_m;
}

using GeomPtr = std::unique_ptr<OGRGeometry>;

// A truncated extract must be reported as such (GDAL's OSM driver reads what
// is there and stops quietly). .osm.pbf: walk the file blocks (4-byte
// big-endian BlobHeader length, BlobHeader with datasize = field 3, then the
// blob) and check that the last one ends exactly at the end of the file.
// .osm (XML): the file must end with the closing </osm> tag.
void check_osm_complete(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // GDAL reports it
  in.seekg(0, std::ios::end);
  const std::uint64_t size = static_cast<std::uint64_t>(in.tellg());
  auto ends_with = [&](const std::string& suf) {
    return path.size() >= suf.size() && path.compare(path.size() - suf.size(), suf.size(), suf) == 0;
  };
  if (ends_with(".osm")) {
    const std::uint64_t tail = std::min<std::uint64_t>(size, 4096);
    std::string t(tail, '\0');
    in.seekg(static_cast<std::streamoff>(size - tail));
    in.read(&t[0], static_cast<std::streamsize>(tail));
    if (t.find("</osm>") == std::string::npos)
      throw Error(fmt::format("{}: truncated OSM XML extract (no closing </osm> tag in its last {} bytes)", path, tail));
    return;
  }
  if (!ends_with(".pbf")) return;
  std::uint64_t off = 0;
  int block = 0;
  while (off < size) {
    unsigned char len4[4];
    in.seekg(static_cast<std::streamoff>(off));
    if (size - off < 4 || !in.read(reinterpret_cast<char*>(len4), 4))
      throw Error(fmt::format("{}: truncated OSM extract: block {} at byte {} is cut off (file size {} bytes)", path,
                              block, off, size));
    const std::uint64_t hlen = (std::uint64_t{len4[0]} << 24) | (std::uint64_t{len4[1]} << 16) |
                               (std::uint64_t{len4[2]} << 8) | len4[3];
    if (hlen == 0 || hlen > 64 * 1024)
      throw Error(fmt::format("{}: not an OSM PBF file (block {} at byte {} has a header of {} bytes)", path, block,
                              off, hlen));
    if (off + 4 + hlen > size)
      throw Error(fmt::format("{}: truncated OSM extract: the header of block {} at byte {} ends past the end of "
                              "the file ({} bytes)", path, block, off, size));
    std::string h(hlen, '\0');
    in.read(&h[0], static_cast<std::streamsize>(hlen));
    // BlobHeader: find field 3 (datasize, varint); skip fields 1 and 2 (length-delimited).
    std::uint64_t datasize = 0;
    bool found = false;
    std::size_t k = 0;
    auto varint = [&](std::uint64_t* v) {
      *v = 0;
      for (int shift = 0; k < h.size() && shift < 64; shift += 7) {
        const unsigned char b = static_cast<unsigned char>(h[k++]);
        *v |= std::uint64_t{b & 0x7fu} << shift;
        if ((b & 0x80u) == 0) return true;
      }
      return false;
    };
    while (k < h.size()) {
      std::uint64_t key = 0, v = 0;
      if (!varint(&key)) break;
      if ((key & 7) == 0) {
        if (!varint(&v)) break;
        if ((key >> 3) == 3) datasize = v, found = true;
      } else if ((key & 7) == 2) {
        if (!varint(&v) || v > h.size() - k) break;
        k += static_cast<std::size_t>(v);
      } else {
        break;
      }
    }
    if (!found)
      throw Error(fmt::format("{}: not an OSM PBF file (block {} at byte {} has no data size)", path, block, off));
    if (off + 4 + hlen + datasize > size)
      throw Error(fmt::format("{}: truncated OSM extract: block {} at byte {} needs {} bytes, the file ends after {} "
                              "(download it again)", path, block, off, 4 + hlen + datasize, size - off));
    off += 4 + hlen + datasize;
    ++block;
  }
}


}  // namespace

MapLayers map_from_osm(const OsmSource& src, const LatticeWindow& win0, const MapOptions& opt) {
  ensure_gdal();
  LatticeWindow win = win0;
  const std::string& path = src.path;
  if (win.nx < 1 || win.ny < 1 || !(win.xmax > win.xmin) || !(win.ymax > win.ymin))
    throw Error(fmt::format("{}: bad lattice window", path));
  check_lattice_capacity(win.nx, win.ny, path);  // before rasterizing
  if (win.epsg <= 0)
    throw Error(fmt::format("{}: OSM data are lon/lat (geographic); the lattice needs a projected "
                            "metric CRS ([map] epsg = ...)", path));
  const OGRSpatialReference dst = srs_from_epsg(win.epsg, path);
  require_metric(dst, fmt::format("{}: lattice EPSG:{}", path, win.epsg));
  const OGRSpatialReference wgs = srs_from_epsg(4326, path);
  if (!(src.fine_m > 0)) throw Error(fmt::format("{}: fine_m must be > 0", path));
  for (const OsmRule& r : src.rules)
    if (r.cls < 0 || r.cls >= kMapClasses || r.key.empty())
      throw Error(fmt::format("{}: OSM rule with bad class or empty key", path));

  check_osm_complete(path);
  const char* drivers[] = {"OSM", nullptr};
  CPLErrorReset();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  DatasetPtr ds(static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, drivers, nullptr, nullptr)));
  CPLPopErrorHandler();
  if (!ds) throw Error(fmt::format("{}: cannot open as an OpenStreetMap extract (.osm/.osm.pbf){}", path, cpl_msg()));

  // Prefilter box in lon/lat: the window plus a margin for buffered lines.
  double max_w = 0;
  for (const OsmRule& r : src.rules) {
    max_w = std::max(max_w, r.width_m);
    for (const auto& w : r.widths) max_w = std::max(max_w, w.second);
  }
  const double margin = 50.0 + max_w;
  std::unique_ptr<OGRCoordinateTransformation> to_ll(OGRCreateCoordinateTransformation(&dst, &wgs));
  std::unique_ptr<OGRCoordinateTransformation> to_map(OGRCreateCoordinateTransformation(&wgs, &dst));
  double wx0, wy0, wx1, wy1, fx0, fy0, fx1, fy1;
  if (!to_ll || !to_map ||
      !to_ll->TransformBounds(win.xmin, win.ymin, win.xmax, win.ymax, &wx0, &wy0, &wx1, &wy1, 21) ||
      !to_ll->TransformBounds(win.xmin - margin, win.ymin - margin, win.xmax + margin, win.ymax + margin,
                              &fx0, &fy0, &fx1, &fy1, 21))
    throw Error(fmt::format("{}: cannot transform the window to lon/lat{}", path, cpl_msg()));
  OGREnvelope filter;
  filter.MinX = fx0; filter.MinY = fy0; filter.MaxX = fx1; filter.MaxY = fy1;

  std::array<std::vector<GeomPtr>, kMapClasses> geoms;
  OGREnvelope extent;
  long nfeat = 0, nrepair = 0;
  std::map<OGRLayer*, TagReader> readers;
  ds->ResetReading();
  // GEOS validity warnings (self-intersections of OSM rings) are expected:
  // those polygons are repaired and counted, not printed.
  CPLPushErrorHandler(CPLQuietErrorHandler);
  struct PopHandler {
    ~PopHandler() { CPLPopErrorHandler(); }
  } pop;
  for (;;) {
    OGRLayer* layer = nullptr;
    std::unique_ptr<OGRFeature> f(ds->GetNextFeature(&layer, nullptr, nullptr, nullptr));
    if (!f) break;
    const OGRGeometry* g = f->GetGeometryRef();
    if (!g || g->IsEmpty()) continue;
    OGREnvelope env;
    g->getEnvelope(&env);
    extent.Merge(env);
    const std::string lname = layer->GetName();
    const bool lines = lname == "lines";
    if (!lines && lname != "multipolygons") continue;
    if (!env.Intersects(filter)) continue;
    auto rit = readers.find(layer);
    if (rit == readers.end()) rit = readers.emplace(layer, TagReader(layer)).first;
    std::array<double, kMapClasses> width;
    width.fill(-1);
    bool any = false;
    for (const OsmRule& r : src.rules) {
      if (r.lines != lines || width[r.cls] >= 0) continue;
      const double w = match(r, rit->second, *f);
      if (w >= 0) { width[r.cls] = w; any = true; }
    }
    if (!any) continue;
    GeomPtr base(g->clone());
    if (base->transform(to_map.get()) != OGRERR_NONE) continue;
    if (!lines && !base->IsValid()) {
      GeomPtr fixed(base->MakeValid());
      if (!fixed) continue;
      base = std::move(fixed);
      ++nrepair;
    }
    ++nfeat;
    for (int k = 0; k < kMapClasses; ++k) {
      if (width[k] < 0) continue;
      if (lines) {
        if (width[k] <= 0) continue;
        GeomPtr b(base->Buffer(width[k] / 2.0, 8));
        if (b && !b->IsEmpty()) geoms[k].push_back(std::move(b));
      } else {
        geoms[k].emplace_back(base->clone());
      }
    }
  }
  CPLErrorReset();
  if (!extent.IsInit())
    throw Error(fmt::format("{}: no features (empty or not an OSM extract)", path));
  const double tol = 1e-7;
  if (wx0 < extent.MinX - tol || wx1 > extent.MaxX + tol || wy0 < extent.MinY - tol || wy1 > extent.MaxY + tol)
    throw Error(fmt::format("{}: window (lon {:.5f}..{:.5f}, lat {:.5f}..{:.5f}) is outside the data "
                            "(lon {:.5f}..{:.5f}, lat {:.5f}..{:.5f})", path, wx0, wx1, wy0, wy1,
                            extent.MinX, extent.MaxX, extent.MinY, extent.MaxY));
  if (nfeat == 0)
    throw Error(fmt::format("{}: no feature inside the window matches any tag rule", path));

  // Fine 0/1 masks (pixel centre inside, as gdal_rasterize's default).
  FineGrid fg;
  fg.w = std::max(1, static_cast<int>(std::lround((win.xmax - win.xmin) / src.fine_m)));
  fg.h = std::max(1, static_cast<int>(std::lround((win.ymax - win.ymin) / src.fine_m)));
  if (static_cast<double>(fg.w) * fg.h > 4.0e8)
    throw Error(fmt::format("{}: fine grid {} x {} too large; raise fine_m", path, fg.w, fg.h));
  fg.x0 = win.xmin;
  fg.y0 = win.ymax;
  fg.dx = (win.xmax - win.xmin) / fg.w;
  fg.dy = (win.ymax - win.ymin) / fg.h;
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  DatasetPtr ras(mem->Create("", fg.w, fg.h, 1, GDT_Byte, nullptr));
  double gt[6] = {fg.x0, fg.dx, 0, fg.y0, 0, -fg.dy};
  ras->SetGeoTransform(gt);
  ras->SetSpatialRef(&dst);
  GDALRasterBand* band = ras->GetRasterBand(1);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(fg.w) * fg.h);
  for (int k = 0; k < kMapClasses; ++k) {
    if (geoms[k].empty()) continue;
    band->Fill(0);
    std::vector<OGRGeometryH> hs;
    for (const GeomPtr& g : geoms[k]) hs.push_back(OGRGeometry::ToHandle(g.get()));
    const std::vector<double> burn(hs.size(), 1.0);
    int bands[1] = {1};
    if (GDALRasterizeGeometries(GDALDataset::ToHandle(ras.get()), 1, bands, static_cast<int>(hs.size()),
                                hs.data(), nullptr, nullptr, burn.data(), nullptr, nullptr,
                                nullptr) != CE_None)
      throw Error(fmt::format("{}: rasterizing {} failed{}", path, map_class_name(k), cpl_msg()));
    if (band->RasterIO(GF_Read, 0, 0, fg.w, fg.h, buf.data(), fg.w, fg.h, GDT_Byte, 0, 0, nullptr) != CE_None)
      throw Error(fmt::format("{}: MEM read failed{}", path, cpl_msg()));
    fg.f[k].assign(buf.begin(), buf.end());
  }
  MapLayers m = aggregate(fg, win, opt, true, path);
  char* wkt = nullptr;
  dst.exportToWkt(&wkt);
  m.wkt = wkt ? wkt : "";
  CPLFree(wkt);
  m.notes.push_back(fmt::format("{}: {} features burnt ({} polygons repaired), fine grid {} x {} of "
                                "{:.3f} x {:.3f} m", path, nfeat, nrepair, fg.w, fg.h, fg.dx, fg.dy));
  return m;
}

}  // namespace sarrt_host
