#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Can a window rank planners? The truth-only check of docs/planner.md 10.

  tools/window_check.py LABEL SCENARIO_DIR OUTDIR [REPLICATES]

For scenarios A-D of SCENARIO_DIR and replicates 0..REPLICATES-1 (default
4: the probe's worlds), reads the truth per cell (`sar-hil --maps-after 0`,
one lawnmower decision: the truth does not depend on the strategy) and
prints per world
  K50      cells, in descending order of the truth's expected targets,
           whose realised targets reach half of the total
  d50_m    median distance from the start cell's centre of those K50 cells
  near1km  share of the realised targets within 1 km of the start cell
  greedy   decisions greedy on the truth needs to reach half
           (`sar-experiment --strategies oracle --oracle-planner greedy`,
           the `decisions` column of summary.csv; its times are not read)
and the verdict: K50 >= 5 in every world and the median of `greedy` over
the replicates >= 10 in every scenario. Builds: build/release/hil/."""
import csv, math, os, subprocess, sys

HIL, EXP = "build/release/hil/sar-hil", "build/release/hil/sar-experiment"
MIN_K50, MIN_GREEDY = 5, 10


def median(v):
    v = sorted(v)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def truth_world(sdir, sc, rep, out):
    d = os.path.join(out, "truth_%s%d" % (sc, rep))
    subprocess.run([HIL, "--scenario", os.path.join(sdir, sc + ".toml"), "--replicate", str(rep), "--strategies",
                    "lawnmower", "--max-decisions", "1", "--maps-after", "0", "--out", d], check=True,
                   stdout=subprocess.DEVNULL)
    import json
    m = json.load(open(os.path.join(d, "map.json")))
    rows = list(csv.DictReader(open(os.path.join(d, "maps_lawnmower.csv"))))
    total = sum(int(r["target"]) for r in rows)
    rows.sort(key=lambda r: -float(r["expected_target"]))
    got, k, dist = 0, 0, []
    for r in rows:
        if 2 * got >= total:
            break
        got += int(r["target"])
        k += 1
        dist.append(math.hypot(int(r["i"]) * m["hx"], int(r["j"]) * m["hy"]))
    near = sum(int(r["target"]) for r in rows if math.hypot(int(r["i"]) * m["hx"], int(r["j"]) * m["hy"]) <= 1000.0)
    return total, k, median(dist), near / total if total else 0.0


def main():
    label, sdir, out = sys.argv[1], sys.argv[2], sys.argv[3]
    reps = int(sys.argv[4]) if len(sys.argv) > 4 else 4
    os.makedirs(out, exist_ok=True)
    g = os.path.join(out, "greedy_on_truth")
    subprocess.run([EXP, "--scenario-dir", sdir, "--scenarios", "A,B,C,D", "--strategies", "oracle",
                    "--oracle-planner", "greedy", "--max-replicates", str(reps), "--plan-iters", "2000",
                    "--update-iters", "5", "--stop-fraction", "0.5", "--t-max", "1500", "-j", "1", "--out", g],
                   check=True, stdout=subprocess.DEVNULL)
    dec = {(r["scenario"], int(r["replicate"])): int(r["decisions"]) for r in csv.DictReader(open(g + "/summary.csv"))}
    ok = True
    print("%-14s scen rep  targets   K50   d50_m  near1km  greedy" % "window")
    for sc in "ABCD":
        gs = []
        for rep in range(reps):
            total, k, d50, near = truth_world(sdir, sc, rep, out)
            gs.append(dec[(sc, rep)])
            ok = ok and k >= MIN_K50
            print("%-14s %4s %3d %8d %5d %7.0f %8.2f %7d" % (label, sc, rep, total, k, d50, near, dec[(sc, rep)]))
        ok = ok and median(gs) >= MIN_GREEDY
        print("%-14s %4s med %8s %5s %7s %8s %7.1f" % (label, sc, "", "", "", "", median(gs)))
    print("window_check %s: %s (K50 >= %d in every world, median greedy decisions >= %d in every scenario)" %
          (label, "can rank" if ok else "CANNOT rank", MIN_K50, MIN_GREEDY))


if __name__ == "__main__":
    main()
