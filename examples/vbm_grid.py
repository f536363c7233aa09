"""The axes of vbm's built-in solver grid (`Axis::stretched` and the core box of
`Coupled::new`, src/flow/) in Python, for scripts that write the same grid for another solver
(examples/code_saturne/make_mesh.py, benches/openfoam/propeller_case.py). Rotors with their
normal along x only."""
import math


def stretched(lo, hi, core_lo, core_hi, h, growth):
    """The face coordinates of `Axis::stretched`: spacing h over the core, growing by `growth`
    per cell to lo and hi (a last cell within 0.3 steps of the end is merged)."""
    cells = math.ceil((core_hi - core_lo) / h)
    start = 0.5 * (core_lo + core_hi) - 0.5 * cells * h
    faces = [start + i * h for i in range(cells + 1)]
    left, step, x = [], h, faces[0]
    while x > lo:
        step *= growth
        x = max(x - step, lo)
        if x - lo < 0.3 * step:
            x = lo
        left.append(x)
    step, x = h, faces[-1]
    while x < hi:
        step *= growth
        x = min(x + step, hi)
        if hi - x < 0.3 * step:
            x = hi
        faces.append(x)
    return list(reversed(left)) + faces


def axes(case, cells_per_radius):
    """The x, y, z face coordinates for the first rotor of `case` (normal along x, centre at
    the origin): the core is ±2h in x and ±(R + 2h) in y and z."""
    radius = case["rotors"][0]["tip_radius"]
    grid = case["flow"]["grid"]
    h = radius / cells_per_radius
    growth = grid.get("growth", 1.15)
    extent = grid["extent_radii"]
    core = [2 * h, radius + 2 * h, radius + 2 * h]
    return [
        stretched(extent[a][0] * radius, extent[a][1] * radius, -core[a], core[a], h, growth)
        for a in range(3)
    ]
