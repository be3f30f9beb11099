#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Maps of one sar-hil run (the paper's Figures 1 and 5), and annotated map
class pictures of sar-map.

Run maps:  tools/plot_maps.py OUT_DIR STRATEGY [N] [--png FILE] [--title TEXT]
  Reads OUT_DIR/maps_<strategy>.csv, path_<strategy>.csv and map.json (all
  written by sar-hil). Panels: the map's terrain (dominant class per cell,
  from the mission's own terrain fractions) with the sites; the truth
  intensity lambda with the targets (red dots: detectable injured, or
  detectable persons in a persons-only scenario; size grows with the count);
  the posterior E[lambda r] and E[q]; the belief mu_c (expected targets per
  unexplored cell, explored cells grey). Every panel has the terrain as a
  basemap, the flown path (white, start = square), coordinates in km from
  the map's south-west corner and a scale bar; the caption names the
  mission, lattice, cell size and CRS, and "(c) OpenStreetMap contributors"
  is printed whenever the map comes from OSM data. Default FILE:
  OUT_DIR/maps_<strategy>.png.
Class picture: tools/plot_maps.py --classes PREFIX_classes.json [--png FILE]
  Reads the JSON and PNG written by sar-map and adds axes in the map's CRS,
  a legend, a scale bar, the caption and the attribution. Default FILE:
  PREFIX_classes_annotated.png.
Units: lambda in persons per km^2, E[lambda r] detectable persons per km^2,
mu_c persons per cell (docs/model.md 2, 5)."""
import argparse, csv, json, os
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.patheffects as pe
from sarrt_atomic import savefig, write_atomically
from matplotlib.patches import Patch

NAMES = {"lawnmower": "Lawnmower", "greedy": "Greedy", "mcts": "MCTS", "mctsjump": "MCTSJump", "oracle": "Oracle"}
# Strategies that never use the belief: their posterior panels are computed
# for the picture only, from the observations along their path.
BELIEF_FREE = {"lawnmower": "the lawnmower", "oracle": "the oracle"}
TERRAIN = ["building", "road", "water", "forest", "field"]
# Same hues as sar-map's class picture (precompute/src/gis_output.cpp).
TERRAIN_COLOURS = ["#c81e1e", "#5a5a5a", "#286edc", "#1e7828", "#e1d278"]
OSM_LICENCE = "Map data \u00a9 OpenStreetMap contributors (ODbL 1.0)"


def nice_length(span_m):
    """A round scale-bar length of about a fifth of span_m (metres)."""
    target = span_m / 5.0
    p = 10 ** np.floor(np.log10(target))
    for m in (1, 2, 5, 10):
        if m * p >= target:
            return m * p
    return 10 * p


def scale_bar(ax, width_m, height_m, unit_km=True, x0=None, y0=None):
    """Draws a scale bar in the lower left corner (axes in km if unit_km)."""
    L = nice_length(width_m)
    f = 1e-3 if unit_km else 1.0
    x0 = (0.04 * width_m if x0 is None else x0) * (f if x0 is None else 1.0)
    y0 = (0.06 * height_m if y0 is None else y0) * (f if y0 is None else 1.0)
    stroke = [pe.Stroke(linewidth=4, foreground="w"), pe.Normal()]
    ax.plot([x0, x0 + L * f], [y0, y0], color="k", lw=2, path_effects=stroke, solid_capstyle="butt", zorder=5)
    label = f"{L / 1000:g} km" if L >= 1000 else f"{L:g} m"
    ax.text(x0 + 0.5 * L * f, y0 + 0.02 * height_m * f, label, ha="center", va="bottom", fontsize=7, zorder=5,
            path_effects=[pe.withStroke(linewidth=2.5, foreground="w")])


def save(fig, dst, a, **kw):
    """savefig, then with --small a 256-colour palette PNG (a third of the size, for docs/)."""
    if not a.small:
        savefig(fig, dst, dpi=a.dpi, **kw)  # atomically (tools/sarrt_atomic.py)
        return
    import io
    from PIL import Image  # python3-pil, a dependency of python3-matplotlib
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=a.dpi, **kw)
    buf.seek(0)
    img = Image.open(buf).convert("RGB").quantize(colors=256, method=Image.Quantize.FASTOCTREE)
    write_atomically(dst, lambda f: img.save(f, format="png", optimize=True))


def run_maps(a):
    out, strat = a.out, a.strategy
    rows = list(csv.DictReader(open(os.path.join(out, f"maps_{strat}.csv"))))
    nx = max(int(r["i"]) for r in rows) + 1
    ny = max(int(r["j"]) for r in rows) + 1
    mp_path = os.path.join(out, "map.json")
    mp = json.load(open(mp_path)) if os.path.exists(mp_path) else None
    if mp is None:
        print(f"note: {mp_path} missing (a sar-hil older than the map captions): no basemap, no caption")
        mp = {"nx": nx, "ny": ny, "hx": 1000.0, "hy": 1000.0, "width_m": 1000.0 * nx, "height_m": 1000.0 * ny,
              "mission": "?", "epsg": 0, "origin_x": 0, "origin_y": 0, "attribution": "", "sites": [], "terrain": None,
              "scenario": "?", "title": ""}
    hx, hy, W, H = mp["hx"], mp["hy"], mp["width_m"], mp["height_m"]
    ext = (0, W / 1000, 0, H / 1000)  # km from the south-west corner

    def grid(k, f=float):
        g = np.zeros((ny, nx))
        for r in rows:
            g[int(r["j"]), int(r["i"])] = f(r[k])
        return g

    def to_km(i, j):
        return ((np.asarray(i) + 0.5) * hx / 1000, (np.asarray(j) + 0.5) * hy / 1000)

    path = list(csv.DictReader(open(os.path.join(out, f"path_{strat}.csv"))))
    if a.n:
        path = path[: a.n + 1]
    px, py = to_km([int(p["i"]) for p in path], [int(p["j"]) for p in path])
    tgt = grid("target", int)
    explored = grid("explored", int) > 0
    persons_only = np.allclose(grid("q"), 1.0)

    # Basemap: each cell's colour is the mix of the terrain colours weighted
    # by its fractions (the mission's own terrain), so villages show even
    # where buildings cover only a few percent; built-up cells (buildings +
    # roads >= 15 %) are outlined on every panel.
    terrain = built = None
    if mp.get("terrain"):
        fr = np.array([np.array(mp["terrain"][t], dtype=float).reshape(ny, nx) for t in TERRAIN])
        rgb = np.array([[int(c[k:k + 2], 16) / 255 for k in (1, 3, 5)] for c in TERRAIN_COLOURS])
        boost = np.array([6.0, 3.0, 3.0, 1.0, 1.0])  # small fractions of buildings and roads stay visible
        wf = fr * boost[:, None, None]
        wf /= np.maximum(wf.sum(axis=0), 1e-12)
        terrain = np.einsum("kij,kc->ijc", wf, rgb)
        built = fr[0] + fr[1]

    free = BELIEF_FREE.get(strat)
    post_note = " [not used by the strategy]" if free else ""
    mu = np.ma.masked_where(explored, np.log10(grid("mu") + 1e-6))
    panels = [("map: terrain of each cell (mixed by fraction), sites", None, None, None),
              ("truth: intensity lambda (persons/km\u00b2, log10), targets", np.log10(grid("lambda") + 1e-3), None,
               "log10 persons/km\u00b2")]
    panels.append((f"posterior E[lambda r] (detectable persons/km\u00b2){post_note}",
                   np.log10(grid("post_lambda_r") + 1e-3), None, "log10 persons/km\u00b2"))
    if not persons_only:
        panels.append((f"posterior E[q] (probability of injury){post_note}", grid("post_q"), (0, None),
                       "probability"))
    panels.append((f"belief mu_c: expected targets per unexplored cell{post_note}", mu, None,
                   "log10 persons"))
    ncol = 3
    nrow = int(np.ceil((len(panels) + 1) / ncol))
    aspect = H / W
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.6 * ncol, 5.0 * aspect * nrow + 1.3), squeeze=False)
    stroke = [pe.Stroke(linewidth=2.2, foreground="k"), pe.Normal()]
    for ax in axes.flat[len(panels):]:
        ax.axis("off")
    # The legend panel: terrain colours, symbols, and what the strategy does with the belief.
    lax = axes.flat[len(panels)]
    handles = [Patch(color=c, label=t) for t, c in zip(TERRAIN, TERRAIN_COLOURS)]
    handles += [Patch(facecolor="none", edgecolor="w", label="built-up cell (buildings + roads >= 15 %)"),
                plt.Line2D([], [], color="w", lw=1.0, path_effects=stroke, label="flown path"),
                plt.Line2D([], [], color="w", marker="s", mec="k", ls="", label="start cell"),
                plt.Line2D([], [], color="r", marker="o", mec="w", ls="", label="targets (truth panel)"),
                plt.Line2D([], [], color="yellow", marker="*", mec="k", ls="", ms=10, label="site"),
                Patch(color="0.8", label="explored cell (belief panel)")]
    leg = lax.legend(handles=handles, loc="upper left", fontsize=8, title="legend", title_fontsize=8,
                     facecolor="0.55", framealpha=1.0)
    for txt in leg.get_texts():
        txt.set_color("w")
    if free:
        lax.text(0.0, 0.02, f"[not used by the strategy]: {NAMES.get(strat, strat)} does not use the\n"
                 "belief; these panels are computed for this picture only,\nfrom the observations along its path.",
                 transform=lax.transAxes, fontsize=8, va="bottom")
    for ax, (title, g, lim, unit) in zip(axes.flat, panels):
        if terrain is not None:
            ax.imshow(terrain, origin="lower", extent=ext, aspect="equal", interpolation="nearest")
        if g is not None:
            cmap = plt.get_cmap("viridis").copy()
            cmap.set_bad("0.8", alpha=0.7)
            im = ax.imshow(g, origin="lower", cmap=cmap, aspect="equal", extent=ext, alpha=0.85,
                           vmin=lim[0] if lim else None, vmax=lim[1] if lim else None, interpolation="nearest")
            cb = fig.colorbar(im, ax=ax, fraction=0.035, pad=0.02)
            cb.set_label(unit, fontsize=7)
            cb.ax.tick_params(labelsize=7)
        if built is not None:
            ax.contour(np.linspace(0.5 * hx, W - 0.5 * hx, nx) / 1000, np.linspace(0.5 * hy, H - 0.5 * hy, ny) / 1000,
                       built, levels=[0.15], colors="w", linewidths=0.6, zorder=2)
        ax.plot(px, py, color="w", lw=1.0, path_effects=stroke, zorder=4)
        ax.plot(px[:1], py[:1], "ws", ms=6, mec="k", zorder=4)
        if title.startswith("truth"):
            jj, ii = np.nonzero(tgt)
            tx, ty = to_km(ii, jj)
            ax.scatter(tx, ty, s=6 + 4 * tgt[jj, ii], c="r", marker="o", edgecolors="w", linewidths=0.3, zorder=3)
        if g is None:
            for s in mp.get("sites", []):
                ax.plot(s["x_m"] / 1000, s["y_m"] / 1000, marker="*", ms=11, mfc="yellow", mec="k", zorder=5)
                ax.annotate(s["name"] + ("" if s.get("in_model", True) else " (truth only)"),
                            (s["x_m"] / 1000, s["y_m"] / 1000), xytext=(5, 5), textcoords="offset points",
                            fontsize=7, path_effects=[pe.withStroke(linewidth=2.5, foreground="w")], zorder=5)
        if g is None:
            scale_bar(ax, W, H)
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("km east of the SW corner", fontsize=7)
        ax.set_ylabel("km north", fontsize=7)
        ax.tick_params(labelsize=7)
    t = float(path[-1]["t_min"])
    crs = f"EPSG:{mp['epsg']}" if mp.get("epsg") else "no CRS"
    caption = (f"{a.title + ': ' if a.title else ''}{NAMES.get(strat, strat)} after {len(path) - 1} steps "
               f"(t = {t:.0f} min), {int(tgt.sum())} targets; scenario {mp.get('scenario', '?')} "
               f"({mp.get('title', '')})\nmission '{mp['mission']}': {nx} x {ny} cells of {hx:.0f} x {hy:.0f} m, "
               f"{crs}, SW corner ({mp['origin_x']:.0f}, {mp['origin_y']:.0f})")
    fig.suptitle(caption, fontsize=10)
    if mp.get("attribution"):
        fig.text(0.995, 0.005, OSM_LICENCE, ha="right", va="bottom", fontsize=7)
    fig.tight_layout(rect=(0, 0.02, 1, 0.95))
    dst = a.png or os.path.join(out, f"maps_{strat}.png")
    save(fig, dst, a)
    print("wrote", dst)


def run_classes(a):
    j = json.load(open(a.classes))
    png = os.path.join(os.path.dirname(a.classes), j["png"])
    img = plt.imread(png)
    x0, y0, x1, y1 = j["window"]
    W, H = x1 - x0, y1 - y0
    fig, ax = plt.subplots(figsize=(8, 6.2 * H / W + 0.9))
    ax.imshow(img, extent=(x0, x1, y0, y1), interpolation="nearest")
    # the lattice, faintly
    for i in range(j["nx"] + 1):
        ax.axvline(x0 + i * j["hx"], color="k", lw=0.15, alpha=0.3)
    for k in range(j["ny"] + 1):
        ax.axhline(y0 + k * j["hy"], color="k", lw=0.15, alpha=0.3)
    L = nice_length(W)
    bx, by = x0 + 0.04 * W, y0 + 0.05 * H
    ax.plot([bx, bx + L], [by, by], color="k", lw=3, solid_capstyle="butt",
            path_effects=[pe.Stroke(linewidth=5, foreground="w"), pe.Normal()])
    ax.text(bx + L / 2, by + 0.015 * H, f"{L / 1000:g} km" if L >= 1000 else f"{L:g} m", ha="center",
            va="bottom", fontsize=8, path_effects=[pe.withStroke(linewidth=2.5, foreground="w")])
    handles = [Patch(facecolor=c["colour"], edgecolor="0.5", label=c["name"]) for c in j["classes"]]
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="map class",
              title_fontsize=8)
    crs = f"EPSG:{j['epsg']}" if j.get("epsg") else "no CRS"
    ax.set_xlabel(f"x ({crs}, m)", fontsize=8)
    ax.set_ylabel(f"y ({crs}, m)", fontsize=8)
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.tick_params(labelsize=7)
    what = f"mission '{j['mission']}'" if j.get("mission") else f"{j.get('data_file', 'map')}"
    ax.set_title(f"{what}: map classes, {j['nx']} x {j['ny']} cells of {j['hx']:.0f} x "
                 f"{j['hy']:.0f} m, {crs}\nunmapped (white): {100 * j['unmapped_share']:.1f} % of the window",
                 fontsize=9)
    if j.get("attribution"):
        ax.text(1.0, -0.13, OSM_LICENCE, transform=ax.transAxes, ha="right", va="top", fontsize=7)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    dst = a.png or a.classes[: -len(".json")] + "_annotated.png"
    save(fig, dst, a, bbox_inches="tight", pad_inches=0.1)
    print("wrote", dst)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", nargs="?")
    ap.add_argument("strategy", nargs="?")
    ap.add_argument("n", nargs="?", type=int)
    ap.add_argument("--png")
    ap.add_argument("--title", default="")
    ap.add_argument("--classes", help="sar-map's <prefix>_classes.json: annotate its class picture")
    ap.add_argument("--dpi", type=int, default=100)
    ap.add_argument("--small", action="store_true", help="palette PNG, about a third of the size (docs/)")
    a = ap.parse_args()
    if a.classes:
        run_classes(a)
    elif a.out and a.strategy:
        run_maps(a)
    else:
        ap.error("give OUT_DIR STRATEGY, or --classes FILE")


if __name__ == "__main__":
    main()
