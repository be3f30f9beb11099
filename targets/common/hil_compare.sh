#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# hil_compare.sh OUT SAR_HIL SCENARIO NAME1 CMD1 NAME2 CMD2 [NAME3 CMD3 ...]
# Runs the same short scenario with the host harness (sar-hil) once per node
# (CMD "-": the in-process brain, the same NodeCore code in the harness;
# otherwise the node's command line, e.g. "qemu-aarch64 -L ... sar-node") and
# requires every run's decisions (obs id, cell, kind, expected cost,
# remaining expected targets, iterations, status: columns 1-7 of sar-hil's
# decisions_*.csv; not decide_us, the node's own timing) to be byte-identical
# to the first run's. Prints each run's wall time and the node's decide_us
# (median / max over the decisions). Budgets: $HIL_ARGS (default below).
set -eu
out=$1 hil=$2 scenario=$3
shift 3
args=${HIL_ARGS:-"--strategies mctsjump,mcts,lawnmower --plan-iters 300 --update-iters 3 --max-decisions 8 --maps-after 0"}
rm -rf "$out"
mkdir -p "$out"
first=""
while [ $# -ge 2 ]; do
  name=$1 cmd=$2
  shift 2
  t0=$(date +%s.%N)
  if [ "$cmd" = "-" ]; then
    # shellcheck disable=SC2086
    "$hil" --scenario "$scenario" $args --out "$out/$name" > "$out/$name.txt" 2>&1 || { cat "$out/$name.txt"; exit 1; }
  else
    # shellcheck disable=SC2086
    "$hil" --scenario "$scenario" $args --node-cmd "$cmd" --out "$out/$name" > "$out/$name.txt" 2>&1 || { cat "$out/$name.txt"; exit 1; }
  fi
  t1=$(date +%s.%N)
  printf '%-20s wall %6.1f s  (%s)\n' "$name" "$(awk "BEGIN{print $t1 - $t0}")" "$cmd"
  sed 's/^/    /' "$out/$name.txt"
  for f in "$out/$name"/decisions_*.csv; do
    cut -d, -f1-7 "$f" > "${f%.csv}.cmp"
    tail -n +2 "$f" | cut -d, -f8 | sort -n | awk -v f="$(basename "$f")" \
      '{v[NR]=$1} END {printf "    %s: decide_us median %d, max %d (node clock)\n", f, v[int((NR+1)/2)], v[NR]}'
  done
  if [ -z "$first" ]; then
    first=$name
    continue
  fi
  for f in "$out/$first"/decisions_*.cmp; do
    g="$out/$name/$(basename "$f")"
    if ! cmp -s "$f" "$g"; then
      echo "DIFFER: $g vs $f"
      diff "$f" "$g" | head -20
      exit 1
    fi
    echo "    identical to $first: $(basename "$f" .cmp) ($(($(wc -l < "$f") - 1)) decisions)"
  done
done
