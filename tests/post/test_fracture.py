"""J, K1 and K_I by the equivalent domain integral (pd_implicit.post.fracture).

Small grids (dx = 0.05 on the seed's 2 x 2 mm plate, 40 x 40 points) solved directly, so that the whole
file runs in seconds; the numbers quoted as "measured" were taken with the same code and grid.
"""
import math

import numpy as np
import pytest

from pd_implicit.post.fracture import crack_tips, domain_j, fracture_parameters, k_from_j
from pd_implicit.pipeline import run
from pd_implicit.post.resultants import resultant_fields, result_kinematics
from pd_implicit.scene import load_scene_text

DX = 0.05
E, NU, H = 1.0e6, 0.3, 0.5


def plate(a=None, dx=DX, extra="", h=H):
    """Seed section 4.1 plate (W = L = 2, W/2h = 2, SS top/bottom, p0 = 1), crack from -a to a."""
    crack = f"[[crack]]\nstart = [{-a!r}, 0.0]\nend = [{a!r}, 0.0]\n" if a else ""
    return load_scene_text(f"""
[plate]
width = 2.0
length = 2.0
thickness = {h!r}
[material]
E = {E}
nu = {NU}
[discretization]
spacing = {dx}
{crack}
[[support]]
edge = "bottom"
kind = "simply_supported"
[[support]]
edge = "top"
kind = "simply_supported"
[[load]]
kind = "pressure"
value = 1.0
[solver]
method = "direct"
{extra}
""")


# whole plates (no symmetry reduction), so that symmetric answers come from the solve, not from mirroring
@pytest.fixture(scope="module")
def cracked():
    return run(plate(0.4), symmetry=False)


@pytest.fixture(scope="module")
def uncracked():
    return run(plate(None), symmetry=False)


def _potential(result):
    """Pi = -f.u/2 of the whole plate (linear; the pressure load is p dx^2 on every w)."""
    return -0.5 * DX * DX * 1.0 * float(result.u[:, 2].sum())


def _j(result, tip, e1, r_in, r_out, **kw):
    kin = result_kinematics(result)
    kw.setdefault("q_gradient", "nonlocal")
    return domain_j(kin, result.grid.points, DX * DX, np.asarray(tip, float), np.asarray(e1, float),
                    r_in * DX, r_out * DX, pressure=1.0, grid=result.grid, **kw)[0]


def test_uncracked_plate_has_zero_J(cracked, uncracked):
    jc = _j(cracked, (0.4, 0.0), (1.0, 0.0), 4, 8)
    assert jc > 0.0                                  # an opening crack has positive J
    # Expected 0 (closed form: no singularity inside the domain).  On the symmetry axis x = 0 the discrete
    # sum vanishes to round-off, because the uncracked solution is even in x and the annulus is symmetric.
    j0 = _j(uncracked, (0.0, 0.0), (1.0, 0.0), 4, 8)
    assert abs(j0) < 1e-9 * jc
    # Off the axis, where the cracked plate's tip is, the field is not symmetric: what is left is
    # discretization error.  Measured 5.2e-4 of the cracked J; without the pressure domain term
    # (-p w_,1 q) it is 2.7e-2, which is why that term is included (docs/fracture.md).
    j1 = _j(uncracked, (0.4, 0.0), (1.0, 0.0), 4, 8)
    assert abs(j1) < 2e-3 * jc
    j1_seed = _j(uncracked, (0.4, 0.0), (1.0, 0.0), 4, 8, pressure_term=False)
    assert abs(j1_seed) > 1e-2 * jc


def test_symmetric_tips_give_the_same_J(cracked):
    fr = cracked.fracture
    assert len(fr) == 2
    a, b = fr
    # Expected: mirror images of each other (the problem is symmetric about x = 0)
    assert np.allclose(a["tip"], [-b["tip"][0], b["tip"][1]])
    assert np.allclose(a["direction"], [-b["direction"][0], b["direction"][1]])
    assert np.allclose(a["J"], b["J"], rtol=1e-8, atol=0.0)
    assert np.allclose(a["K1"], b["K1"], rtol=1e-8, atol=0.0)


def test_domain_independence_small_case(cracked):
    # Band: 2% (max - min) / mean over seven annuli that fit between the tip and the other tip / the edges
    # (r_out <= 10 dx = 0.5 < min(2a, 1 - a) = 0.6).  Measured with the defaults (smooth q, nonlocal q
    # gradient): 0.9%; with the seed's linear q and exact q gradient the same domains spread 5.6%
    # (docs/fracture.md).
    doms = [(2, 6), (3, 7), (4, 7), (4, 8), (4, 9), (4, 10), (3, 9)]
    J = np.array(fracture_parameters(cracked, domains=doms)[1]["J_plate"])
    assert (J.max() - J.min()) / J.mean() < 0.02


def test_J_equals_energy_release_rate(cracked):
    # Independent computation: G = -dPi/da from two solves, both tips advanced by one spacing,
    # Pi = -f.u/2 (linear), G = -(Pi(a + dx) - Pi(a)) / (2 dx), compared with (J(a) + J(a + dx))/2
    # (midpoint rule).  Measured agreement 0.23% (without the pressure domain term: -3.9%); the band 1%
    # leaves room for the midpoint rule.
    longer = run(plate(0.4 + DX))
    pi = [_potential(r) for r in (cracked, longer)]
    assert pi[0] == pytest.approx(-0.5 * cracked.blocks["out_of_plane"].f @ cracked.blocks["out_of_plane"].result.u,
                                  rel=1e-10)
    G = -(pi[1] - pi[0]) / (2 * DX)
    J = [fracture_parameters(r, domains=[(4, 8)])[1]["J_plate"][0] for r in (cracked, longer)]
    assert G > 0
    assert abs(0.5 * (J[0] + J[1]) - G) / G < 0.01


def test_mode_I_in_plane_crack_tada():
    # Central crack 2a in a strip of width 2b under remote tension s (plane stress).  Closed form:
    # Tada, Paris & Irwin, The Stress Analysis of Cracks Handbook (3rd ed., 2000), p. 5.2 (Feddersen/
    # Tada): K_I = s sqrt(pi a) (1 - 0.025 l^2 + 0.06 l^4) sqrt(sec(pi l / 2)), l = a/b (0.1% accurate).
    # Strip height L = 2W here (finite-height effect on K measured 0.1% between L = 4 and L = 6 at
    # a/b = 0.25, but 1.1% between L = 3 and L = 4 at a/b = 0.4); a/b = 0.4, a = 16 dx.  Measured
    # K_I / K_Tada = 1.014 on domains (4, 8) and (4, 9) (the interaction integral with mode I centred on the
    # field's own tip, 0.36-0.37 spacings ahead; 1.005 on the nominal tip; 1.022 at dx = 0.04, measured before
    # the tip finding: first-order convergence).
    s, a, b = 1.0, 0.4, 1.0
    scene = load_scene_text(f"""
[plate]
width = {2 * b}
length = 4.0
thickness = 0.1
[material]
E = 1.0e3
nu = 0.3
[discretization]
spacing = 0.025
[[crack]]
start = [{-a}, 0.0]
end = [{a}, 0.0]
[[load]]
kind = "edge_traction"
edge = "top"
value = {s}
[[load]]
kind = "edge_traction"
edge = "bottom"
value = {s}
[fracture]
domains = [[4, 8], [4, 9]]
""")
    res = run(scene)
    lam = a / b
    k_ref = s * math.sqrt(math.pi * a) * (1 - 0.025 * lam**2 + 0.06 * lam**4) / math.sqrt(math.cos(math.pi * lam / 2))
    for tip in res.fracture:
        assert all(abs(k / k_ref - 1.0) < 0.03 for k in tip["K_I"])
        # the in-plane problem has no plate part
        assert all(j == 0.0 for j in tip["J_plate"])
        assert tip["J"] == tip["J_membrane"]


def test_fracture_block_matches_interface(cracked):
    tip = cracked.fracture[1]
    for key in ("tip", "direction", "domains", "J", "J_plate", "J_membrane", "K1", "K_I",
                "J_mean", "K1_mean", "K_I_mean"):
        assert key in tip
    assert all(type(v) is float for v in tip["J"] + tip["K1"] + tip["tip"])
    assert tip["domains"] == [list(map(float, d)) for d in cracked.scene.fracture.domains]
    # K1 = sqrt(E h^3 J_plate / (12 pi)) (interface.md)
    for j, k in zip(tip["J_plate"], tip["K1"]):
        assert k == pytest.approx(math.sqrt(E * H**3 * j / (12 * math.pi)), rel=1e-12)
    assert tip["J_mean"] == pytest.approx(np.mean(tip["J"]), rel=1e-12)
    # r_out = 10 dx = 0.5 fits between the tip (0.4, 0) and the edge x = 1 (0.6); 14 dx = 0.7 does not
    tip = fracture_parameters(cracked, domains=[(4, 10), (4, 14)])[1]
    assert tip["domains_valid"] == [True, False]


def test_tips_and_sign_convention():
    # edge crack from outside the plate: one tip, growing toward +x
    tips = crack_tips(np.array([[-1.5, 0.0, -0.2, 0.0]]), 2.0, 2.0)
    assert len(tips) == 1 and np.allclose(tips[0][0], [-0.2, 0.0]) and np.allclose(tips[0][1], [1.0, 0.0])
    # a crack through the whole plate has no tip
    assert crack_tips(np.array([[-1.0, 0.3, 1.0, 0.3]]), 2.0, 2.0) == []
    # a negative J gives a negative K, never NaN
    assert k_from_j(-4.0, 1.0) == -2.0 and k_from_j(0.0, 3.0) == 0.0


def test_resultant_fields_uniform_curvature(uncracked):
    # Expected (closed form, Mindlin plate): w = -x^2/2 k, theta_y = -w_,x = k x gives phi_x = k x,
    # kappa_xx = k, M_xx = D k, M_yy = nu D k, Q = 0; applied to the grid directly (not solved).
    import dataclasses
    k = 1e-3
    g = uncracked.grid
    u = np.zeros((g.n_real, 5))
    u[:, 2] = -0.5 * k * g.points[:, 0] ** 2
    u[:, 4] = k * g.points[:, 0]
    res = dataclasses.replace(uncracked, u=u)
    f = resultant_fields(res)
    D = E * H**3 / (12 * (1 - NU**2))
    inner = (np.abs(g.points[:, 0]) < 0.6) & (np.abs(g.points[:, 1]) < 0.6)
    assert np.allclose(f["M_xx"][inner], D * k, rtol=1e-9)
    assert np.allclose(f["M_yy"][inner], NU * D * k, rtol=1e-9)
    assert np.abs(f["Q_x"][inner]).max() < 1e-6 * D * k
    assert np.allclose(f["W_plate"][inner], 0.5 * D * k * k, rtol=1e-9)


def _tension(crack, edges):
    loads = "".join(f'[[load]]\nkind = "edge_traction"\nedge = "{e}"\nvalue = 1.0\n' for e in edges)
    return load_scene_text(f"""
[plate]
width = 2.0
length = 2.0
thickness = 0.1
[material]
E = 1.0e3
nu = 0.3
[discretization]
spacing = 0.1
[[crack]]
start = {list(crack[0])}
end = {list(crack[1])}
{loads}
[solver]
method = "direct"
[fracture]
domains = [[2, 5], [3, 6]]
""")


def test_tip_frame_rotates_with_the_crack():
    # Expected: the same problem turned by 90 degrees (the square grid maps onto itself) gives the same J
    # at the corresponding tip; an inclined off-centre crack exercises directions other than +-x.
    a = run(_tension(((-0.6, 0.1), (0.4, 0.1)), ("top", "bottom")))
    b = run(_tension(((-0.1, -0.6), (-0.1, 0.4)), ("left", "right")))
    for ta, tb in zip(a.fracture, b.fracture):
        assert np.allclose(tb["tip"], [-ta["tip"][1], ta["tip"][0]])
        assert np.allclose(tb["direction"], [-ta["direction"][1], ta["direction"][0]])
        assert np.allclose(ta["J"], tb["J"], rtol=1e-7)
        assert all(j > 0 for j in ta["J"])
    # the two tips of the off-centre crack differ (J depends on the tip, not only on the crack)
    assert abs(a.fracture[0]["J"][0] - a.fracture[1]["J"][0]) > 1e-3 * a.fracture[0]["J"][0]


@pytest.mark.parametrize("h_over_dx, band", [(1.0, 0.01), (0.5, 0.03)])
def test_thin_plate_J_equals_energy_release_rate(h_over_dx, band):
    # Independent computation as above (G = -dPi/da from two solves, midpoint rule), for plates as thin
    # as the spacing and half of it (W/2h = 40 and 80), 2a/W = 0.4, domain 4-8.  Measured with the bond shear
    # strains (pd_implicit.post.resultants): J/G - 1 = +0.17 % (h/dx = 1) and -0.65 % (h/dx = 0.5).  With the
    # point-wise grad w + phi the shear force carries an O(delta^2 lap phi) error magnified by (delta/h)^2:
    # the same check gave -24 % and -134 % (a negative J), so this test fails on that measure.
    h = h_over_dx * DX
    rs = [run(plate(a, h=h), symmetry=False) for a in (0.4, 0.4 + DX)]
    pi = [_potential(r) for r in rs]
    G = -(pi[1] - pi[0]) / (2 * DX)
    J = [fracture_parameters(r, domains=[(4, 8)])[1]["J_plate"][0] for r in rs]
    assert G > 0
    assert abs(0.5 * (J[0] + J[1]) / G - 1) < band


def test_patch_load_enters_the_pressure_domain_term():
    # issue 15: a patch pressure over part of a tip's domain (the seed's central crack, W/2h = 2, dx = 0.025,
    # the patch x >= 0.25 covering the right tip's domain in part). The EDI's pressure term now reads the load per
    # area at each point (post.fracture.load_per_area). Against the model's own energy release rate (two solves,
    # both tips one spacing on: G_1 + G_2 = (f.u(a + dx) - f.u(a)) / (2 dx)), the sum of the tips' EDI J was
    # measured -0.41 % with it and +9.0 % without it; a patch over the whole plate is the uniform pressure.
    from pd_implicit.gallery import central_crack
    from pd_implicit.pipeline import run
    from pd_implicit.scene import load_scene_text

    def scene(c, region="min = [0.25, -1.0], max = [1.0, 1.0]"):
        t = central_crack(spacing=0.025, thickness=0.5, crack_ratio=c, method="direct", domains=[(4, 10)])
        return load_scene_text(t.replace('kind = "pressure"\nvalue = 1.0\n', 'kind = "patch_pressure"\nvalue = 1.0\n'
                                         f'region = {{ shape = "rectangle", {region} }}\n'))

    rs = [run(scene(c)) for c in (0.3, 0.325)]
    G = (rs[1].external_work() - rs[0].external_work()) / (2 * 0.025)
    J = np.mean([sum(t["J_plate"][0] for t in r.fracture) for r in rs])
    assert abs(J / G - 1) < 0.015
    whole = run(scene(0.3, "min = [-1.0, -1.0], max = [1.0, 1.0]"))
    uniform = run(load_scene_text(central_crack(spacing=0.025, thickness=0.5, crack_ratio=0.3, method="direct",
                                                domains=[(4, 10)])))
    assert whole.fracture[1]["K1"][0] == pytest.approx(uniform.fracture[1]["K1"][0], rel=1e-12)


def test_kinked_cut_puts_the_branch_cut_on_the_crack():
    # a polyline crack (issue 29): along its own segment behind the tip the angle is pi (the straight cut); past the
    # kink it follows the older segment, so a point just above that segment has theta near its angle and one just below
    # it theta near that angle - 2 pi (the auxiliary fields jump across the crack, not across the tip's x1 < 0 axis)
    import math

    from pd_implicit.post import auxiliary as aux
    from pd_implicit.post.fracture import kinked_cut

    cracks = np.array([[0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 1.0 + 0.3 / math.sqrt(2), 0.3 / math.sqrt(2)]])
    tip = np.array([1.0 + 0.3 / math.sqrt(2), 0.3 / math.sqrt(2)])
    e1 = np.array([1.0, 1.0]) / math.sqrt(2)
    r, ang = kinked_cut(cracks, tip, e1, cracks[1], 1.0, 0.01)
    assert r[0] == 0.0 and np.all(np.diff(r) > 0)
    assert np.allclose(ang[r < 0.29], math.pi)                       # the newest segment: straight behind the tip
    # a point on the old segment's line, 0.8 from the tip: x = 1 - d with d from |tip - (x, 0)| = 0.8
    x = 1.0 - (math.sqrt(0.8**2 - tip[1] ** 2) - (tip[0] - 1.0))
    R = np.array([e1, [-e1[1], e1[0]]])
    above, below = (np.array([[x, 1e-3]]) - tip) @ R.T, (np.array([[x, -1e-3]]) - tip) @ R.T
    phi = float(np.interp(0.8, r, ang))                              # 3 pi / 4 + a little: the old crack's angle
    assert 0.5 * math.pi < phi < math.pi
    with aux.crack_cut(r, ang):
        t_above, t_below = aux.polar(above)[1][0], aux.polar(below)[1][0]
    assert t_above == pytest.approx(phi, abs=0.01) and t_below == pytest.approx(phi - 2 * math.pi, abs=0.01)
    assert aux.polar(below)[1][0] == pytest.approx(phi, abs=0.01)    # outside the block: the ordinary cut
    assert kinked_cut(cracks[:1], np.array([1.0, 0.0]), np.array([1.0, 0.0]), cracks[0], 1.0, 0.01) == (None, None)
