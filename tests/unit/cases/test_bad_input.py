"""Bad input: one clear message with file and line, a non-zero exit, no traceback, no output."""
import subprocess
import sys

from click.testing import CliRunner

from sphflex.cases import load_case
from sphflex.cli import main

BOX = """
<setmkfluid mk="0" />
<drawbox>
    <boxfill>solid</boxfill>
    <point x="0" y="-1" z="0" />
    <size x="1" y="2" z="1" />
</drawbox>
"""

FLEX_MOTION = """
<motion>
    <objreal ref="1"><begin mov="1" start="0" /><mvnull id="1" /></objreal>
</motion>"""

WALLS = """
<setmkbound mk="0" />
<drawbox><boxfill>bottom</boxfill><point x="0" y="-1" z="0" /><size x="2" y="2" z="1" /></drawbox>
<setmkbound mk="1" />
<drawbox><boxfill>solid</boxfill><point x="1" y="-1" z="0.1" /><size x="0.1" y="2" z="0.5" /></drawbox>
"""


def flex(mkbound, mkclamp):
    return f"""<special><flexstrucs><flexstrucbody mkbound="{mkbound}" mkclamp="{mkclamp}">
        <density value="1000" /><youngmod value="1e6" /><poissratio value="0.3" />
        <constitmodel value="1" /><hgfactor value="0.1" />
    </flexstrucbody></flexstrucs></special>"""


def line_of(path, needle, nth=0):
    lines = open(path).read().splitlines()
    hits = [i + 1 for i, ln in enumerate(lines) if needle in ln]
    return hits[nth]


def run_gencase(path, tmp_path, *extra):
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["gencase", str(path), str(out), *extra])
    return res, out


def assert_clean_failure(res, out, *needles):
    text = res.output
    assert res.exit_code == 2, text
    assert "Traceback" not in text
    assert text.count("sphflex: error:") == 1, text
    for n in needles:
        assert n in text, f"{n!r} not in {text!r}"
    assert not out.exists() or not any(out.iterdir())


def test_missing_file(tmp_path):
    res, out = run_gencase(tmp_path / "nope_Def.xml", tmp_path)
    assert_clean_failure(res, out, "nope_Def.xml", "case file not found")


def test_malformed_xml(tmp_path, case_file):
    p = case_file(BOX)
    text = open(p).read().replace("<size x=\"1\" y=\"2\" z=\"1\" />", "<size x=\"1\" y=\"2\" z=\"1\" >")
    open(p, "w").write(text)
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, "malformed XML", f"{p}:")


def test_unknown_element(tmp_path, case_file):
    p = case_file(BOX + '<drawboks />')
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'drawboks')}", "<drawboks>", "drawbox", "accepted")


def test_unknown_attribute(tmp_path, case_file):
    p = case_file(BOX.replace('<setmkfluid mk="0" />', '<setmkfluid mk="0" colour="blue" />'))
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'colour')}", "unknown attribute 'colour'", "mk")


def test_unknown_parameter_key(tmp_path, case_file):
    p = case_file(BOX)
    text = open(p).read().replace('<parameter key="TimeOut"', '<parameter key="TimeOutt"')
    open(p, "w").write(text)
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'TimeOutt')}", "unknown parameter key 'TimeOutt'", "TimeOut")


def test_bad_parameter_choice(tmp_path, case_file):
    p = case_file(BOX)
    text = open(p).read().replace('<parameter key="TimeOut" value="0.1" />',
                                  '<parameter key="Kernel" value="5" /><parameter key="TimeOut" value="0.1" />')
    open(p, "w").write(text)
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'Kernel')}", "'Kernel' = 5", "1, 2")


def test_wrong_value_type(tmp_path, case_file):
    p = case_file(BOX.replace('<size x="1"', '<size x="one"'))
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'one')}", "<size>", "'one' is not a number")


def test_undefined_variable(tmp_path, case_file):
    p = case_file(BOX.replace('<size x="1"', '<size x="#width*2"'))
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'width')}", "undefined variable 'width'")


def test_undefined_list(tmp_path, case_file):
    p = case_file(BOX + '<runlist name="Walls" />', lists='<list name="Other"><setmkvoid /></list>')
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'runlist')}", "undefined list 'Walls'", "Other")


def test_unknown_override_variable(tmp_path, case_file):
    p = case_file(BOX)
    res, out = run_gencase(p, tmp_path, "--var", "widht=2")
    assert_clean_failure(res, out, "widht", "does not define")


def test_structure_not_moving(tmp_path, case_file):
    p = case_file(WALLS, execution=flex(1, 0))          # mkbound 1 has no motion: fixed
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'flexstrucbody')}", "mkbound=1 is a fixed boundary",
                         "moving boundary")


def test_structure_clamp_missing(tmp_path, case_file):
    p = case_file(WALLS, execution=flex(1, 7), extra_casedef=FLEX_MOTION)
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'flexstrucbody')}", "mkclamp=7 has no particles", "0, 1")


def test_structure_block_missing(tmp_path, case_file):
    p = case_file(WALLS, execution=flex(5, 0), extra_casedef=FLEX_MOTION)
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'flexstrucbody')}", "mkbound=5 has no particles")


def test_box_outside_domain(tmp_path, case_file):
    # GenCase skips a shape wholly outside the domain and draws the rest (exploration cases of
    # the held-out probe family): sphflex does the same and warns; a case left with nothing
    # drawn still fails cleanly
    p = case_file(BOX.replace('<point x="0" y="-1" z="0" />', '<point x="10" y="-1" z="0" />'))
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, "yields no particles", f"{p}:")
    p = case_file(BOX + BOX.replace('<point x="0" y="-1" z="0" />', '<point x="10" y="-1" z="0" />'))
    case = load_case(p)
    assert case.np > 0
    assert len(case.warnings) == 1 and "draws nothing: it lies outside the domain" in case.warnings[0]
    assert case.warnings[0].startswith(f"{p}:{line_of(p, '<drawbox>', 1)}: ")


def test_no_particles(tmp_path, case_file):
    p = case_file('<setactive drawpoints="0" />' + BOX)
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, "yields no particles", f"{p}:")


def test_mk_out_of_range(tmp_path, case_file):
    p = case_file(BOX.replace('<setmkfluid mk="0" />', '<setmkfluid mk="9" />'))
    res, out = run_gencase(p, tmp_path)
    line = line_of(p, 'mk="9"')
    assert_clean_failure(res, out, f"{p}:{line}", "mkfluid=9 is outside 0..8")


def test_draw_without_mk(tmp_path, case_file):
    p = case_file(BOX.replace('<setmkfluid mk="0" />', ''))
    res, out = run_gencase(p, tmp_path)
    # GenCase skips a draw without a mk; with nothing else drawn the case has no particles, and
    # the message says why
    assert_clean_failure(res, out, "the case yields no particles", f"{p}:{line_of(p, '<drawbox>')}: <drawbox>: draws nothing: "
                         "no <setmkfluid>, <setmkbound> or <setmkvoid> before it")


def test_motion_file_missing(tmp_path, case_file):
    motion = """<motion><objreal ref="1"><begin mov="1" start="0" />
        <mvfile id="1" duration="1"><file name="gate.csv" fields="2" fieldtime="0" fieldz="1" /></mvfile>
        </objreal></motion>"""
    p = case_file(WALLS, extra_casedef=motion)
    res, out = run_gencase(p, tmp_path)
    assert_clean_failure(res, out, f"{p}:{line_of(p, 'gate.csv')}", "motion file 'gate.csv' not found")


def test_real_process_exit_code(tmp_path, case_file):
    """The installed entry point behaves the same outside click's test runner."""
    p = case_file(BOX.replace('<size x="1"', '<size x="#width*2"'))
    res = subprocess.run([sys.executable, "-m", "sphflex.cli", "gencase", p, str(tmp_path / "o")],
                         capture_output=True, text=True)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    assert f"{p}:{line_of(p, 'width')}" in res.stderr
    assert not (tmp_path / "o").exists()


def _reference_commands():
    """The commands of DualSPHysics' XML format reference: the children of its <mainlist>/<list>."""
    import os

    from lxml import etree

    path = os.path.join(os.path.dirname(__file__), "..", "..", "..", "..", "shared", "dsph", "xml_format",
                        "GenCase_CaseTemplate.xml")
    if not os.path.exists(path):
        return None
    tree = etree.parse(path, etree.XMLParser(recover=True))     # the template has a '<' in one attribute
    return sorted({ch.tag for m in tree.iter("mainlist", "list") for ch in m if isinstance(ch.tag, str)})


def test_every_command_of_the_format_reference_is_drawn_or_refused_by_name(tmp_path, case_file):
    import pytest

    from sphflex.cases.commands import NOT_SUPPORTED, Drawer

    cmds = _reference_commands()
    if cmds is None:
        pytest.skip("../shared/dsph/xml_format/GenCase_CaseTemplate.xml not here")
    known = Drawer.known()
    assert not known & set(NOT_SUPPORTED), "a command is both drawn and listed as not supported"
    assert set(cmds) == known | set(NOT_SUPPORTED), (set(cmds) - known - set(NOT_SUPPORTED), set(NOT_SUPPORTED) - set(cmds))
    for tag in sorted(NOT_SUPPORTED):
        p = case_file(BOX + f"<{tag} />")
        res, out = run_gencase(p, tmp_path)
        assert_clean_failure(res, out, f"{p}:{line_of(p, '<' + tag + ' />')}: <{tag}>: a GenCase command that "
                             f"sphflex does not support ({NOT_SUPPORTED[tag]}")
