"""The hoop resultants on the rim of each hole (the stress concentration), evaluated on the rim itself.

For every plate point within ``RIM_BAND`` spacings of a hole's outline, the weighted quadratic fit of the
displacements over its family (:func:`pd_implicit.post.gradient.quadratic_fit`) gives the displacement gradient
at the point and its rate of change, so the gradient at the rim point ``x_b`` next to it
(:meth:`pd_implicit.geometry.Region.rim_point`) is ``G(x_b) = G_k + H_k (x_b - x_k)``.  On a traction-free rim
the normal and shear resultants vanish, so the hoop resultant follows from the hoop (tangential) strain alone,
which the fit determines from the displacements along the rim and does not need the one-sided normal
derivative:

    membrane:  N_tt = E h eps_tt,        eps_tt   = t . grad(u) . t         (sigma_nn = sigma_nt = 0)
    bending:   M_tt = E h^3 / 12 k_tt,   kappa_tt = t . grad(phi) . t       (M_nn = M_nt = 0),

``t`` the rim's unit tangent, ``phi = (theta_y, -theta_x)`` (:mod:`pd_implicit.post.resultants`).  Each plate
point next to the rim gives one rim sample.  The samples scatter by the staircase of the points along the rim, so
each is replaced by a local quadratic regression in the arc coordinate over the samples within a horizon of it
(unbiased for a value that varies quadratically along the rim, as a moving mean is not: that one would lower
Kirsch's peak by 4 % at R/dx = 10); the reported value of a block is the smoothed sample of largest magnitude
(the first in the whole plate's order of those within 1e-9 of it: a hole's symmetric images tie to round-off, and
a symmetry-reduced run, whose samples are mapped from the solved part, must pick the one the whole plate does)
(with its sign) and its angle, measured at the hole's centre (a polygon's vertex centroid) from +x,
counter-clockwise.  Where the scene has one uniform far-field load of the block (the same ``edge_traction``, or
the same ``edge_moment``, on two opposite whole edges and no other load of that block) the ratio to its nominal
value (``s h``, resp. ``M``) is the stress concentration factor.  Rim samples within a horizon and a spacing of a
crack are left out (the crack tip's field is singular there, and a crack from the rim has its own fracture
parameters); a note says so.  A polygon's corners are singular in the continuum: the value there depends on the
spacing (a note says so).
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import segment_distance
from .gradient import quadratic_fit

#: plate points within this many spacings of a rim give rim samples
RIM_BAND = 1.0
#: the window of the derivative along the rim, in horizons
RIM_WINDOW = 2.0
#: what the rim values are worth (measured 2026-12-24, docs/boundaries.md); every entry carries it
ACCURACY_NOTE = {
    "N_tt": ("N_tt on the rim is NOT converged: the recovery is right (within 1.1 % of Kirsch on the exact field at "
             "R/dx = 10, 0.2 % at 20), but the model's field next to a free surface carries a layer that does not "
             "shrink with the spacing: Kirsch's concentration comes out +6.9 / +4.0 % high at R/dx = 10 / 20 "
             "(docs/boundaries.md)"),
    "M_tt": ("M_tt on the rim is NOT converged: against an independent FE of the bending hole (R/h = 10) +0.3 / +1.2 / "
             "+4.5 % at R/dx = 10 / 20 / 40, the model's free-surface layer (docs/boundaries.md)"),
}
#: the note of a membrane rim value from the traction-free series (pd_implicit.post.rim_series)
SERIES_NOTE = ("N_tt on the rim from a traction-free elastic series fitted to the displacements of the {n} points between "
               "r = {r_in:.4g} and {r_out:.4g} from the centre (the first two horizons, whose field carries the model's "
               "free-surface layer, left out; relative residual {res:.1e}): Kirsch's concentration on a 40 R plate "
               "+1.78 / +1.25 / +0.89 % at R/dx = 10 / 20 / 40; the written fields' N and membrane energy of the points "
               "nearer the rim than r = {r_in:.4g} are the series' too (docs/boundaries.md)")
#: the membrane and bending loads (what makes a block's far field)
_MEMBRANE, _BENDING = "in_plane", "out_of_plane"
_OPPOSITE = {"top": "bottom", "bottom": "top", "left": "right", "right": "left"}


def nominal(scene, block: str) -> float | None:
    """The nominal far-field resultant of ``block`` (``s h`` of an edge traction, ``M`` of an edge moment) when
    the block's only loads are one such load on two opposite whole edges with the same value; else None."""
    kind = "edge_traction" if block == _MEMBRANE else "edge_moment"
    loads = [ld for ld in scene.loads if _block_of(ld.kind) == block]
    if len(loads) != 2 or any(ld.kind != kind or ld.span is not None for ld in loads):
        return None
    a, b = loads
    if _OPPOSITE.get(a.edge) != b.edge or a.value != b.value or a.value == 0.0:
        return None
    return a.value * scene.plate.thickness if block == _MEMBRANE else a.value


def _block_of(kind: str) -> str:
    return _MEMBRANE if kind in ("edge_traction", "edge_shear") else _BENDING


def rim_samples(result, hole_index: int, block: str, series: bool = True):
    """Rim samples of one hole: ``xb, yb, value`` arrays of the hoop resultant (N_tt or M_tt) on the rim and the
    number of samples left out next to cracks: the smoothed values (module docstring), or for N_tt, where it applies
    and ``series``, the traction-free series' values at the same rim points (:mod:`pd_implicit.post.rim_series`)."""
    from .reduced import is_reduced

    scene = result.scene
    grid = result._model.whole_points if is_reduced(result) else result.grid
    region = scene.holes[hole_index].region
    pts = grid.points
    near = np.flatnonzero(region.distance_to_outline(pts[:, 0], pts[:, 1]) < RIM_BAND * grid.dx)
    dropped = 0
    if scene.cracks and near.size:
        reach = grid.delta + grid.dx
        d = np.full(near.size, np.inf)
        for c in scene.cracks:
            d = np.minimum(d, segment_distance(pts[near, 0], pts[near, 1], c.start, c.end))
        dropped = int((d < reach).sum())
        near = near[d >= reach]
    if near.size == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0), dropped
    coef = membrane_series(result, hole_index)[0] if block == _MEMBRANE and series else None
    if coef is not None:      # the traction-free series (docs/boundaries.md): its value at each sample's rim point
        from .rim_series import hoop

        xb, yb, _tx, _ty = region.rim_point(pts[near, 0], pts[near, 1])
        theta = np.arctan2(yb - region.center[1], xb - region.center[0])
        return xb, yb, scene.plate.thickness * hoop(coef, theta), dropped
    if is_reduced(result):
        f0, g, hess, ok = _reduced_fit(result, near, block)
    else:
        u = result.u
        if block == _MEMBRANE:
            fields, signs, signs2 = u[:, [0, 1]], grid.sign[:, [0, 1]], grid.sign2[:, [0, 1]]
        else:   # phi = (theta_y, -theta_x): the signs of the boundary map carry over to phi's components
            fields, signs, signs2 = np.column_stack([u[:, 4], -u[:, 3]]), grid.sign[:, [4, 3]], grid.sign2[:, [4, 3]]
        g, hess, ok = quadratic_fit(grid, fields, near, signs, signs2)
        f0 = fields[near]
    near, f0, g, hess = near[ok], f0[ok], g[ok], hess[ok]
    xb, yb, tx, ty = region.rim_point(pts[near, 0], pts[near, 1])
    dx_, dy_ = xb - pts[near, 0], yb - pts[near, 1]
    # the field on the rim from each point's quadratic fit (error of order dx^3 times the third derivatives),
    # then its derivative along the rim
    fb = (f0 + g[:, :, 0] * dx_[:, None] + g[:, :, 1] * dy_[:, None]
          + 0.5 * hess[:, :, 0] * (dx_ * dx_)[:, None] + hess[:, :, 1] * (dx_ * dy_)[:, None]
          + 0.5 * hess[:, :, 2] * (dy_ * dy_)[:, None])
    dfds = along(xb, yb, tx, ty, fb, RIM_WINDOW * grid.delta)
    strain = tx * dfds[:, 0] + ty * dfds[:, 1]
    mat = scene.material
    h = scene.plate.thickness
    value = mat.E * h * strain if block == _MEMBRANE else mat.E * h**3 / 12.0 * strain
    return xb, yb, value, dropped


def membrane_series(result, hole_index: int):
    """:func:`pd_implicit.post.rim_series.rim_series` of the hole, computed once per displacement array (a new
    ``result.u`` is fitted anew; one changed in place is not, as with ``result.kinematics``)."""
    from .reduced import is_reduced
    from .rim_series import rim_series

    field = result.solve_u if is_reduced(result) else result.u     # the fit's data: a new field is fitted anew
    cache = result.__dict__.setdefault("_rim_series", {})
    if hole_index not in cache or cache[hole_index][0] is not field:
        cache[hole_index] = (field, rim_series(result, hole_index))
    return cache[hole_index][1]


def rim_recovered_fields(result, fields: dict) -> int:
    """The output fields (``fields``: :func:`pd_implicit.post.resultants.resultant_fields` of the whole plate) next to
    every hole whose membrane value comes from the traction-free series: the points between the rim and the series'
    annulus (within two horizons of the rim) get the series' ``N_xx, N_yy, N_xy`` and membrane energy density (and
    ``W``) instead of the model's first rows, which carry its surface layer (docs/boundaries.md 2b); the rest is
    unchanged.  Returns the number of points changed."""
    from .rim_series import stress

    scene = result.scene
    if "in_plane" not in result.blocks or not scene.holes:
        return 0
    pts = result.grid.points
    h, E, nu = scene.plate.thickness, scene.material.E, scene.material.nu
    changed = 0
    for i, hole in enumerate(scene.holes):
        coef, info = membrane_series(result, i)
        if coef is None:
            continue
        reg = hole.region
        cx, cy = reg.center
        R = reg.axes[0]
        r = np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)
        rows = np.flatnonzero((r < info["r_in"]) & np.isfinite(fields["N_xx"]))
        sxx, syy, sxy = stress(coef, ((pts[rows, 0] - cx) + 1j * (pts[rows, 1] - cy)) / R)
        if changed == 0:           # the energy density is the kinematics' own array: copied before it is written
            fields["W_membrane"] = np.array(fields["W_membrane"], dtype=float)
        fields["N_xx"][rows], fields["N_yy"][rows], fields["N_xy"][rows] = h * sxx, h * syy, h * sxy
        # W = h sigma : eps / 2, eps = ((1 + nu) sigma - nu tr(sigma) I) / E
        fields["W_membrane"][rows] = h * ((1.0 + nu) * (sxx * sxx + syy * syy + 2.0 * sxy * sxy)
                                          - nu * (sxx + syy) ** 2) / (2.0 * E)
        changed += rows.size
    if changed:
        fields["W"] = fields["W_plate"] + fields["W_membrane"]
    return changed


def _reduced_fit(result, near, block: str):
    """:func:`pd_implicit.post.gradient.quadratic_fit` at the whole-plate points ``near`` of a symmetry-reduced
    result, from the fits at their preimages on the solved grid mapped by ``F = diag(sx, sy)`` (both fields are
    vectors: ``F f``, ``F G F``, the Hessian's ``xy`` column times ``sx sy`` as well).  Returns ``f0, grad, hess,
    ok`` at ``near``."""
    from ..core import symmetry as sym

    red, whole = result.solve_grid, result._model.whole_points
    pre, el = sym.preimages(whole, red)
    rows, e = pre[near], np.array(sym.elements(red.symmetry), dtype=float)[el[near]]
    u = result.solve_u
    if block == _MEMBRANE:
        fields, signs, signs2 = u[:, [0, 1]], red.sign[:, [0, 1]], red.sign2[:, [0, 1]]
    else:
        fields, signs, signs2 = np.column_stack([u[:, 4], -u[:, 3]]), red.sign[:, [4, 3]], red.sign2[:, [4, 3]]
    uniq, inv = np.unique(rows, return_inverse=True)
    g, hess, ok = quadratic_fit(red, fields, uniq, signs, signs2)
    F = e                                                   # (n, 2): sx, sy per point
    g = g[inv] * F[:, :, None] * F[:, None, :]
    hess = hess[inv] * F[:, :, None] * np.column_stack([np.ones(len(F)), F[:, 0] * F[:, 1], np.ones(len(F))])[:, None, :]
    return fields[rows] * F, g, hess, ok[inv]


def _largest(val) -> int:
    """The sample reported: the first (in the whole plate's order) whose magnitude is within 1e-9 of the largest, so
    that samples that tie to round-off (a hole's symmetric images) give the same one whether the whole plate was
    solved or its symmetric part mapped (``argmax`` would pick between them by round-off)."""
    a = np.abs(val)
    return int(np.flatnonzero(a >= a.max() * (1.0 - 1e-9))[0])


def along(xb, yb, tx, ty, fb, window: float) -> np.ndarray:
    """d fb / ds at each rim sample (n, nf): the slope of a least-squares parabola in the arc coordinate
    ``s = (x_b' - x_b) . t`` through the samples within ``window`` of it (NaN where fewer than four)."""
    out = np.full(fb.shape, np.nan)
    for i in range(fb.shape[0]):
        dxs, dys = xb - xb[i], yb - yb[i]
        sel = np.flatnonzero(dxs * dxs + dys * dys <= window * window)
        if sel.size < 4:
            continue
        s = (dxs[sel] * tx[i] + dys[sel] * ty[i]) / window
        A = np.column_stack([np.ones(sel.size), s, s * s])
        coef, _, rank, _ = np.linalg.lstsq(A, fb[sel], rcond=None)
        if rank == 3:
            out[i] = coef[1] / window
    return out


def rim_values(result) -> list[dict]:
    """One entry per hole (scene order) for SUMMARY.json's ``holes`` (``shared/interface.md``, third round):
    ``center``, per loaded block the largest hoop resultant on the rim with its angle (``N_tt_max``,
    ``N_tt_angle_deg``; ``M_tt_max``, ``M_tt_angle_deg``) and, with a uniform far-field load, its ratio to the
    nominal value (``scf_membrane``, ``scf_bending``); ``rim_samples`` per block and ``notes``."""
    out = []
    for i, hole in enumerate(result.scene.holes):
        reg = hole.region
        entry = {"center": [float(reg.center[0]), float(reg.center[1])], "shape": reg.shape, "notes": []}
        for block, key, scf in ((_MEMBRANE, "N_tt", "scf_membrane"), (_BENDING, "M_tt", "scf_bending")):
            if block not in result.blocks:
                continue
            xb, yb, val, dropped = rim_samples(result, i, block)
            keep = np.isfinite(val)
            xb, yb, val = xb[keep], yb[keep], val[keep]
            entry[f"{key}_rim_samples"] = int(val.size)
            coef, info = membrane_series(result, i) if block == _MEMBRANE else (None, None)
            if coef is not None and val.size:
                from .rim_series import hoop

                # the series is the field on the whole rim: its largest value on a fine circle of angles
                th = np.linspace(-math.pi, math.pi, 2881)[1:]
                xb = reg.center[0] + reg.axes[0] * np.cos(th)
                yb = reg.center[1] + reg.axes[0] * np.sin(th)
                val = result.scene.plate.thickness * hoop(coef, th)
                entry["N_tt_method"] = "traction-free series"
                entry["notes"].append(SERIES_NOTE.format(r_in=info["r_in"], r_out=info["r_out"], n=info["points"],
                                                         res=info["residual"]))
            else:
                if block == _MEMBRANE:
                    entry["N_tt_method"] = "rim samples"
                    if reg.shape == "circle" and info:
                        entry["notes"].append(f"N_tt: no traction-free series ({info}): the rim samples are used")
                entry["notes"].append(ACCURACY_NOTE[key])
            if dropped:
                entry["notes"].append(f"{key}: {dropped} rim samples within a horizon of a crack left out")
            if val.size == 0:
                entry[f"{key}_max"] = None
                entry[f"{key}_angle_deg"] = None
                entry[scf] = None
                entry["notes"].append(f"{key}: no rim sample (the rim lies outside the plate or next to cracks)")
                continue
            k = _largest(val)
            entry[f"{key}_max"] = float(val[k])
            entry[f"{key}_angle_deg"] = float(math.degrees(math.atan2(yb[k] - reg.center[1], xb[k] - reg.center[0])))
            nom = nominal(result.scene, block)
            entry[scf] = float(val[k] / nom) if nom is not None else None
        if not reg.is_ellipse:
            entry["notes"].append("a polygon's corners are singular: the rim value there depends on the spacing")
        out.append(entry)
    return out
