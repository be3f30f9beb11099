#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Table 2 of the paper from sar-experiment's summary.csv: mean search time
(minutes until half of the detectable injured, persons in A, are found) with
a 95 % confidence interval (t interval over replicates) per strategy and
scenario, and the ratios lawnmower/MCTSJump, MCTS/MCTSJump and
MCTSJump/oracle (ratio of the means).
Censoring: a run that never reached half (stopped at --t-max, or the map ran
out) enters the mean with its end time, a lower bound of its half-time; such
a cell is marked '>' with the number of censored runs, e.g. '> 812 ± 90 (3c)'.
With --paper the paper's Table 2 figures are printed beside ours.
Usage: tools/plot_table.py OUT_DIR [--paper] [--md FILE] [--png FILE]
       (default FILE: OUT_DIR/table2.md, OUT_DIR/table2.png)"""
import argparse, csv, math, os
from collections import defaultdict
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from sarrt_atomic import savefig, write_text

# The paper's Table 2 (UAI 2019), minutes to half; greedy and oracle are not in it.
PAPER = {"lawnmower": [835, 1113, 164, 271], "mcts": [273, 118, 88, 121], "mctsjump": [241, 98, 69, 100]}
PAPER_SCEN = ["A", "B", "C", "D"]
NAMES = {"lawnmower": "Lawnmower", "greedy": "Greedy", "mcts": "MCTS", "mctsjump": "MCTSJump", "oracle": "Oracle"}

def tq(df):
    """Two-sided 95 % Student t quantile."""
    T = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
         11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093,
         20: 2.086, 24: 2.064, 29: 2.045, 40: 2.021, 60: 2.000}
    if df <= 0: return float("nan")
    return T[max(k for k in T if k <= df)]

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default="out/experiment")
    ap.add_argument("--paper", action="store_true")
    ap.add_argument("--md"); ap.add_argument("--png")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(os.path.join(a.out, "summary.csv"))))
    data, ncens = defaultdict(list), defaultdict(int)
    for r in rows:
        th = float(r["t_half"]); key = (r["strategy"], r["scenario"])
        if th < 0:
            th = float(r["t_end"]); ncens[key] += 1
        data[key].append(th)
    strategies = [s for s in NAMES if any(k[0] == s for k in data)]
    scen = sorted({k[1] for k in data})
    def stat(s, c):
        v = np.array(data.get((s, c), []))
        if len(v) == 0: return None
        h = tq(len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
        return v.mean(), h, len(v)
    def cell(s, c):
        st = stat(s, c)
        if st is None: return "-"
        m, h, n = st
        k = ncens[(s, c)]
        txt = f"{m:.0f} ± {h:.0f}" if not math.isnan(h) else f"{m:.0f}"
        return f"> {txt} ({k}c)" if k else txt
    def paper(s, c):
        return str(PAPER[s][PAPER_SCEN.index(c)]) if s in PAPER and c in PAPER_SCEN else "-"
    hdr = "| strategy | " + " | ".join(f"{c} (ours)" + (f" | {c} (paper)" if a.paper else "") for c in scen) + " |"
    lines = [hdr, "|---" + "|---:" * (len(scen) * (2 if a.paper else 1)) + "|"]
    for s in strategies:
        lines.append(f"| {NAMES[s]} | " + " | ".join(cell(s, c) + (f" | {paper(s, c)}" if a.paper else "")
                                                    for c in scen) + " |")
    for x, y in [("lawnmower", "mctsjump"), ("mcts", "mctsjump"), ("mctsjump", "oracle")]:
        cells = []
        for c in scen:
            sx, sy = stat(x, c), stat(y, c)
            ours = f"{sx[0] / sy[0]:.2f}" if sx and sy else "-"
            if ncens[(x, c)] and ours != "-": ours = "> " + ours
            pp = f"{PAPER[x][PAPER_SCEN.index(c)] / PAPER[y][PAPER_SCEN.index(c)]:.1f}" if x in PAPER and y in PAPER else "-"
            cells.append(ours + (f" | {pp}" if a.paper else ""))
        lines.append(f"| *{NAMES[x]}/{NAMES[y]}* | " + " | ".join(cells) + " |")
    # Paired: every strategy searches the same world per (scenario, replicate),
    # so per-replicate differences give much tighter intervals than the means.
    byrep = defaultdict(dict)
    for r in rows:
        th = float(r["t_half"]) if float(r["t_half"]) >= 0 else float(r["t_end"])
        byrep[(r["strategy"], r["scenario"])][r["replicate"]] = th
    paired = ["", "Paired over replicates (same world): mean difference of the half-times in minutes ± 95 % CI, "
              "and in how many replicates the second strategy was sooner.", "",
              "| difference | " + " | ".join(scen) + " |", "|---" + "|---:" * len(scen) + "|"]
    for x, y in [("lawnmower", "mctsjump"), ("mcts", "mctsjump"), ("greedy", "mctsjump"), ("mctsjump", "oracle")]:
        cells = []
        for c in scen:
            common = sorted(set(byrep[(x, c)]) & set(byrep[(y, c)]))
            if len(common) < 2: cells.append("-"); continue
            d = np.array([byrep[(x, c)][k] - byrep[(y, c)][k] for k in common])
            h = tq(len(d) - 1) * d.std(ddof=1) / math.sqrt(len(d))
            cells.append(f"{d.mean():+.0f} ± {h:.0f} ({int((d > 0).sum())}/{len(d)})")
        if any(cl != "-" for cl in cells):
            paired.append(f"| {NAMES[x]} − {NAMES[y]} | " + " | ".join(cells) + " |")
    n = {c: max((stat(s, c) or (0, 0, 0))[2] for s in strategies) for c in scen}
    lines += ["", "Minutes until half the targets (detectable injured; detectable persons in A) are found: mean ± "
              "95 % CI half-width (t interval over replicates). Replicates: " + ", ".join(f"{c} {n[c]}" for c in scen) +
              ". '> ... (kc)': k runs stopped before half (at the time cap); they enter the mean with their end "
              "time, a lower bound, so the mean is a lower bound. Ratios are ratios of the means."] + paired
    md = "\n".join(lines)
    write_text(a.md or os.path.join(a.out, "table2.md"), md + "\n")
    print(md)
    fig, ax = plt.subplots(figsize=(8, 4))
    w = 0.8 / len(strategies)
    for k, s in enumerate(strategies):
        ms = [(stat(s, c) or (np.nan, np.nan, 0))[0] for c in scen]
        hs = [(stat(s, c) or (np.nan, 0.0, 0))[1] for c in scen]
        hs = [0.0 if math.isnan(h) else h for h in hs]
        ax.bar(np.arange(len(scen)) + k * w, ms, w, yerr=hs, label=NAMES[s], capsize=2)
    ax.set_xticks(np.arange(len(scen)) + 0.4 - w / 2); ax.set_xticklabels(scen)
    ax.set_ylabel("minutes to find half"); ax.set_yscale("log"); ax.legend(fontsize=8)
    fig.tight_layout(); savefig(fig, a.png or os.path.join(a.out, "table2.png"), dpi=120)

if __name__ == "__main__":
    main()
