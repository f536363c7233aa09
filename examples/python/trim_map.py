"""A forward-flight trim map of the articulated rotor on Pitt–Peters inflow: the collective and
cyclic that give CT at zero flapping, and the power, over advance ratio μ and thrust
coefficient CT.

    pip install ./python matplotlib
    python examples/python/trim_map.py            # 7 × 3 trims, a few seconds

Writes out/python/trim_map.png and trim_map.csv.
"""

from __future__ import annotations

import argparse
import copy
import csv
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import vbm  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(EXAMPLES.parent / "out" / "python"))
    parser.add_argument("--quick", action="store_true", help="fewer points")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = json.loads((EXAMPLES / "pitch_rate.json").read_text())
    del base["flow"]["time"]
    rotor = base["rotors"][0]
    tip_speed = rotor["rpm"] * 2.0 * math.pi / 60.0 * rotor["tip_radius"]
    mus = np.linspace(0.05, 0.35, 4 if args.quick else 7)
    cts = [0.0045, 0.0065] if args.quick else [0.0045, 0.0055, 0.0065]
    rows = []
    for ct in cts:
        for mu in mus:
            case = copy.deepcopy(base)
            case["rotors"][0]["trim"]["target"]["ct"] = ct
            case["flow"]["freestream"] = [float(mu * tip_speed), 0.0, 0.0]
            summary, _ = vbm.run(case, output=out / f"trim_{ct:g}_{mu:.3f}", base_dir=EXAMPLES)
            r = summary["rotors"][0]
            rows.append(
                (ct, mu, r["collective_deg"], r["cyclic_cos_deg"], r["cyclic_sin_deg"], r["power"], r["trim"]["status"])
            )
    with open(out / "trim_map.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["ct", "mu", "collective_deg", "cyclic_cos_deg", "cyclic_sin_deg", "power_w", "trim_status"])
        w.writerows(rows)
    fig, axes = plt.subplots(1, 4, figsize=(16, 4))
    for ct in cts:
        sel = [r for r in rows if r[0] == ct]
        mu = [r[1] for r in sel]
        for ax, k in zip(axes, (2, 3, 4, 5)):
            ax.plot(mu, [r[k] / (1e3 if k == 5 else 1.0) for r in sel], "o-", label=f"CT = {ct}")
    titles = ("collective θ0 [deg]", "cosine cyclic θ1c [deg]", "sine cyclic θ1s [deg]", "power [kW]")
    for ax, title in zip(axes, titles):
        ax.set(xlabel="advance ratio μ", title=title)
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.suptitle("Trim to CT and zero flapping (articulated rotor, Pitt–Peters inflow)")
    fig.tight_layout()
    fig.savefig(out / "trim_map.png", dpi=120)
    failed = [r for r in rows if r[6] != "converged"]
    print(f"wrote {out / 'trim_map.png'} and {out / 'trim_map.csv'}; {len(rows) - len(failed)} of {len(rows)} trims converged")


if __name__ == "__main__":
    main()
