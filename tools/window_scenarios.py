#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Scenario files A-D for another map window (docs/planner.md section 5).

Copies hil/scenarios/{A,B,C,D}.toml with `map` pointing at MISSION and the
Gaussian-bump sites moved by the rule fixed before any run: x and y scaled
from the default window (4000 x 2700 m) to the new one (W x H m). Usage:
  tools/window_scenarios.py data/missions/kotka.toml 2080 2080 out/kotka_scenarios
then `sar-experiment --scenario-dir out/kotka_scenarios ...`."""
import os, re, sys

mission, w, h, out = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "hil", "scenarios")
os.makedirs(out, exist_ok=True)
for name in "ABCD":
    s = open(os.path.join(src, name + ".toml")).read()
    s = re.sub(r'^map = ".*"$', 'map = "%s"' % os.path.abspath(mission), s, flags=re.M)
    s = re.sub(r"x_m = ([0-9.]+)", lambda m: "x_m = %.1f" % (float(m.group(1)) * w / 4000.0), s)
    s = re.sub(r"y_m = ([0-9.]+)", lambda m: "y_m = %.1f" % (float(m.group(1)) * h / 2700.0), s)
    open(os.path.join(out, name + ".toml"), "w").write(s)
print("window_scenarios: wrote %s/{A,B,C,D}.toml" % out)
