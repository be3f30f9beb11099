#!/usr/bin/python3
"""Table 2 of the paper from sar-experiment's summary.csv: mean search time
(minutes until half of the detectable injured, persons in A, are found) with
a 95 % confidence interval (t interval over replicates) per strategy and
scenario, and the ratios lawnmower/MCTSJump and MCTS/MCTSJump (ratio of the
means). A run that never reached half (stopped at --t-max) counts with its
end time, a lower bound, and the cell is marked '>'.
Usage: tools/plot_table.py OUT_DIR  (writes OUT_DIR/table2.md and table2.png)"""
import csv, math, sys, os
from collections import defaultdict
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

T975 = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31, 9: 2.26, 10: 2.23, 12: 2.18,
        14: 2.14, 19: 2.09, 29: 2.05}
def tq(df):
    if df <= 0: return float("nan")
    ks = sorted(k for k in T975 if k <= df)
    return T975[ks[-1]] if ks else 12.71

def main(out):
    rows = list(csv.DictReader(open(os.path.join(out, "summary.csv"))))
    data, cens = defaultdict(list), defaultdict(bool)
    for r in rows:
        th = float(r["t_half"])
        key = (r["strategy"], r["scenario"])
        if th < 0:
            th, cens[key] = float(r["t_end"]), True
        data[key].append(th)
    strategies = [s for s in ["lawnmower", "greedy", "mcts", "mctsjump", "oracle"] if any(k[0] == s for k in data)]
    scen = sorted({k[1] for k in data})
    def stat(s, c):
        v = np.array(data.get((s, c), []))
        if len(v) == 0: return None
        m = v.mean(); h = tq(len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else float("nan")
        return m, h, len(v)
    lines = ["| strategy | " + " | ".join(scen) + " |", "|---" * (len(scen) + 1) + "|"]
    for s in strategies:
        cells = []
        for c in scen:
            st = stat(s, c)
            if st is None: cells.append("-"); continue
            m, h, n = st
            cells.append(("> " if cens[(s, c)] else "") + f"{m:.0f} ± {h:.0f}" if not math.isnan(h) else f"{m:.0f}")
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    for a, b in [("lawnmower", "mctsjump"), ("mcts", "mctsjump"), ("mctsjump", "oracle")]:
        cells = []
        for c in scen:
            sa, sb = stat(a, c), stat(b, c)
            cells.append(f"{sa[0] / sb[0]:.2f}" if sa and sb else "-")
        lines.append(f"| {a}/{b} | " + " | ".join(cells) + " |")
    n = {c: max((stat(s, c) or (0, 0, 0))[2] for s in strategies) for c in scen}
    lines.append("")
    lines.append("Minutes until half the targets are found, mean ± 95 % CI half-width; replicates: " +
                 ", ".join(f"{c} {n[c]}" for c in scen) + ". '>' : some runs stopped before half (lower bound).")
    md = "\n".join(lines)
    open(os.path.join(out, "table2.md"), "w").write(md + "\n")
    print(md)
    fig, ax = plt.subplots(figsize=(8, 4))
    w = 0.8 / len(strategies)
    for k, s in enumerate(strategies):
        ms = [(stat(s, c) or (np.nan, np.nan, 0))[0] for c in scen]
        hs = [(stat(s, c) or (np.nan, np.nan, 0))[1] for c in scen]
        ax.bar(np.arange(len(scen)) + k * w, ms, w, yerr=hs, label=s, capsize=2)
    ax.set_xticks(np.arange(len(scen)) + 0.4 - w / 2); ax.set_xticklabels(scen)
    ax.set_ylabel("minutes to find half"); ax.set_yscale("log"); ax.legend(fontsize=8)
    fig.tight_layout(); fig.savefig(os.path.join(out, "table2.png"), dpi=120)

if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/experiment")
