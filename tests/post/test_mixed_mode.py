"""Mixed-mode fracture parameters (pd_implicit.post.fracture.interaction, pd_implicit.post.auxiliary).

Expected values:
* the auxiliary fields: Williams' plane-stress crack-tip fields as printed in Anderson, Fracture Mechanics
  (3rd ed.), Table 2.1/2.2 (displacements written out independently here and differentiated by central
  differences), plane-stress Hooke's law, traction-free crack faces;
* an inclined centre crack (angle b to x) in a plate much larger than the crack under uniaxial tension s
  along y (infinite plate): K_I = s sqrt(pi a) cos^2 b, K_II = s sqrt(pi a) sin b cos b (Tada, Paris &
  Irwin, The Stress Analysis of Cracks Handbook, 3rd ed., p. 5.1 with the load resolved on the crack);
  the maximum-hoop-stress kink angle (Erdogan & Sih 1963) from those factors;
* the energy identities J_membrane = h (K_I^2 + K_II^2) / E and the seed's Eq. (41).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from pd_implicit.gallery import central_crack, inclined_tension_crack
from pd_implicit.pipeline import run
from pd_implicit.post import auxiliary as aux
from pd_implicit.post.fracture import fracture_parameters, kink_angle_deg, plate_energy
from pd_implicit.scene import load_scene_text

E, NU = 1.0e3, 0.3


def _williams_u(x, mode):
    """Anderson's Table 2.2 (plane stress, kappa = (3 - nu)/(1 + nu), unit K), written out again."""
    r, th = np.hypot(x[:, 0], x[:, 1]), np.arctan2(x[:, 1], x[:, 0])
    mu, kap = E / (2 * (1 + NU)), (3 - NU) / (1 + NU)
    f = np.sqrt(r / (2 * math.pi)) / (2 * mu)
    if mode == "I":
        return np.column_stack([f * np.cos(th / 2) * (kap - 1 + 2 * np.sin(th / 2) ** 2),
                                f * np.sin(th / 2) * (kap + 1 - 2 * np.cos(th / 2) ** 2)])
    return np.column_stack([f * np.sin(th / 2) * (kap + 1 + 2 * np.cos(th / 2) ** 2),
                            -f * np.cos(th / 2) * (kap - 1 - 2 * np.sin(th / 2) ** 2)])


@pytest.mark.parametrize("mode", ["I", "II"])
def test_williams_fields_are_consistent(mode):
    rng = np.random.default_rng(5)
    r = rng.uniform(0.2, 2.0, 200)
    th = rng.uniform(-3.0, 3.0, 200)
    x = np.column_stack([r * np.cos(th), r * np.sin(th)])
    sig, du1, eps = aux.williams(x, mode, E, NU)
    d = 1e-6
    ex, ey = np.array([d, 0.0]), np.array([0.0, d])
    gx = (_williams_u(x + ex, mode) - _williams_u(x - ex, mode)) / (2 * d)     # u_i,1
    gy = (_williams_u(x + ey, mode) - _williams_u(x - ey, mode)) / (2 * d)     # u_i,2
    np.testing.assert_allclose(du1, gx, rtol=1e-6, atol=1e-9 * np.abs(gx).max())
    # the strain the module returns is the symmetric gradient of the displacement (compatibility with
    # the stress through Hooke's law)
    np.testing.assert_allclose(eps[:, 0, 0], gx[:, 0], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(eps[:, 1, 1], gy[:, 1], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(eps[:, 0, 1], 0.5 * (gy[:, 0] + gx[:, 1]), rtol=1e-6, atol=1e-9)
    # traction-free faces: sigma_22 = sigma_12 = 0 at theta = +-pi
    faces = np.array([[-1.0, 1e-14], [-1.0, -1e-14]])
    s_f, _, _ = aux.williams(faces, mode, E, NU)
    assert np.abs(s_f[:, 1, :]).max() < 1e-6


def test_transverse_shear_field():
    # anti-plane analogue: Q = mu_s grad w (w = 2 K/mu_s sqrt(r/2 pi) sin(theta/2), K = sqrt(pi)), Q_2 on the
    # line ahead of the tip is K3 / sqrt(2 r) with K3 = 1, and the faces carry no shear force (Q_2 = 0)
    h, ks = 0.2, 5.0 / 6.0
    mu_s = ks * E / (2 * (1 + NU)) * h
    x = np.array([[0.5, 0.0], [-0.3, 1e-14], [0.2, 0.4]])
    Q, dw1, gam = aux.transverse_shear(x, E, NU, h, ks)
    assert Q[0, 1] == pytest.approx(1.0 / math.sqrt(2 * 0.5), rel=1e-12)
    assert abs(Q[1, 1]) < 1e-6
    np.testing.assert_allclose(gam * mu_s, Q, rtol=1e-12)
    np.testing.assert_allclose(dw1 * mu_s, Q[:, 0], rtol=1e-12)


def test_kink_angle_and_plate_energy():
    # Erdogan & Sih: pure mode I grows straight; pure mode II at -70.53 deg (2 atan(-1/sqrt(2)))
    assert kink_angle_deg(1.0, 0.0) == 0.0
    assert kink_angle_deg(0.0, 1.0) == pytest.approx(math.degrees(2 * math.atan(-1 / math.sqrt(2))), abs=1e-12)
    assert kink_angle_deg(1.0, 1.0) == pytest.approx(math.degrees(2 * math.atan(-0.5)), abs=1e-12)
    assert kink_angle_deg(1.0, -1.0) == pytest.approx(-kink_angle_deg(1.0, 1.0), abs=1e-12)
    h, ks = 0.5, 5.0 / 6.0
    G = E / (2 * (1 + NU))
    assert plate_energy(2.0, 1.0, 3.0, E=E, nu=NU, h=h, k_s=ks) == pytest.approx(
        12 * math.pi * 5.0 / (E * h**3) + math.pi * 9.0 / (2 * ks * G * h), rel=1e-15)


def _inclined_tension(b_deg, **kw):
    return inclined_tension_crack(spacing=kw.pop("dx", 0.0125), angle_deg=b_deg, E=E, nu=NU,
                                  domains=[(4, 8), (4, 10)], **kw)


@pytest.mark.parametrize("b", [15.0, 30.0, 45.0, 60.0, 75.0])
def test_inclined_crack_in_tension_against_the_closed_form(b):
    # a = 20 spacings, plate 24 a wide (the gallery's default), against the infinite-plate closed form.
    # Measured (2026-12-17, the uniform field along the crack removed, the default): K_I +0.8 ... +2.3 %, K_II +1.8 ...
    # +2.6 % (b = 15 ... 75; as the field is K_I +0.8 ... +2.9 %, K_II +1.6 ... +2.1 %; mode I centred on the field's own
    # tip), the discretization and the finite plate (16 a wide, before the removal: K_I +2.0 ... +3.7 %, K_II +2.9 ...
    # +3.1 %; the band is the 3 %).  Both tips: by the half-turn symmetry of the scene they have the same
    # factors (K_I and K_II equal, not opposite).  The fitted T-stress within 0.03 s of the closed form -s cos 2b
    # (measured within 0.025 s, at 45 degrees; 0.005 s at 75).
    res = run(load_scene_text(_inclined_tension(b)))
    k0 = math.sqrt(math.pi * 0.25)
    KI, KII = k0 * math.cos(math.radians(b)) ** 2, k0 * math.sin(math.radians(b)) * math.cos(math.radians(b))
    h = 0.1
    for tip in res.fracture:
        assert tip["K_I_mean"] == pytest.approx(KI, rel=0.03)
        assert tip["K_II_mean"] == pytest.approx(KII, rel=0.03)
        assert abs(tip["kink_angle_deg"] - kink_angle_deg(KI, KII)) < 2.0
        # the energy identity, domain by domain (J from the EDI, K from the interaction integrals): within 1 %
        # up to 45 degrees (measured 0.995-1.003); at 60 and 75 degrees (mode II dominant) measured 1.1-1.6 %
        # and 0.9-1.1 % low at this a = 20 spacings (as the field is, 1.2-1.6 % and 2.0-2.2 %): mode II's Williams
        # field stays on the nominal tip (the probe's mode-II offset overshoots, docs/fracture.md "The discrete
        # tip"), so those two are held to 2.5 % here; the gap closes as d/a (75 deg before the removal, a = 10 / 20
        # / 40 spacings: 5-6.5 / 2.0-2.2 / 0-0.5 %)
        band = 0.01 if b <= 45.0 else 0.025
        for j, ki, kii in zip(tip["J_membrane"], tip["K_I"], tip["K_II"]):
            assert h * (ki**2 + kii**2) / E == pytest.approx(j, rel=band)
        assert all(k == 0.0 for k in tip["K1"] + tip["K2"] + tip["K3"])
        assert all(T == pytest.approx(-math.cos(2 * math.radians(b)), abs=0.03) for T in tip["T_membrane"])
    a, c = res.fracture
    assert a["K_I_mean"] == pytest.approx(c["K_I_mean"], rel=0.01)
    assert a["K_II_mean"] == pytest.approx(c["K_II_mean"], rel=0.01)


def test_rotating_the_scene_leaves_every_factor_unchanged():
    # the square grid maps onto itself under a quarter turn: the same discrete problem, the same factors
    a = run(load_scene_text(_inclined_tension(30.0, width=1.0, half_crack=0.2, dx=0.025)))
    b = run(load_scene_text(_inclined_tension(30.0, width=1.0, half_crack=0.2, dx=0.025, rotate=True)))
    for ta, tb in zip(a.fracture, b.fracture):
        assert np.allclose(tb["tip"], [-ta["tip"][1], ta["tip"][0]])
        for key in ("K_I", "K_II", "J"):
            np.testing.assert_allclose(tb[key], ta[key], rtol=1e-6, atol=1e-12)
        assert tb["kink_angle_deg"] == pytest.approx(ta["kink_angle_deg"], abs=1e-6)


def test_pure_modes_stay_pure_and_plate_interaction_converges_to_J():
    # the seed's central crack under pressure (pure mode 1, W/2h = 2, h/dx = 20 and 40): K2, K3 vanish; the
    # plate interaction integral (with its equilibrium term) tends to the EDI's J as the spacing falls, at
    # at least first order: measured plate_scale - 1 = 2.7 % / 1.3 % / 0.6 % at dx = 0.025 / 0.0125 / 0.00625
    # (a = 12 / 24 / 48 spacings) on the nominal tip (log-log slope 1.05 over the first two); with the mode-1 tip
    # found (the default) at most 0.65 % / 0.2 % / 0.2 % (slope about 1.7 over the first two; docs/fracture.md)
    dev = []
    for dx in (0.025, 0.0125):
        res = run(load_scene_text(central_crack(spacing=dx, domains=[(4, 6), (4, 8), (4, 10)])))
        for tip in res.fracture:
            assert all(abs(k2) < 0.01 * tip["K1_mean"] and abs(k3) < 0.01 * tip["K1_mean"]
                       for k2, k3 in zip(tip["K2"], tip["K3"]))
            assert tip["kink_angle_deg"] == pytest.approx(0.0, abs=0.1)
            # Eq. (41) holds with the EDI's J (the scaling makes it exact; the scale is checked below)
            for j, k1, k2, k3 in zip(tip["J_plate"], tip["K1"], tip["K2"], tip["K3"]):
                assert plate_energy(k1, k2, k3, E=1e6, nu=0.3, h=0.5, k_s=5 / 6) == pytest.approx(j, rel=1e-9)
        # the completed mode-3 field reads no K3 in the symmetric field either (its integrand is odd in x2)
        for tip in fracture_parameters(res, k3_field="completed"):
            assert max(abs(k) for k in tip["K3"]) < 1e-9 * tip["K1_mean"]
        dev.append(max(abs(c - 1.0) for c in res.fracture[0]["plate_scale"]))
    assert dev[1] < 0.02
    assert math.log(dev[0] / dev[1]) / math.log(2.0) > 0.7      # first order or better (measured 1.7)
    # a straight crack in tension: K_II vanishes
    t = run(load_scene_text(_inclined_tension(0.0, width=1.0, half_crack=0.2, dx=0.025)))
    for tip in t.fracture:
        assert all(abs(k) < 0.01 * tip["K_I_mean"] for k in tip["K_II"])


def test_plate_modes_of_an_inclined_crack_under_bending_keep_their_symmetries():
    # The seed's 4.4 plate (coarse, dx = 0.1) with the crack at 30 degrees: the scene is unchanged by a
    # half-turn, so both tips have the same K1, K2 and K3 (equal, not opposite: each tip's frame turns with
    # it); turning the whole scene by 90 degrees (supports and moments onto left and right) changes no factor
    from pd_implicit.gallery import scene_text

    def scene(rotate):
        c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
        p0, p1 = (-0.5 * c, -0.5 * s), (0.5 * c, 0.5 * s)
        edges = ("bottom", "top")
        if rotate:
            p0, p1 = (-p0[1], p0[0]), (-p1[1], p1[0])
            edges = ("left", "right")
        return load_scene_text(scene_text(
            width=10.0, length=10.0, thickness=1.0, E=200e3, nu=0.3, spacing=0.1, horizon=3.015,
            cracks=[(p0, p1)], supports=[(e, "simply_supported") for e in edges],
            loads=[("edge_moment", e, 1.0) for e in edges], method="auto", rtol=1e-10, domains=[(4, 6), (4, 8)]))

    a, b = run(scene(False)), run(scene(True))
    t0, t1 = a.fracture
    for key in ("K1", "K2", "K3"):
        np.testing.assert_allclose(t0[key], t1[key], rtol=1e-6, atol=1e-12)
    assert abs(t0["K2_mean"]) > 0.05 * t0["K1_mean"] and t0["K1_mean"] > 0
    for ta, tb in zip(a.fracture, b.fracture):
        for key in ("K1", "K2", "K3", "J"):
            np.testing.assert_allclose(tb[key], ta[key], rtol=1e-6, atol=1e-12)
    # the completed mode-3 field (k3_field="completed", centred on each tip's mode-2 tip) keeps both symmetries; it
    # is a different sum on the discrete field (docs/fracture.md, "K3")
    ca, cb = (fracture_parameters(r, k3_field="completed") for r in (a, b))
    np.testing.assert_allclose(ca[0].K3, ca[1].K3, rtol=1e-6, atol=1e-12)
    for ta, tb in zip(ca, cb):
        np.testing.assert_allclose(tb.K3, ta.K3, rtol=1e-6, atol=1e-12)
    assert not np.allclose(ca[0].K3, t0["K3"], rtol=1e-3)


def _manufactured(x):
    """A smooth plate field (not a solution: Mindlin's equations hold with a distributed moment and load) and
    its resultants: phi, phi_a,b, w_,b, M, Q at points x (n, 2)."""
    X, Y = x[:, 0], x[:, 1]
    phi = np.column_stack([0.3 * np.sin(X + 2 * Y) + X**2, 0.2 * np.cos(X - Y) + X * Y])
    dphi = np.empty((len(X), 2, 2))
    dphi[:, 0, 0], dphi[:, 0, 1] = 0.3 * np.cos(X + 2 * Y) + 2 * X, 0.6 * np.cos(X + 2 * Y)
    dphi[:, 1, 0], dphi[:, 1, 1] = -0.2 * np.sin(X - Y) + Y, 0.2 * np.sin(X - Y) + X
    dw = np.column_stack([0.3 * np.exp(0.3 * X) * np.sin(Y), np.exp(0.3 * X) * np.cos(Y)])
    return phi, dphi, dw


def test_plate_integrands_diverge_as_the_equilibrium_terms_say():
    # The identity behind interaction()'s equilibrium terms, checked by central differences on a manufactured
    # smooth actual field (compatible, Hooke's law, any loads) in the tip frame: the bending bracket
    # P_b = M^aux_ab phi_a,1 + M_ab phi^aux_a,1 - M_ab kappa^aux_ab delta_1b has div P = M_ab,b phi^aux_a,1
    # (= Q_a phi^aux_a,1 when M_ab,b = Q_a), and the shear bracket P_b = Q^aux_b w_,1 + Q_b w^aux_,1 -
    # Q_a gamma^aux_a delta_1b has div P = Q_b,b w^aux_,1 - Q^aux_a phi_a,1 (= -p w^aux_,1 - Q^aux_a phi_a,1).
    # Expected values: the derivation in docs/fracture.md; the finite differences are independent of it.
    h, ks = 0.4, 5.0 / 6.0
    D = E * h**3 / (12 * (1 - NU**2))
    mu_s = ks * E / (2 * (1 + NU)) * h

    def resultants(x):
        phi, dphi, dw = _manufactured(x)
        kap = 0.5 * (dphi + np.swapaxes(dphi, 1, 2))
        tr = kap[:, 0, 0] + kap[:, 1, 1]
        M = D * ((1 - NU) * kap + NU * tr[:, None, None] * np.eye(2))
        return phi, dphi, dw, M, mu_s * (dw + phi)

    def P_bending(x, mode):
        _, dphi, _, M, _ = resultants(x)
        Ma, dphi_aux, kap = aux.bending(x, mode, E, NU, h)
        P = np.einsum("nab,na->nb", Ma, dphi[:, :, 0]) + np.einsum("nab,na->nb", M, dphi_aux)
        P[:, 0] -= np.einsum("nab,nab->n", M, kap)
        return P

    def P_shear(x):
        _, _, dw, _, Q = resultants(x)
        Qa, dw_aux, gam = aux.transverse_shear(x, E, NU, h, ks)
        P = Qa * dw[:, :1] + Q * dw_aux[:, None]
        P[:, 0] -= np.einsum("na,na->n", Q, gam)
        return P

    def div(f, x, d=1e-5):
        ex, ey = np.array([d, 0.0]), np.array([0.0, d])
        return (f(x + ex)[:, 0] - f(x - ex)[:, 0] + f(x + ey)[:, 1] - f(x - ey)[:, 1]) / (2 * d)

    rng = np.random.default_rng(11)
    r, th = rng.uniform(0.3, 1.5, 40), rng.uniform(-2.8, 2.8, 40)
    x = np.column_stack([r * np.cos(th), r * np.sin(th)])
    _, dphi, _, M, _ = resultants(x)
    d = 1e-5
    dM = np.zeros((len(r), 2))                      # M_ab,b by central differences of the resultants
    for b, e in enumerate((np.array([d, 0.0]), np.array([0.0, d]))):
        dM += (resultants(x + e)[3][:, :, b] - resultants(x - e)[3][:, :, b]) / (2 * d)
    for mode in (1, 2):
        _, dphi_aux, _ = aux.bending(x, mode, E, NU, h)
        want = np.einsum("na,na->n", dM, dphi_aux)
        np.testing.assert_allclose(div(lambda z: P_bending(z, mode), x), want, rtol=1e-5, atol=1e-6 * np.abs(want).max())
    Qa, dw_aux, _ = aux.transverse_shear(x, E, NU, h, ks)
    divQ = sum((resultants(x + e)[4][:, b] - resultants(x - e)[4][:, b]) / (2 * d)
               for b, e in enumerate((np.array([d, 0.0]), np.array([0.0, d]))))
    want = divQ * dw_aux - np.einsum("na,na->n", Qa, dphi[:, :, 0])
    np.testing.assert_allclose(div(P_shear, x), want, rtol=1e-5, atol=1e-6 * np.abs(want).max())


def _inclined_bending_result(domains):
    from pd_implicit.gallery import inclined_crack_bending

    return run(load_scene_text(inclined_crack_bending(spacing=0.1, angle_deg=30.0, rtol=1e-10, domains=domains)))


def test_plate_factors_do_not_drift_with_the_domain():
    # The seed's 4.4 plate (h/a = 2, coarse dx = 0.1) with the crack at 30 degrees, domains 2-4, 3-6, 4-8
    # spacings (all inside the crack's own length). With the equilibrium terms the integral is the tip's
    # limit whatever the domain (the continuum property; docs/fracture.md), so the fields stay on the nominal tip
    # here (plate_shift="none": the tip finding is a separate step, and on domains this small, a = 5 spacings, its
    # mode-2 offset moves with the domain, 0.20 / 0.35 / 0.49 spacings, K2 spread 7.0 %): measured spreads over the
    # three domains K1 1.4 %, K2 2.6 %, Eq. (41) of the raw factors against the EDI's J 2.0 %. Without the terms
    # the shear integral grows with the domain (raw K3 0.22 / 0.37 / 0.55, Eq. (41) / J 1.11 / 1.25 / 1.43).
    from pd_implicit.core.constants import effective_shear_correction
    from pd_implicit.post import fracture as F

    doms = [(2, 4), (3, 6), (4, 8)]
    res = _inclined_bending_result(doms)
    tip = F.fracture_parameters(res, plate_shift="none")[0]
    raw = {k: np.array(tip[k]) / np.array(tip["plate_scale"]) for k in ("K1", "K2", "K3")}
    ratio = 1.0 / np.array(tip["plate_scale"]) ** 2            # Eq. (41) of the raw factors / J_plate

    def spread(v):
        return (v.max() - v.min()) / abs(v.mean())

    assert spread(raw["K1"]) < 0.04 and spread(raw["K2"]) < 0.04 and spread(ratio) < 0.03
    assert raw["K1"].min() > 0 and raw["K2"].min() > 0
    # the negative control: the same integrals without the terms
    grid, kin, mat, dx = res.grid, res.kinematics, res.scene.material, res.grid.dx
    ks = effective_shear_correction(res.scene)
    x_tip, e1 = np.array(tip["tip"]), np.array(tip["direction"])
    finite = np.all(np.isfinite(kin.grad.reshape(grid.n_real, -1)), axis=1)
    Kinv = F.shape_inverse(grid)[0]
    plain = []
    for (a, b), jp in zip(doms, tip["J_plate"]):
        w = F.domain_weights(grid.points, x_tip, a * dx, b * dx, grid=grid, Kinv=Kinv, mask=finite,
                             q_gradient="nonlocal")
        k = F.interaction(kin, grid.points, dx * dx, x_tip, e1, w, E=mat.E, nu=mat.nu, h=grid.h, k_s=ks,
                          equilibrium_term=False)
        plain.append(plate_energy(k["K1"], k["K2"], k["K3"], E=mat.E, nu=mat.nu, h=grid.h, k_s=ks) / jp)
    assert spread(np.array(plain)) > 0.15


def test_a_tip_on_a_grid_point_gives_finite_factors():
    # a crack along a row of points (y = dx/2 in the seed's central-crack plate) puts both tips on points:
    # the auxiliary fields are singular there, the point is left out, and the factors are finite. The mirror
    # x -> -x of the scene gives both tips the same K1 and opposite K2, K3 (each tip's frame is mirrored);
    # K1 within 3 % of the same crack between two rows (y = 0; measured +1.0 %, the crack half a spacing off)
    from pd_implicit.gallery import scene_text

    def crack_at(y):
        return run(load_scene_text(scene_text(
            width=2.0, length=2.0, thickness=0.5, E=1e6, nu=0.3, spacing=0.025, horizon=3.015,
            cracks=[((-0.3125, y), (0.3125, y))], supports=[("bottom", "simply_supported"), ("top", "simply_supported")],
            loads=[("pressure", None, 1.0)], method="auto", rtol=1e-8, domains=[(4, 6), (4, 8)])))

    on, between = crack_at(0.0125), crack_at(0.0)
    assert np.hypot(*(on.grid.points - np.array(on.fracture[0]["tip"])).T).min() < 1e-9
    a, b = on.fracture
    for key in ("J", "K1", "K2", "K3", "K_I", "K_II"):
        assert np.all(np.isfinite(a[key])) and np.all(np.isfinite(b[key]))
    np.testing.assert_allclose(a["K1"], b["K1"], rtol=1e-8)
    np.testing.assert_allclose(a["K2"], -np.array(b["K2"]), rtol=1e-8, atol=1e-12)
    assert a["K1_mean"] == pytest.approx(between.fracture[0]["K1_mean"], rel=0.03)


def _westergaard_field(x, a, s):
    """Westergaard's closed form (Westergaard 1939; Tada, Paris & Irwin's handbook, p. 5.1), written out again:
    crack |x1| < a on x2 = 0 in an infinite plate under remote s_22 = s, plane stress, s_11 = 0 at infinity
    (the uniform -s along x1 added to the biaxial solution).  Z = s z / sqrt(z^2 - a^2); returns N / h = sigma
    (n, 2, 2) and the displacement gradient du[:, i, j] = u_i,j (n, 2, 2)."""
    z = x[:, 0] + 1j * x[:, 1]
    y = x[:, 1]
    sq = np.sqrt(z - a) * np.sqrt(z + a)          # branch cut on the crack only
    Z, Zp = s * z / sq, -s * a * a / sq**3
    mu, kap = E / (2 * (1 + NU)), (3 - NU) / (1 + NU)
    sig = np.empty((len(z), 2, 2))
    sig[:, 0, 0] = Z.real - y * Zp.imag - s
    sig[:, 1, 1] = Z.real + y * Zp.imag
    sig[:, 0, 1] = sig[:, 1, 0] = -y * Zp.real
    du = np.empty((len(z), 2, 2))                 # 2 mu u = ((kap-1)/2 Re Zb - y Im Z, (kap+1)/2 Im Zb - y Re Z)
    du[:, 0, 0] = ((kap - 1) / 2 * Z.real - y * Zp.imag) / (2 * mu) - s / E
    du[:, 0, 1] = (-(kap - 1) / 2 * Z.imag - Z.imag - y * Zp.real) / (2 * mu)
    du[:, 1, 0] = ((kap + 1) / 2 * Z.imag - y * Zp.real) / (2 * mu)
    du[:, 1, 1] = ((kap + 1) / 2 * Z.real - Z.real + y * Zp.imag) / (2 * mu) + NU * s / E
    return sig, du


def test_shift_probe_field():
    # the r^(1/2) Williams term (Westergaard Z = sqrt(z)): its displacement, written out again from
    # 2 mu u = ((kappa - 1)/2 Re Zb - y Im Z, (kappa + 1)/2 Im Zb - y Re Z) (mode I) and
    # 2 mu u = ((kappa + 1)/2 Im Zb + y Re Z, -(kappa - 1)/2 Re Zb - y Im Z) (mode II), Zb = (2/3) z^(3/2),
    # differentiated by central differences: du_dx1 and the strain match, the faces are traction free and the
    # stress is divergence free (by differences of the module's own stress)
    mu, kap = E / (2 * (1 + NU)), (3 - NU) / (1 + NU)

    def u(x, mode):
        z = x[:, 0] + 1j * x[:, 1]
        Z, Zb, y = np.sqrt(z), 2.0 / 3.0 * z**1.5, x[:, 1]
        if mode == "I":
            return np.column_stack([(kap - 1) / 2 * Zb.real - y * Z.imag, (kap + 1) / 2 * Zb.imag - y * Z.real]) / (2 * mu)
        return np.column_stack([(kap + 1) / 2 * Zb.imag + y * Z.real, -(kap - 1) / 2 * Zb.real - y * Z.imag]) / (2 * mu)

    rng = np.random.default_rng(7)
    r, th = rng.uniform(0.2, 2.0, 200), rng.uniform(-3.0, 3.0, 200)
    x = np.column_stack([r * np.cos(th), r * np.sin(th)])
    d = 1e-6
    ex, ey = np.array([d, 0.0]), np.array([0.0, d])
    for mode in ("I", "II"):
        sig, du1, eps = aux.shift_probe(x, mode, E, NU)
        gx = (u(x + ex, mode) - u(x - ex, mode)) / (2 * d)
        gy = (u(x + ey, mode) - u(x - ey, mode)) / (2 * d)
        np.testing.assert_allclose(du1, gx, rtol=1e-6, atol=1e-9 * np.abs(gx).max())
        np.testing.assert_allclose(eps[:, 0, 0], gx[:, 0], rtol=1e-6, atol=1e-12)
        np.testing.assert_allclose(eps[:, 1, 1], gy[:, 1], rtol=1e-6, atol=1e-12)
        np.testing.assert_allclose(eps[:, 0, 1], 0.5 * (gy[:, 0] + gx[:, 1]), rtol=1e-6, atol=1e-12)
        div = ((aux.shift_probe(x + ex, mode, E, NU)[0][:, :, 0] - aux.shift_probe(x - ex, mode, E, NU)[0][:, :, 0])
               + (aux.shift_probe(x + ey, mode, E, NU)[0][:, :, 1] - aux.shift_probe(x - ey, mode, E, NU)[0][:, :, 1])) / (2 * d)
        assert np.abs(div).max() < 1e-6 * np.abs(sig).max() / d * 1e-3 + 1e-5
        s_f = aux.shift_probe(np.array([[-1.0, 1e-14], [-1.0, -1e-14]]), mode, E, NU)[0]
        assert np.abs(s_f[:, 1, :]).max() < 1e-6


def _westergaard_kinematics(g, a_e, s, h, *, bending: bool):
    """Kinematics whose only field is Westergaard's exact centre-crack field (half-length ``a_e``, stress ``s``) at
    the grid's points: as the membrane field (N = h sigma, u_a,b = du), or, ``bending``, read as a bending field by
    the plane-stress analogue (M = sigma, phi_a,b = du, Q = 0)."""
    from pd_implicit.post.resultants import Kinematics

    sig, du = _westergaard_field(g.points, a_e, s)
    n = g.n_real
    z1, z2 = np.zeros((n, 2)), np.zeros((n, 2, 2))
    grad = np.zeros((n, 5, 2))
    energy = 0.5 * np.einsum("nab,nab->n", sig, du)
    if bending:
        grad[:, 3:] = du
        return Kinematics(grad=grad, phi=z1, dphi=du, dw=z1, du=z2, M=sig, Q=z1, N=z2, W_plate=energy,
                          W_membrane=np.zeros(n))
    grad[:, :2] = du
    return Kinematics(grad=grad, phi=z1, dphi=z2, dw=z1, du=du, M=z2, Q=z1, N=h * sig, W_plate=np.zeros(n),
                      W_membrane=h * energy)


def _grid_and_sums(dx, a):
    """The grid of a centre crack 2a (a small free plate; only its grid is used) and its domain weights."""
    from pd_implicit.core.system import discretize
    from pd_implicit.gallery import tension_crack
    from pd_implicit.post.fracture import domain_weights, shape_inverse

    width = 0.6
    g = discretize(load_scene_text(tension_crack(spacing=dx, crack_ratio=2 * a / width, width=width, length=width,
                                                 E=E, nu=NU)), symmetry=False).grid
    Kinv = shape_inverse(g)[0]
    tip = np.array([a, 0.0])
    return g, tip, [domain_weights(g.points, tip, i * dx, o * dx, grid=g, Kinv=Kinv, q_gradient="nonlocal")
                    for i, o in ((4, 6), (4, 8), (4, 10))]


def test_interaction_finds_the_tip_of_the_field():
    # Westergaard's exact field of a crack whose tips lie 0.37 spacings beyond the grid's crack ends (a_e =
    # a + 0.37 dx; the offset the PD solution shows, docs/fracture.md "The discrete tip"), fed into the same sums
    # with the tip at the grid's crack end: with the Williams fields on that nominal tip the interaction
    # integral reads K_I 1.5-1.6 % below the field's own K = s sqrt(pi a_e) (measured 0.9884 / 0.9851 / 0.9841
    # on 4-6 / 4-8 / 4-10, a = 8 spacings), the same on every domain (the contour integral of the continuum gives
    # 0.9833); centred on the tip the shift probe finds (measured 0.363-0.365 spacings) it is within 0.5 %
    # (1.0043 / 1.0014 / 1.0005, the quadrature of the singular fields on 4-6 spacings).  The EDI's J does
    # not depend on the tip (0.9998-1.0011 of h K^2 / E).
    from pd_implicit.post.fracture import domain_j, interaction

    dx, a, s, h = 0.0125, 0.1, 1.0, 0.1
    g, tip, weights = _grid_and_sums(dx, a)
    a_e = a + 0.37 * dx
    kin = _westergaard_kinematics(g, a_e, s, h, bending=False)
    K = s * math.sqrt(math.pi * a_e)
    e1 = np.array([1.0, 0.0])
    for (r_in, r_out), w in zip(((4, 6), (4, 8), (4, 10)), weights):
        nominal = interaction(kin, g.points, dx * dx, tip, e1, w, E=E, nu=NU, h=h, k_s=5 / 6, tip_shift="none")
        found = interaction(kin, g.points, dx * dx, tip, e1, w, E=E, nu=NU, h=h, k_s=5 / 6)
        assert 0.980 < nominal["K_I"] / K < 0.990
        assert found["K_I"] / K == pytest.approx(1.0, abs=0.005)
        assert found["tip_shift_I"] / dx == pytest.approx(0.37, abs=0.01)
        assert found["tip_shift_II"] == 0.0 and abs(found["K_II"]) < 1e-9 * K
        _, jm = domain_j(kin, g.points, dx * dx, tip, e1, r_in * dx, r_out * dx, weights=w)
        assert h * K**2 / E == pytest.approx(jm, rel=0.003)


@pytest.mark.parametrize("kind, ratio", [("centre", 0.1), ("edge", 0.6)])
def test_membrane_energy_identity_on_the_suite_scenes(kind, ratio):
    # pd-implicit validate's tension-centre 2a/W = 0.1 (a = 8 spacings) and tension-edge a/W = 0.6 (96 spacings) at
    # their spacing 0.0125, the five default domains 4-6 ... 4-10: the energy identity of plane stress
    # J_membrane = h (K_I^2 + K_II^2) / E (closed form; J from the EDI of the same solve) within issue 14's 1 %.
    # Measured with the Williams fields on the field's own tip: 0.9986-1.0048 (centre), 1.0016-1.0066 (edge),
    # tip shifts 0.35-0.37 / 0.38-0.41 spacings; on the nominal tip 0.9675-0.9719 and 1.0093-1.0167 (the two
    # failures of issue 14).
    from pd_implicit.gallery import tension_crack

    res = run(load_scene_text(tension_crack(spacing=0.0125, kind=kind, crack_ratio=ratio)))
    Em, h = res.scene.material.E, res.grid.h
    for tip in res.fracture:
        for j, ki, kii, d in zip(tip["J_membrane"], tip["K_I"], tip["K_II"], tip["tip_shift_I"]):
            assert h * (ki**2 + kii**2) / Em == pytest.approx(j, rel=0.01)
            assert 0.3 < d < 0.45


def test_mode_I_factor_matches_the_models_energy_release_rate():
    # The model's own energy release rate (two solves, both tips one spacing on and back: G = (f.u(a + dx) -
    # f.u(a - dx)) / (8 dx), independent of both integrals) for the suite's 2a/W = 0.1 centre crack: K_G =
    # sqrt(E G / h) is 2.3 % above Tada's handbook value (the discrete crack acts 0.37 spacings longer at each
    # tip: Tada's K of a + 0.366 dx is K_G).  The interaction integral on the field's own tip is within 1 % of
    # K_G (measured 0.993-0.994 on the five domains); on the nominal tip it was 2.2-2.4 % below it (and within
    # 0.1 % of Tada); the EDI's K 0.991-0.994.
    from pd_implicit.gallery import tension_crack
    from pd_implicit.post.fracture import energy_release_rate

    dx = 0.0125
    rs = [run(load_scene_text(tension_crack(spacing=dx, crack_ratio=(8 + m) * dx))) for m in (-1, 0, 1)]
    G = energy_release_rate(rs[0].external_work(), rs[2].external_work(), 2 * dx)
    h = rs[1].grid.h
    K_G = math.sqrt(rs[1].scene.material.E * G / h)
    for tip in rs[1].fracture:
        for k in tip["K_I"]:
            assert k == pytest.approx(K_G, rel=0.01)


def test_interaction_finds_the_plate_tip_of_a_bending_field():
    # The plate analogue of test_interaction_finds_the_tip_of_the_field: Westergaard's closed form (crack tips
    # 0.37 spacings beyond the grid's crack ends) read as a bending field by the plane-stress analogue (M = sigma,
    # phi_a,b = u_a,b with E h^3 / 12 = E, Q = 0, so the equilibrium term vanishes), moment intensity
    # K1 = K / sqrt(pi) = s sqrt(a_e).  The bending sums are the membrane ones under the analogue, so the expected
    # values are the membrane test's (measured, on 4-6 / 4-8 / 4-10): nominal tip 0.9884 / 0.9851 / 0.9841, centred on
    # the tip the bending probe finds (0.363 / 0.364 / 0.365 spacings) 1.0043 / 1.0014 / 1.0005.
    from pd_implicit.post.fracture import interaction

    dx, a, s = 0.0125, 0.1, 1.0
    h = 12.0 ** (1.0 / 3.0)                        # E h^3 / 12 = E
    g, tip, weights = _grid_and_sums(dx, a)
    a_e = a + 0.37 * dx
    kin = _westergaard_kinematics(g, a_e, s, h, bending=True)
    K1 = s * math.sqrt(a_e)
    e1 = np.array([1.0, 0.0])
    for w in weights:
        nominal = interaction(kin, g.points, dx * dx, tip, e1, w, E=E, nu=NU, h=h, k_s=5 / 6, plate_shift=False)
        found = interaction(kin, g.points, dx * dx, tip, e1, w, E=E, nu=NU, h=h, k_s=5 / 6)
        assert 0.980 < nominal["K1"] / K1 < 0.990
        assert nominal["tip_shift_1"] == 0.0
        assert found["K1"] / K1 == pytest.approx(1.0, abs=0.005)
        assert found["tip_shift_1"] / dx == pytest.approx(0.37, abs=0.01)
        assert abs(found["K2"]) < 1e-9 * K1 and found["K2"] == nominal["K2"]


def test_plate_energy_identity_on_table_1s_plate_with_the_tip_found():
    # Table 1's plate (central crack under pressure, 2a/W = 0.3, W/2h = 2) at dx = 0.0125 (a = 24 spacings), domains
    # 4-6 ... 4-10: the seed's Eq. (41) of the RAW plate factors against the EDI's J_plate (1 / plate_scale^2) within
    # 1 % once the mode-1 bending field is centred on the plate field's own tip (measured 0.996-1.001, tip 0.33-0.37
    # spacings ahead); on the nominal tip (plate_shift=False) 0.974-0.978 (docs/fracture.md "The discrete tip").
    from pd_implicit.post.fracture import fracture_parameters

    res = run(load_scene_text(central_crack(spacing=0.0125, domains=[(4, 6), (4, 7), (4, 8), (4, 9), (4, 10)])))
    for tip in res.fracture:
        ratio = 1.0 / np.array(tip["plate_scale"]) ** 2
        assert np.all(np.abs(ratio - 1.0) < 0.01)
        assert all(0.3 < d < 0.4 for d in tip["tip_shift_1"])
    for tip in fracture_parameters(res, plate_shift=False):
        ratio = 1.0 / np.array(tip["plate_scale"]) ** 2
        assert np.all(ratio < 0.98) and np.all(ratio > 0.97)
        assert all(d == 0.0 for d in tip["tip_shift_1"])


@pytest.mark.parametrize("b, own, mode1_only", [(30.0, (0.9967, 1.0018), (0.9851, 0.9912)),
                                                 (60.0, (0.9932, 0.9969), (0.9760, 0.9810))])
def test_plate_energy_identity_with_both_bending_modes_on_their_own_tips(b, own, mode1_only):
    # The suite's 4.4-modes scene (seed section 4.4: h/a = 2, dx = 0.04, a = 12.5 spacings) with the crack at 30 and
    # 60 degrees, the default domains 4-6 ... 4-10, both tips: the seed's Eq. (41) of the RAW plate factors against
    # the EDI's J_plate (1 / plate_scale^2) within issue 14's 1 % when the mode-2 bending field is centred on its own
    # tip as well (the default plate_shift="1+2"); measured min-max `own` (2026-12-17, with the uniform field along the
    # crack removed, the default since then; as the field is: 0.9960-1.0018 / 0.9905-0.9972). With mode 1 alone centred
    # (plate_shift="1", the previous default) the measured `mode1_only` is 1-3 % low: the mode-2 field's offset,
    # 0.4-0.9 spacings, is larger than mode 1's (docs/fracture.md "The discrete tip", the plate's mode 2).
    from pd_implicit.gallery import inclined_crack_bending
    from pd_implicit.post.fracture import fracture_parameters

    res = run(load_scene_text(inclined_crack_bending(spacing=0.04, angle_deg=b)))

    def ratios(tips):
        return np.array([1.0 / c**2 for t in tips for c in t["plate_scale"]])

    r = ratios(res.fracture)
    assert np.all(np.abs(r - 1.0) < 0.01)
    assert r.min() == pytest.approx(own[0], abs=2e-3) and r.max() == pytest.approx(own[1], abs=2e-3)
    assert all(d > 0.2 for t in res.fracture for d in t["tip_shift_2"])
    r1 = ratios(fracture_parameters(res, plate_shift="1"))
    assert r1.max() < 0.992
    assert r1.min() == pytest.approx(mode1_only[0], abs=2e-3) and r1.max() == pytest.approx(mode1_only[1], abs=2e-3)


def test_completed_shear_field_solves_the_mindlin_equations_to_the_next_order():
    # pd_implicit.post.auxiliary.completed_shear_field (docs/fracture.md, "K3: a completed auxiliary field"): every
    # expected value is a property of the Mindlin plate checked here independently of the closed form, by central
    # differences of the field's own w and phi: its derivatives, M = D[(1 - nu) kappa + nu tr kappa I], Q = C gamma,
    # Q_b,b = 0, M_ab,b - Q_a = R with R ~ r^(3/2), moment- and shear-free faces (theta = +-pi: M_22 = M_12 = Q_2 = 0),
    # the parity of mode 3 (w odd in x2), and the anti-plane leading term at the tip (transverse_shear).
    h, ks = 0.3, 5.0 / 6.0
    D = E * h**3 / (12 * (1 - NU**2))
    C = ks * E / (2 * (1 + NU)) * h
    f = lambda x: aux.completed_shear_field(x, E, NU, h, ks)  # noqa: E731
    rng = np.random.default_rng(3)
    r, th = rng.uniform(0.05, 0.6, 30), rng.uniform(-3.0, 3.0, 30)
    x = np.column_stack([r * np.cos(th), r * np.sin(th)])
    F = f(x)
    d = 1e-6
    for b, e in enumerate((np.array([d, 0.0]), np.array([0.0, d]))):
        fp, fm = f(x + e), f(x - e)
        np.testing.assert_allclose((fp["w"] - fm["w"]) / (2 * d), F["dw"][:, b], rtol=1e-6, atol=1e-9 * np.abs(F["dw"]).max())
        np.testing.assert_allclose((fp["phi"] - fm["phi"]) / (2 * d), F["dphi"][:, :, b], rtol=1e-6,
                                   atol=1e-9 * np.abs(F["dphi"]).max())
    kap = 0.5 * (F["dphi"] + np.swapaxes(F["dphi"], 1, 2))
    tr = kap[:, 0, 0] + kap[:, 1, 1]
    np.testing.assert_allclose(F["M"], D * ((1 - NU) * kap + NU * tr[:, None, None] * np.eye(2)), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(F["Q"], C * (F["dw"] + F["phi"]), rtol=1e-12)
    d = 1e-5
    divM, divQ = np.zeros((len(r), 2)), np.zeros(len(r))
    for b, e in enumerate((np.array([d, 0.0]), np.array([0.0, d]))):
        fp, fm = f(x + e), f(x - e)
        divM += (fp["M"][:, :, b] - fm["M"][:, :, b]) / (2 * d)
        divQ += (fp["Q"][:, b] - fm["Q"][:, b]) / (2 * d)
    np.testing.assert_allclose(divM - F["Q"], F["R"], atol=1e-7 * np.abs(F["Q"]).max())   # measured 2e-9
    assert np.abs(divQ).max() < 1e-6 * np.abs(F["Q"]).max() / r.min()
    # R ~ r^(3/2): a quarter of the radius, an eighth of the residual (same angles)
    small = f(x / 4)
    np.testing.assert_allclose(np.linalg.norm(small["R"], axis=1) * 8, np.linalg.norm(F["R"], axis=1), rtol=1e-9)
    # the faces: theta = +pi (x2 = +0) and -pi (x2 = -0) behind the tip
    faces = np.array([[-0.2, 1e-300], [-0.2, -1e-300], [-0.45, 1e-300], [-0.45, -1e-300]])
    Ff = f(faces)
    scale = np.abs(F["M"]).max()
    assert np.abs(Ff["M"][:, 1, :]).max() < 1e-12 * scale and np.abs(Ff["Q"][:, 1]).max() < 1e-12 * np.abs(F["Q"]).max()
    # parity: w(x1, -x2) = -w(x1, x2)
    np.testing.assert_allclose(f(x * [1.0, -1.0])["w"], -F["w"], rtol=1e-12, atol=1e-15)
    # the leading term: at r -> 0 the anti-plane field
    tiny = x * 1e-8
    Q0 = aux.transverse_shear(tiny, E, NU, h, ks)[0]
    np.testing.assert_allclose(f(tiny)["Q"], Q0, rtol=1e-6, atol=1e-6 * np.abs(Q0).max())

