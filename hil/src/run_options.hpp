// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// run_options.hpp: the run-budget options that sar-hil and sar-experiment
// share (one definition of their names, ranges and meaning), and the
// harness's MAVLink identity.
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

/// --sysid, --compid: the MAVLink identity of the harness, which emulates
/// the vehicle's autopilot (1..255 each; docs/link-protocol.md, Identity).
inline void add_identity_options(CLI::App& app, int& sysid, int& compid) {
  app.add_option("--sysid", sysid,
                 "MAVLink system id of the harness (the emulated vehicle); the node must be in this system")
      ->check(sarrt_host::within(1, 255))
      ->capture_default_str();
  app.add_option("--compid", compid,
                 "MAVLink component id of the harness (1 = MAV_COMP_ID_AUTOPILOT1); the node's --autopilot-compid")
      ->check(sarrt_host::within(1, 255))
      ->capture_default_str();
}

}  // namespace sarrt_hil
