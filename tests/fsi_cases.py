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
