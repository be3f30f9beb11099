// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// bench_update: inference cost on the paper's 50 x 33 lattice (4000 x 2700 m),
// 5 fixed effects per part, about 30 % of cells visited (data simulated from
// the model). Benchmarks:
//   BM_IncrementalUpdate  one new observation (both parts): laplace_update with
//                         the default update options (mode + EB step + marginals)
//   BM_SimplifiedLaplaceUpdate, BM_ThetaIntegrationUpdate, BM_CorrectedUpdate
//                         the same with the corrections of issue 13 (simplified
//                         Laplace, theta integration, both)
//   BM_ThirdCumulants     laplace_third_cumulants of both parts at the fitted
//                         state (skew-normal marginals, issue 13): from the
//                         selected inverse, and by one solve per visited cell
//   BM_FitFromScratch     laplace_fit of both parts (to convergence)
//   BM_Factorization      one assemble-free numeric factorization + one selected
//                         inverse of part 0's P (for the arithmetic of the budget)
// Counters: median_ms / p90_ms over the iterations (per-iteration wall time),
// factorizations and selected inverses per update.
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "icount.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/ldl.hpp"
#include "sarrt/marginals.hpp"
#include "sarrt/pack.hpp"
#include "sarrt_host/mission.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace {

sarrt_host::FixedSpec fixed(const char* name, sarrt::FixedRole role) {
  sarrt_host::FixedSpec f;
  f.name = name;
  f.intercept = role == sarrt::FixedRole::kIntercept;
  f.role = static_cast<int>(role);
  f.prior.mean = 0.0;
  f.prior.sd = 3.0;
  return f;
}

struct Setup {
  int N = 0;
  sarrt_host::MissionSpec spec;
  sarrt_host::PackBytes bytes;
  std::unique_ptr<sarrt::PackScratch> ps = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView view{};
  std::unique_ptr<sarrt::GmrfTableBuffer> tab = std::make_unique<sarrt::GmrfTableBuffer>();
  sarrt::LaplaceModel model[2]{};
  std::unique_ptr<sarrt::LaplaceScratchBuffer> s = std::make_unique<sarrt::LaplaceScratchBuffer>();
  std::unique_ptr<sarrt::PartDataBuffer> data[2], data0[2];
  std::unique_ptr<sarrt::PartPosterior> post[2], post0[2];
  std::vector<int> unvisited;
  std::vector<double> eta[2];
  std::mt19937_64 rng{11};
};

Setup& setup() {
  static std::unique_ptr<Setup> g;
  if (g) return *g;
  g = std::make_unique<Setup>();
  Setup& S = *g;
  const int nx = 50, ny = 33;
  S.N = nx * ny;
  auto& sp = S.spec;
  sp.nx = nx;
  sp.ny = ny;
  sp.width_m = 4000;
  sp.height_m = 2700;
  sp.cov_names = {"building", "road", "water", "forest", "bump"};
  sp.cov.assign(5, std::vector<double>(static_cast<size_t>(S.N)));
  for (int c = 0; c < S.N; ++c) {
    const int i = c % nx, j = c / nx;
    sp.cov[0][static_cast<size_t>(c)] = 0.5 + 0.5 * std::sin(0.3 * i) * std::cos(0.2 * j);
    sp.cov[1][static_cast<size_t>(c)] = (i % 7 == 0 || j % 9 == 0) ? 0.5 : 0.05;
    sp.cov[2][static_cast<size_t>(c)] = (i > 40 && j < 10) ? 0.8 : 0.0;
    sp.cov[3][static_cast<size_t>(c)] = j > 20 ? 0.6 : 0.1;
    sp.cov[4][static_cast<size_t>(c)] = std::exp(-((i - 20.0) * (i - 20.0) + (j - 15.0) * (j - 15.0)) / 50.0);
  }
  for (int t = 0; t < 5; ++t) sp.terrain[static_cast<size_t>(t)].assign(static_cast<size_t>(S.N), 0.2);
  using R = sarrt::FixedRole;
  sp.population.fixed = {fixed("intercept", R::kIntercept), fixed("building", R::kPopulation),
                         fixed("road", R::kPopulation), fixed("water", R::kPopulation),
                         fixed("forest", R::kDetection)};
  sp.injury.fixed = {fixed("intercept", R::kIntercept), fixed("building", R::kInjury), fixed("road", R::kInjury),
                     fixed("water", R::kInjury), fixed("bump", R::kInjury)};
  S.bytes = sarrt_host::build_pack(sp);
  if (sarrt::validate_pack(S.bytes.data(), S.bytes.size, *S.ps, &S.view) != sarrt::Status::kOk) std::abort();
  if (sarrt::gmrf_init(S.view, S.tab.get()) != sarrt::Status::kOk) std::abort();
  // Truth: smooth fields (sum of a few sinusoids) plus covariate effects.
  for (int part = 0; part < 2; ++part) {
    if (sarrt::laplace_model_init(S.view, part, *S.tab, &S.model[part]) != sarrt::Status::kOk) std::abort();
    S.eta[part].resize(static_cast<size_t>(S.N));
    for (int c = 0; c < S.N; ++c) {
      const int i = c % nx, j = c / nx;
      const double xi = 0.7 * std::sin(0.21 * i + 0.4 * part) + 0.5 * std::cos(0.17 * j + 0.3 * i * 0.1);
      S.eta[part][static_cast<size_t>(c)] =
          (part == 0 ? 1.0 + 0.8 * sp.cov[0][static_cast<size_t>(c)] : -1.0 + 1.2 * sp.cov[4][static_cast<size_t>(c)]) + xi;
    }
    S.data[part] = std::make_unique<sarrt::PartDataBuffer>();
    S.data0[part] = std::make_unique<sarrt::PartDataBuffer>();
    S.post[part] = std::make_unique<sarrt::PartPosterior>();
    S.post0[part] = std::make_unique<sarrt::PartPosterior>();
    (void)sarrt::part_data_clear(S.data[part].get(), part, S.N);
    sarrt::laplace_posterior_clear(S.model[part], S.post[part].get());
  }
  std::vector<int> cells(static_cast<size_t>(S.N));
  for (int c = 0; c < S.N; ++c) cells[static_cast<size_t>(c)] = c;
  std::shuffle(cells.begin(), cells.end(), S.rng);
  const int n_vis = (S.N * 3) / 10;
  for (int v = 0; v < S.N; ++v) {
    const int c = cells[static_cast<size_t>(v)];
    if (v >= n_vis) {
      S.unvisited.push_back(c);
      continue;
    }
    std::poisson_distribution<int> pd(std::exp(S.eta[0][static_cast<size_t>(c)]));
    const int n = pd(S.rng);
    std::binomial_distribution<int> bd(n, 1.0 / (1.0 + std::exp(-S.eta[1][static_cast<size_t>(c)])));
    (void)sarrt::part_data_add(S.data[0].get(), c, n, 1.0);
    (void)sarrt::part_data_add(S.data[1].get(), c, bd(S.rng), n);
  }
  for (int part = 0; part < 2; ++part) {
    if (sarrt::laplace_fit(S.model[part], *S.data[part], sarrt::laplace_fit_options(S.model[part]), *S.s,
                           S.post[part].get(), nullptr) != sarrt::Status::kOk)
      std::abort();
    sarrt::part_data_copy(*S.data[part], S.data0[part].get());
    std::memcpy(static_cast<void*>(S.post0[part].get()), S.post[part].get(), sizeof(sarrt::PartPosterior));
  }
  return S;
}

// CPU time of this thread (ms): robust when the machine is shared.
double thread_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

void set_stats(benchmark::State& state, std::vector<double>& ms) {
  std::sort(ms.begin(), ms.end());
  if (ms.empty()) return;
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p90_ms"] = ms[(ms.size() * 9) / 10];
  state.counters["max_ms"] = ms.back();
}

// sla: with the simplified-Laplace correction (issue 13), same observations.
// ti: with the theta integration in laplace_update (issue 13; cap 200 so
// that the whole design fits: design_points counts the points mixed).
void incremental_update(benchmark::State& state, bool sla, bool ti = false) {
  Setup& S = setup();
  std::mt19937_64 rng = S.rng;  // the same observations for both variants
  std::vector<double> ms, cpu;
  double facts = 0, selinvs = 0, newton = 0, eb = 0, points = 0;
  std::size_t k = 0;
  // ti: the plain update of the same observations beside it (its own
  // posteriors; the EB path is the same), for the ratio in one run.
  std::unique_ptr<sarrt::PartPosterior> plain[2] = {std::make_unique<sarrt::PartPosterior>(),
                                                    std::make_unique<sarrt::PartPosterior>()};
  for (auto _ : state) {
    state.PauseTiming();
    // A search in progress: starting from the fitted state (30 % visited),
    // each iteration observes one more cell and updates from the previous
    // update's posterior (100 iterations: 30 % -> 36 % visited).
    if (k == 0) {
      for (int part = 0; part < 2; ++part) {
        sarrt::part_data_copy(*S.data0[part], S.data[part].get());
        std::memcpy(static_cast<void*>(S.post[part].get()), S.post0[part].get(), sizeof(sarrt::PartPosterior));
        std::memcpy(static_cast<void*>(plain[part].get()), S.post0[part].get(), sizeof(sarrt::PartPosterior));
      }
    }
    const int c = S.unvisited[k++ % S.unvisited.size()];
    std::poisson_distribution<int> pd(std::exp(S.eta[0][static_cast<size_t>(c)]));
    const int n = pd(rng);
    (void)sarrt::part_data_add(S.data[0].get(), c, n, 1.0);
    (void)sarrt::part_data_add(S.data[1].get(), c, n / 3, n);
    if (ti) {
      const bench_icount::Region region("update (both parts, the same observations)", 1);
      for (int part = 0; part < 2; ++part)
        if (sarrt::laplace_update(S.model[part], *S.data[part], sarrt::laplace_update_options(S.model[part]),
                                  sarrt::Budget{40, 0}, nullptr, *S.s, plain[part].get(), nullptr) != sarrt::Status::kOk)
          state.SkipWithError("update failed");
    }
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_ms();
    {
      const bench_icount::Region region(ti ? (sla ? "update with theta integration and simplified Laplace (both parts)"
                                                  : "update with theta integration (both parts)")
                                           : sla ? "update with simplified Laplace (both parts)"
                                                 : "update (both parts)",
                                        1);
      for (int part = 0; part < 2; ++part) {
        sarrt::LaplaceReport rep{};
        sarrt::LaplaceOptions lo = sarrt::laplace_update_options(S.model[part]);
        lo.simplified_laplace = sla;
        lo.theta_integration = ti;
        const sarrt::Status st =
            sarrt::laplace_update(S.model[part], *S.data[part], lo, sarrt::Budget{ti ? 200 : 40, 0}, nullptr, *S.s,
                                  S.post[part].get(), &rep);
        if (st != sarrt::Status::kOk) state.SkipWithError("update failed");
        points += rep.design_points;
        facts += rep.factorizations;
        selinvs += rep.selinvs;
        newton += rep.newton_iterations;
        eb += rep.eb_steps;
      }
    }
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(thread_ms() - c0);
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(cpu.begin(), cpu.end());
  state.counters["cpu_median_ms"] = cpu[cpu.size() / 2];
  state.counters["cpu_p90_ms"] = cpu[(cpu.size() * 9) / 10];
  const double it = static_cast<double>(state.iterations());
  state.counters["factorizations"] = facts / it;
  state.counters["selinvs"] = selinvs / it;
  state.counters["newton_steps"] = newton / it;
  state.counters["eb_trials"] = eb / it;
  if (ti) state.counters["design_points"] = points / it;
  set_stats(state, ms);
}
void BM_IncrementalUpdate(benchmark::State& state) { incremental_update(state, false); }
BENCHMARK(BM_IncrementalUpdate)->Unit(benchmark::kMillisecond)->Iterations(100)->MeasureProcessCPUTime();
void BM_SimplifiedLaplaceUpdate(benchmark::State& state) { incremental_update(state, true); }
BENCHMARK(BM_SimplifiedLaplaceUpdate)->Unit(benchmark::kMillisecond)->Iterations(100)->MeasureProcessCPUTime();
// The first 10 of the same observations (about 6 x a plain update each).
void BM_ThetaIntegrationUpdate(benchmark::State& state) { incremental_update(state, false, true); }
BENCHMARK(BM_ThetaIntegrationUpdate)->Unit(benchmark::kMillisecond)->Iterations(10)->MeasureProcessCPUTime();
void BM_CorrectedUpdate(benchmark::State& state) { incremental_update(state, true, true); }
BENCHMARK(BM_CorrectedUpdate)->Unit(benchmark::kMillisecond)->Iterations(10)->MeasureProcessCPUTime();

// Theta integration (CCD, 8 design points beyond the EB mode) at the fitted
// state, both parts: the cost of laplace_integrate_theta per call.
void BM_ThetaIntegration(benchmark::State& state) {
  Setup& S = setup();
  auto work = std::make_unique<sarrt::PartPosterior>();
  std::vector<double> m(static_cast<size_t>(S.N)), v(static_cast<size_t>(S.N));
  double facts = 0, selinvs = 0;
  for (auto _ : state) {
    const bench_icount::Region region("theta integration (both parts)", 1);
    for (int part = 0; part < 2; ++part) {
      sarrt::ThetaIntegration ti{};
      sarrt::LaplaceReport rep{};
      if (sarrt::laplace_integrate_theta(S.model[part], *S.data0[part], sarrt::laplace_update_options(S.model[part]),
                                         sarrt::Budget{1000, 0}, nullptr, *S.s, *S.post0[part], work.get(), m.data(),
                                         v.data(), &ti, &rep) != sarrt::Status::kOk)
        state.SkipWithError("integration failed");
      facts += rep.factorizations;
      selinvs += rep.selinvs;
    }
  }
  state.counters["factorizations"] = facts / static_cast<double>(state.iterations());
  state.counters["selinvs"] = selinvs / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ThetaIntegration)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_ThirdCumulants(benchmark::State& state) {
  Setup& S = setup();
  std::vector<double> k3(static_cast<size_t>(S.N));
  for (auto _ : state) {
    for (auto method : {sarrt::CumulantMethod::kSelectedInverse, sarrt::CumulantMethod::kExactSolves}) {
      const bench_icount::Region region(method == sarrt::CumulantMethod::kSelectedInverse
                                            ? "third cumulants, selected inverse (both parts)"
                                            : "third cumulants, exact solves (both parts)",
                                        1);
      for (int part = 0; part < 2; ++part)
        if (sarrt::laplace_third_cumulants(S.model[part], *S.data0[part], sarrt::laplace_update_options(S.model[part]),
                                           *S.s, *S.post0[part], method, k3.data()) != sarrt::Status::kOk)
          state.SkipWithError("third cumulants failed");
    }
  }
}
BENCHMARK(BM_ThirdCumulants)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_FitFromScratch(benchmark::State& state) {
  Setup& S = setup();
  std::vector<double> ms;
  double facts = 0, eb = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int part = 0; part < 2; ++part) {
      sarrt::LaplaceReport rep{};
      sarrt::laplace_posterior_clear(S.model[part], S.post[part].get());
      if (sarrt::laplace_fit(S.model[part], *S.data0[part], sarrt::laplace_fit_options(S.model[part]), *S.s,
                             S.post[part].get(), &rep) != sarrt::Status::kOk)
        state.SkipWithError("fit failed");
      facts += rep.factorizations;
      eb += rep.eb_steps;
    }
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["factorizations"] = facts / static_cast<double>(state.iterations());
  state.counters["eb_trials"] = eb / static_cast<double>(state.iterations());
  set_stats(state, ms);
}
BENCHMARK(BM_FitFromScratch)->Unit(benchmark::kMillisecond)->Iterations(5);

// One factorization and one selected inverse of part 0's P at the fitted mode
// (values rebuilt by laplace_at_theta once, then copied back each iteration).
void BM_FactorAndSelinv(benchmark::State& state) {
  Setup& S = setup();
  const sarrt::LaplaceModel& m = S.model[0];
  const std::size_t total = static_cast<std::size_t>(m.n + m.part->nnz_l);
  // A factorizable matrix in V: rebuild P by a fresh at-theta run, then keep
  // its factor's input by re-running assemble via laplace_at_theta is not
  // public; instead time ldl_factor on the selected inverse's input, which
  // is P itself: we reconstruct P = L D L' is expensive, so use Q + I.
  std::vector<double> V0(total, 0.0);
  const sarrt::GmrfTheta t = sarrt::gmrf_theta(S.post0[0]->theta[0], S.post0[0]->theta[1]);
  sarrt::gmrf_add_to_slots(S.view, m.part->q2l, sarrt::gmrf_coef(t, S.tab->a, -1),
                          sarrt::ldl_one_segment(V0.data(), static_cast<std::int32_t>(total)));
  for (int c = 0; c < S.N; ++c) V0[static_cast<std::size_t>(m.part->q2l[S.view.Qp[c]])] += 1.0;
  for (int k = 0; k < m.p; ++k) V0[static_cast<std::size_t>(m.part->f2l[k * m.p - (k * (k - 1)) / 2])] += 1.0;
  std::vector<double> V(total), x(static_cast<std::size_t>(m.n), 0.0);
  std::vector<std::int32_t> iw(static_cast<std::size_t>(3 * m.n));
  const sarrt::LdlWork work{x.data(), iw.data()};
  const sarrt::LdlValues vals = sarrt::ldl_one_segment(V.data(), static_cast<std::int32_t>(total));
  std::vector<double> fms, sms, fcpu, scpu;
  for (auto _ : state) {
    std::copy(V0.begin(), V0.end(), V.begin());
    const double c0 = thread_ms();
    const auto t0 = std::chrono::steady_clock::now();
    if (sarrt::ldl_factor(m.pat, vals, work, 0.0, nullptr) != sarrt::Status::kOk) state.SkipWithError("factor");
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_ms();
    sarrt::ldl_selinv(m.pat, vals, work);
    const auto t2 = std::chrono::steady_clock::now();
    fcpu.push_back(c1 - c0);
    scpu.push_back(thread_ms() - c1);
    fms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    sms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  std::sort(fms.begin(), fms.end());
  std::sort(sms.begin(), sms.end());
  state.counters["factor_median_ms"] = fms[fms.size() / 2];
  state.counters["selinv_median_ms"] = sms[sms.size() / 2];
  std::sort(fcpu.begin(), fcpu.end());
  std::sort(scpu.begin(), scpu.end());
  state.counters["factor_cpu_median_ms"] = fcpu[fcpu.size() / 2];
  state.counters["selinv_cpu_median_ms"] = scpu[scpu.size() / 2];
  state.counters["nnz_l"] = static_cast<double>(m.part->nnz_l);
}
BENCHMARK(BM_FactorAndSelinv)->Unit(benchmark::kMillisecond)->Iterations(50);

}  // namespace

BENCHMARK_MAIN();
