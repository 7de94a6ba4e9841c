"""Every shipped example case, coarse and short, gives its stored golden numbers (golden.json,
written by ``python -m tests.regression.golden``): step count, fluid front and mean height,
structure displacements, the first gauge or probe; a refused case gives its refusal."""
import os

import pytest
from click.testing import CliRunner

from sphflex.cli import main

from . import golden


def test_every_example_case_has_a_golden_run():
    names = {f[:-4] for f in os.listdir(golden.CASES) if f.endswith(".xml")}
    assert names == set(golden.RUNS) | set(golden.REFUSED)
    assert set(golden.load()) == set(golden.RUNS)


@pytest.mark.parametrize("name", sorted(golden.RUNS))
def test_golden_numbers(name):
    want = golden.load()[name]
    got = golden.golden_numbers(name)
    assert got["status"] == "finished" and got["particles"] == want["particles"]
    assert set(got) == set(want), "the run gives other numbers than when golden.json was written"
    assert got.get("series") == want.get("series")
    for key, ref in want.items():
        if key in ("status", "particles", "series"):
            continue
        tol = max(golden.TOLERANCE[key] * abs(ref), golden.FLOOR[key])
        assert abs(got[key] - ref) <= tol, f"{name}: {key} = {got[key]!r}, golden {ref!r} (+- {tol:.3g})"
