"""FSI cases for the tests, derived from the shipped examples."""
from __future__ import annotations

import os

from .conftest import CASES

#: the scaled hydrostatic plate that fits CI: the standard set-up (cases/hydrostatic_plate.xml)
#: five times smaller (L = 0.2 m, T = 0.01 m), a softer plate and a 5 cm water column; the same
#: analytic formula applies (w/T ~ 0.1, a linear problem)
HYDRO_CI = {"L": 0.2, "T": 0.01, "Hw": 0.05, "E": 3e7, "rhos": 1000.0, "nu": 0.3, "freeboard": 0.02}
HYDRO_CI_C0 = 10.0      # speed of sound: 14 sqrt(g H), density within 0.5 % of rho0


def hydrostatic_plate(path, c0=HYDRO_CI_C0):
    """Write cases/hydrostatic_plate.xml with speed of sound ``c0`` to ``path``."""
    text = open(os.path.join(CASES, "hydrostatic_plate.xml")).read()
    old = '<speedsound value="50"'
    assert old in text
    with open(path, "w") as f:
        f.write(text.replace(old, f'<speedsound value="{c0:g}"'))
    return str(path)


def mid_deflection(out, t_start=0.02):
    """The mid-span probe's deflection averaged over whole periods after ``t_start``: (w, periods)."""
    import numpy as np

    from sphflex.post.analytic import whole_period_mean

    p = np.genfromtxt(os.path.join(str(out), "probes", "mid.csv"), delimiter=";", names=True)
    return whole_period_mean(p["time_s"], p["uz_0_m"], t_start=t_start)


def hydro_vars(**kw):
    v = dict(HYDRO_CI)
    v.update(kw)
    return {k: str(x) for k, x in v.items()}


THIN_PLATE = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- A small dam break on a thin elastic plate (two particle layers thick) clamped to the floor. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <rhopgradient value="2" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="2.0" auto="false" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="0.1" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <definition dp="{dp}">
                <pointref x="0" y="0" z="0" />
                <pointmin x="-0.048" y="0" z="-0.048" />
                <pointmax x="0.448" y="0" z="0.652" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox><boxfill>solid</boxfill><point x="{dp}" y="-0.1" z="{dp}" /><size x="0.1" y="0.2" z="0.2" /></drawbox>
                    <setmkbound mk="0" />
                    <!-- walls twice the column's height: the run-up on the far wall must not spill over -->
                    <drawbox><boxfill>left | right | bottom</boxfill><point x="0" y="-0.1" z="0" /><size x="0.4" y="0.2" z="0.6" />
                        <layers vdp="0,1,2" /></drawbox>
                    <setmkbound mk="1" />
                    <drawbox><boxfill>solid</boxfill><point x="0.3" y="-0.1" z="{dp}" /><size x="{thick}" y="0.2" z="{height}" /></drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1"><begin mov="1" start="0" /><mvnull id="1" /></objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <probes><probe name="tip" everysteps="10"><point x="0.3" y="0" z="{tipz}" /></probe></probes>
            <flexstrucs>
                <flexstrucbody mkbound="1" mkclamp="0">
                    <density value="1100" />
                    <youngmod value="{E}" />
                    <poissratio value="0.45" />
                    <constitmodel value="1" />
                    <hgfactor value="0.1" />
                </flexstrucbody>
            </flexstrucs>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.05" />
            <parameter key="DensityDT" value="2" />
            <parameter key="FlexStrucSubsteps" value="0" />
            <parameter key="DtAllParticles" value="1" />
            <parameter key="CoefDtMin" value="0.001" />
            <parameter key="TimeMax" value="{tmax}" />
            <parameter key="TimeOut" value="{tout}" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 100%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
"""


def thin_plate_dambreak(path, dp=0.004, layers=2, height=0.06, E=5e5, tmax=0.4, tout=0.02):
    """A 0.1 x 0.2 m water column released towards a plate ``layers`` particles thick, clamped in
    the floor at x = 0.3 m."""
    text = THIN_PLATE.format(dp=dp, thick=(layers - 1) * dp, height=height, tipz=dp + height, E=E, tmax=tmax,
                             tout=tout)
    with open(path, "w") as f:
        f.write(text)
    return str(path)


#: A CI-sized 3-D dam break on an elastic plate: the physics of DualSPHysics'
#: CaseDambreak3D_FSI_Def.xml (cases/dambreak_fsi3d.xml: Verlet, Wendland, laminar+SPS viscosity,
#: Molteni density diffusion 0.1, the plate's material, Saint Venant-Kirchhoff 3-D, hgfactor 0.1, the
#: plate drawn into the floor that clamps it) in a narrow closed tank, without the gate, the
#: structure sub-stepped. dp = 0.004: the plate 3 particles thick, about 15,000 particles.
DAMBREAK_3D_CI = """<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="997" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="2" auto="false" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="0.1" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <definition dp="{dp}">
                <pointmin x="-0.009" y="-0.009" z="-0.017" />
                <pointmax x="0.229" y="0.041" z="0.109" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox><boxfill>solid</boxfill><point x="0" y="0" z="0" /><size x="0.08" y="0.032" z="0.08" /></drawbox>
                    <setmkbound mk="1" />
                    <drawbox><boxfill>solid</boxfill><point x="-0.008" y="-0.008" z="-0.016" /><size x="0.236" y="0.048" z="0.016" /></drawbox>
                    <setmkbound mk="2" />
                    <drawbox><boxfill>solid</boxfill><point x="0.14" y="0" z="-0.008" /><size x="0.008" y="0.032" z="{height}" /></drawbox>
                    <setmkbound mk="3" />
                    <drawbox><boxfill>solid</boxfill><point x="-0.008" y="-0.008" z="-0.016" /><size x="0.008" y="0.048" z="0.124" /></drawbox>
                    <drawbox><boxfill>solid</boxfill><point x="0.22" y="-0.008" z="-0.016" /><size x="0.008" y="0.048" z="0.124" /></drawbox>
                    <drawbox><boxfill>solid</boxfill><point x="-0.008" y="-0.008" z="-0.016" /><size x="0.236" y="0.008" z="0.124" /></drawbox>
                    <drawbox><boxfill>solid</boxfill><point x="-0.008" y="0.032" z="-0.016" /><size x="0.236" y="0.008" z="0.124" /></drawbox>
                    <drawbox><boxfill>solid</boxfill><point x="-0.008" y="-0.008" z="0.1" /><size x="0.236" y="0.048" z="0.008" /></drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="2"><begin mov="1" start="0" /><mvnull id="1" /></objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <probes><probe name="tip" everysteps="20"><point x="0.14" y="0.016" z="{tipz}" /></probe></probes>
            <flexstrucs>
                <flexstrucbody mkbound="2" mkclamp="1">
                    <density value="1161.54" />
                    <youngmod value="8.75e5" />
                    <poissratio value="0.49" />
                    <constitmodel value="3" />
                    <hgfactor value="0.1" />
                </flexstrucbody>
            </flexstrucs>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="1" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="2" />
            <parameter key="Visco" value="8.92678034e-7" />
            <parameter key="DensityDT" value="1" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="FlexStrucSubsteps" value="0" />
            <parameter key="CoefDtMin" value="0.001" />
            <parameter key="DtAllParticles" value="1" />
            <parameter key="TimeMax" value="{tmax}" />
            <parameter key="TimeOut" value="{tout}" />
        </parameters>
    </execution>
</case>
"""


def dambreak_3d_ci(path, dp=0.004, height=0.048, tmax=0.2, tout=0.02):
    """Write :data:`DAMBREAK_3D_CI` to ``path``: the plate stands ``height - 0.008`` m above the floor
    at x = 0.14 m (its tip probe at the top face's centre), the water column 0.08 x 0.08 m."""
    text = DAMBREAK_3D_CI.format(dp=dp, height=height, tipz=height - 0.008, tmax=tmax, tout=tout)
    with open(path, "w") as f:
        f.write(text)
    return str(path)


#: The inlet/outlet hard case: a jet from an inlet zone hitting a flexible plate head-on at four
#: times the Turek-Hron FSI2 peak speed (6 m/s against 1.5), ramped up in 0.05 s. The physics of
#: cases/turekhron_fsi2.xml (Symplectic, Wendland, laminar+SPS viscosity with its Visco 0.001,
#: Molteni diffusion 0.1, shifting mode 3 with ShiftCoef -20, the beam's material:
#: rho 10000, E 1.4 MPa, nu 0.4, hgfactor 0.1) in a channel 0.4 m high and 1.2 m long; the plate
#: (0.03 m thick, 0.2 m high, 4 particles across at dp = 0.01) stands on the floor, which clamps it.
INOUT_JET = """<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="0" />
            <rhop0 value="1000" />
            <rhopgradient value="1" />
            <hswl value="0" auto="false" />
            <gamma value="7" />
            <speedsystem value="{u}" auto="false" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="0.1" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <definition dp="{dp}">
                <pointref x="0" y="0" z="0" />
                <pointmin x="-0.2" y="0" z="-0.1" />
                <pointmax x="1.4" y="0" z="0.5" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkfluid mk="0" />
                    <drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="0" /><size x="1.2" y="2" z="0.4" /></drawbox>
                    <setmkfluid mk="1" />
                    <drawbox><boxfill>left</boxfill><point x="0" y="-1" z="0" /><size x="1.2" y="2" z="0.4" /></drawbox>
                    <setmkfluid mk="2" />
                    <drawbox><boxfill>right</boxfill><point x="0" y="-1" z="0" /><size x="1.2" y="2" z="0.4" /></drawbox>
                    <setmkbound mk="0" />
                    <drawbox><boxfill>top | bottom</boxfill><point x="-0.1" y="-1" z="0" /><size x="1.4" y="2" z="0.4" />
                        <layers vdp="0,1,2" /></drawbox>
                    <setmkbound mk="1" />
                    <drawbox><boxfill>solid</boxfill><point x="0.6" y="-1" z="{dp}" /><size x="{thick}" y="2" z="0.2" /></drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1"><begin mov="1" start="0" /><mvnull id="1" /></objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <inout>
                <determlimit value="1e-3" />
                <extrapolatemode value="3" />
                <inoutzone>
                    <refilling value="0" />
                    <inputtreatment value="2" />
                    <layers value="4" />
                    <zone2d><particles mkfluid="1" direction="right" /></zone2d>
                    <imposevelocity mode="1">
                        <velocitytimes3>
                            <timevalue time="0" v="0" v2="0" v3="0" z="0" z2="0.2" z3="0.4" />
                            <timevalue time="0.05" v="0" v2="{u}" v3="0" z="0" z2="0.2" z3="0.4" />
                            <timevalue time="10" v="0" v2="{u}" v3="0" z="0" z2="0.2" z3="0.4" />
                        </velocitytimes3>
                    </imposevelocity>
                    <imposerhop mode="2" />
                </inoutzone>
                <inoutzone>
                    <refilling value="2" />
                    <inputtreatment value="1" />
                    <layers value="4" />
                    <zone2d><particles mkfluid="2" direction="left" /></zone2d>
                    <imposevelocity mode="2" />
                    <imposerhop mode="0" />
                </inoutzone>
            </inout>
            <probes><probe name="tip" everysteps="20"><point x="0.6" y="0" z="0.2" /></probe></probes>
            <flexstrucs>
                <flexstrucbody mkbound="1" mkclamp="0">
                    <density value="10000" />
                    <youngmod value="1.4e6" />
                    <poissratio value="0.4" />
                    <constitmodel value="1" />
                    <hgfactor value="0.1" />
                </flexstrucbody>
            </flexstrucs>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="2" />
            <parameter key="Visco" value="0.001" />
            <parameter key="DensityDT" value="1" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="Shifting" value="3" />
            <parameter key="ShiftCoef" value="-20" />
            <parameter key="CoefDtMin" value="0.001" />
            <parameter key="DtAllParticles" value="1" />
            <parameter key="TimeMax" value="{tmax}" />
            <parameter key="TimeOut" value="{tout}" />
            <simulationdomain>
                <posmin x="default - 5%" y="default" z="default - 5%" />
                <posmax x="default + 5%" y="default" z="default + 5%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
"""


def inout_jet(path, dp=0.01, u=6.0, tmax=0.3, tout=0.02):
    """Write the inlet-jet hard case (:data:`INOUT_JET`) to ``path``."""
    with open(path, "w") as f:
        f.write(INOUT_JET.format(dp=dp, u=u, thick=3 * dp, tmax=tmax, tout=tout))
    return str(path)
