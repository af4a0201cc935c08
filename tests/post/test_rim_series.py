"""The traction-free series of a circular rim (pd_implicit/post/rim_series.py): every member is traction free on the
rim, Kirsch's field is a member, and the rim value of a solve is the same whole or symmetry-reduced."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pd_implicit.gallery import kirsch_plate
from pd_implicit.pipeline import run
from pd_implicit.post import rim_series as rs
from pd_implicit.scene import load_scene_text
from pd_implicit.verification.closed_form import kirsch_u

E, NU = 1000.0, 0.3


def _potentials(a: dict):
    """f, f', f'', g' of the series for the complex coefficients ``a`` {n: a_n}, written out from the module's
    relation b_m = -(conj(a_-m) + (2 + m) a_(2+m)) (m != 0) independently of :func:`rim_series.columns`."""
    ms = {m for n in a for m in (-n, n - 2) if m != 0}
    b = {m: -(np.conj(a.get(-m, 0.0)) + (2 + m) * a.get(2 + m, 0.0)) for m in ms}

    def df(w):
        return sum(n * c * w ** (n - 1) for n, c in a.items())

    def d2f(w):
        return sum(n * (n - 1) * c * w ** (n - 2) for n, c in a.items())

    def dg(w):
        return sum(m * c * w ** (m - 1) for m, c in b.items())
    return df, d2f, dg


def test_every_member_is_traction_free_on_the_rim():
    # expected value: 0, the traction sigma_rr - i sigma_rt = 2 Re f' - e^(2 i theta) (conj(w) f'' + g') on |w| = 1
    # (Muskhelishvili's formulas) for random coefficients of every order the fit uses
    rng = np.random.default_rng(5)
    a = {n: complex(*rng.standard_normal(2)) for n in range(-rs.ORDER, rs.ORDER + 1)}
    df, d2f, dg = _potentials(a)
    th = np.linspace(-math.pi, math.pi, 97)
    w = np.exp(1j * th)
    t = 2 * np.real(df(w)) - np.exp(2j * th) * (np.conj(w) * d2f(w) + dg(w))
    scale = np.max(np.abs(np.real(df(w))))
    assert np.max(np.abs(t)) <= 1e-12 * scale
    # and the columns are the displacements of these potentials: kappa f - w conj(f') - conj(g)
    coef = np.array([v for n in range(-rs.ORDER, rs.ORDER + 1) for v in (a[n].real, a[n].imag)])
    pts = 1.5 * np.exp(1j * th)
    U = rs.columns(pts, rs.ORDER, 2.0) @ coef
    f = sum(c * pts**n for n, c in a.items())
    ms = {m for n in a for m in (-n, n - 2) if m != 0}
    b = {m: -(np.conj(a.get(-m, 0.0)) + (2 + m) * a.get(2 + m, 0.0)) for m in ms}
    g = sum(c * pts**m for m, c in b.items())
    assert np.allclose(U, 2.0 * f - pts * np.conj(df(pts)) - np.conj(g), rtol=1e-12, atol=1e-12)


def test_kirsch_exact_displacements_give_three():
    # expected value: Kirsch 1898, sigma_tt(R, 0) = 3 s for tension s along y (closed form); the fit of his exact
    # displacements in the annulus reproduces them (residual at round-off) and the rim value 3 at theta = 0
    rng = np.random.default_rng(0)
    p = rng.uniform(-3.0, 3.0, (3000, 2))
    r = np.hypot(p[:, 0], p[:, 1])
    p = p[(r > 1.3) & (r < 3.0)]
    uv = np.array([kirsch_u(x, y, E=E, nu=NU) for x, y in p])
    coef, res = rs.fit(p, uv, (0.0, 0.0), 1.0, E, NU)
    assert res < 1e-12
    th = np.linspace(-math.pi, math.pi, 721)
    st = rs.hoop(coef, th)
    assert st.max() == pytest.approx(3.0, abs=1e-10)
    assert st[np.argmin(np.abs(th))] == pytest.approx(3.0, abs=1e-10)
    assert rs.hoop(coef, [math.pi / 2])[0] == pytest.approx(-1.0, abs=1e-10)   # -s at the load's axis (Kirsch)


def test_reduced_and_whole_give_the_same_rim_value():
    # expected value: the whole plate's solve (an independent computation through the unreduced path); the series
    # is fitted to the same displacements, mapped from the quarter
    sc = load_scene_text(kirsch_plate(spacing=0.2, width=20.0))
    q = run(sc, fracture=False)
    w = run(sc, fracture=False, symmetry=False)
    assert q.symmetry and not w.symmetry
    hq, hw = q.holes[0], w.holes[0]
    assert hq["N_tt_method"] == hw["N_tt_method"] == "traction-free series"
    assert hq["scf_membrane"] == pytest.approx(hw["scf_membrane"], rel=1e-8)
    assert hq["N_tt_angle_deg"] == pytest.approx(hw["N_tt_angle_deg"], abs=1e-6)


def test_no_series_next_to_an_edge_or_a_crack():
    # a hole whose annulus would reach the plate's edge, or a crack, keeps the rim samples, with the reason
    sc = load_scene_text(kirsch_plate(spacing=0.2, width=4.0))
    span, why = rs.annulus(sc, 0, 3.015 * 0.2, 0.2)
    assert span is None and "narrower than R / 2" in why
    text = kirsch_plate(spacing=0.2, width=20.0) + "\n[[crack]]\nstart = [1.0, 0.0]\nend = [2.0, 0.0]\n"
    span, why = rs.annulus(load_scene_text(text), 0, 3.015 * 0.2, 0.2)
    assert span is None
    span, why = rs.annulus(load_scene_text(kirsch_plate(spacing=0.2, width=20.0)), 0, 3.015 * 0.2, 0.2)
    assert span == (pytest.approx(1.0 + 2 * 3.015 * 0.2), 3.0)


@pytest.mark.parametrize("feature", ["crack", "hole"])
def test_room_rule_at_its_margin(feature):
    # the rule (module docstring): r_out = min(3 R, d - 2 delta - dx) for a feature at distance d from the centre, and
    # no series when r_out - r_in < R / 2 (r_in = R + 2 delta): with dx = 0.1, delta = 0.3015, the limit is
    # d = 1.603 + 0.5 + 0.703 = 2.806 (a crack's nearest point, another hole's outline; a point support, which the
    # rule also counts, makes an in-plane scene without other supports invalid input, so it is not tried here)
    dx, delta = 0.1, 0.3015
    limit = 1.0 + 2 * delta + 0.5 + 2 * delta + dx
    for d, ok in ((limit + 0.01, True), (limit - 0.01, False)):
        extra = {"crack": f"\n[[crack]]\nstart = [{d}, 0.0]\nend = [{d + 1.0}, 0.0]\n",
                 "hole": f"\n[[hole]]\nshape = \"circle\"\ncenter = [{d + 0.5}, 0.0]\nradius = 0.5\n"}[feature]
        sc = load_scene_text(kirsch_plate(spacing=dx, width=20.0) + extra)
        span, why = rs.annulus(sc, 0, delta, dx)
        assert (span is not None) == ok, (d, why)
        if ok:
            assert span[1] == pytest.approx(d - 2 * delta - dx)


def test_a_crack_just_beyond_the_annulus_is_caught_by_the_order_check():
    # collinear cracks 1.2 R from the rim (R/dx = 20, W = 8 R) pass the room rule, but the rim value still moves with
    # the series' order (measured 0.48 % from order 6 to 8): the rim samples are used, with the reason
    text = (kirsch_plate(spacing=0.05, width=8.0) + "\n[[crack]]\nstart = [2.2, 0.0]\nend = [3.0, 0.0]\n"
            "\n[[crack]]\nstart = [-3.0, 0.0]\nend = [-2.2, 0.0]\n")
    res = run(load_scene_text(text), fracture=False)
    assert rs.annulus(res.scene, 0, res.solve_grid.delta, 0.05)[0] is not None
    h = res.holes[0]
    assert h["N_tt_method"] == "rim samples"
    assert any("moves by" in n for n in h["notes"])


def test_series_stress_is_kirschs_and_the_files_carry_it_next_to_the_rim():
    # expected values: Kirsch's sigma_yy (closed form, Timoshenko & Goodier sec. 35) at interior points from the fit
    # of his exact displacements; and in a solve, the written N_yy of the points nearer the rim than the annulus is
    # h times the fitted series' sigma_yy there (the rim value's own field), the other points' the model's
    from pd_implicit.io.mesh import point_fields
    from pd_implicit.post.resultants import resultant_fields
    from pd_implicit.post.rim import membrane_series
    from pd_implicit.verification.closed_form import kirsch_stress_yy

    rng = np.random.default_rng(1)
    p = rng.uniform(-3.0, 3.0, (3000, 2))
    r = np.hypot(p[:, 0], p[:, 1])
    p = p[(r > 1.3) & (r < 3.0)]
    coef, _ = rs.fit(p, np.array([kirsch_u(x, y, E=E, nu=NU) for x, y in p]), (0.0, 0.0), 1.0, E, NU)
    q = np.array([[1.05, 0.0], [0.0, 1.2], [0.7, 0.8], [-1.5, 0.4]])
    syy = rs.stress(coef, q[:, 0] + 1j * q[:, 1])[1]
    assert np.allclose(syy, [kirsch_stress_yy(x, y) for x, y in q], rtol=0, atol=1e-10)

    res = run(load_scene_text(kirsch_plate(spacing=0.2, width=20.0)), fracture=False)
    model = resultant_fields(res)["N_yy"]
    written = point_fields(res)["N_yy"]
    coef, info = membrane_series(res, 0)
    pts = res.grid.points
    near = np.hypot(pts[:, 0], pts[:, 1]) < info["r_in"]
    assert near.any() and (~near).any()
    w = pts[near, 0] + 1j * pts[near, 1]
    assert np.allclose(written[near], 0.1 * rs.stress(coef, w)[1], rtol=1e-12, atol=0)
    assert np.array_equal(written[~near], model[~near])
