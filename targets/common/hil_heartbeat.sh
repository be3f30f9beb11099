#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# hil_heartbeat.sh OUT SAR_HIL SCENARIO NODE_CMD
# The node heartbeats at 1 Hz while it computes: sar-hil drives the node
# (on the Cortex-M7: from the SysTick interrupt, not the main loop) through
# decisions of several seconds (800,000 plans; 400,000 took 2.1 s once the
# fourth session's planner pass landed, short of the 2.5 s asked) and reports the node's
# heartbeats heard while it waited for a decision. Passes when the longest
# wait lasted >= 3 s, the node's own clock says that decision took >= 2.5 s
# (decide_us: it was computing, not waiting for the link), at least
# floor(wait / 1 s) - 1 heartbeats arrived during it, and no two heartbeats
# within one wait were more than 2 s apart (1 Hz, with slack for a loaded host).
set -eu
out=$1 hil=$2 scenario=$3 node=$4
args=${HIL_ARGS:-"--strategies mctsjump --plan-iters 800000 --update-iters 3 --max-decisions 2 --maps-after 0"}
rm -rf "$out"
mkdir -p "$out"
# shellcheck disable=SC2086
"$hil" --scenario "$scenario" $args --node-cmd "$node" --out "$out/run" > "$out/run.txt" 2>&1 || { cat "$out/run.txt"; exit 1; }
line=$(grep 'link: node heartbeats' "$out/run.txt")
echo "$line"
dmax=$(tail -n +2 "$out/run"/decisions_*.csv | cut -d, -f8 | sort -n | tail -n 1)
echo "  longest decision on the node's clock: $((dmax / 1000)) ms"
echo "$line" | awk -v dmax="$dmax" '{
  for (i = 1; i <= NF; ++i) {
    if ($i == "gap") gap = $(i + 1) + 0
    if ($i == "wait") wait = $(i + 1) + 0
    if ($i == "with") hb = $(i + 1) + 0
  }
  need = int(wait / 1000) - 1
  ok = wait >= 3000 && dmax >= 2500000 && hb >= need && gap <= 2000
  printf "  wait %d ms: %d heartbeats (need >= %d), max gap %d ms (<= 2000): %s\n", wait, hb, need, gap, ok ? "ok" : "FAIL"
  exit ok ? 0 : 1
}'
