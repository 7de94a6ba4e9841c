"""Small structure cases written on the fly (DualSPHysics XML), for the hard-case tests."""
from __future__ import annotations

HEAD = """<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="{g}" />
            <rhop0 value="1000" />
            <hswl value="0" auto="false" />
            <gamma value="7" />
            <speedsystem value="5" auto="false" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="{cfl}" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="10" />
        <geometry>
            <definition dp="{dp}">
                <pointmin x="{xmin}" y="0" z="{zmin}" />
                <pointmax x="{xmax}" y="0" z="{zmax}" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
{draw}
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1"><begin mov="1" start="0" /><mvnull id="1" /></objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <probes>{probes}</probes>
            <flexstrucs>
                <flexstrucbody mkbound="1" mkclamp="0">
                    <density value="{rho}" />
                    <youngmod value="{E}" />
                    <poissratio value="{nu}" />
                    <constitmodel value="{model}" />
                    <hgfactor value="{hg}" />
                    <damping value="{damping}" />
                </flexstrucbody>
            </flexstrucs>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="Visco" value="0" />
            <parameter key="TimeMax" value="{tmax}" />
            <parameter key="TimeOut" value="{tout}" />
        </parameters>
    </execution>
</case>
"""


def box(mk, x0, z0, sx, sz):
    return (f'<setmkbound mk="{mk}" /><drawbox><boxfill>solid</boxfill><point x="{x0}" y="-1" z="{z0}" />'
            f'<size x="{sx}" y="2" z="{sz}" /></drawbox>')


def cantilever(path, *, length=0.4, thick=0.02, dp=0.005, g=-2.0, E=1.4e6, nu=0.4, rho=1000.0, hg=0.0,
               damping=0.0, tmax=1.0, tout=0.1, cfl=0.1, model=1, probe_dt=0.005):
    """A beam clamped at x = 0 by a 4-dp block, tip probe ``tip`` at (length, 0, thick/2)."""
    c = 4 * dp
    draw = box(0, -c, -c, c - dp / 2, thick + 2 * c) + box(1, 0, 0, length, thick)
    probes = (f'<probe name="tip" dt="{probe_dt}"><point x="{length}" y="0" z="{thick / 2}" />'
              f'<point x="{length - dp}" y="0" z="{thick / 2}" /></probe>')
    text = HEAD.format(g=g, cfl=cfl, dp=dp, xmin=-c - 2 * dp, zmin=-length - 0.1, xmax=length + 0.1,
                       zmax=length + 0.1, draw=draw, probes=probes, rho=rho, E=E, nu=nu, model=model, hg=hg,
                       damping=damping, tmax=tmax, tout=tout)
    open(path, "w").write(text)
    return str(path)


def clamped_plate(path, *, length=1.0, thick=0.05, dp=0.0125, g=-9.81, E=67.5e9, nu=0.34, rho=2700.0, hg=0.1,
                  tmax=0.002, tout=0.0005, cfl=0.1, probe_dt=1e-5):
    """A plate clamped at both ends (the hydrostatic-plate geometry), probe ``mid`` at mid-span."""
    c = 4 * dp
    draw = (box(0, -c, -c, c - dp / 2, thick + 2 * c) + box(0, length + dp / 2, -c, c, thick + 2 * c)
            + box(1, 0, 0, length, thick))
    probes = f'<probe name="mid" dt="{probe_dt}"><point x="{length / 2}" y="0" z="{thick / 2}" /></probe>'
    text = HEAD.format(g=g, cfl=cfl, dp=dp, xmin=-c - 2 * dp, zmin=-0.2, xmax=length + c + 2 * dp, zmax=0.3,
                       draw=draw, probes=probes, rho=rho, E=E, nu=nu, model=1, hg=hg, damping=0.0, tmax=tmax,
                       tout=tout)
    open(path, "w").write(text)
    return str(path)
