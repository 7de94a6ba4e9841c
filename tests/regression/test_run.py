"""sphflex run end to end: run directory contents, determinism, precision, failure modes."""
import json
import os

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from sphflex import load_case
from sphflex.cli import main
from sphflex.solver.simulation import Simulation

from ..conftest import CASES

DAMBREAK = os.path.join(CASES, "dambreak2d.xml")


def test_run_directory(tmp_path):
    out = tmp_path / "run"
    res = CliRunner().invoke(main, ["run", DAMBREAK, "--dp", "0.05", "--tmax", "0.02", "--tout", "0.01",
                                    "--out", str(out)])
    assert res.exit_code == 0, res.output
    for name in ("run.log", "summary.csv", "run.json", "vtk/Part.pvd", "vtk/Part_0000.vtp", "vtk/Part_0002.vtp",
                 "hdf5/Part_0002.h5", "GaugesSwl_Swl_z003.csv", "GaugesSwl_Swl_x02.csv"):
        assert (out / name).exists(), name
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "finished" and info["backend"] == "cpu" and info["steps"] > 10
    assert {"versions", "threads", "git_revision", "timings", "precision"} <= set(info)
    assert info["timings"]["first_step_s"] is not None
    log = (out / "run.log").read_text()
    assert "Scene plan:" in log and "fluid forces" in log and "Part" in log
    with h5py.File(out / "hdf5" / "Part_0002.h5") as f:
        assert f.attrs["time"] == pytest.approx(0.02, abs=1e-3) and f.attrs["step"] == info["steps"]
        for k in ("pos", "vel", "rho", "press", "mk", "type", "id"):
            assert k in f["particles"]
    rows = (out / "summary.csv").read_text().splitlines()
    assert rows[0].startswith("part;time;steps") and len(rows) == 4
    pvd = (out / "vtk" / "Part.pvd").read_text()
    assert pvd.count("<DataSet") == 3
    # an existing run directory is not wiped without --overwrite
    again = CliRunner().invoke(main, ["run", DAMBREAK, "--dp", "0.05", "--tmax", "0.01", "--out", str(out)])
    assert again.exit_code == 2 and "--overwrite" in again.output
    ok = CliRunner().invoke(main, ["run", DAMBREAK, "--dp", "0.05", "--tmax", "0.01", "--out", str(out),
                                   "--overwrite"])
    assert ok.exit_code == 0 and not (out / "hdf5" / "Part_0002.h5").exists()


def test_post_measure(tmp_path):
    out = tmp_path / "run"
    CliRunner().invoke(main, ["run", DAMBREAK, "--dp", "0.05", "--tmax", "0.02", "--tout", "0.01", "--out", str(out)])
    pts = tmp_path / "points.txt"
    pts.write_text("POINTSLIST\n0.5 0 0.2\n0 0 0.5\n1 1 3\n# comment\nPOINTS\n0.3 0 1.0\n")
    res = CliRunner().invoke(main, ["post", "measure", str(out), "--points", str(pts), "--point", "3.5,0,0.1",
                                    "--vars", "press,vel"])
    assert res.exit_code == 0, res.output
    lines = (out / "measure.csv").read_text().splitlines()
    assert len(lines) == 1 + 3
    header = lines[0].split(";")
    assert header[0] == "time [s]" and len(header) == 1 + 5 + 5 * 3
    first = [float(x) for x in lines[1].split(";")]
    rho0, g = 1000.0, 9.81
    # t = 0, hydrostatic column 2 m high: p(0.5, 0.2) ~ rho g (2 + dp/2 - 0.2), p at x=3.5 (dry) = 0
    assert first[1] == pytest.approx(rho0 * g * (2.025 - 0.2), rel=0.03)
    assert first[5] == 0.0
    bad = CliRunner().invoke(main, ["post", "measure", str(out), "--point", "1,2"])
    assert bad.exit_code == 2 and "X,Y,Z" in bad.output


def _state(threads, steps=60):
    case = load_case(DAMBREAK, dp=0.04)
    sim = Simulation(case, threads=threads)
    for _ in range(steps):
        sim.step()
    s = sim.snapshot()
    return s["pos"], s["vel"], s["rho"], sim.time


def test_bitwise_identical_for_1_and_2_threads():
    a = _state(1)
    b = _state(2)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)


def test_float32_close_to_float64():
    case = load_case(DAMBREAK, dp=0.04)
    sims = [Simulation(case, precision=p) for p in ("float64", "float32")]
    for s in sims:
        while s.time < 0.05:
            s.step()
    a, b = (s.snapshot() for s in sims)
    assert sims[1].backend.fluid.pos.dtype == np.float32
    assert np.abs(a["pos"] - b["pos"]).max() < 2e-3          # 5 % of dp after 0.05 s
    assert np.abs(a["rho"] - b["rho"]).max() < 0.5


def test_unstable_run_stops_with_diagnostic(tmp_path):
    src = open(DAMBREAK).read().replace('<parameter key="DtFixed" value="0"', '<parameter key="DtFixed" value="0.002"')
    path = tmp_path / "blow_Def.xml"
    path.write_text(src)
    out = tmp_path / "run"
    res = CliRunner().invoke(main, ["run", str(path), "--dp", "0.05", "--tmax", "1", "--tout", "0.01",
                                    "--out", str(out)])
    assert res.exit_code == 3, res.output
    assert "unstable" in res.output and "Traceback" not in res.output
    parts = sorted(os.listdir(out / "hdf5"))
    assert parts[0] == "Part_0000.h5" and parts[-1].endswith("_unstable.h5")
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "unstable" and info["unstable"]["particles"] > 0
    assert "STOPPED" in (out / "run.log").read_text()


def test_unsupported_effect_is_refused(tmp_path):
    """DualSPHysics' FSI2 file with its mDBC switch on (Boundary=2): refused before the run."""
    text = open(os.path.join(CASES, "turekhron_fsi2.xml")).read()
    assert 'mdbc="false"' in text
    path = tmp_path / "fsi2_mdbc.xml"
    path.write_text(text.replace('mdbc="false"', 'mdbc="true"'))
    res = CliRunner().invoke(main, ["run", str(path), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert "cannot run this case" in res.output and "mDBC" in res.output


def test_run_from_gencase_output(tmp_path):
    g = CliRunner().invoke(main, ["gencase", DAMBREAK, str(tmp_path / "g"), "--dp", "0.05", "--no-vtk"])
    assert g.exit_code == 0, g.output
    out = tmp_path / "run"
    res = CliRunner().invoke(main, ["run", str(tmp_path / "g" / "dambreak2d.h5"), "--tmax", "0.01",
                                    "--out", str(out), "--no-vtk"])
    assert res.exit_code == 0, res.output
    info = json.loads((out / "run.json").read_text())
    with h5py.File(tmp_path / "g" / "dambreak2d.h5") as f:
        assert info["particles"] == len(f["particles"]["mk"]) and info["status"] == "finished"
    assert not (out / "vtk").exists()
