#!/usr/bin/env python3
"""Writes a Gmsh 2.2 ASCII box mesh for the Code_Saturne case: hexahedra on the rectilinear axes
of vbm's built-in solver grid, as `vbm grid CASE.json` prints them (uniform spacing
R / cells_per_radius around the rotor, growing by 1.15 per cell to the sides), with the boundary
groups "inlet" (x high, the free stream comes from +x), "outlet" (x low) and "sides".

Usage: make_mesh.py GRID.json OUT.msh    (GRID.json: the output of `vbm grid`)"""
import json
import sys

grid = json.load(open(sys.argv[1]))
h = grid["h"]
axes = grid["faces"]
nx, ny, nz = (len(a) - 1 for a in axes)


def node(i, j, k):
    return 1 + i + (nx + 1) * (j + (ny + 1) * k)


lines = ["$MeshFormat", "2.2 0 8", "$EndMeshFormat", "$PhysicalNames", "4",
         '2 1 "inlet"', '2 2 "outlet"', '2 3 "sides"', '3 4 "fluid"', "$EndPhysicalNames",
         "$Nodes", str((nx + 1) * (ny + 1) * (nz + 1))]
for k in range(nz + 1):
    for j in range(ny + 1):
        for i in range(nx + 1):
            lines.append(f"{node(i, j, k)} {axes[0][i]!r} {axes[1][j]!r} {axes[2][k]!r}")
lines.append("$EndNodes")
elements = []
for k in range(nz):
    for j in range(ny):
        for i in range(nx):
            n = [node(i, j, k), node(i + 1, j, k), node(i + 1, j + 1, k), node(i, j + 1, k),
                 node(i, j, k + 1), node(i + 1, j, k + 1), node(i + 1, j + 1, k + 1),
                 node(i, j + 1, k + 1)]
            elements.append((5, 4, n))
for k in range(nz):
    for j in range(ny):
        elements.append((3, 2, [node(0, j, k), node(0, j, k + 1), node(0, j + 1, k + 1), node(0, j + 1, k)]))
        elements.append((3, 1, [node(nx, j, k), node(nx, j + 1, k), node(nx, j + 1, k + 1), node(nx, j, k + 1)]))
for k in range(nz):
    for i in range(nx):
        elements.append((3, 3, [node(i, 0, k), node(i + 1, 0, k), node(i + 1, 0, k + 1), node(i, 0, k + 1)]))
        elements.append((3, 3, [node(i, ny, k), node(i, ny, k + 1), node(i + 1, ny, k + 1), node(i + 1, ny, k)]))
for j in range(ny):
    for i in range(nx):
        elements.append((3, 3, [node(i, j, 0), node(i, j + 1, 0), node(i + 1, j + 1, 0), node(i + 1, j, 0)]))
        elements.append((3, 3, [node(i, j, nz), node(i + 1, j, nz), node(i + 1, j + 1, nz), node(i, j + 1, nz)]))
lines += ["$Elements", str(len(elements))]
for e, (kind, group, nodes) in enumerate(elements, 1):
    lines.append(f"{e} {kind} 2 {group} {group} " + " ".join(map(str, nodes)))
lines.append("$EndElements")
open(sys.argv[2], "w").write("\n".join(lines) + "\n")
print(f"{sys.argv[2]}: {nx} x {ny} x {nz} = {nx * ny * nz} hexahedra, h = {h:g} m")
