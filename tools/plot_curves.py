#!/usr/bin/python3
"""Figure 3 of the paper: mean proportion of the targets found against
mission time, with a 95 % confidence band of the mean and a 95 % predictive
band (2.5-97.5 % of the replicates), one panel per scenario, one line per
strategy. Input: runs.csv + summary.csv of sar-experiment (or, with --run,
the events_*.csv of one sar-hil run). Runs stop at the experiment's stop
fraction or t-max: after its end a run keeps its last value (a lower bound).
Usage: tools/plot_curves.py OUT_DIR [--run]   (writes OUT_DIR/curves.png)"""
import csv, sys, os, glob
from collections import defaultdict
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

COL = {"lawnmower": "tab:gray", "greedy": "tab:green", "mcts": "tab:blue", "mctsjump": "tab:red", "oracle": "k"}

def curve(events, tgrid):
    # events: sorted (t, proportion)
    p = np.zeros_like(tgrid)
    for t, pr in events:
        p[tgrid >= t] = pr
    return p

def main(out, single):
    runs = defaultdict(list)   # (scenario, strategy) -> list of event lists
    tmax = 0.0
    if single:
        for f in sorted(glob.glob(os.path.join(out, "events_*.csv"))):
            s = os.path.basename(f)[7:-4]
            ev = [(float(r["t_min"]), float(r["proportion"])) for r in csv.DictReader(open(f))]
            runs[("run", s)].append(ev)
            if ev: tmax = max(tmax, ev[-1][0])
    else:
        per = defaultdict(list)
        for r in csv.DictReader(open(os.path.join(out, "runs.csv"))):
            per[(r["scenario"], r["strategy"], r["replicate"])].append((float(r["t_min"]), float(r["proportion"])))
        for r in csv.DictReader(open(os.path.join(out, "summary.csv"))):
            ev = sorted(per.get((r["scenario"], r["strategy"], r["replicate"]), []))
            runs[(r["scenario"], r["strategy"])].append(ev)
            tmax = max(tmax, float(r["t_end"]))
    scen = sorted({k[0] for k in runs})
    tgrid = np.linspace(0, tmax, 400)
    fig, axes = plt.subplots(1, len(scen), figsize=(4.2 * len(scen), 3.6), squeeze=False)
    for ax, sc in zip(axes[0], scen):
        for (s_, st), evs in sorted(runs.items()):
            if s_ != sc: continue
            P = np.array([curve(e, tgrid) for e in evs])
            m = P.mean(axis=0)
            ax.plot(tgrid, m, color=COL.get(st), label=f"{st} (n={len(evs)})")
            if len(evs) > 1:
                se = P.std(axis=0, ddof=1) / np.sqrt(len(evs))
                ax.fill_between(tgrid, m - 1.96 * se, m + 1.96 * se, color=COL.get(st), alpha=0.25, lw=0)
                lo, hi = np.percentile(P, [2.5, 97.5], axis=0)
                ax.plot(tgrid, lo, color=COL.get(st), lw=0.5, ls=":"); ax.plot(tgrid, hi, color=COL.get(st), lw=0.5, ls=":")
        ax.axhline(0.5, color="k", lw=0.5, ls="--")
        ax.set_title(f"scenario {sc}"); ax.set_xlabel("mission time (min)"); ax.set_ylim(0, 1)
        ax.set_xscale("symlog", linthresh=10)
    axes[0][0].set_ylabel("proportion found"); axes[0][-1].legend(fontsize=7, loc="upper left")
    fig.tight_layout(); fig.savefig(os.path.join(out, "curves.png"), dpi=120)
    print("wrote", os.path.join(out, "curves.png"))

if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(args[0] if args else "out/experiment", "--run" in sys.argv)
