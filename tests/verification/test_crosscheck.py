"""``pd-implicit crosscheck``: both paths on one scene, the report, and its exit status.

Expected values: the two paths solve the same discrete system to rtol = 1e-10 (conftest scene), so
their difference must be below the residual bound of crosscheck's docstring (itself ~1e-10 here) and
far below 1e-6; a deliberately wrong ADR force (K u scaled by 1.001) changes the solution by ~1e-3
and must be caught.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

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


# ---- thin plates (issue 33): the cross-check must not cry wolf where omega_min^2 is small and the rounding floor
# high, and must still catch a different system there.  The seed's scene (section 4.1) at dx = 0.05 (quarter plate,
# 1,200 DOFs), h/dx = 0.5, 0.2, 0.05 as in docs/stability.md.

def _thin(h_over_dx, *overrides):
    from pd_implicit.gallery import central_crack
    from pd_implicit.scene import load_scene_text

    return load_scene_text(central_crack(spacing=0.05, thickness=0.05 * h_over_dx), list(overrides))


def _dense_omega_min2(K):
    """The lowest eigenvalue of K x = omega^2 Lam x by a dense generalized eigen-solve (LAPACK): independent of
    the ARPACK / LOBPCG solves the cross-check uses."""
    import scipy.linalg as sla

    Kd = K.toarray()
    lam = 0.25 * np.abs(Kd).sum(axis=1)
    return sla.eigh(Kd, np.diag(lam), eigvals_only=True, subset_by_index=[0, 0])[0]


@pytest.mark.parametrize("h_over_dx", [0.5, 0.2, 0.05])
def test_crosscheck_agrees_on_thin_plates(h_over_dx):
    from pd_implicit.verification.crosscheck import SAFETY, compare

    scene = _thin(h_over_dx)
    rep = compare(scene)
    assert rep["verdict"] == "agree" and rep["agree"] and not rep["failures"] and not rep["cannot_tell"], rep["failures"]
    b = rep["blocks_check"]["out_of_plane"]
    # omega_min^2 measured, and right: against a dense eigen-solve of the same pencil (rel. 1e-6: both converged
    # to eta / theta <= 1e-3, whose eigenvalue error is second order in eta)
    from pd_implicit.core.system import block_system, discretize

    K = block_system(discretize(scene), "out_of_plane").K
    exact = _dense_omega_min2(K)
    assert b["omega_min2_converged"] and b["omega_min2"] == pytest.approx(exact, rel=1e-6)
    assert b["omega_min2_lower"] <= b["omega_min2"]
    # the difference is of the size rtol implies (not 0: a real comparison), and within the exact bound
    assert 1e-10 < b["lam_weighted_difference"] <= b["bound"] <= 0.5 * b["tolerance"]
    assert b["tolerance"] == pytest.approx(SAFETY * b["bound"])
    assert b["tolerance"] < 1e-7                  # rtol 1e-8 still certifies a 1e-7 agreement here
    assert rep["speed_ratio_solve"] > 0 and rep["adr"]["iterations"] > 1000


def test_crosscheck_catches_a_perturbed_load_on_a_thin_plate(monkeypatch):
    # ADR given the load scaled by 1 + 1e-6: its solution differs by 1e-6 (linear: K u = (1 + 1e-6) f), and its
    # residual in the assembled K is ~1e-6, far above rtol 1e-8 + 2 x the rounding floor (~2e-10 here)
    import pd_implicit.linalg.solve as solve_mod
    from pd_implicit.verification.crosscheck import compare

    orig = solve_mod.solve_adr

    def perturbed(K, f, *a, **k):
        return orig(K, f * (1 + 1e-6), *a, **k)

    monkeypatch.setattr(solve_mod, "solve_adr", perturbed)
    rep = compare(_thin(0.2))
    assert rep["verdict"] == "disagree" and not rep["agree"]
    assert any("ADR residual" in m for m in rep["failures"])
    assert rep["fields"]["w"]["l2"] == pytest.approx(1e-6, rel=0.05)
    # (the bound itself grows with ADR's residual, so it does not flag this difference: with both residuals within
    # their limits the difference is within the bound by construction; it is the residual check that catches it)


def test_crosscheck_cannot_tell_exit_4(tmp_path, capsys, monkeypatch):
    from pd_implicit.gallery import central_crack
    import pd_implicit.verification.crosscheck as cc

    # rtol 1e-2 on the thin plate: the residuals then allow differences of ~2e-2 (bound ~1e-2, scaling like rtol
    # from 1.2e-8 at 1e-8): more than CANNOT_TELL_ABOVE, so no verdict either way
    path = tmp_path / "thin.toml"
    path.write_text(central_crack(spacing=0.05, thickness=0.01, rtol=1e-2))
    js = tmp_path / "cc.json"
    code = main(["crosscheck", str(path), "--json", str(js)])
    cap = capsys.readouterr()
    assert code == 4, cap.err
    rep = json.loads(js.read_text())
    assert rep["verdict"] == "cannot tell" and rep["cannot_tell"] and not rep["failures"]
    assert "tighten [solver] rtol" in rep["cannot_tell"][0] and "CANNOT TELL" in cap.out
    assert rep["blocks_check"]["out_of_plane"]["tolerance"] > cc.CANNOT_TELL_ABOVE
    assert len(cap.err.strip().splitlines()) == 1 and "cannot tell" in cap.err
    # no eigenvalue: no bound, cannot tell (with why)
    monkeypatch.setattr(cc, "lowest_eigenvalue", lambda *a, **k: {
        "omega_min2": 1.0, "lower": 1.0, "eta": 1.0, "method": "lobpcg", "iterations": 200, "converged": False,
        "seconds": 0.0, "note": "lobpcg: eta / theta 1.0e+00 > 0.001 after 200 iterations"})
    code = main(["crosscheck", str(path), "--json", str(js), "--set", "solver.rtol=1e-8"])
    cap = capsys.readouterr()
    rep = json.loads(js.read_text())
    assert code == 4 and rep["verdict"] == "cannot tell"
    assert "omega_min^2 was not measured" in rep["cannot_tell"][0] and "lobpcg" in rep["cannot_tell"][0]
    assert rep["blocks_check"]["out_of_plane"]["bound"] is None and rep["field_tolerance"] is None


@pytest.mark.parametrize("symmetry", [False, True], ids=["free_whole", "half"])
def test_crosscheck_agrees_on_a_free_plate_pulled_along_its_crack(symmetry):
    # TENSION_FREE (in plane, self-equilibrated tractions) with a crack along the tension: no singularity, K_I and
    # K_II are noise (K_I ~ 3e-3 beside K_II ~ 1e-2). Whole plate: three rigid modes, omega_min^2 is the lowest
    # eigenvalue on their Lam-orthogonal complement (checked against a dense solve skipping the three zeros).
    # Half plate (the mirror holds two of the modes): K_I's difference against its own largest value was 1.7e-6 > the
    # 1.3e-6 allowed, with the fields agreeing to 8e-9; against the largest of K_I, K_II it is within.
    import scipy.linalg as sla

    from conftest import TENSION_FREE
    from pd_implicit.core.system import block_system, discretize
    from pd_implicit.scene import load_scene_text
    from pd_implicit.verification.crosscheck import compare

    text = TENSION_FREE + '\n[[crack]]\nstart = [-0.3, 0.05]\nend = [0.3, 0.05]\n'
    scene = load_scene_text(text, ["solver.rtol=1e-8", f"discretization.symmetry={str(symmetry).lower()}"])
    rep = compare(scene)
    assert rep["verdict"] == "agree", rep["failures"]
    b = rep["blocks_check"]["in_plane"]
    s = block_system(discretize(scene), "in_plane")
    skip = s.nullspace.shape[1]
    assert skip == (1 if symmetry else 3)        # the mirror x = 0 holds u and the rotation; v is free
    Kd = s.K.toarray()
    lam = 0.25 * np.abs(Kd).sum(axis=1)
    exact = sla.eigh(Kd, np.diag(lam), eigvals_only=True, subset_by_index=[skip, skip])[0]
    assert b["omega_min2"] == pytest.approx(exact, rel=1e-6)
    assert 0 < b["lam_weighted_difference"] <= b["bound"]
    worst = max(v for row in rep["fracture"] for v in row["K_I"])
    assert worst <= rep["fracture_tolerance"]["K_I"]
