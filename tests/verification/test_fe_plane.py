"""pd_implicit/verification/fe/plane.py (the NGSolve plane-stress references) against closed forms, on coarse
meshes (each solve well under a second).  Needs the ``reference`` extra (NGSolve): skipped without it, as in CI.
The module is loaded by its path: it needs only NGSolve, not the package's own dependencies."""
from __future__ import annotations

import importlib.util
import math
import pathlib
import subprocess
import sys

import pytest

PLANE = pathlib.Path(__file__).resolve().parents[2] / "pd_implicit" / "verification" / "fe" / "plane.py"


def _plane():
    spec = importlib.util.spec_from_file_location("fe_plane", PLANE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def plane():
    ng = pytest.importorskip("ngsolve")
    ng.SetNumThreads(1)
    return _plane()


def test_the_module_imports_without_ngsolve():
    # 'import pd_implicit' must never need the extra: the module imports NGSolve inside its functions only
    code = (f"import importlib.util, sys; s = importlib.util.spec_from_file_location('p', {str(PLANE)!r}); "
            "m = importlib.util.module_from_spec(s); s.loader.exec_module(m); "
            "print(any(k.split('.')[0] in ('ngsolve', 'netgen') for k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("case,area", [("two", 100.0 - math.pi / 4), ("one", 200.0 - math.pi / 2),
                                       ("nocrack", 100.0 - math.pi / 4), ("center", 100.0)])
def test_the_faces_are_the_plate_minus_the_hole(plane, case, area):
    # W = 20, R = 1: the quarter (half for 'one') of the square minus the hole, the rim an exact circle
    face, tip, rho = plane.geometry(case, 20.0, 1.0, 0.5)
    assert face.mass == pytest.approx(area, rel=1e-12)


def test_kirsch_hoop_stress(plane):
    # Kirsch (infinite plate): sigma_yy(R, 0) = 3 sigma.  At W/R = 80 the finite plate adds +0.18 % (3.0053,
    # measured by this module and by the former hand-written T6 code; the excess falls like 1/W^2)
    o = plane.solve("nocrack", 80.0, 0.0, order=4, h=1.0)
    assert o["hoop"] == pytest.approx(3.0, rel=4e-3)
    assert o["hoop"] > 3.0


def test_centre_crack_against_tada(plane):
    # centre crack a/b = 0.3 in a strip of half width b = 10 and half height H = 3 b, no hole: Tada's formula
    # (Tada, Paris & Irwin, Handbook, 2.1; stated accurate to 0.1 %) F = (1 - 0.025 l^2 + 0.06 l^4) sqrt(sec(pi l/2))
    # = 1.05751 for the infinitely long strip; the finite height adds +0.02 % (both FE codes; this mesh, p = 4 and
    # 30 000 DOFs, measured 1.05773).  Tolerance: Tada's stated 0.1 %.
    lam = 0.3
    tada = (1 - 0.025 * lam ** 2 + 0.06 * lam ** 4) * math.sqrt(1 / math.cos(math.pi * lam / 2))
    o = plane.solve("center", 20.0, 3.0, H=30.0, order=4, h=0.5)
    assert o["F"] == pytest.approx(tada, rel=1e-3)
    assert o["spread"] < 1e-4                      # the three J domains agree (measured 3.7e-5)


@pytest.mark.parametrize("case,stored,measured", [("two", 1.915383, 1.915388), ("one", 1.788131, 1.788136)])
def test_bowie_on_a_coarse_mesh(plane, case, stored, measured):
    # an independent computation: bowie_fe.csv's F at W/R = 20, s/R = 0.5 (the former hand-written T6 code, quarter-
    # point tips, 33-54 k DOFs, stated change < 1e-5 under refinement).  This coarse mesh (p = 4, 6.4 k / 10.7 k
    # DOFs) measured ``measured``; a tip, J or boundary-condition bug would be off by far more than 1e-4.
    o = plane.solve(case, 20.0, 0.5, order=4, h=1.0)
    assert o["F"] == pytest.approx(stored, rel=1e-4)
    assert o["spread"] < 1e-5
