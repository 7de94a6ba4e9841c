"""``sphflex study`` (issue 22): the study file, the metrics and orders of convergence against
hand-computed values, and the quick CSM3 study run by the local and the Dask executors, resumed
after a kill, with a failing run among good ones, and as a SLURM array script.
"""
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from sphflex.errors import CaseError
from sphflex.study import load_study, run_study
from sphflex.study.metrics import orders, relative_error, statistic
from sphflex.study.spec import Metric

from ...conftest import CASES, one_line_error, sphflex

STUDIES = os.path.join(CASES, "studies")
QUICK = os.path.join(STUDIES, "csm3_native_quick.toml")
TIMING = {"wall_s", "compile_s", "legs"}


def _write(path, text):
    path.write_text(text)
    return str(path)


# ------------------------------------------------------------------------------ the study file


def test_every_shipped_study_file_loads():
    names = sorted(f for f in os.listdir(STUDIES) if f.endswith(".toml"))
    assert {"csm3.toml", "csm3_quick.toml", "csm3_native.toml", "csm3_native_quick.toml", "hydrostatic_plate.toml",
            "hydrostatic_plate_quick.toml"} <= set(names)
    for f in names:
        s = load_study(os.path.join(STUDIES, f))
        assert s.metrics and s.points()
        if not f.endswith("_quick.toml"):
            assert os.path.exists(os.path.join(STUDIES, f.replace(".toml", "_quick.toml"))), f
    s = load_study(QUICK)
    assert [p.params for p in s.points()] == [{"across": 4}, {"across": 6}]
    assert [p.name for p in s.points()] == ["000_across4", "001_across6"]


def test_grid_product_and_zip(tmp_path):
    case = os.path.join(CASES, "csm3_native.xml")
    body = f'[study]\ncase = "{case}"\n[run]\ntmax = 0.1\n'
    s = load_study(_write(tmp_path / "a.toml", body + '[grid]\nacross = [4, 8]\nprecision = ["float64", "float32"]\n'))
    assert [p.params for p in s.points()] == [{"across": 4, "precision": "float64"}, {"across": 4, "precision": "float32"},
                                              {"across": 8, "precision": "float64"}, {"across": 8, "precision": "float32"}]
    s = load_study(_write(tmp_path / "b.toml", body + '[grid]\nmode = "zip"\nacross = [4, 8]\nsubsteps = [0, 1]\n'))
    assert [p.params for p in s.points()] == [{"across": 4, "substeps": 0}, {"across": 8, "substeps": 1}]
    assert s.name == "b" and s.tout == 0.1 and s.threads == 1 and s.vtk is False


@pytest.mark.parametrize("text, words", [
    ("[run]\ntmax = 1\n", "missing table [study]"),
    ('[study]\ncase = "nope.xml"\n[run]\ntmax = 1\n', "no such file"),
    ('[study]\ncase = "CASE"\n[runs]\n', "unknown table [runs] (accepted: case, dask, grid, metric, run, slurm, study)"),
    ('[study]\ncase = "CASE"\n[run]\ntmax = -1\n', "tmax = -1: must be above 0"),
    ('[study]\ncase = "CASE"\n[run]\ntmax = 1\nthread = 2\n', "unknown key 'thread'"),
    ('[study]\ncase = "CASE"\n[run]\ntmax = 1\n[grid]\nacross = 4\n', "must be a non-empty list"),
    ('[study]\ncase = "CASE"\n[run]\ntmax = 1\n[grid]\nprecision = ["half"]\n', "accepted: float64, float32"),
    ('[study]\ncase = "CASE"\n[run]\ntmax = 1\n[grid]\nmode = "zip"\na = [1, 2]\nb = [1]\n', "same length"),
    ('[study]\ncase = "CASE"\n[run]\ntmax = 1\n[[metric]]\nname = "m"\nrecord = "r.csv"\ncolumn = "c"\n'
     'stat = "median"\n', "stat = 'median' (accepted: mean, amplitude, frequency, period_mean"),
    ('[study]\ncase = "CASE"\n[run]\ntmax = 1\n[[metric]]\nname = "m"\nrecord = "r.csv"\ncolumn = "c"\n'
     'stat = "value_at"\n', "missing key 'at'"),
    ('[study]\ncase = "CASE"\n[run]\ntmax = 1\n[[metric]]\nname = "m"\nrecord = "r.csv"\ncolumn = "c"\n'
     'stat = "min"\nreference = { file = "missing.csv", column = "uy" }\n', "reference file 'missing.csv'"),
    ('[study\n', "not valid TOML"),
])
def test_bad_study_files_name_file_table_and_accepted(tmp_path, text, words):
    path = _write(tmp_path / "s.toml", text.replace("CASE", os.path.join(CASES, "csm3_native.xml")))
    with pytest.raises(CaseError) as exc:
        load_study(path)
    assert words in str(exc.value) and "s.toml" in str(exc.value)
    res = sphflex("study", path, "--out", tmp_path / "out")
    assert words in one_line_error(res)
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------------- metrics by hand


def _metric(stat, **kw):
    return Metric("m", "r.csv", "c", stat, **kw)


def test_statistics_against_hand_computed_values():
    t = np.linspace(0.0, 4.0, 4001)
    y = -0.1 + 0.05 * np.sin(2 * np.pi * 1.25 * t)      # mean -0.1, amplitude 0.05, 1.25 Hz
    assert statistic(_metric("mean"), t, y) == pytest.approx(-0.1, abs=1e-5)
    assert statistic(_metric("amplitude"), t, y) == pytest.approx(0.05, rel=1e-4)
    assert statistic(_metric("frequency"), t, y) == pytest.approx(1.25, rel=1e-4)
    assert statistic(_metric("period_mean"), t, y) == pytest.approx(-0.1, abs=1e-6)
    assert statistic(_metric("value_at", at=0.2), t, y) == pytest.approx(-0.1 + 0.05 * np.sin(0.5 * np.pi), rel=1e-6)
    assert statistic(_metric("value_at", at=5.0), t, y) != statistic(_metric("value_at", at=5.0), t, y)      # NaN
    lin = 2.0 * t
    assert statistic(_metric("time_average", window=(1.0, 3.0)), t, lin) == pytest.approx(4.0)
    assert statistic(_metric("min"), t, y) == pytest.approx(-0.15, rel=1e-6)
    assert statistic(_metric("max", t_from=1.0), t, lin) == pytest.approx(8.0)
    assert statistic(_metric("final"), t, lin) == pytest.approx(8.0)
    # a reference is judged on the run's record only
    assert statistic(_metric("max"), t, lin, t_end=2.0) == pytest.approx(4.0)


def test_errors_and_orders_of_convergence():
    assert relative_error(1.1, 1.0) == pytest.approx(10.0)
    assert math.isnan(relative_error(1.0, 0.0)) and math.isnan(relative_error(None, 1.0))
    # errors 8, 2, 0.5 % at dp 0.04, 0.02, 0.01: second order; listed in any order
    o = orders([0.01, 0.04, 0.02], [0.5, -8.0, 2.0])
    assert math.isnan(o[1]) and o[2] == pytest.approx(2.0) and o[0] == pytest.approx(2.0)
    # across 4 -> 6 (dp ratio 1.5), errors 9 % -> 4 %: ln(9/4) / ln(1.5) = 2
    assert orders([0.005, 0.02 / 6], [9.0, 4.0])[1] == pytest.approx(2.0)


def _fake_run(d, dp, amplitude, status="finished", tmax=2.0, loop=10.0):
    os.makedirs(d / "probes", exist_ok=True)
    t = np.linspace(0.0, tmax, 2001)
    with open(d / "probes" / "A.csv", "w") as fh:
        fh.write("time [s];step;ux_0 [m];uz_0 [m]\n")
        for k, tk in enumerate(t):
            fh.write(f"{tk:.9g};{k};0;{-amplitude + amplitude * np.cos(2 * np.pi * tk):.12g}\n")
    (d / "run.json").write_text(json.dumps({"status": status, "tmax": tmax, "dp": dp, "dim": 2, "particles": 100,
                                            "steps": 1000, "timings": {"loop_s": loop, "compile_s": 0.5}}))


def test_report_of_stored_runs_against_hand_computed_values(tmp_path):
    """Three stored runs (amplitudes 0.06, 0.052, 0.0505 m against 0.05 m: errors 20, 4, 1 %)
    and one that failed: the table's values, errors and orders by hand."""
    case = os.path.join(CASES, "csm3_native.xml")
    study = load_study(_write(tmp_path / "s.toml", f'[study]\nname = "fake"\ncase = "{case}"\n[run]\ntmax = 2.0\n'
                              '[grid]\nacross = [4, 8, 16, 32]\n[[metric]]\nname = "amp"\nrecord = "probes/A.csv"\n'
                              'column = "uz_0"\nstat = "amplitude"\nreference = 0.05\n'))
    out = tmp_path / "out"
    for p, (dp, amp) in zip(study.points()[:3], ((0.005, 0.06), (0.0025, 0.052), (0.00125, 0.0505))):
        _fake_run(out / "runs" / p.name, dp, amp)
    (out / "runs" / study.points()[3].name).mkdir(parents=True)
    (out / "study.json").write_text(json.dumps({"legs": {study.points()[3].name: [
        {"seconds": 1.0, "returncode": 2, "error": "bad variable"}]}}))
    rep = run_study(study, out_dir=str(out), report_only=True)
    rows = rep["rows"]
    assert [r["status"] for r in rows] == ["finished"] * 3 + ["failed"]
    assert [r["amp"] for r in rows[:3]] == pytest.approx([0.06, 0.052, 0.0505], rel=1e-6)
    assert [r["amp_error"] for r in rows[:3]] == pytest.approx([20.0, 4.0, 1.0], rel=1e-5)
    assert rows[0]["amp_order"] is None
    assert rows[1]["amp_order"] == pytest.approx(math.log(5.0) / math.log(2.0), rel=1e-5)
    assert rows[2]["amp_order"] == pytest.approx(2.0, rel=1e-5)
    assert rows[0]["wall_s"] == pytest.approx(9.5)          # loop less compilation
    assert rows[3]["error"] == "bad variable"
    # study.csv: one row per run, a value and an error column per metric
    lines = (out / "study.csv").read_text().splitlines()
    head = lines[0].split(";")
    assert len(lines) == 5 and {"amp", "amp_ref", "amp_error [%]", "amp_order"} <= set(head)
    row1 = dict(zip(head, lines[2].split(";")))
    assert float(row1["amp_error [%]"]) == pytest.approx(4.0, rel=1e-5) and row1["status"] == "finished"
    md = (out / "study.md").read_text()
    assert "| 8 | finished | 100 | 1,000 | 9.5 | 0.052 | +4.00 % | 2.32 |" in md and "References: amp 0.05." in md
    assert "bad variable" in md
    assert (out / "study_error.png").stat().st_size > 5000


# -------------------------------------------------------------------- the quick study, run


def _table(path):
    lines = open(path).read().splitlines()
    head = lines[0].split(";")
    keep = [i for i, h in enumerate(head) if h.split(" ")[0] not in TIMING]
    return [[ln.split(";")[i] for i in keep] for ln in lines]


@pytest.fixture(scope="module")
def local_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "local"
    res = sphflex("study", QUICK, "--out", out, "--jobs", "2")
    assert res.exit_code == 0, res.output
    return out, res.output


def test_quick_study_local(local_study):
    out, output = local_study
    rows = _table(out / "study.csv")
    head = rows[0]
    assert head[:4] == ["run", "across", "status", "dp [m]"]
    assert [r[2] for r in rows[1:]] == ["finished", "finished"]
    d = {h: [r[i] for r in rows[1:]] for i, h in enumerate(head)}
    assert [float(x) for x in d["dp [m]"]] == pytest.approx([0.005, 0.02 / 6])
    # the tip's deflection at t = 0.2 s within 1 % of Turek-Hron at 4 and 6 across, closer at 6
    errs = [abs(float(x)) for x in d["uy_at_02_error [%]"]]
    assert errs[0] < 1.5 and errs[1] < errs[0]
    assert float(d["uy_at_02_ref"][0]) == pytest.approx(-0.052037, rel=1e-3)
    assert d["uy_at_02_order"][0] == "" and float(d["uy_at_02_order"][1]) > 0
    assert "study.csv" in output and (out / "study_error.png").exists()
    # every run is an ordinary run folder
    for name in ("000_across4", "001_across6"):
        info = json.load(open(out / "runs" / name / "run.json"))
        assert info["status"] == "finished" and info["tmax"] == 0.25
        assert os.path.exists(out / "runs" / name / "probes" / "A.csv")


def test_quick_study_dask_gives_the_same_table(local_study, tmp_path):
    pytest.importorskip("distributed")
    out, _ = local_study
    res = sphflex("study", QUICK, "--out", tmp_path / "dask", "--executor", "dask", "--jobs", "2")
    assert res.exit_code == 0, res.output
    assert _table(tmp_path / "dask" / "study.csv") == _table(out / "study.csv")


def test_existing_study_is_refused_then_report_only(local_study):
    out, _ = local_study
    res = sphflex("study", QUICK, "--out", out)
    assert "--resume continues it" in one_line_error(res)
    before = os.path.getmtime(out / "runs" / "000_across4" / "run.json")
    res = sphflex("study", QUICK, "--out", out, "--report")
    assert res.exit_code == 0, res.output
    assert os.path.getmtime(out / "runs" / "000_across4" / "run.json") == before


def test_resume_after_a_kill_reruns_nothing_finished(tmp_path):
    out = tmp_path / "s"
    cmd = [sys.executable, "-m", "sphflex.cli", "study", QUICK, "--out", str(out), "--jobs", "1"]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    first = out / "runs" / "000_across4" / "run.json"
    second = out / "runs" / "001_across6"
    deadline = time.time() + 240
    try:
        while time.time() < deadline:
            if first.exists() and json.load(open(first)).get("status") == "finished" and \
                    (second / "restart.h5").exists():
                break
            if p.poll() is not None:
                pytest.fail("the study ended before it could be killed")
            time.sleep(0.2)
        else:
            pytest.fail("the first run did not finish in time")
    finally:
        os.killpg(p.pid, signal.SIGKILL)        # the study and its run, mid-way through the second
        p.wait()
    assert json.load(open(first))["status"] == "finished"
    assert not (second / "run.json").exists() or json.load(open(second / "run.json")).get("status") != "finished"
    done_at = os.path.getmtime(first)
    res = sphflex("study", QUICK, "--out", out, "--resume")
    assert res.exit_code == 0, res.output
    assert "1 finished already, 1 to resume, 0 to start" in res.output
    assert os.path.getmtime(first) == done_at                   # not run again
    info = json.load(open(second / "run.json"))
    assert info["status"] == "finished" and info["tmax"] == 0.25
    rows = _table(out / "study.csv")
    assert [r[2] for r in rows[1:]] == ["finished", "finished"]
    # the resumed run's cost is both legs': the killed one to its last output, and the resumed one
    rep = run_study(load_study(QUICK), out_dir=str(out), report_only=True)["rows"]
    assert rep[0]["legs"] == 1 and rep[1]["legs"] == 2
    from sphflex.study.report import leg_walls

    starts = json.load(open(out / "study.json"))["starts"]["001_across6"]
    walls = leg_walls(str(second), starts)
    assert len(walls) == 2 and min(walls) >= 0.0 and starts[-1] > 0
    assert rep[1]["wall_s"] == pytest.approx(sum(walls) - info["timings"]["compile_s"])
    assert walls[1] == pytest.approx(info["timings"]["loop_s"], rel=0.05)     # the resumed leg


def test_a_failing_run_is_reported_and_the_others_finish(tmp_path):
    study = _write(tmp_path / "bad.toml", open(QUICK).read().replace("across = [4, 6]", "across = [0, 4]")
                   .replace('case = "../csm3_native.xml"', f'case = "{os.path.join(CASES, "csm3_native.xml")}"')
                   .replace('file = "csm3_turek_featflow.csv"',
                            f'file = "{os.path.join(STUDIES, "csm3_turek_featflow.csv")}"'))
    res = sphflex("study", study, "--out", tmp_path / "out", "--jobs", "2")
    assert res.exit_code == 1, res.output
    assert "FAILED 000_across0" in res.output and "1 of 2 run(s) not finished: 000_across0" in res.output
    rows = _table(tmp_path / "out" / "study.csv")
    head = rows[0]
    st = head.index("status")
    assert [r[st] for r in rows[1:]] == ["failed", "finished"]
    err = rows[1][head.index("error")]
    assert "across" in err or "division" in err or "dp" in err, err
    assert "FAILED" not in (tmp_path / "out" / "study.md").read_text() and "000_across0" in \
        (tmp_path / "out" / "study.md").read_text()


def test_slurm_array_script_and_its_task_runs_here(tmp_path):
    out = tmp_path / "sl"
    res = sphflex("study", QUICK, "--out", out, "--executor", "slurm", "--dry-run")
    assert res.exit_code == 0, res.output
    text = res.output
    assert "#SBATCH --array=0-1" in text and "#SBATCH --cpus-per-task=1" in text
    assert 'line=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p"' in text
    tasks = text.split("# tasks.txt:\n", 1)[1].strip().splitlines()
    assert len(tasks) == 2 and all(t.startswith("sphflex run ") for t in tasks)
    # without sbatch: the script and the task list are written, and the error says so
    res = sphflex("study", QUICK, "--out", out, "--executor", "slurm")
    if res.exit_code == 0:          # pragma: no cover - a machine with SLURM
        return
    assert "no sbatch" in one_line_error(res)
    lines = (out / "slurm" / "tasks.txt").read_text().splitlines()
    assert lines == tasks
    # run array task 1 as SLURM would: its line of tasks.txt, through the script's own lines
    env = dict(os.environ, SLURM_ARRAY_TASK_ID="0",
               PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    script = (out / "slurm" / "array.sh").read_text()
    p = subprocess.run(["bash", "-c", script], env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-2000:]
    info = json.load(open(out / "runs" / "000_across4" / "run.json"))
    assert info["status"] == "finished"
    res = sphflex("study", QUICK, "--out", out, "--report")
    rows = _table(out / "study.csv")
    assert [r[2] for r in rows[1:]] == ["finished", "not run"]
    assert res.exit_code == 1
    assert shlex.split(tasks[0])[:2] == ["sphflex", "run"]


def test_case_edits_are_made_on_a_copy_and_checked(tmp_path):
    from lxml import etree

    from sphflex.cases.edit import edited_case

    src = os.path.join(CASES, "hydrostatic_plate.xml")
    before = open(src).read()
    text = edited_case(src, {"speedsound": 10.0, "cflnumber": 0.05},
                       [{"name": "tip", "dt": 0.01, "points": [[0.1, 0.0, 0.005], [0.05, 0, 0]]}])
    assert open(src).read() == before
    root = etree.fromstring(text.encode())
    ss = root.find("casedef/constantsdef/speedsound")
    assert ss.get("value") == "10.0" and ss.get("auto") == "false"
    assert root.find("casedef/constantsdef/cflnumber").get("value") == "0.05"
    probes = root.findall("execution/special/probes/probe")
    assert [p.get("name") for p in probes] == ["mid", "tip"]            # the case's own probe kept
    assert [(q.get("x"), q.get("z")) for q in probes[1].findall("point")] == [("0.1", "0.005"), ("0.05", "0.0")]
    with pytest.raises(CaseError, match=r"no <constantsdef><speedsond> \(accepted: gravity, rhop0"):
        edited_case(src, {"speedsond": 10.0})
    # the study folder's copy is what the runs use
    study = load_study(os.path.join(STUDIES, "hydrostatic_plate_quick.toml"))
    res = sphflex("study", study.path, "--out", tmp_path / "o", "--dry-run")
    assert res.exit_code == 0, res.output
    assert str(tmp_path / "o" / "case" / "hydrostatic_plate.xml") in res.output
    assert "--var L=0.2" in res.output and "--var across=4" in res.output and not (tmp_path / "o").exists()


def test_report_of_the_stored_csm3_run_gives_the_accuracy_row(tmp_path):
    """The stored 5 s CSM3 run at 4 across as run 0 of the full csm3_native study: the table's
    tip statistics and errors are those docs/accuracy.md states for 4 across (the same numbers
    `post plot --reference` prints, see tests/unit/post/test_plot.py)."""
    import shutil

    from ...conftest import ROOT

    study = load_study(os.path.join(STUDIES, "csm3_native.toml"))
    out = tmp_path / "study"
    shutil.copytree(os.path.join(ROOT, "tests", "data", "runs", "csm3_native_across4"), out / "runs" / "000_across4")
    rows = run_study(study, out_dir=str(out), report_only=True)["rows"]
    r = rows[0]
    assert r["status"] == "finished" and r["dp"] == 0.005 and r["particles"] == 625
    assert r["uy_mean"] * 1e3 == pytest.approx(-67.891, abs=0.006)
    assert r["uy_amp"] * 1e3 == pytest.approx(68.323, abs=0.006)
    assert r["freq"] == pytest.approx(1.0582, abs=6e-5)
    assert r["uy_mean_ref"] * 1e3 == pytest.approx(-64.531, abs=6e-4)      # TH06 over the same 5 s
    assert r["uy_mean_error"] == pytest.approx(5.21, abs=0.006)
    assert r["uy_amp_error"] == pytest.approx(5.23, abs=0.006)
    assert r["ux_amp_error"] == pytest.approx(17.61, abs=0.006)
    assert r["freq_error"] == pytest.approx(-3.28, abs=0.006)
    assert [x["status"] for x in rows[1:]] == ["not run", "not run"]


def test_dask_jobqueue_cluster_from_the_study_file():
    pytest.importorskip("dask_jobqueue")
    from sphflex.study.driver import jobqueue_cluster

    cluster = jobqueue_cluster({"kind": "slurm", "cores": 2, "memory": "4GB", "walltime": "01:00:00",
                                "queue": "short"})
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "#SBATCH" in script and "-p short" in script and "--cpus-per-task=2" in script and "01:00:00" in script


def test_run_states_decide_what_resume_does(tmp_path):
    from sphflex.study.driver import _state

    d = tmp_path / "r"
    assert _state(str(d), 1.0) == "new"
    d.mkdir()
    (d / "run.log").write_text("x")
    assert _state(str(d), 1.0) == "failed"                     # started afresh (--overwrite)
    (d / "restart.h5").write_text("")
    assert _state(str(d), 1.0) == "interrupted"                # continued with --resume
    (d / "run.json").write_text(json.dumps({"status": "unstable", "tmax": 1.0}))
    assert _state(str(d), 1.0) == "unstable"                   # not rerun: it would blow up again
    (d / "run.json").write_text(json.dumps({"status": "finished", "tmax": 0.5}))
    assert _state(str(d), 1.0) == "interrupted"                # finished to a shorter tmax: continued
    (d / "run.json").write_text(json.dumps({"status": "finished", "tmax": 1.0}))
    assert _state(str(d), 1.0) == "finished"


def test_flexstruc_edit_sets_every_body(tmp_path):
    """[case] flexstruc = { gradient = 1 } writes <gradient value="1"/> into each <flexstrucbody>
    of the copy (replacing a given one), and the copy loads with it; bad values are refused."""
    from sphflex import load_case
    from sphflex.cases.edit import edited_case
    from sphflex.study.driver import prepare_case

    study = load_study(os.path.join(STUDIES, "csm3_dualsphysics_quick.toml"))
    assert study.flexstruc == {"gradient": 1}
    path = prepare_case(study, str(tmp_path))
    fx = load_case(path).flexstrucs[0]
    assert (fx.gradient, fx.bodyshape) == (1, "particles")
    text = edited_case(os.path.join(CASES, "csm3_native.xml"), flexstruc={"gradient": 1})
    from lxml import etree

    body = etree.fromstring(text.encode()).find("execution/special/flexstrucs/flexstrucbody")
    assert [el.get("value") for el in body.findall("gradient")] == ["1"]
    bad = _write(tmp_path / "bad.toml", open(os.path.join(STUDIES, "csm3_quick.toml")).read().replace(
        "[case]\n", '[case]\nflexstruc = { gradient = 3 }\n'))
    with pytest.raises(CaseError, match="flexstruc"):
        load_study(bad)
