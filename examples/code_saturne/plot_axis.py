#!/usr/bin/env python3
"""Plots the flow along a rotor's axis from several runs: the inflow (speed of the air against
the disk normal) and the pressure against the distance from the hub. Reads the built-in
solver's axis.csv (vbm run) and the Code_Saturne adapter's axis.csv (the cells next to the axis,
averaged per station). Needs matplotlib (a plot for the README, not part of the tests).

Usage: plot_axis.py OUT.png RADIUS [--momentum V,v] LABEL=AXIS.csv ..."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def profile(path):
    """(s, inflow, pressure) lists, stations ascending; cells at one station averaged."""
    rows = list(csv.DictReader(open(path)))
    stations = defaultdict(list)
    for r in rows:
        stations[round(float(r["s_m"]), 9)].append((float(r["inflow_m_s"]), float(r["pressure_pa"])))
    s = sorted(stations)
    mean = lambda k, i: sum(v[i] for v in stations[k]) / len(stations[k])
    return s, [mean(k, 0) for k in s], [mean(k, 1) for k in s]


out, radius = sys.argv[1], float(sys.argv[2])
args = sys.argv[3:]
momentum = None
if args and args[0] == "--momentum":
    momentum = tuple(float(x) for x in args[1].split(","))
    args = args[2:]
fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
for arg in args:
    label, path = arg.rsplit("=", 1)
    s, inflow, pressure = profile(path)
    x = [v / radius for v in s]
    top.plot(x, inflow, marker=".", label=label)
    bottom.plot(x, pressure, marker=".", label=label)
if momentum:
    speed, induced = momentum
    top.axhline(speed + induced, color="k", ls="--", lw=0.8, label="momentum theory at the disk")
    top.axhline(speed + 2 * induced, color="k", ls=":", lw=0.8, label="momentum theory, far wake")
for ax in (top, bottom):
    ax.axvline(0.0, color="grey", lw=0.5)
    ax.grid(alpha=0.3)
top.set_ylabel("inflow −u·n [m/s]")
bottom.set_ylabel("pressure [Pa]")
bottom.set_xlabel("distance from the hub along the normal, s/R (the flow comes from s > 0)")
top.legend(fontsize=8)
top.set_xlim(-3, 3)
fig.tight_layout()
fig.savefig(out, dpi=110)
print(out)
