#!/bin/sh
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest tools_issue12_targets: tools/issue12_targets.py judges each verdict
# by its rule, on a synthetic summary whose answers are known by hand:
# scenario A: MCTSJump 95-107 min sooner than greedy in every replicate
# (met), not later than MCTS by a wide CI (met), lawnmower / oracle 3.33
# < 3.5 (impossible); scenario B: MCTSJump later than greedy (not met),
# later than MCTS (not met), 1.30x the oracle (not met), lawnmower / MCTSJump 11.5 >= 11.4 (met);
# D: MCTSJump sooner than greedy on the mean only (mean), and sooner than
# the oracle in replicates 0 and 2 (the bound not met), MCTS not run;
# C and D not run otherwise. The second file (a DIR list) adds scenario C, which the
# first file does not hold, and must not change A's rows.
# Usage: check_issue12_targets.sh TOOLS_DIR OUTDIR
set -eu
tools=$1 out=$2
rm -rf "$out"; mkdir -p "$out/a" "$out/b"
{
  echo scenario,replicate,strategy,total,t_half,t_end,decisions,found
  for r in 0 1 2; do
    set -- 1000 1010 990; eval lm=\${$((r + 1))}
    set -- 500 510 505; eval g=\${$((r + 1))}
    set -- 400 405 398; eval mj=\${$((r + 1))}
    set -- 420 300 500; eval mc=\${$((r + 1))}
    echo "A,$r,lawnmower,100,$lm,$lm,10,50"; echo "A,$r,greedy,100,$g,$g,10,50"
    echo "A,$r,mctsjump,100,$mj,$mj,10,50"; echo "A,$r,mcts,100,$mc,$mc,10,50"
    echo "A,$r,oracle,100,300,300,10,50"
    echo "B,$r,lawnmower,100,6000,6000,10,50"; echo "B,$r,greedy,100,50$r,50$r,10,50"
    echo "B,$r,mctsjump,100,52$r,52$r,10,50"; echo "B,$r,mcts,100,45$r,45$r,10,50"
    echo "B,$r,oracle,100,40$r,40$r,10,50"
    set -- 70 110 90; eval mj=\${$((r + 1))}
    echo "D,$r,greedy,100,100,100,10,50"; echo "D,$r,mctsjump,100,$mj,$mj,10,50"
    echo "D,$r,oracle,100,95,95,10,50"
  done
} > "$out/a/summary.csv"
{
  echo scenario,replicate,strategy,total,t_half,t_end,decisions,found
  echo "A,0,mctsjump,100,9999,9999,10,50"   # already read from the first DIR: ignored
  echo "C,0,greedy,100,10,10,10,50"; echo "C,0,mctsjump,100,20,20,10,50"
} > "$out/b/summary.csv"
/usr/bin/python3 "$tools/issue12_targets.py" syn="$out/a,$out/b" > "$out/report.txt"
cat "$out/report.txt"
expect() {
  grep -F -q -- "$1" "$out/report.txt" || { echo "missing: $1"; exit 1; }
}
expect "mctsjump < greedy              A  met (-104.0 +- "
expect "mctsjump < greedy              B  not met (+20.0 +- 0.0, n 3)"
expect "mctsjump < greedy              C  not met (+10.0 +- nan, n 1)"
expect "mctsjump < greedy              D  mean (-10.0 +- 49.7, n 3)"
expect "mctsjump <= mcts               D  not run"
expect "greedy < lawnmower             A  met ("
expect "mctsjump <= mcts               A  met (-5.7 +- "
expect "mctsjump <= mcts               B  not met (+70.0 +- 0.0, n 3)"
expect "mctsjump / oracle <= 1.2       A  - ("
expect "mctsjump / oracle <= 1.2       B  not met (1.30, n 3)"
expect "lawnmower / mctsjump >= paper  A  impossible: lawnmower / oracle 3.33 (2.49 vs 3.5)"
expect "lawnmower / mctsjump >= paper  B  met (11.52 vs 11.4)"
expect "oracle bound                   A  met (3 worlds)"
expect "oracle bound                   C  not run"
expect "oracle bound                   D  not met (mctsjump in 0, mctsjump in 2)"
# --expectation: the expectation oracle's rows (only its oracle rows are read)
# decide "impossible" and get a row of their own; the other rows are unchanged.
mkdir -p "$out/e"
{
  echo scenario,replicate,strategy,total,t_half,t_end,decisions,found
  for r in 0 1 2; do
    echo "A,$r,oracle,100,350,350,10,50"; echo "B,$r,oracle,100,45$r,45$r,10,50"
    echo "A,$r,greedy,100,1,1,10,50"   # not an oracle row: ignored
  done
  echo "D,0,oracle,100,90,90,10,50"    # sooner than the oracle, but not a strategy
} > "$out/e/summary.csv"
/usr/bin/python3 "$tools/issue12_targets.py" --expectation syn="$out/e" syn="$out/a,$out/b" > "$out/report.txt"
cat "$out/report.txt"
expect "mctsjump < greedy              A  met (-104.0 +- "
expect "mctsjump / expectation oracle <= 1.2 A  - (1.15, n 3)"
expect "mctsjump / expectation oracle <= 1.2 B  met (1.16, n 3)"
expect "mctsjump / expectation oracle <= 1.2 C  not run"
expect "lawnmower / mctsjump >= paper  A  impossible: lawnmower / expectation oracle 2.86 (2.49 vs 3.5)"
expect "mctsjump / oracle <= 1.2       B  not met (1.30, n 3)"
expect "oracle bound                   D  not met (mctsjump in 0, mctsjump in 2)"
echo "issue12_targets: every verdict as expected"
