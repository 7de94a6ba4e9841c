"""``sphflex post plot`` (issue 21): a real figure per record family, a reference overlay whose
numbers are the convention's, and ``run --plot``.

Headless (matplotlib's Agg); the records are written by hand in the run directory's layout, or
taken from the stored CSM3 run in tests/data (records only, no snapshots).
"""
import json
import os
import re
import shutil

import numpy as np
import pytest

from sphflex.post.plot import compare_series, panels, plot_run
from sphflex.post.records import read_csv, run_records

from ...conftest import CASES, ROOT, one_line_error, shared_path, sphflex

imageio = pytest.importorskip("imageio.v3")

STORED = os.path.join(ROOT, "tests", "data", "runs", "csm3_native_across4")


def _write(path, header, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as fh:
        fh.write(";".join(header) + "\n")
        for r in rows:
            fh.write(";".join("" if v is None else f"{v:.9g}" for v in r) + "\n")


@pytest.fixture
def run_dir(tmp_path):
    """A 2-D run's records: the table, a gauge, a probe with two points, a flexible body."""
    d = tmp_path / "run"
    t = np.linspace(0.0, 2.0, 201)
    _write(str(d / "summary.csv"), "part;time;steps;particles;fluid;excluded_pos;excluded_rho;dt_min;dt_max;"
           "wall_s;wall_per_sim_s".split(";"),
           [(k, tk, 10 * k, 500, 400 - (k > 100), int(k > 100), 0, None if k == 0 else 1e-5, None if k == 0 else 2e-5,
             0.1 * k, 5.0) for k, tk in enumerate(t)])
    _write(str(d / "GaugesSwl_wave.csv"), ["time [s]", "swl.x [m]", "swl.y [m]", "swl.z [m]"],
           [(tk, 0.2, 0.0, 0.5 + 0.01 * np.sin(3 * tk)) for tk in t])
    _write(str(d / "probes" / "tip.csv"), ["time [s]", "step", "x_0 [m]", "y_0 [m]", "z_0 [m]", "ux_0 [m]",
                                           "uy_0 [m]", "uz_0 [m]", "x_1 [m]", "y_1 [m]", "z_1 [m]", "ux_1 [m]",
                                           "uy_1 [m]", "uz_1 [m]"],
           [(tk, k, 0.6, 0, 0.2 - 0.05 * (1 - np.cos(2 * np.pi * tk)), 0, 0, -0.05 * (1 - np.cos(2 * np.pi * tk)),
             0.3, 0, 0.2, 0.001 * tk, 0, -0.02 * (1 - np.cos(2 * np.pi * tk))) for k, tk in enumerate(t)])
    _write(str(d / "structure_mk12.csv"), "time;step;kinetic;strain;potential;total;min_detF;max_detF;"
           "max_hgerror;rms_hgerror;min_distance_dp".split(";"),
           [(tk, k, np.sin(tk) ** 2, np.cos(tk) ** 2, 1.0, 2.0, 1 - 0.01 * tk, 1 + 0.01 * tk, 0.01, 0.005, 1.0)
            for k, tk in enumerate(t)])
    (d / "run.json").write_text(json.dumps({"case": "synthetic", "dim": 2, "dp": 0.005, "status": "finished"}))
    return d


def _not_blank(path, w_min=400, h_min=300):
    img = imageio.imread(path)
    assert img.shape[1] >= w_min and img.shape[0] >= h_min, img.shape
    assert float(img[..., :3].astype(float).std()) > 10.0, "figure is blank"
    return img


def test_a_figure_per_record_family(run_dir):
    res = plot_run(str(run_dir))
    names = sorted(os.path.basename(f) for f in res["files"])
    assert names == ["GaugesSwl_wave.png", "probe_tip.png", "structure_mk12.png", "summary.png"]
    for f in res["files"]:
        img = _not_blank(f)
        assert img.shape[1] == 800     # 8 in at 100 dpi
    # one subplot per quantity: the probe's displacements that move (ux, uz), not positions or uy
    tip = [r for r in run_records(str(run_dir), 2) if r.family == "probes"][0]
    assert [t for t, _, _ in panels(tip)] == ["ux", "uz"]
    assert [c.name for c in panels(tip)[1][1]] == ["uz_0", "uz_1"]
    swl = [r for r in run_records(str(run_dir), 2) if r.family == "gauges"][0]
    assert [t for t, _, _ in panels(swl)] == ["swl.z"]      # x and y of the gauge are constant
    summ = [r for r in run_records(str(run_dir), 2) if r.family == "run"][0]
    assert [t for t, _, _ in panels(summ)] == ["particles", "excluded particles", "time step",
                                               "wall time per simulated second"]


def test_units_from_headers_and_known_names(run_dir):
    rec = read_csv(str(run_dir / "structure_mk12.csv"), "structure", "structure_mk12", dim=2)
    assert rec.column("kinetic").unit == "J/m"      # 2-D energies per metre of depth
    assert rec.column("min_detF").unit == "-"
    g = read_csv(str(run_dir / "GaugesSwl_wave.csv"), "gauges", "GaugesSwl_wave")
    assert g.column("swl.z").label == "swl.z [m]"
    s = read_csv(str(run_dir / "summary.csv"), "run", "summary")
    assert np.isnan(s.column("dt_min").values[0]) and s.column("dt_min").unit == "s"


def test_svg_on_request(run_dir, tmp_path):
    res = plot_run(str(run_dir), out_dir=str(tmp_path / "svg"), fmt="svg")
    assert all(f.endswith(".svg") for f in res["files"])
    assert "<svg" in open(res["files"][0]).read(2000)


def test_comparison_against_hand_computed_values():
    """Sinusoids with known mean, amplitude and frequency: the errors are the hand values."""
    t = np.linspace(0.0, 4.0, 40001)
    run = -0.06 + 0.066 * np.sin(2 * np.pi * 1.05 * t)
    tr = np.linspace(0.0, 10.0, 2001)
    ref = -0.05 + 0.060 * np.sin(2 * np.pi * 1.0 * tr)
    c = compare_series(t, run, tr, ref)
    m, a, f = c["run"]
    assert m == pytest.approx(-0.06, abs=2e-6) and a == pytest.approx(0.066, rel=1e-4)
    assert f == pytest.approx(1.05, rel=1e-3)
    assert c["reference"][2] == pytest.approx(1.0, rel=1e-3)
    assert c["error"]["mean"] == pytest.approx(20.0, abs=0.05)          # -0.06 / -0.05 - 1
    assert c["error"]["amplitude"] == pytest.approx(10.0, abs=0.05)
    assert c["error"]["frequency"] == pytest.approx(5.0, abs=0.2)
    assert c["window"] == (0.0, 4.0)            # the reference is cut to the run's record


def _accuracy_row(section, across):
    """The row of ``across`` in a CSM3 section of docs/accuracy.md (the table of
    ``sphflex study``: values in m, errors in %), in mm and %."""
    text = open(os.path.join(ROOT, "docs", "accuracy.md")).read()
    body = text.split(f"<!-- begin {section} -->")[1].split(f"<!-- end {section} -->")[0]
    lines = [ln for ln in body.splitlines() if ln.startswith("| ")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    row = next(ln for ln in lines if ln.startswith(f"| {across} |"))
    cell = dict(zip(head, (c.strip() for c in row.strip("|").split("|"))))

    def num(key, scale=1.0):
        return float(cell[key].replace("%", "").replace(",", "")) * scale

    return {"uy_mean": num("uy_mean", 1e3), "uy_amp": num("uy_amp", 1e3), "ux_mean": num("ux_mean", 1e3),
            "ux_amp": num("ux_amp", 1e3), "f": num("freq"), "e_uy_mean": num("uy_mean error"),
            "e_uy_amp": num("uy_amp error"), "e_ux_mean": num("ux_mean error"), "e_ux_amp": num("ux_amp error"),
            "e_f": num("freq error")}


def test_reference_reproduces_the_accuracy_table(tmp_path):
    """The stored 4-across CSM3 run against the Turek-Hron series gives the row docs/accuracy.md
    states for it (`sphflex study cases/studies/csm3_native.toml`), to the digits printed there."""
    ref = shared_path("reference", "csm3_turek_featflow.csv")
    run = tmp_path / "csm3"
    shutil.copytree(STORED, run)
    want = _accuracy_row("csm3_native", 4)
    res = plot_run(str(run), reference=ref)
    by = {c["reference_column"]: c for c in res["comparisons"]}
    assert by["uy"]["column"] == "uz_0" and by["ux"]["column"] == "ux_0"    # 2-D: Turek's y is the run's z
    uy, ux = by["uy"], by["ux"]
    assert uy["run"][0] * 1e3 == pytest.approx(want["uy_mean"], abs=0.006)
    assert uy["run"][1] * 1e3 == pytest.approx(want["uy_amp"], abs=0.006)
    assert ux["run"][0] * 1e3 == pytest.approx(want["ux_mean"], abs=0.006)
    assert uy["run"][2] == pytest.approx(want["f"], abs=6e-5)
    assert uy["error"]["mean"] == pytest.approx(want["e_uy_mean"], abs=0.006)
    assert uy["error"]["amplitude"] == pytest.approx(want["e_uy_amp"], abs=0.006)
    assert uy["error"]["frequency"] == pytest.approx(want["e_f"], abs=0.006)
    assert ux["error"]["amplitude"] == pytest.approx(want["e_ux_amp"], abs=0.006)
    # the command prints the same numbers, and draws the overlay
    out = sphflex("post", "plot", run, "--reference", ref, "--out", tmp_path / "figs")
    assert out.exit_code == 0, out.output
    line = next(ln for ln in out.output.splitlines() if "uz_0 vs reference uy" in ln)
    assert f"error mean {want['e_uy_mean']:+.2f} %, amplitude {want['e_uy_amp']:+.2f} %" in line, line
    assert re.search(r"run -?\d+\.\d\d \+- \d+\.\d\d mm \[\d\.\d{4} Hz\]", line)
    _not_blank(tmp_path / "figs" / "probe_A.png")


def test_compare_pairs_columns_by_hand(run_dir, tmp_path):
    ref = tmp_path / "ref.csv"
    t = np.linspace(0, 3, 301)
    ref.write_text("# a made-up reference\ntime,tipz\n" + "".join(
        f"{tk},{-0.05 * (1 - np.cos(2 * np.pi * tk))}\n" for tk in t))
    res = plot_run(str(run_dir), reference=str(ref), compare={"tipz": "uz_0"})
    (c,) = res["comparisons"]
    assert c["column"] == "uz_0" and c["error"]["amplitude"] == pytest.approx(0.0, abs=0.05)
    line = one_line_error(sphflex("post", "plot", run_dir, "--reference", ref))
    assert "--compare" in line and "uz_0" in line       # no automatic match: says how to pair them
    line = one_line_error(sphflex("post", "plot", run_dir, "--reference", ref, "--compare", "tipz=nope"))
    assert "no record of this run has a column 'nope'" in line and "uz_0" in line


@pytest.mark.parametrize("args, message", [
    (["--reference", "no/such.csv"], "no such file"),
    (["--compare", "uy=uz_0"], "--compare needs --reference"),
    (["--compare", "uy"], "expected REF=COLUMN"),
])
def test_bad_options_say_what_to_do(run_dir, args, message):
    assert message in one_line_error(sphflex("post", "plot", run_dir, *args))


def test_a_folder_without_records(tmp_path):
    (tmp_path / "empty").mkdir()
    assert "no records to plot" in one_line_error(sphflex("post", "plot", tmp_path / "empty"))
    assert "no such run directory" in one_line_error(sphflex("post", "plot", tmp_path / "missing"))


def test_run_with_plot_names_its_figures(tmp_path):
    out = tmp_path / "run"
    res = sphflex("run", os.path.join(CASES, "dambreak2d.xml"), "--dp", "0.05", "--tmax", "0.002", "--tout",
                  "0.001", "--no-vtk", "--out", out, "--plot")
    assert res.exit_code == 0, res.output
    line = next(ln for ln in res.output.splitlines() if ln.startswith("plots: "))
    files = line[len("plots: "):].split(", ")
    assert "plots/summary.png" in files and any(f.startswith("plots/GaugesSwl_") for f in files)
    for f in files:
        _not_blank(out / f)
    assert json.loads((out / "run.json").read_text())["plots"] == files
