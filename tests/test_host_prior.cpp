// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Prior predictive checks (sarrt_host/prior_check.hpp) on the bundled
// missions and on priors that must be refused: the device's prior belief
// (init()'s remaining expected targets) against the prior predictive median.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "sarrt/rt.hpp"
#include "sarrt_host/mission_toml.hpp"
#include "sarrt_host/pack_writer.hpp"
#include "sarrt_host/prior_check.hpp"

namespace {

using sarrt_host::MissionSpec;

std::string mission_path(const std::string& name) { return std::string(SARRT_SOURCE_DIR) + "/data/missions/" + name + ".toml"; }

// init() on the mission's pack: the remaining expected targets before any observation.
double init_remaining(const MissionSpec& spec) {
  const auto pack = sarrt_host::build_pack(spec);
  auto ws = std::make_unique<sarrt::Workspace>();
  EXPECT_EQ(sarrt::init(*ws, pack.data(), pack.size, sarrt::default_options()), sarrt::Status::kOk);
  return sarrt::diagnostics(*ws).remaining_expected;
}

bool mentions(const std::vector<std::string>& v, const std::string& s) {
  for (const auto& x : v)
    if (x.find(s) != std::string::npos) return true;
  return false;
}

class BundledMission : public ::testing::TestWithParam<const char*> {};

// Each bundled mission passes its checks: the prior predictive medians in
// its stated ranges, and the device's prior belief within a factor of 10 of
// the prior predictive median of the detectable targets.
TEST_P(BundledMission, PassesItsPriorChecksAndTheInitBeliefMatchesTheMedian) {
  MissionSpec spec = sarrt_host::parse_mission_file(mission_path(GetParam()));
  spec.checks.samples = 400;  // the test's draws (the CLI uses the mission's)
  const auto pp = sarrt_host::prior_predictive(spec);
  const auto bad = sarrt_host::prior_check_failures(spec, pp);
  for (const auto& b : bad) ADD_FAILURE() << b;
  EXPECT_GE(pp.persons.median, spec.checks.persons_min);
  EXPECT_LE(pp.persons.median, spec.checks.persons_max);
  const double r = init_remaining(spec);
  std::printf("%s: persons median %.4g [%.4g, %.4g], targets median %.4g, init remaining expected %.4g (%.2f x)\n",
              GetParam(), pp.persons.median, pp.persons.q05, pp.persons.q95, pp.targets.median, r,
              r / pp.targets.median);
  EXPECT_NEAR(r, pp.init_belief_total, 1e-9 * r);
  EXPECT_LE(r, 10.0 * pp.targets.median);
  EXPECT_GE(r, 0.1 * pp.targets.median);
}

INSTANTIATE_TEST_SUITE_P(Missions, BundledMission, ::testing::Values("demo", "bayreuth", "kotka", "bayreuth_north"));

// The old default prior of a covariate, N(0, 10²), blows the prior belief
// up (E[exp(eta)] = exp(m + v/2), v = 100 x²): refused,
// naming the term.
TEST(PriorChecks, RefusesADiffuseCoefficientAndNamesIt) {
  MissionSpec spec = sarrt_host::parse_mission_file(mission_path("demo"));
  spec.checks.samples = 200;
  for (auto& f : spec.population.fixed)
    if (f.name == "road") f.prior = sarrt_host::CoefPrior{0.0, 10.0};
  const auto pp = sarrt_host::prior_predictive(spec);
  const auto bad = sarrt_host::prior_check_failures(spec, pp);
  ASSERT_FALSE(bad.empty());
  EXPECT_TRUE(mentions(bad, "prior belief map")) << bad[0];
  EXPECT_TRUE(mentions(bad, "population.road")) << bad[0];
  EXPECT_GT(init_remaining(spec), 10.0 * pp.targets.median);
}

// A population median outside the stated range, too high and too low: refused,
// naming the intercept (the term whose removal moves the median most).
TEST(PriorChecks, RefusesAPopulationOutsideTheRangeAndNamesTheTerm) {
  for (double shift : {+6.0, -6.0}) {
    MissionSpec spec = sarrt_host::parse_mission_file(mission_path("demo"));
    spec.checks.samples = 200;
    spec.population.fixed[0].prior.mean += shift;
    const auto pp = sarrt_host::prior_predictive(spec);
    const auto bad = sarrt_host::prior_check_failures(spec, pp);
    ASSERT_FALSE(bad.empty()) << "shift " << shift;
    EXPECT_TRUE(mentions(bad, shift > 0 ? "above [checks] persons" : "below [checks] persons")) << bad[0];
    EXPECT_TRUE(mentions(bad, "population.intercept")) << bad[0];
  }
  // ... and one cell holding most people
  MissionSpec spec = sarrt_host::parse_mission_file(mission_path("demo"));
  spec.checks.samples = 200;
  spec.checks.max_share = 0.005;
  const auto pp = sarrt_host::prior_predictive(spec);
  EXPECT_TRUE(mentions(sarrt_host::prior_check_failures(spec, pp), "largest single-cell share"));
  spec.checks.enabled = false;
  EXPECT_TRUE(sarrt_host::prior_check_failures(spec, pp).empty());
}

TEST(PriorChecks, ChecksTableIsParsedAndValidated) {
  const std::string path = mission_path("demo");
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string base = ss.str();
  base = base.substr(0, base.find("[checks]"));
  const MissionSpec s = sarrt_host::parse_mission_string(
      base + "[checks]\npersons = [5, 50]\ntargets = [1, 9]\nmax_cell_share = 0.3\nsamples = 50\nseed = 7\n"
             "max_belief_ratio = 4\n",
      path);
  EXPECT_EQ(s.checks.persons_min, 5.0);
  EXPECT_EQ(s.checks.persons_max, 50.0);
  EXPECT_EQ(s.checks.targets_max, 9.0);
  EXPECT_EQ(s.checks.max_share, 0.3);
  EXPECT_EQ(s.checks.samples, 50);
  EXPECT_EQ(s.checks.seed, 7u);
  EXPECT_EQ(s.checks.max_belief_ratio, 4.0);
  for (const char* bad : {"persons = [50, 5]", "persons = 3", "samples = 2.5", "max_cell_share = 2",
                          "max_belief_ratio = 0.5", "bogus = 1"}) {
    EXPECT_THROW(sarrt_host::parse_mission_string(base + "[checks]\n" + bad + "\n", path), sarrt_host::Error) << bad;
  }
}

}  // namespace
