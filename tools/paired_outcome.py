#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Paired comparison of two strategies' minutes to half (docs/planner.md).

  tools/paired_outcome.py DIR_A:STRATEGY_A DIR_B:STRATEGY_B [...more pairs]

Reads DIR/summary.csv of sar-experiment (or DIR itself when it names a .csv
file); pairs the runs by (scenario,
replicate); prints per scenario the mean of A and B and the mean paired
difference A - B with its 95 % t confidence interval, then the same over all
pairs and the geometric-mean ratio A / B. A run that ended before half (t-max)
counts with the score of sar-experiment --check (t_end * max(1, total / 2 /
found)): the time half would take at the run's own rate."""
import csv, math, sys

T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
       10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 19: 2.093, 24: 2.064, 29: 2.045}


def t95(df):
    if df in T95:
        return T95[df]
    keys = sorted(k for k in T95 if k <= df)
    return T95[keys[-1]] if df < 30 else 1.96


def score(r):
    th, te, tot, found = float(r["t_half"]), float(r["t_end"]), float(r["total"]), int(r["found"])
    return th if th >= 0 else te * max(1.0, 0.5 * tot / max(0.5, found))


def summary_path(d):
    """DIR/summary.csv, or DIR itself when it names a .csv file."""
    return d if d.endswith(".csv") else d + "/summary.csv"


def load(spec):
    d, s = spec.rsplit(":", 1)
    out = {}
    with open(summary_path(d)) as f:
        for r in csv.DictReader(f):
            if r["strategy"] == s:
                out[(r["scenario"], int(r["replicate"]))] = (score(r), float(r["t_half"]) < 0)
    return out


def ci(xs):
    n = len(xs)
    m = sum(xs) / n
    if n < 2:
        return m, float("nan")
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
    return m, t95(n - 1) * sd / math.sqrt(n)


def report(a_spec, b_spec):
    a, b = load(a_spec), load(b_spec)
    keys = sorted(set(a) & set(b))
    print("%s  vs  %s  (%d pairs)" % (a_spec, b_spec, len(keys)))
    print("  %-4s %3s %9s %9s %18s  %s" % ("scen", "n", "mean A", "mean B", "A - B (95% CI)", "censored A/B"))
    for sc in sorted(set(k[0] for k in keys)) + ["all"]:
        ks = [k for k in keys if sc == "all" or k[0] == sc]
        da = [a[k][0] for k in ks]
        db = [b[k][0] for k in ks]
        m, h = ci([x - y for x, y in zip(da, db)])
        cen = "%d/%d" % (sum(a[k][1] for k in ks), sum(b[k][1] for k in ks))
        print("  %-4s %3d %9.1f %9.1f %+9.1f +- %6.1f  %s" % (sc, len(ks), sum(da) / len(ks), sum(db) / len(ks), m, h, cen))
    lr = [math.log(a[k][0] / b[k][0]) for k in keys]
    m, h = ci(lr)
    print("  geometric-mean ratio A / B = %.3f (95%% CI %.3f-%.3f)" % (math.exp(m), math.exp(m - h), math.exp(m + h)))


if __name__ == "__main__":  # tools/issue12_targets.py imports score, load and ci
    args = sys.argv[1:]
    if len(args) < 2 or len(args) % 2:
        sys.exit(__doc__)
    for i in range(0, len(args), 2):
        report(args[i], args[i + 1])
