#!/usr/bin/env python3
"""Writes example_cells.csv: a 12 x 10 lattice of 80 m cells, 40 visited.

Synthetic truth (not a sample of the model's GMRF; a smooth surface stands in
for the field): log lambda = 6 + 1.5 building + 0.5 road + xi(s),
log r = -1 forest, logit q = -2 + 2 building, lambda per km². E is the
explored area in km² (a visited cell is fully explored, A = 0.0064 km², except
every fifth visited cell, half explored). Deterministic (seed 7).
Usage: python3 make_example.py > example_cells.csv
"""
import math
import random

NX, NY, H = 12, 10, 80.0
rng = random.Random(7)


def poisson(mu):
    # Knuth's method; mu is small here.
    l, k, p = math.exp(-mu), 0, 1.0
    while True:
        p *= rng.random()
        if p <= l:
            return k
        k += 1


print("# sar-fit example: see tools/README_sar-fit.md (made by data/fit/make_example.py)")
print("i,j,visited,n,m,E,building,road,forest")
cells = [(i, j) for j in range(NY) for i in range(NX)]
visited = set(rng.sample(range(NX * NY), 40))
nv = 0
for c, (i, j) in enumerate(cells):
    building = round(math.exp(-((i - 4) ** 2 + (j - 6) ** 2) / 8.0), 4)
    road = 0.6 if (i == 7 or j == 3) else 0.05
    forest = round(max(0.0, 1.0 - building - road) if i >= 6 and j < 5 else 0.0, 4)
    xi = 0.5 * math.sin(0.5 * i) * math.cos(0.4 * j)
    if c in visited:
        nv += 1
        E = 0.0064 * (0.5 if nv % 5 == 0 else 1.0)
        lam = math.exp(6.0 + 1.5 * building + 0.5 * road + xi)
        r = math.exp(-1.0 * forest)
        n = poisson(E * lam * r)
        q = 1.0 / (1.0 + math.exp(-(-2.0 + 2.0 * building)))
        m = sum(1 for _ in range(n) if rng.random() < q)
        print(f"{i},{j},1,{n},{m},{E:g},{building:g},{road:g},{forest:g}")
    else:
        print(f"{i},{j},0,,,,{building:g},{road:g},{forest:g}")
