"""Shared pieces of the Python package's tests: the repository, the solver dummy's cells."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
HOST_ROTOR = ROOT / "examples" / "host_rotor.json"


def host_cells():
    """The 48 × 48 × 4 cells of the C, C++, Fortran and Rust solver dummies, in their order
    (x fastest), and the velocity they hand vbm (2 m/s down)."""
    h, (nx, ny, nz) = 0.05, (48, 48, 4)
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    centres = np.stack(
        [-1.2 + (i + 0.5) * h, -1.2 + (j + 0.5) * h, -0.1 + (k + 0.5) * h], axis=-1
    ).reshape(-1, 3)
    volumes = np.full(len(centres), h**3)
    velocity = np.zeros_like(centres)
    velocity[:, 2] = -2.0
    return centres, volumes, velocity


def host_boxes():
    """The cells' bounding boxes from the grid's nodes (neighbours share their faces exactly)."""
    h, (nx, ny, nz) = 0.05, (48, 48, 4)
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    lower = np.stack([-1.2 + i * h, -1.2 + j * h, -0.1 + k * h], axis=-1).reshape(-1, 3)
    upper = np.stack([-1.2 + (i + 1) * h, -1.2 + (j + 1) * h, -0.1 + (k + 1) * h], axis=-1).reshape(-1, 3)
    return lower, upper


@pytest.fixture(scope="session")
def cargo_release():
    """Builds the C library and the Rust solver dummy with cargo (skips without cargo)."""
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("cargo is not on PATH: the C and Rust comparisons need the repository's build")
    subprocess.run(
        [cargo, "build", "--release", "--lib", "--example", "host", "-p", "vbm"],
        cwd=ROOT,
        check=True,
    )
    return ROOT / "target" / "release"
