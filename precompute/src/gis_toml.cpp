// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// gis_toml.cpp: the [map] table of mission.toml -> MapLayers -> MissionSpec
// (lattice, terrain, covariate columns, bumps). Keys: precompute/README_map.md.
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "gis_internal.hpp"

namespace sarrt_host {
using namespace gis_detail;

namespace {

struct Ctx {
  std::string file;  // mission file
  std::string where(const std::string& key) const { return fmt::format("{}: [map] {}", file, key); }
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
    throw Error(where(key) + ": " + msg);
  }
};

const std::string kKnownKeys[] = {"source", "path", "band", "epsg", "window", "window_lonlat", "nx", "ny",
                                  "cell_m", "unmapped_as", "nodata", "priority", "covariates", "columns",
                                  "standardize", "terrain_of", "classes", "fractions", "osm", "bumps"};

std::string str_key(const toml::table& t, const std::string& key, const std::string& def, const Ctx& c,
                    const std::string& prefix = "") {
  const toml::node* n = t.get(key);
  if (!n) return def;
  if (!n->is_string()) c.fail(prefix + key, "must be a string");
  return n->as_string()->get();
}

double num_key(const toml::node& n, const std::string& key, const Ctx& c) {
  if (n.is_integer()) return static_cast<double>(n.as_integer()->get());
  if (n.is_floating_point()) return n.as_floating_point()->get();
  c.fail(key, "must be a number");
}

bool opt_num(const toml::table& t, const std::string& key, double& out, const Ctx& c,
             const std::string& prefix = "") {
  const toml::node* n = t.get(key);
  if (!n) return false;
  out = num_key(*n, prefix + key, c);
  return true;
}

int int_key(const toml::table& t, const std::string& key, int def, const Ctx& c) {
  const toml::node* n = t.get(key);
  if (!n) return def;
  if (!n->is_integer()) c.fail(key, "must be an integer");
  return static_cast<int>(n->as_integer()->get());
}

std::vector<double> num_array(const toml::table& t, const std::string& key, std::size_t len, const Ctx& c) {
  const toml::node* n = t.get(key);
  if (!n) return {};
  const toml::array* a = n->as_array();
  if (!a || a->size() != len) c.fail(key, fmt::format("must be an array of {} numbers", len));
  std::vector<double> v;
  for (const toml::node& e : *a) v.push_back(num_key(e, key, c));
  return v;
}

std::vector<std::string> str_array(const toml::node& n, const std::string& key, const Ctx& c) {
  const toml::array* a = n.as_array();
  if (!a) c.fail(key, "must be an array of strings");
  std::vector<std::string> v;
  for (const toml::node& e : *a) {
    if (!e.is_string()) c.fail(key, "must be an array of strings");
    v.push_back(e.as_string()->get());
  }
  return v;
}

int class_of(const std::string& name, const std::string& key, const Ctx& c, bool allow_unmapped = false) {
  const int k = map_class_from_name(name);
  if (k < 0 || (k == kUnmapped && !allow_unmapped))
    c.fail(key, fmt::format("unknown class \"{}\" (building, road, water, forest, field, urban{})", name,
                            allow_unmapped ? ", unmapped" : ""));
  return k;
}

std::string resolve(const std::string& mission_path, const std::string& p) {
  namespace fs = std::filesystem;
  const fs::path q(p);
  if (q.is_absolute() || mission_path.empty()) return p;
  return (fs::path(mission_path).parent_path() / q).lexically_normal().string();
}

std::vector<OsmRule> parse_rules(const toml::node& n, const std::string& key, const Ctx& c) {
  const toml::array* a = n.as_array();
  if (!a) c.fail(key, "must be an array of tables ([[map.osm.rules]])");
  std::vector<OsmRule> out;
  for (const toml::node& e : *a) {
    const toml::table* t = e.as_table();
    if (!t) c.fail(key, "must be an array of tables");
    OsmRule r;
    r.cls = class_of(str_key(*t, "class", "", c, key + "."), key + ".class", c);
    const std::string layer = str_key(*t, "layer", "polygons", c, key + ".");
    if (layer != "polygons" && layer != "lines") c.fail(key + ".layer", "must be \"polygons\" or \"lines\"");
    r.lines = layer == "lines";
    r.key = str_key(*t, "key", "", c, key + ".");
    if (r.key.empty()) c.fail(key + ".key", "missing");
    if (const toml::node* v = t->get("values")) r.values = str_array(*v, key + ".values", c);
    if (const toml::node* v = t->get("except")) r.except = str_array(*v, key + ".except", c);
    opt_num(*t, "width_m", r.width_m, c, key + ".");
    if (const toml::node* w = t->get("widths")) {
      const toml::table* wt = w->as_table();
      if (!wt) c.fail(key + ".widths", "must be a table value = metres");
      for (const auto& [k, v] : *wt) r.widths.emplace_back(std::string(k.str()), num_key(v, key + ".widths", c));
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

MapLayers run_map_table(const toml::table& map, const std::string& mission_path, MissionSpec& spec) {
  const Ctx c{mission_path.empty() ? std::string("mission") : mission_path};
  for (const auto& [k, v] : map) {
    bool known = false;
    for (const std::string& s : kKnownKeys) known = known || s == k.str();
    if (!known) c.fail(std::string(k.str()), "unknown key (see precompute/README_map.md)");
  }
  const std::string source = str_key(map, "source", "", c);
  if (source != "osm" && source != "classes" && source != "fractions")
    c.fail("source", "must be \"osm\", \"classes\" or \"fractions\"");

  MapOptions opt;
  const std::string un = str_key(map, "unmapped_as", "field", c);
  opt.unmapped_as = un == "none" ? -1 : class_of(un, "unmapped_as", c);
  opt.nodata = str_key(map, "nodata", "error", c);
  if (opt.nodata != "error" && opt.nodata != "unmapped" && opt.nodata != "exclude")
    c.fail("nodata", "must be \"error\", \"unmapped\" or \"exclude\"");
  if (const toml::node* p = map.get("priority")) {
    const auto names = str_array(*p, "priority", c);
    if (names.size() != kMapClasses) c.fail("priority", "must list the six classes once each");
    std::array<bool, kMapClasses> seen{};
    for (int r = 0; r < kMapClasses; ++r) {
      const int k = class_of(names[r], "priority", c);
      if (seen[k]) c.fail("priority", "lists a class twice");
      seen[k] = true;
      opt.priority[r] = k;
    }
  }
  if (const toml::node* t = map.get("terrain_of")) {
    if (!t->is_table()) c.fail("terrain_of", "must be a table class = terrain class");
    for (const auto& [k, v] : *t->as_table()) {
      const int from = class_of(std::string(k.str()), "terrain_of", c);
      if (!v.is_string()) c.fail("terrain_of", "values must be strings");
      const int to = class_of(v.as_string()->get(), "terrain_of", c);
      if (to >= 5) c.fail("terrain_of", "terrain must be building, road, water, forest or field");
      opt.terrain_of[from] = to;
    }
  }

  // Lattice window: [map] window / window_lonlat, else the mission's lattice.
  LatticeWindow win;
  win.epsg = int_key(map, "epsg", spec.epsg, c);
  int map_nx = int_key(map, "nx", 0, c), map_ny = int_key(map, "ny", 0, c);
  const auto w = num_array(map, "window", 4, c);
  const auto wl = num_array(map, "window_lonlat", 4, c);
  if (!w.empty() && !wl.empty()) c.fail("window", "give window or window_lonlat, not both");
  if (!w.empty()) {
    win.xmin = w[0]; win.ymin = w[1]; win.xmax = w[2]; win.ymax = w[3];
    if (source == "osm" && win.epsg == 0) c.fail("epsg", "needed with window for OSM data (lon/lat)");
  } else if (!wl.empty()) {
    if (win.epsg == 0) {
      if (source != "osm") c.fail("epsg", "needed with window_lonlat (the lattice's metric CRS)");
      win.epsg = utm_epsg_of(0.5 * (wl[0] + wl[2]), 0.5 * (wl[1] + wl[3]));
    }
    const LatticeWindow t = window_from_lonlat(wl[0], wl[1], wl[2], wl[3], win.epsg, 1, 1);
    win.xmin = t.xmin; win.ymin = t.ymin; win.xmax = t.xmax; win.ymax = t.ymax;
  } else if (spec.width_m > 0 && spec.height_m > 0) {
    win.xmin = spec.origin_x; win.ymin = spec.origin_y;
    win.xmax = spec.origin_x + spec.width_m; win.ymax = spec.origin_y + spec.height_m;
  } else {
    c.fail("window", "no lattice window: give window = [xmin, ymin, xmax, ymax] (with epsg) or "
                     "window_lonlat, or the mission's origin/width/height");
  }
  if (!(win.xmax > win.xmin && win.ymax > win.ymin)) c.fail("window", "need xmin < xmax and ymin < ymax");
  double cell = 0;
  if (opt_num(map, "cell_m", cell, c)) {
    if (!(cell > 0)) c.fail("cell_m", "must be > 0");
    // cell_m sets both nx and ny: with either of them given the cells would
    // silently come out non-square (docs/new-map.md).
    if (map_nx != 0 || map_ny != 0)
      c.fail("cell_m", "give either cell_m (square cells, nx and ny from the window) or nx and ny, not both");
    if (map_nx == 0) map_nx = std::max(1, static_cast<int>(std::lround((win.xmax - win.xmin) / cell)));
    if (map_ny == 0) map_ny = std::max(1, static_cast<int>(std::lround((win.ymax - win.ymin) / cell)));
  }
  if (spec.nx && map_nx && spec.nx != map_nx)
    c.fail("nx", fmt::format("{} disagrees with the mission's nx {}", map_nx, spec.nx));
  if (spec.ny && map_ny && spec.ny != map_ny)
    c.fail("ny", fmt::format("{} disagrees with the mission's ny {}", map_ny, spec.ny));
  win.nx = map_nx ? map_nx : spec.nx;
  win.ny = map_ny ? map_ny : spec.ny;
  if (win.nx < 1 || win.ny < 1) c.fail("nx", "lattice size missing: give nx and ny (or cell_m)");
  // Before anything is rasterized for it.
  check_lattice_capacity(win.nx, win.ny, mission_path + ": [map]");
  const double tolm = 1e-6;
  if (spec.width_m > 0 && std::fabs(spec.width_m - (win.xmax - win.xmin)) > tolm)
    c.fail("window", fmt::format("width {} m disagrees with the mission's width_m {}", win.xmax - win.xmin, spec.width_m));
  if (spec.height_m > 0 && std::fabs(spec.height_m - (win.ymax - win.ymin)) > tolm)
    c.fail("window", fmt::format("height {} m disagrees with the mission's height_m {}", win.ymax - win.ymin, spec.height_m));
  if (spec.epsg && win.epsg && spec.epsg != win.epsg)
    c.fail("epsg", fmt::format("EPSG:{} disagrees with the mission's EPSG:{}", win.epsg, spec.epsg));

  MapLayers m;
  if (source == "osm") {
    OsmSource s;
    s.path = resolve(mission_path, str_key(map, "path", "", c));
    if (s.path.empty()) c.fail("path", "missing");
    if (const toml::node* o = map.get("osm")) {
      const toml::table* ot = o->as_table();
      if (!ot) c.fail("osm", "must be a table");
      opt_num(*ot, "fine_m", s.fine_m, c, "osm.");
      if (const toml::node* r = ot->get("rules")) s.rules = parse_rules(*r, "osm.rules", c);
      if (const toml::node* r = ot->get("extra_rules")) {
        auto extra = parse_rules(*r, "osm.extra_rules", c);
        s.rules.insert(s.rules.end(), extra.begin(), extra.end());
      }
    }
    m = map_from_osm(s, win, opt);
  } else if (source == "classes") {
    ClassRaster s;
    s.src.path = resolve(mission_path, str_key(map, "path", "", c));
    if (s.src.path.empty()) c.fail("path", "missing");
    s.src.band = int_key(map, "band", 1, c);
    const toml::node* t = map.get("classes");
    if (!t || !t->is_table()) c.fail("classes", "missing: a table \"code\" = \"class\"");
    for (const auto& [k, v] : *t->as_table()) {
      long code = 0;
      try {
        std::size_t used = 0;
        code = std::stol(std::string(k.str()), &used);
        if (used != k.str().size()) throw std::invalid_argument("x");
      } catch (const std::exception&) {
        c.fail("classes", fmt::format("key \"{}\" is not an integer code", k.str()));
      }
      if (!v.is_string()) c.fail("classes", "values must be class names");
      s.table.emplace_back(code, class_of(v.as_string()->get(), "classes", c, true));
    }
    m = map_from_class_raster(s, win, opt);
  } else {
    FractionRasters s;
    const toml::node* t = map.get("fractions");
    if (!t || !t->is_table()) c.fail("fractions", "missing: a table class = \"path\" | \"zero\"");
    for (const auto& [k, v] : *t->as_table()) {
      const int cls = class_of(std::string(k.str()), "fractions", c);
      s.given[cls] = true;
      if (v.is_string()) {
        const std::string p = v.as_string()->get();
        if (p != "zero") s.src[cls].path = resolve(mission_path, p);
      } else if (v.is_table()) {
        s.src[cls].path = resolve(mission_path, str_key(*v.as_table(), "path", "", c, "fractions."));
        s.src[cls].band = int_key(*v.as_table(), "band", 1, c);
      } else {
        c.fail("fractions", "values must be a path, \"zero\" or {path, band}");
      }
    }
    m = map_from_fraction_rasters(s, win, opt);
  }

  // Covariate columns.
  const std::string kind = str_key(map, "covariates", "coverage", c);
  if (kind != "coverage" && kind != "exclusive") c.fail("covariates", "must be \"coverage\" or \"exclusive\"");
  const std::string stdz = str_key(map, "standardize", "none", c);
  std::vector<int> cols = {kBuilding, kRoad, kWater, kForest, kField, kUrban};
  if (const toml::node* n = map.get("columns")) {
    cols.clear();
    for (const std::string& s : str_array(*n, "columns", c)) cols.push_back(class_of(s, "columns", c));
  }
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;
  for (int k : cols) {
    std::vector<double> v = kind == "coverage" ? m.coverage[k] : m.exclusive[k];
    if (kind == "exclusive" && k == opt.unmapped_as)
      for (std::size_t i = 0; i < v.size(); ++i) v[i] += m.exclusive[kUnmapped][i];
    names.push_back(map_class_name(k));
    values.push_back(std::move(v));
  }
  for (auto& v : values) standardize_column(v, stdz);
  if (const toml::node* b = map.get("bumps")) {
    const toml::array* a = b->as_array();
    if (!a) c.fail("bumps", "must be an array of tables ([[map.bumps]])");
    int idx = 0;
    for (const toml::node& e : *a) {
      ++idx;
      const toml::table* t = e.as_table();
      if (!t) c.fail("bumps", "must be an array of tables");
      const std::string name = str_key(*t, "name", fmt::format("bump{}", idx), c, "bumps.");
      double x = 0, y = 0, lon = 0, lat = 0, wm = 0;
      const bool has_xy = opt_num(*t, "x", x, c, "bumps.") & opt_num(*t, "y", y, c, "bumps.");
      const bool has_ll = opt_num(*t, "lon", lon, c, "bumps.") & opt_num(*t, "lat", lat, c, "bumps.");
      double xm = 0, ym = 0;  // metres east / north of the window's south-west corner
      const bool has_m = opt_num(*t, "x_m", xm, c, "bumps.") & opt_num(*t, "y_m", ym, c, "bumps.");
      if (int(has_xy) + int(has_ll) + int(has_m) != 1)
        c.fail("bumps." + name, "give exactly one of x, y (map CRS), lon, lat, or x_m, y_m (from the south-west corner)");
      if (has_m) {
        x = m.win.xmin + xm;
        y = m.win.ymin + ym;
      }
      if (!opt_num(*t, "width_m", wm, c, "bumps.") || !(wm > 0)) c.fail("bumps." + name + ".width_m", "must be > 0");
      if (has_ll) {
        if (m.win.epsg == 0) c.fail("bumps." + name, "lon/lat needs a lattice with an EPSG code");
        std::tie(x, y) = lonlat_to_map(lon, lat, m.win.epsg);
      }
      std::vector<double> v = gaussian_bump(m.win, x, y, wm);
      standardize_column(v, str_key(*t, "standardize", stdz, c, "bumps."));
      names.push_back(name);
      values.push_back(std::move(v));
    }
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    for (const std::string& old : spec.cov_names)
      if (old == names[k]) c.fail("columns", fmt::format("covariate \"{}\" already defined by the mission", old));
    spec.cov_names.push_back(names[k]);
    spec.cov.push_back(std::move(values[k]));
  }
  spec.nx = m.win.nx;
  spec.ny = m.win.ny;
  if (spec.width_m <= 0) spec.width_m = m.win.xmax - m.win.xmin;
  if (spec.height_m <= 0) spec.height_m = m.win.ymax - m.win.ymin;
  if (spec.origin_x == 0 && spec.origin_y == 0) {
    spec.origin_x = m.win.xmin;
    spec.origin_y = m.win.ymin;
  }
  if (spec.epsg == 0) spec.epsg = m.win.epsg;
  spec.terrain = m.terrain;
  double unmapped = 0;
  for (double v : m.exclusive[kUnmapped]) unmapped += v;
  spec.map_unmapped_share = m.exclusive[kUnmapped].empty() ? 0.0 : unmapped / static_cast<double>(m.exclusive[kUnmapped].size());
  spec.map_source = source;
  spec.map_unmapped_as = opt.unmapped_as >= 0 ? map_class_name(opt.unmapped_as) : "none";
  return m;
}

void load_map_covariates(const toml::table& map, const std::string& mission_path, MissionSpec& spec) {
  (void)run_map_table(map, mission_path, spec);
}

}  // namespace sarrt_host
