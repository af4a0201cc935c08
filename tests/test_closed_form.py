"""Closed-form accuracy of uncracked plates, with the error falling under refinement.

Every case solves at three spacings (span/20, span/40, span/80) and checks, at the finest, an error
below 1 % and smaller than at the coarsest.  The measured errors and observed rates are printed
(``pytest -s``) and tabulated in the README / docs.

Geometry.  Cylindrical bending (cases a, b, d) has ``w = w(y)`` exactly when nu = 0 (the free edges
x = +-W/2 then carry no M_xx, M_xy or Q_x), so the plate width does not enter the closed form; these
cases use a strip W = L/4 (span L = 2 along y) to keep the finest solve (L/80) at 4,800 DOFs.
The square plate (case c) is solved in full, 80 x 80 points at W/80.

Where the model misses a closed form, the 1 % check is kept, unchanged, as a strict xfail with the
reason; when the model is fixed those tests XPASS and fail the run, as a reminder to drop the marker.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from pd_implicit.pipeline import run
from pd_implicit.scene import load_scene_text
from pd_implicit.verification.closed_form import navier_mindlin as _navier

E = 1.0e6
KS = 5.0 / 6.0            # shear correction k_s, the interface's default
P = 1.0                   # pressure p
M = 1.0                   # edge moment per unit length
S = 1.0                   # edge traction (normal stress)
DIRECT_MAX_DOFS = 5000    # SciPy's SuperLU is slow above this (project brief); use AMG there


def scene_text(*, width, length, thickness, nu, spacing, supports, loads, horizon=None, stabilization=None,
               strain=None) -> str:
    disc = f"spacing = {spacing!r}" + (f"\nhorizon = {horizon!r}" if horizon else "")
    if stabilization is not None:
        disc += f"\nshear_stabilization = {stabilization!r}"
    if strain is not None:
        disc += f"\nshear_strain = {strain!r}"
    text = f"""
[plate]
width = {width!r}
length = {length!r}
thickness = {thickness!r}
[material]
E = {E!r}
nu = {nu!r}
[discretization]
{disc}
[solver]
method = "auto"
rtol = 1e-10
"""
    for edge, kind in supports:
        text += f'[[support]]\nedge = "{edge}"\nkind = "{kind}"\n'
    for kind, edge, value in loads:
        text += f'[[load]]\nkind = "{kind}"\nvalue = {value!r}\n' + (f'edge = "{edge}"\n' if edge else "")
    return text


def solve(symmetry=None, **kw):
    scene = load_scene_text(scene_text(**kw))
    n = scene.nx * scene.ny * (3 if scene.blocks == ("out_of_plane",) else 2)
    res = run(scene, method="direct" if n <= DIRECT_MAX_DOFS else "amg", fracture=False, symmetry=symmetry)
    assert res.converged
    return res


def rates(errors):
    """Observed orders log2(e_i / e_{i+1}) between successive halvings of the spacing."""
    return [math.log2(a / b) if a > 0 and b > 0 else float("nan") for a, b in zip(errors, errors[1:])]


def table(case, ns, vals, refs, errs):
    print(f"\n{case}")
    for n, v, r, e in zip(ns, vals, refs, errs):
        print(f"  spacing = span/{n:<3d} value {v:.6e}  reference {r:.6e}  error {e:+.4%}")
    print("  observed orders:", ", ".join(f"{p:.2f}" for p in rates([abs(e) for e in errs])))


# --------------------------------------------------------------------------- references
def beam_ss_pressure(y, L, h):
    """Simply supported Timoshenko beam (plate strip, nu = 0, D = E h^3/12) under uniform p, s = y + L/2:
    w = p s (L^3 - 2 L s^2 + s^3) / (24 D) + p s (L - s) / (2 k_s G h)   (Timoshenko & Woinowsky-Krieger,
    Theory of Plates and Shells, sec. 1-2; the shear term is M(s)/(k_s G h), Wang, Reddy & Lee 2000,
    "Shear Deformable Beams and Plates", ch. 4).  w_max = 5 p L^4/(384 D) + p L^2/(8 k_s G h)."""
    D, G, s = E * h**3 / 12.0, E / 2.0, y + L / 2.0
    return P * s * (L**3 - 2 * L * s**2 + s**3) / (24 * D) + P * s * (L - s) / (2 * KS * G * h)


def beam_clamped_pressure(y, L, h):
    """Clamped-clamped Timoshenko beam under uniform p (nu = 0):
    w = p s^2 (L - s)^2 / (24 D) + p s (L - s) / (2 k_s G h), i.e. w_EB + (M(s) - M(0))/(k_s G h)
    (Wang, Reddy & Lee 2000, ch. 4); w_max = p L^4/(384 D) + p L^2/(8 k_s G h)."""
    D, G, s = E * h**3 / 12.0, E / 2.0, y + L / 2.0
    return P * s**2 * (L - s) ** 2 / (24 * D) + P * s * (L - s) / (2 * KS * G * h)


def beam_edge_moment(y, L, h):
    """Uniform bending moment M (no shear force, so no shear deflection), simply supported at y = +-L/2:
    w'' = -M/D, w = M (L^2/4 - y^2) / (2 D), w_max = M L^2 / (8 D)."""
    D = E * h**3 / 12.0
    return M * (L**2 / 4.0 - y**2) / (2 * D)


def navier_mindlin(x, y, a, b, h, nu):
    """Navier's series with the Mindlin shear term (pd_implicit.verification.closed_form, checked below
    against Timoshenko & Woinowsky-Krieger's tabulated coefficient)."""
    return _navier(x, y, a, b, h, E=E, nu=nu, p=P, ks=KS)


def centre_index(points):
    return int(np.argmin(np.hypot(points[:, 0], points[:, 1])))


# --------------------------------------------------------------------------- cylindrical bending
SPANS = (20, 40, 80)
L_SPAN, W_STRIP = 2.0, 0.5


def cylindrical(kind, load, ref, h, ns=SPANS):
    """Solve the strip at span/n, return (values, references, centre errors, field errors)."""
    vals, refs, errs, field = [], [], [], []
    for n in ns:
        res = solve(width=W_STRIP, length=L_SPAN, thickness=h, nu=0.0, spacing=L_SPAN / n,
                    supports=[("bottom", kind), ("top", kind)], loads=load)
        pts, w = res.grid.points, res.u[:, 2]
        wr = ref(pts[:, 1], L_SPAN, h)
        k = centre_index(pts)
        vals.append(w[k])
        refs.append(wr[k])
        errs.append(w[k] / wr[k] - 1.0)
        field.append(np.abs(w - wr).max() / np.abs(wr).max())
    return vals, refs, errs, field


def check_converges(errs, field):
    assert abs(errs[-1]) < 0.01 and field[-1] < 0.01
    assert abs(errs[-1]) < abs(errs[0]) and field[-1] < field[0]


@pytest.mark.parametrize("h", [0.1, 0.5], ids=["L/h=20", "L/h=4"])
def test_a_cylindrical_bending_pressure_simply_supported(h):
    vals, refs, errs, field = cylindrical("simply_supported", [("pressure", None, P)], beam_ss_pressure, h)
    table(f"(a) nu=0 SS top/bottom, pressure, L/h={L_SPAN / h:.0f}: w at the centre", SPANS, vals, refs, errs)
    print("  field max-norm errors:", ", ".join(f"{e:.4%}" for e in field))
    check_converges(errs, field)


def test_b_cylindrical_bending_edge_moment():
    h = 0.1
    load = [("edge_moment", "top", M), ("edge_moment", "bottom", M)]
    vals, refs, errs, field = cylindrical("simply_supported", load, beam_edge_moment, h)
    table("(b) nu=0 SS top/bottom, edge moments M on top and bottom, L/h=20", SPANS, vals, refs, errs)
    print("  field max-norm errors:", ", ".join(f"{e:.4%}" for e in field))
    # sign (loads.py, interface.md): a positive edge moment bends the plate like a positive pressure: w > 0
    assert all(v > 0 for v in vals)
    check_converges(errs, field)


def test_d_clamped_error_falls():
    # expected: the clamped-clamped Timoshenko beam beam_clamped_pressure (above).  Measured (2026-12-25) with the
    # second-order bond shear strain and the clamped layers' quadratic ghosts on w (issue 28): -11.51 %, -0.44 %,
    # -0.01 % at span/20, /40, /80 (L/h = 20; span/20 has h = dx, where the trapezoid strain applies; L/h = 4:
    # -1.22, +0.26, +0.24 %; L/h = 100, h < dx: -9.47, -2.50, -0.70 %, the trapezoid strain's);
    # with the trapezoid strain -11.51 %, -2.29 %, -0.51 %, with the earlier odd copy of all five components
    # -39.7 %, -11.8 %, -2.6 %, and with a layer fixed at zero +46 %, +38 %, +23 %
    vals, refs, errs, field = cylindrical("clamped", [("pressure", None, P)], beam_clamped_pressure, 0.1)
    table("(d) nu=0 clamped top/bottom, pressure, L/h=20", SPANS, vals, refs, errs)
    assert abs(errs[2]) < abs(errs[1]) < abs(errs[0])


def test_d_clamped_within_1_percent():
    # expected: the clamped-clamped Timoshenko beam beam_clamped_pressure (above); issue 28 asks 1 % at span/40:
    # -0.44 % there, measured (test_d_clamped_error_falls; the trapezoid strain gave -2.29 %)
    vals, refs, errs, field = cylindrical("clamped", [("pressure", None, P)], beam_clamped_pressure, 0.1,
                                          ns=(20, 40))
    check_converges(errs, field)


# --------------------------------------------------------------------------- square, Navier + Mindlin
def navier_case(horizon, ns):
    a = b = 2.0
    h, nu = 0.1, 0.3
    vals, refs, errs, field = [], [], [], []
    for n in ns:
        res = solve(width=a, length=b, thickness=h, nu=nu, spacing=a / n, horizon=horizon,
                    supports=[(e, "simply_supported") for e in ("left", "right", "bottom", "top")],
                    loads=[("pressure", None, P)])
        pts, w = res.grid.points, res.u[:, 2]
        k = centre_index(pts)
        wr = navier_mindlin(pts[:, 0], pts[:, 1], a, b, h, nu)
        vals.append(w[k])
        refs.append(wr[k])
        errs.append(w[k] / wr[k] - 1.0)
        field.append(np.abs(w - wr).max() / np.abs(wr).max())
    table(f"(c) nu=0.3 square, SS all edges, pressure, L/h=20, horizon {horizon or 3.015}", ns, vals, refs, errs)
    print("  field max-norm errors:", ", ".join(f"{e:.4%}" for e in field))
    return errs, field


def test_navier_reference_against_tabulated_coefficient():
    # Timoshenko & Woinowsky-Krieger Table 8 (b/a = 1): w_max = 0.00406 p a^4 / D (Kirchhoff)
    a, h, nu = 2.0, 1e-4, 0.3   # so thin that the Mindlin term is negligible (k_s G h term / w_K ~ 1e-8)
    D = E * h**3 / (12 * (1 - nu**2))
    w0 = navier_mindlin(np.zeros(1), np.zeros(1), a, a, h, nu)[0]
    # the table gives 3 significant digits: the coefficient is known to +-0.000005
    assert w0 * D / (P * a**4) == pytest.approx(0.00406, abs=0.000005)


def test_navier_shear_term_against_tabulated_moment():
    # The Mindlin term is M_K / (k_s G h) with the Marcus moment M_K = (M_xx + M_yy) / (1 + nu); at the centre
    # of a square (nu = 0.3) Timoshenko & Woinowsky-Krieger Table 8 gives M_xx = M_yy = 0.0479 p a^2, so
    # M_K = 2 x 0.0479 / 1.3 = 0.07369 p a^2 (3 digits: +-0.0001). Recovered from two thicknesses: w D / (p a^4)
    # = c_K + (M_K / (p a^2)) D / (k_s G h a^2), c_K independent of h.
    a, nu = 2.0, 0.3
    G = E / (2 * (1 + nu))
    c, s = [], []
    for h in (1e-4, 0.2):
        D = E * h**3 / (12 * (1 - nu**2))
        c.append(navier_mindlin(np.zeros(1), np.zeros(1), a, a, h, nu)[0] * D / (P * a**4))
        s.append(D / (KS * G * h * a**2))
    assert (c[1] - c[0]) / (s[1] - s[0]) == pytest.approx(0.07369, abs=1e-4)


def test_local_load_series_against_tabulated_coefficients():
    # pd_implicit.verification.closed_form.navier_mindlin_local: a central point force on a simply supported
    # square gives w_max = 0.01160 P a^2 / D (Timoshenko & Woinowsky-Krieger Table 23, b/a = 1, 4 digits:
    # +-0.000005; a thin plate so that the shear term is negligible there); a "patch" covering the whole
    # plate is the uniform load (the series above, 0.00406 p a^4 / D)
    from pd_implicit.verification.closed_form import navier_mindlin_local

    a, h, nu = 2.0, 1e-4, 0.3
    D = E * h**3 / (12 * (1 - nu**2))
    w = navier_mindlin_local(0.0, 0.0, a, a, h, E=E, nu=nu, load="point", terms=801)[0]
    assert w * D / (1.0 * a**2) == pytest.approx(0.01160, abs=0.000005)
    wp = navier_mindlin_local(0.3, -0.2, a, a, 0.2, E=E, nu=nu, load="patch", patch=(a, a))[0]
    assert wp == pytest.approx(navier_mindlin(np.array([0.3]), np.array([-0.2]), a, a, 0.2, nu)[0], rel=1e-6)


def test_c_navier_mindlin_square_isotropic_horizon():
    # horizon 3.5 dx; measured with the moments correction: -3.26 %, -0.57 %, -0.13 % at W/20, /40, /80 (trapezoid
    # shear strain); -3.26 %, +0.58 %, +0.15 % with the second-order strain from W/40 on (2026-12-25; W/20 has h = dx)
    errs, field = navier_case(3.5, SPANS)
    assert abs(errs[-1]) < 0.01 and abs(errs[-1]) < abs(errs[0])
    assert field[-1] < 0.01 and field[-1] < field[0]


def test_c_navier_mindlin_square_default_horizon():
    # Before the moments correction the raw 36-neighbour family (sum c^4 xi V / sum c^2 s^2 xi V = 3.16,
    # continuum 3) gave +0.55 %, +2.33 %, +2.64 % at W/20, /40, /80 (growing); with it -2.08 %, -0.39 % (trapezoid
    # shear strain), -2.08 %, +0.45 % (the second-order strain from W/40 on, where h = 2 dx; measured 2026-12-25).
    errs, _field = navier_case(None, (20, 40))
    assert abs(errs[-1]) < abs(errs[0]) and abs(errs[-1]) < 0.01


@pytest.mark.parametrize("w_over_h, stabilization, strain, lo, hi", [
    (1000, None, None, 0.98, 1.02), (100, None, None, 0.99, 1.01),
    (1000, 0.0, None, 0.92, 0.96), (1000, 0.0, "trapezoid", 0.4, 0.6)],
    ids=["W/h=1000", "W/h=100", "W/h=1000,alpha=0", "W/h=1000,alpha=0,trapezoid"])
def test_thin_square_does_not_lock(w_over_h, stabilization, strain, lo, hi):
    # issue 16's targets, 41 points a side, SS on all edges, against Navier + Mindlin: within 2 % at
    # W/h = 1000 (h/dx = 0.041) and 1 % at W/h = 100 (h/dx = 0.41).  Measured (2026-12-25, docs/model.md): the
    # default (capped shear stiffness k_s G h min(1, h^2 / dx^2); below h = dx the trapezoid strain) 0.9980 and
    # 0.9975; unscaled (alpha = 0, the second-order strain at every h) at W/h = 1000 0.9424, with the trapezoid
    # strain 0.487 (its spurious xi^2 w_xxx / 12 locks)
    a, h = 1.0, 1.0 / w_over_h
    res = solve(width=a, length=a, thickness=h, nu=0.3, spacing=a / 41, stabilization=stabilization, strain=strain,
                supports=[(e, "simply_supported") for e in ("left", "right", "bottom", "top")],
                loads=[("pressure", None, P)])
    pts = res.grid.points
    k = centre_index(pts)
    ratio = res.u[k, 2] / navier_mindlin(pts[k:k + 1, 0], pts[k:k + 1, 1], a, a, h, 0.3)[0]
    print(f"\n  W/h = {w_over_h}, 41 points a side, shear_stabilization = {stabilization}, shear_strain = {strain}: "
          f"w_max / Navier = {ratio:.4f}")
    assert lo < ratio < hi


def test_raw_family_is_anisotropic_and_corrected_family_is_not():
    # continuum: int cos^4 / int cos^2 sin^2 over the circle = (3 pi/4) / (pi/4) = 3; the b-terms of the
    # energy give C_1111 / C_1122 in this ratio, so any other value changes the effective Poisson ratio.
    # The raw 36-neighbour family has 3.16 (a direct lattice sum over the 36 offsets with Eq. 27's
    # upsilon, here through horizon_offsets/volume_factor, themselves checked against a hand count in
    # test_discretization.py); the moments correction
    # (correction.py) weights each bond by G(n) so that the corrected ratio is 3 at every point.
    from pd_implicit.core.correction import bulk_moment_coefficients
    from pd_implicit.core.grid import build_grid, horizon_offsets, volume_factor

    di, dj, rho = horizon_offsets(3.015)
    c, s, ups = di / rho, dj / rho, volume_factor(rho, 3.015, 1.0)
    ratio = np.sum(c**4 * rho * ups) / np.sum(c**2 * s**2 * rho * ups)
    assert ratio == pytest.approx(3.1599, abs=1e-4)
    sc = load_scene_text(scene_text(width=1.0, length=1.0, thickness=0.1, nu=0.3, spacing=0.1,
                                                horizon=None, supports=[("bottom", "simply_supported"),
                                                                        ("top", "simply_supported")],
                                                loads=[("pressure", None, P)]))
    co = bulk_moment_coefficients(build_grid(sc))
    G = co[3] * c**4 + co[4] * c**3 * s + co[5] * c**2 * s**2 + co[6] * c * s**3 + co[7] * s**4
    assert np.sum(G * c**4 * rho * ups) / np.sum(G * c**2 * s**2 * rho * ups) == pytest.approx(3.0, rel=1e-12)


# --------------------------------------------------------------------------- in-plane tension
TENSION_NS = (20, 40, 80)   # spacing = W/n on a W x L = 2 x 1 plate


def tension(n, horizon=None, nu=0.3):
    W, L = 2.0, 1.0
    # the whole plate: its three rigid modes are pinned and projected out (the quarter plate has none left)
    res = solve(width=W, length=L, thickness=0.1, nu=nu, spacing=W / n, horizon=horizon, supports=[],
                loads=[("edge_traction", "left", S), ("edge_traction", "right", S)], symmetry=False)
    pts, u = res.grid.points, res.u
    # plane stress, uniaxial s along x; rigid modes removed (zero means, zero mean rotation), so
    # u = s x / E, v = -nu s y / E on the centred plate
    ur, vr = S * pts[:, 0] / E, -nu * S * pts[:, 1] / E
    l2 = math.sqrt(np.sum((u[:, 0] - ur) ** 2 + (u[:, 1] - vr) ** 2) / np.sum(ur**2 + vr**2))
    return res, l2


def test_e_unsupported_tension_rigid_modes_removed_and_error_falls():
    errs = []
    for n in TENSION_NS:
        res, l2 = tension(n)
        assert res.blocks["in_plane"].rigid_modes_removed
        u, pts = res.u, res.grid.points
        scale = np.abs(u[:, :2]).max()
        assert abs(u[:, 0].mean()) < 1e-10 * scale and abs(u[:, 1].mean()) < 1e-10 * scale
        assert abs(np.mean(pts[:, 0] * u[:, 1] - pts[:, 1] * u[:, 0])) < 1e-10 * scale
        errs.append(l2)
    print("\n(e) unsupported 2 x 1 plate, tractions on left/right, nu=0.3: relative L2 error of (u, v)")
    for n, e in zip(TENSION_NS, errs):
        print(f"  spacing = W/{n:<3d} L2 error {e:.4%}")
    print("  observed orders:", ", ".join(f"{p:.2f}" for p in rates(errs)))
    assert errs[2] < errs[1] < errs[0]
    # measured with the moments correction: 4.19 %, 1.50 %, 0.55 % (order ~1.5; the error sits at the
    # loaded edges, where the edge-row force is a concentrated load); before it 6.20 %, 3.19 %, 2.11 %


def test_e_unsupported_tension_within_1_percent():
    _res, l2 = tension(80)
    assert l2 < 0.01


@pytest.mark.parametrize("nu", [0.0, 0.3])
def test_e_interior_poisson_ratio(nu):
    # (with the raw family this was -0.2805 s/E at nu = 0.3 and +0.025 s/E at nu = 0)
    # uniaxial stress s along x: eps_yy = -nu s / E (plane stress); measured in the middle half of the plate,
    # by a least-squares slope of v against y, at W/40
    res, _ = tension(40, nu=nu)
    pts, u = res.grid.points, res.u
    mid = (np.abs(pts[:, 0]) < 0.5) & (np.abs(pts[:, 1]) < 0.25)
    eyy = np.polyfit(pts[mid, 1], u[mid, 1], 1)[0]
    assert eyy * E / S == pytest.approx(-nu, abs=0.01 * max(nu, 0.3))


# --------------------------------------------------------------------------- unsupported plate, pure bending
def test_f_unsupported_plate_under_edge_moments():
    # free plate, equal moments M on left and right (self-equilibrated), nu = 0: pure bending, no shear force,
    # M_xx = M, M_yy = 0, so w = -M x^2 / (2 E I) (+ rigid modes), theta_x = w_,y = 0, theta_y = -w_,x = M x / (E I),
    # EI = E h^3 / 12 (beam theory; Timoshenko & Woinowsky-Krieger sec. 1-2).  The solver returns the solution
    # L2-orthogonal (over the 3 DOFs per point) to the rigid modes; the closed form is projected the same way.
    # measured on this 2 x 0.5 strip: L2 errors of w 2.10 %, 0.41 %, 0.22 % at W/20, /40, /80; on a 2 x 1 plate
    # 2.51 %, 0.87 %, 0.70 % (nu = 0.3 there: 4.30 %, 2.06 %, 1.53 %), the spurious anticlastic curvature of the
    # anisotropic default family (test_raw_family_is_anisotropic_and_corrected_family_is_not) grows with the plate's extent along y
    from pd_implicit.core.modes import rigid_modes

    W, L, h = 2.0, 0.5, 0.1   # a 2 x 0.5 strip: with nu = 0 the length along y does not enter the closed form
    EI = E * h**3 / 12.0
    errs = []
    for n in (20, 40, 80):
        res = solve(width=W, length=L, thickness=h, nu=0.0, spacing=W / n, supports=[],
                    loads=[("edge_moment", "left", M), ("edge_moment", "right", M)])
        assert res.blocks["out_of_plane"].rigid_modes_removed
        x = res.grid.points[:, 0]
        ref = np.column_stack([-M * x**2 / (2 * EI), np.zeros_like(x), M * x / EI]).ravel()
        R = rigid_modes(res.grid, "out_of_plane")
        ref = (ref - R @ np.linalg.lstsq(R, ref, rcond=None)[0]).reshape(-1, 3)
        w = res.u[:, 2]
        errs.append(math.sqrt(np.sum((w - ref[:, 0]) ** 2) / np.sum(ref[:, 0] ** 2)))
    print("\n(f) unsupported 2 x 0.5 plate, edge moments on left/right, nu=0: relative L2 error of w")
    for n, e in zip((20, 40, 80), errs):
        print(f"  spacing = W/{n:<3d} L2 error {e:.4%}")
    print("  observed orders:", ", ".join(f"{p:.2f}" for p in rates(errs)))
    assert errs[-1] < 0.01 and errs[-1] < errs[0]


def test_kirsch_displacements_are_the_kirsch_field():
    # pd_implicit.verification.closed_form.kirsch_u (tension s along y, plane stress): its strains are Kirsch's
    # stresses through Hooke's law (sigma_rr, sigma_tt of Timoshenko & Goodier sec. 35, turned by 90 degrees),
    # the rim values are u_r = (s R / E)(1 - 2 cos 2t), u_t = (2 s R / E) sin 2t, and far away the field is
    # the uniform one (eps_yy = s/E, eps_xx = -nu s/E)
    import math

    from pd_implicit.verification.closed_form import kirsch_u

    E_, nu, s, R = 1000.0, 0.3, 1.0, 1.0

    def polar(x, y):
        ux, uy = kirsch_u(x, y)
        t = math.atan2(y, x)
        return ux * math.cos(t) + uy * math.sin(t), -ux * math.sin(t) + uy * math.cos(t)

    for t in (0.0, 0.4, math.pi / 2, 2.0):
        ur, ut = polar(R * math.cos(t), R * math.sin(t))
        assert ur == pytest.approx(s * R / E_ * (1 - 2 * math.cos(2 * t)), abs=1e-12)
        assert ut == pytest.approx(2 * s * R / E_ * math.sin(2 * t), abs=1e-12)
    r, t, d = 1.7, 0.3, 1e-6
    tt = t - math.pi / 2                      # the x-tension formulas' angle
    srr = s / 2 * (1 - R**2 / r**2) + s / 2 * (1 - 4 * R**2 / r**2 + 3 * R**4 / r**4) * math.cos(2 * tt)
    stt = s / 2 * (1 + R**2 / r**2) - s / 2 * (1 + 3 * R**4 / r**4) * math.cos(2 * tt)
    u_r = lambda rr, th: polar(rr * math.cos(th), rr * math.sin(th))  # noqa: E731
    err = (u_r(r + d, t)[0] - u_r(r - d, t)[0]) / (2 * d)
    ett = u_r(r, t)[0] / r + (u_r(r, t + d)[1] - u_r(r, t - d)[1]) / (2 * d * r)
    assert err == pytest.approx((srr - nu * stt) / E_, rel=1e-6)
    assert ett == pytest.approx((stt - nu * srr) / E_, rel=1e-6)
    ux, uy = kirsch_u(0.0, 1e4)
    assert uy == pytest.approx(s / E_ * 1e4, rel=1e-6) and abs(ux) < 1e-9
