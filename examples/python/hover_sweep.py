"""A collective sweep of the Caradonna–Tung hover rotor on BEMT inflow and on vbm's built-in
flow solver: CT against θ0 and the figure of merit against CT, with the 1981 measurements'
trimmed point for reference (CT = 0.0046 at 8°).

    pip install ./python matplotlib
    python examples/python/hover_sweep.py                 # BEMT and the solver (about 4 min)
    python examples/python/hover_sweep.py --quick         # BEMT, and the solver on a coarse grid

Writes out/python/hover_sweep.png and hover_sweep.csv.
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


def sweep(case_file: str, collectives, out: Path, edit=None):
    """CT and CP of the case's rotor held at each collective (trim off)."""
    base = json.loads((EXAMPLES / case_file).read_text())
    rows = []
    for theta in collectives:
        case = copy.deepcopy(base)
        rotor = case["rotors"][0]
        rotor["pitch"]["collective_deg"] = float(theta)
        rotor["trim"] = {"mode": "none"}
        if edit:
            edit(case)
        summary, _ = vbm.run(case, output=out / f"{Path(case_file).stem}_{theta:g}", base_dir=EXAMPLES)
        r = summary["rotors"][0]
        rows.append((theta, r["ct"], r["cp"]))
    return np.array(rows)


def figure_of_merit(ct, cp):
    """FM = CT^(3/2) / (√2 CP): the ideal induced power over the power."""
    return np.where(cp > 0, np.abs(ct) ** 1.5 / (np.sqrt(2.0) * cp), np.nan)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse solver grid, fewer points")
    parser.add_argument("--out", default=str(EXAMPLES.parent / "out" / "python"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    bemt = sweep("hover_bemt.json", np.arange(2.0, 12.1, 1.0), out)
    cells = 4 if args.quick else 8

    def coarse(case):
        case["flow"]["grid"]["cells_per_radius"] = cells
        case["flow"]["max_iterations"] = 300 if args.quick else 1500

    solver = sweep("hover.json", [4.0, 8.0] if args.quick else [4.0, 6.0, 8.0, 10.0, 12.0], out, coarse)

    with open(out / "hover_sweep.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["model", "collective_deg", "ct", "cp", "figure_of_merit"])
        for name, rows in (("bemt", bemt), (f"solver_{cells}_cells_per_R", solver)):
            for theta, ct, cp in rows:
                w.writerow([name, theta, ct, cp, float(figure_of_merit(ct, cp))])

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
    left.plot(bemt[:, 0], bemt[:, 1], "o-", label="BEMT (tip loss)")
    left.plot(solver[:, 0], solver[:, 1], "s--", label=f"built-in solver, {cells} cells/R")
    left.plot([8.0], [0.0046], "k*", markersize=10, label="Caradonna–Tung 1981, 8°")
    left.set(xlabel="collective θ0 [deg]", ylabel="CT", title="Thrust")
    right.plot(bemt[:, 1], figure_of_merit(bemt[:, 1], bemt[:, 2]), "o-", label="BEMT")
    right.plot(solver[:, 1], figure_of_merit(solver[:, 1], solver[:, 2]), "s--", label="built-in solver")
    right.set(xlabel="CT", ylabel="figure of merit", title="Figure of merit")
    for ax in (left, right):
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "hover_sweep.png", dpi=120)
    print(f"wrote {out / 'hover_sweep.png'} and {out / 'hover_sweep.csv'}")


if __name__ == "__main__":
    main()
