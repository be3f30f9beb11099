#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Figure 3 of the paper: proportion of the targets found against mission
time. Experiment mode (runs.csv + summary.csv of sar-experiment): one row
per scenario, one panel per strategy: the mean over replicates (solid), its
95 % confidence band (dark) and the 95 % predictive band (2.5-97.5 % of the
replicates, light); the last column is the difference MCTSJump - MCTS with
the same bands. Runs stop at the experiment's stop fraction (0.5: the
measure) or its time cap; after its end a run keeps its last value, so the
curves level off near 0.5 (a lower bound beyond a run's end).
Single-run mode (--run: the events_*.csv of one sar-hil run): one panel.
Usage: tools/plot_curves.py OUT_DIR [--run] [--png FILE]  (default OUT_DIR/curves.png)"""
import argparse, csv, glob, os
from collections import defaultdict
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from sarrt_atomic import savefig

COL = {"lawnmower": "tab:gray", "greedy": "tab:green", "mcts": "tab:blue", "mctsjump": "tab:red", "oracle": "k",
       "diff": "tab:purple"}
NAMES = {"lawnmower": "Lawnmower", "greedy": "Greedy", "mcts": "MCTS", "mctsjump": "MCTSJump", "oracle": "Oracle"}

def curve(events, tgrid):
    p = np.zeros_like(tgrid)
    for t, pr in sorted(events):
        p[tgrid >= t] = pr
    return p

def bands(ax, tgrid, P, col, label=None):
    m = P.mean(axis=0)
    if len(P) > 1:
        lo, hi = np.percentile(P, [2.5, 97.5], axis=0)
        ax.fill_between(tgrid, lo, hi, color=col, alpha=0.15, lw=0)
        se = P.std(axis=0, ddof=1) / np.sqrt(len(P))
        ax.fill_between(tgrid, m - 1.96 * se, m + 1.96 * se, color=col, alpha=0.45, lw=0)
    ax.plot(tgrid, m, color=col, lw=1.5, label=label)

def single(out, png):
    fig, ax = plt.subplots(figsize=(6, 4))
    for f in sorted(glob.glob(os.path.join(out, "events_*.csv"))):
        s = os.path.basename(f)[7:-4]
        ev = [(float(r["t_min"]), float(r["proportion"])) for r in csv.DictReader(open(f))]
        if not ev: continue
        t = [0] + [e[0] for e in ev]; p = [0] + [e[1] for e in ev]
        ax.step(t, p, where="post", color=COL.get(s), label=NAMES.get(s, s))
    ax.axhline(0.5, color="k", lw=0.5, ls="--"); ax.set_xscale("symlog", linthresh=10); ax.set_xlim(left=0)
    ax.set_xlabel("mission time (min)"); ax.set_ylabel("proportion found"); ax.legend(fontsize=8)
    fig.tight_layout(); savefig(fig, png, dpi=120); print("wrote", png)

def experiment(out, png):
    per = defaultdict(list)
    for r in csv.DictReader(open(os.path.join(out, "runs.csv"))):
        per[(r["scenario"], r["strategy"], r["replicate"])].append((float(r["t_min"]), float(r["proportion"])))
    runs, tend = defaultdict(dict), defaultdict(float)   # (scenario, strategy) -> {replicate: events}
    for r in csv.DictReader(open(os.path.join(out, "summary.csv"))):
        runs[(r["scenario"], r["strategy"])][r["replicate"]] = per.get((r["scenario"], r["strategy"], r["replicate"]), [])
        tend[r["scenario"]] = max(tend[r["scenario"]], float(r["t_end"]))
    scen = sorted({k[0] for k in runs})
    strats = [s for s in NAMES if any(k[1] == s for k in runs)]
    diff = "mcts" in strats and "mctsjump" in strats
    ncol = len(strats) + int(diff)
    fig, axes = plt.subplots(len(scen), ncol, figsize=(2.6 * ncol, 2.1 * len(scen)), squeeze=False)
    for i, sc in enumerate(scen):
        tgrid = np.geomspace(1.0, max(tend[sc], 10.0), 500)
        P = {}
        for j, st in enumerate(strats):
            ax = axes[i][j]
            reps = runs.get((sc, st), {})
            if reps:
                P[st] = {k: curve(e, tgrid) for k, e in reps.items()}
                bands(ax, tgrid, np.array(list(P[st].values())), COL[st])
            ax.axhline(0.5, color="k", lw=0.5, ls="--"); ax.set_ylim(0, 0.75)
            if i == 0: ax.set_title(NAMES[st], fontsize=10)
            ax.text(0.03, 0.92, f"{sc}  n={len(reps)}", transform=ax.transAxes, fontsize=8, va="top")
        if diff:
            ax = axes[i][-1]
            common = sorted(set(P.get("mcts", {})) & set(P.get("mctsjump", {})))
            if common:
                D = np.array([P["mctsjump"][k] - P["mcts"][k] for k in common])
                bands(ax, tgrid, D, COL["diff"])
            ax.axhline(0, color="k", lw=0.5); ax.set_ylim(-0.5, 0.5)
            if i == 0: ax.set_title("MCTSJump − MCTS", fontsize=10)
        for ax in axes[i]:
            ax.set_xscale("log"); ax.set_xlim(1, tgrid[-1]); ax.tick_params(labelsize=7)
        axes[i][0].set_ylabel(f"scenario {sc}\nproportion found", fontsize=8)
    for ax in axes[-1]: ax.set_xlabel("mission time (min, log)", fontsize=8)
    fig.suptitle("Proportion of the targets found vs mission time: mean (line), 95 % confidence band of the mean "
                 "(dark), 95 % predictive band (light); runs stop at half (dashed)", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.97)); savefig(fig, png, dpi=110); print("wrote", png)

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default="out/experiment")
    ap.add_argument("--run", action="store_true"); ap.add_argument("--png")
    a = ap.parse_args()
    png = a.png or os.path.join(a.out, "curves.png")
    (single if a.run else experiment)(a.out, png)
