// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Host pack writer: round trip through sarrt::validate_pack, the L pattern
// against brute-force boolean elimination, Q entries against a dense
// construction, slot maps, CRC corruption, spec validation.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <filesystem>
#include <functional>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "sarrt/pack.hpp"
#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/gis.hpp"
#include "sarrt_host/mission.hpp"
#include "sarrt_host/ordering.hpp"
#include "sarrt_host/pack_check.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace {

using sarrt_host::Error;
using sarrt_host::FixedSpec;
using sarrt_host::MissionSpec;

FixedSpec fixed(const std::string& name, sarrt::FixedRole role) {
  FixedSpec f;
  f.name = name;
  f.intercept = role == sarrt::FixedRole::kIntercept;
  f.role = static_cast<int>(role);
  return f;
}

// nx x ny lattice, covariates building, road, forest, bump; population:
// intercept + building + road, detection: forest; injury: intercept + bump.
MissionSpec small_spec(int nx, int ny, const std::string& ordering = "best", bool injury = true) {
  MissionSpec s;
  s.name = "test";
  s.nx = nx;
  s.ny = ny;
  s.width_m = 80.0 * nx;
  s.height_m = 70.0 * ny;
  s.ordering = ordering;
  const int N = nx * ny;
  s.cov_names = {"building", "road", "forest", "bump"};
  s.cov.assign(4, std::vector<double>(static_cast<size_t>(N)));
  for (int c = 0; c < N; ++c) {
    s.cov[0][static_cast<size_t>(c)] = 0.1 * (c % 3);
    s.cov[1][static_cast<size_t>(c)] = 0.05 * (c % 5);
    s.cov[2][static_cast<size_t>(c)] = 0.3 * ((c / 2) % 2);
    s.cov[3][static_cast<size_t>(c)] = std::exp(-0.01 * c);
  }
  for (int t = 0; t < 5; ++t) s.terrain[static_cast<size_t>(t)].assign(static_cast<size_t>(N), 0.0);
  s.terrain[0] = s.cov[0];
  s.terrain[1] = s.cov[1];
  s.terrain[3] = s.cov[2];
  s.population.fixed = {fixed("intercept", sarrt::FixedRole::kIntercept),
                        fixed("building", sarrt::FixedRole::kPopulation),
                        fixed("road", sarrt::FixedRole::kPopulation),
                        fixed("forest", sarrt::FixedRole::kDetection)};
  s.injury.present = injury;
  s.injury.fixed = {fixed("intercept", sarrt::FixedRole::kIntercept), fixed("bump", sarrt::FixedRole::kInjury)};
  return s;
}

struct Validated {
  sarrt_host::PackBytes bytes;
  std::unique_ptr<sarrt::PackScratch> scratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView view{};
  sarrt::Status status = sarrt::Status::kInvalidArgument;
};

std::unique_ptr<Validated> build_and_validate(const MissionSpec& s, sarrt_host::PackReport* rep = nullptr) {
  auto v = std::make_unique<Validated>();
  v->bytes = sarrt_host::build_pack(s, rep);
  v->status = sarrt::validate_pack(v->bytes.data(), v->bytes.size, *v->scratch, &v->view);
  return v;
}

// Dense 5-point Neumann Laplacian, built independently of build_q_pattern.
Eigen::MatrixXd dense_laplacian(int nx, int ny, double hx, double hy) {
  const int N = nx * ny;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(N, N);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      if (i + 1 < nx) { L(c, c + 1) = L(c + 1, c) = -1.0 / (hx * hx); }
      if (j + 1 < ny) { L(c, c + nx) = L(c + nx, c) = -1.0 / (hy * hy); }
    }
  for (int c = 0; c < N; ++c) L(c, c) = -(L.row(c).sum());
  return L;
}

TEST(HostPack, RoundTripValidates) {
  sarrt_host::PackReport rep;
  auto v = build_and_validate(small_spec(7, 5), &rep);
  ASSERT_EQ(v->status, sarrt::Status::kOk) << sarrt::status_name(v->status);
  EXPECT_EQ(v->view.n_cells, 35);
  EXPECT_TRUE(v->view.part[0].present);
  EXPECT_TRUE(v->view.part[1].present);
  EXPECT_EQ(v->view.part[0].p, 4);
  EXPECT_EQ(v->view.part[1].p, 2);
  EXPECT_EQ(rep.cells, 35);
  EXPECT_EQ(rep.nnz_q, v->view.nnz_q);
  EXPECT_EQ(rep.nnz_l[0], v->view.part[0].nnz_l);
  EXPECT_EQ(rep.pack_bytes, static_cast<long>(v->bytes.size));
  EXPECT_EQ(v->bytes.size % 8, 0u);
  EXPECT_EQ(v->view.part[0].fixed[3].role, static_cast<std::uint32_t>(sarrt::FixedRole::kDetection));
  EXPECT_EQ(v->view.part[0].fixed[3].cov_index, 2);
  EXPECT_EQ(v->view.part[0].fixed[0].cov_index, -1);
  EXPECT_STREQ(v->view.part[0].fixed[1].name, "building");
  EXPECT_STREQ(v->view.cov_names + 3 * sarrt::kPackNameLen, "bump");
}

TEST(HostPack, PersonsOnlyHasNoInjuryPart) {
  auto v = build_and_validate(small_spec(6, 4, "amd", false));
  ASSERT_EQ(v->status, sarrt::Status::kOk) << sarrt::status_name(v->status);
  EXPECT_EQ(v->view.mission->injury_enabled, 0u);
  EXPECT_FALSE(v->view.part[1].present);
}

TEST(HostPack, Deterministic) {
  for (const char* ord : {"amd", "metis", "best"}) {
    const auto a = sarrt_host::build_pack(small_spec(9, 6, ord));
    const auto b = sarrt_host::build_pack(small_spec(9, 6, ord));
    ASSERT_EQ(a.size, b.size);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size), 0) << ord;
  }
}

// Brute-force boolean elimination of P~'s pattern under the pack's
// permutation: eliminating pivot k connects all its later neighbours.
TEST(HostPack, PatternMatchesDenseSymbolicElimination) {
  for (const char* ord : {"amd", "metis"}) {
    const int nx = 8, ny = 6, N = nx * ny;
    auto v = build_and_validate(small_spec(nx, ny, ord));
    ASSERT_EQ(v->status, sarrt::Status::kOk);
    for (int part = 0; part < 2; ++part) {
      const sarrt::PartView& pv = v->view.part[part];
      const int n = pv.n, p = pv.p;
      std::vector<int> iperm(static_cast<size_t>(n));
      for (int k = 0; k < n; ++k) iperm[static_cast<size_t>(pv.perm[k])] = k;
      std::vector<std::vector<char>> G(static_cast<size_t>(n), std::vector<char>(static_cast<size_t>(n), 0));
      auto set = [&](int a, int b) {
        const int pa = iperm[static_cast<size_t>(a)], pb = iperm[static_cast<size_t>(b)];
        G[static_cast<size_t>(pa)][static_cast<size_t>(pb)] = G[static_cast<size_t>(pb)][static_cast<size_t>(pa)] = 1;
      };
      // P's pattern from scratch: |di|+|dj| <= 2 on the lattice, dense border and fixed block.
      for (int c = 0; c < N; ++c)
        for (int d = 0; d < N; ++d) {
          const int di = std::abs(c % nx - d % nx), dj = std::abs(c / nx - d / nx);
          if (di + dj <= 2) set(c, d);
        }
      for (int a = 0; a < n; ++a)
        for (int k = 0; k < p; ++k) set(a, N + k);
      for (int k = 0; k < n; ++k)
        for (int i = k + 1; i < n; ++i)
          if (G[static_cast<size_t>(i)][static_cast<size_t>(k)])
            for (int j = k + 1; j < n; ++j)
              if (G[static_cast<size_t>(j)][static_cast<size_t>(k)]) G[static_cast<size_t>(i)][static_cast<size_t>(j)] = 1;
      int s = 0;
      for (int k = 0; k < n; ++k) {
        ASSERT_EQ(pv.Lp[k], s);
        int parent = -1;
        for (int i = k + 1; i < n; ++i)
          if (G[static_cast<size_t>(i)][static_cast<size_t>(k)]) {
            if (parent < 0) parent = i;
            ASSERT_LT(s, pv.nnz_l);
            ASSERT_EQ(pv.Li[s], i) << ord << " part " << part << " column " << k;
            ++s;
          }
        EXPECT_EQ(pv.Lp[k + 1] > pv.Lp[k] ? int(pv.Li[pv.Lp[k]]) : -1, parent);  // the elimination tree
      }
      EXPECT_EQ(pv.Lp[n], s);
      EXPECT_EQ(pv.nnz_l, s);
      for (int k = 0; k < p; ++k) EXPECT_EQ(pv.perm[N + k], N + k);  // fixed effects last
    }
  }
}

TEST(HostPack, QEntriesMatchDenseMaternPrecision) {
  const int nx = 6, ny = 5, N = nx * ny;
  const MissionSpec s = small_spec(nx, ny);
  auto v = build_and_validate(s);
  ASSERT_EQ(v->status, sarrt::Status::kOk);
  const double hx = s.width_m / nx, hy = s.height_m / ny, a = hx * hy;
  const Eigen::MatrixXd L = dense_laplacian(nx, ny, hx, hy);
  const double kappa = std::sqrt(8.0) / 150.0, tau = 0.37;
  const Eigen::MatrixXd K = kappa * kappa * Eigen::MatrixXd::Identity(N, N) + L;
  const Eigen::MatrixXd Qd = tau * tau * a * K * K;
  Eigen::MatrixXd Qp = Eigen::MatrixXd::Zero(N, N);
  const sarrt::PackView& pk = v->view;
  for (int c = 0; c < N; ++c)
    for (int e = pk.Qp[c]; e < pk.Qp[c + 1]; ++e) {
      const int r = pk.Qi[e];
      EXPECT_NEAR(pk.QL1[e], L(r, c), 1e-15);
      const double q = tau * tau * a *
                       ((r == c ? std::pow(kappa, 4) : 0.0) + 2.0 * kappa * kappa * pk.QL1[e] + pk.QL2[e]);
      Qp(r, c) = Qp(c, r) = q;
    }
  EXPECT_LE((Qp - Qd).cwiseAbs().maxCoeff(), 1e-12 * Qd.cwiseAbs().maxCoeff());
  // Every structurally non-zero entry of Q is in the pattern.
  int nz = 0;
  for (int c = 0; c < N; ++c)
    for (int r = c; r < N; ++r)
      if (Qd(r, c) != 0.0) ++nz;
  EXPECT_EQ(nz, pk.nnz_q);
}

TEST(HostPack, SlotMapsPointAtRowAndColumn) {
  const int nx = 7, ny = 4, N = nx * ny;
  auto v = build_and_validate(small_spec(nx, ny, "metis"));
  ASSERT_EQ(v->status, sarrt::Status::kOk);
  for (int part = 0; part < 2; ++part) {
    const sarrt::PartView& pv = v->view.part[part];
    const int n = pv.n, p = pv.p;
    std::vector<int> iperm(static_cast<size_t>(n)), col_of(static_cast<size_t>(pv.nnz_l));
    for (int k = 0; k < n; ++k) iperm[static_cast<size_t>(pv.perm[k])] = k;
    for (int j = 0; j < n; ++j)
      for (int s = pv.Lp[j]; s < pv.Lp[j + 1]; ++s) col_of[static_cast<size_t>(s)] = j;
    auto check = [&](int slot, int a, int b) {
      const int pa = iperm[static_cast<size_t>(a)], pb = iperm[static_cast<size_t>(b)];
      if (a == b) {
        EXPECT_EQ(slot, pa);
        return;
      }
      ASSERT_GE(slot, n);
      const int s = slot - n;
      EXPECT_EQ(col_of[static_cast<size_t>(s)], std::min(pa, pb));
      EXPECT_EQ(pv.Li[s], std::max(pa, pb));
    };
    for (int c = 0; c < N; ++c)
      for (int e = v->view.Qp[c]; e < v->view.Qp[c + 1]; ++e) check(pv.q2l[e], v->view.Qi[e], c);
    for (int c = 0; c < N; ++c)
      for (int k = 0; k < p; ++k) check(pv.b2l[c * p + k], N + k, c);
    int e = 0;
    for (int l = 0; l < p; ++l)
      for (int k = l; k < p; ++k) check(pv.f2l[e++], N + k, N + l);
  }
}

TEST(HostPack, AnyCorruptedByteFailsValidation) {
  auto v = build_and_validate(small_spec(4, 3));
  ASSERT_EQ(v->status, sarrt::Status::kOk);
  sarrt::PackView out{};
  for (size_t b = 0; b < v->bytes.size; ++b) {
    sarrt_host::PackBytes c = v->bytes;
    c.bytes()[b] ^= 0x5A;
    const sarrt::Status st = sarrt::validate_pack(c.data(), c.size, *v->scratch, &out);
    EXPECT_NE(st, sarrt::Status::kOk) << "byte " << b;
    if (b >= 24) EXPECT_EQ(st, sarrt::Status::kBadChecksum) << "byte " << b;
  }
}

TEST(HostPack, FileRoundTrip) {
  const auto a = sarrt_host::build_pack(small_spec(5, 5));
  const std::string path = ::testing::TempDir() + "host_pack_roundtrip.sarpack";
  sarrt_host::write_pack_file(path, a);
  const auto b = sarrt_host::read_pack_file(path);
  ASSERT_EQ(a.size, b.size);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size), 0);
  EXPECT_THROW(sarrt_host::read_pack_file("/nonexistent/dir/x.sarpack"), Error);
}

void expect_error(const MissionSpec& s, const std::string& needle) {
  try {
    sarrt_host::build_pack(s);
    ADD_FAILURE() << "no error, expected: " << needle;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// Issue 14 finding 7: packs the runtime refuses (validate_pack or a trial
// init) are refused before they are written, with the cause named.
void expect_check_names(const MissionSpec& s, const std::vector<std::string>& needles) {
  const auto pack = sarrt_host::build_pack(s);  // the writer itself accepts these
  try {
    sarrt_host::check_pack(pack);
    ADD_FAILURE() << "check_pack accepted a pack the runtime refuses, expected: " << needles.front();
  } catch (const Error& e) {
    for (const std::string& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

TEST(HostPack, CheckPackRefusesWhatTheRuntimeRefusesAndNamesTheCause) {
  EXPECT_NO_THROW(sarrt_host::check_pack(sarrt_host::build_pack(small_spec(6, 4))));
  for (const double big : {1e5, 1e300}) {
    MissionSpec s = small_spec(6, 4);
    s.cov[3][9] = big;  // "bump", cell (3, 1)
    expect_check_names(s, {"validate_pack", "covariate 'bump'", "cell (3, 1)"});
  }
  {
    MissionSpec s = small_spec(6, 4);
    s.population.fixed[0].prior.sd = 5000;
    expect_check_names(s, {"validate_pack", "population.intercept", "sd 5000"});
  }
  {
    MissionSpec s = small_spec(6, 4);
    s.population.fixed[0].prior.sd = 1e-200;
    // (validate_pack refuses it since prior SDs are bounded below; before, the trial init did)
    expect_check_names(s, {"the runtime refuses", "population.intercept", "sd 1e-200"});
  }
  {
    MissionSpec s = small_spec(6, 4);
    s.population.pc.rho0 = 1e300;
    expect_check_names(s, {"the runtime refuses", "population.field", "rho0_m 1e+300"});
  }
  {
    MissionSpec s = small_spec(6, 4);
    s.injury.fixed[1].prior.mean = -4000;
    expect_check_names(s, {"validate_pack", "injury.bump", "mean -4000"});
  }
  {
    MissionSpec s = small_spec(6, 4);
    s.population.fixed[3].prior.sd = 2000;
    expect_check_names(s, {"detection.forest", "sd 2000"});
  }
}

TEST(HostPack, RejectsInvalidSpecs) {
  {
    auto s = small_spec(5, 4);
    s.population.fixed.push_back(fixed("building", sarrt::FixedRole::kDetection));
    expect_error(s, "both population and detection");
  }
  {
    auto s = small_spec(5, 4);
    s.cov[1].pop_back();
    expect_error(s, "covariate 'road': 19 values, expected nx*ny = 20");
  }
  {
    auto s = small_spec(5, 4);
    s.population.fixed[1].prior.sd = 0.0;
    expect_error(s, "prior sd must be finite and > 0");
  }
  {
    auto s = small_spec(5, 4);
    s.injury.fixed.push_back(fixed("nope", sarrt::FixedRole::kInjury));
    expect_error(s, "'nope': unknown covariate");
  }
  {
    auto s = small_spec(100, 70);
    expect_error(s, "kMaxCells");
  }
  {
    auto s = small_spec(5, 4);
    while (static_cast<int>(s.population.fixed.size()) <= sarrt::kMaxFixed)
      s.population.fixed.push_back(s.population.fixed.back());
    expect_error(s, "kMaxFixed");
  }
  {
    auto s = small_spec(5, 4);
    for (int k = 0; k <= sarrt::kMaxCovariates; ++k) {
      s.cov_names.push_back("extra" + std::to_string(k));
      s.cov.push_back(s.cov[0]);
    }
    expect_error(s, "kMaxCovariates");
  }
  {
    auto s = small_spec(5, 4);
    s.start_cell = 20;
    expect_error(s, "start cell 20 outside");
  }
  {
    auto s = small_spec(5, 4);
    s.population.pc.p_rho = 1.5;
    expect_error(s, "p_rho must be in (0, 1)");
  }
  {
    auto s = small_spec(5, 4);
    s.terrain[2].resize(3);
    expect_error(s, "terrain 'water': 3 values");
  }
  {
    auto s = small_spec(5, 4);
    s.ordering = "colamd";
    expect_error(s, "ordering 'colamd' unknown");
  }
}

TEST(HostPack, ExploreTimesFromNormalizedTerrain) {
  auto s = small_spec(3, 2);
  for (auto& t : s.terrain) std::fill(t.begin(), t.end(), 0.0);
  s.terrain[3][0] = 1.0;                       // all forest: 2 min
  s.terrain[0][1] = 0.5;                       // half building, rest field: 0.5 + 0.25
  s.terrain[0][2] = 1.0, s.terrain[2][2] = 1.0;  // overlapping: scaled to 0.5 / 0.5
  auto v = build_and_validate(s);
  ASSERT_EQ(v->status, sarrt::Status::kOk);
  EXPECT_DOUBLE_EQ(v->view.explore_time[0], 2.0);
  EXPECT_DOUBLE_EQ(v->view.explore_time[1], 0.75);
  EXPECT_DOUBLE_EQ(v->view.explore_time[2], 0.875);
  EXPECT_DOUBLE_EQ(v->view.explore_time[3], 0.5);
}

}  // namespace

namespace {

// The paper's lattice: AMD vs METIS fill (printed), "best" keeps the smaller,
// and nnz(L) of P = field fill + dense border rows + dense fixed block.
TEST(HostPack, AmdVsMetisFillOn50x33) {
  auto s = small_spec(50, 33, "best");
  const int N = 50 * 33;
  const auto q = sarrt_host::build_q_pattern(50, 33, s.width_m / 50, s.height_m / 33);
  const auto amd = sarrt_host::order_field(q, "amd");
  const auto metis = sarrt_host::order_field(q, "metis");
  sarrt_host::PackReport rep;
  sarrt_host::build_pack(s, &rep);
  const long p0 = static_cast<long>(s.population.fixed.size());
  const auto full = [&](long f, long p) { return f + N * p + p * (p - 1) / 2; };
  std::printf("50 x 33, p = %ld: nnz(L) AMD %ld, METIS (%s) %ld; chosen %s %ld, %.2f MFLOP\n", p0,
              full(amd.nnz_l_field, p0), metis.variant.c_str(), full(metis.nnz_l_field, p0), rep.ordering[0].c_str(),
              rep.nnz_l[0], rep.flops[0] / 1e6);
  EXPECT_EQ(rep.nnz_l[0], std::min(full(amd.nnz_l_field, p0), full(metis.nnz_l_field, p0)));
  EXPECT_EQ(rep.ordering[0], amd.nnz_l_field <= metis.nnz_l_field ? "amd" : "metis");
  sarrt_host::PackReport ra, rm;
  s.ordering = "amd";
  sarrt_host::build_pack(s, &ra);
  s.ordering = "metis";
  sarrt_host::build_pack(s, &rm);
  EXPECT_EQ(ra.nnz_l[0], full(amd.nnz_l_field, p0));
  EXPECT_EQ(rm.nnz_l[0], full(metis.nnz_l_field, p0));
  EXPECT_LT(rep.nnz_l[0], sarrt::kMaxNnzL);
}

}  // namespace

// ---------------------------------------------------------------------------
// Issue 14 finding 8: outputs are written atomically (temporary file in the
// same directory, fsync, rename): a write that fails (file-size limit, full
// disk) leaves the previous file as it was and no temporary behind.

namespace {

std::string slurp(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return "<missing>";
  std::string s;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  std::fclose(f);
  return s;
}

// Files of `dir` whose name contains ".tmp." (left-over temporaries).
int temporaries(const std::string& dir) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "sarrt_atomic_" + name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Runs f in a child with RLIMIT_FSIZE = limit bytes and SIGXFSZ ignored (so
// that write(2) fails with EFBIG instead of killing the process). Returns
// the child's exit status: f's value, 90 + the error's presence if it threw.
int with_file_size_limit(rlim_t limit, const std::function<int()>& f) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit r{limit, limit};
    ::setrlimit(RLIMIT_FSIZE, &r);
    int rc = 0;
    try {
      rc = f();
    } catch (const Error& e) {
      rc = std::string(e.what()).find("left as it was") != std::string::npos ? 91 : 90;
    } catch (...) {
      rc = 89;
    }
    ::_exit(rc);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

// Runs a program (argv[0] a path) with its output to `log`, in a child with
// the file-size limit (0: none). Returns its exit status.
int run_program(const std::vector<std::string>& argv, const std::string& log, rlim_t limit = 0) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    if (limit > 0) {
      std::signal(SIGXFSZ, SIG_IGN);
      const rlimit r{limit, limit};
      ::setrlimit(RLIMIT_FSIZE, &r);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

}  // namespace

TEST(HostAtomicOutput, FileSizeLimitKeepsThePreviousPack) {
  const std::string dir = fresh_dir("fsize");
  const std::string path = dir + "/mission.sarpack";
  const auto small = sarrt_host::build_pack(small_spec(3, 2));
  const auto big = sarrt_host::build_pack(small_spec(12, 10));
  ASSERT_GT(big.size, 20000u);
  sarrt_host::write_pack_file(path, small);
  const std::string before = slurp(path);
  ASSERT_EQ(before.size(), small.size);
  // 10,000 bytes allowed: the new pack is cut short while being written.
  EXPECT_EQ(with_file_size_limit(10000, [&] {
              sarrt_host::write_pack_file(path, big);
              return 0;
            }),
            91);
  EXPECT_TRUE(slurp(path) == before) << "previous file changed";
  EXPECT_EQ(temporaries(dir), 0);
  // Without the limit the new pack replaces the old one.
  sarrt_host::write_pack_file(path, big);
  EXPECT_EQ(slurp(path).size(), big.size);
  EXPECT_EQ(temporaries(dir), 0);
}

TEST(HostAtomicOutput, FullDiskAndFailingProducers) {
  // /dev/full: every write fails with ENOSPC. A device is written in place
  // (never renamed over), and the error names it.
  try {
    sarrt_host::write_file_atomic("/dev/full", std::string(1000, 'x'));
    ADD_FAILURE() << "write to /dev/full succeeded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
  }
  struct stat st {};
  ASSERT_EQ(::stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  // A producer that fails half-way (a streamed CSV whose writer throws).
  const std::string dir = fresh_dir("producer");
  const std::string path = dir + "/summary.csv";
  sarrt_host::write_file_atomic(path, std::string("old\n"));
  EXPECT_THROW(sarrt_host::write_stream_atomic(path,
                                               [](std::ostream& os) {
                                                 os << "new,partial\n";
                                                 throw Error("simulated failure");
                                               }),
               Error);
  EXPECT_EQ(slurp(path), "old\n");
  EXPECT_EQ(temporaries(dir), 0);
  // A streamed CSV under a file-size limit.
  EXPECT_EQ(with_file_size_limit(2000, [&] {
              sarrt_host::write_stream_atomic(path, [](std::ostream& os) {
                for (int k = 0; k < 1000; ++k) os << k << ",0.123456789\n";
              });
              return 0;
            }),
            91);
  EXPECT_EQ(slurp(path), "old\n");
  EXPECT_EQ(temporaries(dir), 0);
  // A directory that does not exist: nothing created, the error names the path.
  try {
    sarrt_host::write_file_atomic(dir + "/no/such/dir/x.csv", std::string("x"));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/no/such/dir/x.csv"), std::string::npos) << e.what();
  }
}

TEST(HostAtomicOutput, GeoTiffUnderAFileSizeLimit) {
  const std::string dir = fresh_dir("tif");
  const std::string path = dir + "/cov.tif";
  sarrt_host::LatticeWindow win;
  win.xmin = 0;
  win.ymin = 0;
  win.xmax = 4000;
  win.ymax = 2700;
  win.nx = 50;
  win.ny = 33;
  std::vector<std::vector<double>> cols(3, std::vector<double>(50 * 33));
  std::uint32_t x = 1;
  for (auto& c : cols)
    for (double& v : c) v = (x = x * 1664525u + 1013904223u) / 4294967296.0;  // incompressible
  sarrt_host::write_covariate_geotiff(path, win, "", {"a"}, {cols[0]});
  const std::string before = slurp(path);
  ASSERT_GT(before.size(), 1000u);
  EXPECT_EQ(with_file_size_limit(before.size() + 2000, [&] {
              sarrt_host::write_covariate_geotiff(path, win, "", {"a", "b", "c"}, cols);
              return 0;
            }),
            91);
  EXPECT_TRUE(slurp(path) == before) << "previous file changed";
  EXPECT_EQ(temporaries(dir), 0);
}

#ifdef SARRT_PRECOMPUTE_EXE
// The command line as the issue ran it: with the file size limited,
// sar-precompute exits 1 and the previous good pack is still there
// (it used to truncate it to 51,200 bytes... of a pack of another mission).
// And a pack the runtime would refuse is not written at all (finding 7).
TEST(HostAtomicOutput, SarPrecomputeKeepsThePreviousPack) {
  const std::string dir = fresh_dir("cli");
  const std::string exe = SARRT_PRECOMPUTE_EXE;
  const std::string missions = std::string(SARRT_SOURCE_DIR) + "/tests/fuzz/missions/";
  const std::string pack = dir + "/out.sarpack", log = dir + "/log.txt";
  ASSERT_EQ(run_program({exe, missions + "tiny_persons.toml", "-o", pack}, log), 0) << slurp(log);
  const std::string before = slurp(pack);
  ASSERT_LT(before.size(), 4096u);
  EXPECT_EQ(run_program({exe, missions + "small_bumps.toml", "-o", pack}, log, 4096), 1);
  EXPECT_NE(slurp(log).find(std::strerror(EFBIG)), std::string::npos) << slurp(log);
  EXPECT_TRUE(slurp(pack) == before) << "previous pack changed: " << slurp(log);
  EXPECT_EQ(run_program({exe, missions + "small_bumps.toml", "-o", "/dev/full"}, log), 1);
  EXPECT_NE(slurp(log).find(std::strerror(ENOSPC)), std::string::npos) << slurp(log);
  // The pack is written before the report: a failing report leaves a complete new pack.
  EXPECT_EQ(run_program({exe, missions + "small_bumps.toml", "-o", pack, "--report", "/dev/full"}, log), 1);
  EXPECT_NE(slurp(log).find(std::strerror(ENOSPC)), std::string::npos) << slurp(log);
  EXPECT_EQ(temporaries(dir), 0);
  const std::string before2 = slurp(pack);
  ASSERT_EQ(run_program({exe, missions + "small_bumps.toml", "-o", dir + "/again.sarpack"}, log), 0);
  EXPECT_TRUE(slurp(dir + "/again.sarpack") == before2);
  // A mission whose pack the runtime refuses (prior sd 5000 > the runtime's 1e3).
  const std::string bad = dir + "/bad.toml";
  sarrt_host::write_file_atomic(bad, slurp(missions + "small_bumps.toml") +
                                         "\n[population.intercept]\nmean = 0.0\nsd = 5000.0\n");
  EXPECT_EQ(run_program({exe, bad, "-o", pack}, log), 1);
  EXPECT_NE(slurp(log).find("population.intercept"), std::string::npos) << slurp(log);
  EXPECT_NE(slurp(log).find("sd 5000"), std::string::npos) << slurp(log);
  EXPECT_TRUE(slurp(pack) == before2) << "previous pack changed: " << slurp(log);
}
#endif
