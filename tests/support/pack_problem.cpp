// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// pack_problem.cpp: see pack_problem.hpp.
#include "pack_problem.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

namespace sarrt_test {

const PackFile& committed_pack(const std::string& name) {
  static std::map<std::string, PackFile> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  PackFile& p = cache[name];
  const std::string path = std::string(SARRT_TEST_PACK_DIR) + "/" + name + ".sarpack";
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    ADD_FAILURE() << "cannot open " << path << " (tools/make_test_packs makes it)";
    return p;
  }
  std::vector<unsigned char> bytes;
  unsigned char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) bytes.insert(bytes.end(), buf, buf + n);
  std::fclose(f);
  p.size = bytes.size();
  p.words.assign(bytes.size() / 8 + 1, 0);
  std::copy(bytes.begin(), bytes.end(), p.bytes());
  return p;
}

DenseProblem dense_problem_from_pack(const sarrt::PackView& v, int part, const sarrt::PartData& d) {
  const sarrt::PartView& pv = v.part[part];
  const sarrt::PartInfo& info = *pv.info;
  const int N = v.n_cells;
  DenseProblem pb;
  pb.nx = static_cast<int>(v.mission->nx);
  pb.ny = static_cast<int>(v.mission->ny);
  pb.hx = v.mission->hx;
  pb.hy = v.mission->hy;
  pb.likelihood = static_cast<int>(info.likelihood);
  pb.X.resize(N, pv.p);
  pb.beta_mean.resize(pv.p);
  pb.beta_sd.resize(pv.p);
  for (int k = 0; k < pv.p; ++k) {
    const sarrt::FixedEffect& f = pv.fixed[k];
    for (int c = 0; c < N; ++c) pb.X(c, k) = f.cov_index < 0 ? 1.0 : v.covariates[f.cov_index * N + c];
    pb.beta_mean(k) = f.prior_mean;
    pb.beta_sd(k) = f.prior_sd;
  }
  pb.pc_on = info.p_rho > 0.0;
  pb.rho0 = info.rho0;
  pb.p_rho = info.p_rho;
  pb.sigma0 = info.sigma0;
  pb.p_sigma = info.p_sigma;
  for (int k = 0; k < d.n_visited; ++k) {
    const int c = d.visited[k];
    pb.cells.push_back(c);
    pb.y.push_back(d.y[c]);
    pb.e.push_back(d.e[c]);
  }
  return pb;
}

}  // namespace sarrt_test
