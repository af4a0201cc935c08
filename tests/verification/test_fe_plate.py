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


def _sampled_kinematics(pl, g, rel, near, faces=None):
    """pd_implicit Kinematics at the grid's plate points whose only field is the FE twist field sampled at ``rel``
    (the points relative to the FE's frame) where ``near``; points on the crack line take the face ``faces`` gives."""
    import numpy as np

    from pd_implicit.post.resultants import Kinematics
    from pd_implicit.verification.fe import plate

    n = g.n_real
    sample = rel[near].copy()
    if faces is not None:
        on = np.abs(sample[:, 1]) < 1e-12
        sample[on, 1] = np.where(faces[near][on] < 0, -1e-300, 0.0)        # -0: the lower face (twist_sample)
    arr = {"dw": np.zeros((n, 2)), "phi": np.zeros((n, 2)), "dphi": np.zeros((n, 2, 2)), "M": np.zeros((n, 2, 2)),
           "Q": np.zeros((n, 2))}
    for k, v in plate.twist_sample(pl, sample).items():
        arr[k][near] = v
    grad = np.zeros((n, 5, 2))
    grad[:, 2], grad[:, 3], grad[:, 4] = arr["dw"], -arr["dphi"][:, 1], arr["dphi"][:, 0]
    return Kinematics(grad=grad, phi=arr["phi"], dphi=arr["dphi"], dw=arr["dw"], du=np.zeros((n, 2, 2)), M=arr["M"],
                      Q=arr["Q"], N=np.zeros((n, 2, 2)), W_plate=np.zeros(n), W_membrane=np.zeros(n))


@pytest.mark.parametrize("field, band", [("anti-plane", 0.015), ("completed", 0.035)])
def test_mode_3_fields_on_the_fe_twist_field_sampled_at_grid_points(field, band):
    pytest.importorskip("ngsolve")
    import math

    import numpy as np

    from pd_implicit.core.system import discretize
    from pd_implicit.gallery import tension_crack
    from pd_implicit.post.fracture import domain_weights, interaction, shape_inverse
    from pd_implicit.scene import load_scene_text
    from pd_implicit.verification.fe import plate

    # The FE field of the infinite plate under remote twist (h/a = 1, nu = 0.3, W = 40, level 2), sampled at the
    # points of a PD grid (dx = 0.02, a = 25 spacings) and fed into pd_implicit's interaction sums with the grid's
    # nonlocal q (domains 0.16-0.32, 0.16-0.4, 0.24-0.4, i.e. r / h = 0.32-0.8): both mode-3 auxiliary fields must give
    # the continuum's K3 (reissner_twist_fe.csv: F3 = -0.55759, the infinite plate) to the grid's quadrature of the
    # singular fields.  Measured 2026-12-25: anti-plane -0.5525 / -0.5518 / -0.5512 (-0.9 ... -1.1 %), completed
    # (auxiliary.transverse_shear_completed on the mode-2 tip) -0.5468 / -0.5440 / -0.5413 (-1.9 ... -2.9 %: its
    # bracket's terms are several times K3 and cancel, so the sums' error is larger); with the sign of its M^aux
    # flipped F3 = +4.2 ... +6.3, of its residual R F3 = +0.8 ... +2.9 (the code path is seen).  At dx = 0.04 (the
    # suite's spacing) the same sums give -4.7 ... +2.3 % (anti-plane) and -7.4 ... +3.8 % (completed).
    nu, h, a, dx, E = 0.3, 0.5, 0.5, 0.02, 200e3
    pl = plate.twist_plate(nu=nu, h=h, a=a, W=40.0, E=E, level=2)
    g = discretize(load_scene_text(tension_crack(spacing=dx, crack_ratio=0.5, width=2.0, length=2.0, E=E, nu=nu)),
                   symmetry=False).grid
    tip, pts = np.array([a, 0.0]), g.points
    kin = _sampled_kinematics(pl, g, pts, np.hypot(pts[:, 0] - a, pts[:, 1]) < 0.45)
    Kinv = shape_inverse(g)[0]
    for r_in, r_out in ((0.16, 0.32), (0.16, 0.4), (0.24, 0.4)):
        w = domain_weights(pts, tip, r_in, r_out, grid=g, Kinv=Kinv, q_gradient="nonlocal")
        k = interaction(kin, pts, dx * dx, tip, np.array([1.0, 0.0]), w, E=E, nu=nu, h=h, k_s=5 / 6, k3_field=field)
        assert k["K3"] / math.sqrt(a) == pytest.approx(-0.55759, rel=band)


def test_completed_mode_3_field_equals_the_anti_plane_one_on_the_fe_field():
    pytest.importorskip("ngsolve")
    from pd_implicit.verification.fe import plate

    # In the continuum both mode-3 auxiliary fields give the crack-tip limit (docs/fracture.md, "K3: a completed
    # auxiliary field"): on the FE field under remote twist (W = 40, exact q) measured 2026-12-25 apart by at most
    # 4.2e-4 (h/a = 1, nu = 0.3, level 2) and 1.5e-4 (h/a = 2, nu = 0, level 3) on these domains (level 2 at
    # h/a = 4: 1.3e-3; level 3: 2.5e-4 at h/a = 0.25 ... 2, 2.2e-3 at h/a = 0.1 on 0.1-0.4, radii up to 8 h)
    for h, nu, level, band in ((0.5, 0.3, 2, 1e-3), (1.0, 0.0, 3, 4e-4)):
        pl = plate.twist_plate(nu=nu, h=h, W=40.0, level=level)
        for ri, ro in ((0.02, 0.1), (0.05, 0.2), (0.1, 0.4)):
            k3 = plate.interaction(pl, 0.5, ri, ro, modes=(3,))["K3"]
            assert plate.k3_completed(pl, 0.5, ri, ro) == pytest.approx(k3, rel=band)


def test_completed_mode_3_field_with_grid_points_on_the_crack_line():
    pytest.importorskip("ngsolve")
    import math

    import numpy as np

    from pd_implicit.core.system import discretize
    from pd_implicit.gallery import scene_text
    from pd_implicit.post.fracture import domain_weights, interaction, shape_inverse
    from pd_implicit.post.interaction import crack_line_faces
    from pd_implicit.scene import load_scene_text
    from pd_implicit.verification.fe import plate

    # The FE twist field (h/a = 1, nu = 0.3, W = 40, level 2) sampled at PD grid points, dx = 0.04, with the PD crack
    # through a row of points (y = dx/2), those points given the face the bond-cut side rule gives them, as the
    # interaction sums see an inclined crack through points: the completed mode-3 field reads the continuum's K3
    # (F3 = -0.55759, reissner_twist_fe.csv) on 4-8 / 4-10 / 6-10 spacings as -7.1 / -0.2 / +7.0 % (measured
    # 2026-12-25; the band 8 % is that spread, the mean -0.1 % is held to 1 %; the same grid with the crack between
    # rows -7.4 / -1.9 / +3.8 %), the anti-plane field as -22.6 / -18.9 / -14.8 % (between rows -4.7 / -1.4 / +2.3
    # %): its tip-dominated equilibrium term is what the points on the line upset (docs/fracture.md, "K3: a completed
    # auxiliary field").  At dx = 0.02 the anti-plane field's shift is +2.3 ... +2.9 %, the completed one's within 1 %.
    nu, h, a, dx, E = 0.3, 0.5, 0.5, 0.04, 200e3
    pl = plate.twist_plate(nu=nu, h=h, a=a, W=40.0, E=E, level=2)
    y0 = dx / 2
    g = discretize(load_scene_text(scene_text(
        width=2.0, length=2.0, thickness=0.1, E=E, nu=nu, spacing=dx, horizon=3.015, cracks=[((-a, y0), (a, y0))],
        supports=[], loads=[("edge_traction", "top", 1.0), ("edge_traction", "bottom", 1.0)], method="auto",
        rtol=1e-8, domains=None)), symmetry=False).grid
    tip, pts = np.array([a, y0]), g.points
    rel = pts - [0.0, y0]
    near = np.hypot(rel[:, 0] - a, rel[:, 1]) < 0.45
    faces = crack_line_faces(pts, tip, np.array([1.0, 0.0]), np.array([-a, y0, a, y0]))
    assert (np.abs(rel[near][:, 1]) < 1e-12).sum() > 10
    kin = _sampled_kinematics(pl, g, rel, near, faces)
    Kinv = shape_inverse(g)[0]
    F3 = []
    for r_in, r_out in ((4, 8), (4, 10), (6, 10)):
        w = domain_weights(pts, tip, r_in * dx, r_out * dx, grid=g, Kinv=Kinv, q_gradient="nonlocal")
        w = tuple(w[:3]) + (faces[w[0]],)
        k = interaction(kin, pts, dx * dx, tip, np.array([1.0, 0.0]), w, E=E, nu=nu, h=h, k_s=5 / 6, k3_field="completed")
        F3.append(k["K3"] / math.sqrt(a))
    assert np.mean(F3) == pytest.approx(-0.55759, rel=0.01)
    assert np.allclose(F3, -0.55759, rtol=0.08)
