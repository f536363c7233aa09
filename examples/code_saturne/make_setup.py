#!/usr/bin/python3
"""Writes the Code_Saturne 6.0 setup (XML) of the vbm rotor case with Code_Saturne's own GUI
model classes (headless): steady, laminar (constant viscosity = the fluid's plus the eddy
viscosity vbm's built-in solver uses for the same rotor), constant density, velocity inlet on
"inlet" (the free stream), outlet on "outlet", symmetry on "sides", the mesh box.msh, and the
hydrostatic-pressure setting (iphydr = 1), which makes the face interpolation balance the
pressure gradient against the rotor force (VBM_CS_PLAIN=1: without it). With RESTART, the run
goes on from that checkpoint folder up to ITERATIONS in all. A case with flow.time (actuator
lines) runs in time instead: Code_Saturne's constant time step flow.time.dt, ITERATIONS time
steps.

Usage: make_setup.py ROTOR.json ITERATIONS OUT.xml [RESTART]"""
import json
import math
import os
import sys

# Code_Saturne's own modules import each other without the package prefix (as its launcher sets).
sys.path.insert(0, os.environ.get("CS_PYTHON_DIR", "/usr/lib/python3/dist-packages/code_saturne"))

from code_saturne.model.XMLengine import Case
from code_saturne.model.XMLinitialize import XMLinit
from code_saturne.model.SolutionDomainModel import SolutionDomainModel
from code_saturne.model.TurbulenceModel import TurbulenceModel
from code_saturne.model.FluidCharacteristicsModel import FluidCharacteristicsModel
from code_saturne.model.TimeStepModel import TimeStepModel
from code_saturne.model.LocalizationModel import LocalizationModel, Zone
from code_saturne.model.Boundary import Boundary
from code_saturne.model.NumericalParamGlobalModel import NumericalParamGlobalModel
from code_saturne.model.StartRestartModel import StartRestartModel

config = json.load(open(sys.argv[1]))
iterations = int(sys.argv[2])
rotor = config["rotors"][0]
fluid = config["fluid"]
freestream = config["flow"]["freestream"]
speed = math.sqrt(sum(v * v for v in freestream))
tip_speed = rotor["rpm"] * math.pi / 30.0 * rotor["tip_radius"]
# The built-in solver's default eddy viscosity: 2e-4 x tip speed x R (kinematic).
eddy = config["flow"].get("eddy_viscosity", 2e-4 * tip_speed * rotor["tip_radius"])
viscosity = fluid["viscosity"] + fluid["density"] * eddy

case = Case(None, module="code_saturne")
case["xmlfile"] = sys.argv[3]
XMLinit(case).initialize()
SolutionDomainModel(case).addMesh(("box.msh", None))
TurbulenceModel(case).setTurbulenceModel("off")
properties = FluidCharacteristicsModel(case)
properties.setInitialValueDensity(fluid["density"])
properties.setInitialValueViscosity(viscosity)
time = TimeStepModel(case)
in_time = config["flow"].get("time")
if in_time:
    time.setTimePassing(0)  # constant time step
    time.setTimeStep(in_time["dt"])
else:
    time.setTimePassing(-1)  # steady algorithm
time.setStopCriterion("iterations", iterations)
zones = LocalizationModel("BoundaryZone", case)
# Code_Saturne's Gmsh reader names the groups after the physical numbers of make_mesh.py.
for label, group, nature in (("inlet", "1", "inlet"), ("outlet", "2", "outlet"), ("sides", "3", "symmetry")):
    zones.addZone(Zone("BoundaryZone", case=case, label=label, localization=group, nature=nature))
inlet = Boundary("inlet", "inlet", case)
inlet.setVelocityChoice("norm")
inlet.setDirectionChoice("coordinates")
for k, axis in enumerate("xyz"):
    inlet.setDirection("direction_" + axis, freestream[k] / speed)
inlet.setVelocity(speed)
if os.environ.get("VBM_CS_PLAIN") != "1":
    # iphydr = 1: the face interpolation balances the pressure gradient against the external
    # forces, the explicit user source terms among them. Without it the rotor force of the
    # thin disk decouples the pressure (VBM_CS_PLAIN=1 shows it).
    NumericalParamGlobalModel(case).setHydrostaticPressure("on")
if len(sys.argv) > 4:
    StartRestartModel(case).setRestartPath(sys.argv[4])
case.xmlSaveDocument()
print(f"{sys.argv[3]}: {'dt = %g s' % in_time['dt'] if in_time else 'steady'} laminar, mu = {viscosity:.6g} Pa s, inlet {freestream} m/s, {iterations} iterations")
