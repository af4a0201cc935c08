"""The uniform field along the crack (pd_implicit.post.uniform), fitted and removed before the domain integrals.

Expected values:
* the fit of a field in the span of its basis returns its uniform coefficient exactly (least squares, round-off);
* the uniform states themselves: ``M = T e1 e1`` with the plate compliance (plane-stress form, ``E -> E h^3 / 12``),
  ``grad w = -phi`` (zero shear strain), ``N = h T e1 e1`` with plane stress; removing them leaves zero;
* the T-stress of an inclined centre crack under uniaxial tension s in an infinite plate, ``T = s (sin^2 b - cos^2 b)
  = -s cos 2b`` (the remote stress resolved on the crack: sigma_11 - sigma_22; Williams 1957, the constant term);
* J is unchanged by the removal in the continuum (module docstring): what the scene tests check is the discrete
  effect, against values measured on 2026-12-17 (stated where used).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from pd_implicit.gallery import central_crack, inclined_crack_bending, inclined_tension_crack
from pd_implicit.pipeline import run
from pd_implicit.post import auxiliary as aux
from pd_implicit.post import uniform
from pd_implicit.post.fracture import UNIFORM_PLATE_MIN_H, fracture_parameters
from pd_implicit.post.resultants import Kinematics
from pd_implicit.scene import load_scene_text

E, NU, H = 200.0, 0.3, 0.5


def _annulus(n=300, seed=1):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.05, 0.3, n)
    th = rng.uniform(-math.pi, math.pi, n)
    return np.column_stack([r * np.cos(th), r * np.sin(th)])


def test_the_fit_recovers_the_uniform_part_of_a_field_in_its_basis():
    x = _annulus()
    T = -0.45
    e11 = np.zeros((len(x), 2, 2))
    e11[:, 0, 0] = 1.0
    sig = (0.7 * aux.williams(x, "I", E, NU)[0] + 0.3 * aux.williams(x, "II", E, NU)[0]
           + 0.2 * aux.shift_probe(x, "I", E, NU)[0] - 0.1 * aux.shift_probe(x, "II", E, NU)[0] + T * e11)
    assert uniform.membrane_uniform(x, sig, E, NU) == pytest.approx(T, abs=1e-10)
    M = (1.3 * aux.bending(x, 1, E, NU, H)[0] - 0.4 * aux.bending(x, 2, E, NU, H)[0]
         + 0.05 * aux.bending_probe(x, 1, E, NU, H)[0] + T * e11)
    assert uniform.plate_uniform(x, M, E, NU, H) == pytest.approx(T, abs=1e-10)
    # a field without a uniform part, and too few points to fit: zero
    assert uniform.membrane_uniform(x, aux.williams(x, "I", E, NU)[0], E, NU) == pytest.approx(0.0, abs=1e-10)
    assert uniform.membrane_uniform(x[:1], sig[:1], E, NU) == 0.0


@pytest.mark.parametrize("angle", [0.0, 30.0, 135.0])
def test_removing_the_uniform_states_leaves_nothing(angle):
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    R = np.array([[c, s], [-s, c]])
    e1, e2 = R
    tip = np.array([0.3, -0.2])
    pts = tip + _annulus(50)
    Tp, Tm = 0.8, -1.7
    D = E * H**3 / (12 * (1 - NU**2))
    # the uniform plate state written out: kappa from M = T e1 e1 by the plate's plane-stress compliance
    kap = Tp * (1 + NU) / (E * H**3 / 12) * (np.outer(e1, e1) - NU / (1 + NU) * np.eye(2))
    M = D * ((1 - NU) * kap + NU * np.trace(kap) * np.eye(2))
    assert M == pytest.approx(Tp * np.outer(e1, e1), abs=1e-12)
    eps = Tm / E * ((1 + NU) * np.outer(e1, e1) - NU * np.eye(2))
    N = E * H / (1 - NU**2) * ((1 - NU) * eps + NU * np.trace(eps) * np.eye(2))
    n = len(pts)
    tile = lambda A: np.repeat(A[None], n, axis=0)  # noqa: E731
    dw = -(pts - tip) @ kap.T
    kin = Kinematics(grad=np.zeros((n, 5, 2)), phi=np.zeros((n, 2)), dphi=tile(kap), dw=dw, du=tile(eps), M=tile(M),
                     Q=np.zeros((n, 2)), N=tile(N), W_plate=np.full(n, 0.5 * np.sum(M * kap)),
                     W_membrane=np.full(n, 0.5 * np.sum(N * eps)))
    out = uniform.without_uniform(kin, pts, tip, R, Tp, Tm, E=E, nu=NU, h=H)
    for name in ("M", "dphi", "dw", "N", "du", "W_plate", "W_membrane"):
        assert np.abs(getattr(out, name)).max() < 1e-12 * max(1.0, np.abs(getattr(kin, name)).max()), name
    sub = uniform.subset(kin, np.array([3, 7]))
    assert sub.M.shape == (2, 2, 2) and sub.dw == pytest.approx(kin.dw[[3, 7]])


def test_a_crack_along_the_bending_stress_has_a_domain_independent_j():
    # Seed section 4.4 at 90 degrees (the crack runs along the bending stress M; h/a = 2, dx = 0.04): the uniform moment
    # along the crack is M itself less the finite plate's effect (fitted 0.83-0.85 M, measured 2026-12-17). As the field
    # is, the EDI's J_plate varies by 7.7 % over the default domains 4-6 ... 4-10 and Eq. (41) of the raw plate factors
    # is 0.958-1.004 of it; with the uniform field removed (the default) 2.1 % and 1.001-1.005: issue 14's 1 %.
    res = run(load_scene_text(inclined_crack_bending(spacing=0.04, angle_deg=90.0)))
    for remove, spread in ((True, 0.03), (False, 0.05)):
        tips = fracture_parameters(res, remove_uniform=remove)
        J = np.array([t["J_plate"] for t in tips])
        ratio = np.array([1.0 / c**2 for t in tips for c in t["plate_scale"]])
        if remove:
            assert J.max() / J.min() - 1.0 < spread
            assert np.all(np.abs(ratio - 1.0) < 0.01)
            assert all(0.8 < T < 0.9 for t in tips for T in t["T_plate"])
        else:
            assert J.max() / J.min() - 1.0 > spread
            assert ratio.min() < 0.97
            assert all(T == 0.0 for t in tips for T in t["T_plate"])


def test_the_membrane_fit_finds_the_t_stress_of_an_inclined_crack():
    # a = 12.5 spacings in a plate 24 a wide under s = 1 at 75 degrees: T within 0.03 s of the infinite plate's
    # -s cos 2b = 0.866 (measured 0.862-0.876 over 4-6 ... 8-16 on 2026-12-17; 0.861-0.864 at a = 20 spacings)
    b = 75.0
    res = run(load_scene_text(inclined_tension_crack(spacing=0.02, angle_deg=b, domains=[(4, 6), (4, 10), (8, 16)])))
    for tip in res.fracture:
        for T in tip["T_membrane"]:
            assert T == pytest.approx(-math.cos(2 * math.radians(b)), abs=0.03)
        assert all(T == 0.0 for T in tip["T_plate"])      # no plate field: nothing fitted


def test_a_plate_thinner_than_the_threshold_keeps_its_uniform_moment():
    # below h = UNIFORM_PLATE_MIN_H dx the plate's uniform moment is not removed (docs/fracture.md: at h/dx <= 2 the
    # removal moved EDI / G away from 1): T_plate stays zero and J equals the one computed without removal
    dx = 0.05
    res = run(load_scene_text(central_crack(spacing=dx, thickness=2.0 * dx)))
    assert 2.0 < UNIFORM_PLATE_MIN_H
    kept = fracture_parameters(res, remove_uniform=False)
    for a, b in zip(res.fracture, kept):
        assert all(T == 0.0 for T in a["T_plate"])
        assert a["J_plate"] == pytest.approx(b["J_plate"], rel=1e-12)
