// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Prior predictive checks of a mission: sarrt_host/prior_check.hpp.
#include "sarrt_host/prior_check.hpp"

#include <fmt/core.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "sarrt/belief.hpp"
#include "sarrt/gmrf.hpp"
#include "sarrt/laplace.hpp"
#include "sarrt/pack.hpp"
#include "sarrt_host/pack_writer.hpp"

namespace sarrt_host {
namespace {

using SpMat = Eigen::SparseMatrix<double>;

// exp with the argument capped (absurd priors give huge, finite totals).
double cexp(double x) { return std::exp(std::min(x, 700.0)); }

PredictiveSummary summarize(std::vector<double> v) {
  PredictiveSummary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto q = [&](double p) { return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5)]; };
  s.q05 = q(0.05);
  s.median = q(0.5);
  s.q95 = q(0.95);
  return s;
}

double median(std::vector<double> v) { return summarize(std::move(v)).median; }

// Q(theta) of the pack's field (lower triangle, original cell order).
SpMat q_matrix(const sarrt::PackView& pk, const sarrt::GmrfTable& tab, double log_rho, double log_sigma) {
  const sarrt::QCoef c = sarrt::gmrf_coef(sarrt::gmrf_theta(log_rho, log_sigma), tab.a, -1);
  const int N = pk.n_cells;
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < N; ++j)
    for (int e = pk.Qp[j]; e < pk.Qp[j + 1]; ++e)
      t.emplace_back(pk.Qi[e], j, sarrt::qcoef_entry(c, pk.QL1[e], pk.QL2[e], pk.Qi[e] == j));
  SpMat Q(N, N);
  Q.setFromTriplets(t.begin(), t.end());
  return Q;
}

// One linear-predictor term: a fixed effect (covariate column or intercept)
// or a field, of part 0 (population or detection role) or part 1.
struct Term {
  std::string name;
  int part = 0;            // 0: population part, 1: injury part
  bool detection = false;  // part 0: log r instead of log lambda
  bool field = false;
  const std::vector<double>* x = nullptr;  // covariate column; null: intercept (x = 1)
  double mean = 0, sd = 0;
};

}  // namespace

PriorPredictive prior_predictive(const MissionSpec& spec) { return prior_predictive(spec, build_pack(spec)); }

PriorPredictive prior_predictive(const MissionSpec& spec, const PackBytes& bytes) {
  PriorPredictive out;
  const int S = spec.checks.samples;
  out.samples = S;
  out.injury = spec.injury.present;
  // The pack gives the Q pattern and values exactly as the device uses them.
  auto scratch = std::make_unique<sarrt::PackScratch>();
  sarrt::PackView pk{};
  if (sarrt::validate_pack(bytes.data(), bytes.size, *scratch, &pk) != sarrt::Status::kOk)
    throw Error("prior check: the mission's pack does not validate");
  auto tab = std::make_unique<sarrt::GmrfTableBuffer>();
  if (sarrt::gmrf_init(pk, tab.get()) != sarrt::Status::kOk) throw Error("prior check: gmrf_init failed");
  const int N = pk.n_cells;
  const double area_km2 = tab->a * 1e-6;
  const double hmin = std::min(tab->hx, tab->hy), ext = std::max(spec.width_m, spec.height_m);

  std::vector<Term> terms;
  const int nparts = out.injury ? 2 : 1;
  for (int part = 0; part < nparts; ++part) {
    const PartSpec& ps = part == 0 ? spec.population : spec.injury;
    for (const FixedSpec& f : ps.fixed) {
      Term t;
      t.part = part;
      t.detection = f.role == static_cast<int>(sarrt::FixedRole::kDetection);
      t.name = std::string(part == 1 ? "injury." : t.detection ? "detection." : "population.") + f.name;
      if (!f.intercept) {
        const auto it = std::find(spec.cov_names.begin(), spec.cov_names.end(), f.name);
        if (it == spec.cov_names.end()) throw Error("prior check: unknown covariate " + f.name);
        t.x = &spec.cov[static_cast<std::size_t>(it - spec.cov_names.begin())];
      }
      t.mean = f.prior.mean;
      t.sd = f.prior.sd;
      terms.push_back(t);
    }
    Term fld;
    fld.part = part;
    fld.field = true;
    fld.name = part == 0 ? "population.field" : "injury.field";
    terms.push_back(fld);
  }
  const std::size_t T = terms.size();
  std::vector<double> terms_var;

  // Fields: one symbolic analysis, a numeric factorization per draw of theta.
  Eigen::SimplicialLLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>> llt;
  llt.analyzePattern(q_matrix(pk, *tab, pk.part[0].info->log_rho_init, pk.part[0].info->log_sigma_init));
  std::mt19937_64 rng(spec.checks.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  const auto draw_field = [&](int part, std::vector<double>& xi) {
    const sarrt::PartInfo& info = *pk.part[part].info;
    double lr = info.log_rho_init, ls = info.log_sigma_init;
    const sarrt::PcPriorParams pc = sarrt::pc_prior_params(info);
    // PC prior (docs/model.md 3): 1/rho ~ Exp(l1), sigma ~ Exp(l2).
    if (pc.rho_on) lr = -std::log(-std::log(1.0 - unif(rng)) / pc.l1);
    if (pc.sigma_on) ls = std::log(-std::log(1.0 - unif(rng)) / pc.l2);
    lr = std::clamp(lr, std::log(0.5 * hmin), std::log(10.0 * ext));  // the runtime's theta box
    ls = std::clamp(ls, -6.0, 3.0);
    llt.factorize(q_matrix(pk, *tab, lr, ls));
    if (llt.info() != Eigen::Success) throw Error("prior check: Q(theta) not positive definite");
    Eigen::VectorXd z(N);
    for (int c = 0; c < N; ++c) z[c] = gauss(rng);
    const Eigen::VectorXd y = llt.matrixU().solve(z);
    const Eigen::VectorXd x = llt.permutationPinv() * y;
    for (int c = 0; c < N; ++c) xi[static_cast<std::size_t>(c)] = x[c];
  };

  // Per draw: every term's per-cell contribution, then the three quantities
  // with all terms and with each term removed (common random numbers).
  std::vector<std::vector<double>> contrib(T, std::vector<double>(static_cast<std::size_t>(N)));
  std::vector<double> persons(static_cast<std::size_t>(S)), targets(persons), share(persons);
  std::vector<std::vector<double>> persons_wo(T, persons), targets_wo(T, persons), share_wo(T, persons);
  std::vector<double> lp(static_cast<std::size_t>(N)), ld(lp), li(lp);
  for (int s = 0; s < S; ++s) {
    for (std::size_t k = 0; k < T; ++k) {
      Term& t = terms[k];
      auto& v = contrib[k];
      if (t.field) {
        draw_field(t.part, v);
        continue;
      }
      const double b = t.mean + t.sd * gauss(rng);
      for (int c = 0; c < N; ++c) v[static_cast<std::size_t>(c)] = b * (t.x ? (*t.x)[static_cast<std::size_t>(c)] : 1.0);
    }
    std::fill(lp.begin(), lp.end(), 0.0);
    std::fill(ld.begin(), ld.end(), 0.0);
    std::fill(li.begin(), li.end(), 0.0);
    for (std::size_t k = 0; k < T; ++k) {
      auto& dst = terms[k].part == 1 ? li : terms[k].detection ? ld : lp;
      for (int c = 0; c < N; ++c) dst[static_cast<std::size_t>(c)] += contrib[k][static_cast<std::size_t>(c)];
    }
    // without = -1: all terms; else term `without` removed
    const auto eval = [&](long without, double& P, double& Tg, double& Sh) {
      const Term* w = without >= 0 ? &terms[static_cast<std::size_t>(without)] : nullptr;
      const std::vector<double>* wc = without >= 0 ? &contrib[static_cast<std::size_t>(without)] : nullptr;
      P = 0.0;
      Tg = 0.0;
      double mx = 0.0;
      for (int c = 0; c < N; ++c) {
        const auto cc = static_cast<std::size_t>(c);
        double a = lp[cc], d = ld[cc], q = li[cc];
        if (w) (w->part == 1 ? q : w->detection ? d : a) -= (*wc)[cc];
        const double lam = area_km2 * cexp(a);
        P += lam;
        mx = std::max(mx, lam);
        double tg = lam * cexp(d);
        if (out.injury) tg *= 1.0 / (1.0 + std::exp(-q));
        Tg += tg;
      }
      Sh = P > 0.0 ? mx / P : 0.0;
    };
    const auto ss = static_cast<std::size_t>(s);
    eval(-1, persons[ss], targets[ss], share[ss]);
    for (std::size_t k = 0; k < T; ++k) eval(static_cast<long>(k), persons_wo[k][ss], targets_wo[k][ss], share_wo[k][ss]);
  }
  // The device's prior belief (what init() computes): the Laplace posterior
  // with no data at the pack's initial theta, then the belief map.
  {
    auto ls = std::make_unique<sarrt::LaplaceScratchBuffer>();
    auto d = std::make_unique<sarrt::PartDataBuffer>();
    std::vector<std::unique_ptr<sarrt::PartPosterior>> post;
    for (int part = 0; part < nparts; ++part) {
      sarrt::LaplaceModel m{};
      post.push_back(std::make_unique<sarrt::PartPosterior>());
      if (sarrt::laplace_model_init(pk, part, *tab, &m) != sarrt::Status::kOk ||
          sarrt::part_data_clear(d.get(), m.likelihood, N) != sarrt::Status::kOk)
        throw Error("prior check: cannot bind model part " + std::to_string(part));
      sarrt::laplace_posterior_clear(m, post.back().get());
      if (sarrt::laplace_at_theta(m, *d, m.theta_init, sarrt::laplace_update_options(m), *ls, post.back().get(),
                                  nullptr) != sarrt::Status::kOk)
        throw Error("prior check: the prior posterior of part " + std::to_string(part) + " failed");
    }
    std::vector<std::uint8_t> explored(static_cast<std::size_t>(N), 0);
    std::vector<double> mu(static_cast<std::size_t>(N));
    const sarrt::PartPosterior& p0 = *post[0];
    const sarrt::PartPosterior* p1 = nparts == 2 ? post[1].get() : nullptr;
    sarrt::belief_map(N, area_km2, p0.eta_mean, p0.eta_var, p1 ? p1->eta_mean : nullptr, p1 ? p1->eta_var : nullptr,
                      explored.data(), mu.data());
    out.init_belief_total = 0.0;
    for (double v : mu) out.init_belief_total += v;
    // Each term's prior variance in eta, at the cell where it is largest.
    for (std::size_t k = 0; k < T; ++k) {
      const Term& t = terms[k];
      double v = 0.0;
      if (t.field) {
        const double sg = std::exp(pk.part[t.part].info->log_sigma_init);
        v = sg * sg;
      } else {
        for (int c = 0; c < N; ++c) {
          const double x = t.x ? (*t.x)[static_cast<std::size_t>(c)] : 1.0;
          v = std::max(v, x * x * t.sd * t.sd);
        }
      }
      terms_var.push_back(v);
    }
  }
  out.persons = summarize(persons);
  out.targets = summarize(targets);
  out.max_share = summarize(share);
  for (std::size_t k = 0; k < T; ++k)
    out.terms.push_back(
        PriorTerm{terms[k].name, median(persons_wo[k]), median(targets_wo[k]), median(share_wo[k]), terms_var[k]});
  return out;
}

std::vector<std::string> prior_check_failures(const MissionSpec& spec, const PriorPredictive& pp) {
  std::vector<std::string> f;
  const PriorChecks& k = spec.checks;
  if (!k.enabled) return f;
  // The term whose removal moves the median furthest in direction dir (-1:
  // down, +1: up).
  const auto driver = [&](double PriorTerm::*field, double dir) {
    const PriorTerm* best = nullptr;
    for (const PriorTerm& t : pp.terms)
      if (!best || dir * (t.*field - best->*field) > 0.0) best = &t;
    return best ? fmt::format("; driven by {} (median {:.3g} without it)", best->name, best->*field) : std::string();
  };
  const auto range = [&](const char* what, const char* key, double med, double lo, double hi, double PriorTerm::*fld) {
    if (med > hi)
      f.push_back(fmt::format("prior predictive median of {} is {:.3g}, above [checks] {} = [{:.3g}, {:.3g}]{}", what,
                              med, key, lo, hi, driver(fld, -1.0)));
    else if (med < lo)
      f.push_back(fmt::format("prior predictive median of {} is {:.3g}, below [checks] {} = [{:.3g}, {:.3g}]{}", what,
                              med, key, lo, hi, driver(fld, +1.0)));
  };
  range("persons (expected, whole region)", "persons", pp.persons.median, k.persons_min, k.persons_max,
        &PriorTerm::persons_median);
  range(pp.injury ? "detectable injured (the belief's total)" : "detectable persons (the belief's total)", "targets",
        pp.targets.median, k.targets_min, k.targets_max, &PriorTerm::targets_median);
  const double ratio = pp.targets.median > 0.0 ? pp.init_belief_total / pp.targets.median : 0.0;
  if (!(ratio <= k.max_belief_ratio) || !(ratio >= 1.0 / k.max_belief_ratio)) {
    const PriorTerm* big = nullptr;
    for (const PriorTerm& t : pp.terms)
      if (!big || t.eta_var > big->eta_var) big = &t;
    f.push_back(fmt::format("the prior belief map sums to {:.3g} expected targets, {:.3g} x the prior predictive median "
                            "{:.3g} (allowed: [checks] max_belief_ratio = {:.3g}); E[exp(eta)] = exp(m + v/2) is "
                            "driven by the prior variance v, largest term {} (variance up to {:.3g})",
                            pp.init_belief_total, ratio, pp.targets.median, k.max_belief_ratio,
                            big ? big->name : "?", big ? big->eta_var : 0.0));
  }
  if (pp.max_share.median > k.max_share)
    f.push_back(fmt::format("prior predictive median of the largest single-cell share of persons is {:.3g}, above "
                            "[checks] max_cell_share = {:.3g}{}",
                            pp.max_share.median, k.max_share, driver(&PriorTerm::max_share_median, -1.0)));
  return f;
}

std::string prior_predictive_text(const MissionSpec& spec, const PriorPredictive& pp) {
  const auto line = [](const char* what, const PredictiveSummary& s) {
    return fmt::format("    {:<28} median {:10.4g}   90 % interval [{:.4g}, {:.4g}]\n", what, s.median, s.q05, s.q95);
  };
  std::string t = fmt::format("  prior predictive ({} draws, seed {}; theta from the PC prior):\n", pp.samples,
                              spec.checks.seed);
  t += line("persons (expected)", pp.persons);
  t += line(pp.injury ? "detectable injured" : "detectable persons", pp.targets);
  t += line("largest single-cell share", pp.max_share);
  t += fmt::format("    device prior belief (init): {:.4g} expected targets ({:.3g} x the median)\n",
                   pp.init_belief_total, pp.targets.median > 0 ? pp.init_belief_total / pp.targets.median : 0.0);
  t += "    median of persons / targets without each term:\n";
  for (const PriorTerm& x : pp.terms)
    t += fmt::format("      {:<24} {:10.4g} / {:10.4g}\n", x.name, x.persons_median, x.targets_median);
  return t;
}

}  // namespace sarrt_host
