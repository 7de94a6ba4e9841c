"""Messages a user can act on (issue 16): ``sphflex check`` says what ``run`` would refuse, gauges
and probes are checked when the case is read, nothing in a case is ignored silently, and a case
too large for memory is refused before anything is allocated."""
import inspect
import os
import time

import pytest
from click.testing import CliRunner

from sphflex import load_case
from sphflex.cases.parameters import HANDLING, SPECS
from sphflex.cases.runnable import run_problems
from sphflex.cli import main
from sphflex.errors import CaseError
from sphflex.solver.scene import Scene
from sphflex.solver.simulation import Simulation

from ...conftest import CASES, make_case

TANK = """
<setmkbound mk="0" />
<drawbox><boxfill>bottom | left | right</boxfill><point x="0" y="-1" z="0" /><size x="1" y="2" z="0.6" /></drawbox>
<setmkfluid mk="0" />
<drawbox><boxfill>solid</boxfill><point x="0.05" y="0" z="0.05" /><size x="0.4" y="0" z="0.3" /></drawbox>
"""


def tank(tmp_path, params="", execution="", extra_casedef="", commands=TANK, dp=0.05):
    """A small 2-D tank; ``params`` are extra ``<parameter>`` elements."""
    path = make_case(tmp_path, commands, dp=dp, pmin=(-0.1, 0, -0.1), pmax=(1.2, 0, 0.8), execution=execution,
                     extra_casedef=extra_casedef)
    if params:
        text = open(path).read().replace("<parameters>", "<parameters>\n" + params, 1)
        open(path, "w").write(text)
    return path


def line_of(path, needle):
    return next(i + 1 for i, ln in enumerate(open(path).read().splitlines()) if needle in ln)


def check(path, *extra):
    return CliRunner().invoke(main, ["check", str(path), *extra])


def assert_refused(res, path, needle, *messages):
    """Exit 2, one error line naming ``file:line`` of ``needle`` and each of ``messages``; no traceback."""
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    errors = [ln for ln in res.output.splitlines() if ln.startswith("sphflex: error:")]
    assert len(errors) == 1, res.output
    where = f"{os.path.basename(path)}:{line_of(path, needle)}:"
    assert where in errors[0], errors[0]
    for m in messages:
        assert m in errors[0], errors[0]
    return errors[0]


# -- 1. check says what run would refuse --------------------------------------------------------
@pytest.mark.parametrize("params,needle,message", [
    ('<parameter key="ShiftAdvALE" value="1" />', 'key="ShiftAdvALE"', "ALE form of DualSPHysics' advanced"),
    ('<parameter key="Boundary" value="2" />', 'key="Boundary"', "mDBC (Boundary=2) is not"),
    ('<parameter key="XPeriodicIncZ" value="0" />', 'key="XPeriodicIncZ"', "periodic boundaries are not supported"),
    ('<parameter key="DtFixedFile" value="dt.csv" />', 'key="DtFixedFile"', "use DtFixed"),
    ('<parameter key="TimeOutExtra" value="0.1" />', 'key="TimeOutExtra"', "no extra motion/floating output"),
    ('<parameter key="PartsOutMax" value="0.5" />', 'key="PartsOutMax"', "use MinFluidStop"),
])
def test_check_refuses_what_run_refuses(tmp_path, params, needle, message):
    path = tank(tmp_path, params=params)
    res = check(path)
    err = assert_refused(res, path, needle, "cannot run this case", message)
    assert "Constants (resolved)" in res.output            # the resolved case is printed first
    assert "sphflex run would refuse this case:" in res.output
    # the run refuses with the very same message
    with pytest.raises(CaseError) as exc:
        Scene.from_case(load_case(path))
    assert str(exc.value) in err


def test_check_refuses_floating_bodies(tmp_path):
    commands = TANK + """<setmkbound mk="3" />
<drawbox><boxfill>solid</boxfill><point x="0.6" y="0" z="0.1" /><size x="0.1" y="0" z="0.1" /></drawbox>"""
    path = tank(tmp_path, commands=commands, extra_casedef='<floatings><floating mkbound="3" /></floatings>')
    assert_refused(check(path), path, "<floating mkbound", "floating bodies are not supported")
    assert_refused(check(path, "--json"), path, "<floating mkbound", "floating bodies are not supported")


def test_check_refuses_hierarchical_motion(tmp_path):
    commands = TANK + """<setmkbound mk="2" />
<drawbox><boxfill>solid</boxfill><point x="0.6" y="0" z="0.1" /><size x="0.1" y="0" z="0.1" /></drawbox>"""
    motion = """<motion><obj><begin mov="1" start="0" /><mvnull id="1" />
        <objreal ref="2"><begin mov="1" start="0" /><mvnull id="1" /></objreal></obj></motion>"""
    path = tank(tmp_path, commands=commands, extra_casedef=motion)
    assert_refused(check(path), path, "<obj>", "hierarchical motion")


def test_check_of_a_runnable_case_exits_0():
    res = check(os.path.join(CASES, "dambreak2d.xml"))
    assert res.exit_code == 0, res.output
    assert "would refuse" not in res.output


@pytest.mark.parametrize("old,new,needle,messages", [
    ('<refilling value="0"', '<refilling value="7"', '<refilling value="7"',
     ("<refilling>", "value=7 is not an option", "0 (simple full)", "2 (advanced (reverse flows))")),
    ('<particles mkfluid="1" direction="right" />', '<particles mkfluid="1" direction="up" />', 'direction="up"',
     ("direction='up' is not a direction", "custom")),
    ('<imposevelocity mode="2"', '<imposevelocity mode="3"', '<imposevelocity mode="3"',
     ("<imposevelocity>", "mode=3 is not an option", "2 (extrapolated)")),
    ('<particles mkfluid="1" direction="right" />', '<particles mkfluid="7" direction="right" />', 'mkfluid="7"',
     ("no fluid particles of mkfluid 7",)),
])
def test_bad_inout_is_refused_by_check_as_by_run(tmp_path, old, new, needle, messages):
    text = open(os.path.join(CASES, "channel_inout2d.xml")).read()
    assert old in text
    path = tmp_path / "chan.xml"
    path.write_text(text.replace(old, new, 1))
    err = assert_refused(check(path), path, needle, "cannot run this case", *messages)
    with pytest.raises(CaseError) as exc:
        Scene.from_case(load_case(str(path)))
    assert str(exc.value) in err


def test_no_escape_from_the_refusals():
    assert "allow_unsupported" not in inspect.signature(Scene.from_case).parameters
    assert "allow_unsupported" not in inspect.signature(Simulation).parameters


# -- 2. gauges and probes checked at load time ---------------------------------------------------
GAUGE_OK = '<swl name="level"><pointdp coefdp="0.5" /><point0 x="0.2" y="0" z="0" /><point2 x="0.2" y="0" z="0.5" /></swl>'


@pytest.mark.parametrize("gauge,needle,message", [
    (GAUGE_OK.replace("<pointdp", "<pointd"), "<pointd ", "unknown element <pointd> in gauge <swl>"),
    (GAUGE_OK.replace('coefdp="0.5"', 'coefdp="-1"'), "<pointdp", "must be positive"),
    (GAUGE_OK.replace('coefdp="0.5"', 'coefdp="nan"'), "<pointdp", "not a finite number"),
    (GAUGE_OK.replace('coefdp="0.5"', 'coef="0.5"'), "<pointdp", "unknown attribute 'coef'"),
    (GAUGE_OK.replace('<point2 x="0.2" y="0" z="0.5" />', ""), "<swl", "needs <point2"),
    (GAUGE_OK.replace("</swl>", '<computedt value="-1" /></swl>'), "<swl", "must not be negative"),
    (GAUGE_OK + GAUGE_OK, "<swl", "already defined"),
    ('<velocity name="v"><point x="0.2" y="0" z="abc" /></velocity>', "<velocity", "is not a number"),
    ('<force name="f"><target mkbound="7" /></force>', "<target", "mkbound 7 has no boundary particles"),
    ('<mesh name="m"></mesh>', "<mesh", "not supported by sphflex"),
    ('<maxz name="m"><point0 x="0" y="0" z="0" /><distlimit coefdp="1" coefh="1" /></maxz>', "<distlimit",
     "exactly one of"),
])
def test_gauge_typos_are_caught_by_check(tmp_path, gauge, needle, message):
    path = tank(tmp_path, execution=f"<special><gauges>\n{gauge}\n</gauges></special>")
    assert_refused(check(path), path, needle, message)


def test_valid_gauges_load(tmp_path):
    path = tank(tmp_path, execution=f"<special><gauges><default><output value=\"true\" /></default>{GAUGE_OK}"
                                    "</gauges></special>")
    case = load_case(path)
    assert case.special["gauges"][0]["children"][1]["attrs"]["name"] == "level"


@pytest.mark.parametrize("probe,needle,message", [
    ('<probe name="a" dt="0.1" every="3"><point x="0" y="0" z="0" /></probe>', "<probe ", "unknown attribute"),
    ('<probe name="a" dt="0.1"><pt x="0" /></probe>', "<pt", "unknown element <pt>"),
    ('<probe name="a" dt="inf"><point x="0" y="0" z="0" /></probe>', "<probe ", "not a finite number"),
    ('<probe name="a" everysteps="2.5" mk="1"><point x="0" y="0" z="0" /></probe>', "<probe ", "everysteps"),
    ('<probe name="a" dt="0.1" mk="77"><point x="0" y="0" z="0" /></probe>', "<probe ", "mk=77 has no particles"),
    ('<probe name="a" dt="0.1"><point x="0" y="0" z="0" /></probe>', "<probe ", "no flexible structure"),
    ('<probe name="a" dt="0.1"><force mk="10" x="0" /></probe>', "<force", "give all three or none"),
])
def test_probe_typos_are_caught_by_check(tmp_path, probe, needle, message):
    path = tank(tmp_path, execution=f"<special><probes>\n{probe}\n</probes></special>")
    assert_refused(check(path), path, needle, message)


# -- 3. nothing ignored silently -----------------------------------------------------------------
@pytest.mark.parametrize("special,needle,message", [
    ('<damping><dampingzone /></damping>', "<damping>", "damping zones are not supported"),
    ('<timeout><tout time="0" timeout="0.1" /></timeout>', "<timeout>", "variable output interval"),
    ('<outputparts preselection="all"><ignore nparts="2" /></outputparts>', "<outputparts", "writes every particle"),
    ('<initialize><fluidvelocity mkfluid="0" /></initialize>', "<initialize>", "<casedef><initials>"),
    ('<shifting><mode value="1" /></shifting>', "<shifting>", "shifting"),
    ('<savedt><interval value="0.1" /></savedt>', "<savedt>", "summary.csv"),
])
def test_special_elements_without_effect_are_refused(tmp_path, special, needle, message):
    path = tank(tmp_path, execution=f"<special>\n{special}\n</special>")
    assert_refused(check(path), path, needle, "cannot run this case", message)


def test_empty_or_inactive_special_elements_are_accepted_and_said(tmp_path):
    path = tank(tmp_path, execution='<special><savedt/><damping active="false"><dampingzone /></damping></special>')
    res = check(path)
    assert res.exit_code == 0, res.output
    assert "Accepted, without effect in sphflex:" in res.output and "<savedt/>" in res.output


def test_harmless_parameters_are_listed(tmp_path):
    path = tank(tmp_path, params='<parameter key="SavePosDouble" value="1" />')
    res = check(path)
    assert res.exit_code == 0, res.output
    assert "SavePosDouble = 1: sphflex always writes positions in double precision" in res.output


def test_domain_fixed_is_refused_at_load(tmp_path):
    path = tank(tmp_path, params='<parameter key="DomainFixedXmin" value="-1" />')
    assert_refused(check(path), path, 'key="DomainFixedXmin"', "not supported by sphflex", "<simulationdomain>")


def test_every_parameter_says_what_sphflex_does_with_it():
    assert set(HANDLING) == set(SPECS)
    for key, (status, why) in HANDLING.items():
        assert status in ("used", "refused", "refused_changed", "harmless") and why, key


def test_every_example_case_loads_and_none_is_refused():
    refused = {name for name in sorted(os.listdir(CASES)) if name.endswith(".xml")
               and run_problems(load_case(os.path.join(CASES, name)))}
    assert refused == set()


# -- 4. numbers and sizes ------------------------------------------------------------------------
@pytest.mark.parametrize("params,needle,message", [
    ('<parameter key="Visco" value="-1" />', 'key="Visco"', "must not be negative"),
    ('<parameter key="MinFluidStop" value="2" />', 'key="MinFluidStop"', "must lie in 0..1"),
    ('<parameter key="VerletSteps" value="1e300" />', 'key="VerletSteps"', "out of range"),
    ('<parameter key="CoefDtMin" value="nan" />', 'key="CoefDtMin"', "not a finite number"),
])
def test_parameter_numbers_are_checked(tmp_path, params, needle, message):
    path = tank(tmp_path, params=params)
    assert_refused(check(path), path, needle, message)


def test_a_case_too_large_for_memory_is_refused_before_allocating(tmp_path):
    fluid = TANK.split("<setmkfluid", 1)[1]
    path = tank(tmp_path, commands="<setmkfluid" + fluid)
    t0 = time.perf_counter()
    res = check(path, "--dp", "1e-6")          # 1.2e11 points in the fluid box
    err = assert_refused(res, path, "<drawbox><boxfill>solid", "lattice points: too many")
    assert "e+" in err                          # the count is named
    assert time.perf_counter() - t0 < 5         # refused from the count, not after trying


def test_a_domain_too_large_is_refused(tmp_path):
    path = tank(tmp_path)
    text = open(path).read().replace('<pointmax x="1.2"', '<pointmax x="1e300"')
    open(path, "w").write(text)
    assert_refused(check(path), path, "<definition", "too many lattice points")


def test_a_draw_without_mk_is_skipped_with_a_warning(tmp_path):
    # GenCase skips a draw made before any <setmk...> (or after <resetdraw/>) without a word
    # (probe cases state_resetdraw-mk_2d); sphflex gives the same particles and warns on stderr
    skipped = '<drawbox><boxfill>solid</boxfill><point x="0.6" y="0" z="0.05" /><size x="0.2" y="0" z="0.2" /></drawbox>\n'
    path = tank(tmp_path, commands=skipped + TANK)
    (tmp_path / "plain").mkdir()
    assert load_case(path).np == load_case(tank(tmp_path / "plain")).np
    for cmd in (["check", str(path)], ["gencase", str(path), str(tmp_path / "out"), "--no-vtk"]):
        res = CliRunner().invoke(main, cmd)
        line = line_of(path, '<point x="0.6"')
        assert f"sphflex: warning: {path}:{line}: <drawbox>: draws nothing" in res.stderr, res.stderr


def test_gencase_own_variables_replace_a_users(tmp_path):
    # GenCase defines H (the smoothing length), MassBound, MassFluid, Data2D, Data2DPosy once
    # <definition> is read, replacing a <predefinition> variable of that name (probe cases
    # newvar_builtin-H_2d): sphflex does the same and warns
    path = tank(tmp_path)
    text = open(path).read().replace("<definition", '<predefinition><newvarcte H="0.15" /></predefinition>\n<definition', 1)
    open(path, "w").write(text)
    case = load_case(path)
    assert case.variables["H"] == pytest.approx(case.constants.h, rel=1e-15) and case.constants.h != 0.15
    assert any("the variable H (= 0.15) is replaced by GenCase's own H" in w for w in case.warnings), case.warnings
    assert "variable H" in CliRunner().invoke(main, ["check", str(path)]).stderr
