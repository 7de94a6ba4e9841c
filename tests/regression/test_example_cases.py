"""Every shipped example case generates through the CLI and keeps its particle count."""
import glob
import os

import h5py
import pytest
from click.testing import CliRunner

from sphflex.cli import main

from ..conftest import CASES

EXPECTED = {"dambreak2d": 21001, "csm3": 699, "csm3_native": 625, "csm1_static": 699, "dambreak_fsi2d": 29001, "rollingtank_deep": 83248,
            "hydrostatic_plate": 85022, "hydrostatic_plate_gencase": 86079,
            "rollingtank_hanging": 50022, "turekhron_fsi2": 173400,
            "cantilever3d": 1125, "csm3_3d": 3429, "channel_inout2d": 1621}
#: cases too large for the quick tier at their own dp: (dp, count) there; the full count in the
#: validation tier
LARGE = {"dambreak_fsi3d": ((0.004, 327696), 2503102)}


def test_every_case_is_listed():
    names = {os.path.basename(p)[:-4] for p in glob.glob(os.path.join(CASES, "*.xml"))}
    assert names <= set(EXPECTED) | set(LARGE), names - set(EXPECTED) - set(LARGE)


def _gencase_count(tmp_path, name, dp=None):
    args = ["gencase", os.path.join(CASES, f"{name}.xml"), str(tmp_path), "--no-vtk"]
    if dp is not None:
        args += ["--dp", str(dp)]
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    with h5py.File(tmp_path / f"{name}.h5") as f:
        return len(f["particles"]["mk"])


@pytest.mark.parametrize("name", sorted(LARGE))
def test_gencase_large_example_coarse(tmp_path, name):
    (dp, count), _ = LARGE[name]
    assert _gencase_count(tmp_path, name, dp) == count


@pytest.mark.validation
@pytest.mark.parametrize("name", sorted(LARGE))
def test_gencase_large_example(tmp_path, name):
    assert _gencase_count(tmp_path, name) == LARGE[name][1]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_gencase_example(tmp_path, name):
    path = os.path.join(CASES, f"{name}.xml")
    if not os.path.exists(path):
        pytest.skip("not shipped")
    assert _gencase_count(tmp_path, name) == EXPECTED[name]
