// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// MissionSpec -> mission pack (format version 2 of rt/include/sarrt/pack.hpp).
#include "sarrt_host/pack_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <set>
#include <string>

#include "sarrt/config.hpp"
#include "sarrt/pack.hpp"
#include "sarrt/version.h"
#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/limits.hpp"
#include "sarrt_host/ordering.hpp"

#if __has_include("sarrt/rt.hpp")
#include "sarrt/rt.hpp"
#define SARRT_HOST_HAVE_WORKSPACE 1
#endif

namespace sarrt_host {
namespace {

constexpr const char* kTerrainNames[5] = {"building", "road", "water", "forest", "field"};

std::string part_name(int part) { return part == 0 ? "population" : "injury"; }

bool finite_all(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

template <size_t M>
void copy_name(char (&dst)[M], const std::string& src, const std::string& what) {
  if (src.size() >= M)
    throw Error(what + " '" + src + "' is longer than " + std::to_string(M - 1) + " characters");
  std::memset(dst, 0, M);
  std::memcpy(dst, src.data(), src.size());
}

int cov_index(const MissionSpec& spec, const std::string& name) {
  for (size_t k = 0; k < spec.cov_names.size(); ++k)
    if (spec.cov_names[k] == name) return static_cast<int>(k);
  return -1;
}

void validate_part(const MissionSpec& spec, int part) {
  const PartSpec& ps = part == 0 ? spec.population : spec.injury;
  const std::string where = part_name(part);
  const int p = static_cast<int>(ps.fixed.size());
  if (p > sarrt::kMaxFixed)
    throw Error(where + ": " + std::to_string(p) + " fixed effects exceed this build's capacity kMaxFixed = " +
                std::to_string(sarrt::kMaxFixed));
  if (spec.nx * spec.ny + p > 65535)
    throw Error(where + ": latent dimension " + std::to_string(spec.nx * spec.ny + p) +
                " exceeds 65535 (16-bit row indices of L)");
  if (spec.nx * spec.ny + p > sarrt::kMaxLatent)
    throw Error(where + ": latent dimension exceeds kMaxLatent = " + std::to_string(sarrt::kMaxLatent));
  int intercepts = 0;
  std::set<std::string> seen;
  std::set<std::string> pop_covs, det_covs;
  for (const FixedSpec& f : ps.fixed) {
    const std::string fw = where + ": fixed effect '" + f.name + "'";
    if (f.role < 0 || f.role > 3) throw Error(fw + ": invalid role " + std::to_string(f.role));
    const auto role = static_cast<sarrt::FixedRole>(f.role);
    if (!(f.prior.sd > 0.0) || !std::isfinite(f.prior.sd))
      throw Error(fw + ": prior sd must be finite and > 0 (got " + std::to_string(f.prior.sd) + ")");
    if (!std::isfinite(f.prior.mean)) throw Error(fw + ": prior mean must be finite");
    if (f.intercept) {
      if (role != sarrt::FixedRole::kIntercept) throw Error(fw + ": an intercept must have the intercept role");
      if (++intercepts > 1) throw Error(where + ": more than one intercept");
      continue;
    }
    if (role == sarrt::FixedRole::kIntercept) throw Error(fw + ": intercept role on a covariate");
    if (part == 0 && role == sarrt::FixedRole::kInjury)
      throw Error(fw + ": injury role in the population/detection part");
    if (part == 1 && role != sarrt::FixedRole::kInjury)
      throw Error(fw + ": the injury part takes injury covariates only");
    if (cov_index(spec, f.name) < 0) throw Error(fw + ": unknown covariate");
    const bool det = role == sarrt::FixedRole::kDetection;
    if ((det ? pop_covs : det_covs).count(f.name))
      throw Error(where + ": covariate '" + f.name +
                  "' is in both population and detection (not identifiable, docs/model.md 2)");
    if (!seen.insert(f.name).second) throw Error(fw + ": covariate used twice in the same part");
    (det ? det_covs : pop_covs).insert(f.name);
  }
  const PcPrior& pc = ps.pc;
  if (pc.enabled) {
    if (!(pc.rho0 > 0.0) || !std::isfinite(pc.rho0)) throw Error(where + ": PC prior rho0 must be > 0");
    if (!(pc.sigma0 > 0.0) || !std::isfinite(pc.sigma0)) throw Error(where + ": PC prior sigma0 must be > 0");
    if (!(pc.p_rho > 0.0 && pc.p_rho < 1.0)) throw Error(where + ": PC prior p_rho must be in (0, 1)");
    if (!(pc.p_sigma > 0.0 && pc.p_sigma < 1.0)) throw Error(where + ": PC prior p_sigma must be in (0, 1)");
  }
  if (!std::isfinite(ps.log_rho_init) || !std::isfinite(ps.log_sigma_init))
    throw Error(where + ": initial theta must be finite");
}

void validate_spec(const MissionSpec& spec) {
  if (spec.nx < 1 || spec.ny < 1) throw Error("lattice: nx and ny must be >= 1");
  const long N = static_cast<long>(spec.nx) * spec.ny;
  if (N > sarrt::kMaxCells)
    throw Error("lattice: " + std::to_string(N) + " cells exceed this build's capacity kMaxCells = " +
                std::to_string(sarrt::kMaxCells));
  if (!(spec.width_m > 0.0) || !(spec.height_m > 0.0) || !std::isfinite(spec.width_m) ||
      !std::isfinite(spec.height_m))
    throw Error("region: width and height must be finite and > 0");
  if (!(spec.speed_mps > 0.0) || !std::isfinite(spec.speed_mps)) throw Error("speed must be > 0");
  if (spec.start_cell < 0 || spec.start_cell >= N)
    throw Error("start cell " + std::to_string(spec.start_cell) + " outside the lattice of " + std::to_string(N) +
                " cells");
  if (spec.epsg < 0) throw Error("epsg must be >= 0");
  if (spec.ordering != "amd" && spec.ordering != "metis" && spec.ordering != "best")
    throw Error("ordering '" + spec.ordering + "' unknown (amd, metis, best)");
  if (spec.cov_names.size() != spec.cov.size()) throw Error("covariates: names and columns differ in number");
  if (static_cast<long>(spec.cov.size()) > sarrt::kMaxCovariates)
    throw Error("covariates: " + std::to_string(spec.cov.size()) +
                " exceed this build's capacity kMaxCovariates = " + std::to_string(sarrt::kMaxCovariates));
  std::set<std::string> names;
  for (size_t k = 0; k < spec.cov.size(); ++k) {
    const std::string& nm = spec.cov_names[k];
    if (nm.empty() || nm == "intercept") throw Error("covariates: invalid name '" + nm + "'");
    if (!names.insert(nm).second) throw Error("covariates: duplicate name '" + nm + "'");
    if (static_cast<long>(spec.cov[k].size()) != N)
      throw Error("covariate '" + nm + "': " + std::to_string(spec.cov[k].size()) + " values, expected nx*ny = " +
                  std::to_string(N));
    if (!finite_all(spec.cov[k])) throw Error("covariate '" + nm + "': non-finite value");
  }
  const bool any_terrain =
      std::any_of(spec.terrain.begin(), spec.terrain.end(), [](const auto& v) { return !v.empty(); });
  for (int t = 0; t < 5; ++t) {
    const auto& v = spec.terrain[static_cast<size_t>(t)];
    if (any_terrain && static_cast<long>(v.size()) != N)
      throw Error(std::string("terrain '") + kTerrainNames[t] + "': " + std::to_string(v.size()) +
                  " values, expected nx*ny = " + std::to_string(N));
    for (double x : v)
      if (!std::isfinite(x) || x < 0.0) throw Error(std::string("terrain '") + kTerrainNames[t] + "': value must be >= 0");
    const double bt = spec.explore_min[static_cast<size_t>(t)];
    if (!(bt > 0.0) || !std::isfinite(bt))
      throw Error(std::string("explore minutes of '") + kTerrainNames[t] + "' must be > 0");
  }
  validate_part(spec, 0);
  if (spec.injury.present) validate_part(spec, 1);
  if (!spec.population.present) throw Error("population part must be present");
}

// Terrain fractions normalized as docs/model.md 6: unclassified area counts as
// field; overlapping classes (sum > 1) are scaled down to sum 1.
std::vector<double> normalized_terrain(const MissionSpec& spec, int N) {
  std::vector<double> t(static_cast<size_t>(5 * N), 0.0);
  const bool any = !spec.terrain[0].empty();
  for (int c = 0; c < N; ++c) {
    double f[5] = {0, 0, 0, 0, 0};
    if (any)
      for (int k = 0; k < 5; ++k) f[k] = spec.terrain[static_cast<size_t>(k)][static_cast<size_t>(c)];
    const double sum = f[0] + f[1] + f[2] + f[3] + f[4];
    if (sum > 1.0) {
      for (double& x : f) x /= sum;
    } else {
      f[sarrt::kField] += 1.0 - sum;
    }
    for (int k = 0; k < 5; ++k) t[static_cast<size_t>(k * N + c)] = f[k];
  }
  return t;
}

// Section accumulator: each section at an 8-byte aligned offset.
struct Section {
  std::uint32_t id, type, count;
  std::vector<std::uint8_t> data;
};

template <class T>
Section make_section(std::uint32_t id, sarrt::ElemType type, const T* v, size_t count) {
  Section s{id, static_cast<std::uint32_t>(type), static_cast<std::uint32_t>(count), {}};
  s.data.resize(sizeof(T) * count);
  if (count) std::memcpy(s.data.data(), v, sizeof(T) * count);
  return s;
}
template <class T>
Section make_section(sarrt::SectionId id, int part, sarrt::ElemType type, const std::vector<T>& v) {
  return make_section(static_cast<std::uint32_t>(id) + static_cast<std::uint32_t>(part), type, v.data(), v.size());
}

size_t align8(size_t x) { return (x + 7u) & ~size_t{7}; }

}  // namespace

PackBytes build_pack(const MissionSpec& spec, PackReport* report) {
  validate_spec(spec);
  const int N = spec.nx * spec.ny;
  const double hx = spec.width_m / spec.nx, hy = spec.height_m / spec.ny;
  const QPattern q = build_q_pattern(spec.nx, spec.ny, hx, hy);

  // One ordering of the field block serves both parts (same Q pattern; the
  // dense border is eliminated last, so it does not change the field fill).
  FieldOrdering ord;
  if (spec.ordering == "best") {
    FieldOrdering amd = order_field(q, "amd");
    FieldOrdering metis = order_field(q, "metis");
    ord = metis.nnz_l_field < amd.nnz_l_field ? std::move(metis) : std::move(amd);
  } else {
    ord = order_field(q, spec.ordering);
  }

  std::vector<Section> secs;
  using sarrt::ElemType;
  using sarrt::SectionId;

  sarrt::MissionInfo mi{};
  mi.nx = static_cast<std::uint32_t>(spec.nx);
  mi.ny = static_cast<std::uint32_t>(spec.ny);
  mi.n_cov = static_cast<std::uint32_t>(spec.cov.size());
  mi.start_cell = static_cast<std::uint32_t>(spec.start_cell);
  mi.width_m = spec.width_m;
  mi.height_m = spec.height_m;
  mi.hx = hx;
  mi.hy = hy;
  mi.speed_mps = spec.speed_mps;
  mi.origin_x = spec.origin_x;
  mi.origin_y = spec.origin_y;
  mi.epsg = static_cast<std::uint32_t>(spec.epsg);
  mi.injury_enabled = spec.injury.present ? 1u : 0u;
  copy_name(mi.name, spec.name, "mission name");
  secs.push_back(make_section(static_cast<std::uint32_t>(SectionId::kMission), ElemType::kStruct, &mi, 1));

  std::vector<double> cov;
  cov.reserve(spec.cov.size() * static_cast<size_t>(N));
  for (const auto& col : spec.cov) cov.insert(cov.end(), col.begin(), col.end());
  secs.push_back(make_section(SectionId::kCovariates, 0, ElemType::kF64, cov));
  std::vector<char> names(spec.cov.size() * sarrt::kPackNameLen, '\0');
  for (size_t k = 0; k < spec.cov.size(); ++k) {
    char buf[sarrt::kPackNameLen];
    copy_name(buf, spec.cov_names[k], "covariate name");
    std::memcpy(names.data() + k * sarrt::kPackNameLen, buf, sarrt::kPackNameLen);
  }
  secs.push_back(make_section(SectionId::kCovNames, 0, ElemType::kBytes, names));

  const std::vector<double> terrain = normalized_terrain(spec, N);
  std::vector<double> explore(static_cast<size_t>(N), 0.0);
  for (int c = 0; c < N; ++c)
    for (int k = 0; k < 5; ++k)
      explore[static_cast<size_t>(c)] += terrain[static_cast<size_t>(k * N + c)] * spec.explore_min[static_cast<size_t>(k)];
  secs.push_back(make_section(SectionId::kExploreTime, 0, ElemType::kF64, explore));
  secs.push_back(make_section(SectionId::kQp, 0, ElemType::kI32, q.Qp));
  secs.push_back(make_section(SectionId::kQi, 0, ElemType::kI32, q.Qi));
  secs.push_back(make_section(SectionId::kQL1, 0, ElemType::kF64, q.L1));
  secs.push_back(make_section(SectionId::kQL2, 0, ElemType::kF64, q.L2));

  PackReport rep;
  rep.cells = N;
  rep.nnz_q = q.nnz();
  for (int part = 0; part < 2; ++part) {
    const PartSpec& ps = part == 0 ? spec.population : spec.injury;
    if (!ps.present) continue;
    const int p = static_cast<int>(ps.fixed.size());
    const int n = N + p;
    const Symbolic sym = symbolic_factor(q, p, ord.perm);
    if (sym.nnz_l > sarrt::kMaxNnzL)
      throw Error(part_name(part) + ": nnz(L) = " + std::to_string(sym.nnz_l) +
                  " exceeds this build's capacity kMaxNnzL = " + std::to_string(sarrt::kMaxNnzL));

    sarrt::PartInfo pi{};
    pi.n_fixed = static_cast<std::uint32_t>(p);
    pi.n_latent = static_cast<std::uint32_t>(n);
    pi.nnz_l = static_cast<std::uint32_t>(sym.nnz_l);
    pi.likelihood = static_cast<std::uint32_t>(part);
    if (ps.pc.enabled) {
      pi.rho0 = ps.pc.rho0;
      pi.p_rho = ps.pc.p_rho;
      pi.sigma0 = ps.pc.sigma0;
      pi.p_sigma = ps.pc.p_sigma;
    } else {
      pi.rho0 = pi.sigma0 = 1.0;
      pi.p_rho = pi.p_sigma = 0.0;  // p <= 0: no prior (pack.hpp)
    }
    pi.log_rho_init = ps.log_rho_init != 0.0 ? ps.log_rho_init : std::log(2.0 * (ps.pc.enabled ? ps.pc.rho0 : 3.0 * std::max(hx, hy)));
    pi.log_sigma_init = ps.log_sigma_init;
    secs.push_back(make_section(static_cast<std::uint32_t>(SectionId::kPartInfo) + static_cast<std::uint32_t>(part),
                                ElemType::kStruct, &pi, 1));

    std::vector<sarrt::FixedEffect> fe(static_cast<size_t>(p));
    for (int k = 0; k < p; ++k) {
      const FixedSpec& f = ps.fixed[static_cast<size_t>(k)];
      sarrt::FixedEffect& e = fe[static_cast<size_t>(k)];
      std::memset(&e, 0, sizeof e);
      e.cov_index = f.intercept ? -1 : cov_index(spec, f.name);
      e.role = static_cast<std::uint32_t>(f.role);
      e.prior_mean = f.prior.mean;
      e.prior_sd = f.prior.sd;
      copy_name(e.name, f.intercept ? std::string("intercept") : f.name, "fixed effect name");
    }
    secs.push_back(make_section(SectionId::kFixed, part, ElemType::kStruct, fe));
    secs.push_back(make_section(SectionId::kPerm, part, ElemType::kI32, sym.perm));
    secs.push_back(make_section(SectionId::kLp, part, ElemType::kI32, sym.Lp));
    std::vector<std::uint16_t> li16(sym.Li.begin(), sym.Li.end());
    secs.push_back(make_section(SectionId::kLi, part, ElemType::kU16, li16));

    std::vector<std::int32_t> q2l(static_cast<size_t>(q.nnz()));
    for (int c = 0; c < N; ++c)
      for (int e = q.Qp[static_cast<size_t>(c)]; e < q.Qp[static_cast<size_t>(c) + 1]; ++e)
        q2l[static_cast<size_t>(e)] = slot_of(sym, q.Qi[static_cast<size_t>(e)], c);
    std::vector<std::int32_t> b2l(static_cast<size_t>(N) * static_cast<size_t>(p));
    for (int c = 0; c < N; ++c)
      for (int k = 0; k < p; ++k) b2l[static_cast<size_t>(c * p + k)] = slot_of(sym, N + k, c);
    std::vector<std::int32_t> f2l;
    for (int l = 0; l < p; ++l)
      for (int k = l; k < p; ++k) f2l.push_back(slot_of(sym, N + k, N + l));
    secs.push_back(make_section(SectionId::kQ2L, part, ElemType::kI32, q2l));
    secs.push_back(make_section(SectionId::kB2L, part, ElemType::kI32, b2l));
    secs.push_back(make_section(SectionId::kF2L, part, ElemType::kI32, f2l));

    rep.nnz_l[static_cast<size_t>(part)] = sym.nnz_l;
    rep.flops[static_cast<size_t>(part)] = sym.flops;
    rep.ordering[static_cast<size_t>(part)] = ord.method;
  }

  // Layout: header, section table, sections in insertion order, each 8-aligned.
  size_t off = align8(sizeof(sarrt::PackHeader) + sizeof(sarrt::SectionEntry) * secs.size());
  std::vector<sarrt::SectionEntry> table(secs.size());
  for (size_t k = 0; k < secs.size(); ++k) {
    table[k] = {secs[k].id, secs[k].type, static_cast<std::uint32_t>(off), secs[k].count};
    off = align8(off + secs[k].data.size());
  }
  if (off > std::numeric_limits<std::uint32_t>::max()) throw Error("pack larger than 4 GiB");
  PackBytes out;
  out.size = off;
  out.words.assign(off / 8, 0);
  std::uint8_t* b = out.bytes();
  sarrt::PackHeader h{};
  std::memcpy(h.magic, sarrt::kPackMagic, sizeof h.magic);
  h.version = sarrt::kPackVersion;
  h.writer_version = static_cast<std::uint32_t>(SARRT_VERSION_NUMBER);
  h.header_bytes = sizeof(sarrt::PackHeader);
  h.total_bytes = static_cast<std::uint32_t>(off);
  h.n_sections = static_cast<std::uint32_t>(secs.size());
  h.flags = 0;
  std::memcpy(b + sizeof h, table.data(), sizeof(sarrt::SectionEntry) * table.size());
  for (size_t k = 0; k < secs.size(); ++k)
    if (!secs[k].data.empty()) std::memcpy(b + table[k].offset, secs[k].data.data(), secs[k].data.size());
  std::memcpy(b, &h, sizeof h);
  h.crc32 = sarrt::crc32(b + 24, off - 24);
  std::memcpy(b, &h, sizeof h);

  rep.pack_bytes = static_cast<long>(off);
#ifdef SARRT_HOST_HAVE_WORKSPACE
  rep.workspace_bytes = static_cast<long>(sizeof(sarrt::Workspace));
#endif
  if (report) *report = rep;
  return out;
}

PackBytes read_pack_file(const std::string& path) {
  const std::string buf = read_file_bounded(path, "pack file", input_limits());
  PackBytes p;
  p.size = buf.size();
  p.words.assign((buf.size() + 7) / 8, 0);
  if (!buf.empty()) std::memcpy(p.bytes(), buf.data(), buf.size());
  return p;
}

void write_pack_file(const std::string& path, const PackBytes& pack) { write_file_atomic(path, pack.data(), pack.size); }

std::vector<std::string> profile_misfit(const PackBytes& pack, const sarrt::Capacity& cap) {
  auto scratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView v{};
  const sarrt::Status st = sarrt::validate_pack(pack.data(), pack.size, *scratch, &v);
  if (st != sarrt::Status::kOk) throw Error(std::string("pack does not validate: ") + sarrt::status_name(st));
  std::vector<std::string> why;
  const auto over = [&](const std::string& what, long value, long limit, const char* macro) {
    if (value > limit)
      why.push_back(what + " " + std::to_string(value) + " > " + std::to_string(limit) + " (" + macro + ")");
  };
  over("cells", v.n_cells, cap.max_cells, "SARRT_MAX_CELLS");
  over("covariates", static_cast<long>(v.mission->n_cov), cap.max_covariates, "SARRT_MAX_COVARIATES");
  for (int part = 0; part < 2; ++part) {
    if (!v.part[part].present) continue;
    const std::string pn = part_name(part);
    over(pn + ": fixed effects", v.part[part].p, cap.max_fixed, "SARRT_MAX_FIXED");
    over(pn + ": nnz(L)", v.part[part].nnz_l, cap.max_nnz_l, "SARRT_MAX_NNZ_L");
  }
  return why;
}

}  // namespace sarrt_host
