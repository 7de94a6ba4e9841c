"""Every kernel of sphflex.cuda.cells and sphflex.cuda.update compiles to PTX for sm_80 and
sm_90 (the real numba-cuda compiler, no GPU needed): pure float32 kernels carry no float64
instruction, mixed-precision kernels (float64 positions) no float64 arithmetic but the final
position addition (and comparisons, conversions, loads and stores)."""
import re

import pytest

pytest.importorskip("numba.cuda")
pytest.importorskip("numba_cuda")

from numba import types  # noqa: E402

from sphflex.cuda import _cuda, cells, update  # noqa: E402

if _cuda.simulator():   # pragma: no cover - the simulator has no compiler
    pytest.skip("PTX needs the real compiler (NUMBA_ENABLE_CUDASIM is on)", allow_module_level=True)

CASES = [(mod.__name__.rsplit(".", 1)[1], *case) for mod in (cells, update) for case in mod.ptx_cases()]
CCS = ((8, 0), (9, 0))


def _floats(argtypes):
    out = set()
    for t in argtypes:
        t = getattr(t, "dtype", t)
        if isinstance(t, types.Float):
            out.add(t.bitwidth)
    return out


def _instructions(ptx):
    body = "\n".join(line.split("//")[0] for line in ptx.splitlines())
    return set(re.findall(r"\b[a-z]+(?:\.[a-z0-9]+)*\.f64\b", body))


def test_cases_cover_every_kernel_and_precision():
    names = {(m, n.split("[")[0]) for m, n, _, _ in CASES}
    factories = {(m.__name__.rsplit(".", 1)[1], k[len("make_"):]) for m in (cells, update)
                 for k in dir(m) if k.startswith("make_")}
    assert names == factories
    precisions = {frozenset(_floats(a)) for m, n, _, a in CASES if m == "update" and n.startswith("verlet_fluid")}
    assert precisions == {frozenset({64}), frozenset({32}), frozenset({32, 64})}


@pytest.mark.parametrize("cc", CCS, ids=lambda cc: f"sm_{cc[0]}{cc[1]}")
@pytest.mark.parametrize("mod,name,pyfunc,argtypes", CASES, ids=[f"{c[0]}.{c[1]}" for c in CASES])
def test_ptx(mod, name, pyfunc, argtypes, cc):
    ptx = _cuda.compile_ptx(pyfunc, argtypes, cc=cc)
    assert ".entry" in ptx
    assert f".target sm_{cc[0]}{cc[1]}" in ptx
    f64 = _instructions(ptx)
    floats = _floats(argtypes)
    if 64 not in floats:
        assert not f64, f64                 # float32 (or integer) kernel: no float64 at all
    elif 32 in floats:
        arith = {i for i in f64 if i.split(".")[0] in ("mul", "div", "fma", "sqrt", "sub", "neg", "rcp")}
        assert not arith, arith             # mixed: float64 only to add the increment
