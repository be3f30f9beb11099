#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest hil_experiment_diagnose: `sar-experiment --diagnose` sees the state
# the planner planned on (for greedy, its greedy on the diagnosed belief is
# the runtime's decision) and the per-world lower bound holds for every run
# (tools/decision_diag.py --check); then that the check fails on a doctored
# copy (one greedy decision moved, one bound raised above the runs).
# Usage: check_diagnose.sh SAR_EXPERIMENT DECISION_DIAG OUTDIR
set -eu
exe=$1 diag=$2 out=$3
rm -rf "$out"
"$exe" --reduced --scenarios B,C,D --strategies greedy,mctsjump --diagnose -j 2 --quiet --out "$out/run" >/dev/null
python3 "$diag" --check "$out/run"
cp -r "$out/run" "$out/moved"
f=$(grep -l ',greedy,' "$out/moved"/decisions/job_*.csv | head -n 1)
awk -F, 'BEGIN{OFS=","} NR==2{$6=$6+1} {print}' "$f" > "$f.x" && mv "$f.x" "$f"
if python3 "$diag" --check "$out/moved" >/dev/null; then echo "check passed a moved greedy decision"; exit 1; fi
cp -r "$out/run" "$out/bound"
for f in "$out/bound"/decisions/bound_*.csv; do
  awk -F, 'BEGIN{OFS=","} {$4=$4*1000; print}' "$f" > "$f.x" && mv "$f.x" "$f"
done
if python3 "$diag" --check "$out/bound" >/dev/null; then echo "check passed runs below the lower bound"; exit 1; fi
echo "diagnose check ok (and fails on both doctored copies)"
