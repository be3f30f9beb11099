#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest hil_experiment_merge: a protocol sharded by replicate (the GNU
# parallel / Slurm recipe of docs/results/README.md) and joined with
# --merge gives summary.csv and runs.csv byte for byte equal to one
# invocation. Usage: check_experiment_merge.sh SAR_EXPERIMENT OUTDIR
set -eu
exe=$1 out=$2
rm -rf "$out" && mkdir -p "$out"
common="--scenarios C,D --strategies lawnmower,greedy --reduced --replicates 2 -q -j 1"
"$exe" $common --out "$out/single" >/dev/null
for r in 1 0; do "$exe" $common --replicate $r --out "$out/shard$r" >/dev/null; done
"$exe" --scenarios C,D --strategies lawnmower,greedy --merge "$out/shard1" "$out/shard0" --out "$out/merged" >/dev/null
for f in summary.csv runs.csv; do
  cmp "$out/single/$f" "$out/merged/$f" || { echo "merge: $f differs from the single run"; exit 1; }
done
# A shard given twice is refused.
if "$exe" --scenarios C,D --strategies lawnmower,greedy --merge "$out/shard0" "$out/single" --out "$out/bad" >/dev/null 2>&1; then
  echo "merge: overlapping shards were accepted"; exit 1
fi
echo "merge: ok ($(wc -l < "$out/single/summary.csv") summary lines)"
