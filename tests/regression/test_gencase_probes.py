"""sphflex's particles against GenCase v5.0.185's on the probe cases of ``tests/tools/gencase_probes.py``.

Each probe case is a small DualSPHysics case (a few hundred to a few thousand particles) that
exercises one drawing rule at several dp. ``tests/data/gencase_probes/reference.json.gz`` holds
each case's XML and what GenCase made of it (written by ``python tests/tools/gencase_probes.py
oracle``; the GenCase binary is not needed here). Per case: the same particle set on the lattice
(and off it, within 1e-6 m), the same mk and type per particle, the same blocks in order and the
same constants (dp, h, b, cs0, masses, gamma, rhop0; 1e-9 relative). See docs/gencase-probes.md.

The cases sphflex does not reproduce today are listed in :data:`KNOWN_MISMATCHES` with what
differs; they are strict xfails, so a fix that makes one match fails here until its entry goes.
``python tests/tools/gencase_probes.py compare --known`` lists the entries to add or remove.
All cases take a few seconds: quick tier.
"""
import os

import pytest

from ..tools import gencase_probes as gp

REFERENCE = gp.load_reference() if os.path.exists(gp.REFERENCE) else {"cases": {}}
CASES = REFERENCE["cases"]

#: probe case -> what differs from GenCase (from ``gencase_probes.py compare``; counts are sphflex's
#: particles missing / extra / with another mk or type than GenCase's). docs/gencase-probes.md
#: describes each family.
KNOWN_MISMATCHES = {
    "polygon_pentagon_2d_dp0.01":
        "a point exactly 0.6 dp from a snapped triangle's edge (in its plane), float noise: missing 1, extra 0, wrong 0",
}


def _params():
    out = []
    for name in sorted(CASES):
        if name in KNOWN_MISMATCHES:
            out.append(pytest.param(name, marks=pytest.mark.xfail(strict=True, reason=KNOWN_MISMATCHES[name])))
        else:
            out.append(name)
    return out


@pytest.mark.parametrize("name", _params())
def test_probe_case_same_as_gencase(name, tmp_path):
    res = gp.compare_case(CASES[name], str(tmp_path))
    assert res["ok"], gp.describe(res)


def test_reference_data_present_and_small():
    assert os.path.exists(gp.REFERENCE), "run: python tests/tools/gencase_probes.py oracle DIR --gencase PATH"
    assert len(CASES) >= 200
    assert os.path.getsize(gp.REFERENCE) < 1_000_000


def test_known_mismatches_name_stored_cases():
    assert sorted(set(KNOWN_MISMATCHES) - set(CASES)) == []


def test_generator_still_writes_the_stored_cases():
    """The stored XML is what the generator writes today (else rerun ``oracle``)."""
    cases = gp.all_cases()
    assert sorted(cases) == sorted(CASES)
    changed = [n for n, (_dim, _dp, xml) in cases.items() if CASES[n]["xml"] != xml]
    assert changed == []
