#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Candidate windows of the North Bayreuth extract ranked by the rule of
docs/planner.md section 10 (the largest exclusive forest share).

  tools/window_candidates.py [SAR_MAP] [OUTDIR]

Runs sar-map (default build/release/precompute/sar-map) twice on the
covering window [678300, 5539000, 686300, 5546700] (EPSG:32632) at 100 m
cells, with --unmapped-as none (terrain F = exclusive forest share) and
--unmapped-as forest (terrain F - the first = unmapped share), reads the
terrain rasters (band 4 = F, band 1 = B) with gdal_translate -of XYZ (gdal-bin), and prints every
4000 x 2700 m window with origin on the 500 m grid through the default's
origin (682300, 5540000) that lies inside the extract's bounding box and
does not overlap the default window, in descending order of exclusive
forest share, with its unmapped and building shares (for the record: the
rule does not use them, docs/planner.md 10)."""
import os, subprocess, sys

SAR_MAP = sys.argv[1] if len(sys.argv) > 1 else "build/release/precompute/sar-map"
OUT = sys.argv[2] if len(sys.argv) > 2 else "out/window_candidates"
PBF = "data/maps/north_bayreuth_de_2014.osm.pbf"
COVER = (678300, 5539000, 686300, 5546700)
CELL = 100
BOX = (677878, 5538782, 686521, 5546804)  # inscribed rectangle of the extract's lon/lat box in EPSG:32632
DEFAULT = (682300, 5540000, 686300, 5542700)
W, H, STEP = 4000, 2700, 500


def terrain_share(unmapped_as, band):
    prefix = os.path.join(OUT, "cover_" + unmapped_as)
    subprocess.run([SAR_MAP, "--osm", PBF, "--epsg", "32632", "--window"] + [str(v) for v in COVER] +
                   ["--nx", str((COVER[2] - COVER[0]) // CELL), "--ny", str((COVER[3] - COVER[1]) // CELL),
                    "--unmapped-as", unmapped_as, "--no-png", "-o", prefix], check=True, stdout=subprocess.DEVNULL)
    xyz = subprocess.run(["gdal_translate", "-q", "-of", "XYZ", "-b", str(band), prefix + "_terrain.tif", "/vsistdout/"],
                         check=True, capture_output=True, text=True).stdout
    f = {}
    for line in xyz.split("\n"):
        if line.strip():
            x, y, v = line.split()
            f[(int(float(x)) // CELL, int(float(y)) // CELL)] = float(v)
    return f


def main():
    os.makedirs(OUT, exist_ok=True)
    forest, with_unmapped = terrain_share("none", 4), terrain_share("forest", 4)
    building = terrain_share("none", 1)
    rows = []
    for x0 in range(DEFAULT[0] - 20 * STEP, DEFAULT[0] + 20 * STEP + 1, STEP):
        for y0 in range(DEFAULT[1] - 20 * STEP, DEFAULT[1] + 20 * STEP + 1, STEP):
            x1, y1 = x0 + W, y0 + H
            if x0 < BOX[0] or y0 < BOX[1] or x1 > BOX[2] or y1 > BOX[3]:
                continue
            if x0 < DEFAULT[2] and x1 > DEFAULT[0] and y0 < DEFAULT[3] and y1 > DEFAULT[1]:
                continue
            keys = [(i, j) for i in range(x0 // CELL, x1 // CELL) for j in range(y0 // CELL, y1 // CELL)]
            fo = sum(forest[k] for k in keys) / len(keys)
            un = sum(with_unmapped[k] - forest[k] for k in keys) / len(keys)
            bu = sum(building[k] for k in keys) / len(keys)
            rows.append((fo, un, x0, y0, bu))
    rows.sort(key=lambda r: (-r[0], r[2], r[3]))
    print("rank  window (EPSG:32632)                    forest  unmapped  building")
    for n, (fo, un, x0, y0, bu) in enumerate(rows):
        print("%4d  [%d, %d, %d, %d]  %6.3f  %8.3f  %8.4f" % (n + 1, x0, y0, x0 + W, y0 + H, fo, un, bu))
    print("window_candidates: %d windows" % len(rows))


if __name__ == "__main__":
    main()
