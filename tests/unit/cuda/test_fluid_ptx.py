"""Every kernel of sphflex.cuda.fluid compiles to PTX (real numba-cuda compiler, no GPU) for
sm_80 and sm_90, for every flag value and the three precisions; a float32 kernel holds no float64
instruction, a mixed-precision one only the position loads, differences and their casts."""
import re

import pytest

pytest.importorskip("numba.cuda")
pytest.importorskip("numba_cuda")

from sphflex.cuda import _cuda  # noqa: E402
from sphflex.cuda import fluid  # noqa: E402

CASES = list(fluid.ptx_cases())
#: the float64 instructions a mixed-precision kernel may hold: load a position, subtract two,
#: round the difference to float32
MIXED_F64 = {"ld.global.f64", "ld.global.nc.f64", "sub.f64", "sub.rn.f64", "cvt.rn.f32.f64"}


def _nvvm_or_skip():
    try:
        from numba.cuda.cudadrv import nvvm
    except ImportError as exc:     # pragma: no cover - a numba without its CUDA driver module
        pytest.skip(f"numba.cuda's NVVM bindings not importable: {exc}")
    if not nvvm.is_available():
        pytest.skip("CUDA toolkit (NVVM library) not found: PTX cannot be compiled on this machine")


def f64_instructions(ptx):
    """Mnemonics of the float64 instructions of ``ptx`` (comments and register names aside)."""
    code = "\n".join(line.split("//")[0] for line in ptx.splitlines())
    return set(re.findall(r"(?<![\w%.])([a-z][\w.]*\.f64)\b", code))


def test_every_flag_value_and_precision_is_compiled():
    names = [n for n, _, _ in CASES]
    assert len(names) == len(set(names))
    flags = [tuple(int(c) for c in re.findall(r"[KVD](\d)", n)) + (n.split("-")[2],)
             for n in names if n.startswith("fluid_forces")]
    for k, values in enumerate(((1, 2), (0, 1, 2, 3), (0, 1, 2, 3), ("2d", "3d"))):
        assert {f[k] for f in flags} == set(values)
    for kernel in ("pressure", "sps_update", "structure_density", "fluid_forces", "bound_interaction"):
        assert {n.split("-")[-1] for n in names if n.startswith(kernel + "-")} == {"f64", "f32", "mixed"}
    bound = [n for n in names if n.startswith("bound_interaction")]
    assert {n.split("-")[1] for n in bound} >= {"K1V0", "K2V1", "K2V2", "K1V3"}
    assert {n.split("-")[3] for n in bound} == {"fsi", "dbc"}


@pytest.mark.parametrize("cc", [(8, 0), (9, 0)], ids=["sm80", "sm90"])
@pytest.mark.parametrize("name,pyfunc,argtypes", CASES, ids=[c[0] for c in CASES])
def test_kernel_compiles_to_ptx(name, pyfunc, argtypes, cc):
    _nvvm_or_skip()
    ptx = _cuda.compile_ptx(pyfunc, argtypes, cc)
    assert ".entry" in ptx
    assert f".target sm_{cc[0]}{cc[1]}" in ptx
    f64 = f64_instructions(ptx)
    if name.endswith("-f32"):
        assert not f64, f"float64 instructions in a float32 kernel: {sorted(f64)}"
    elif name.endswith("-mixed"):
        assert f64 <= MIXED_F64, f"float64 arithmetic beyond the position differences: {sorted(f64 - MIXED_F64)}"
    else:
        assert "fma.rn.f64" in f64 or "mul.f64" in f64 or "mul.rn.f64" in f64
