#!/usr/bin/python3
"""Compares the Code_Saturne runs of run.sh: serial against 2 ranks (vbm on the same flow to
1e-12; the coupled runs at the end to 1e-6, since Code_Saturne's own flow differs by partition),
the trim against its CT target, vbm's thrust against the momentum balance of the Code_Saturne
flow, and Code_Saturne against vbm's built-in solver. Exits 1 on a disagreement.

Usage: compare.py ROTOR.json RESU_DIR BUILTIN_SUMMARY.json"""
import csv
import json
import os
import sys

config = json.load(open(sys.argv[1]))
resu = sys.argv[2]
builtin = json.load(open(sys.argv[3]))["rotors"][0]
trim = config["rotors"][0].get("trim", {})
target = trim.get("target", {}).get("ct") if trim.get("mode", "none") != "none" else None


def last_row(run, name):
    rows = list(csv.DictReader(open(os.path.join(resu, run, name))))
    return {k: float(v) for k, v in rows[-1].items()}


def rows(run, name):
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(os.path.join(resu, run, name)))]


runs = [run for run in ("serial", "mpi2") if os.path.exists(os.path.join(resu, run, "rotor.csv"))]
history = {run: rows(run, "rotor.csv") for run in runs}
serial = history["serial"][-1]
balance = last_row("serial", "balance.csv")
failures = []
keys = ("thrust", "ct", "collective_deg", "torque")
# How far the coupled serial and 2-rank results may differ at the end (relative). Code_Saturne's
# partitioned solves round differently; 200 iterations on the small mesh give ~2e-9, the
# unconverged 100-iteration full-size run ~4e-5 (run it with VBM_CS_PARTITION_TOLERANCE=1e-4).
partition_tolerance = float(os.environ.get("VBM_CS_PARTITION_TOLERANCE", "1e-6"))


def difference(a, b):
    return max(abs(a[k] - b[k]) / max(abs(a[k]), 1e-300) for k in keys)


if "mpi2" in history:
    # vbm itself: the same flow in (the first iteration) gives the same rotor on any partition.
    first = difference(history["serial"][0], history["mpi2"][0])
    print(f"first iteration (identical flow): serial and 2 ranks differ by {first:.2e}")
    if first > 1e-12:
        failures.append(f"vbm's loads on the same flow differ between 1 and 2 ranks by {first:.2e} (> 1e-12)")
    # Coupled: Code_Saturne's partitioned linear solvers round differently, and the difference of
    # the flows grows while the steady iteration is not converged.
    growth = [(int(a["iteration"]), difference(a, b)) for a, b in zip(history["serial"], history["mpi2"])]
    for it, d in growth:
        if d > 1e-10:
            print(f"the coupled runs first differ by more than 1e-10 at iteration {it} ({d:.2e})")
            break
    # The serial run's own unsteadiness bounds how close the two can end: the relative range of
    # each value over its last 60 iterations (three trim updates). With the collocated recipe
    # Code_Saturne's steady iteration keeps a wobble of ~0.2 % in the thrust at fixed pitch.
    def wobble(key):
        tail = [r[key] for r in history["serial"][-60:]]
        return (max(tail) - min(tail)) / max(abs(tail[-1]), 1e-300)

    print(f"{'':24}{'serial':>22}{'2 ranks':>22}{'relative difference':>22}{'serial wobble':>16}")
    for key in keys:
        a, b = serial[key], history["mpi2"][-1][key]
        rel = abs(a - b) / max(abs(a), 1e-300)
        allowed = max(partition_tolerance, wobble(key))
        print(f"{key:24}{a:22.12g}{b:22.12g}{rel:22.3e}{wobble(key):16.2e}")
        if rel > allowed:
            failures.append(f"serial and 2-rank {key} differ by {rel:.3e} (> {allowed:.2e})")
restarted_csv = os.path.join(resu, "restarted", "rotor.csv")
if os.path.exists(restarted_csv):
    # The serial run made in two halves: the second goes on from the first's checkpoint (the
    # flow, and vbm's state and relaxed force). It must end where the run made in one go ends,
    # within that run's own wobble over its last 60 iterations (Code_Saturne's restart is not
    # bitwise: it rebuilds some of its own state, e.g. its time-step history).
    half = rows("half", "rotor.csv")
    again = rows("restarted", "rotor.csv")
    print(f"restart: first half to iteration {half[-1]['iteration']:.0f}, restarted from "
          f"{again[0]['iteration']:.0f} to {again[-1]['iteration']:.0f}")
    if int(again[0]["iteration"]) != int(half[-1]["iteration"]) + 1:
        failures.append("the restarted run does not go on from the first half's last iteration")
    if again[0]["trim_iterations"] < half[-1]["trim_iterations"]:
        failures.append("the restarted run lost its trim: it counts fewer updates than the first half")
    for key in keys:
        a, b = serial[key], again[-1][key]
        rel = abs(a - b) / max(abs(a), 1e-300)
        tail = [r[key] for r in history["serial"][-60:]]
        wobble = (max(tail) - min(tail)) / max(abs(tail[-1]), 1e-300)
        allowed = max(1e-9, wobble)
        print(f"  {key:22} one run {a:.12g}, restarted {b:.12g}: {rel:.3e} apart (wobble {wobble:.2e})")
        if rel > allowed:
            failures.append(f"the restarted run's {key} differs from the one run's by {rel:.3e} (> {allowed:.2e})")
steered_csv = os.path.join(resu, "steered", "rotor.csv")
if os.path.exists(steered_csv):
    # Steered at a third (CT target VBM_CS_STEER_CT) and two thirds (an rpm trim to the thrust
    # VBM_CS_STEER_THRUST, pitch held) of its iterations: each stage must end at its target.
    steered = rows("steered", "rotor.csv")
    n = len(steered)
    new_ct = float(os.environ.get("VBM_CS_STEER_CT", "0.0075"))
    new_thrust = float(os.environ.get("VBM_CS_STEER_THRUST", "560"))
    second = steered[2 * n // 3 - 2]
    last = steered[-1]
    ct_error = abs(second["ct"] - new_ct) / new_ct
    thrust_error = abs(last["thrust"] - new_thrust) / new_thrust
    print(f"steered: CT {second['ct']:.6f} at iteration {second['iteration']:.0f} (target {new_ct}, "
          f"{ct_error:.1e}), collective {second['collective_deg']:.4f} deg; then {last['thrust']:.3f} N "
          f"at {last['rpm']:.2f} rpm (target {new_thrust} N, {thrust_error:.1e}), collective "
          f"{last['collective_deg']:.4f} deg")
    if ct_error > 2e-3:
        failures.append(f"the steered run missed its new CT target by {ct_error:.2e} (> 2e-3)")
    if thrust_error > 2e-3:
        failures.append(f"the steered run's rpm trim missed its thrust by {thrust_error:.2e} (> 2e-3)")
    if last["collective_deg"] != second["collective_deg"] or abs(last["rpm"] - 2400.0) < 1.0:
        failures.append("the rpm trim moved the collective, or did not move the rotor speed")
print(f"disk cells {serial['disk_cells']:.0f}, disk area {serial['disk_area']:.6f} m2, trim updates {serial['trim_iterations']:.0f}")
if target is not None:
    trim_error = abs(serial["ct"] - target) / target
    print(f"trim: CT {serial['ct']:.8f} against the target {target} ({trim_error:.2e} relative)")
    if trim_error > 1e-4:
        failures.append(f"the trim missed its CT target by {trim_error:.2e} (> 1e-4)")
balance_error = abs(balance["thrust_from_balance"] - serial["thrust"]) / serial["thrust"]
print(f"momentum balance of the Code_Saturne flow: {balance['thrust_from_balance']:.3f} N "
      f"(momentum flux {balance['momentum_flux']:.3f}, pressure {balance['pressure_force']:.3f}); "
      f"vbm thrust {serial['thrust']:.3f} N ({100 * balance_error:.2f} %)")
if balance_error > 0.02:
    failures.append(f"momentum balance and rotor thrust differ by {100 * balance_error:.2f} % (> 2 %)")
per_iteration = balance["seconds_per_iteration"]
in_vbm = serial["vbm_seconds"] / len(history["serial"])
print(f"Code_Saturne {per_iteration * 1e3:.1f} ms per iteration (serial), of which the vbm source "
      f"term {in_vbm * 1e3:.3f} ms ({100 * in_vbm / per_iteration:.2f} %)")
norotor = os.path.join(resu, "norotor", "balance.csv")
if os.path.exists(norotor):
    bare = last_row("norotor", "balance.csv")["seconds_per_iteration"]
    print(f"  the same case without the rotor: {bare * 1e3:.1f} ms per iteration (a uniform flow: "
          f"its linear solves converge at once)")
builtin_error = (serial["thrust"] - builtin["thrust"]) / builtin["thrust"]
print(f"built-in solver: thrust {builtin['thrust']:.3f} N, collective {builtin['collective_deg']:.4f} deg, "
      f"inflow {builtin['loads']['inflow']:.4f} m/s; Code_Saturne {serial['thrust']:.3f} N, {serial['collective_deg']:.4f} deg, "
      f"inflow {serial['inflow']:.4f} m/s ({100 * builtin_error:+.2f} % thrust)")
# The two hosts on the same grid: with the collocated recipe (iphydr, explicit
# source) and the default coupling (the velocity read around the disk cells), the propeller's
# collective measured 0.045, 0.003 and 0.078 deg apart at 4, 8 and 12 cells per radius (0.25,
# 0.30 and 0.13 read at the cells; 2.8 and 2.4 deg without the recipe). The tolerance is the gap
# at 4 cells per radius plus twice the serial run's own wobble of the collective over its last
# 60 iterations (2.6e-3 of 14.6 deg, 0.038 deg): 0.12 deg.
agreement = float(os.environ.get("VBM_CS_AGREEMENT_DEG", "0.12"))
if target is not None and os.environ.get("VBM_CS_PLAIN") != "1":
    gap = abs(serial["collective_deg"] - builtin["collective_deg"])
    print(f"collective: Code_Saturne and the built-in solver {gap:.3f} deg apart (at most {agreement})")
    if gap > agreement:
        failures.append(f"the two hosts trim {gap:.3f} deg apart (> {agreement} deg)")
if failures:
    print("FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("OK")
