"""Seeded fuzzing of the case reader: a mutated case loads or fails with a CaseError, nothing else.

The shipped examples (``cases/*.xml``, at a coarse dp so each load takes milliseconds) and a small
synthetic case that uses gauges, probes, initials, motion and a flexible structure are mutated
with a seeded :class:`random.Random`: a number replaced by ``nan``, ``inf``, ``1e300``, ``-1``,
``0``, an empty string ...; an attribute or tag renamed or dropped; the text cut short. Every
mutant must either load with finite positions or raise :class:`sphflex.errors.CaseError` naming
its file; a traceback of any other exception is a bug. 2,500 mutants (``MUTANTS`` per source):
28 s on the 2-core development machine (14 s of CPU; 3,000 took 54 s while other work shared
its cores).
"""
import glob
import os
import random
import re
import traceback
import warnings

import numpy as np
import pytest
from click.testing import CliRunner

from sphflex import load_case
from sphflex.cli import main
from sphflex.errors import CaseError

from ...conftest import CASES, make_case

#: mutants per source file (9 examples + 1 synthetic case)
MUTANTS = 250
SEED = 16

_NUMBER = re.compile(r'(?<=")[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?=")|(?<=")#[^"]*(?=")')
_ATTR = re.compile(r'\s([A-Za-z_]\w*)="[^"]*"')
_TAG = re.compile(r"<([A-Za-z_]\w*)")
BAD_NUMBERS = ["nan", "inf", "-inf", "1e300", "-1e300", "-1", "0", "", "1e-300", "1e30", "2.5", "#1/0", "#10^400",
               "abc"]

SYNTHETIC_COMMANDS = """
<setmkbound mk="0" />
<drawbox><boxfill>bottom | left | right</boxfill><point x="0" y="-1" z="0" /><size x="1" y="2" z="0.6" /></drawbox>
<setmkbound mk="1" />
<drawbox><boxfill>solid</boxfill><point x="0.6" y="0" z="0" /><size x="0.05" y="0" z="0.3" /></drawbox>
<setmkfluid mk="0" />
<drawbox><boxfill>solid</boxfill><point x="0.05" y="0" z="0.05" /><size x="0.4" y="0" z="0.3" /></drawbox>
"""

SYNTHETIC_CASEDEF = """
<initials><velocity mkfluid="0" x="0.1" y="0" z="0" /></initials>
<motion><objreal ref="1"><begin mov="1" start="0" /><mvnull id="1" /></objreal></motion>
"""

SYNTHETIC_EXECUTION = """
<special>
    <gauges>
        <default><computedt value="0.01" /><output value="true" /></default>
        <swl name="level"><pointdp coefdp="0.5" /><point0 x="0.2" y="0" z="0.02" /><point2 x="0.2" y="0" z="0.5" /></swl>
        <velocity name="v"><point x="0.2" y="0" z="0.1" /></velocity>
        <maxz name="top"><point0 x="0.2" y="0" z="0" /><height value="0.5" /><distlimit coefdp="1" /></maxz>
        <force name="wall"><target mkbound="0" /></force>
    </gauges>
    <probes><probe name="tip" dt="0.01"><point x="0.62" y="0" z="0.3" /></probe>
            <probe name="f" everysteps="5"><force mk="11" x="0.6" y="0" z="0" /></probe></probes>
    <flexstrucs><flexstrucbody mkbound="1" mkclamp="0">
        <density value="1000" /><youngmod value="1e6" /><poissratio value="0.3" />
        <constitmodel value="1" /><hgfactor value="0.1" />
    </flexstrucbody></flexstrucs>
</special>
"""


def mutate(text, rng):
    """One random change of ``text``; returns (mutant, what was done)."""
    kind = rng.choices(["number", "attr", "drop", "tag", "cut"], weights=[6, 2, 1, 2, 1])[0]
    if kind == "number":
        m = rng.choice(list(_NUMBER.finditer(text)))
        return text[:m.start()] + rng.choice(BAD_NUMBERS) + text[m.end():], kind
    if kind in ("attr", "drop"):
        m = rng.choice(list(_ATTR.finditer(text)))
        if kind == "drop":
            return text[:m.start()] + text[m.end():], kind
        return text[:m.start(1)] + m.group(1) + "x" + text[m.end(1):], kind
    if kind == "tag":
        m = rng.choice(list(_TAG.finditer(text)))
        return text[:m.start(1)] + m.group(1) + "x" + text[m.end(1):], kind
    return text[:rng.randrange(len(text))], kind


def _coarse_dp(path):
    """The coarsest of dp x (16, 8, 4, 2, 1) at which ``path`` still loads (the examples are fine)."""
    dp0 = load_case(path).definition.dp
    for f in (16, 8, 4, 2):
        try:
            load_case(path, dp=dp0 * f)
            return dp0 * f
        except CaseError:
            continue
    return None


@pytest.fixture(scope="module")
def sources(tmp_path_factory):
    """(name, text, dp) for every source case; dp ``None``: the case's own (a few hundred points)."""
    out = []
    for path in sorted(glob.glob(os.path.join(CASES, "*.xml"))):
        out.append((os.path.basename(path), open(path).read(), _coarse_dp(path)))
    synth = make_case(tmp_path_factory.mktemp("synthetic"), SYNTHETIC_COMMANDS, dp=0.02, pmin=(-0.1, 0, -0.1),
                      pmax=(1.2, 0, 0.8), extra_casedef=SYNTHETIC_CASEDEF, execution=SYNTHETIC_EXECUTION)
    assert load_case(synth).np > 100      # the synthetic case itself is valid
    out.append(("synthetic_Def.xml", open(synth).read(), None))
    return out


def test_mutated_cases_fail_only_with_case_errors(sources, tmp_path):
    rng = random.Random(SEED)
    loaded = refused = 0
    bugs = {}          # (exception, where it was raised) -> (source, mutation, message, mutant)
    for name, text, dp in sources:
        path = tmp_path / name
        for _ in range(MUTANTS):
            mutant, kind = mutate(text, rng)
            path.write_text(mutant)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)   # numpy on a mutant's numbers; not the point here
                try:
                    case = load_case(str(path), dp=dp)
                except CaseError as exc:
                    refused += 1
                    assert exc.where.file and name in exc.where.file, (kind, str(exc))
                    continue
                except Exception as exc:      # noqa: BLE001 - that is the bug this test looks for
                    frame = traceback.extract_tb(exc.__traceback__)[-1]
                    key = (type(exc).__name__, f"{os.path.basename(frame.filename)}:{frame.lineno}")
                    bugs.setdefault(key, (name, kind, str(exc), mutant))
                    continue
            loaded += 1
            assert np.isfinite(case.particles.pos).all(), (name, kind)
    if bugs:
        (exc, at), (name, kind, msg, mutant) = next(iter(bugs.items()))
        listing = "\n".join(f"  {e} at {w}: {v[0]}, {v[1]} mutation: {v[2]}" for (e, w), v in bugs.items())
        pytest.fail(f"{len(bugs)} kind(s) of traceback:\n{listing}\n--- first mutant ---\n{mutant}")
    # both outcomes occur: the mutations neither all break nor all miss the cases
    assert loaded > 0.05 * (loaded + refused) and refused > 0.5 * (loaded + refused), (loaded, refused)


def test_cli_check_of_a_mutated_case(tmp_path):
    text = open(os.path.join(CASES, "dambreak2d.xml")).read()
    mutant, n = re.subn(r'(<definition dp=")[^"]*"', r'\1nan"', text)
    assert n == 1
    path = tmp_path / "dambreak2d_nan_Def.xml"
    path.write_text(mutant)
    line = next(i + 1 for i, ln in enumerate(mutant.splitlines()) if "<definition dp=" in ln)
    res = CliRunner().invoke(main, ["check", str(path)])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    msg = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(msg) == 1, res.output
    assert f"dambreak2d_nan_Def.xml:{line}:" in msg[0] and "not a finite number" in msg[0], msg[0]
