#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest hil_experiment_check_fails: the reduced protocol's ordering check
# can fail. It takes hil_experiment_reduced's summary.csv, swaps the labels
# mctsjump <-> lawnmower (a deliberately weak "MCTSJump"), then takes the
# oracle's numbers away (gives it the lawnmower's), and expects
# `sar-experiment --check` to reject both. Usage: check_ordering_fails.sh SAR_EXPERIMENT REDUCED_DIR OUTDIR
set -eu
exe=$1 red=$2 out=$3
mkdir -p "$out/swap" "$out/oracle"
ord="mctsjump<greedy,greedy<lawnmower"
"$exe" --check "$red" --order "$ord" >/dev/null || { echo "the reduced run itself fails the check"; exit 1; }
sed -e 's/,mctsjump,/,TMP,/; s/,lawnmower,/,mctsjump,/; s/,TMP,/,lawnmower,/' "$red/summary.csv" > "$out/swap/summary.csv"
if "$exe" --check "$out/swap" --order "$ord" >/dev/null; then echo "check passed a weak mctsjump"; exit 1; fi
# oracle rows replaced by the lawnmower's numbers (an oracle that is no bound)
awk -F, 'NR==1{print;next} $3=="lawnmower"{l[$1","$2]=$0} {r[NR]=$0; k[NR]=$1","$2; s[NR]=$3}
  END{for(i=2;i<=NR;i++){ if(s[i]=="oracle"){x=l[k[i]]; sub(/,lawnmower,/,",oracle,",x); print x} else print r[i]}}' \
  "$red/summary.csv" > "$out/oracle/summary.csv"
if "$exe" --check "$out/oracle" --order "$ord" >/dev/null; then echo "check passed an oracle beaten by greedy"; exit 1; fi
echo "check: fails as it should on both doctored summaries"
