#!/usr/bin/python3
"""Compares the actuator-line runs of run.sh: Code_Saturne serial against 2 ranks (vbm on the
same flow at the first step to 1e-12; the revolution-averaged thrust at the end to 1e-6, since
Code_Saturne's own flow differs by partition), and Code_Saturne against vbm's built-in solver in
time on the same grid and time step (the thrust averaged over the last revolution, within
VBM_CS_LINE_TOLERANCE, default 1 %: two flow solvers; measured +0.09 %). Exits 1 on a disagreement.

Usage: compare_line.py LINE.json RESU_DIR BUILTIN_TIME_HISTORY.csv"""
import csv
import json
import math
import os
import sys

config = json.load(open(sys.argv[1]))
resu = sys.argv[2]
rotor = config["rotors"][0]
time = config["flow"]["time"]
period = 60.0 / rotor["rpm"]
per_revolution = round(period / time["dt"])


def rows(path):
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(path))]


def last_revolution(thrusts):
    """The mean of the last revolution's steps."""
    tail = thrusts[-per_revolution:]
    return sum(tail) / len(tail)


failures = []
runs = [run for run in ("serial", "mpi2") if os.path.exists(os.path.join(resu, run, "rotor.csv"))]
history = {run: rows(os.path.join(resu, run, "rotor.csv")) for run in runs}
serial = [r["thrust"] for r in history["serial"]]
if len(serial) != time["steps"]:
    failures.append(f"the serial run wrote {len(serial)} steps, not {time['steps']}")
means = {run: last_revolution([r["thrust"] for r in h]) for run, h in history.items()}
print(f"Code_Saturne, lines: thrust over the last revolution {means['serial']:.4f} N (serial)")
if "mpi2" in history:
    mpi2 = [r["thrust"] for r in history["mpi2"]]
    first = abs(serial[0] - mpi2[0]) / abs(serial[0])
    ended = abs(means["serial"] - means["mpi2"]) / abs(means["serial"])
    print(f"serial and 2 ranks: first step (identical flow) {first:.2e}, last revolution {ended:.2e}")
    if first > 1e-12:
        failures.append(f"the lines' thrust on the same flow differs between 1 and 2 ranks by {first:.2e} (> 1e-12)")
    if ended > 1e-6:
        failures.append(f"the last revolution's thrust differs between 1 and 2 ranks by {ended:.2e} (> 1e-6)")

builtin = rows(sys.argv[3])
name = rotor["name"]
# The built-in solver's history starts with the state before the first step.
steps = [r[f"thrust_{name}"] for r in builtin if r["t_s"] > 0.0]
mean = last_revolution(steps)
tolerance = float(os.environ.get("VBM_CS_LINE_TOLERANCE", "0.01"))
gap = (means["serial"] - mean) / mean
print(f"built-in solver, lines: {mean:.4f} N over the last revolution; Code_Saturne {100 * gap:+.2f} %")
if not math.isfinite(gap) or abs(gap) > tolerance:
    failures.append(f"Code_Saturne's lines differ from the built-in solver's by {100 * gap:+.2f} % (> {100 * tolerance:g} %)")
# Both march the same number of steps of the same dt: the same revolutions.
if len(steps) != len(serial):
    failures.append(f"the built-in solver made {len(steps)} steps, Code_Saturne {len(serial)}")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
