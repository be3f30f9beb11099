// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Tests of precompute's map pipeline (gis.hpp): synthetic GeoTIFFs written
// here with GDAL (exact fractions), the OSM path on the Kotka extract against
// the gdal-tools recipe (tests/data/kotka_recipe_26x26.csv, made by
// tests/data/make_gis_reference.sh), the [map] hook, outputs and bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <toml++/toml.h>

#include "sarrt_host/gis.hpp"

namespace fs = std::filesystem;
using namespace sarrt_host;

namespace {

const fs::path kRepo = fs::path(SARRT_SOURCE_DIR);  // not __FILE__: build tools may make it relative
const fs::path kKotka = kRepo / "data/maps/kotka_karhula_fi_2019.osm.pbf";

fs::path tmpdir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("sarrt_gis_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// A north-up Float32 GeoTIFF: w x h pixels of px metres, top-left (x0, y0).
std::string write_tif(const std::string& name, int w, int h, double x0, double y0, double px,
                      const std::vector<float>& v, int epsg = 32632, const double* nodata = nullptr) {
  GDALAllRegister();
  const std::string path = (tmpdir() / name).string();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* ds = drv->Create(path.c_str(), w, h, 1, GDT_Float32, nullptr);
  double gt[6] = {x0, px, 0, y0, 0, -px};
  ds->SetGeoTransform(gt);
  OGRSpatialReference s;
  s.importFromEPSG(epsg);
  ds->SetSpatialRef(&s);
  GDALRasterBand* b = ds->GetRasterBand(1);
  if (nodata) b->SetNoDataValue(*nodata);
  EXPECT_EQ(b->RasterIO(GF_Write, 0, 0, w, h, const_cast<float*>(v.data()), w, h, GDT_Float32, 0, 0,
                        nullptr), CE_None);
  GDALClose(ds);
  return path;
}

// Oracle: area average of a pixel field over cell (i, j) by explicit rectangle overlap.
double oracle(const std::vector<double>& pix, int w, int h, double x0, double y0, double px,
              const LatticeWindow& win, int i, int j) {
  const double cx0 = win.xmin + i * win.hx(), cx1 = cx0 + win.hx();
  const double cy0 = win.ymin + j * win.hy(), cy1 = cy0 + win.hy();
  double s = 0;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const double ox = std::min(cx1, x0 + (c + 1) * px) - std::max(cx0, x0 + c * px);
      const double oy = std::min(cy1, y0 - r * px) - std::max(cy0, y0 - (r + 1) * px);
      if (ox > 0 && oy > 0) s += ox * oy * pix[static_cast<std::size_t>(r) * w + c];
    }
  return s / (win.hx() * win.hy());
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// 12 x 10 pixels of 10 m, codes 1..5 + 7 (unmapped) in a fixed random pattern.
constexpr int kW = 12, kH = 10;
constexpr double kX0 = 500000, kY0 = 6000100, kPx = 10;
std::vector<float> codes() {
  std::mt19937 rng(7);
  const int pool[] = {1, 2, 3, 4, 5, 6, 7};
  std::vector<float> v(kW * kH);
  for (float& x : v) x = static_cast<float>(pool[rng() % 7]);
  return v;
}
// Code -> class: 1 building, 2 road, 3 water, 4 forest, 5 field, 6 urban, 7 unmapped.
const std::vector<std::pair<long, int>> kTable = {{1, kBuilding}, {2, kRoad},  {3, kWater}, {4, kForest},
                                                  {5, kField},    {6, kUrban}, {7, kUnmapped}};

}  // namespace

TEST(GisRaster, ClassRasterAlignedWindowExact) {
  const auto v = codes();
  ClassRaster src{{write_tif("cls.tif", kW, kH, kX0, kY0, kPx, v), 1}, kTable};
  LatticeWindow win{0, kX0, kY0 - 100, kX0 + 120, kY0, 3, 2};  // 40 x 50 m cells, aligned
  MapOptions opt;
  opt.unmapped_as = -1;
  const MapLayers m = map_from_class_raster(src, win, opt);
  EXPECT_EQ(m.win.epsg, 32632);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < kMapClasses; ++k) {
        // count pixels of code k+1 in the 4 x 5 block (raster rows from the north)
        int n = 0;
        for (int r = (1 - j) * 5; r < (2 - j) * 5; ++r)
          for (int c = i * 4; c < (i + 1) * 4; ++c) n += v[r * kW + c] == k + 1;
        EXPECT_NEAR(m.coverage[k][j * 3 + i], n / 20.0, 1e-12) << i << j << k;
        EXPECT_NEAR(m.exclusive[k][j * 3 + i], n / 20.0, 1e-12);
      }
}

TEST(GisRaster, ClassRasterUnalignedWindowExact) {
  const auto v = codes();
  ClassRaster src{{write_tif("cls.tif", kW, kH, kX0, kY0, kPx, v), 1}, kTable};
  LatticeWindow win{32632, kX0 + 3.7, kY0 - 96.1, kX0 + 111.3, kY0 - 1.9, 4, 3};
  MapOptions opt;  // unmapped (code 7) counted as field
  const MapLayers m = map_from_class_raster(src, win, opt);
  for (int k = 0; k < kMapClasses; ++k) {
    std::vector<double> pix(v.size()), un(v.size());
    for (std::size_t p = 0; p < v.size(); ++p) {
      pix[p] = v[p] == k + 1;
      un[p] = v[p] == 7;
    }
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        const double cov = oracle(pix, kW, kH, kX0, kY0, kPx, win, i, j);
        const double add = k == kField ? oracle(un, kW, kH, kX0, kY0, kPx, win, i, j) : 0.0;
        EXPECT_NEAR(m.coverage[k][j * 4 + i], cov + add, 1e-6) << k << " " << i << " " << j;
        EXPECT_NEAR(m.exclusive[k][j * 4 + i], cov, 1e-6);
      }
  }
  for (int c = 0; c < 12; ++c) {
    double s = 0;
    for (int t = 0; t < 5; ++t) s += m.terrain[t][c];
    EXPECT_NEAR(s, 1.0, 1e-12);
    // urban -> field, unmapped -> field
    EXPECT_NEAR(m.terrain[4][c], m.exclusive[kField][c] + m.exclusive[kUrban][c] + m.exclusive[kUnmapped][c], 1e-12);
  }
}

TEST(GisRaster, FractionRastersUnalignedExact) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 0.4f);
  FractionRasters src;
  std::array<std::vector<double>, kMapClasses> pix;
  for (int k = 0; k < kMapClasses; ++k) {
    std::vector<float> v(kW * kH);
    for (float& x : v) x = u(rng);
    pix[k].assign(v.begin(), v.end());
    src.src[k] = {write_tif("frac_" + std::to_string(k) + ".tif", kW, kH, kX0, kY0, kPx, v), 1};
    src.given[k] = true;
  }
  LatticeWindow win{0, kX0 + 0.5, kY0 - 99.5, kX0 + 117.0, kY0 - 7.25, 5, 4};
  MapOptions opt;
  opt.unmapped_as = -1;
  const MapLayers m = map_from_fraction_rasters(src, win, opt);
  for (int k = 0; k < kMapClasses; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i)
        EXPECT_NEAR(m.coverage[k][j * 5 + i], oracle(pix[k], kW, kH, kX0, kY0, kPx, win, i, j), 1e-6);
  // Exclusive shares: greedy by priority within each pixel, then averaged.
  std::vector<double> ex_b(pix[0].size()), rest(pix[0].size());
  for (std::size_t p = 0; p < rest.size(); ++p) {
    double taken = 0;
    for (int k : opt.priority) taken += std::min(pix[k][p], 1.0 - taken);
    ex_b[p] = pix[kBuilding][p];
    rest[p] = 1.0 - taken;
  }
  for (int c = 0; c < 20; ++c) {
    EXPECT_NEAR(m.exclusive[kBuilding][c], oracle(ex_b, kW, kH, kX0, kY0, kPx, win, c % 5, c / 5), 1e-6);
    EXPECT_NEAR(m.exclusive[kUnmapped][c], oracle(rest, kW, kH, kX0, kY0, kPx, win, c % 5, c / 5), 1e-6);
  }
}

TEST(GisRaster, GeographicRasterReprojectedWithLattice) {
  // 0.01 deg pixels around 11.55 E, 50 N, all forest.
  std::vector<float> v(20 * 20, 4.0f);
  ClassRaster src{{write_tif("geo.tif", 20, 20, 11.45, 50.1, 0.01, v, 4326), 1}, kTable};
  LatticeWindow bad{0, 11.5, 50.0, 11.6, 50.05, 2, 2};
  EXPECT_NE(error_of([&] { map_from_class_raster(src, bad); }).find("geographic"), std::string::npos);
  LatticeWindow win = window_from_lonlat(11.5, 49.95, 11.55, 49.98, 32632, 4, 3);
  const MapLayers m = map_from_class_raster(src, win);
  for (double f : m.coverage[kForest]) EXPECT_NEAR(f, 1.0, 1e-5);
}

TEST(GisErrors, BadInputsNameTheFile) {
  const auto v = codes();
  const std::string path = write_tif("cls.tif", kW, kH, kX0, kY0, kPx, v);
  LatticeWindow win{0, kX0, kY0 - 100, kX0 + 120, kY0, 3, 2};
  // unreadable
  const std::string junk = (tmpdir() / "junk.tif").string();
  std::ofstream(junk) << "not a raster";
  std::string e = error_of([&] { map_from_class_raster({{junk, 1}, kTable}, win); });
  EXPECT_NE(e.find(junk), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
  e = error_of([&] { map_from_osm({(tmpdir() / "none.osm.pbf").string()}, {32635, 0, 0, 10, 10, 1, 1}); });
  EXPECT_NE(e.find("none.osm.pbf: cannot open"), std::string::npos) << e;
  // window outside
  LatticeWindow out = win;
  out.xmax += 30;
  e = error_of([&] { map_from_class_raster({{path, 1}, kTable}, out); });
  EXPECT_NE(e.find("outside the raster"), std::string::npos) << e;
  e = error_of([&] { map_from_osm({kKotka.string()}, {32635, 490000, 6709400, 492000, 6711400, 10, 10}); });
  EXPECT_NE(e.find("outside the data"), std::string::npos) << e;
  // missing class in the table
  auto partial = kTable;
  partial.pop_back();
  e = error_of([&] { map_from_class_raster({{path, 1}, partial}, win); });
  EXPECT_NE(e.find("missing classes"), std::string::npos) << e;
  EXPECT_NE(e.find(path), std::string::npos) << e;
  FractionRasters fr;
  fr.src[kBuilding] = {path, 1};
  fr.given[kBuilding] = true;
  e = error_of([&] { map_from_fraction_rasters(fr, win); });
  EXPECT_NE(e.find("missing classes: road, water, forest, field"), std::string::npos) << e;
  // geographic without lattice: covered in GeographicRasterReprojectedWithLattice; OSM too:
  e = error_of([&] { map_from_osm({kKotka.string()}, {0, 496200, 6709400, 498280, 6711480, 26, 26}); });
  EXPECT_NE(e.find("geographic"), std::string::npos) << e;
}

TEST(GisErrors, NodataPixelsCountedAndTreated) {
  auto v = codes();
  const double nd = 255;
  v[3] = 255; v[17] = 255; v[40] = std::nanf("");
  const std::string path = write_tif("nd.tif", kW, kH, kX0, kY0, kPx, v, 32632, &nd);
  LatticeWindow win{0, kX0, kY0 - 100, kX0 + 120, kY0, 3, 2};
  const std::string e = error_of([&] { map_from_class_raster({{path, 1}, kTable}, win); });
  EXPECT_NE(e.find(path + ": 3 of 120 pixels"), std::string::npos) << e;
  EXPECT_NE(e.find("nodata"), std::string::npos) << e;
  MapOptions opt;
  opt.nodata = "unmapped";
  opt.unmapped_as = -1;
  const MapLayers m = map_from_class_raster({{path, 1}, kTable}, win, opt);
  EXPECT_EQ(m.nodata_pixels, 3);
  ASSERT_FALSE(m.notes.empty());
  opt.nodata = "exclude";
  const MapLayers x = map_from_class_raster({{path, 1}, kTable}, win, opt);
  // pixel 3 is in cell (0, north row = j 1): 19 valid pixels of 20
  double s = 0;
  for (int k = 0; k <= kUnmapped; ++k) s += x.exclusive[k][3];
  EXPECT_NEAR(s, 1.0, 1e-12);
  EXPECT_NEAR(x.exclusive[kUnmapped][3] * 19.0, std::round(x.exclusive[kUnmapped][3] * 19.0), 1e-9);
}

namespace {
std::vector<std::vector<double>> read_reference() {
  std::ifstream in(kRepo / "tests/data/kotka_recipe_26x26.csv");
  EXPECT_TRUE(in.good());
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::vector<double> r;
    for (double x; s >> x;) r.push_back(x);
    EXPECT_EQ(r.size(), 15u);
    rows.push_back(r);
  }
  return rows;
}
}  // namespace

TEST(GisOsm, KotkaMatchesGdalRecipe) {
  const auto ref = read_reference();
  ASSERT_EQ(ref.size(), 26u * 26u);
  OsmSource src{kKotka.string()};
  MapOptions opt;
  opt.unmapped_as = -1;
  const MapLayers m = map_from_osm(src, {32635, 496200, 6709400, 498280, 6711480, 26, 26}, opt);
  // reference columns: frac building road water forest open urban, label unmapped building road
  // water forest open urban
  const int frac_col[kMapClasses] = {2, 3, 4, 5, 6, 7};
  const int lab_col[kMapClasses + 1] = {9, 10, 11, 12, 13, 14, 8};
  for (int k = 0; k <= kMapClasses; ++k) {
    double mine_c = 0, ref_c = 0, mine_e = 0, ref_e = 0, max_c = 0, max_e = 0;
    for (const auto& r : ref) {
      const std::size_t c = static_cast<std::size_t>(r[1]) * 26 + static_cast<std::size_t>(r[0]);
      if (k < kMapClasses) {
        mine_c += m.coverage[k][c];
        ref_c += r[frac_col[k]];
        max_c = std::max(max_c, std::fabs(m.coverage[k][c] - r[frac_col[k]]));
      }
      mine_e += m.exclusive[k][c];
      ref_e += r[lab_col[k]];
      max_e = std::max(max_e, std::fabs(m.exclusive[k][c] - r[lab_col[k]]));
    }
    const double n = static_cast<double>(ref.size());
    EXPECT_NEAR(mine_c / n, ref_c / n, 0.01) << map_class_name(k);
    EXPECT_NEAR(mine_e / n, ref_e / n, 0.01) << map_class_name(k);
    std::printf("%-9s mean %.4f (recipe %.4f)  excl %.4f (%.4f)  max|cell diff| %.4f / %.4f\n",
                map_class_name(k), mine_c / n, ref_c / n, mine_e / n, ref_e / n, max_c, max_e);
    // per cell: the same 2 m masks up to buffer segmentation (measured max 6e-4)
    EXPECT_LT(max_c, 0.005) << map_class_name(k);
    EXPECT_LT(max_e, 0.005) << map_class_name(k);
  }
}

TEST(GisToml, MapTableFillsMission) {
  const std::string mission = (kRepo / "data/missions/kotka_test.toml").string();  // need not exist
  toml::table map = toml::parse(R"(
    source = "osm"
    path = "../maps/kotka_karhula_fi_2019.osm.pbf"
    epsg = 32635
    window = [496200, 6709400, 498280, 6711480]
    cell_m = 80
    standardize = "none"
    osm.fine_m = 4
    [[bumps]]
    name = "g1"
    x = 497240
    y = 6710440
    width_m = 200
    [[bumps]]
    name = "g2"
    lon = 26.95
    lat = 60.53
    width_m = 150
    standardize = "zscore"
  )");
  MissionSpec spec;
  load_map_covariates(map, mission, spec);
  EXPECT_EQ(spec.nx, 26);
  EXPECT_EQ(spec.ny, 26);
  EXPECT_EQ(spec.epsg, 32635);
  EXPECT_DOUBLE_EQ(spec.width_m, 2080);
  EXPECT_DOUBLE_EQ(spec.origin_y, 6709400);
  const std::vector<std::string> names = {"building", "road", "water", "forest", "field", "urban", "g1", "g2"};
  EXPECT_EQ(spec.cov_names, names);
  ASSERT_EQ(spec.cov.size(), 8u);
  // the bump peaks in the cell holding its site (cell centre 497240, 6710440 = i 13, j 13: corner)
  const auto& g1 = spec.cov[6];
  EXPECT_NEAR(*std::max_element(g1.begin(), g1.end()), std::exp(-2.0 * 40 * 40 / (2 * 200.0 * 200.0)), 1e-12);
  double mean = 0;
  for (double x : spec.cov[7]) mean += x;
  EXPECT_NEAR(mean / spec.cov[7].size(), 0.0, 1e-12);
  for (std::size_t c = 0; c < 676; ++c) {
    double s = 0;
    for (int t = 0; t < 5; ++t) s += spec.terrain[t][c];
    EXPECT_NEAR(s, 1.0, 1e-12);
  }
  // disagreeing mission lattice and unknown keys are errors naming the file
  MissionSpec other;
  other.nx = 30;
  EXPECT_NE(error_of([&] { load_map_covariates(map, mission, other); }).find("kotka_test.toml: [map] nx"),
            std::string::npos);
  map.insert("colour", "red");
  EXPECT_NE(error_of([&] { load_map_covariates(map, mission, spec); }).find("[map] colour: unknown key"),
            std::string::npos);
}

TEST(GisOutput, GeoTiffAndPng) {
  const auto v = codes();
  ClassRaster src{{write_tif("cls.tif", kW, kH, kX0, kY0, kPx, v), 1}, kTable};
  LatticeWindow win{0, kX0, kY0 - 100, kX0 + 120, kY0, 3, 2};
  const MapLayers m = map_from_class_raster(src, win);
  const std::string tif = (tmpdir() / "cov.tif").string(), png = (tmpdir() / "cls.png").string();
  write_covariate_geotiff(tif, m.win, m.wkt, {"building", "forest"}, {m.coverage[kBuilding], m.coverage[kForest]});
  write_class_png(png, m);
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(tif.c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  EXPECT_EQ(ds->GetRasterCount(), 2);
  EXPECT_STREQ(ds->GetRasterBand(2)->GetDescription(), "forest");
  double gt[6];
  ds->GetGeoTransform(gt);
  EXPECT_DOUBLE_EQ(gt[0], kX0);
  EXPECT_DOUBLE_EQ(gt[3], kY0);
  float px[6];
  ASSERT_EQ(ds->GetRasterBand(2)->RasterIO(GF_Read, 0, 0, 3, 2, px, 3, 2, GDT_Float32, 0, 0, nullptr), CE_None);
  EXPECT_NEAR(px[0], m.coverage[kForest][3], 1e-7);  // raster row 0 = north row j = 1
  EXPECT_NEAR(px[5], m.coverage[kForest][2], 1e-7);
  EXPECT_EQ(ds->GetSpatialRef()->GetAuthorityCode(nullptr), std::string("32632"));
  GDALClose(ds);
  GDALDataset* p = static_cast<GDALDataset*>(GDALOpen(png.c_str(), GA_ReadOnly));
  ASSERT_NE(p, nullptr);
  EXPECT_STREQ(p->GetDriver()->GetDescription(), "PNG");
  EXPECT_NE(p->GetRasterBand(1)->GetColorTable(), nullptr);
  GDALClose(p);
}

#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/pack_writer.hpp"

TEST(GisMission, KotkaMissionBuildsAPack) {
  const MissionSpec spec = parse_mission_file((kRepo / "data/missions/kotka.toml").string());
  EXPECT_EQ(spec.nx, 26);
  EXPECT_EQ(spec.epsg, 32635);
  EXPECT_DOUBLE_EQ(spec.origin_x, 496200);
  ASSERT_EQ(spec.terrain[3].size(), 676u);
  double forest = 0;
  for (double f : spec.terrain[3]) forest += f / 676.0;
  EXPECT_NEAR(forest, 0.0297 + 0.3275, 0.002);  // unmapped_as = "forest"
  PackReport rep;
  const PackBytes pack = build_pack(spec, &rep);
  EXPECT_EQ(rep.cells, 676);
  EXPECT_GT(pack.size, 0u);
}

TEST(GisMission, BadMapInMissionIsAnErrorNamingTheFile) {
  const std::string mission = (kRepo / "data/missions/bad_map.toml").string();  // virtual
  const std::string text = R"(
    [map]
    source = "osm"
    path = "../maps/kotka_karhula_fi_2019.osm.pbf"
    epsg = 32635
    window = [400000, 6709400, 402080, 6711480]
    nx = 26
    ny = 26
    [population]
  )";
  const std::string e = error_of([&] { parse_mission_string(text, mission); });
  EXPECT_NE(e.find("kotka_karhula_fi_2019.osm.pbf: window"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the data"), std::string::npos) << e;
}
