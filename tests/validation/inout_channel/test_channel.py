"""Inlet/outlet zones: the Poiseuille channel (cases/channel_inout2d.xml: a steady parabolic
inlet, an extrapolated outlet, DBC walls, Re 6.7) at 40 particles across against the analytic
parabola. The issue's targets: the flux within 2 % of the imposed inflow, the core profile
(|z - H/2| < H/4) within 3 % of the parabola, no void or clump at either zone. 20 across is in
the quick tier (tests/unit/solver/test_shifting.py); 20/40/80 with their cost in
docs/validation.md ("Inlet/outlet channel", benchmarks/inout_channel.py). DualSPHysics v5.4
with DBC walls on such a channel at 20 across, as the issue reports it: 23-26 % slow at the
centre, about 11 % less flux than the inlet imposes."""
import os

import pytest

from sphflex.post import channel as ch
from sphflex.runner import open_case, run

from ...conftest import CASES

pytestmark = pytest.mark.validation


def test_channel_40_across(tmp_path):
    """Started from the steady state (the parabola everywhere, the inlet at full speed from
    t = 0) so that 2 s of flow (two thirds of a flow-through) test what the zones keep up, not
    how the channel develops (that is the quick tier's 20-across run, from rest)."""
    text = open(os.path.join(CASES, "channel_inout2d.xml")).read()
    ramp = '<timevalue time="0.0" v="0" v2="0.0" v3="0.0"'
    assert ramp in text
    xml = tmp_path / "steady.xml"
    xml.write_text(text.replace(ramp, '<timevalue time="0.0" v="0" v2="1.0" v3="0.0"'))
    case = open_case(str(xml), dp=0.025)
    ps = case.particles
    fl = ps.type == 3
    ps.vel[fl, 0] = ch.poiseuille(ps.pos[fl, 2], 1.0, 0.0, 1.0)
    out = str(tmp_path / "r40")
    info = run(case, out, tmax=2.0, tout=0.1, vtk=False, echo=lambda s: None)
    assert info["status"] == "finished"
    res = ch.channel_errors(out, t_from=1.0)
    assert abs(res["flux_error"]) < 0.02, res
    assert res["core_error"] < 0.03, res
    lo, hi = res["zone_band_ratio"]
    assert 0.9 < lo and hi < 1.1, res
    # no clump: measured 0.63 dp at the inlet's wall corners (the released near-wall row moves
    # 0.4 dp away from the DBC wall as it leaves the zone); a clump would be below 0.5 dp
    assert res["min_distance"] > 0.5, res
    assert res["lost"] == 0 and res["min_count_ratio"] > 0.97, res
