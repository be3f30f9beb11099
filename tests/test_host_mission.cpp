// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// mission.toml parsing: the demo mission, defaults, and one case per error.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <new>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "sarrt/pack.hpp"
#include "sarrt_host/mission.hpp"
#include "sarrt_host/fit_csv.hpp"
#include "sarrt_host/limits.hpp"
#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace {

using sarrt_host::Error;
using sarrt_host::MissionSpec;

std::string source_dir() { return SARRT_SOURCE_DIR; }  // not __FILE__: build tools may make it relative

std::string tmp_dir() { return ::testing::TempDir(); }

void write_file(const std::string& path, const std::string& text) {
  std::ofstream os(path);
  os << text;
}

// 4 x 3 lattice of 100 x 50 m cells; CSV with building, road, forest.
std::string csv_text() {
  std::string s = "i,j,building,road,forest\n";
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i)
      s += std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(0.1 * i) + ",0.1," +
           std::to_string(0.2 * j) + "\n";
  return s;
}

const char* kBase = R"(
name = "t"
[region]
nx = 4
ny = 3
width_m = 400.0
height_m = 150.0
start = [1, 2]
[covariates]
csv = "cells.csv"
[population]
covariates = ["building", "road"]
[detection]
covariates = ["forest"]
)";

MissionSpec parse(const std::string& toml, const std::string& csv = csv_text()) {
  const std::string dir = tmp_dir();
  write_file(dir + "cells.csv", csv);
  return sarrt_host::parse_mission_string(toml, dir + "m.toml");
}

void expect_error(const std::string& toml, const std::string& needle, const std::string& csv = csv_text()) {
  try {
    parse(toml, csv);
    ADD_FAILURE() << "no error, expected: " << needle;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    EXPECT_EQ(msg.find(tmp_dir()), 0u) << "message must start with the file: " << msg;
  }
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto k = s.find(a);
  EXPECT_NE(k, std::string::npos) << a;
  if (k != std::string::npos) s.replace(k, a.size(), b);
  return s;
}

TEST(HostMission, BaseAndDefaults) {
  const MissionSpec s = parse(kBase);
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.nx, 4);
  EXPECT_EQ(s.ny, 3);
  EXPECT_EQ(s.start_cell, 2 * 4 + 1);
  EXPECT_DOUBLE_EQ(s.speed_mps, 10.0);
  EXPECT_EQ(s.ordering, "best");
  ASSERT_EQ(s.cov_names.size(), 3u);
  EXPECT_EQ(s.cov_names[2], "forest");
  EXPECT_DOUBLE_EQ(s.cov[0][3 + 4], 0.3);  // cell (3, 1)
  // population: intercept N(0, 10^2), building, road; detection forest.
  ASSERT_EQ(s.population.fixed.size(), 4u);
  EXPECT_TRUE(s.population.fixed[0].intercept);
  EXPECT_DOUBLE_EQ(s.population.fixed[0].prior.sd, 10.0);
  EXPECT_EQ(s.population.fixed[1].role, static_cast<int>(sarrt::FixedRole::kPopulation));
  EXPECT_EQ(s.population.fixed[3].name, "forest");
  EXPECT_EQ(s.population.fixed[3].role, static_cast<int>(sarrt::FixedRole::kDetection));
  // PC prior defaults: rho0 = three cell widths, sigma0 = 2, p = 0.05.
  EXPECT_DOUBLE_EQ(s.population.pc.rho0, 300.0);
  EXPECT_DOUBLE_EQ(s.population.pc.p_rho, 0.05);
  EXPECT_DOUBLE_EQ(s.population.pc.sigma0, 2.0);
  EXPECT_FALSE(s.injury.present);  // no [injury]: persons only
  // Terrain from the covariates of the class names; water and field absent -> 0.
  EXPECT_DOUBLE_EQ(s.terrain[sarrt::kForest][8], 0.4);
  EXPECT_DOUBLE_EQ(s.terrain[sarrt::kWater][8], 0.0);
  EXPECT_DOUBLE_EQ(s.explore_min[sarrt::kForest], 2.0);
  EXPECT_DOUBLE_EQ(s.explore_min[sarrt::kWater], 0.75);
  sarrt_host::build_pack(s);
}

TEST(HostMission, PriorsBumpAndInjury) {
  const std::string t = std::string(kBase) + R"(
[[covariates.bump]]
name = "site"
x_m = 150.0
y_m = 75.0
width_m = 100.0
[terrain.explore_minutes]
forest = 3.0
[population.field]
rho0_m = 500
p_rho = 0.1
rho_init_m = 800
[injury]
intercept = { mean = -2.0, sd = 1.5 }
covariates = [{ name = "site", mean = 1.0, sd = 0.5 }]
)";
  const MissionSpec s = parse(replace(t, "\"building\", \"road\"", "{ name = \"building\", mean = 2.0, sd = 3.0 }, \"road\""));
  EXPECT_DOUBLE_EQ(s.population.fixed[1].prior.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.population.fixed[1].prior.sd, 3.0);
  EXPECT_DOUBLE_EQ(s.population.pc.rho0, 500.0);
  EXPECT_DOUBLE_EQ(s.population.pc.p_rho, 0.1);
  EXPECT_DOUBLE_EQ(s.population.log_rho_init, std::log(800.0));
  EXPECT_DOUBLE_EQ(s.explore_min[sarrt::kForest], 3.0);
  ASSERT_TRUE(s.injury.present);
  ASSERT_EQ(s.injury.fixed.size(), 2u);
  EXPECT_DOUBLE_EQ(s.injury.fixed[0].prior.mean, -2.0);
  EXPECT_EQ(s.injury.fixed[1].role, static_cast<int>(sarrt::FixedRole::kInjury));
  ASSERT_EQ(s.cov_names.back(), "site");
  // Cell (1, 1) has its centre at (150, 75): the bump peak.
  EXPECT_DOUBLE_EQ(s.cov.back()[1 * 4 + 1], 1.0);
  // Cell (3, 0): centre (350, 25), distance^2 = 200^2 + 50^2.
  EXPECT_NEAR(s.cov.back()[3], std::exp(-(200.0 * 200.0 + 50.0 * 50.0) / (2.0 * 100.0 * 100.0)), 1e-15);
}

TEST(HostMission, DemoMissionBuildsAValidPack) {
  const MissionSpec s = sarrt_host::parse_mission_file(source_dir() + "/data/missions/demo.toml");
  EXPECT_EQ(s.nx * s.ny, 280);
  EXPECT_TRUE(s.injury.present);
  EXPECT_EQ(s.population.fixed.size(), 5u);
  const auto pack = sarrt_host::build_pack(s);
  auto scratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView v{};
  ASSERT_EQ(sarrt::validate_pack(pack.data(), pack.size, *scratch, &v), sarrt::Status::kOk);
  for (int c = 0; c < v.n_cells; ++c) {
    EXPECT_GE(v.explore_time[c], 0.5);
    EXPECT_LE(v.explore_time[c], 2.0);
  }
}

TEST(HostMission, Errors) {
  expect_error(replace(kBase, "nx = 4\n", ""), "key 'region.nx': missing");
  expect_error(replace(kBase, "nx = 4", "nx = \"4\""), "key 'region.nx': expected an integer");
  expect_error(replace(kBase, "nx = 4", "nx = 0"), "key 'region.nx': must be in [1, 65535]");
  expect_error(replace(kBase, "width_m = 400.0", "width_m = -1"), "key 'region.width_m': must be > 0");
  expect_error(replace(kBase, "nx = 4", "nx = 4\nnxx = 3"), "key 'region.nxx': unknown key");
  expect_error(replace(kBase, "nx = 4\nny = 3", "nx = 100\nny = 100"), "exceed kMaxCells");
  expect_error(replace(kBase, "start = [1, 2]", "start = [4, 0]"), "key 'region.start': cell outside");
  expect_error(replace(kBase, "start = [1, 2]", "start = 3"), "key 'region.start': expected [i, j]");
  expect_error(replace(kBase, "name = \"t\"", "name = \"a-very-long-mission-name\""), "key 'name'");
  expect_error(replace(kBase, "[population]\ncovariates = [\"building\", \"road\"]\n", ""),
               "key 'population': missing table");
  expect_error(replace(kBase, "[\"forest\"]", "[\"building\"]"),
               "key 'detection.covariates[0]': covariate 'building' is in both population and detection");
  expect_error(replace(kBase, "[\"forest\"]", "[\"trees\"]"),
               "key 'detection.covariates[0]': unknown covariate 'trees'");
  expect_error(replace(kBase, "\"building\", \"road\"", "\"road\", \"road\""), "covariate 'road' listed twice");
  expect_error(replace(kBase, "\"building\", \"road\"", "{ name = \"road\", sd = 0 }"),
               "key 'population.covariates[0].sd': must be > 0");
  expect_error(replace(kBase, "covariates = [\"forest\"]", "covariates = \"forest\""),
               "key 'detection.covariates': expected an array");
  expect_error(std::string(kBase) + "[population.field]\np_rho = 1.5\n", "key 'population.field.p_rho': must be in (0, 1)");
  expect_error(std::string(kBase) + "[terrain]\nforest = \"trees\"\n", "key 'terrain.forest': unknown covariate 'trees'");
  expect_error(std::string(kBase) + "[terrain.explore_minutes]\nroad = 0\n",
               "key 'terrain.explore_minutes.road': must be > 0");
  expect_error(std::string(kBase) + "[[covariates.bump]]\nname = \"g\"\nx_m = 1.0\ny_m = 2.0\n",
               "key 'covariates.bump[0].width_m': missing");
  expect_error(std::string(kBase) + "[[covariates.bump]]\nname = \"road\"\nx_m = 1.0\ny_m = 2.0\nwidth_m = 5\n",
               "covariate 'road' defined twice");
  expect_error(std::string(kBase) + "[injury]\ncovariates = [\"nope\"]\n", "key 'injury.covariates[0]': unknown covariate");
  expect_error(replace(kBase, "[region]", "[region\n"), "TOML syntax error");
  expect_error(replace(kBase, "cells.csv", "missing.csv"), "key 'covariates.csv': cannot open");
}

TEST(HostMission, CsvErrors) {
  const std::string csv = csv_text();
  expect_error(kBase, "cells.csv:1: header must be 'i,j,<covariate>,...'", replace(csv, "i,j,", "x,y,"));
  expect_error(kBase, "cells.csv:2: 4 fields, the header has 5", replace(csv, "0,0,0.000000,0.1,", "0,0,0.1,"));
  expect_error(kBase, "cells.csv:2: column 'road': 'abc' is not a finite number",
               replace(csv, "0,0,0.000000,0.1,", "0,0,0.000000,abc,"));
  expect_error(kBase, "cells.csv:2: cell (9, 0) outside the 4 x 3 lattice", replace(csv, "0,0,", "9,0,"));
  expect_error(kBase, "cells.csv:3: cell (0, 0) given twice", replace(csv, "1,0,", "0,0,"));
  expect_error(kBase, "cells.csv: 11 cell rows, expected nx*ny = 12",
               csv.substr(0, csv.rfind('\n', csv.size() - 2) + 1));
  expect_error(std::string(kBase) + "[terrain]\nroad = \"building\"\nbuilding = \"road\"\n",
               "key 'terrain.road': covariate 'building' is not a fraction in [0, 1]", replace(csv, "3,2,0.300000", "3,2,1.5"));
}

TEST(HostMission, InjuryDisabledIsPersonsOnly) {
  const MissionSpec s = parse(std::string(kBase) + "[injury]\nenabled = false\ncovariates = [\"building\"]\n");
  EXPECT_FALSE(s.injury.present);
  EXPECT_TRUE(s.injury.fixed.empty());
}

}  // namespace

// ---------------------------------------------------------------------------
// Issue 14 finding 9: limits are checked before the work, with an error
// naming the limit and how to raise it. The issue's inputs at sizes that
// keep the tests fast: the limits are lowered through their environment
// variables, or the inputs exceed the defaults only just.

namespace {

// Sets an environment variable for one scope.
struct ScopedEnv {
  std::string name;
  ScopedEnv(const char* n, const std::string& v) : name(n) { ::setenv(n, v.c_str(), 1); }
  ~ScopedEnv() { ::unsetenv(name.c_str()); }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// "A covariates CSV with one 200 MB line takes 4.85 GB of RSS before it is
// refused": now the line is refused when it passes the line limit, while
// it is being read (here 4 MB against the default 1 MiB, and 5 kB against
// a limit of 1000 bytes).
TEST(HostLimits, CovariateCsvLineLimitWhileReading) {
  const std::string csv = csv_text();
  const std::string huge = replace(csv, "0,0,0.000000,", "0,0," + std::string(4 << 20, '1') + ",");
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = error_of([&] { parse(kBase, huge); });
  EXPECT_NE(e.find("cells.csv:2: line longer than 1048576 bytes"), std::string::npos) << e.substr(0, 300);
  EXPECT_NE(e.find("SARRT_MAX_LINE_BYTES"), std::string::npos) << e.substr(0, 300);
  EXPECT_LT(seconds_since(t0), 20.0);
  {
    ScopedEnv env("SARRT_MAX_LINE_BYTES", "1000");
    const std::string e2 =
        error_of([&] { parse(kBase, replace(csv, "0,0,0.000000,", "0,0," + std::string(5000, '2') + ",")); });
    EXPECT_NE(e2.find("cells.csv:2: line longer than 1000 bytes"), std::string::npos) << e2.substr(0, 300);
    EXPECT_NO_THROW(parse(kBase, csv));  // ordinary lines are far below it
  }
  {
    ScopedEnv env("SARRT_MAX_LINE_BYTES", "-5");
    EXPECT_NE(error_of([&] { parse(kBase, csv); }).find("SARRT_MAX_LINE_BYTES='-5'"), std::string::npos);
  }
}

// "A 200 MB TOML is read whole": the mission file's size is checked before
// toml++ parses it.
TEST(HostLimits, MissionFileSizeBeforeParsing) {
  const std::string dir = tmp_dir();
  write_file(dir + "cells.csv", csv_text());
  const std::string path = dir + "big_mission.toml";
  write_file(path, std::string(kBase) + "# " + std::string(20000, 'x') + "\n");
  EXPECT_NO_THROW(sarrt_host::parse_mission_file(path));
  ScopedEnv env("SARRT_MAX_FILE_BYTES", "10000");
  const std::string e = error_of([&] { sarrt_host::parse_mission_file(path); });
  EXPECT_NE(e.find(path + ": mission file of "), std::string::npos) << e;
  EXPECT_NE(e.find("exceeds the limit of 10000 bytes (SARRT_MAX_FILE_BYTES"), std::string::npos) << e;
  // Packs and sar-fit CSVs are read under the same limit.
  EXPECT_NE(error_of([&] { sarrt_host::read_pack_file(path); }).find("pack file of"), std::string::npos);
  EXPECT_NE(error_of([&] { sarrt_host::read_fit_csv(path, {}); }).find("CSV file of"), std::string::npos);
}

// "sar-fit reads a 243 MB CSV into 2.5 GB before 'exceeds the cell
// capacity'": the lattice (max i + 1 x max j + 1) is checked as the rows
// come, so the error names the first row that makes it too large.
TEST(HostLimits, FitCsvLatticeCapacityAsTheRowsCome) {
  std::string csv = "i,j,visited,n,m,E,building\n0,0,1,2,1,0.01,0.5\n";
  csv += std::to_string(sarrt::kMaxCells) + ",1,0,NA,NA,NA,0.1\n";  // line 3: (kMaxCells + 1) x 2 cells
  for (int k = 0; k < 20000; ++k) csv += "1,0,0,NA,NA,NA,0.1\n";  // never reached
  sarrt_host::FitCsvNeeds needs;
  needs.covariates = {"building"};
  const std::string e = error_of([&] { sarrt_host::parse_fit_csv(csv, "big.csv", needs); });
  EXPECT_NE(e.find("big.csv:3: lattice " + std::to_string(sarrt::kMaxCells + 1) + " x 2"), std::string::npos) << e;
  EXPECT_NE(e.find("exceeds this build's capacity kMaxCells = " + std::to_string(sarrt::kMaxCells)),
            std::string::npos)
      << e;
  ScopedEnv env("SARRT_MAX_LINE_BYTES", "100");
  const std::string e2 =
      error_of([&] { sarrt_host::parse_fit_csv("i,j,visited,n,m,E\n0,0,1," + std::string(200, '7') + ",1,1\n", "l.csv", {}); });
  EXPECT_NE(e2.find("l.csv:2: line longer than 100 bytes"), std::string::npos) << e2;
}

// "A 4000 x 2700 map lattice is rasterized (2.86 GB, 33 s) before the
// cell-count check; a map nx of 65536 ends in a bare std::bad_alloc": the
// [map] lattice is checked against kMaxCells before any map file is even
// opened (the path here does not exist: the capacity error comes first).
TEST(HostLimits, MapLatticeCapacityBeforeRasterizing) {
  for (const auto& [nx, ny] : {std::pair<long, long>{4000, 2700}, {65536, 65536}}) {
    const std::string toml = "name = \"big\"\n[region]\nwidth_m = " + std::to_string(nx * 10) +
                             ".0\nheight_m = " + std::to_string(ny * 10) +
                             ".0\n[map]\nsource = \"osm\"\npath = \"no_such.osm.pbf\"\nepsg = 32635\nwindow = [0.0, 0.0, " +
                             std::to_string(nx * 10) + ".0, " + std::to_string(ny * 10) + ".0]\nnx = " +
                             std::to_string(nx) + "\nny = " + std::to_string(ny) + "\n";
    const auto t0 = std::chrono::steady_clock::now();
    const std::string e = error_of([&] { sarrt_host::parse_mission_string(toml, tmp_dir() + "big.toml"); });
    EXPECT_NE(e.find("lattice " + std::to_string(nx) + " x " + std::to_string(ny) + " = " + std::to_string(nx * ny) +
                     " cells exceeds this build's capacity"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("SARRT_MAX_CELLS"), std::string::npos) << e;
    EXPECT_LT(seconds_since(t0), 5.0);
  }
}

// No bare std::bad_alloc reaches a user: the CLIs print failure_message.
TEST(HostLimits, OutOfMemoryIsNeverBare) {
  char a0[] = "sar-precompute", a1[] = "m.toml";
  char* argv[] = {a0, a1};
  const std::string m = sarrt_host::failure_message(std::bad_alloc(), 2, argv);
  EXPECT_NE(m.find("out of memory"), std::string::npos) << m;
  EXPECT_NE(m.find("'sar-precompute m.toml'"), std::string::npos) << m;
  EXPECT_NE(m.find("kMaxCells"), std::string::npos) << m;
  EXPECT_EQ(sarrt_host::failure_message(Error("x.toml: bad"), 2, argv), "x.toml: bad");
}
