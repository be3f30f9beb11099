#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Estimates what a protocol costs at another budget (docs/results/README.md,
"Budget").

  tools/protocol_cost.py SAMPLE_DIR PROTOCOL_SUMMARY [WORKERS]

SAMPLE_DIR is a sar-experiment output (summary.csv, timing.csv) run at the
budget to estimate, on an otherwise idle machine (timing.csv holds wall
seconds); PROTOCOL_SUMMARY is the summary.csv of the whole protocol at any
budget (e.g. docs/results/summary.csv). Each (scenario, strategy) costs the
sample's seconds per decision (its runs' wall seconds over their decisions;
for the oracle the wall covers every planner it runs, per decision of the
run it keeps), times the protocol's decisions of that (scenario, strategy):
it assumes the decision counts stay as in the protocol's summary. Prints the
worker-seconds per scenario and strategy, the total, the wall time with
WORKERS (default 2) ideal workers, and the workers that 30 minutes need.
The longest single run bounds the wall time from below however many
workers run (a shard is one run at the finest)."""
import collections, csv, math, os, sys

if len(sys.argv) not in (3, 4):
    sys.exit(__doc__)
sample, protocol = sys.argv[1], sys.argv[2]
workers = int(sys.argv[3]) if len(sys.argv) == 4 else 2

dec = {}
for r in csv.DictReader(open(os.path.join(sample, "summary.csv"))):
    dec[(r["scenario"], r["replicate"], r["strategy"])] = int(r["decisions"])
wall = collections.Counter()
ndec = collections.Counter()
longest = collections.Counter()
for r in csv.DictReader(open(os.path.join(sample, "timing.csv"))):
    k = (r["scenario"], r["replicate"], r["strategy"])
    if k not in dec:
        sys.exit("protocol_cost: %s has no summary row" % (k,))
    wall[(k[0], k[2])] += float(r["wall_s"])
    ndec[(k[0], k[2])] += dec[k]
per_dec = {k: wall[k] / max(1, ndec[k]) for k in wall}

cost = collections.Counter()
runs = collections.Counter()
decisions = collections.Counter()
missing = set()
for r in csv.DictReader(open(protocol)):
    k = (r["scenario"], r["strategy"])
    if k not in per_dec:
        missing.add(k)
        continue
    c = int(r["decisions"]) * per_dec[k]
    cost[k] += c
    runs[k] += 1
    decisions[k] += int(r["decisions"])
    longest[k] = max(longest[k], c)
if missing:
    sys.exit("protocol_cost: the sample has no run of %s" % sorted(missing))

scen = sorted({k[0] for k in cost})
strat = []
for k in sorted(cost, key=lambda k: k[1]):
    if k[1] not in strat:
        strat.append(k[1])
print("| scenario | strategy | runs | decisions | sample s / decision | estimated worker-s |")
print("|---|---|---:|---:|---:|---:|")
for s in scen:
    for t in strat:
        k = (s, t)
        if k in cost:
            print("| %s | %s | %d | %d | %.4f | %.0f |" % (s, t, runs[k], decisions[k], per_dec[k], cost[k]))
total = sum(cost.values())
print()
for t in strat:
    v = sum(cost[(s, t)] for s in scen)
    print("%-10s %9.0f worker-s (%4.1f %%)" % (t, v, 100.0 * v / total))
print("total      %9.0f worker-s = %.2f CPU hours" % (total, total / 3600.0))
print("wall with %d ideal workers: %.0f s = %.1f min" % (workers, total / workers, total / workers / 60.0))
print("workers for 30 min: %d (longest single run %.0f s)" % (math.ceil(total / 1800.0), max(longest.values())))
