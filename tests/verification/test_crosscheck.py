"""``pd-implicit crosscheck``: both paths on one scene, the report, and its exit status.

Expected values: the two paths solve the same discrete system to rtol = 1e-10 (conftest scene), so
their difference must be below the residual bound of crosscheck's docstring (itself ~1e-10 here) and
far below 1e-6; a deliberately wrong ADR force (K u scaled by 1.001) changes the solution by ~1e-3
and must be caught.
"""
from __future__ import annotations

import json

import numpy as np

from conftest import PRESSURE_SS_CRACK, write_scene
from pd_implicit.cli import main
from pd_implicit.core.force import MatrixFreeOperator


def _run(tmp_path, capsys, *extra):
    js = tmp_path / "cc.json"
    code = main(["crosscheck", write_scene(tmp_path, PRESSURE_SS_CRACK), "--json", str(js), *extra])
    cap = capsys.readouterr()
    rep = json.loads(js.read_text()) if js.exists() else None
    return code, cap, rep


def test_crosscheck_agrees_on_a_cracked_plate(tmp_path, capsys):
    code, cap, rep = _run(tmp_path, capsys)
    assert code == 0, cap.err
    assert "AGREE" in cap.out and "Traceback" not in cap.err
    assert rep["agree"] and rep["converged"]
    assert rep["implicit"]["method"] == "direct" and rep["adr"]["method"] == "adr"
    assert rep["adr"]["iterations"] > 10 and rep["implicit"]["iterations"] == 1
    assert rep["speed_ratio_solve"] > 0 and rep["adr"]["solve_s"] > 0
    f = rep["fields"]
    assert set(f) == {"u", "v", "w", "theta_x", "theta_y"}
    for c in ("w", "theta_x", "theta_y"):
        assert 0 < f[c]["l2"] < 1e-6 and 0 < f[c]["max"] < 1e-6
    assert f["u"] == {"max": 0.0, "l2": 0.0}          # no in-plane load: both exactly zero
    b = rep["blocks_check"]["out_of_plane"]
    assert b["lam_weighted_difference"] <= b["tolerance"] < 1e-8
    assert b["residual_adr"] <= 1e-10 * (1 + 1e-6)
    # two tips, the scene's default domains, J/K of both paths and their differences
    assert len(rep["fracture"]) == 2
    for row in rep["fracture"]:
        assert len(row["K1"]) == len(row["domains"]) > 0
        assert max(row["K1"]) < rep["fracture_tolerance"]["K1"]
        np.testing.assert_allclose(row["K1_adr"], row["K1_implicit"], rtol=1e-6)


def test_crosscheck_catches_a_wrong_force(tmp_path, capsys, monkeypatch):
    orig = MatrixFreeOperator.matvec

    def wrong(self, u, out=None):
        return orig(self, u, out=out) * 1.001

    monkeypatch.setattr(MatrixFreeOperator, "matvec", wrong)
    code, cap, rep = _run(tmp_path, capsys)
    assert code == 1
    assert "disagree" in cap.err and "Traceback" not in cap.err
    assert not rep["agree"]
    assert any("another system" in m for m in rep["failures"])
    assert rep["fields"]["w"]["l2"] > 1e-4


def test_crosscheck_not_converged_and_bad_input(tmp_path, capsys):
    code, cap, rep = _run(tmp_path, capsys, "--set", "solver.max_iterations=5")
    assert code == 3 and "did not reach rtol" in cap.err
    assert rep["converged"] is False
    code = main(["crosscheck", str(tmp_path / "missing.toml")])
    cap = capsys.readouterr()
    assert code == 2 and "Traceback" not in cap.err and len(cap.err.strip().splitlines()) == 1
