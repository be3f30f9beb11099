#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Pools the rows of one strategy from several sar-experiment summaries
(docs/planner.md section 9).

  tools/pool_summaries.py OUT STRATEGY DIR[+OFFSET] [DIR[+OFFSET] ...]

Writes OUT/summary.csv with the rows of STRATEGY from every DIR/summary.csv
(or DIR itself when it names a .csv file)
(header from the first), adding OFFSET (default 0) to the replicate number
of DIR's rows, so that runs of different maps, whose (scenario, replicate)
would collide, pair only within their map in tools/paired_outcome.py. A
(scenario, replicate) that two DIRs hold is an error. Unlike
`sar-experiment --merge` it takes directories with other strategies too and
keeps only STRATEGY's rows."""
import os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paired_outcome import summary_path  # noqa: E402

if len(sys.argv) < 4:
    sys.exit(__doc__)
out, strategy, dirs = sys.argv[1], sys.argv[2], sys.argv[3:]
header, rows, seen = None, [], {}
for spec in dirs:
    d, _, off = spec.partition("+")
    with open(summary_path(d)) as f:
        lines = f.read().splitlines()
    header = header or lines[0]
    for line in lines[1:]:
        c = line.split(",")
        if c[2] != strategy:
            continue
        c[1] = str(int(c[1]) + int(off or 0))
        key = (c[0], c[1])
        if key in seen:
            sys.exit("pool_summaries: %s replicate %s is in %s and %s" % (key[0], key[1], seen[key], d))
        seen[key] = d
        rows.append(",".join(c))
os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "summary.csv"), "w") as f:
    f.write("\n".join([header] + rows) + "\n")
print("pool_summaries: %d rows of %s -> %s/summary.csv" % (len(rows), strategy, out))
