"""The wake of a rotor on the built-in solver: the vorticity about y in the plane y = 0 of a flow
snapshot (`flow_NNNN.vtk`, or the final `flow.vtk`), where an actuator line's tip vortices show
as a row of spots below each tip and a disk's as a continuous sheet.

    python examples/python/plot_wake.py out/hover_line/flow_0360.vtk wake.png [RADIUS_M]

Needs numpy and matplotlib; reads the legacy binary VTK the solver writes (big-endian float32
rectilinear grid, cell data).
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_rectilinear(path):
    """The node coordinates along x, y, z and the cell vectors named "velocity" of a VTK file."""
    data = open(path, "rb").read()
    at = 0

    def line():
        nonlocal at
        end = data.index(b"\n", at)
        text = data[at:end].decode()
        at = end + 1
        return text

    coordinates, velocity = {}, None
    while at < len(data):
        words = line().split()
        if not words:
            continue
        if words[0].endswith("_COORDINATES"):
            count = int(words[1])
            coordinates[words[0][0]] = np.frombuffer(data, ">f4", count, at).astype(float)
            at += 4 * count
        elif words[0] == "CELL_DATA":
            cells = int(words[1])
        elif words[0] in ("VECTORS", "SCALARS"):
            width = 3 if words[0] == "VECTORS" else 1
            if words[0] == "SCALARS":
                line()  # LOOKUP_TABLE
            values = np.frombuffer(data, ">f4", width * cells, at).astype(float)
            at += 4 * width * cells
            if words[1] == "velocity":
                velocity = values.reshape(-1, 3)
    return coordinates["X"], coordinates["Y"], coordinates["Z"], velocity


def main():
    path, out = sys.argv[1], sys.argv[2]
    radius = float(sys.argv[3]) if len(sys.argv) > 3 else 1.143
    x, y, z, velocity = read_rectilinear(path)
    nx, ny, nz = len(x) - 1, len(y) - 1, len(z) - 1
    u = velocity.reshape(nz, ny, nx, 3)
    xc, yc, zc = (x[1:] + x[:-1]) / 2, (y[1:] + y[:-1]) / 2, (z[1:] + z[:-1]) / 2
    j = int(np.argmin(np.abs(yc)))
    plane = u[:, j, :, :]
    # ω_y = ∂u/∂z − ∂w/∂x at the cell centres of the plane.
    omega = np.gradient(plane[:, :, 0], zc, axis=0) - np.gradient(plane[:, :, 2], xc, axis=1)
    keep_x = np.abs(xc) <= 2.0 * radius
    keep_z = (zc >= -3.0 * radius) & (zc <= 1.0 * radius)
    field = omega[np.ix_(keep_z, keep_x)]
    scale = np.percentile(np.abs(field), 99.5)
    fig, ax = plt.subplots(figsize=(7, 6))
    mesh = ax.pcolormesh(xc[keep_x] / radius, zc[keep_z] / radius, field, cmap="RdBu_r",
                         vmin=-scale, vmax=scale, shading="nearest")
    ax.plot([-1, 1], [0, 0], color="k", linewidth=2)
    ax.set_aspect("equal")
    ax.set_xlabel("x / R")
    ax.set_ylabel("z / R")
    ax.set_title(f"vorticity about y in the plane y = {yc[j]:.3f} m")
    fig.colorbar(mesh, ax=ax, label="ω_y [1/s]")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
