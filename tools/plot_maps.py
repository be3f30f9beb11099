#!/usr/bin/python3
"""Figures 1 and 5 of the paper for one sar-hil run: truth intensity lambda
with the persons (dots: detectable targets), the posterior E[lambda r],
E[q] and the belief mu_c after N steps, each with the flown path.
Input: maps_<strategy>.csv and path_<strategy>.csv written by sar-hil.
Usage: tools/plot_maps.py OUT_DIR STRATEGY [N]  (writes OUT_DIR/maps_<strategy>.png)"""
import csv, sys, os
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

def main(out, strat, nsteps=None):
    rows = list(csv.DictReader(open(os.path.join(out, f"maps_{strat}.csv"))))
    nx = max(int(r["i"]) for r in rows) + 1; ny = max(int(r["j"]) for r in rows) + 1
    def grid(k, f=float):
        g = np.zeros((ny, nx))
        for r in rows: g[int(r["j"]), int(r["i"])] = f(r[k])
        return g
    path = list(csv.DictReader(open(os.path.join(out, f"path_{strat}.csv"))))
    if nsteps: path = path[: nsteps + 1]
    pi = [int(p["i"]) for p in path]; pj = [int(p["j"]) for p in path]
    tgt = grid("target", int)
    panels = [("truth lambda (persons/km²), targets", np.log10(grid("lambda") + 1e-3), "log10"),
              ("posterior E[lambda r]", np.log10(grid("post_lambda_r") + 1e-3), "log10"),
              ("posterior E[q]", grid("post_q"), ""),
              ("belief mu_c (unexplored)", np.log10(grid("mu") + 1e-6), "log10")]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    for ax, (title, g, sc) in zip(axes.flat, panels):
        im = ax.imshow(g, origin="lower", cmap="viridis", aspect="equal")
        fig.colorbar(im, ax=ax, fraction=0.03, label=sc)
        ax.plot(pi, pj, color="w", lw=0.8); ax.plot(pi[:1], pj[:1], "ws", ms=4)
        if title.startswith("truth"):
            jj, ii = np.nonzero(tgt)
            ax.scatter(ii, jj, s=2 + 3 * tgt[jj, ii], c="r", marker="o", lw=0)
        ax.set_title(title, fontsize=9); ax.set_xticks([]); ax.set_yticks([])
    fig.suptitle(f"{strat}: after {len(path) - 1} steps (t = {float(path[-1]['t_min']):.0f} min)")
    fig.tight_layout(); dst = os.path.join(out, f"maps_{strat}.png"); fig.savefig(dst, dpi=110)
    print("wrote", dst)

if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else None)
