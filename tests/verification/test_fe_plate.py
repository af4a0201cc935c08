"""The NGSolve plate references (pd_implicit.verification.fe.plate, the optional ``reference`` extra).  Without
NGSolve only the import test runs (CI does not install the extra)."""
from __future__ import annotations

import subprocess
import sys

import pytest


def test_importing_the_module_does_not_import_ngsolve():
    code = ("import sys, pd_implicit.verification.fe.plate, pd_implicit.verification.fe.library_choice; "
            "print('ngsolve' in sys.modules or 'netgen' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_simply_supported_square_against_navier_thin_and_thick():
    pytest.importorskip("ngsolve")
    from pd_implicit.verification.fe import library_choice as lc

    # Navier's series with the shear term is exact for the hard simply supported plate; measured 2026-12-24:
    # k = 4, maxh = 0.1 gives +1.6e-9 (h/L = 0.1) and +4.9e-7 (h/L = 0.001, no locking)
    for h in (0.1, 0.001):
        w, _, _ = lc.ngsolve_square(h, 0.1, 4)
        assert abs(w / lc.navier(h) - 1) < 2e-6


def test_finite_cracked_plate_coarse_mesh_against_the_stored_reference():
    pytest.importorskip("ngsolve")
    from pd_implicit.verification.fe import plate

    # reissner_finite_plate_fe.csv, h/a = 1, nu = 0.3: 0.7352 (hand-written MITC4, level 4); NGSolve level 1
    # (1,454 DOFs) measured 0.73499 (domains 0.73434-0.73499), level 4 0.735276 (2026-12-24): level 1 is within 3e-4
    o = plate.finite_plate_F1(nu=0.3, h=0.5, level=1)
    assert o["F1"]["0.1-0.4"] == pytest.approx(0.7352, rel=1e-3)
    assert max(o["F1"].values()) - min(o["F1"].values()) < 1e-3


def test_twist_quarter_plate_coarse_mesh_against_the_stored_reference():
    pytest.importorskip("ngsolve")
    from pd_implicit.verification.fe import plate

    # reissner_twist_fe.csv, h/a = 1, nu = 0.3: F2 = 0.52180, F3 = -0.55759 (infinite plate); W = 40 at level 1
    # measured F2 0.52296, F3 -0.56487, Eq. 41 / J 1.005 (2,033 DOFs, 2026-12-24; W = 80, level 4: 0.52183, -0.55761)
    o = plate.twist_K(nu=0.3, h=0.5, W=40.0, level=1)["0.1-0.4"]
    assert o["F2"] == pytest.approx(0.52180, rel=5e-3)
    assert o["F3"] == pytest.approx(-0.55759, rel=2e-2)
    assert o["eq41_over_J"] == pytest.approx(1.0, abs=1e-2)
