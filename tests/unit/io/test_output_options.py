"""Output size options of ``sphflex run`` (HDF5 compression, VTK every Nth output, VTK of chosen
particles) and the post-processing outputs that must say what they hold (issue 16): measure
points in the header, far or dry points, runs without fluid, 2-D forces per metre, track
points far from every particle.

One tiny case throughout (dam break at dp = 0.05, float64), so nothing new is compiled.
"""
import json
import os
import shutil

import h5py
import numpy as np
import pytest

from sphflex.io.vtk import read_vtp

from ...conftest import CASES, one_line_error, sphflex

DAMBREAK = os.path.join(CASES, "dambreak2d.xml")
TINY = ["--dp", "0.05", "--tmax", "0.002", "--tout", "0.001"]
BOUND_MK = 10       # the tank's mk in the snapshots (mkbound 0 + fluidcount 9 + 1)


@pytest.fixture(scope="module")
def lzf_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("lzf") / "run"
    res = sphflex("run", DAMBREAK, *TINY, "--out", out, "--compress", "lzf", "--vtk-every", "2",
                  "--vtk-only", "fluid")
    assert res.exit_code == 0, res.output
    return out


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    """The CLI's defaults (gzip), VTK of the tank only."""
    out = tmp_path_factory.mktemp("gz") / "run"
    res = sphflex("run", DAMBREAK, *TINY, "--out", out, "--vtk-only", f"mk={BOUND_MK}")
    assert res.exit_code == 0, res.output
    return out


def test_compression_vtk_every_and_only(lzf_run):
    out = lzf_run
    assert sorted(os.listdir(out / "hdf5")) == ["Part_0000.h5", "Part_0001.h5", "Part_0002.h5"]
    assert sorted(os.listdir(out / "vtk")) == ["Part.pvd", "Part_0000.vtp", "Part_0002.vtp"]
    assert (out / "vtk" / "Part.pvd").read_text().count("<DataSet") == 2
    with h5py.File(out / "hdf5" / "Part_0002.h5") as f:
        g = f["particles"]
        assert g["pos"].compression == "lzf" and g["pos"].shuffle
        nfluid = int((g["type"][...] == 3).sum())
        ids_fluid = np.sort(g["id"][...][g["type"][...] == 3])
    assert b'compressor="vtkLZ4DataCompressor"' in (out / "vtk" / "Part_0002.vtp").read_bytes()[:400]
    pos, fields = read_vtp(str(out / "vtk" / "Part_0002.vtp"))
    assert len(pos) == nfluid and set(np.unique(fields["type"])) == {3}
    np.testing.assert_array_equal(np.sort(fields["id"]), ids_fluid)
    info = json.loads((out / "run.json").read_text())
    assert info["output"] == {"vtk": True, "vtk_every": 2, "vtk_only": ["fluid"], "compress": "lzf"}


def test_default_is_gzip_and_mk_selection(default_run):
    out = default_run
    with h5py.File(out / "hdf5" / "Part_0001.h5") as f:
        assert f["particles"]["vel"].compression == "gzip"
    assert b'compressor="vtkZLibDataCompressor"' in (out / "vtk" / "Part_0001.vtp").read_bytes()[:400]
    pos, fields = read_vtp(str(out / "vtk" / "Part_0001.vtp"))
    assert set(np.unique(fields["mk"])) == {BOUND_MK} and len(pos) > 0


def test_compressed_run_resumes(lzf_run, tmp_path):
    out = tmp_path / "run"
    shutil.copytree(lzf_run, out)
    res = sphflex("run", DAMBREAK, "--dp", "0.05", "--tmax", "0.003", "--tout", "0.001", "--out", out, "--resume",
                  "--compress", "lzf", "--vtk-every", "2", "--vtk-only", "fluid")
    assert res.exit_code == 0, res.output
    assert (out / "hdf5" / "Part_0003.h5").exists() and not (out / "vtk" / "Part_0003.vtp").exists()


@pytest.mark.parametrize("args, message", [
    (["--vtk-every", "0"], "--vtk-every must be a positive count, got 0"),
    (["--vtk-only", "water"], "--vtk-only 'water': expected fluid, bound, structure or mk=LIST"),
    (["--vtk-only", "mk=a"], "mk=LIST takes integers and ranges"),
    (["--vtk-only", "mk=999"], "the case has no particles of those mk (mk present: 1, 10)"),
])
def test_bad_output_options(tmp_path, args, message):
    out = tmp_path / "run"
    assert message in one_line_error(sphflex("run", DAMBREAK, *TINY, "--out", out, *args))
    assert not out.exists()


# -- post measure ----------------------------------------------------------------------------------
def test_measure_header_names_the_points(default_run, tmp_path):
    csv = tmp_path / "m.csv"
    res = sphflex("post", "measure", default_run, "--point", "0.5,0,0.2", "--point", "0.25,0,1.5",
                  "--vars", "press,vel", "--out", csv)
    assert res.exit_code == 0 and "warning" not in res.output, res.output
    header = csv.read_text().splitlines()[0].split(";")
    assert header == ["time [s]", "press_p0(x=0.5,y=0,z=0.2) [Pa]", "press_p1(x=0.25,y=0,z=1.5) [Pa]",
                      "vel.x_p0(x=0.5,y=0,z=0.2) [m/s]", "vel.y_p0(x=0.5,y=0,z=0.2) [m/s]",
                      "vel.z_p0(x=0.5,y=0,z=0.2) [m/s]", "vel.x_p1(x=0.25,y=0,z=1.5) [m/s]",
                      "vel.y_p1(x=0.25,y=0,z=1.5) [m/s]", "vel.z_p1(x=0.25,y=0,z=1.5) [m/s]"]


def test_measure_refuses_a_point_outside_the_domain(default_run, tmp_path):
    line = one_line_error(sphflex("post", "measure", default_run, "--point", "10,0,10", "--out", tmp_path / "m.csv"))
    assert "point p0(x=10,y=0,z=10) is 8.139 m outside the simulation domain" in line
    assert "farther than 2h = 0.1414 m" in line and "--max-distance" in line
    assert not (tmp_path / "m.csv").exists()
    res = sphflex("post", "measure", default_run, "--point", "10,0,10", "--max-distance", "20",
                  "--out", tmp_path / "m.csv")
    assert res.exit_code == 0, res.output


def test_measure_warns_of_a_point_no_fluid_reached(default_run, tmp_path):
    """Inside the tank but dry all along: MeasureTool's dry value (0), and a warning naming it;
    --dry-value nan tells dry from zero."""
    csv = tmp_path / "m.csv"
    res = sphflex("post", "measure", default_run, "--point", "3.5,0,0.1", "--point", "0.5,0,0.2",
                  "--vars", "press", "--out", csv)
    assert res.exit_code == 0, res.output
    assert ("sphflex: warning: no fluid reached p0(x=3.5,y=0,z=0.1) in any of the 3 snapshots: "
            "its columns hold the dry value 0") in res.output
    rows = [[float(x) for x in r.split(";")] for r in csv.read_text().splitlines()[1:]]
    assert all(r[1] == 0.0 and r[2] > 1e4 for r in rows)
    res = sphflex("post", "measure", default_run, "--point", "3.5,0,0.1", "--vars", "press", "--dry-value", "nan",
                  "--out", csv)
    assert res.exit_code == 0, res.output
    assert all(np.isnan(float(r.split(";")[1])) for r in csv.read_text().splitlines()[1:])
    assert "expected a number or nan" in one_line_error(sphflex("post", "measure", default_run, "--point", "1,0,1",
                                                            "--dry-value", "dry"))


def test_measure_refuses_a_run_without_fluid(default_run, tmp_path):
    run = tmp_path / "nofluid"
    (run / "hdf5").mkdir(parents=True)
    shutil.copy(default_run / "hdf5" / "Part_0000.h5", run / "hdf5")
    with h5py.File(run / "hdf5" / "Part_0000.h5", "r+") as f:
        t = f["particles"]["type"]
        t[...] = np.zeros_like(t[...])
    line = one_line_error(sphflex("post", "measure", run, "--point", "0.5,0,0.2"))
    assert f"{run} has no fluid particles" in line
    assert not (run / "measure.csv").exists()


# -- post track ------------------------------------------------------------------------------------
def test_track_refuses_a_far_point(default_run, tmp_path):
    line = one_line_error(sphflex("post", "track", default_run, "--point", "10,0,10", "--out", tmp_path / "t.csv"))
    assert "--point 10,0,10: the nearest particle" in line and "m away, farther than 2h = 0.1414 m" in line
    assert "--max-distance" in line and not (tmp_path / "t.csv").exists()
    res = sphflex("post", "track", default_run, "--point", "10,0,10", "--max-distance", "20",
                  "--out", tmp_path / "t.csv")
    assert res.exit_code == 0, res.output
    res = sphflex("post", "track", default_run, "--point", "0.5,0,0.5", "--mk", "1", "--out", tmp_path / "t.csv")
    assert res.exit_code == 0 and "3 times" in res.output, res.output


# -- post forces -----------------------------------------------------------------------------------
def test_forces_are_per_metre_in_2d(default_run, tmp_path):
    from sphflex.post.forces import header

    assert header(3).startswith("time [s];fx [N];fy [N];fz [N];mx [N m]")
    csv = tmp_path / "f.csv"
    res = sphflex("post", "forces", default_run, "--mk", BOUND_MK, "--out", csv)
    assert res.exit_code == 0, res.output
    assert csv.read_text().splitlines()[0] == ("time [s];fx [N/m];fy [N/m];fz [N/m];mx [N m/m];my [N m/m];"
                                               "mz [N m/m];particles")


# -- the translation of system errors --------------------------------------------------------------
@pytest.mark.parametrize("exc, message", [
    (OSError(30, "Read-only file system"), "cannot write to /o/f.h5: Read-only file system"),
    (OSError(122, "Disk quota exceeded"), "disk quota exceeded writing /o/f.h5"),
    (OSError(None, "Unable to create file (file write failed: errno = 28, error message = 'No space')"),
     "no space left on device writing /o/f.h5"),
    (NotADirectoryError(20, "Not a directory", "/o"), "cannot write to /o: Not a directory"),
])
def test_output_errors_are_translated(exc, message):
    from sphflex.errors import OutputError
    from sphflex.io.atomic import output_errors

    with pytest.raises(OutputError) as info:
        with output_errors("/o/f.h5"):
            raise exc
    assert str(info.value) == message and info.value.exit_code == 2


def test_other_system_errors_stay_bugs():
    from sphflex.io.atomic import output_errors

    with pytest.raises(OSError) as info:
        with output_errors("/o/f.h5"):
            raise OSError(5, "Input/output error")
    assert type(info.value) is OSError
