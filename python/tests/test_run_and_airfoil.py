"""vbm.run (a case file or a dict) and vbm.airfoil (tables read, looked up over arrays)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import vbm
from conftest import ROOT

EXAMPLES = ROOT / "examples"


def test_a_case_runs_from_its_file_and_from_a_dict_with_the_same_summary(tmp_path):
    summary, folder = vbm.run(EXAMPLES / "hover_bemt.json", output=tmp_path / "file")
    assert folder == tmp_path / "file" and (folder / "summary.json").is_file()
    written = json.loads((folder / "summary.json").read_text())
    assert summary["rotors"] == written["rotors"]
    rotor = summary["rotors"][0]
    assert rotor["trim"]["status"] == "converged"
    assert abs(rotor["ct"] - 0.0046) < 1e-6  # the example trims to CT = 0.0046
    case = json.loads((EXAMPLES / "hover_bemt.json").read_text())
    from_dict, _ = vbm.run(case, output=tmp_path / "dict", base_dir=EXAMPLES)
    assert from_dict["rotors"] == summary["rotors"]


def test_a_bad_case_is_an_exception_with_the_key_and_line(tmp_path):
    case = json.loads((EXAMPLES / "hover_bemt.json").read_text())
    case["flow"]["ringz"] = 3
    with pytest.raises(vbm.ConfigError, match=r"flow.ringz.*unknown field"):
        vbm.run(case, output=tmp_path, base_dir=EXAMPLES)
    with pytest.raises(vbm.IoError, match="no_such_case.json"):
        vbm.run(tmp_path / "no_such_case.json")


def test_airfoil_lookups_broadcast_over_arrays_and_match_the_table():
    foil = vbm.airfoil.load(ROOT / "airfoils" / "naca0012.json")
    assert foil.name and 0.0 < foil.min_cd < 0.01
    alpha = np.linspace(-10.0, 10.0, 41)
    c = foil.lookup(alpha, 1e6, 0.3)
    assert c.cl.shape == alpha.shape
    # A symmetric section (XFOIL polars, symmetric to their last digits): Cl odd, Cd even in α.
    assert np.allclose(c.cl, -c.cl[::-1], atol=2e-4) and np.allclose(c.cd, c.cd[::-1], atol=2e-5)
    # The lift slope near zero: between 0.09 and 0.12 per degree (thin-airfoil 0.11).
    slope = (c.cl[22] - c.cl[18]) / (alpha[22] - alpha[18])
    assert 0.09 < slope < 0.12, slope
    # Broadcasting: (3, 1) angles by (1, 4) Reynolds numbers, each point as a scalar call.
    grid = foil.lookup(np.array([[-4.0], [0.0], [6.0]]), np.array([[2e5, 5e5, 1e6, 3e6]]))
    assert grid.cl.shape == (3, 4)
    for i, a in enumerate([-4.0, 0.0, 6.0]):
        for j, re in enumerate([2e5, 5e5, 1e6, 3e6]):
            one = foil.lookup(a, re)
            assert one.cl == grid.cl[i, j] and one.cd == grid.cd[i, j]


def test_a_malformed_airfoil_file_names_the_file_and_line(tmp_path):
    bad = tmp_path / "broken.json"
    bad.write_text('{"name": "x", "cl": [1, 2,')
    with pytest.raises(vbm.ParseError, match="broken.json"):
        vbm.airfoil.load(bad)


def test_a_long_call_releases_the_gil(tmp_path):
    """While vbm.run works, another Python thread keeps running: its counter advances at a
    good part of its free rate (holding the GIL, it would stall for the whole call)."""
    import threading
    import time

    counter, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1

    worker = threading.Thread(target=count)
    worker.start()
    try:
        start, t0 = counter[0], time.perf_counter()
        time.sleep(0.2)  # sleeping releases the GIL: the free rate
        rate = (counter[0] - start) / (time.perf_counter() - t0)
        before, t1 = counter[0], time.perf_counter()
        vbm.run(EXAMPLES / "hover_bemt.json", output=tmp_path)
        seconds = time.perf_counter() - t1
        during = counter[0] - before
    finally:
        stop.set()
        worker.join()
    assert seconds > 0.1, f"the run took only {seconds} s: too short to tell"
    assert during > 0.25 * rate * seconds, (during, rate, seconds)
