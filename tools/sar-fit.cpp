// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sar-fit: fits the rt inference (sarrt::laplace_fit, empirical Bayes with the
// Laplace approximation, docs/model.md 2-4) to a lattice data set given as CSV and
// writes JSON, so it can be checked against R-INLA, TMB or MCMC. See
// tools/README_sar-fit.md.
//
//   sar-fit cells.csv --hx 80 --hy 80 --population building,road --detection forest
//           --injury building [--prior building=2,1] [--part both] -o fit.json
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "sarrt_host/atomic_file.hpp"
#include "sarrt_host/cli.hpp"
#include "sarrt_host/limits.hpp"
#include "sarrt_host/fit_csv.hpp"
#include "sarrt_host/mission.hpp"

namespace {

using sarrt_host::Error;

int run(int argc, char** argv) {
  CLI::App app{"sar-fit: the sarrt Laplace/EB inference on a lattice data set (CSV) -> JSON"};
  std::string csv, out = "-", part = "both";
  std::vector<std::string> priors;
  sarrt_host::FitOptions o;
  bool no_pc = false;
  sarrt_host::capture_defaults(app);
  using sarrt_host::above;
  using sarrt_host::within;
  app.add_option("cells", csv, "cells.csv: i, j, visited, n, m, E, covariates...")->required();
  app.add_option("--hx", o.hx, "cell width (east); rho is in these units")->required()->check(above(0.0, 1e7));
  app.add_option("--hy", o.hy, "cell height (north)")->required()->check(above(0.0, 1e7));
  app.add_option("--population", o.population, "covariates of log lambda (comma-separated)")->delimiter(',');
  app.add_option("--detection", o.detection, "covariates of log r (comma-separated, no intercept)")->delimiter(',');
  app.add_option("--injury", o.injury, "covariates of logit q (comma-separated)")->delimiter(',');
  app.add_option("--prior", priors,
                 "fixed-effect prior NAME=MEAN,SD (NAME, population.NAME or injury.NAME; repeatable; "
                 "default N(0, 10^2) for every coefficient, intercepts included)");
  app.add_option("--rho0", o.rho0, "PC prior: P(rho < rho0) = p_rho (default 3 max(hx, hy))")
      ->check(within(0.0, 1e9));
  app.add_option("--p-rho", o.p_rho, "PC prior probability for rho0")->capture_default_str()->check(above(0.0, 0.999));
  app.add_option("--sigma0", o.sigma0, "PC prior: P(sigma > sigma0) = p_sigma")->capture_default_str()->check(above(0.0, 1e3));
  app.add_option("--p-sigma", o.p_sigma, "PC prior probability for sigma0")->capture_default_str()->check(above(0.0, 0.999));
  app.add_flag("--no-pc-prior", no_pc, "no hyperprior on theta (plain empirical Bayes)");
  app.add_option("--rho-init", o.rho_init, "initial range (default 2 rho0)")->check(within(0.0, 1e9));
  app.add_option("--sigma-init", o.sigma_init, "initial marginal SD")->capture_default_str()->check(above(0.0, 1e3));
  app.add_option("--part", part, "which part to fit")
      ->check(CLI::IsMember({"population", "injury", "both"}))
      ->capture_default_str();
  app.add_option("--max-eb-steps", o.max_eb_steps, "EB trial points (0: the default of laplace_fit_options)")
      ->check(within(0, 100000));
  app.add_option("--eb-grad-tol", o.eb_grad_tol, "EB gradient tolerance (0: the default of laplace_fit_options)")
      ->check(within(0.0, 1e6));
  app.add_option("--ordering", o.ordering, "fill-reducing ordering")
      ->check(CLI::IsMember({"amd", "metis", "best"}))
      ->capture_default_str();
  std::string strategy = "gaussian", int_strategy = "eb";
  app.add_option("--strategy", strategy,
                 "marginals beside the Gaussian ones: simplified.laplace adds skewness-corrected means, "
                 "third cumulants and skew-normal 5 %/95 % quantiles (R-INLA control.inla strategy)")
      ->check(CLI::IsMember({"gaussian", "simplified.laplace"}))
      ->capture_default_str();
  app.add_option("--int-strategy", int_strategy,
                 "theta: eb (plug-in) or ccd (also the marginals integrated over a central composite design; "
                 "R-INLA control.inla int.strategy)")
      ->check(CLI::IsMember({"eb", "ccd"}))
      ->capture_default_str();
  app.add_option("-o,--output", out, "output JSON file ('-': stdout)")->capture_default_str();
  sarrt_host::apply_cli_conventions(app, "sar-fit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  o.pc_prior = !no_pc;
  o.simplified_laplace = strategy == "simplified.laplace";
  o.int_ccd = int_strategy == "ccd";
  o.part = part == "population" ? sarrt_host::FitPart::kPopulation
           : part == "injury"   ? sarrt_host::FitPart::kInjury
                                : sarrt_host::FitPart::kBoth;
  for (const auto& s : priors) {
    auto kv = sarrt_host::parse_prior_option(s);
    if (!o.priors.emplace(kv.first, kv.second).second) throw Error("--prior '" + kv.first + "' given twice");
  }

  const auto table = sarrt_host::read_fit_csv(csv, sarrt_host::fit_needs(o));
  const auto res = sarrt_host::fit_lattice(table, o);
  const std::string text = sarrt_host::fit_result_json(res).dump(1) + "\n";
  if (out == "-") {
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
      throw Error("stdout: write error");
  } else {
    sarrt_host::write_file_atomic(out, text);
  }
  // Summary on stderr (stdout may carry the JSON).
  fmt::print(stderr, "sar-fit: {} x {} cells, {} visited\n", res.nx, res.ny, res.n_visited);
  bool capped = false;
  for (const auto& p : res.parts) {
    fmt::print(stderr,
               "  {:<10} {}: rho {:.6g} sigma {:.6g}  log_ml {:.10g}  log_prior {:.6g}  |grad| {:.1e}  "
               "newton {} eb {} factorizations {}  {:.3f} s\n",
               p.name, p.outcome, p.rho, p.sigma, p.log_ml, p.log_prior,
               std::max(std::abs(p.grad[0]), std::abs(p.grad[1])), p.newton_iterations, p.eb_steps,
               p.factorizations, p.seconds);
    if (!p.eta_mean_ccd.empty())
      fmt::print(stderr, "  {:<10} theta integrated: {} design points, {} factorizations, {} selected inverses\n",
                 p.name, p.ccd.size(), p.ccd_factorizations, p.ccd_selinvs);
    capped = capped || p.outcome != "converged";
  }
  if (capped) fmt::print(stderr, "sar-fit: warning: EB stopped at its iteration cap (see --max-eb-steps)\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "sar-fit: error: {}\n", sarrt_host::failure_message(e, argc, argv));
    return 1;
  }
}
