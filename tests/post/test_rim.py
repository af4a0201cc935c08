"""The hoop resultants on a hole's rim (pd_implicit.post.rim): exact fields imposed on small plates separate the
rim recovery from the model; the nominal far field; the summary, table and ParaView output."""
import math
from dataclasses import replace

import numpy as np
import pytest

from pd_implicit.gallery import bending_hole_plate, bowie_plate, kirsch_plate
from pd_implicit.io.results import format_summary, summary_dict
from pd_implicit.pipeline import run
from pd_implicit.post.rim import nominal, rim_samples, rim_values
from pd_implicit.scene import load_scene_text
from pd_implicit.verification.closed_form import kirsch_u

E, NU, H = 1000.0, 0.3, 0.1       # kirsch_plate's defaults


def _kirsch_result(ratio: float, width: float = 6.0):
    """A solved small Kirsch plate (R = 1) whose in-plane field is then replaced by Kirsch's exact one."""
    res = run(load_scene_text(kirsch_plate(spacing=1.0 / ratio, width=width, method="direct")), fracture=False)
    res.u = res.u.copy()
    res.u[:, 0:2] = np.array([kirsch_u(x, y) for x, y in res.grid.points])
    res._kinematics = None
    return res


def _rim_error(res, block="in_plane"):
    xb, yb, v, _ = rim_samples(res, 0, block)
    ok = np.isfinite(v)
    th = np.arctan2(yb[ok], xb[ok])
    # Kirsch (Timoshenko & Goodier sec. 35), tension s = 1 along y: sigma_tt(R, th) = s (1 + 2 cos 2 th)
    ref = 1.0 + 2.0 * np.cos(2.0 * th)
    scale = E * H / 12.0 * H * H if block == "out_of_plane" else H     # M_tt = E h^3/12 kappa_tt, N_tt = h sigma
    return v[ok] / scale - ref * (1.0 / E if block == "out_of_plane" else 1.0)


@pytest.fixture(scope="module")
def kirsch10():
    return _kirsch_result(10.0)


def test_rim_value_of_kirschs_exact_field_converges_at_second_order():
    # Independent field: Kirsch's exact displacements at the PD points; the rim recovery must return
    # sigma_tt = s (1 + 2 cos 2 theta) on the rim (closed form).  Measured rms error (units of s) 0.0184 / 0.0046 /
    # 0.00064 at R/dx = 10 / 20 / 40 (W = 4 R): order 2.0 then 2.9; at R/dx = 5 the window of two horizons spans
    # more than a radian of the rim and the error is 0.033 (order 0.9 to R/dx = 10).
    e10, e20 = (float(np.sqrt(np.mean(_rim_error(_kirsch_result(q, width=4.0)) ** 2))) for q in (10.0, 20.0))
    rate = math.log(e10 / e20, 2)
    assert e20 < 0.006
    assert rate > 1.7, (e10, e20, rate)


def test_reported_rim_concentration_of_the_exact_field(kirsch10):
    # Closed form: the largest hoop stress is 3 s at theta = 0 (and 180 degrees); the nominal far field of the
    # scene is s h (edge tractions s = 1 on top and bottom).  On this 6 R plate the traction-free series applies
    # (post/rim_series.py) and returns Kirsch's 3 to round-off from his exact field (the rim samples gave 2.966);
    # the reported value must follow the field now in ``u`` (the run's own series is not reused)
    (h,) = rim_values(kirsch10)
    assert h["center"] == [0.0, 0.0] and h["shape"] == "circle"
    assert nominal(kirsch10.scene, "in_plane") == pytest.approx(H)
    assert h["N_tt_method"] == "traction-free series"
    assert h["scf_membrane"] == pytest.approx(3.0, rel=1e-9)
    assert h["N_tt_max"] == pytest.approx(3.0 * H, rel=1e-9)
    assert min(abs(h["N_tt_angle_deg"]), 180.0 - abs(h["N_tt_angle_deg"])) < 10.0
    assert "M_tt_max" not in h                # the out-of-plane block is not loaded


def test_bending_path_uses_the_rotations_with_the_plate_signs(kirsch10):
    # The same exact field as rotations: phi = (theta_y, -theta_x) = (u_K, v_K) makes kappa_tt = eps_tt of Kirsch,
    # so M_tt = E h^3 / 12 kappa_tt must equal h^2/12 N_tt of the membrane case (identity of the two code paths).
    res = kirsch10
    u = res.u.copy()
    u[:, 4], u[:, 3] = u[:, 0], -u[:, 1]
    res2 = type(res)(scene=res.scene, grid=res.grid, u=u, blocks=dict(res.blocks))
    res2.blocks["out_of_plane"] = res.blocks["in_plane"]
    _, _, vm, _ = rim_samples(res, 0, "in_plane", series=False)     # the samples' path (the series is membrane only)
    _, _, vb, _ = rim_samples(res2, 0, "out_of_plane")
    ok = np.isfinite(vm)
    assert np.allclose(vb[ok], vm[ok] * H * H / 12.0, rtol=1e-10, atol=0.0)


def test_nominal_far_field_is_only_a_uniform_opposite_pair():
    bend = load_scene_text(bending_hole_plate(spacing=0.5, thickness=0.1, width=8.0))
    assert nominal(bend, "out_of_plane") == pytest.approx(1.0)          # M = 1 on top and bottom
    assert nominal(bend, "in_plane") is None
    kir = load_scene_text(kirsch_plate(spacing=0.5, width=8.0))
    top, bottom = kir.loads
    # nominal reads the loads only: scenes the parser would refuse as unbalanced are fine here
    assert nominal(replace(kir, loads=(top, replace(bottom, value=2.0))), "in_plane") is None   # unequal
    assert nominal(replace(kir, loads=(top, replace(bottom, span=(-1.0, 1.0)))), "in_plane") is None  # partial
    assert nominal(replace(kir, loads=(top,)), "in_plane") is None                                 # one edge


def test_rim_samples_next_to_a_crack_are_left_out_with_a_note():
    res = run(load_scene_text(bowie_plate(spacing=0.2, crack_length=0.6, width=6.0, method="direct")))
    (h,) = rim_values(res)
    assert any("crack" in n for n in h["notes"])
    xb, yb, v, dropped = rim_samples(res, 0, "in_plane")
    assert dropped > 0 and np.isfinite(v).sum() > 10
    # no kept sample within a horizon of the two cracks along the x axis (|y| small near x = +-1)
    assert np.all(np.hypot(np.abs(xb) - 1.0, yb) > res.grid.delta)


def test_summary_and_terminal_table_carry_the_holes(kirsch10):
    kirsch10.holes = rim_values(kirsch10)
    s = summary_dict(kirsch10)
    assert s["holes"][0]["scf_membrane"] == kirsch10.holes[0]["scf_membrane"]
    text = format_summary(kirsch10, s)
    assert "hole rims" in text and "N_tt" in text
