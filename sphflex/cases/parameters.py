"""``<execution><parameters>``: every DualSPHysics v5.4 key, typed, with its default.

The keys, types and defaults follow DualSPHysics' ``_FmtXML__Parameters.xml`` and
``GenCase_CaseTemplate.xml`` (v5.4.354). ``choices`` lists the accepted values of the
integer switches.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ParamSpec:
    key: str
    type: type
    default: object
    doc: str
    choices: tuple | None = None


_P = ParamSpec
SPECS = {s.key: s for s in [
    _P("SavePosDouble", int, 0, "saves particle positions in double precision", (0, 1, 2)),
    _P("Boundary", int, 1, "boundary method 1:DBC, 2:mDBC", (1, 2)),
    _P("SlipMode", int, 1, "slip mode for mDBC 1:DBC vel=0, 2:no-slip, 3:free slip", (1, 2, 3)),
    _P("NoPenetration", int, 0, "no-penetration option of mDBC", (0, 1)),
    _P("StepAlgorithm", int, 1, "time integration 1:Verlet, 2:Symplectic", (1, 2)),
    _P("VerletSteps", int, 40, "Verlet: steps between Euler steps"),
    _P("Kernel", int, 2, "kernel 1:cubic spline, 2:Wendland", (1, 2)),
    _P("ViscoTreatment", int, 1, "viscosity 1:artificial, 2:laminar+SPS, 3:laminar", (1, 2, 3)),
    _P("Visco", float, 0.01, "artificial alpha or kinematic viscosity [m^2/s]"),
    _P("ViscoBoundFactor", float, 1.0, "multiplies the viscosity with boundaries"),
    _P("DensityDT", int, 0, "density diffusion 0:none, 1:Molteni, 2:Fourtakas, 3:Fourtakas full", (0, 1, 2, 3)),
    _P("DensityDTvalue", float, 0.1, "density diffusion coefficient delta"),
    _P("Shifting", int, 0, "shifting 0:none, 1:ignore bound, 2:ignore fixed, 3:full, 4:full advanced", (0, 1, 2, 3, 4)),
    _P("ShiftCoef", float, -2.0, "shifting coefficient"),
    _P("ShiftTFS", float, 0.0, "free-surface detection threshold of shifting"),
    _P("ShiftAdvCoef", float, -0.01, "advanced shifting coefficient"),
    _P("ShiftAdvALE", int, 0, "ALE formulation of advanced shifting", (0, 1)),
    _P("ShiftAdvNCPress", int, 0, "non-conservative pressure of advanced shifting", (0, 1)),
    _P("RigidAlgorithm", int, 1, "solid-solid interaction 0:collision-free, 1:SPH, 2:DEM, 3:Chrono", (0, 1, 2, 3)),
    _P("FtPause", float, 0.0, "time floatings are frozen at the start [s]"),
    _P("FtIgnoreRadius", int, 0, "ignore floating radius with periodic conditions", (0, 1)),
    _P("CoefDtMin", float, 0.05, "dtmin = CoefDtMin * h / speedsound"),
    _P("DtIni", float, 0.0, "initial dt [s] (0: h/speedsound)"),
    _P("DtMin", float, 0.0, "minimum dt [s] (0: CoefDtMin*h/speedsound)"),
    _P("DtFixed", float, 0.0, "fixed dt [s] (0: variable)"),
    _P("DtFixedFile", str, "NONE", "file of dt values (NONE: disabled)"),
    _P("FlexStrucSubsteps", int, 1, "sphflex: structure sub-steps per fluid step, fluid forces held "
       "(1: one rate, as DualSPHysics; N: up to N; 0: as many as the structure needs)"),
    _P("DtAllParticles", int, 0, "velocity of all particles enters dt (1) or only fluid (0)", (0, 1)),
    _P("TimeMax", float, None, "simulated time [s]"),
    _P("TimeOut", float, None, "time between outputs [s]"),
    _P("TimeOutExtra", float, 0.001, "time between extra motion/floating outputs [s]"),
    _P("RhopOutMin", float, 700.0, "minimum valid fluid density [kg/m^3]"),
    _P("RhopOutMax", float, 1300.0, "maximum valid fluid density [kg/m^3]"),
    _P("WrnPartsOut", int, 1, "warn about the number of excluded particles", (0, 1)),
    _P("MinFluidStop", float, 0.0, "stop when the fluid drops below this fraction of its initial count"),
    _P("PartsOutMax", float, 1.0, "(deprecated) fraction of fluid particles that may be excluded"),
    _P("XPeriodicIncY", float, 0.0, "periodic in x, increase of y [m]"),
    _P("XPeriodicIncZ", float, 0.0, "periodic in x, increase of z [m]"),
    _P("YPeriodicIncX", float, 0.0, "periodic in y, increase of x [m]"),
    _P("YPeriodicIncZ", float, 0.0, "periodic in y, increase of z [m]"),
    _P("ZPeriodicIncX", float, 0.0, "periodic in z, increase of x [m]"),
    _P("ZPeriodicIncY", float, 0.0, "periodic in z, increase of y [m]"),
    _P("XYPeriodic", float, 0.0, "periodic in x and y"),
    _P("XZPeriodic", float, 0.0, "periodic in x and z"),
    _P("YZPeriodic", float, 0.0, "periodic in y and z"),
    _P("IncZ", float, 0.0, "(deprecated) increase of the domain in z+ (fraction)"),
    _P("DomainFixed", str, None, "(deprecated) fixed domain xmin:ymin:zmin:xmax:ymax:zmax"),
    _P("DomainFixedXmin", float, None, "(deprecated) fixed domain limit [m]"),
    _P("DomainFixedXmax", float, None, "(deprecated) fixed domain limit [m]"),
    _P("DomainFixedYmin", float, None, "(deprecated) fixed domain limit [m]"),
    _P("DomainFixedYmax", float, None, "(deprecated) fixed domain limit [m]"),
    _P("DomainFixedZmin", float, None, "(deprecated) fixed domain limit [m]"),
    _P("DomainFixedZmax", float, None, "(deprecated) fixed domain limit [m]"),
]}

#: what sphflex does with each key: ``used`` (with where), ``refused`` (the run refuses it, see
#: :mod:`sphflex.cases.runnable`; ``refused_changed``: only when given with another value than
#: its default) or ``harmless`` (accepted because it cannot change a sphflex run; why)
HANDLING = {
    "SavePosDouble": ("harmless", "sphflex always writes positions in double precision (io/hdf5, io/vtk)"),
    "Boundary": ("used", "1 DBC; 2 (mDBC) is refused by the run"),
    "SlipMode": ("harmless", "read by mDBC only, which is refused; DualSPHysics ignores it with DBC"),
    "NoPenetration": ("harmless", "read by mDBC only, which is refused; DualSPHysics ignores it with DBC"),
    "StepAlgorithm": ("used", "solver/driver.py, scene"),
    "VerletSteps": ("used", "the Verlet scheme's Euler step interval"),
    "Kernel": ("used", "solver and post"),
    "ViscoTreatment": ("used", "solver/interactions.py"),
    "Visco": ("used", "solver/interactions.py"),
    "ViscoBoundFactor": ("used", "solver/interactions.py"),
    "DensityDT": ("used", "scene effects"),
    "DensityDTvalue": ("used", "solver/interactions.py"),
    "Shifting": ("used", "solver/shifting.py (modes 1-3; 4, DualSPHysics' advanced shifting, is refused)"),
    "ShiftCoef": ("used", "solver/shifting.py"),
    "ShiftTFS": ("used", "solver/shifting.py: free-surface detection"),
    "ShiftAdvCoef": ("harmless", "read only with Shifting = 4 (advanced shifting), which is refused"),
    "ShiftAdvALE": ("refused_changed", "the ALE form of DualSPHysics' advanced shifting is not supported"),
    "ShiftAdvNCPress": ("refused_changed", "the non-conservative pressure of DualSPHysics' advanced shifting is "
                                           "not supported"),
    "RigidAlgorithm": ("harmless", "acts on floating bodies only, which are refused"),
    "FtPause": ("harmless", "acts on floating bodies only, which are refused"),
    "FtIgnoreRadius": ("harmless", "acts on floating bodies with periodic boundaries only, both refused"),
    "CoefDtMin": ("used", "the minimum dt"),
    "DtIni": ("used", "the first dt"),
    "DtMin": ("used", "the minimum dt"),
    "DtFixed": ("used", "a fixed dt"),
    "DtFixedFile": ("refused_changed", "dt from a file is not supported; use DtFixed"),
    "FlexStrucSubsteps": ("used", "structure sub-steps (sphflex)"),
    "DtAllParticles": ("used", "which velocities enter dt"),
    "TimeMax": ("used", "runner"),
    "TimeOut": ("used", "runner, gauges"),
    "TimeOutExtra": ("refused_changed", "sphflex writes no extra motion/floating output files"),
    "RhopOutMin": ("used", "particles below it are excluded"),
    "RhopOutMax": ("used", "particles above it are excluded"),
    "WrnPartsOut": ("harmless", "sphflex always reports the excluded particles in every output line"),
    "MinFluidStop": ("used", "the run stops below this fluid fraction"),
    "PartsOutMax": ("refused_changed", "deprecated in DualSPHysics; use MinFluidStop = 1 - PartsOutMax"),
    "IncZ": ("used", "grows the domain in z+ (cases/loader.py)"),
    **{k: ("refused", "periodic boundaries are not supported") for k in (
        "XPeriodicIncY", "XPeriodicIncZ", "YPeriodicIncX", "YPeriodicIncZ", "ZPeriodicIncX", "ZPeriodicIncY",
        "XYPeriodic", "XZPeriodic", "YZPeriodic")},
    **{k: ("refused", "deprecated fixed domain; refused at load, give <simulationdomain> instead") for k in (
        "DomainFixed", "DomainFixedXmin", "DomainFixedXmax", "DomainFixedYmin", "DomainFixedYmax",
        "DomainFixedZmin", "DomainFixedZmax")},
}

DOMAIN_FIXED_KEYS = tuple(k for k in SPECS if k.startswith("DomainFixed"))


def _at_least(lo):
    return lambda v: v >= lo


#: numeric keys with a physical range: (test, what the message says when it fails)
PARAMETER_RANGES = {
    "VerletSteps": (lambda v: 1 <= v <= 1_000_000, "must lie in 1..1000000"),
    "Visco": (_at_least(0.0), "must not be negative"),
    "ViscoBoundFactor": (_at_least(0.0), "must not be negative"),
    "DensityDTvalue": (_at_least(0.0), "must not be negative"),
    "CoefDtMin": (lambda v: v > 0, "must be positive"),
    "DtIni": (_at_least(0.0), "must not be negative (0: automatic)"),
    "DtMin": (_at_least(0.0), "must not be negative (0: automatic)"),
    "DtFixed": (_at_least(0.0), "must not be negative (0: variable dt)"),
    "FlexStrucSubsteps": (lambda v: 0 <= v <= 1_000_000, "must lie in 0..1000000 (0: automatic)"),
    "TimeOutExtra": (_at_least(0.0), "must not be negative"),
    "RhopOutMin": (_at_least(0.0), "must not be negative"),
    "RhopOutMax": (lambda v: v > 0, "must be positive"),
    "MinFluidStop": (lambda v: 0 <= v <= 1, "must lie in 0..1 (a fraction)"),
    "PartsOutMax": (lambda v: 0 <= v <= 1, "must lie in 0..1 (a fraction)"),
    "IncZ": (_at_least(0.0), "must not be negative"),
    "FtPause": (_at_least(0.0), "must not be negative"),
}

PERIODIC_KEYS = ("XPeriodicIncY", "XPeriodicIncZ", "YPeriodicIncX", "YPeriodicIncZ",
                 "ZPeriodicIncX", "ZPeriodicIncY", "XYPeriodic", "XZPeriodic", "YZPeriodic")


def defaults() -> dict:
    return {k: s.default for k, s in SPECS.items()}
