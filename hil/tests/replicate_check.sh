#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# One world per (scenario, replicate, world seed) whatever tool draws it:
# sar-hil --replicate 1 must reproduce sar-experiment's run 1 of scenario D
# exactly (targets, half-time, end time, decisions), and sar-experiment's
# run must not depend on the order of --scenarios.
# usage: replicate_check.sh BUILD_HIL_DIR SCENARIO_DIR OUT_DIR
set -eu
B=$1; S=$2; O=$3
rm -rf "$O"; mkdir -p "$O"
OPTS="--strategies mctsjump --plan-iters 300 --update-iters 2 --t-max 60 --stop-fraction 0.5"
"$B/sar-experiment" --scenario-dir "$S" --scenarios C,D --replicates 2 $OPTS -j 2 -q --out "$O/cd" >/dev/null
"$B/sar-experiment" --scenario-dir "$S" --scenarios D,C --replicates 2 $OPTS -j 2 -q --out "$O/dc" >/dev/null
"$B/sar-hil" --scenario "$S/D.toml" --replicate 1 $OPTS --maps-after 0 --out "$O/hil" >/dev/null
# scenario,replicate,strategy,total,t_half,t_end,decisions
exp_row() { awk -F, '$1=="D" && $2=="1" {print $1","$2","$3","$4","$5","$6","$7}' "$1"; }
a=$(exp_row "$O/cd/summary.csv"); b=$(exp_row "$O/dc/summary.csv")
# sar-hil: scenario,replicate,strategy,mode,total,t_half,t_end,decisions
h=$(awk -F, 'NR==2 {print $1","$2","$3","$5","$6","$7","$8}' "$O/hil/summary.csv")
echo "experiment C,D: $a"; echo "experiment D,C: $b"; echo "sar-hil:        $h"
[ -n "$a" ] || { echo "FAIL: no row D,1 in the experiment's summary"; exit 1; }
[ "$a" = "$b" ] || { echo "FAIL: the run depends on the order of --scenarios"; exit 1; }
[ "$a" = "$h" ] || { echo "FAIL: sar-hil --replicate 1 is not sar-experiment's run 1"; exit 1; }
echo "OK"
