"""A scene runs only what it calls for: absent effects are not built, allocated or compiled in."""
import json
import os
import subprocess
import sys
import textwrap

import pytest

from sphflex import load_case
from sphflex.solver.scene import Scene
from sphflex.solver.simulation import Simulation

from ...conftest import CASES


def with_params(tmp_path, **params):
    text = open(os.path.join(CASES, "dambreak2d.xml")).read()
    for k, v in params.items():
        import re
        text, n = re.subn(rf'<parameter key="{k}" value="[^"]*"', f'<parameter key="{k}" value="{v}"', text)
        assert n == 1, k
    p = tmp_path / "case_Def.xml"
    p.write_text(text)
    return str(p)


def test_plan_lists_only_requested_effects(tmp_path):
    full = Scene.from_case(load_case(os.path.join(CASES, "dambreak2d.xml"), dp=0.05))
    assert (full.visc, full.ddt) == (1, 2)
    names = [o.name for o in full.operators]
    assert names == ["cell sort", "fluid forces", "boundary density", "time step", "gauges"]
    assert "artificial viscosity" in full.plan() and "Fourtakas DDT" in full.plan()
    bare = load_case(with_params(tmp_path, Visco=0, DensityDT=0), dp=0.05)
    sc = Scene.from_case(bare)
    assert (sc.visc, sc.ddt) == (0, 0)
    assert "viscosity" not in sc.plan() and "DDT" not in sc.plan()
    sim = Simulation(bare)
    f = sim.backend.fluid
    assert not f.has("tau") and not f.has("gradvel")     # no SPS arrays either


def test_sps_arrays_only_with_sps(tmp_path):
    sim = Simulation(load_case(with_params(tmp_path, ViscoTreatment=2, Visco="1e-6"), dp=0.05))
    assert sim.scene.visc == 2 and sim.backend.fluid.has("tau") and sim.backend.fluid.has("gradvel")
    assert "SPS stress" in sim.scene.plan()


PROBE = textwrap.dedent("""
    import json, os, sys
    import numpy as np
    from sphflex import load_case
    from sphflex.solver.simulation import Simulation
    from sphflex.solver import interactions as ia
    case = load_case(sys.argv[1], dp=0.05)
    sim = Simulation(case)
    sim.interact()
    out = {}
    be = sim.backend
    f, b, g = be.fluid, be.bound, be.grid
    for visc in (0, 1):
        for ddt in (0, 2):
            args = (2, visc, ddt, 2, be.vw, f.pos, f.vel, f.rho, f.press, be._nosps, be.fcellstart,
                    ia.occupied(be.fcellstart), b.pos, b.vel, b.rho, b.press, be.bcellstart,
                    int(g.n[0]), int(g.n[1]), int(g.n[2]), 1, be.C, be._bufs, be._bufb, be.vq_scale,
                    f.ace, f.drho, f.viscdt, be._nosps)
            ia.fluid_forces(*args)
    for sig, cres in ia.fluid_forces.overloads.items():
        key = "%d%d" % (sig[1].literal_value, sig[2].literal_value)
        ir = cres.library.get_llvm_str()
        out[key] = {"instructions": sum(1 for l in ir.splitlines() if l.startswith("  ") and "=" in l),
                    "pow": ir.count("@llvm.pow")}
    print(json.dumps(out))
""")


@pytest.mark.validation
def test_absent_effects_are_compiled_out(tmp_path):
    """The specialisation without viscosity and diffusion holds none of their instructions.

    In the validation tier: it compiles four specialisations of the fluid loop into a fresh
    cache (about 2.5 minutes on two cores)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))   # a fresh compilation we can inspect
    res = subprocess.run([sys.executable, "-c", PROBE, os.path.join(CASES, "dambreak2d.xml")],
                         capture_output=True, text=True, env=env, timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    n = {k: v["instructions"] for k, v in json.loads(res.stdout.strip().splitlines()[-1]).items()}
    assert n["00"] < n["10"] < n["12"]
    assert n["00"] < n["02"] < n["12"]
    # viscosity and diffusion each add real work that the bare loop does not carry
    assert n["10"] - n["00"] > 20 and n["02"] - n["00"] > 20
