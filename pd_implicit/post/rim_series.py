"""The membrane hoop resultant on a circular hole's rim from a traction-free series fitted to the displacements
away from the rim (issue 28, docs/boundaries.md "The rim value from a traction-free series").

Next to a free surface the model's field carries a layer a few spacings wide whose amplitude does not fall with
the spacing (docs/boundaries.md), so a rim value read off the first rows of points does not converge (Kirsch's
concentration +6.9 / +4.0 / +6.7 % at R/dx = 10 / 20 / 40).  Further from the rim the displacements do converge.
Around a circular hole of radius R in a homogeneous plate with no other feature nearby, every plane-stress field
with a traction-free rim and no net force on it is, in Kolosov-Muskhelishvili form (w = (z - c) / R),

    2 mu (u + i v) = R [kappa f(w) - w conj(f'(w)) - conj(g(w))],     kappa = (3 - nu) / (1 + nu),
    f(w) = sum_n a_n w^n,  g(w) = sum_m b_m w^m,  b_m = -(conj(a_-m) + (2 + m) a_(2+m))  (m != 0),

the last relation being the traction-free condition on |w| = 1 (each Fourier term of f + w conj(f') + conj(g)
vanishes there).  :func:`fit` takes the complex a_n, |n| <= :data:`ORDER`, as the unknowns (real and imaginary
parts) and fits the displacements of the plate points in the annulus ``R + 2 delta <= r <= r_out`` by least
squares; on the rim ``sigma_rr = 0`` and the hoop stress is ``sigma_tt = 4 Re f'(e^(i theta))`` (:func:`hoop`).
Kirsch's field is in the family (the fit returns 3 s to round-off on Kirsch's exact displacements,
``tests/post/test_rim_series.py``).

:func:`annulus` decides where it applies: a circle, with no crack, other hole, plate edge or point support within
``r_out + 2 delta + dx`` of its centre, ``r_out = min(3 R, ...)``, so that the room needed is ``R + 2 delta + R / 2``
to the annulus' end and ``2 delta + dx`` beyond (about 2.8 R at R/dx = 10, 1.8 R at R/dx = 40); :func:`rim_series`
also asks for enough points, a small residual and a rim value that the order does not move; otherwise the rim
samples of :mod:`pd_implicit.post.rim` are used, with their note.
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import segment_distance

#: the largest |n| of the series' terms a_n w^n (28 real unknowns); 4 ... 8 give the same rim value to 0.1 %
#: on Kirsch's isolated hole (docs/boundaries.md); :func:`rim_series` checks it against ORDER + 2 every time
ORDER = 6
#: the annulus starts this many horizons from the rim (the model's surface layer is about two horizons deep)
GAP_HORIZONS = 2.0
#: and ends at this many radii from the centre at most
OUTER_RADII = 3.0
#: a fit whose relative residual exceeds this is not used (the field is then not a traction-free elastic field)
MAX_RESIDUAL = 0.02
#: nor one whose largest rim value moves by more than this from order ORDER to ORDER + 2 (measured on Kirsch's 40 R
#: plate: 0.003 % at R/dx = 20; next to a crack 1.2 R from the rim, R/dx = 20: 0.6 %, which the residual, 5e-3,
#: did not show)
ORDER_TOLERANCE = 0.003


def annulus(scene, hole_index: int, delta: float, dx: float):
    """``(r_in, r_out)`` of the fit for hole ``hole_index``, or ``(None, reason)`` where it does not apply."""
    reg = scene.holes[hole_index].region
    if reg.shape != "circle":
        return None, "not a circle"
    cx, cy = float(reg.center[0]), float(reg.center[1])
    R = float(reg.axes[0])
    W, L = scene.plate.width, scene.plate.length
    far = [W / 2 - abs(cx), L / 2 - abs(cy)]
    for c in scene.cracks:
        far.append(float(segment_distance(np.array([cx]), np.array([cy]), c.start, c.end)[0]))
    for j, other in enumerate(scene.holes):
        if j != hole_index:
            far.append(float(other.region.distance_to_outline(np.array([cx]), np.array([cy]))[0]))
    for ps in scene.point_supports:
        far.append(math.hypot(ps[0] - cx, ps[1] - cy))
    r_in = R + GAP_HORIZONS * delta
    r_out = min(OUTER_RADII * R, min(far) - 2.0 * delta - dx)
    if r_out - r_in < 0.5 * R:
        return None, (f"the annulus between {GAP_HORIZONS:g} horizons from the rim and the nearest crack, hole, edge "
                      f"or support is narrower than R / 2")
    return (r_in, r_out), ""


def _g_coefficients(a: dict) -> dict:
    """The ``b_m`` of g for the ``a_n`` of f (``{n: a_n}``): the traction-free relation of the module docstring."""
    ms = {m for n in a for m in (-n, n - 2) if m != 0}
    return {m: -(np.conj(a.get(-m, 0.0)) + (2 + m) * a.get(2 + m, 0.0)) for m in ms}


def _f_coefficients(coef: np.ndarray, order: int) -> dict:
    """``{n: a_n}`` of the real coefficients (Re a_n, Im a_n for n = -order ... order)."""
    return {n: coef[2 * k] + 1j * coef[2 * k + 1] for k, n in enumerate(range(-order, order + 1))}


def _df(a: dict, w):
    return sum(n * c * w ** (n - 1) for n, c in a.items())


def columns(w: np.ndarray, order: int = ORDER, kappa: float = 2.0) -> np.ndarray:
    """(n, 2 (2 order + 1)) complex: ``R^-1 2 mu (u + i v)`` at ``w`` of a unit real / imaginary ``a_n``, each n."""
    cols = []
    for n in range(-order, order + 1):
        for part in (1.0, 1j):
            b = _g_coefficients({n: part})
            g = sum(bm * w**m for m, bm in b.items()) if b else np.zeros_like(w)
            cols.append(kappa * part * w**n - w * np.conj(n * part * w ** (n - 1)) - np.conj(g))
    return np.column_stack(cols)


def fit(points: np.ndarray, uv: np.ndarray, center, R: float, E: float, nu: float, order: int = ORDER):
    """The real coefficients (Re a_n, Im a_n for n = -order ... order) of the least-squares fit of the in-plane
    displacements ``uv`` (n, 2) at ``points`` (n, 2) and its residual relative to the data's deformation (the
    data less their best rigid motion)."""
    mu, kappa = E / (2.0 * (1.0 + nu)), (3.0 - nu) / (1.0 + nu)
    w = ((points[:, 0] - center[0]) + 1j * (points[:, 1] - center[1])) / R
    C = columns(w, order, kappa) * (R / (2.0 * mu))
    A = np.vstack([C.real, C.imag])
    b = np.concatenate([uv[:, 0], uv[:, 1]])
    coef = np.linalg.lstsq(A, b, rcond=None)[0]
    # the residual against the deformation alone: the data less their own rigid motion (a_0: the translations,
    # Im a_1: the rotation), which the series holds exactly and which would otherwise dilute the measure
    rigid = [2 * order, 2 * order + 1, 2 * (order + 1) + 1]
    c_r = np.linalg.lstsq(A[:, rigid], b, rcond=None)[0]
    res = float(np.linalg.norm(A @ coef - b) / max(np.linalg.norm(b - A[:, rigid] @ c_r), 1e-300))
    return coef, res


def hoop(coef: np.ndarray, theta: np.ndarray, order: int = ORDER) -> np.ndarray:
    """``sigma_tt`` on the rim at angles ``theta`` (from the centre, from +x): ``4 Re f'(e^(i theta))``."""
    return 4.0 * np.real(_df(_f_coefficients(coef, order), np.exp(1j * np.asarray(theta, dtype=float))))


def stress(coef: np.ndarray, w: np.ndarray, order: int = ORDER):
    """``(sigma_xx, sigma_yy, sigma_xy)`` of the series at ``w = (z - c) / R`` (Muskhelishvili:
    ``sigma_xx + sigma_yy = 4 Re f'``, ``sigma_yy - sigma_xx + 2 i sigma_xy = 2 (conj(w) f'' + g')``)."""
    a = _f_coefficients(coef, order)
    d2f = sum(n * (n - 1) * c * w ** (n - 2) for n, c in a.items())
    dg = sum(m * c * w ** (m - 1) for m, c in _g_coefficients(a).items())
    p = 4.0 * np.real(_df(a, w))
    q = 2.0 * (np.conj(w) * d2f + dg)
    return 0.5 * (p - q.real), 0.5 * (p + q.real), 0.5 * q.imag


def rim_series(result, hole_index: int):
    """``(coef, info)`` of the membrane fit of hole ``hole_index`` of a solved ``result`` (whole or symmetry-reduced),
    or ``(None, reason)`` where it does not apply; ``info``: the annulus, the number of points, the residual."""
    from ..core import symmetry as sym
    from .reduced import is_reduced

    scene = result.scene
    reduced = is_reduced(result)
    grid = result._model.whole_points if reduced else result.grid
    span, why = annulus(scene, hole_index, grid.delta, grid.dx)
    if span is None:
        return None, why
    reg = scene.holes[hole_index].region
    cx, cy = float(reg.center[0]), float(reg.center[1])
    pts = grid.points
    r = np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)
    rows = np.flatnonzero((r >= span[0]) & (r <= span[1]))
    if rows.size < 10 * (2 * ORDER + 1):
        return None, f"{rows.size} points in the annulus, too few for the series"
    if reduced:
        pre, el = sym.preimages(grid, result.solve_grid, rows)
        F = np.array(sym.elements(result.solve_grid.symmetry), dtype=float)[el]
        uv = result.solve_u[pre][:, :2] * F
    else:
        uv = result.u[rows][:, :2]
    mat = scene.material
    coef, res = fit(pts[rows], uv, (cx, cy), float(reg.axes[0]), mat.E, mat.nu)
    if not (np.all(np.isfinite(coef)) and res <= MAX_RESIDUAL):
        return None, f"the series does not fit the field in the annulus (relative residual {res:.1e})"
    # the order must not matter: a nearby feature (a crack or an edge just outside the annulus) needs more terms
    # than ORDER, which the residual alone does not show
    more, _ = fit(pts[rows], uv, (cx, cy), float(reg.axes[0]), mat.E, mat.nu, order=ORDER + 2)
    th = np.linspace(-math.pi, math.pi, 721)
    peak = np.max(np.abs(hoop(coef, th)))
    change = abs(np.max(np.abs(hoop(more, th, ORDER + 2))) - peak) / max(peak, 1e-300)
    if not change <= ORDER_TOLERANCE:
        return None, (f"the series' rim value moves by {100 * change:.2f} % from order {ORDER} to {ORDER + 2} (a feature "
                      "near the annulus)")
    return coef, {"r_in": span[0], "r_out": span[1], "points": int(rows.size), "residual": res,
                  "order_change": float(change)}
