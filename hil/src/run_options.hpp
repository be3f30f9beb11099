// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// run_options.hpp: the run-budget options that sar-hil and sar-experiment
// share (one definition of their names, ranges and meaning).
#pragma once
#include <CLI/CLI.hpp>

#include "harness.hpp"
#include "sarrt_host/cli.hpp"

namespace sarrt_hil {

/// --plan-iters, --update-iters, --stop-fraction, --t-max on rc (defaults:
/// rc's current values, shown by --help).
inline void add_run_budget_options(CLI::App& app, RunConfig& rc) {
  app.add_option("--plan-iters", rc.plan_iters, "planner budget: MCTS iterations (plans) per decision")
      ->check(sarrt_host::within(1, 100000000));
  app.add_option("--update-iters", rc.update_iters, "update budget: factorizations per part per update")
      ->check(sarrt_host::within(1, 100000));
  app.add_option("--stop-fraction", rc.stop_fraction, "stop a run when this fraction of the targets is found")
      ->check(sarrt_host::above(0.0, 1.0));
  app.add_option("--t-max", rc.t_max_min, "stop a run at this mission time (minutes)")
      ->check(sarrt_host::above(0.0, 1e9));
}

}  // namespace sarrt_hil
