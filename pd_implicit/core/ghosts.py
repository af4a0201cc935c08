"""The boundary map of the fictitious layers (:mod:`pd_implicit.core.grid`'s ``rep``, ``sign``, ``rep2``,
``sign2``): each ghost's mirror image and signs per support kind, and the clamped layers' second entries (the
quadratic through the edge value 0 and two plate points on the ghost's mirror line)."""
from __future__ import annotations

import numpy as np

# Mirror signs (u, v, w, theta_x, theta_y) for a simply supported edge.
# Edge at y = const: w antisymmetric, theta_x = w_,y symmetric, theta_y = -w_,x antisymmetric;
# in plane a roller: v (normal) antisymmetric, u (tangential) symmetric.
_SS_SIGNS_Y = np.array([+1.0, -1.0, -1.0, +1.0, -1.0])
# Edge at x = const: the roles of the rotations (and of u, v) swap.
_SS_SIGNS_X = np.array([-1.0, +1.0, -1.0, -1.0, +1.0])
# Clamped edge (Mindlin): w, theta and (in plane) u, v vanish on the edge, and near it each varies
# linearly with the distance (w ~ gamma_0 d, theta ~ theta' d): all five components antisymmetric.
# (A layer fixed at zero cuts the rotation field off at the edge: measured 23% too flexible at span/80,
# first order; the antisymmetric layer converges at second order.)  These are the signs of a clamped
# ghost's components that do not take the quadratic extrapolation (_CLAMPED_TAYLOR False), and of the corner
# ghosts beyond two clamped edges.
_CLAMPED_SIGNS = np.array([-1.0, -1.0, -1.0, -1.0, -1.0])
# Components whose clamped ghosts take the quadratic through 0 at the edge and two plate points on the mirror
# line (Scabbia, Zaccariotto & Galvanetto 2022's Taylor-expansion ghosts; clamped_weights): w only.  The quadratic
# is exact for w = gamma_0 d + A d^2, where the odd copy errs by -2 A d^2 and the thin plate's shear stiffness locks
# on it.  The rotations keep the odd copy (exact for theta ~ theta' d): with the quadratic on them too the strip's
# error stops falling at +0.3..+0.5 % from span/80 (measured, docs/model.md "clamped"); with w alone it converges.
# In plane (u, v) the odd copy stays: it has no shear stiffness to amplify its error (not measured: the suite
# has no in-plane clamped closed form).
_CLAMPED_TAYLOR = np.array([False, False, True, False, False])
# Symmetry plane at x = const (solution even in x): w even, theta_x even, theta_y odd; u odd, v even.
SYM_SIGNS_X = np.array([-1.0, +1.0, +1.0, +1.0, -1.0])
SYM_SIGNS_Y = np.array([+1.0, -1.0, +1.0, -1.0, +1.0])
# Half-turn about the plate's centre, (x, y) -> (-x, -y): the two mirrors composed (u, v, theta_x, theta_y
# odd, w even).  The fictitious layer beyond y = 0 of a half-turn reduction holds at (x, -y') the image of
# the plate point (-x, y') with these signs.
HALF_TURN_SIGNS = SYM_SIGNS_X * SYM_SIGNS_Y


def _boundary_map(ii, jj, nx: int, ny: int, n_real: int, kinds: dict):
    """``rep``, ``sign``, ``rep2``, ``sign2`` (:mod:`pd_implicit.core.grid`'s docstring): every ghost reflected into the plate about its
    edge; a ghost beyond one clamped edge (and any mirror edges) also takes the clamped quadratic
    (:func:`clamped_weights`) on the components of :data:`_CLAMPED_TAYLOR`, its second entry the image of the cell
    one step farther out; the corner ghosts beyond two clamped edges keep the odd copy."""
    sels = [(edge, sel, axis) for edge, sel, axis in (("left", ii < 0, "x"), ("right", ii >= nx, "x"),
                                                      ("bottom", jj < 0, "y"), ("top", jj >= ny, "y")) if sel.any()]
    rep, sign = _mirror_map(ii, jj, nx, ny, sels, kinds)
    rep[:n_real] = np.arange(n_real)
    sign[:n_real] = 1.0
    rep2, sign2 = -np.ones(ii.size, dtype=np.int64), np.zeros((ii.size, 5))
    clamped = [(edge, sel) for edge, sel, _ in sels if kinds[edge] == "clamped"]
    if not clamped:
        return rep, sign, rep2, sign2
    n_cl = sum(sel.astype(np.int64) for _, sel in clamped)
    t = np.flatnonzero(_CLAMPED_TAYLOR)
    for edge, sel in clamped:
        g = np.flatnonzero(sel & (n_cl == 1))
        step = {"left": (-1, 0), "right": (1, 0), "bottom": (0, -1), "top": (0, 1)}[edge]
        depth = {"left": -ii[g], "right": ii[g] - nx + 1, "bottom": -jj[g], "top": jj[g] - ny + 1}[edge]
        ok = depth < (nx if edge in ("left", "right") else ny)     # the next point inward must be a plate point
        g, depth = g[ok], depth[ok]
        # the second node: the image of the cell one step farther out (the mirror image's next point inward)
        r2, s2 = _mirror_map(ii[g] + step[0], jj[g] + step[1], nx, ny, [(e, s[g], a) for e, s, a in sels], kinds)
        l1, l2 = clamped_weights(depth - 0.5)
        sign[g[:, None], t] = (sign[g] / _CLAMPED_SIGNS * l1[:, None])[:, t]     # the other edges' signs times l1
        sign2[g[:, None], t] = (s2 / _CLAMPED_SIGNS * l2[:, None])[:, t]
        rep2[g] = r2
    return rep, sign, rep2, sign2


def clamped_weights(t):
    """Weights (l1, l2) of the clamped ghost at distance ``t`` (in spacings) beyond the edge: the value at -t of the
    quadratic ``f = a d + b d^2`` (zero on the edge) through the plate points at d = t (the ghost's mirror image)
    and d = t + 1 (the next one inward), ``f(-t) = l1 f(t) + l2 f(t + 1)``: ``l1 = -(2t + 1)``,
    ``l2 = 2 t^2 / (t + 1)`` (t = 1/2: -2, 1/3; 3/2: -4, 9/5; 5/2: -6, 25/7)."""
    t = np.asarray(t, dtype=float)
    return -(2.0 * t + 1.0), 2.0 * t * t / (t + 1.0)


def _mirror_map(ii, jj, nx, ny, sels, kinds):
    """The mirror image (point index ``rj * nx + ri``) and signs of cells (ii, jj), each reflected about the
    edges ``sels`` selects for it (in that order)."""
    sign = np.ones((ii.size, 5))
    ri, rj = ii.copy(), jj.copy()
    for edge, sel, axis in sels:
        sign[sel] *= mirror_signs(kinds[edge], axis)
        if kinds[edge] == "half_turn":     # the cut y = 0: (i, -1 - j') -> (nx - 1 - i, j'), after left/right
            ri[sel] = nx - 1 - ri[sel]
            rj[sel] = -1 - jj[sel]
        elif edge == "left":
            ri[sel] = -1 - ii[sel]
        elif edge == "right":
            ri[sel] = 2 * nx - 1 - ii[sel]
        elif edge == "bottom":
            rj[sel] = -1 - jj[sel]
        else:
            rj[sel] = 2 * ny - 1 - jj[sel]
    return (rj * nx + ri).astype(np.int64), sign


def mirror_signs(kind: str, axis: str) -> np.ndarray:
    """Signs (u, v, w, theta_x, theta_y) of the mirror image across an edge of this kind at x = const
    (``axis="x"``) or y = const."""
    if kind == "clamped":
        return _CLAMPED_SIGNS
    if kind == "simply_supported":
        return _SS_SIGNS_X if axis == "x" else _SS_SIGNS_Y
    if kind == "symmetry":
        return SYM_SIGNS_X if axis == "x" else SYM_SIGNS_Y
    if kind == "half_turn":
        return HALF_TURN_SIGNS
    raise AssertionError(f"an edge of kind {kind!r} has no fictitious layer")  # pragma: no cover
