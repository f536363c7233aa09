"""The propeller map of an APC 10x7 SF at 6006 rpm: CT, CP and the efficiency η against the
advance ratio J on BEMT and on vbm's built-in flow solver, with the UIUC wind-tunnel
measurements (Brandt and Selig 2011; examples/data/uiuc_apcsf_10x7.csv).

    pip install ./python matplotlib
    python examples/python/propeller_map.py            # BEMT and the solver at 8 cells/R (about 1 min)
    python examples/python/propeller_map.py --quick    # the solver at 4 cells/R, two points

Writes out/python/propeller_map.png and propeller_map.csv.
"""

from __future__ import annotations

import argparse
import copy
import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vbm  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1]


def measured():
    """The wind tunnel's (J, CT, CP, η) rows, thrust-producing ones only."""
    lines = [l for l in (EXAMPLES / "data" / "uiuc_apcsf_10x7.csv").read_text().splitlines() if not l.startswith("#")]
    rows = [(float(r["J"]), float(r["CT"]), float(r["CP"]), float(r["eta"])) for r in csv.DictReader(lines)]
    return np.array([r for r in rows if r[1] > 0.0])


def sweep(advance_ratios, edit=None, out: Path | None = None):
    """The propeller coefficients of examples/apc10x7.json at each advance ratio J."""
    base = json.loads((EXAMPLES / "apc10x7.json").read_text())
    rotor = base["rotors"][0]
    n = rotor["rpm"] / 60.0
    diameter = 2.0 * rotor["tip_radius"]
    rows = []
    for j in advance_ratios:
        case = copy.deepcopy(base)
        if edit:
            edit(case)
        case["flow"]["freestream"] = [-float(j) * n * diameter, 0.0, 0.0]
        summary, _ = vbm.run(case, output=out / f"apc10x7_J{j:.2f}", base_dir=EXAMPLES)
        p = summary["rotors"][0]["loads"]["propeller"]
        rows.append((p["advance_ratio"], p["ct"], p["cp"], p["efficiency"]))
    return np.array(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse solver grid, two points")
    parser.add_argument("--out", default=str(EXAMPLES.parent / "out" / "python"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    bemt = sweep(np.arange(0.1, 0.81, 0.05), out=out)
    cells = 4 if args.quick else 8

    def solver(case):
        # The disk resolves no tip vortices: its blade elements take Prandtl's factor.
        case["rotors"][0]["mode"] = "floating"
        case["rotors"][0]["tip_loss"] = {"model": "prandtl"}
        case["flow"] = {
            "model": "cfd",
            "grid": {"extent_radii": [[-16, 8], [-8, 8], [-8, 8]], "cells_per_radius": cells},
            "max_iterations": 300 if args.quick else 1500,
            "tolerance": 1e-5,
        }

    points = [0.3, 0.5] if args.quick else [0.2, 0.3, 0.4, 0.5, 0.6]
    cfd = sweep(points, solver, out)
    wind_tunnel = measured()

    with open(out / "propeller_map.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["model", "J", "CT", "CP", "eta"])
        for name, rows in (("bemt", bemt), (f"solver_{cells}_cells_per_R", cfd), ("uiuc_wind_tunnel", wind_tunnel)):
            for row in rows:
                w.writerow([name, *map(float, row)])

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    for ax, k, label in zip(axes, (1, 2, 3), ("CT = T/(ρn²D⁴)", "CP = P/(ρn³D⁵)", "η = J CT/CP")):
        ax.plot(bemt[:, 0], bemt[:, k], "o-", label="BEMT (swirl, tip and hub loss)")
        ax.plot(cfd[:, 0], cfd[:, k], "s--", label=f"built-in solver, {cells} cells/R")
        ax.plot(wind_tunnel[:, 0], wind_tunnel[:, k], "k^", label="UIUC wind tunnel (Brandt & Selig 2011)")
        ax.set(xlabel="advance ratio J", ylabel=label)
        ax.grid(True, alpha=0.3)
    axes[2].set_ylim(0.0, 1.0)
    axes[0].legend(fontsize=8)
    fig.suptitle("APC 10x7 SF at 6006 rpm (NACA 4412 sections from XFOIL)")
    fig.tight_layout()
    fig.savefig(out / "propeller_map.png", dpi=120)
    print(f"wrote {out / 'propeller_map.png'} and {out / 'propeller_map.csv'}")


if __name__ == "__main__":
    main()
