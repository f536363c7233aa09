"""The Model API from Python: the same bits as the C and Rust APIs, arrays of every shape and
order, errors as exceptions with vbm's message, warnings, records, time and memory."""

from __future__ import annotations

import ctypes
import json
import subprocess
import warnings

import numpy as np
import pytest

import vbm
from conftest import HOST_ROTOR, ROOT, host_boxes, host_cells


def dummy_run(model: vbm.Model):
    """What the solver dummies do: 10 steady calls, then 20 steps of 2 ms at a pitch rate."""
    centres, volumes, velocity = host_cells()
    model.set_cells(centres, volumes)
    for _ in range(10):
        model.compute_sources(velocity)
    steady = model.rotor_state(0)
    model.set_rotor_rates(0, [0.0, 0.5, 0.0])
    for _ in range(20):
        model.advance(0.002)
        source = model.compute_sources(velocity)
    return steady, model.rotor_state(0), source


# The leading fields of vbm_rotor_state (all 8 bytes): thrust, torque, power, mx, my, ct, …,
# collective_deg at 10. The struct only grows; vbm_model_rotor_state_sized fills what fits.
STATE_FIELDS = {"thrust": 0, "ct": 5, "collective_deg": 10}


def test_results_equal_the_c_api_and_the_rust_api_bit_for_bit(cargo_release):
    steady, timed, source = dummy_run(vbm.Model.from_file(HOST_ROTOR))

    # The C API through ctypes, the same calls as examples/c/host.c.
    lib = ctypes.CDLL(str(cargo_release / "libvbm.so"))
    dp = ctypes.POINTER(ctypes.c_double)
    handle = ctypes.c_void_p()
    assert lib.vbm_model_create_from_file(str(HOST_ROTOR).encode(), ctypes.byref(handle)) == 0
    centres, volumes, velocity = host_cells()
    n = len(volumes)
    ptr = lambda a: a.ctypes.data_as(dp)  # noqa: E731
    c_source = np.zeros((n, 3))
    assert lib.vbm_model_set_cells(handle, ctypes.c_size_t(n), ptr(centres), ptr(volumes)) == 0
    for _ in range(10):
        assert lib.vbm_model_compute_sources(handle, ctypes.c_size_t(n), ptr(velocity), None, ptr(c_source), None) == 0
    rates = np.array([0.0, 0.5, 0.0])
    assert lib.vbm_model_set_rotor_rates(handle, ctypes.c_size_t(0), ptr(rates)) == 0
    for _ in range(20):
        assert lib.vbm_model_advance(handle, ctypes.c_double(0.002)) == 0
        assert lib.vbm_model_compute_sources(handle, ctypes.c_size_t(n), ptr(velocity), None, ptr(c_source), None) == 0
    state = (ctypes.c_double * 64)()
    assert lib.vbm_model_rotor_state_sized(handle, ctypes.c_size_t(0), state, ctypes.c_size_t(ctypes.sizeof(state))) == 0
    lib.vbm_model_destroy(handle)
    assert np.array_equal(source, c_source)
    assert state[STATE_FIELDS["thrust"]] == timed.thrust and state[STATE_FIELDS["ct"]] == timed.ct
    assert state[STATE_FIELDS["collective_deg"]] == timed.pitch_deg[0]

    # The Rust API: examples/rust/host.rs writes its last sources.
    out = cargo_release / "python_rust_sources.bin"
    printed = subprocess.run(
        [str(cargo_release / "examples" / "host"), str(HOST_ROTOR), str(out)],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    rust = np.fromfile(out, dtype="<f8").reshape(-1, 3)
    assert np.array_equal(source, rust)
    values = dict(line.split() for line in printed.splitlines())
    assert float(values["thrust"]) == steady.thrust
    assert float(values["time_beta1c"]) == timed.flapping_deg[1]


def test_arrays_of_other_orders_and_real_dtypes_are_converted_and_give_the_same_bits():
    model = vbm.Model.from_file(HOST_ROTOR)
    centres, volumes, velocity = host_cells()
    model.set_cells(np.asfortranarray(centres), volumes)
    reference = model.compute_sources(velocity)
    for variant in (
        np.asfortranarray(velocity),
        velocity.astype(np.float32),  # exactly representable: 0 and -2
        velocity.astype(np.int64),
        np.repeat(velocity, 2, axis=0)[::2],  # a strided view
        velocity.tolist(),
    ):
        model = vbm.Model.from_file(HOST_ROTOR)
        model.set_cells(centres, volumes)
        assert np.array_equal(model.compute_sources(variant), reference)


def test_wrong_shapes_and_dtypes_are_errors_that_say_what_was_expected():
    model = vbm.Model.from_file(HOST_ROTOR)
    centres, volumes, velocity = host_cells()
    with pytest.raises(vbm.SizeError, match=r"centres: shape \(27648,\); expected \(n, 3\)"):
        model.set_cells(centres.reshape(-1), volumes)
    with pytest.raises(vbm.SizeError, match=r"volumes: shape \(9215,\); expected \(9216,\)"):
        model.set_cells(centres, volumes[1:])
    model.set_cells(centres, volumes)
    with pytest.raises(vbm.SizeError, match=r"velocity: shape \(9216, 2\); expected \(9216, 3\)"):
        model.compute_sources(velocity[:, :2])
    with pytest.raises(TypeError, match="velocity: dtype <U1; expected real numbers"):
        model.compute_sources(np.full(velocity.shape, "a"))
    with pytest.raises(TypeError, match="dtype complex128"):
        model.compute_sources(velocity.astype(complex))
    with pytest.raises(vbm.SizeError, match=r"density: shape \(3,\)"):
        model.compute_sources(velocity, density=[1.0, 1.0, 1.0])


def test_vbm_errors_are_exceptions_with_the_key_the_line_the_file_or_the_cell(tmp_path):
    # Configuration: every problem with its key and line.
    text = json.dumps({"rotors": [], "rotorz": 1})
    with pytest.raises(vbm.ConfigError, match="unknown field `rotorz`"):
        vbm.Model.from_json(text)
    # An airfoil file that is not there: the key and the path (an I/O error, as in C).
    config = json.loads(HOST_ROTOR.read_text())
    config["rotors"][0]["airfoils"]["naca0012"] = "no/such/file.json"
    with pytest.raises(vbm.IoError, match=r"rotors\[0\].airfoils.naca0012.*no/such/file.json"):
        vbm.Model.from_dict(config, base_dir=HOST_ROTOR.parent)
    # A malformed airfoil table: the file and the line.
    bad = tmp_path / "bad.dat"
    bad.write_text("Bad polar\n  0.0  0.1\n  1.0  x\n")
    with pytest.raises(vbm.ParseError, match=r"bad.dat:\d+"):
        vbm.airfoil.load(bad)
    # Order, range, input: the call, the rotor, the cell.
    model = vbm.Model.from_file(HOST_ROTOR)
    centres, volumes, velocity = host_cells()
    with pytest.raises(vbm.OrderError, match="before set_cells"):
        model.compute_sources(velocity)
    model.set_cells(centres, volumes)
    with pytest.raises(vbm.RangeError, match="rotor 3 does not exist"):
        model.rotor_state(3)
    cell = int(model.disk_cells()[5])
    velocity[cell, 1] = np.nan
    with pytest.raises(vbm.InputError, match=f"cell {cell}"):
        model.compute_sources(velocity)
    for dt in (0.0, -1.0, float("nan")):
        with pytest.raises(vbm.InputError, match="positive number of seconds"):
            model.advance(dt)
    with pytest.raises(vbm.InputError, match="must be finite"):
        model.set_rotor_rates(0, [0.0, float("inf"), 0.0])
    assert model.time == 0.0
    # Errors are also the Python exceptions they resemble.
    assert issubclass(vbm.InputError, ValueError) and issubclass(vbm.RangeError, IndexError)


def test_records_sum_to_the_rotor_thrust_and_the_sparse_path_gives_the_same_bits():
    centres, volumes, velocity = host_cells()
    dense_model, sparse_model = (vbm.Model.from_file(HOST_ROTOR) for _ in range(2))
    dense_model.set_cells(centres, volumes)
    sparse_model.set_cells(centres, volumes)
    dense, implicit = dense_model.compute_sources(velocity, implicit=True)
    cells = sparse_model.disk_cells()
    sparse, sparse_implicit = sparse_model.compute_sources_sparse(velocity[cells], implicit=True)
    assert np.array_equal(sparse, dense[cells]) and np.array_equal(sparse_implicit, implicit[cells])
    assert not dense[np.setdiff1d(np.arange(len(volumes)), cells)].any()
    model = dense_model
    state = model.rotor_state(0)
    records = model.records(0)
    # The columns of disk_loading.csv, in its order and units, then the cell and its share.
    assert records.dtype.names[:3] == ("r", "psi_deg", "alpha_deg")
    assert records.dtype.names[-2:] == ("cell", "share")
    # dT' (along the flapped blade normal) × the cell's share, summed over the cells: the
    # thrust, to the coning's cos β (β0 = 1.4°: 3e-4) and its radial tilt of the normal.
    cos_beta = np.cos(np.radians(state.flapping_deg[0]))
    thrust = float(np.sum(records["dt"] * records["share"])) * cos_beta
    assert abs(thrust - state.thrust) < 1e-9 * state.thrust, (thrust, state.thrust)
    forces = model.cell_forces(0)
    assert forces.shape == (len(records), 3)
    # The fluid receives minus the force on the blades: Σ S V = −Σ F.
    assert np.allclose((dense * volumes[:, None]).sum(axis=0), -forces.sum(axis=0), rtol=1e-12, atol=1e-9)
    for _ in range(3):  # the thrust trim updates every second call
        model.compute_sources(velocity)
    history = model.trim_history(0)
    assert list(history["iteration"]) == [1, 2]
    assert history["collective_deg"][-1] == model.rotor_state(0).pitch_deg[0]


def test_a_disk_its_cells_cover_only_in_part_warns():
    model = vbm.Model.from_file(HOST_ROTOR)
    centres, volumes, _ = host_cells()
    half = centres[:, 0] > 0.0  # the mesh holds half the disk
    with pytest.warns(vbm.VbmWarning, match=r"stand for 50.2% of the annulus area"):
        model.set_cells(centres[half], volumes[half])
    assert len(model.warnings) == 1
    # A floating disk on the half mesh's boxes: half of it lies outside.
    config = json.loads(HOST_ROTOR.read_text())
    config["rotors"][0]["mode"] = "floating"
    floating = vbm.Model.from_dict(config, base_dir=HOST_ROTOR.parent)
    floating.set_cells(centres[half], volumes[half])
    lower, upper = host_boxes()
    with pytest.warns(vbm.VbmWarning, match=r"50.*% of the disk area lies outside the mesh"):
        floating.set_cell_boxes(lower[half], upper[half])
    # Boxes as centre ± h/2 overlap by round-off where the disk lies on a face plane (z = 0):
    # both layers take it, and vbm says so.
    whole = vbm.Model.from_dict(config, base_dir=HOST_ROTOR.parent)
    whole.set_cells(centres, volumes)
    with pytest.warns(vbm.VbmWarning, match=r"the cells overlap at the disk"):
        whole.set_cell_boxes(centres - 0.025, centres + 0.025)


def test_memory_stays_flat_over_ten_thousand_calls():
    model = vbm.Model.from_file(HOST_ROTOR, threads=1)
    centres, volumes, velocity = host_cells()
    keep = np.abs(centres[:, 2]) < 0.05  # the two layers at the disk: fast calls
    model.set_cells(centres[keep], volumes[keep])
    u = velocity[keep]

    def resident_kib():
        with open("/proc/self/status") as f:
            return next(int(l.split()[1]) for l in f if l.startswith("VmRSS:"))

    for _ in range(200):
        model.compute_sources(u, implicit=True)
        model.rotor_state(0)
    before = resident_kib()
    for _ in range(10_000):
        model.compute_sources(u, implicit=True)
        model.rotor_state(0)
    grown = resident_kib() - before
    assert grown < 2048, f"resident memory grew by {grown} KiB over 10 000 calls"


def test_a_python_reduction_sums_every_global_quantity_and_its_exception_is_raised():
    centres, volumes, velocity = host_cells()
    serial = vbm.Model.from_file(HOST_ROTOR)
    serial.set_cells(centres, volumes)
    serial.compute_sources(velocity)
    # Two identical "ranks": every global sum doubles, so the loads do.
    calls = []

    def two_ranks(buffer):
        calls.append(len(buffer))
        buffer *= 2.0

    model = vbm.Model.from_file(HOST_ROTOR)
    model.set_allreduce(two_ranks)
    with pytest.warns(vbm.VbmWarning):  # the doubled cells stand for 200 % of the annulus
        model.set_cells(centres, volumes)
    model.compute_sources(velocity)
    assert calls and model.rotor_state(0).thrust == 2.0 * serial.rotor_state(0).thrust

    def broken(buffer):
        raise RuntimeError("the communicator is gone")

    model.set_allreduce(broken)
    before = model.save_state()
    with pytest.raises(RuntimeError, match="the communicator is gone"):
        model.compute_sources(velocity)
    assert model.save_state() == before, "the failed call changed the model"
    model.set_allreduce(None)
    model.compute_sources(velocity)


def test_a_saved_state_restarts_a_new_model_bit_for_bit_and_another_rotor_is_refused():
    centres, volumes, velocity = host_cells()
    through = vbm.Model.from_file(HOST_ROTOR)
    through.set_cells(centres, volumes)
    first = vbm.Model.from_file(HOST_ROTOR)
    first.set_cells(centres, volumes)
    for _ in range(5):
        through.compute_sources(velocity)
        first.compute_sources(velocity)
    state = first.save_state()
    assert json.loads(state)["format"] == "vbm-state"
    second = vbm.Model.from_file(HOST_ROTOR)
    second.set_cells(centres, volumes)
    second.restore_state(state)
    for _ in range(5):
        a = through.compute_sources(velocity)
        b = second.compute_sources(velocity)
        assert np.array_equal(a, b)
    assert through.rotor_state(0) == second.rotor_state(0)
    config = json.loads(open(HOST_ROTOR).read())
    config["rotors"][0]["blades"] = 4
    other = vbm.Model.from_dict(config, base_dir=ROOT / "examples")
    other.set_cells(centres, volumes)
    with pytest.raises(vbm.InputError, match="the number of blades is 3 in the state but 4 in this model"):
        other.restore_state(state)


def lattice_polyhedra(n=(48, 48, 4), h=0.05, lo=(-1.2, -1.2, -0.1)):
    """The host cells as hexahedra in CSR form: cell_faces, face_nodes, nodes, vertices."""
    nx, ny, nz = n
    vi, vj, vk = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), np.arange(nz + 1), indexing="ij")
    vertices = np.zeros(((nx + 1) * (ny + 1) * (nz + 1), 3))
    index = lambda i, j, k: i + (nx + 1) * (j + (ny + 1) * k)  # noqa: E731
    vertices[index(vi, vj, vk).ravel()] = np.stack(
        [lo[0] + vi * h, lo[1] + vj * h, lo[2] + vk * h], axis=-1
    ).reshape(-1, 3)
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    c = lambda di, dj, dk: index(i + di, j + dj, k + dk)  # noqa: E731
    faces = [
        (c(0, 0, 0), c(0, 1, 0), c(0, 1, 1), c(0, 0, 1)),
        (c(1, 0, 0), c(1, 0, 1), c(1, 1, 1), c(1, 1, 0)),
        (c(0, 0, 0), c(0, 0, 1), c(1, 0, 1), c(1, 0, 0)),
        (c(0, 1, 0), c(1, 1, 0), c(1, 1, 1), c(0, 1, 1)),
        (c(0, 0, 0), c(1, 0, 0), c(1, 1, 0), c(0, 1, 0)),
        (c(0, 0, 1), c(0, 1, 1), c(1, 1, 1), c(1, 0, 1)),
    ]
    nodes = np.stack([np.stack(f, axis=-1) for f in faces], axis=1).reshape(-1)
    cells = len(i)
    cell_faces = np.arange(cells + 1) * 6
    face_nodes = np.arange(6 * cells + 1) * 4
    return cell_faces, face_nodes, nodes, vertices


def test_a_floating_disk_on_polyhedra_or_boxes_covers_the_annulus_exactly():
    config = json.loads(HOST_ROTOR.read_text())
    config["rotors"][0]["mode"] = "floating"
    rotor = config["rotors"][0]
    annulus = np.pi * (rotor["tip_radius"] ** 2 - rotor["root_radius"] ** 2)
    centres, volumes, velocity = host_cells()
    areas = []
    for geometry in ("polyhedra", "boxes"):
        model = vbm.Model.from_dict(config, base_dir=HOST_ROTOR.parent)
        model.set_cells(centres, volumes)
        if geometry == "polyhedra":
            model.set_cell_polyhedra(*lattice_polyhedra())
        else:
            model.set_cell_boxes(*host_boxes())
        model.compute_sources(velocity)
        assert not model.warnings
        areas.append(model.rotor_state(0).loads["disk_area"])
    assert abs(areas[0] - annulus) < 1e-9 * annulus and abs(areas[1] - annulus) < 1e-9 * annulus, areas


def test_every_error_kind_has_its_exception_class_and_the_c_status_of_the_header():
    header = (ROOT / "include" / "vbm.h").read_text()
    kinds = vbm._vbm.error_kinds()
    assert [k[1] for k in kinds] == list(range(1, len(kinds) + 1))
    for kind, status, status_name, exception, exit_code in kinds:
        assert f"#define {status_name} {status}\n" in header, status_name
        assert issubclass(getattr(vbm.errors, exception), vbm.VbmError), (kind, exception)
        assert exit_code == 10 + status


def test_the_hub_loads_carry_the_blades_weight_and_a_load_factor():
    """host_rotor.json is hinged (Lock number 8): with gravity the hub's thrust is the thrust
    less the blades' weight, twice that at a load factor of 2, and the coning drops."""
    config = json.loads(HOST_ROTOR.read_text())
    config["fluid"] = {"gravity": [0.0, 0.0, -9.81]}
    centres, volumes, velocity = host_cells()
    states = []
    for load_factor in (1.0, 2.0):
        model = vbm.Model.from_dict(config, base_dir=HOST_ROTOR.parent)
        model.set_cells(centres, volumes)
        model.set_rotor_acceleration(0, [0.0, 0.0, (load_factor - 1.0) * 9.81])
        for _ in range(10):
            model.compute_sources(velocity)
        states.append(model.rotor_state(0))
    one, two = (s.loads["thrust"] - s.loads["hub_thrust"] for s in states)
    assert one > 0 and abs(two - 2.0 * one) < 1e-9 * one, (one, two)
    assert states[1].flapping_deg[0] < states[0].flapping_deg[0]
    with pytest.raises(vbm.InputError, match="must be finite"):
        model.set_rotor_acceleration(0, [float("nan"), 0.0, 0.0])


def test_a_python_host_steers_the_rotor_at_run_time_as_the_c_hosts_do():
    # The sequence of examples/c/host.c's run-time control, with the values it prints there
    # (checked against the Rust API in tests/c_hosts.rs): the same to the last bit.
    centres, volumes, velocity = host_cells()
    model = vbm.Model.from_file(HOST_ROTOR)
    model.set_cells(centres, volumes)
    for _ in range(10):
        model.compute_sources(velocity)
    model.set_rotor_pitch(0, 9.0)
    model.update_rotor(0, {"trim": {"target": {"ct": 0.005}, "update_frequency": 1, "tolerance": 1e-9}})
    for _ in range(12):
        model.compute_sources(velocity)
    assert abs(model.rotor_state(0).ct - 0.005) < 1e-9
    with pytest.raises(vbm.ConfigError, match="trim.target.ct"):
        model.update_rotor(0, '{"trim": {"controls": ["rpm"]}}')
    with pytest.raises(vbm.InputError, match="rev/min"):
        model.set_rotor_speed(0, -1.0)
    model.set_rotor_speed(0, 1000.0)
    assert abs(model.rotor_state(0).rpm - 1000.0) < 1e-9
    model.update_rotor(0, {"trim": {"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 250}}})
    for _ in range(12):
        model.compute_sources(velocity)
    state = model.rotor_state(0)
    assert abs(state.thrust - 250.0) < 1e-6 * 250.0
    assert abs(state.rpm - 1050.5397510805944) < 1e-9, state.rpm


def test_a_host_drives_the_rotor_speed_with_its_own_torque():
    # "drive": {"torque": "host"}: the shaft takes what the host sets; a motor torque equal to
    # what the blades absorb holds the speed, and more spins the rotor up by about ΔQ dt / J.
    centres, volumes, velocity = host_cells()
    config = json.loads(HOST_ROTOR.read_text())
    config["rotors"][0]["drive"] = {"inertia": 2.0, "torque": "host"}
    config["rotors"][0]["trim"] = {"mode": "none"}
    config["rotors"][0]["flapping"] = {"model": "prescribed"}
    for rotor in config["rotors"]:
        rotor["airfoils"] = {k: str((HOST_ROTOR.parent / v).resolve()) for k, v in rotor.get("airfoils", {}).items()}
    model = vbm.Model.from_dict(config)
    model.set_cells(centres, volumes)
    model.compute_sources(velocity)
    state = model.rotor_state(0)
    absorbed, rpm = state.torque, state.rpm
    model.set_rotor_drive_torque(0, -absorbed)
    for _ in range(5):
        model.advance(0.01)
        model.compute_sources(velocity)
    state = model.rotor_state(0)
    assert abs(state.rpm - rpm) < 1e-9 * rpm, state.rpm
    assert state.shaft_torque == -absorbed
    model.set_rotor_drive_torque(0, -2.0 * absorbed)
    model.advance(0.001)
    model.compute_sources(velocity)
    gained = (model.rotor_state(0).rpm - rpm) * 2 * np.pi / 60
    assert abs(gained / (absorbed * 0.001 / 2.0) - 1) < 0.05, gained
    with pytest.raises(vbm.InputError, match="finite"):
        model.set_rotor_drive_torque(0, float("nan"))


def test_an_actuator_line_steps_and_gives_its_elements_and_blade_loads():
    """examples/host_line.json on the solver dummy's cells: 24 steps of 1 ms as the hosts take
    them; the elements' forces, the blades' root loads and the sources add up to the loads."""
    centres, volumes, velocity = host_cells()
    model = vbm.Model.from_file(ROOT / "examples" / "host_line.json")
    model.set_cells(centres, volumes)
    with pytest.raises(vbm.errors.OrderError, match="advance"):
        model.compute_sources(velocity)
    for _ in range(24):
        model.advance(0.001)
        source = model.compute_sources(velocity)
    state = model.rotor_state(0)
    positions, blades = model.line_elements(0)
    assert positions.shape == (90, 3) and blades.shape == (3, 3)
    assert len(model.records(0)) == 90
    np.testing.assert_allclose(blades[:, 0].sum(), state.thrust, rtol=1e-12)
    np.testing.assert_allclose(model.cell_forces(0)[:, 2].sum(), state.thrust, rtol=1e-12)
    volumes = np.asarray(volumes)
    np.testing.assert_allclose(-(source[:, 2] * volumes).sum(), state.thrust, rtol=1e-10)
    # The tips turn at the rotor's radius (1 m), lifted by the 2° coning.
    tips = positions[29::30]
    np.testing.assert_allclose(np.hypot(tips[:, 0], tips[:, 1]), 1.0 - 0.8 / 60, rtol=1e-12)
    disk = vbm.Model.from_file(HOST_ROTOR)
    with pytest.raises(vbm.errors.InputError, match="is a disk"):
        disk.line_elements(0)
