"""vbm from Python: rotors as blade-element momentum sources for finite-volume CFD.

A host hands :class:`Model` its cells once and the velocity in them every iteration; the model
returns every rotor's momentum source, averaged over a revolution, and trims the pitch. Arrays
are NumPy arrays: points as ``(n, 3)``, per-cell values as ``(n,)``. Any real dtype and any
memory order is accepted (converted to C-ordered float64, one copy); a wrong shape or a
non-numeric dtype is an error that says what was expected. Angles are in degrees, everything
else in SI units. Long calls release the GIL; the model's thread pool is its own
(``threads=``, default: the configuration's, else every core).

:func:`run` runs a whole case (``vbm run``); :mod:`vbm.airfoil` reads and looks up airfoil
tables over arrays.
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _vbm, airfoil, errors
from .errors import (
    ConfigError,
    DivergedError,
    InputError,
    IoError,
    OrderError,
    ParseError,
    RangeError,
    SizeError,
    VbmError,
)

__version__ = _vbm.version()

PathLike = Union[str, "os.PathLike[str]"]


class VbmWarning(UserWarning):
    """A warning from vbm, e.g. a floating disk only partly covered by the cells."""


def _real(name: str, array: Any) -> np.ndarray:
    """`array` as a NumPy array of real numbers, else a TypeError naming it."""
    a = np.asarray(array)
    if a.dtype.kind not in "fiu":
        raise TypeError(
            f"{name}: dtype {a.dtype}; expected real numbers (float64; other real dtypes are converted)"
        )
    return a


def _points(name: str, array: Any, rows: Optional[int]) -> np.ndarray:
    """An (n, 3) array as flat, C-ordered float64; `rows` the n it must have (None: any)."""
    a = _real(name, array)
    if a.ndim != 2 or a.shape[1] != 3 or (rows is not None and a.shape[0] != rows):
        want = "n" if rows is None else str(rows)
        raise SizeError(
            f"{name}: shape {a.shape}; expected ({want}, 3): one row (x, y, z) per cell"
        )
    return np.ascontiguousarray(a, dtype=np.float64).reshape(-1)


def _values(name: str, array: Any, rows: Optional[int], dtype: Any = np.float64) -> np.ndarray:
    """An (n,) array as C-ordered `dtype`; `rows` the n it must have (None: any)."""
    a = _real(name, array)
    if a.ndim != 1 or (rows is not None and a.shape[0] != rows):
        want = "n" if rows is None else str(rows)
        raise SizeError(f"{name}: shape {a.shape}; expected ({want},): one value per cell")
    if dtype is np.uint64:
        if a.dtype.kind == "f" and not np.all(np.equal(np.mod(a, 1), 0)):
            raise TypeError(f"{name}: expected integer indices, got {a.dtype} with fractions")
        if a.size and a.min() < 0:
            raise InputError(f"{name}: indices must be ≥ 0, got {a.min()}")
    return np.ascontiguousarray(a, dtype=dtype)


def _three(name: str, value: Any) -> List[float]:
    a = _real(name, value)
    if a.shape != (3,):
        raise SizeError(f"{name}: shape {a.shape}; expected (3,)")
    return [float(v) for v in a]


@dataclass(frozen=True)
class RotorState:
    """A rotor after the last evaluation (SI units, angles in degrees)."""

    name: str
    #: Loads and coefficients: thrust, hub_thrust, torque, power, mx, my (transmitted),
    #: aero_mx, aero_my (aerodynamic), ct, cq, cp, cmx, cmy, h_force, y_force, force, moment,
    #: flapping, flap_moments, flap_residual, flap_accelerations, propeller, density,
    #: disk_cells, disk_area, inflow.
    loads: Dict[str, Any]
    #: Collective, cosine and sine cyclic [deg].
    pitch_deg: Tuple[float, float, float]
    #: β0, β1c, β1s [deg].
    flapping_deg: Tuple[float, float, float]
    #: β̇0, β̇1c, β̇1s [deg/s] (time-accurate runs).
    flap_rates_deg_s: Tuple[float, float, float]
    #: The hub's angular velocity [rad/s], global frame.
    hub_rates: Tuple[float, float, float]
    #: Rotor speed [rev/min] (the configured one unless the host or an rpm trim moved it).
    rpm: float = 0.0
    #: The shaft torque the drive took over the last time step [N·m] (0 without a drive).
    shaft_torque: float = 0.0
    #: Airfoil lookups and how many were clamped in α, Mach, Re.
    clamp_counts: Dict[str, int] = field(default_factory=dict)
    trim_residual: float = 0.0
    trim_iterations: int = 0
    #: idle, converging, converged, damped, limited or failed.
    trim_status: str = "idle"

    @property
    def thrust(self) -> float:
        """Thrust along the disk normal [N]."""
        return float(self.loads["thrust"])

    @property
    def torque(self) -> float:
        """Shaft torque [N·m]."""
        return float(self.loads["torque"])

    @property
    def power(self) -> float:
        """Power [W]."""
        return float(self.loads["power"])

    @property
    def ct(self) -> float:
        """Thrust coefficient T/(ρπR²(ΩR)²)."""
        return float(self.loads["ct"])

    @property
    def cq(self) -> float:
        """Torque coefficient Q/(ρπR²(ΩR)²R)."""
        return float(self.loads["cq"])

    @property
    def cmx(self) -> float:
        """Hub moment coefficient about x'."""
        return float(self.loads["cmx"])

    @property
    def cmy(self) -> float:
        """Hub moment coefficient about y'."""
        return float(self.loads["cmy"])


def _structured(names: Sequence[str], rows: np.ndarray, integers: Sequence[str]) -> np.ndarray:
    dtype = [(n, np.int64 if n in integers else np.float64) for n in names]
    out = np.empty(rows.shape[0], dtype=dtype)
    for k, n in enumerate(names):
        out[n] = rows[:, k]
    return out


class Model:
    """Rotors, the host's cells and the evaluation of their sources.

    Call order: :meth:`from_file` or :meth:`from_json` → :meth:`set_cells` once →
    :meth:`compute_sources` every iteration (in time: :meth:`advance` before it) → read
    :meth:`rotor_state`, :meth:`records`.
    """

    def __init__(self, native: "_vbm.Model") -> None:
        self._m = native
        self._warned: set = set()

    # -- creation ---------------------------------------------------------------------------

    @classmethod
    def from_file(cls, path: PathLike, threads: Optional[int] = None) -> "Model":
        """A model from a configuration file; relative airfoil paths resolve against its folder."""
        return cls(_vbm.Model.from_file(os.fspath(path), threads))

    @classmethod
    def from_json(
        cls, text: str, base_dir: PathLike = ".", threads: Optional[int] = None
    ) -> "Model":
        """A model from configuration text; relative airfoil paths resolve against `base_dir`."""
        return cls(_vbm.Model.from_json(text, os.fspath(base_dir), threads))

    @classmethod
    def from_dict(
        cls, config: Dict[str, Any], base_dir: PathLike = ".", threads: Optional[int] = None
    ) -> "Model":
        """A model from a configuration as Python objects (what the JSON file holds)."""
        return cls.from_json(json.dumps(config), base_dir, threads)

    # -- cells and poses ----------------------------------------------------------------------

    def set_cells(self, centres: Any, volumes: Any) -> None:
        """Registers the host's cells: centres (n, 3) [m], volumes (n,) [m³]; locates the disks."""
        c = _points("centres", centres, None)
        v = _values("volumes", volumes, len(c) // 3)
        self._m.set_cells(c, v)
        self._warn()

    def set_cell_boxes(self, lower: Any, upper: Any) -> None:
        """The cells' bounding boxes (n, 3) each [m], for floating disks."""
        n = self._m.cell_count()
        self._m.set_cell_boxes(_points("lower", lower, n), _points("upper", upper, n))
        self._warn()

    def set_cell_polyhedra(
        self, cell_faces: Any, face_nodes: Any, nodes: Any, vertices: Any
    ) -> None:
        """The cells as polyhedra in CSR form (cell_faces (n + 1,), face_nodes, nodes, vertices
        (v, 3) [m]), for floating disks with exact cut areas."""
        self._m.set_cell_polyhedra(
            _values("cell_faces", cell_faces, None, np.uint64),
            _values("face_nodes", face_nodes, None, np.uint64),
            _values("nodes", nodes, None, np.uint64),
            _points("vertices", vertices, None),
        )
        self._warn()

    def set_allreduce(self, sum: Optional[Callable[[np.ndarray], Any]]) -> None:
        """The parallel host's sum: ``sum(buffer)`` adds a float64 array in place across the
        ranks, e.g. ``lambda b: comm.Allreduce(MPI.IN_PLACE, b)`` with mpi4py (None: serial).
        vbm calls it for every global quantity, in the same order on every rank. Set it before
        :meth:`set_cells`. An exception it raises is raised by the call that summed."""
        self._m.set_allreduce(sum)

    def set_halo_cells(self, count: int) -> None:
        """The last `count` registered cells are this rank's halo (read, never loaded)."""
        self._m.set_halo_cells(count)

    def set_rotor_pose(
        self, index: int, centre: Any, pitch_deg: float = 0.0, bank_deg: float = 0.0
    ) -> None:
        """Moves rotor `index`: centre (3,) [m], pitch and bank [deg]; locates its cells again."""
        self._m.set_rotor_pose(index, _three("centre", centre), pitch_deg, bank_deg)
        self._warn()

    def set_rotor_cells(self, index: int, cells: Any, areas: Any) -> None:
        """Rotor `index` loads exactly these host cells with these disk areas [m²]."""
        c = _values("cells", cells, None, np.uint64)
        self._m.set_rotor_cells(index, c, _values("areas", areas, len(c)))
        self._warn()

    # -- controls -----------------------------------------------------------------------------

    def set_rotor_pitch(
        self,
        index: int,
        collective_deg: float,
        cyclic_cos_deg: float = 0.0,
        cyclic_sin_deg: float = 0.0,
    ) -> None:
        """Sets rotor `index`'s blade pitch [deg]; a trimming rotor goes on from it."""
        self._m.set_rotor_pitch(index, collective_deg, cyclic_cos_deg, cyclic_sin_deg)

    def set_rotor_speed(self, index: int, rpm: float) -> None:
        """Sets rotor `index`'s speed [rev/min] (> 0); an rpm trim goes on from it."""
        self._m.set_rotor_speed(index, rpm)

    def set_rotor_drive_torque(self, index: int, torque: float) -> None:
        """Sets the shaft torque [N·m] (positive: taken from the rotor) of rotor `index`'s
        drive whose torque the host sets ("drive": {"torque": "host"}), from the next step."""
        self._m.set_rotor_drive_torque(index, torque)

    def update_rotor(self, index: int, update: Union[str, Dict[str, Any]]) -> None:
        """Changes rotor `index` from its run-time keys (rpm, pitch, flapping, advance_speed,
        trim), as a dict or JSON text; checked as the configuration is, and atomic."""
        text = update if isinstance(update, str) else json.dumps(update)
        self._m.update_rotor(index, text)

    def set_rotor_flapping(
        self, index: int, coning_deg: float, cos_deg: float = 0.0, sin_deg: float = 0.0
    ) -> None:
        """Sets rotor `index`'s flapping β0, β1c, β1s [deg] (|β| ≤ 30°)."""
        self._m.set_rotor_flapping(index, coning_deg, cos_deg, sin_deg)

    def set_rotor_advance_speed(self, index: int, speed: Optional[float]) -> None:
        """Rotor `index`'s flight speed along its axis [m/s] for J and η (None: the config's)."""
        self._m.set_rotor_advance_speed(index, speed)

    def set_rotor_rates(self, index: int, omega: Any) -> None:
        """Rotor `index`'s hub angular velocity (body rates) (3,) [rad/s], global frame."""
        self._m.set_rotor_rates(index, _three("omega", omega))

    def set_rotor_acceleration(self, index: int, acceleration: Any) -> None:
        """Rotor `index`'s hub linear acceleration (3,) [m/s²], global frame: the blades feel the
        apparent gravity ``fluid.gravity`` − acceleration (a load factor n in a pull-up is
        (n − 1) g upward)."""
        self._m.set_rotor_acceleration(index, _three("acceleration", acceleration))

    # -- time ---------------------------------------------------------------------------------

    def advance(self, dt: float) -> None:
        """Time moves on by `dt` [s] before the next compute_sources (flap equations in time)."""
        self._m.advance(dt)

    @property
    def time(self) -> float:
        """Time advanced so far [s] (0 for a steady model)."""
        return self._m.time()

    # -- checkpoint and restart -----------------------------------------------------------------

    def save_state(self) -> str:
        """Every rotor's run-time state and the clock as versioned JSON text (pitch, flapping
        and rates, body rates, trim controller, pose, time), for the host's checkpoint. The
        cells are not in it: a restarted host registers them again."""
        return self._m.save_state()

    def restore_state(self, state: str) -> None:
        """Puts back a state from ``save_state`` on a model of the same configuration (after
        ``set_cells``): the next ``compute_sources`` equals the saving run's, bit for bit. A
        state of other rotors raises InputError naming what differs, and changes nothing."""
        self._m.restore_state(state)

    # -- sources ------------------------------------------------------------------------------

    def compute_sources(
        self, velocity: Any, density: Any = None, implicit: bool = False
    ) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]:
        """Every rotor at the host's velocity (n, 3) [m/s] and density (n,) [kg/m³] (None:
        the configuration's). Returns the momentum source per unit volume (n, 3) [N/m³] and,
        with `implicit`, also ∂(S·n)/∂(u·n) (n,) [kg/(m³·s)]."""
        n = self._m.cell_count()
        return self._sources(self._m.compute_sources, n, velocity, density, implicit)

    def disk_cells(self) -> np.ndarray:
        """The host cells in any disk, ascending (uint64): the entries of the sparse arrays."""
        return self._m.disk_cells()

    def compute_sources_sparse(
        self, velocity: Any, density: Any = None, implicit: bool = False
    ) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]:
        """As :meth:`compute_sources` for the disk cells only, entry i being host cell
        ``disk_cells()[i]``: velocity (m, 3), density (m,); the same values bit for bit."""
        m = self._m.disk_cell_count()
        return self._sources(self._m.compute_sources_sparse, m, velocity, density, implicit)

    def _sources(self, call: Any, n: int, velocity: Any, density: Any, implicit: bool) -> Any:
        # Before set_cells vbm itself says what is missing (an OrderError).
        rows = n if self._m.cell_count() > 0 else None
        u = _points("velocity", velocity, rows)
        d = None if density is None else _values("density", density, rows)
        source, coefficients = call(u, d, bool(implicit))
        source = source.reshape(-1, 3)
        return (source, coefficients) if implicit else source

    # -- results ------------------------------------------------------------------------------

    @property
    def rotor_count(self) -> int:
        """Number of rotors."""
        return len(self._m.rotor_names())

    @property
    def rotor_names(self) -> List[str]:
        """The rotors' names, in order."""
        return self._m.rotor_names()

    @property
    def cell_count(self) -> int:
        """Cells registered (0 before set_cells)."""
        return self._m.cell_count()

    def rotor_state(self, index: int) -> RotorState:
        """Rotor `index` after the last evaluation."""
        s = json.loads(self._m.rotor_state(index))
        return RotorState(
            name=s["name"],
            loads=s["loads"],
            pitch_deg=tuple(s["pitch_deg"]),
            flapping_deg=tuple(s["flapping_deg"]),
            flap_rates_deg_s=tuple(s["flap_rates_deg_s"]),
            hub_rates=tuple(s["hub_rates"]),
            rpm=s["rpm"],
            shaft_torque=s["shaft_torque"],
            clamp_counts=s["clamp_counts"],
            trim_residual=s["trim_residual"],
            trim_iterations=s["trim_iterations"],
            trim_status=s["trim_status"],
        )

    def records(self, index: int) -> np.ndarray:
        """Rotor `index`'s blade-element state per disk cell, a structured array with the
        columns of ``disk_loading.csv`` in its order and units: r [m], psi_deg, alpha_deg,
        phi_deg [deg], mach, reynolds, cl, cd, loss_factor, dt, dq [N/m per blade], area [m²],
        pitch_deg [deg]; then cell (the host cell) and share [m] (N_b·ΔS/(2πr))."""
        names, rows = self._m.records(index)
        return _structured(names, rows, ("cell",))

    def trim_history(self, index: int) -> np.ndarray:
        """Rotor `index`'s trim updates, a structured array (iteration, angles after the
        update [deg], coefficients before it, residuals)."""
        names, rows = self._m.trim_history(index)
        return _structured(names, rows, ("iteration",))

    def cell_forces(self, index: int) -> np.ndarray:
        """The force on the blades [N] of each of rotor `index`'s disk cells, (m, 3)."""
        return self._m.cell_forces(index)

    def line_elements(self, index: int) -> Tuple[np.ndarray, np.ndarray]:
        """Actuator line `index`'s elements in the last evaluation: where their forces act
        [m], (n, 3), in the order of `records`; and each blade's root thrust [N], flap and lag
        moments [N·m], (blades, 3). Raises for a disk."""
        return self._m.line_elements(index)

    @property
    def warnings(self) -> List[str]:
        """The disks' current warnings (partial coverage), at most one per rotor."""
        return self._m.warnings()

    def write_disk_loading_csv(self, path: PathLike) -> None:
        """Writes every rotor's disk loading as CSV (the columns of `vbm run`)."""
        self._m.write_disk_loading_csv(os.fspath(path))

    def _warn(self) -> None:
        for message in self._m.warnings():
            if message not in self._warned:
                self._warned.add(message)
                warnings.warn(message, VbmWarning, stacklevel=3)


def run(
    case: Union[PathLike, Dict[str, Any]],
    output: Optional[PathLike] = None,
    base_dir: Optional[PathLike] = None,
    progress: bool = False,
) -> Tuple[Dict[str, Any], Path]:
    """Runs a case as ``vbm run`` does: a case file, or a case as Python objects (relative
    paths then resolve against `base_dir`, default the current folder). Writes into `output`
    (default: the case's ``output.dir``). Returns the summary (what ``summary.json`` holds) and
    the output folder."""
    out = None if output is None else os.fspath(output)
    if isinstance(case, dict):
        base = os.fspath(base_dir) if base_dir is not None else os.getcwd()
        text, folder = _vbm.run_case(None, json.dumps(case), base, out, progress)
    else:
        text, folder = _vbm.run_case(os.fspath(case), None, os.getcwd(), out, progress)
    return json.loads(text), Path(folder)


__all__ = [
    "Model",
    "RotorState",
    "VbmWarning",
    "run",
    "airfoil",
    "errors",
    "VbmError",
    "ConfigError",
    "ParseError",
    "IoError",
    "InputError",
    "SizeError",
    "OrderError",
    "RangeError",
    "DivergedError",
]
