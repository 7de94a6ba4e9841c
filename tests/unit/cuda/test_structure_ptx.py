"""The TLSPH structure kernels (sphflex.cuda.structure) compile to PTX for sm_80 and sm_90, and a
pure float32 kernel has no float64 instruction."""
import re

import pytest

pytest.importorskip("numba.cuda")
pytest.importorskip("numba_cuda")

from sphflex.cuda import _cuda, structure  # noqa: E402

CASES = structure.ptx_cases()


def _code(ptx):
    """The PTX without its comments."""
    ptx = re.sub(r"/\*.*?\*/", "", ptx, flags=re.S)
    return "\n".join(line.split("//", 1)[0] for line in ptx.splitlines())


def test_every_flag_value_and_precision_is_covered():
    names = [c[0] for c in CASES]
    assert len(set(names)) == len(names)
    for part in ("deform_2d_ps0", "deform_2d_ps1", "deform_3d_ps0", "deform_3d_ps1", "forces_2d_hg0",
                 "forces_2d_hg1", "forces_3d_hg0", "forces_3d_hg1", "predict_save0", "predict_save1",
                 "verlet_ext_imp0", "verlet_ext_imp1"):
        assert any(n.startswith(part) for n in names), part
    for kern in ("deform", "forces", "predict", "correct", "euler", "drift", "check", "vbar", "table_rows",
                 "drive_rows"):
        for prec in ("f64", "f32", "mixed"):
            assert any(n.startswith(kern) and n.endswith(prec) for n in names), (kern, prec)


@pytest.mark.parametrize("cc", [(8, 0), (9, 0)], ids=["sm80", "sm90"])
@pytest.mark.parametrize("name,pyfunc,argtypes", CASES, ids=[c[0] for c in CASES])
def test_ptx(name, pyfunc, argtypes, cc):
    ptx = _cuda.compile_ptx(pyfunc, argtypes, cc=cc)
    assert ".entry" in ptx
    assert f".target sm_{cc[0]}{cc[1]}" in ptx
    if name.endswith("_f32"):
        assert not re.search(r"\.f64\b|%fd", _code(ptx)), name     # no f64 instruction or register
