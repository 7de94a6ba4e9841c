"""The scene plan executes: the operator names ``sphflex check --json`` prints are the ones the
driver runs in a time step (the gauges run at outputs), and no operator outside the plan runs."""
import json
import os

import pytest

from sphflex import load_case
from sphflex.solver.simulation import Simulation

from ...conftest import CASES, sphflex

# (case file, dp): a fluid with gauges (Verlet), a coupled plate (symplectic, sub-stepped),
# a rolling tank (prescribed motion, a coupled beam on a moving clamp), a structure alone, FSI2
# (inlet/outlet zones, shifting, a coupled beam)
PLANS = [("dambreak2d.xml", 0.05), ("hydrostatic_plate_gencase.xml", None), ("rollingtank_hanging.xml", 0.004),
         ("csm3.xml", None), ("turekhron_fsi2.xml", 0.01)]


@pytest.mark.parametrize("name,dp", PLANS, ids=[p[0] for p in PLANS])
def test_printed_plan_is_the_executed_plan(name, dp):
    path = os.path.join(CASES, name)
    args = ["check", path, "--json"] + (["--dp", dp] if dp else [])
    res = sphflex(*args)
    assert res.exit_code == 0, res.output
    printed = [o["name"] for o in json.loads(res.output)["operators"]]
    case = load_case(path, dp=dp) if dp else load_case(path)
    sim = Simulation(case)
    assert [o.name for o in sim.scene.operators] == printed
    sim.advance(1.0, max_steps=2)
    assert sim.nstep >= 1
    assert sim.executed == set(printed) - {"gauges"}
    # the interaction calls are exactly the operations the operators name
    calls = {c for o in sim.scene.operators for c in o.calls}
    assert {c for _, c in sim.scene.interaction} <= calls


def test_absent_effects_are_not_in_the_interaction():
    sim = Simulation(load_case(os.path.join(CASES, "dambreak2d.xml"), dp=0.05))
    sc = sim.scene
    assert [c for _, c in sc.interaction] == ["sort_fluid", "fluid_forces", "boundary_density"]
    # no zones, no shifting: none of their state exists
    assert sc.inout is None and not sc.shifting and sim.backend.inout is None
    assert not sim.backend.fluid.has("zone") and not sim.backend.fluid.has("shiftgrad")
    assert sim.backend.fluid.capacity is None
