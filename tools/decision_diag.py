#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Decision-by-decision diagnosis of a planner against greedy (docs/planner.md 7).

  tools/decision_diag.py DIR [STRATEGY [DIR2:STRATEGY2 ...]]
  tools/decision_diag.py --check DIR

--check (CTest hil_experiment_diagnose): fails unless, for the greedy
strategy's runs, the first cell and plan cost greedy gets on the belief
--diagnose read equal the decision the runtime made (so the diagnosis sees
the very state the planner planned on), and unless no run in DIR/summary.csv
reached half sooner than its world's lower bound.

Reads DIR/decisions/job_*.csv written by `sar-experiment --diagnose` (one
row per decision: the strategy's first action and plan cost J on its belief,
greedy's on the same belief) and prints per scenario: decisions, how often
the first cell is greedy's, how often the strategy's plan is cheaper in J
than greedy's plan (the planner's own objective), the median J gap, and the
first action's expected targets per minute on the belief and on the truth,
as a ratio of the strategy's to greedy's (mean over decisions where they
differ)."""
import glob, statistics, sys

check = sys.argv[1] == "--check"
if check:
    sys.argv.pop(1)
d = sys.argv[1]
want = sys.argv[2] if len(sys.argv) > 2 else "mctsjump"
if check:
    import csv
    bad = n = 0
    for f in sorted(glob.glob(d + "/decisions/job_*.csv")):
        for line in open(f):
            c = line.strip().split(",")
            if c[2] != "greedy":
                continue
            n += 1
            if int(c[5]) != int(c[8]) or abs(float(c[7]) - float(c[9])) > 1e-6 * abs(float(c[9])):
                print("check: greedy decision %s differs from greedy on the diagnosed belief" % line.strip())
                bad += 1
    bounds = {}
    for f in glob.glob(d + "/decisions/bound_*.csv"):
        for line in open(f):
            c = line.strip().split(",")
            bounds[(c[0], c[1])] = float(c[3])
    nb = 0
    for r in csv.DictReader(open(d + "/summary.csv")):
        b = bounds.get((r["scenario"], r["replicate"]))
        if b is None or float(r["t_half"]) < 0:
            continue
        nb += 1
        if float(r["t_half"]) < b * (1 - 1e-9):
            print("check: %s %s %s reached half at %s, below the lower bound %g" % (
                r["scenario"], r["replicate"], r["strategy"], r["t_half"], b))
            bad += 1
    print("check: %d greedy decisions, %d runs against the bound: %s" % (n, nb, "FAILED" if bad or not n or not nb else "ok"))
    sys.exit(1 if bad or not n or not nb else 0)
rows = []
for f in sorted(glob.glob(d + "/decisions/job_*.csv")):
    for line in open(f):
        c = line.strip().split(",")
        if len(c) != 14 or c[2] != want:
            continue
        rows.append(dict(sc=c[0], rep=int(c[1]), cell=int(c[5]), J=float(c[7]), gcell=int(c[8]), gJ=float(c[9]),
                         rate=float(c[10]), grate=float(c[11]), tr=float(c[12]), gtr=float(c[13])))
print("%s: %d decisions of %s" % (d, len(rows), want))
print("  %-4s %6s %10s %12s %14s %13s %13s %13s" % ("scen", "n", "same cell", "J < greedy's", "median J gap",
                                                   "belief rate", "true rate", "true rate sum"))
for sc in sorted(set(r["sc"] for r in rows)) + ["all"]:
    rs = [r for r in rows if sc == "all" or r["sc"] == sc]
    diff = [r for r in rs if r["cell"] != r["gcell"]]
    same = len(rs) - len(diff)
    cheaper = sum(1 for r in rs if r["J"] < r["gJ"] * (1 - 1e-6))
    gap = statistics.median([(r["gJ"] - r["J"]) / r["gJ"] * 100 for r in rs if r["gJ"] > 0])
    br = sum(r["rate"] for r in diff) / max(1e-300, sum(r["grate"] for r in diff))
    tr = sum(r["tr"] for r in diff) / max(1e-300, sum(r["gtr"] for r in diff))
    print("  %-4s %6d %9.0f%% %11.0f%% %+13.3f%% %13.3f %13.3f %13s" % (
        sc, len(rs), 100.0 * same / len(rs), 100.0 * cheaper / len(rs), gap, br, tr,
        "%.2f/%.2f" % (sum(r["tr"] for r in diff), sum(r["gtr"] for r in diff))))
print("  J gap = (greedy's J - chosen J) / greedy's J (> 0: the chosen plan is cheaper in J);")
print("  rates: the chosen first action's mu/(flight+T) over greedy's, summed over the decisions where they differ")

# The lower bound of sar-experiment --diagnose (decisions/bound_N.csv: realised
# targets per explore minute, no flight, fractional last cell) against the
# minutes to half of the runs in DIR/summary.csv (and of extra DIR:STRATEGY).
import csv, math
bound = {}
for f in glob.glob(d + "/decisions/bound_*.csv"):
    for line in open(f):
        c = line.strip().split(",")
        bound[(c[0], int(c[1]))] = float(c[3])
if bound:
    runs = {}
    specs = [(d, s) for s in ("greedy", want)] + [tuple(a.rsplit(":", 1)) for a in sys.argv[3:]]
    for dd, st in specs:
        for r in csv.DictReader(open(dd + "/summary.csv")):
            if r["strategy"] == st and float(r["t_half"]) >= 0:
                runs.setdefault((dd, st), {})[(r["scenario"], int(r["replicate"]))] = float(r["t_half"])
    print("lower bound (no flight, realised targets per minute, fractional): geometric-mean ratio run / bound")
    for key, rs in runs.items():
        ks = [k for k in rs if k in bound and bound[k] > 0]
        for sc in sorted(set(k[0] for k in ks)) + ["all"]:
            kk = [k for k in ks if sc == "all" or k[0] == sc]
            g = math.exp(sum(math.log(rs[k] / bound[k]) for k in kk) / len(kk))
            print("  %-28s %-4s n=%2d  mean run %7.1f  mean bound %7.1f  ratio %.3f" % (
                "%s:%s" % key, sc, len(kk), sum(rs[k] for k in kk) / len(kk), sum(bound[k] for k in kk) / len(kk), g))
