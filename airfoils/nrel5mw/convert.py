#!/usr/bin/env python3
"""Writes the NREL 5-MW reference turbine's airfoil tables as vbm plain-column polars.

The tables are those distributed with FAST v7 / AeroDyn v13 for the turbine of Jonkman et al.
(2009), NREL/TP-500-38060: DOWEC data, Cl and Cd corrected for rotational stall delay and
extended to +/-180 deg (Viterna) by J. Jonkman with AirfoilPrep. The copy read here is the one in
WISDEM/CCBlade (test/5MW_AFFiles, commit 6c50787, Apache-2.0).

    python3 convert.py CCBLADE/test/5MW_AFFiles

Each AeroDyn v13 file: three comment lines, the table count, the Reynolds number in millions,
the parameters down to "Minimum CD value", then alpha [deg], Cl, Cd, Cm rows up to "EOT".
"""
import pathlib
import sys

NAMES = ["Cylinder1", "Cylinder2", "DU40_A17", "DU35_A17", "DU30_A17", "DU25_A17",
         "DU21_A17", "NACA64_A17"]


def convert(source: pathlib.Path, name: str) -> str:
    lines = source.read_text().splitlines()
    comments = lines[:2]
    reynolds = float(next(l for l in lines if "Reynolds number" in l).split()[0]) * 1e6
    start = next(i for i, l in enumerate(lines) if "Minimum CD value" in l) + 1
    rows = []
    for line in lines[start:]:
        if line.strip().startswith("EOT") or not line.strip():
            break
        alpha, cl, cd, cm = line.split()[:4]
        row = f"{float(alpha):9.2f} {float(cl):8.4f} {float(cd):8.4f} {float(cm):8.4f}"
        if rows and rows[-1] == row:
            # DU25_A17 repeats its -13 deg row; the repeat is dropped (alpha must increase).
            comments.append(f"row at alpha = {float(alpha):g} deg repeated in the source: dropped")
            continue
        rows.append(row)
    head = [f"# NREL 5-MW reference turbine airfoil {name} (Jonkman et al. 2009, NREL/TP-500-38060)",
            "# from the FAST v7 / AeroDyn v13 distribution, as copied in WISDEM/CCBlade",
            "# (test/5MW_AFFiles, commit 6c50787); written by airfoils/nrel5mw/convert.py"]
    head += ["# " + c.strip() for c in comments]
    return "\n".join(head + [f"Re = {reynolds:g}", "alpha_deg cl cd cm"] + rows) + "\n"


def main() -> None:
    folder = pathlib.Path(sys.argv[1])
    here = pathlib.Path(__file__).parent
    for name in NAMES:
        (here / f"{name}.dat").write_text(convert(folder / f"{name}.dat", name))


if __name__ == "__main__":
    main()
