#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest hil_oracle_give_up: the oracle's give-up (harness.hpp, run_oracle: a
# planner's run ends once it cannot beat the best run so far) changes no
# byte of summary.csv and runs.csv against every planner run to its end
# (--oracle-full-runs), on worlds where a later planner beats greedy on the
# truth, so that a cut too early would change the chosen run. Runs go on to
# 0.7 of the targets, so that cutting a run that has already found half
# would change runs.csv too. (Checked: a cut at half the best half-time, and
# a cut that ignores whether half was found, both fail here.)
# Usage: check_oracle_give_up.sh SAR_EXPERIMENT OUTDIR
set -eu
exe=$1 out=$2
rm -rf "$out"
P="--scenarios B,C,D --max-replicates 2 --strategies oracle --plan-iters 2000 --update-iters 3 --stop-fraction 0.7 --t-max 400 -q -j 1"
"$exe" $P --out "$out/give_up" >/dev/null
"$exe" $P --oracle-full-runs --out "$out/full" >/dev/null
for f in summary.csv runs.csv; do
  cmp "$out/give_up/$f" "$out/full/$f" || { echo "the oracle's give-up changed $f"; exit 1; }
done
echo "oracle give-up: summary.csv and runs.csv equal the full runs'"
