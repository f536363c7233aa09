"""Airfoil tables (vbm's JSON, C81, XFOIL polars, Fluent and OpenFOAM tables) and their
lookups over arrays: one call, no Python loop per point."""

from __future__ import annotations

import os
from typing import Any, NamedTuple, Union

import numpy as np

from . import _vbm


class Coefficients(NamedTuple):
    """Section coefficients, each an array of the broadcast shape of the inputs."""

    cl: np.ndarray
    cd: np.ndarray
    #: NaN where the table has no moment coefficient.
    cm: np.ndarray


class Airfoil:
    """An airfoil table as vbm interpolates it (α, Mach, Re; post-stall where the table says)."""

    def __init__(self, native: "_vbm.Airfoil") -> None:
        self._a = native

    @property
    def name(self) -> str:
        """The table's name."""
        return self._a.name()

    @property
    def min_cd(self) -> float:
        """The smallest tabulated drag coefficient (vbm's floor on Cd)."""
        return self._a.min_cd()

    def lookup(self, alpha_deg: Any, reynolds: Any, mach: Any = 0.0) -> Coefficients:
        """Cl, Cd and Cm at angles of attack [deg], Reynolds and Mach numbers, which broadcast
        against each other as NumPy arrays do; inputs outside the table are clamped."""
        arrays = np.broadcast_arrays(
            *(np.asarray(v, dtype=np.float64) for v in (alpha_deg, reynolds, mach))
        )
        shape = arrays[0].shape
        flat = [np.ascontiguousarray(a).reshape(-1) for a in arrays]
        cl, cd, cm = self._a.lookup(*flat)
        return Coefficients(cl.reshape(shape), cd.reshape(shape), cm.reshape(shape))


def load(path: Union[str, "os.PathLike[str]"]) -> Airfoil:
    """Reads an airfoil table; the format is detected from the text. A malformed file raises
    :class:`vbm.errors.ParseError` naming the file and the line."""
    return Airfoil(_vbm.Airfoil.load(os.fspath(path)))


__all__ = ["Airfoil", "Coefficients", "load"]
