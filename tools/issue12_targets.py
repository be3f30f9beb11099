#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Issue 12's targets, scenario by scenario, from sar-experiment summaries.

  tools/issue12_targets.py [--md] [--expectation MAP=DIR[,DIR...]] MAP=DIR[,DIR...] [...]

DIR is a sar-experiment output directory (its summary.csv) or a summary
file itself (a name ending in .csv, e.g. docs/results/summary_100k.csv).
For each map, the rows of every DIR's summary are joined (a strategy's
(scenario, replicate) read from the first DIR that holds it), the runs are
paired by (scenario, replicate) as in tools/paired_outcome.py (same score
for a run that ended before half, same 95 % t interval), and each target
is judged per scenario:

  mctsjump < greedy     MCTSJump - greedy, paired: met when the whole CI is
                        below 0 ("mean" when only the mean is)
  greedy < lawnmower    greedy - lawnmower, the same rule
  mctsjump <= mcts      MCTSJump - MCTS: met when the CI is not above 0
  mctsjump / oracle     ratio of the means over the replicates both ran,
                        B-D: met at <= 1.2
  oracle bound          no strategy sooner than the oracle in any world
                        (the score above; the expectation oracle is not a
                        strategy): met, or the worlds where one is
  lawnmower / mctsjump  ratio of the means: met at >= the paper's
                        (3.5 / 11.4 / 2.4 / 2.7); "impossible" when even
                        lawnmower / oracle is below the paper's ratio

--expectation names DIRs whose oracle rows are the oracle on the truth's
expected targets only (sar-experiment --oracle-expectation; before the
seventh session the only oracle). The oracle itself also plans on the
realised targets, which no planner can know before exploring, so the
"impossible" verdict uses the expectation oracle when it is given: it is
what a planner that knew the true intensity could reach. Its ratio is
printed as a row of its own.

A strategy missing from the DIRs gives "not run". --md prints a markdown
table per map; otherwise plain text. Exit status 0 (a report, not a check)."""
import os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paired_outcome import ci, score, summary_path  # noqa: E402
import csv  # noqa: E402

PAPER = {"A": 3.5, "B": 11.4, "C": 2.4, "D": 2.7}  # issue 12's targets: the paper's lawnmower / MCTSJump, rounded
SCEN = ["A", "B", "C", "D"]


def read(dirs, runs=None, rename=None):
    runs = {} if runs is None else runs
    for d in dirs:
        path = summary_path(d)
        if not os.path.isfile(path):
            sys.exit("issue12_targets.py: %s: no such file" % path)
        with open(path) as f:
            for r in csv.DictReader(f):
                if rename is not None and r["strategy"] != "oracle":
                    continue
                runs.setdefault(rename or r["strategy"], {}).setdefault((r["scenario"], int(r["replicate"])), score(r))
    return runs


def paired(runs, a, b, sc):
    if a not in runs or b not in runs:
        return None
    ks = sorted(k for k in set(runs[a]) & set(runs[b]) if k[0] == sc)
    if not ks:
        return None
    m, h = ci([runs[a][k] - runs[b][k] for k in ks])
    ma = sum(runs[a][k] for k in ks) / len(ks)
    mb = sum(runs[b][k] for k in ks) / len(ks)
    return m, h, ma, mb, len(ks)


def sooner(p):  # a sooner than b
    if p is None:
        return "not run"
    m, h, _, _, n = p
    verdict = "met" if m + h < 0 else ("mean" if m < 0 else "not met")
    return "%s (%+.1f +- %.1f, n %d)" % (verdict, m, h, n)


def not_later(p):
    if p is None:
        return "not run"
    m, h, _, _, n = p
    return "%s (%+.1f +- %.1f, n %d)" % ("met" if m - h <= 0 else "not met", m, h, n)


def within(p, sc):  # the ratio of the means, B-D: met at <= 1.2
    if p is None:
        return "not run"
    r = p[2] / p[3]
    verdict = "-" if sc == "A" else ("met" if r <= 1.2 else "not met")
    return "%s (%.2f, n %d)" % (verdict, r, p[4])


def judge(runs, sc):
    row = {}
    row["mctsjump < greedy"] = sooner(paired(runs, "mctsjump", "greedy", sc))
    row["greedy < lawnmower"] = sooner(paired(runs, "greedy", "lawnmower", sc))
    row["mctsjump <= mcts"] = not_later(paired(runs, "mctsjump", "mcts", sc))
    row["mctsjump / oracle <= 1.2"] = within(paired(runs, "mctsjump", "oracle", sc), sc)
    worlds = sorted(k for k in runs.get("oracle", {}) if k[0] == sc)
    if not worlds:
        row["oracle bound"] = "not run"
    else:
        beaten = [(k[1], s) for k in worlds for s in sorted(runs) if not s.startswith("oracle") and k in runs[s]
                  and runs[s][k] < runs["oracle"][k]]
        row["oracle bound"] = ("met (%d worlds)" % len(worlds) if not beaten else
                               "not met (%s)" % ", ".join("%s in %d" % (s, r) for r, s in beaten))
    if "oracle-expectation" in runs:
        row["mctsjump / expectation oracle <= 1.2"] = within(paired(runs, "mctsjump", "oracle-expectation", sc), sc)
    pl = paired(runs, "lawnmower", "mctsjump", sc)
    if pl is None:
        row["lawnmower / mctsjump >= paper"] = "not run"
    else:
        r = pl[2] / pl[3]
        ref = "oracle-expectation" if "oracle-expectation" in runs else "oracle"
        lo = paired(runs, "lawnmower", ref, sc)
        if r >= PAPER[sc]:
            verdict = "met"
        elif lo is not None and lo[2] / lo[3] < PAPER[sc]:
            verdict = "impossible: lawnmower / %s %.2f" % (ref.replace("oracle-expectation", "expectation oracle"),
                                                          lo[2] / lo[3])
        else:
            verdict = "not met"
        row["lawnmower / mctsjump >= paper"] = "%s (%.2f vs %.1f)" % (verdict, r, PAPER[sc])
    return row


def main(argv):
    md, maps, expectation = False, [], {}
    i = 0
    while i < len(argv):
        if argv[i] == "--md":
            md = True
        elif argv[i] == "--expectation" and i + 1 < len(argv) and "=" in argv[i + 1]:
            name, dirs = argv[i + 1].split("=", 1)
            expectation[name] = dirs.split(",")
            i += 1
        else:
            maps.append(argv[i])
        i += 1
    if not maps or any("=" not in m for m in maps) or set(expectation) - set(m.split("=", 1)[0] for m in maps):
        sys.exit(__doc__)
    for spec in maps:
        name, dirs = spec.split("=", 1)
        runs = read(dirs.split(","))
        if name in expectation:
            read(expectation[name], runs, "oracle-expectation")
        rows = {sc: judge(runs, sc) for sc in SCEN}
        targets = []
        for sc in SCEN:
            targets += [t for t in rows[sc] if t not in targets]
        for sc in SCEN:
            for t in targets:
                rows[sc].setdefault(t, "not run")
        if md:
            print("**%s**\n" % name)
            print("| target | " + " | ".join(SCEN) + " |")
            print("|---|" + "---|" * len(SCEN))
            for t in targets:
                print("| %s | %s |" % (t, " | ".join(rows[sc][t] for sc in SCEN)))
            print()
        else:
            print("== %s" % name)
            for t in targets:
                for sc in SCEN:
                    print("  %-30s %s  %s" % (t, sc, rows[sc][t]))


if __name__ == "__main__":
    main(sys.argv[1:])
