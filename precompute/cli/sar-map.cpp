// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-map: runs the map pipeline of a mission's [map] table (or of flags)
// and writes the covariate rasters (GeoTIFF), the terrain fractions and
// explore minutes per cell (GeoTIFF) and a PNG of the map classes. See precompute/README_map.md.
//
//   sar-map data/missions/bayreuth.toml -o out/bayreuth
//   sar-map --osm data/maps/kotka_karhula_fi_2019.osm.pbf --epsg 32635
//           --window 496200 6709400 498280 6711480 --nx 26 --ny 26 -o out/kotka
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <array>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/cli.hpp"
#include "sarrt_host/gis.hpp"
#include "sarrt_host/mission.hpp"
#include <fstream>
#include <nlohmann/json.hpp>
#include "sarrt_host/limits.hpp"
#include "sarrt_host/atomic_file.hpp"

namespace {

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sarrt_host;
  CLI::App app{"sar-map: real map (OSM extract or GIS raster) -> covariate rasters + class picture"};
  std::string mission, osm, out = "map_out";
  int epsg = 0, nx = 0, ny = 0;
  std::vector<double> window;
  double fine_m = 2.0;
  std::string unmapped = "field";
  bool print_rules = false, no_png = false;
  capture_defaults(app);
  app.add_option("mission", mission, "mission.toml with a [map] table");
  app.add_option("--osm", osm, "OSM extract (.osm/.osm.pbf) instead of a mission file");
  app.add_option("--epsg", epsg, "lattice CRS (projected, metric) for --osm");
  app.add_option("--window", window, "xmin ymin xmax ymax in --epsg")->expected(4);
  app.add_option("--nx", nx, "cells east")->check(within(1, 65535));
  app.add_option("--ny", ny, "cells north")->check(within(1, 65535));
  app.add_option("--fine-m", fine_m, "OSM rasterization pixel (m)")->check(above(0.0, 1000.0));
  app.add_option("--unmapped-as", unmapped, "class of unmapped area (field, ..., none)");
  app.add_option("-o,--out", out, "output prefix: <out>_covariates.tif, <out>_terrain.tif, <out>_classes.png");
  app.add_flag("--print-rules", print_rules, "print the default OSM tag table as TOML and exit");
  app.add_flag("--no-png", no_png, "skip the PNG");
  apply_cli_conventions(app, "sar-map");
  CLI11_PARSE(app, argc, argv);

  if (print_rules) {
    std::cout << osm_rules_toml(default_osm_rules());
    return 0;
  }
  try {
    toml::table map;
    std::string mission_path;
    if (!mission.empty()) {
      toml::table doc;
      try {
        doc = toml::parse_file(mission);
      } catch (const toml::parse_error& e) {
        throw Error(fmt::format("{}: {}", mission, e.description()));
      }
      const toml::table* m = doc["map"].as_table();
      if (!m) throw Error(mission + ": no [map] table");
      map = *m;
      mission_path = mission;
    } else if (!osm.empty()) {
      if (window.size() != 4 || epsg == 0 || nx < 1 || ny < 1)
        throw Error("--osm needs --epsg, --window xmin ymin xmax ymax, --nx and --ny");
      map.insert("source", "osm");
      map.insert("path", std::filesystem::absolute(osm).string());
      map.insert("epsg", epsg);
      map.insert("window", toml::array{window[0], window[1], window[2], window[3]});
      map.insert("nx", nx);
      map.insert("ny", ny);
      map.insert("unmapped_as", unmapped);
      map.insert("osm", toml::table{{"fine_m", fine_m}});
    } else {
      throw Error("give a mission file or --osm (see --help)");
    }
    MissionSpec spec;
    const auto t0 = std::chrono::steady_clock::now();
    const MapLayers m = run_map_table(map, mission_path, spec);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const std::string& n : m.notes) std::cerr << "note: " << n << "\n";
    std::printf("lattice %d x %d, EPSG:%d, x %.1f..%.1f, y %.1f..%.1f (cells %.2f x %.2f m); map %.2f s\n",
                m.win.nx, m.win.ny, m.win.epsg, m.win.xmin, m.win.xmax, m.win.ymin, m.win.ymax,
                m.win.hx(), m.win.hy(), secs);
    std::printf("%-10s %9s %9s\n", "class", "coverage", "exclusive");
    for (int k = 0; k <= kUnmapped; ++k)
      std::printf("%-10s %9.4f %9.4f\n", map_class_name(k), k < kMapClasses ? mean(m.coverage[k]) : 0.0,
                  mean(m.exclusive[k]));
    const char* tn[5] = {"B", "R", "W", "F", "G"};
    std::printf("terrain");
    for (int k = 0; k < 5; ++k) std::printf("  %s %.4f", tn[k], mean(spec.terrain[k]));
    std::printf("\ncovariates:");
    for (std::size_t k = 0; k < spec.cov_names.size(); ++k)
      std::printf(" %s %.4f", spec.cov_names[k].c_str(), mean(spec.cov[k]));
    std::printf("\n");

    const std::filesystem::path prefix(out);
    if (prefix.has_parent_path()) std::filesystem::create_directories(prefix.parent_path());
    write_covariate_geotiff(out + "_covariates.tif", m.win, m.wkt, spec.cov_names, spec.cov);
    // Explore minutes per cell T_c = sum_k terrain_k(c) bT_k (docs/model.md 6), with
    // the mission's [terrain.explore_minutes] or the defaults.
    std::array<double, 5> bt = spec.explore_min;
    toml::table doc;
    if (!mission.empty()) doc = toml::parse_file(mission);
    if (const toml::table* e = doc["terrain"]["explore_minutes"].as_table()) {
      const char* keys[5] = {"building", "road", "water", "forest", "field"};
      for (int k = 0; k < 5; ++k)
        if (auto v = (*e)[keys[k]].value<double>()) bt[k] = *v;
    }
    std::vector<std::vector<double>> tcols(spec.terrain.begin(), spec.terrain.end());
    tcols.emplace_back(tcols[0].size(), 0.0);
    for (std::size_t c = 0; c < tcols[5].size(); ++c)
      for (int k = 0; k < 5; ++k) tcols[5][c] += tcols[k][c] * bt[k];
    std::printf("explore time: mean %.3f min per cell, total %.1f min\n", mean(tcols[5]),
                mean(tcols[5]) * static_cast<double>(tcols[5].size()));
    write_covariate_geotiff(out + "_terrain.tif", m.win, m.wkt,
                            {"terrain_B", "terrain_R", "terrain_W", "terrain_F", "terrain_G", "explore_min"},
                            tcols);
    std::printf("wrote %s_covariates.tif, %s_terrain.tif", out.c_str(), out.c_str());
    if (!no_png) {
      write_class_png(out + "_classes.png", m);
      // Sidecar for tools/plot_maps.py --classes: the picture's extent, CRS,
      // class colours and the attribution its data need (docs/new-map.md).
      nlohmann::json j;
      j["png"] = std::filesystem::path(out + "_classes.png").filename().string();
      j["mission"] = mission.empty() ? std::string() : doc["name"].value_or(std::filesystem::path(mission).stem().string());
      j["data_file"] = std::filesystem::path(map["path"].value_or(std::string())).filename().string();
      j["epsg"] = m.win.epsg;
      j["window"] = {m.win.xmin, m.win.ymin, m.win.xmax, m.win.ymax};
      j["nx"] = m.win.nx, j["ny"] = m.win.ny;
      j["hx"] = m.win.hx(), j["hy"] = m.win.hy();
      const std::string src = map["source"].value_or(std::string());
      j["source"] = src;
      j["attribution"] = src == "osm" ? "\u00a9 OpenStreetMap contributors" : "";
      j["unmapped_share"] = mean(m.exclusive[kUnmapped]);
      // Colours as in write_class_png (gis_output.cpp), 255 = nodata (black).
      j["classes"] = nlohmann::json::array();
      const char* colour[7] = {"#c81e1e", "#5a5a5a", "#286edc", "#1e7828", "#e1d278", "#f0a096", "#ffffff"};
      for (int k = 0; k <= kUnmapped; ++k) j["classes"].push_back({{"name", map_class_name(k)}, {"colour", colour[k]}});
      sarrt_host::write_file_atomic(out + "_classes.json", j.dump(1) + "\n");
      std::printf(", %s_classes.png (+ .json; annotated: tools/plot_maps.py --classes %s_classes.json)", out.c_str(),
                  out.c_str());
    }
    std::printf("\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sar-map: %s\n", sarrt_host::failure_message(e, argc, argv).c_str());
    return 1;
  }
  return 0;
}
