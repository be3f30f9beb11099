#!/usr/bin/python3
"""Figures 1 and 5 of the paper for one sar-hil run: truth intensity lambda
with the targets (red dots: detectable injured, detectable persons in A;
size grows with the count), the posterior E[lambda r], E[q] and the belief
mu_c (expected targets per unexplored cell; explored cells grey) after N
steps, each with the flown path (white, start = square).
Input: maps_<strategy>.csv and path_<strategy>.csv written by sar-hil.
Usage: tools/plot_maps.py OUT_DIR STRATEGY [N] [--png FILE] [--title TEXT]
       (default FILE: OUT_DIR/maps_<strategy>.png)"""
import argparse, csv, os
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.patheffects as pe
from sarrt_atomic import savefig

NAMES = {"lawnmower": "Lawnmower", "greedy": "Greedy", "mcts": "MCTS", "mctsjump": "MCTSJump", "oracle": "Oracle"}

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out"); ap.add_argument("strategy"); ap.add_argument("n", nargs="?", type=int)
    ap.add_argument("--png"); ap.add_argument("--title", default="")
    a = ap.parse_args()
    out, strat = a.out, a.strategy
    rows = list(csv.DictReader(open(os.path.join(out, f"maps_{strat}.csv"))))
    nx = max(int(r["i"]) for r in rows) + 1; ny = max(int(r["j"]) for r in rows) + 1
    def grid(k, f=float):
        g = np.zeros((ny, nx))
        for r in rows: g[int(r["j"]), int(r["i"])] = f(r[k])
        return g
    path = list(csv.DictReader(open(os.path.join(out, f"path_{strat}.csv"))))
    if a.n: path = path[: a.n + 1]
    pi = [int(p["i"]) for p in path]; pj = [int(p["j"]) for p in path]
    tgt = grid("target", int); explored = grid("explored", int) > 0
    mu = np.ma.masked_where(explored, np.log10(grid("mu") + 1e-6))
    panels = [("truth: intensity lambda (persons / km², log10) and targets", np.log10(grid("lambda") + 1e-3), None),
              ("posterior E[lambda r] (detectable persons / km², log10)", np.log10(grid("post_lambda_r") + 1e-3), None),
              ("posterior E[q] (probability of injury)", grid("post_q"), (0, None)),
              ("belief mu_c: expected targets per unexplored cell (log10)", mu, None)]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.6))
    stroke = [pe.Stroke(linewidth=2.2, foreground="k"), pe.Normal()]
    for ax, (title, g, lim) in zip(axes.flat, panels):
        cmap = plt.get_cmap("viridis").copy(); cmap.set_bad("0.75")
        im = ax.imshow(g, origin="lower", cmap=cmap, aspect="equal",
                       vmin=lim[0] if lim else None, vmax=lim[1] if lim else None)
        fig.colorbar(im, ax=ax, fraction=0.03)
        ax.plot(pi, pj, color="w", lw=1.0, path_effects=stroke)
        ax.plot(pi[:1], pj[:1], "ws", ms=6, mec="k")
        if title.startswith("truth"):
            jj, ii = np.nonzero(tgt)
            ax.scatter(ii, jj, s=6 + 4 * tgt[jj, ii], c="r", marker="o", edgecolors="w", linewidths=0.3, zorder=3)
        ax.set_title(title, fontsize=9); ax.set_xticks([]); ax.set_yticks([])
    t = float(path[-1]["t_min"])
    fig.suptitle(f"{a.title + ': ' if a.title else ''}{NAMES.get(strat, strat)} after {len(path) - 1} steps "
                 f"(t = {t:.0f} min); {int(tgt.sum())} targets; map 50 x 33 cells of 80 m (North Bayreuth, OSM)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96)); dst = a.png or os.path.join(out, f"maps_{strat}.png")
    savefig(fig, dst, dpi=100)
    print("wrote", dst)

if __name__ == "__main__":
    main()
