#!/usr/bin/env python3
"""Writes an OpenFOAM v1912 simpleFoam + rotorDisk case of examples/propeller.json on the grid
the built-in solver uses for it (the axes `vbm grid examples/propeller.json` prints), and with
--run times both to their residual controls and prints the time-to-solution ratios.

Usage: propeller_case.py CASE_DIR [--run]
  --run: blockMesh and topoSet, then simpleFoam on 1 process and on 2 MPI ranks, and
         `vbm run examples/propeller.json` (the built-in solver on all its threads); prints
         each wall time, iteration count and simpleFoam's time over vbm's. Needs Debian's
         `openfoam` package (simpleFoam on the PATH) and mpirun."""
import json, math, os, shutil, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
case_dir = sys.argv[1]
run = "--run" in sys.argv[2:]
prop = json.load(open(os.path.join(ROOT, "examples/propeller.json")))
rotor = prop["rotors"][0]
R = rotor["tip_radius"]
grid = json.loads(subprocess.run(
    ["cargo", "run", "--release", "--quiet", "--", "grid", "examples/propeller.json"],
    cwd=ROOT, check=True, capture_output=True, text=True).stdout)
h = grid["h"]
axes = grid["faces"]
dims = [len(a) - 1 for a in axes]

header = """FoamFile
{{
    version 2.0; format ascii; class {cls}; object {obj};
}}
"""


def write(path, cls, obj, body):
    full = os.path.join(case_dir, path)
    os.makedirs(os.path.dirname(full), exist_ok=True)
    with open(full, "w") as f:
        f.write(header.format(cls=cls, obj=obj) + body)


def grading(faces):
    """blockMesh multi-grading reproducing the face list cell by cell: one section per cell."""
    total = faces[-1] - faces[0]
    n = len(faces) - 1
    return "(" + " ".join(f"({(faces[i+1]-faces[i])/total:.10g} {1.0/n:.10g} 1)" for i in range(n)) + ")"


x, y, z = axes
verts = [(x[0], y[0], z[0]), (x[-1], y[0], z[0]), (x[-1], y[-1], z[0]), (x[0], y[-1], z[0]),
         (x[0], y[0], z[-1]), (x[-1], y[0], z[-1]), (x[-1], y[-1], z[-1]), (x[0], y[-1], z[-1])]
write("system/blockMeshDict", "dictionary", "blockMeshDict", f"""
convertToMeters 1;
vertices ( {' '.join('(%g %g %g)' % v for v in verts)} );
blocks ( hex (0 1 2 3 4 5 6 7) ({dims[0]} {dims[1]} {dims[2]})
         simpleGrading ({grading(x)} {grading(y)} {grading(z)}) );
boundary
(
    inlet  {{ type patch; faces ((1 2 6 5)); }}
    outlet {{ type patch; faces ((0 4 7 3)); }}
    sides  {{ type patch; faces ((0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7)); }}
);
""")
V = -prop["flow"]["freestream"][0]
write("0/U", "volVectorField", "U", f"""
dimensions [0 1 -1 0 0 0 0];
internalField uniform (-{V} 0 0);
boundaryField
{{
    inlet  {{ type fixedValue; value uniform (-{V} 0 0); }}
    outlet {{ type zeroGradient; }}
    sides  {{ type slip; }}
}}
""")
write("0/p", "volScalarField", "p", """
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    inlet  { type zeroGradient; }
    outlet { type fixedValue; value uniform 0; }
    sides  { type slip; }
}
""")
fluid = prop["fluid"]
tip_speed = rotor["rpm"] * math.pi / 30 * R
nu = fluid["viscosity"] / fluid["density"] + 2e-4 * tip_speed * R
write("constant/transportProperties", "dictionary", "transportProperties",
      f"transportModel Newtonian;\nnu {nu:.8g};\n")
write("constant/turbulenceProperties", "dictionary", "turbulenceProperties", "simulationType laminar;\n")
write("system/controlDict", "dictionary", "controlDict", """
application simpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime 3000;
deltaT 1; writeControl timeStep; writeInterval 3000; purgeWrite 0; writeFormat binary;
writePrecision 8; runTimeModifiable false;
""")
write("system/fvSchemes", "dictionary", "fvSchemes", """
ddtSchemes { default steadyState; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) bounded Gauss linearUpwind grad(U);
             div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""")
write("system/fvSolution", "dictionary", "fvSolution", """
solvers
{
    p { solver GAMG; smoother GaussSeidel; tolerance 1e-8; relTol 0.05; }
    U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-8; relTol 0.1; }
}
SIMPLE { nNonOrthogonalCorrectors 0; consistent yes; residualControl { p 1e-5; U 1e-6; } }
relaxationFactors { equations { U 0.9; } }
""")
t = 2 * h
write("system/topoSetDict", "dictionary", "topoSetDict", f"""
actions
(
    {{ name disk; type cellSet; action new; source cylinderToCell;
       sourceInfo {{ p1 ({-t/2} 0 0); p2 ({t/2} 0 0); radius {R}; }} }}
    {{ name disk; type cellZoneSet; action new; source setToCellZone; sourceInfo {{ set disk; }} }}
);
""")
# Blade: absolute pitch at each station = collective (at 0.75 R) + twist; chord.
theta0 = rotor["pitch"]["collective_deg"]
stations = rotor["blade"]["stations"]
blade = "\n".join(
    f"            (naca0012 ({s['r_over_R']*R:.6g} {theta0 + s['twist_deg']:.6g} {s['chord']:.6g}))"
    for s in stations)
foil = json.load(open(os.path.join(ROOT, "airfoils/naca0012.json")))


def table_at(re, mach):
    for t in foil["tables"]:
        if abs(t.get("reynolds", 0) - re) < 1 and abs(t.get("mach", 0) - mach) < 1e-9:
            return t
    raise SystemExit(f"no table at Re {re}, M {mach}")


tab = table_at(1e6, 0.3)
cd = dict((a, v) for a, v in tab["cd"])
rows = "\n".join(f"                ({a:g} {cd[a]:.6g} {cl:.6g})" for a, cl in tab["cl"] if a in cd)
write("system/fvOptions", "dictionary", "fvOptions", f"""
propeller
{{
    type rotorDisk; selectionMode cellZone; cellZone disk; fields (U);
    nBlades {rotor['blades']}; tipEffect 0.97; inletFlowType local;
    geometryMode specified; origin (0 0 0); axis (1 0 0); refDirection (0 0 1);
    rpm {rotor['rpm']}; trimModel fixedTrim; rhoRef {fluid['density']}; rhoInf {fluid['density']};
    fixedTrimCoeffs {{ theta0 0; theta1c 0; theta1s 0; }}
    flapCoeffs {{ beta0 0; beta1c 0; beta2s 0; }}
    blade {{ data (
{blade}
    ); }}
    profiles {{ naca0012 {{ type lookup; data (
{rows}
    ); }} }}
}}
""")
print(f"{case_dir}: {dims} = {dims[0]*dims[1]*dims[2]} cells, h = {h}, nu = {nu:.5g}")
write("system/decomposeParDict", "dictionary", "decomposeParDict", """
numberOfSubdomains 2; method simple; simpleCoeffs { n (2 1 1); delta 0.001; }
""")

if not run:
    sys.exit(0)


def timed(command, cwd, log):
    """Runs `command` in `cwd` with its output in `log`; its wall time [s]."""
    start = time.perf_counter()
    with open(os.path.join(cwd, log), "w") as out:
        subprocess.run(command, cwd=cwd, check=True, stdout=out, stderr=subprocess.STDOUT)
    return time.perf_counter() - start


def foam_iterations(cwd, log):
    """The last SIMPLE iteration simpleFoam logged ("Time = N")."""
    times = [line.split("=")[1] for line in open(os.path.join(cwd, log)) if line.startswith("Time = ")]
    return int(float(times[-1])) if times else 0


def foam(*command):
    """`command` in OpenFOAM's environment (Debian's etc/bashrc, unless one is set up)."""
    bashrc = os.environ.get("FOAM_BASHRC", "/usr/share/openfoam/etc/bashrc")
    setup = "" if "WM_PROJECT_DIR" in os.environ else f". {bashrc} > /dev/null 2>&1; "
    return ["bash", "-c", setup + 'exec "$@"', "foam", *command]


mpirun = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", "2"]
timed(foam("blockMesh"), case_dir, "log.blockMesh")
timed(foam("topoSet"), case_dir, "log.topoSet")
timed(foam("decomposePar", "-force"), case_dir, "log.decomposePar")
foam_serial = timed(foam("simpleFoam"), case_dir, "log.simpleFoam")
foam_parallel = timed(foam(*mpirun, "simpleFoam", "-parallel"), case_dir,
                      "log.simpleFoam.parallel")
target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "vbm-cli"], cwd=ROOT, check=True)
vbm_dir = os.path.join(case_dir, "vbm")
shutil.rmtree(vbm_dir, ignore_errors=True)
vbm = timed([os.path.join(target, "release", "vbm"), "run", "--quiet",
             os.path.join(ROOT, "examples/propeller.json"), "-o", vbm_dir], case_dir, "log.vbm")
summary = json.load(open(os.path.join(vbm_dir, "summary.json")))
vbm_iterations = summary.get("run", {}).get("iterations")
print("| solver | iterations | wall time | time-to-solution ratio |")
print("| --- | --- | --- | --- |")
print(f"| vbm built-in, all threads | {vbm_iterations} | {vbm:.1f} s | 1 |")
print(f"| simpleFoam + rotorDisk, 1 process | {foam_iterations(case_dir, 'log.simpleFoam')} | "
      f"{foam_serial:.1f} s | {foam_serial / vbm:.2f} |")
print(f"| simpleFoam + rotorDisk, 2 MPI ranks | "
      f"{foam_iterations(case_dir, 'log.simpleFoam.parallel')} | {foam_parallel:.1f} s | "
      f"{foam_parallel / vbm:.2f} |")
