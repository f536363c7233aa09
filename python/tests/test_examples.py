"""examples/python run (quick mode) and write their plots and tables (needs matplotlib)."""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest

from conftest import ROOT

pytest.importorskip("matplotlib")


@pytest.mark.parametrize("script", ["hover_sweep.py", "trim_map.py", "propeller_map.py"])
def test_the_python_examples_write_their_plot_and_table(script, tmp_path):
    subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / script), "--quick", "--out", str(tmp_path)],
        check=True,
    )
    stem = script.removesuffix(".py")
    png = (tmp_path / f"{stem}.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    rows = list(csv.DictReader(open(tmp_path / f"{stem}.csv")))
    assert len(rows) >= 6
    if stem == "propeller_map":
        # BEMT against the UIUC wind tunnel (docs/validation/propeller-map.md): the efficiency
        # within 0.02 from J = 0.1 to 0.55, CT and CP within 13 % from 0.1 to 0.5 (both low:
        # the NACA 4412 stands in for APC's thinner section).
        tunnel = [r for r in rows if r["model"] == "uiuc_wind_tunnel"]
        js = [float(r["J"]) for r in tunnel]

        def measured(j, key):
            k = next(i for i in range(1, len(js)) if js[i] >= j)
            t = (j - js[k - 1]) / (js[k] - js[k - 1])
            return (1 - t) * float(tunnel[k - 1][key]) + t * float(tunnel[k][key])

        for r in (r for r in rows if r["model"] == "bemt"):
            j = float(r["J"])
            if 0.1 <= j <= 0.55:
                assert abs(float(r["eta"]) - measured(j, "eta")) < 0.02, r
            if 0.1 <= j <= 0.5:
                for key in ("CT", "CP"):
                    assert abs(float(r[key]) / measured(j, key) - 1) < 0.13, (key, r)
    elif stem == "trim_map":
        assert all(r["trim_status"] == "converged" for r in rows)
        # More thrust costs more collective at every advance ratio.
        by = {(r["ct"], r["mu"]): float(r["collective_deg"]) for r in rows}
        mus = sorted({r["mu"] for r in rows})
        assert all(by[("0.0065", mu)] > by[("0.0045", mu)] for mu in mus)
    else:
        bemt = [r for r in rows if r["model"] == "bemt"]
        ct = [float(r["ct"]) for r in bemt]
        assert ct == sorted(ct)  # CT rises with the collective
        fm = max(float(r["figure_of_merit"]) for r in bemt)
        assert 0.6 < fm < 0.8, fm
