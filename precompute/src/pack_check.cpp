// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// The runtime's validate_pack + a trial init on a pack before it is written,
// and the search for the cause when the runtime refuses it.
#include "sarrt_host/pack_check.hpp"

#include <fmt/core.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sarrt/pack.hpp"
#include "sarrt/rt.hpp"

namespace sarrt_host {

namespace {

using Sec = sarrt::SectionId;

// The pack's section `id` (+part) as a typed pointer into `p`, and its count.
template <class T>
T* section(PackBytes& p, std::uint32_t id, std::uint32_t* count) {
  sarrt::PackHeader h;
  std::memcpy(&h, p.bytes(), sizeof h);
  for (std::uint32_t k = 0; k < h.n_sections; ++k) {
    sarrt::SectionEntry e;
    const std::size_t at = sizeof h + sizeof e * k;
    if (at + sizeof e > p.size) break;
    std::memcpy(&e, p.bytes() + at, sizeof e);
    if (e.id == id && e.offset < p.size) {
      *count = e.count;
      return reinterpret_cast<T*>(p.bytes() + e.offset);
    }
  }
  *count = 0;
  return nullptr;
}

void fix_crc(PackBytes& p) {
  sarrt::PackHeader h;
  std::memcpy(&h, p.bytes(), sizeof h);
  h.crc32 = sarrt::crc32(p.bytes() + 24, h.total_bytes - 24);
  std::memcpy(p.bytes(), &h, sizeof h);
}

// "validate_pack: <status>" or "init: <status>", empty if both succeed.
std::string runtime_verdict(const PackBytes& p, sarrt::Workspace& ws) {
  auto scratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView view{};
  sarrt::Status s = sarrt::validate_pack(p.data(), p.size, *scratch, &view);
  if (s != sarrt::Status::kOk) return std::string("validate_pack: ") + sarrt::status_name(s);
  s = sarrt::init(ws, p.data(), p.size, sarrt::default_options());
  if (s != sarrt::Status::kOk) return std::string("trial init: ") + sarrt::status_name(s);
  return "";
}

// Mission-file key of fixed effect k of part `part`.
std::string fixed_key(const sarrt::FixedEffect& f, int part) {
  const char* table = part == 1 ? "injury"
                      : f.role == static_cast<std::uint32_t>(sarrt::FixedRole::kDetection) ? "detection"
                                                                                           : "population";
  return fmt::format("{}.{}", table, std::string(f.name, strnlen(f.name, sarrt::kPackNameLen)));
}

struct Suspect {
  std::string what;                      // named in the error
  std::function<void(PackBytes&)> neutralize;
};

std::vector<Suspect> suspects(PackBytes& p) {
  std::vector<Suspect> out;
  std::uint32_t n = 0;
  const auto* mi = section<const sarrt::MissionInfo>(p, static_cast<std::uint32_t>(Sec::kMission), &n);
  if (mi == nullptr || n != 1) return out;
  const std::uint32_t N = mi->nx * mi->ny, nx = mi->nx;
  std::uint32_t cn = 0, nn = 0;
  const auto* cov = section<const double>(p, static_cast<std::uint32_t>(Sec::kCovariates), &cn);
  const auto* names = section<const char>(p, static_cast<std::uint32_t>(Sec::kCovNames), &nn);
  for (std::uint32_t k = 0; cov != nullptr && N > 0 && k < cn / N && (k + 1) * sarrt::kPackNameLen <= nn; ++k) {
    std::uint32_t worst = 0;
    for (std::uint32_t c = 0; c < N; ++c) {
      const double x = cov[k * N + c], w = cov[k * N + worst];
      if (!std::isfinite(x) || (std::isfinite(w) && std::fabs(x) > std::fabs(w))) worst = c;
    }
    const std::string name(names + k * sarrt::kPackNameLen, strnlen(names + k * sarrt::kPackNameLen, sarrt::kPackNameLen));
    out.push_back({fmt::format("covariate '{}': |x| up to {:g} at cell ({}, {})", name, std::fabs(cov[k * N + worst]),
                               worst % nx, worst / nx),
                   [k, N](PackBytes& q) {
                     std::uint32_t c2 = 0;
                     auto* v = section<double>(q, static_cast<std::uint32_t>(Sec::kCovariates), &c2);
                     for (std::uint32_t c = 0; c < N; ++c) v[k * N + c] = 0.0;
                   }});
  }
  const double side = std::max(mi->width_m, mi->height_m);
  for (int part = 0; part < 2; ++part) {
    const std::uint32_t fid = static_cast<std::uint32_t>(Sec::kFixed) + static_cast<std::uint32_t>(part);
    const std::uint32_t pid = static_cast<std::uint32_t>(Sec::kPartInfo) + static_cast<std::uint32_t>(part);
    std::uint32_t fc = 0, pc = 0;
    const auto* fx = section<const sarrt::FixedEffect>(p, fid, &fc);
    for (std::uint32_t k = 0; fx != nullptr && k < fc; ++k)
      out.push_back({fmt::format("{}: prior N(mean {:g}, sd {:g})", fixed_key(fx[k], part), fx[k].prior_mean,
                                 fx[k].prior_sd),
                     [fid, k](PackBytes& q) {
                       std::uint32_t c2 = 0;
                       auto* f = section<sarrt::FixedEffect>(q, fid, &c2);
                       f[k].prior_mean = 0.0;
                       f[k].prior_sd = 1.0;
                     }});
    const auto* pi = section<const sarrt::PartInfo>(p, pid, &pc);
    if (pi != nullptr && pc == 1)
      out.push_back({fmt::format("{}.field: PC prior rho0_m {:g} (p_rho {:g}), sigma0 {:g} (p_sigma {:g})",
                                 part == 0 ? "population" : "injury", pi->rho0, pi->p_rho, pi->sigma0, pi->p_sigma),
                     [pid, side](PackBytes& q) {
                       std::uint32_t c2 = 0;
                       auto* i = section<sarrt::PartInfo>(q, pid, &c2);
                       i->rho0 = side / 4.0;
                       i->sigma0 = 1.0;
                       if (i->p_rho > 0.0) i->p_rho = i->p_sigma = 0.05;
                       i->log_rho_init = std::log(2.0 * i->rho0);
                       i->log_sigma_init = 0.0;
                     }});
  }
  return out;
}

}  // namespace

void check_pack(const PackBytes& pack) {
  // Default-initialized (init needs no zeroed memory): no MiB-sized memset per check.
  const std::unique_ptr<sarrt::Workspace> ws(new sarrt::Workspace);
  const std::string verdict = runtime_verdict(pack, *ws);
  if (verdict.empty()) return;
  PackBytes copy = pack;
  for (const Suspect& s : suspects(copy)) {
    PackBytes trial = pack;
    s.neutralize(trial);
    fix_crc(trial);
    if (runtime_verdict(trial, *ws).empty())
      throw Error(fmt::format("the runtime refuses this pack ({}): cause {} (the pack accepted with it neutralized; "
                              "limits in rt/include/sarrt/pack.hpp, validate_pack)",
                              verdict, s.what));
  }
  throw Error(fmt::format("the runtime refuses this pack ({}); no single covariate or prior explains it", verdict));
}

}  // namespace sarrt_host
