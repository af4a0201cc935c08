"""Studies on Dask (pd_implicit.study, ``pd-implicit sweep``).

Expected values: the same scenes solved one by one in this process (pipeline.run), compared to 1e-8; the
case count of a full product and of a zip; the failure recorded for a case whose input is invalid."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from conftest import PRESSURE_SS_CRACK
from pd_implicit.cli import main
from pd_implicit.errors import InputError
from pd_implicit.pipeline import run
from pd_implicit.scene import load_scene_text
from pd_implicit.study import load_study, sweep

THICKNESSES = [0.25, 0.5, -1.0, 1.0]     # the third is invalid (thickness must be positive)


def _study(tmp_path, values=THICKNESSES, extra=""):
    (tmp_path / "base.toml").write_text(PRESSURE_SS_CRACK.replace('method = "direct"', 'method = "auto"'))
    (tmp_path / "study.toml").write_text(f'base = "base.toml"\n{extra}[[vary]]\nkey = "plate.thickness"\n'
                                         f"values = {values!r}\n")
    return str(tmp_path / "study.toml")


def _rows(table):
    return table.to_dict("records") if hasattr(table, "to_dict") else table


def test_study_file_is_checked(tmp_path):
    path = _study(tmp_path)
    s = load_study(path)
    assert s.keys == ("plate.thickness",) and len(s.cases) == 4
    (tmp_path / "two.toml").write_text('base = "base.toml"\n[[vary]]\nkey = "plate.thickness"\nvalues = [0.1, 0.2]\n'
                                       '[[vary]]\nkey = "material.nu"\nvalues = [0.0, 0.3, 0.2]\n')
    assert len(load_study(tmp_path / "two.toml").cases) == 6                       # the full product
    (tmp_path / "zip.toml").write_text('base = "base.toml"\nmode = "zip"\n[[vary]]\nkey = "plate.thickness"\n'
                                       'values = [0.1, 0.2]\n[[vary]]\nkey = "material.nu"\nvalues = [0.0, 0.3]\n')
    assert load_study(tmp_path / "zip.toml").cases == ((0.1, 0.0), (0.2, 0.3))
    for text, field in (('base = "nope.toml"\n[[vary]]\nkey = "a.b"\nvalues = [1]\n', "base"),
                        ('base = "base.toml"\n', "vary"),
                        ('base = "base.toml"\n[[vary]]\nkey = "plate.thickness"\nvalues = []\n', "vary[0].values"),
                        ('base = "base.toml"\nmode = "star"\n[[vary]]\nkey = "a"\nvalues = [1]\n', "mode")):
        (tmp_path / "bad.toml").write_text(text)
        with pytest.raises(InputError) as e:
            load_study(tmp_path / "bad.toml")
        assert e.value.field == field


def test_local_cluster_matches_single_solves_records_failures_and_resumes(tmp_path, capsys):
    path = _study(tmp_path)
    out = tmp_path / "out"
    rows = _rows(sweep(path, out=str(out), workers=2, progress=False))
    assert [r["status"] for r in rows] == ["ok", "ok", "failed", "ok"]
    assert "plate.thickness: must be positive" in rows[2]["error"]
    for r in rows:
        if r["status"] != "ok":
            continue
        single = run(load_scene_text(PRESSURE_SS_CRACK.replace('method = "direct"', 'method = "auto"'),
                                     [f"plate.thickness={r['plate.thickness']}"]))
        assert r["tip0_K1_mean"] == pytest.approx(single.fracture[0]["K1_mean"], rel=1e-8)
        assert r["dofs"] == single.dofs
    assert (out / "results.csv").exists() and (out / "cases" / "2" / "FAILED.json").exists()
    stamps = {p: os.stat(p).st_mtime_ns for p in out.rglob("*.json")}
    # --resume: every case is there (the invalid one fails the same way), so nothing runs and no case file
    # is touched; the CLI says one case failed (exit 1)
    code = main(["sweep", path, "--out", str(out), "--workers", "2", "--resume", "-q"])
    assert code == 1
    assert {p: os.stat(p).st_mtime_ns for p in out.rglob("*.json")} == stamps
    # a changed base scene does not match: resume runs the case again
    s = json.loads((out / "cases" / "0" / "SUMMARY.json").read_text())
    assert s["study_case"]["case"] == 0 and len(s["study_case"]["scene_sha256"]) == 64


def test_existing_scheduler_on_loopback(tmp_path):
    path = _study(tmp_path, values=[0.25, 0.5])
    sched_file = tmp_path / "scheduler.json"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        for _ in range(300):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nworkers",
                                       "1", "--nthreads", "1", "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env))
        code = main(["sweep", path, "--out", str(tmp_path / "out"), "--scheduler", address, "-q"])
        assert code == 0
        rows = (tmp_path / "out" / "results.csv").read_text().splitlines()
        assert len(rows) == 3 and all(",ok," in r for r in rows[1:])
    finally:
        for p in procs[::-1]:
            p.terminate()
            p.wait(timeout=30)


def test_unreachable_scheduler_is_an_input_error(tmp_path, capsys):
    path = _study(tmp_path, values=[0.25])
    code = main(["sweep", path, "--out", str(tmp_path / "out"), "--scheduler", "tcp://127.0.0.1:9", "-q"])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: --scheduler:") and len(err.strip().splitlines()) == 1


def test_validate_on_two_workers_gives_the_sequential_values(tmp_path, capsys):
    # the solves of two cases as one list of Dask tasks: the same rows (values to 1e-8, in the points' order)
    # as one process, each case's checks reported once
    assert main(["validate", "--quick", "--out", str(tmp_path / "seq"), "4.1", "4.2"]) == 0
    capsys.readouterr()
    assert main(["validate", "--quick", "--workers", "2", "--out", str(tmp_path / "par"), "4.1", "4.2"]) == 0
    out = capsys.readouterr().out
    assert out.count("PASS 4.1: every solve converged") == 1 and out.count("PASS 4.2: every solve converged") == 1
    import csv

    def rows(d, case):
        with open(tmp_path / d / f"{case}_quick.csv") as fh:
            return list(csv.DictReader(fh))

    for case in ("4.1", "4.2"):
        a, b = rows("seq", case), rows("par", case)
        assert len(a) >= 2 and [(r["series"], r["x"]) for r in a] == [(r["series"], r["x"]) for r in b]
        for ra, rb in zip(a, b):
            assert float(rb["value"]) == pytest.approx(float(ra["value"]), rel=1e-8)
    capsys.readouterr()
    assert main(["validate", "--quick", "--workers", "2", "--scheduler", "tcp://127.0.0.1:9", "4.1"]) == 2
    assert capsys.readouterr().err.startswith("error: --workers:")


def _square(x):
    if x < 0:
        raise ValueError(f"negative {x}")
    return x * x


def test_run_tasks_here_and_on_two_workers():
    # the one execution path of the studies: in order here; on Dask the same values in any order; a task's
    # exception propagates or becomes on_error's value
    from pd_implicit.study import run_tasks

    assert list(run_tasks(_square, [3, 1, 2])) == [(0, 9), (1, 1), (2, 4)]
    with pytest.raises(ValueError):
        list(run_tasks(_square, [1, -1]))
    got = list(run_tasks(_square, [3, -1, 2], workers=2, on_error=lambda i, e: f"failed {i}: {e}"))
    assert sorted(got) == [(0, 9), (1, "failed 1: negative -1"), (2, 4)]
    assert list(run_tasks(_square, [2, -2], on_error=lambda i, e: None)) == [(0, 4), (1, None)]
