"""Constants GenCase derives, initial densities, parameters and the simulation domain."""
import math

import numpy as np
import pytest

from sphflex import load_case
from sphflex.cases.parameters import SPECS

from ...conftest import CONSTANTS

TANK = ('<setmkfluid mk="0" />'
        '<drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="0" /><size x="1" y="2" z="1" /></drawbox>'
        '<drawbox><boxfill>solid</boxfill><point x="1.1" y="-1" z="0" /><size x="0.5" y="2" z="0.5" /></drawbox>'
        '<setmkbound mk="0" />'
        '<drawbox><boxfill>bottom</boxfill><point x="0" y="-1" z="-0.1" /><size x="2" y="2" z="1" /></drawbox>')


def test_h_sound_speed_b_masses(case_file):
    c = load_case(case_file(TANK)).constants
    assert c.h == pytest.approx(math.sqrt(2 * 0.1 ** 2))
    assert c.hswl == pytest.approx(1.0)                 # highest minus lowest fluid particle
    assert c.cs0 == pytest.approx(20 * math.sqrt(9.81 * 1.0))
    assert c.b == pytest.approx(c.cs0 ** 2 * 1000 / 7)
    assert c.massfluid == pytest.approx(1000 * 0.01) and c.massbound == c.massfluid


def test_hdp_and_explicit_sound(case_file):
    cst = CONSTANTS.replace('<coefh value="1.0" />', '<hdp value="2" />').replace(
        '<speedsound value="0" auto="true" />', '<speedsound value="33" auto="false" />')
    c = load_case(case_file(TANK, constants=cst)).constants
    assert c.h == pytest.approx(0.2) and c.cs0 == 33


def test_3d_h(case_file):
    c = load_case(case_file(TANK.replace('y="-1"', 'y="0"').replace('y="2"', 'y="0.3"'),
                            pmin=(-1, 0, -1), pmax=(3, 1, 3))).constants
    assert c.dim == 3 and c.h == pytest.approx(math.sqrt(3 * 0.1 ** 2)) and c.massfluid == pytest.approx(1.0)


@pytest.mark.parametrize("mode", [1, 2, 3])
def test_initial_density(case_file, mode):
    cst = CONSTANTS.replace("<gamma", f'<rhopgradient value="{mode}" /><gamma')
    c = load_case(case_file(TANK, constants=cst))
    p, k = c.particles, c.constants
    fl = p.type == 3
    rho = lambda depth: 1000 * (1 + 1000 * 9.81 * depth / k.b) ** (1 / 7)
    bottom_tall = fl & np.isclose(p.pos[:, 0], 0.5) & np.isclose(p.pos[:, 2], 0)
    bottom_low = fl & np.isclose(p.pos[:, 0], 1.3) & np.isclose(p.pos[:, 2], 0)
    assert np.all(p.rho[~fl] == 1000)
    if mode == 1:
        assert np.all(p.rho[fl] == 1000)
    elif mode == 2:                      # each column from its own top
        assert p.rho[bottom_tall][0] == pytest.approx(rho(1.0))
        assert p.rho[bottom_low][0] == pytest.approx(rho(0.5))
    else:                                # from the highest fluid particle
        assert p.rho[bottom_low][0] == pytest.approx(rho(1.0))


def test_parameters_defaults_and_types(case_file):
    exe = ''
    c = load_case(case_file(TANK, execution=exe))
    assert set(c.parameters) == set(SPECS)
    assert c.parameters["StepAlgorithm"] == 1 and c.parameters["Kernel"] == 2
    assert c.parameters["TimeMax"] == 1.0 and "TimeMax" in c.parameters_given
    assert "Kernel" not in c.parameters_given


@pytest.mark.parametrize("spec,lo,hi", [
    ('<posmin x="default" y="default" z="default" /><posmax x="default" y="default" z="default" />', (0, -0.1), (2.0, 1.0)),
    ('<posmin x="default - 10%" z="default - 0.5" /><posmax x="2.5" z="default + 50%" />', (-0.2, -0.6), (2.5, 1.55)),
])
def test_simulation_domain(case_file, spec, lo, hi):
    p = case_file(TANK)
    text = open(p).read().replace("</parameters>", f"<simulationdomain>{spec}</simulationdomain></parameters>")
    open(p, "w").write(text)
    d = load_case(p).domain
    assert (d.posmin[0], d.posmin[2]) == pytest.approx(lo)
    assert (d.posmax[0], d.posmax[2]) == pytest.approx(hi)


def test_motion_and_structure_blocks(case_file):
    cmds = TANK + ('<setmkbound mk="1" /><drawbox><boxfill>solid</boxfill><point x="1.8" y="-1" z="0" />'
                   '<size x="0.1" y="2" z="0.5" /></drawbox>'
                   '<setmkbound mk="2" /><drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="1.5" />'
                   '<size x="0.3" y="2" z="0.1" /></drawbox>')
    motion = """<motion>
        <objreal ref="1"><begin mov="1" start="0" /><mvnull id="1" /></objreal>
        <objreal ref="2"><begin mov="1" start="0.1" finish="2" />
            <mvrect id="1" duration="0.5" next="2"><vel x="1" y="0" z="0" /></mvrect>
            <mvrot id="2" duration="0.5" anglesunits="degrees"><vel ang="90" />
                <axisp1 x="0" y="-1" z="0" /><axisp2 x="0" y="1" z="0" /></mvrot>
        </objreal></motion>"""
    exe = """<special><flexstrucs><flexstrucbody mkbound="1" mkclamp="0">
        <density value="1000" /><youngmod value="1e6" /><poissratio value="0.3" />
        <constitmodel value="1" /><hgfactor value="0.1" /></flexstrucbody></flexstrucs></special>"""
    c = load_case(case_file(cmds, extra_casedef=motion, execution=exe))
    kinds = [(b.mk, b.kind, b.structure) for b in c.blocks]
    assert kinds == [(10, "fixed", False), (11, "moving", True), (12, "moving", False), (1, "fluid", False)]
    assert c.particles.type[c.block(11).begin] == 4
    seg = c.motion[1].segments[1]
    assert seg.kind == "mvrot" and seg.params["vel"] == pytest.approx(math.pi / 2)
    names = [e["name"] for e in c.effects]
    assert names == ["fluid", "gravity", "boundary", "motion", "flexible_structure", "fsi_coupling", "viscosity"]
    assert next(e for e in c.effects if e["name"] == "motion")["mkbound"] == [2]


def test_effects_absent_when_not_asked(case_file):
    p = case_file(TANK)
    text = open(p).read().replace('<parameter key="TimeMax"', '<parameter key="Visco" value="0" /><parameter key="TimeMax"')
    open(p, "w").write(text)
    names = [e["name"] for e in load_case(p).effects]
    assert "viscosity" not in names and "density_diffusion" not in names and "shifting" not in names
    assert "flexible_structure" not in names and "motion" not in names


def test_water_column_runs_and_lids(case_file):
    # rhopgradient 2: the depth runs to the top of the particle's own unbroken run of fluid in its
    # lattice column (a drop above a layer does not deepen it), one dp more under a boundary point
    # (a lid), and through floating bodies (GenCase v5.0.185, held-out probe cases' densities and
    # CaseRollingTankHanging: docs/gencase-conventions.md)
    cmds = ('<setmkfluid mk="0" />'
            '<drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="0" /><size x="2" y="2" z="0.5" /></drawbox>'
            '<drawbox><boxfill>solid</boxfill><point x="0" y="-1" z="1" /><size x="0.5" y="2" z="0.5" /></drawbox>'
            '<setmkbound mk="0" />'
            '<drawbox><boxfill>solid</boxfill><point x="1" y="-1" z="0.6" /><size x="0.3" y="2" z="0.1" /></drawbox>'
            '<setmkbound mk="1" />'
            '<drawbox><boxfill>solid</boxfill><point x="1.5" y="-1" z="0.6" /><size x="0.2" y="2" z="0.2" /></drawbox>'
            '<setmkfluid mk="0" />'
            '<drawbox><boxfill>solid</boxfill><point x="1.5" y="-1" z="0.9" /><size x="0.2" y="2" z="0.1" /></drawbox>')
    c = load_case(case_file(cmds, extra_casedef='<floatings><floating mkbound="1" rhopbody="500" /></floatings>'))
    p, k = c.particles, c.constants
    rho = lambda depth: 1000 * (1 + 1000 * 9.81 * depth / k.b) ** (1 / 7)   # noqa: E731
    at = lambda x, z: p.rho[(p.type == 3) & np.isclose(p.pos[:, 0], x) & np.isclose(p.pos[:, 2], z)][0]  # noqa: E731
    assert at(0.2, 0) == pytest.approx(rho(0.5))       # under a drop: its own layer's top
    assert at(1.1, 0) == pytest.approx(rho(0.6))       # a boundary on the point above the top: a lid
    assert at(1.6, 0) == pytest.approx(rho(1.0))       # through the floating box and the fluid on it
    assert at(0.2, 1.0) == pytest.approx(rho(0.5))
