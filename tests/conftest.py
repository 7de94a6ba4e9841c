"""Shared test helpers: paths, a minimal case builder."""
from __future__ import annotations

import os
import textwrap

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(ROOT), "shared")
CASES = os.path.join(ROOT, "cases")


def weightless_head(coefsound):
    """The start of a case without gravity (speed of sound ``coefsound`` m/s, rhop0 1000, CFL 0.2):
    ``<?xml ...><case><casedef>`` with its constants and mkconfig, for the small cases of tests."""
    return ('<?xml version="1.0" encoding="UTF-8" ?>\n<case><casedef>\n'
            '<constantsdef><gravity x="0" y="0" z="0" /><rhop0 value="1000" /><gamma value="7" />\n'
            f'<speedsystem value="1" auto="false" /><coefsound value="{coefsound}" />'
            '<speedsound value="0" auto="true" />\n'
            '<coefh value="1.0" /><cflnumber value="0.2" /><hswl value="0" auto="false" /></constantsdef>\n'
            '<mkconfig boundcount="240" fluidcount="10" />\n')


def sphflex(*args):
    """Run the ``sphflex`` command in-process (click's test runner); returns its result."""
    from click.testing import CliRunner

    from sphflex.cli import main

    return CliRunner().invoke(main, [str(a) for a in args])


def one_line_error(res, code=2):
    """The command exited with ``code`` and said one ``sphflex: error:`` line, no traceback;
    returns that line."""
    assert res.exit_code == code, res.output
    assert "Traceback" not in res.output and "internal error" not in res.output, res.output
    lines = [ln for ln in res.output.splitlines() if ln.startswith("sphflex: error:")]
    assert len(lines) == 1, res.output
    return lines[0]


def shared_path(*parts):
    p = os.path.join(SHARED, *parts)
    if not os.path.exists(p):
        pytest.skip(f"reference data not available: {p}")
    return p


CONSTANTS = """
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="20" />
            <speedsound value="0" auto="true" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>"""


def make_case(tmp_path, commands, *, dp=0.1, pmin=(-1, 0, -1), pmax=(3, 0, 3), extra_casedef="",
              execution="", constants=CONSTANTS, predefinition="", lists="", name="Test_Def.xml",
              mkconfig='<mkconfig boundcount="240" fluidcount="9" />', drawmode="full"):
    """Write a small DualSPHysics case file and return its path.

    ``drawmode``: the ``<setdrawmode>`` the main list starts with, as DualSPHysics' examples do
    (GenCase's default without one is ``solid``); ``None`` leaves it out."""
    if drawmode:
        commands = f'<setdrawmode mode="{drawmode}" />\n' + textwrap.dedent(commands)
    text = f"""<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>{constants}
        {mkconfig}
        <geometry>
            {predefinition}
            <definition dp="{dp}">
                <pointmin x="{pmin[0]}" y="{pmin[1]}" z="{pmin[2]}" />
                <pointmax x="{pmax[0]}" y="{pmax[1]}" z="{pmax[2]}" />
            </definition>
            <commands>
                {lists}
                <mainlist>
{textwrap.indent(textwrap.dedent(commands), ' ' * 20)}
                </mainlist>
            </commands>
        </geometry>
        {extra_casedef}
    </casedef>
    <execution>
        {execution}
        <parameters>
            <parameter key="TimeMax" value="1" />
            <parameter key="TimeOut" value="0.1" />
        </parameters>
    </execution>
</case>
"""
    path = tmp_path / name
    path.write_text(text)
    return str(path)


@pytest.fixture
def case_file(tmp_path):
    def _make(commands, **kw):
        return make_case(tmp_path, commands, **kw)
    return _make


# tests/cuda_sim runs the CUDA kernels in numba's simulator, which must be switched on before
# numba.cuda is first imported: it is collected only in a process started with
# NUMBA_ENABLE_CUDASIM=1 (tests/unit/cuda/test_simulator_suite.py starts one), or with
# SPHFLEX_CUDA_DEVICE_TESTS=1 on a machine with a GPU (benchmarks/gpu_check.py)
CUDA_TIER = (os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0")
             or os.environ.get("SPHFLEX_CUDA_DEVICE_TESTS", "0") not in ("", "0"))
collect_ignore = [] if CUDA_TIER else ["cuda_sim"]
