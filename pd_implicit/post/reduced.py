"""The plate the fracture parameters are summed over: the whole grid, or a symmetry-reduced solve seen as the whole
plate near its tips (issue 30).

A :class:`pd_implicit.pipeline.Result` of a mirror- or half-turn-reduced solve holds the solution on the half or
quarter it solved (``solve_grid``, ``solve_u``); its whole grid is built only when asked for.  The fracture
parameters of such a result are summed over :class:`ReducedPlate`: the whole plate's points within reach of the tips
the reduced grid holds (in the whole plate's order, at the whole plate's coordinates), their kinematics those of the
reduced grid mapped by the symmetry (``x' = F x``, ``F = diag(sx, sy)``: vectors ``F v``, tensors ``F T F``, the
DOF components with the mirror's signs), and the nonlocal gradient of the domain's weight q at an image point
``F x`` that of ``q(F .)`` at ``x`` on the reduced grid, mapped by ``F`` (a point's family in the whole plate is the
image of its preimage's: the reduction checked it).  The same sums as on the whole plate, in the same order, up to
the round-off of the mapped values.  The tips outside the kept part are the images of tips inside: their values are
mapped (:func:`mapped_tip`: a mirror keeps J, K1, K_I, the T-stresses and tip shifts and flips K2, K3, K_II, as the
image's tip frame is ``(F e1, -F e2)``; the half-turn keeps all).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..core import symmetry as sym
from ..core.ghosts import HALF_TURN_SIGNS, SYM_SIGNS_X, SYM_SIGNS_Y
from .gradient import nonlocal_gradient_of_positions, shape_inverse
from .resultants import Kinematics

HALF = sym.HALF_TURN

#: the keys of a tip result whose sign a mirror flips (the modes odd about the crack line)
MIRROR_ODD = ("K2", "K3", "K_II")


def is_reduced(result) -> bool:
    """Is ``result`` a reduced solve whose whole grid has not been built (its fracture parameters then come from
    :class:`ReducedPlate`)?"""
    return getattr(result, "_model", None) is not None and result.__dict__.get("_u") is None


def component_signs(element) -> np.ndarray:
    """Signs of (u, v, w, theta_x, theta_y) under the map ``(sx, sy)``."""
    sx, sy = element
    if sx < 0 and sy < 0:
        return HALF_TURN_SIGNS
    if sx < 0:
        return SYM_SIGNS_X
    if sy < 0:
        return SYM_SIGNS_Y
    return np.ones(5)


def map_kinematics(kin: Kinematics, rows: np.ndarray, fx: np.ndarray, fy: np.ndarray, signs: np.ndarray) -> Kinematics:
    """The kinematics of the points ``rows`` mapped by ``F = diag(fx, fy)`` per point (``signs``: (n, 5) the DOF
    components' signs)."""
    F = np.column_stack([fx, fy])
    FF = F[:, :, None] * F[:, None, :]
    return Kinematics(grad=kin.grad[rows] * signs[:, :, None] * F[:, None, :], phi=kin.phi[rows] * F,
                      dphi=kin.dphi[rows] * FF, dw=kin.dw[rows] * F, du=kin.du[rows] * FF, M=kin.M[rows] * FF,
                      Q=kin.Q[rows] * F, N=kin.N[rows] * FF, W_plate=kin.W_plate[rows].copy(),
                      W_membrane=kin.W_membrane[rows].copy())


def q_near(q_weights, points: np.ndarray, tip, r_in: float, r_out: float, shape: str) -> np.ndarray:
    """q (n,) of ``q_weights`` (:func:`pd_implicit.post.fracture.q_weights`, passed in: that module imports this one)
    alone, the same bits, computed only for the points within the square of half side ``r_out`` about ``tip``: every
    other point is beyond r_out, where q is exactly 0 (the whole grid's q that the nonlocal q gradient reads then costs
    a few comparisons a point instead of the full evaluation)."""
    pts = np.asarray(points, dtype=float)
    tip = np.asarray(tip, dtype=float)
    box = np.flatnonzero((np.abs(pts[:, 0] - tip[0]) <= r_out) & (np.abs(pts[:, 1] - tip[1]) <= r_out))
    q = np.zeros(len(pts))
    q[box] = q_weights(pts[box], tip, r_in, r_out, shape)[0]
    return q


class ReducedPlate:
    """The whole plate near ``centres`` (tips, within ``radius``) from a reduced result (module docstring).
    ``kin``: the reduced grid's kinematics (``result.solve_kinematics``), or None: computed at the preimages of
    these points only (:func:`pd_implicit.post.resultants.scene_kinematics` with ``rows``: the same values there)."""

    def __init__(self, result, kin: Kinematics | None, centres, radius: float, q_gradient: str):
        model = result._model
        self.reduced, self.whole = result.solve_grid, model.whole_points
        self.els = sym.elements(self.reduced.symmetry)
        wp = self.whole.points
        near = np.zeros(self.whole.n_real, dtype=bool)
        for c in centres:      # the disc's square first: a few comparisons a point instead of the distance
            box = np.flatnonzero((np.abs(wp[:, 0] - c[0]) <= radius) & (np.abs(wp[:, 1] - c[1]) <= radius))
            near[box[np.hypot(wp[box, 0] - c[0], wp[box, 1] - c[1]) <= radius]] = True
        self.rows = np.flatnonzero(near)                         # whole-plate points, in the whole plate's order
        self.pre, self.el = sym.preimages(self.whole, self.reduced, self.rows)
        e = np.array(self.els, dtype=float)[self.el]
        self.fx, self.fy = e[:, 0], e[:, 1]
        signs = np.array([component_signs(x) for x in self.els])[self.el]
        self.pts = wp[self.rows]
        need, at = np.unique(self.pre, return_inverse=True)      # the reduced grid's points these are images of
        if kin is None:
            from .resultants import scene_kinematics

            kin = scene_kinematics(result.scene, self.reduced, result.solve_u, rows=need)
            self.kin = map_kinematics(kin, at.ravel(), self.fx, self.fy, signs)
        else:
            self.kin = map_kinematics(kin, self.pre, self.fx, self.fy, signs)
        self.finite = np.all(np.isfinite(self.kin.grad.reshape(self.rows.size, -1)), axis=1)
        # the q gradient is taken at (a band of) these preimages only: the inverse shape tensors there
        self.Kinv = shape_inverse(self.reduced, need)[0] if q_gradient == "nonlocal" else None
        self.q_gradient = q_gradient

    def load_per_area(self, scene):
        """:func:`pd_implicit.post.fracture.load_per_area` at these points."""
        if not any(ld.kind in ("patch_pressure", "point_force") for ld in scene.loads):
            return scene.pressure
        from ..core.loads import load_vector

        g = self.whole
        return load_vector(scene, g, "out_of_plane").reshape(g.n_real, 3)[self.rows, 0] / (g.dx * g.dx)

    def weights(self, tip, direction, crack, r_in: float, r_out: float, q_shape: str, q_weights, crack_line_faces):
        """:func:`pd_implicit.post.fracture.tip_weights` on these points (radii in spacings; ``q_weights`` and
        ``crack_line_faces`` are those of :mod:`pd_implicit.post.fracture`, passed in: it imports this module).
        The q field of the element ``F`` on the reduced grid is q about the image tip ``F tip`` (``|F x - tip| =
        |x - F tip|``, the same bits: a sign flip is exact), computed near that tip only (:func:`q_near`)."""
        g = self.reduced
        dx = g.dx
        q, dq = q_weights(self.pts, tip, r_in * dx, r_out * dx, q_shape)
        if self.q_gradient == "nonlocal":
            dq = np.zeros_like(dq)
            r = np.hypot(self.pts[:, 0] - tip[0], self.pts[:, 1] - tip[1])
            reach = g.delta + g.dx
            band = (r >= r_in * dx - reach) & (r <= r_out * dx + reach)
            for n, (sx, sy) in enumerate(self.els):
                sel = np.flatnonzero(band & (self.el == n))
                if sel.size == 0:
                    continue
                q_all = q_near(q_weights, g.x, np.array([sx, sy], dtype=float) * tip, r_in * dx, r_out * dx, q_shape)
                grad = nonlocal_gradient_of_positions(g, q_all, Kinv=self.Kinv, rows=self.pre[sel])
                dq[sel] = np.nan_to_num(grad[self.pre[sel]]) * np.array([sx, sy], dtype=float)
        elif self.q_gradient != "analytic":
            raise ValueError(f"q_gradient must be 'analytic' or 'nonlocal', got {self.q_gradient!r}")
        sel = ((np.abs(dq).sum(axis=1) > 0) | (q > 0)) & self.finite
        idx = np.flatnonzero(sel)
        return idx, q[idx], dq[idx], crack_line_faces(self.pts[idx], tip, direction, crack)


def representatives(tips, planes, scale: float) -> list:
    """For each tip ``(tip, e1, crack)``: ``(r, element)``, the tip ``r`` of the list inside the kept part whose
    image under ``element`` it is (``(n, (1, 1))`` for a tip inside; its own index when no such tip is found)."""
    tol = 1e-9 * scale
    els = sym.elements(planes)

    def inside(p):
        if HALF in planes:
            return p[1] > tol or (abs(p[1]) <= tol and p[0] >= -tol)
        return ("x" not in planes or p[0] >= -tol) and ("y" not in planes or p[1] >= -tol)

    out = []
    for n, (tip, e1, _) in enumerate(tips):
        if inside(tip):
            out.append((n, (1, 1)))
            continue
        found = (n, (1, 1))
        for el in els[1:]:
            F = np.array(el, dtype=float)
            t, d = F * tip, F * e1
            for m, (tip2, e2, _) in enumerate(tips):
                if inside(tip2) and np.hypot(*(tip2 - t)) <= tol and np.hypot(*(e2 - d)) <= 1e-9:
                    found = (m, el)
                    break
            if found[0] != n:
                break
        out.append(found)
    return out



def mapped_tip(res, tip, direction, element):
    """The :class:`pd_implicit.post.fracture.TipResult` of the image tip (``tip``, ``direction``: its own, as the
    whole plate's crack list gives them) of a tip whose result is ``res``, under ``element``."""
    mirror = element[0] * element[1] < 0
    flip = {k: tuple(-v for v in getattr(res, k)) for k in MIRROR_ODD} if mirror else {}
    return replace(res, tip=(float(tip[0]), float(tip[1])), direction=(float(direction[0]), float(direction[1])),
                   **flip)


def reach(domains, dx: float, delta: float, tip_offset: float) -> float:
    """The distance from a tip within which the domains' sums need points (the annulus, the q gradient's band,
    a spacing to spare)."""
    return (max(d[1] for d in domains) + abs(tip_offset) + 2.0) * dx + delta + math.sqrt(2.0) * dx


def held_tips(result, tips, domains, tip_offset: float, q_gradient: str, q_weights, crack_line_faces):
    """What :func:`pd_implicit.post.fracture.fracture_parameters` sums over for a reduced result: ``(reps, held,
    points, kinematics, finite, load per area, weights)``: each tip's representative (:func:`representatives`), the
    tips computed, and the :class:`ReducedPlate` near them with its ``weights(x_tip, e1, crack, r_in, r_out,
    q_shape)``."""
    scene = result.scene
    reps = representatives(tips, result.symmetry, max(scene.plate.width, scene.plate.length))
    held = sorted({r for r, _ in reps})
    radius = reach(domains, scene.discretization.spacing, result.solve_grid.delta, tip_offset)
    # the reduced grid's kinematics where they are already computed (a result whose fields were asked for), else at
    # the points the domains need only (a growth step: the whole quarter's cost 6-15 % of the step, docs/growth.md)
    plate = ReducedPlate(result, result._solve_kinematics, [tips[r][0] for r in held], radius, q_gradient)

    def weights(x_tip, e1, crack, r_in, r_out, q_shape):
        return plate.weights(x_tip, e1, crack, r_in, r_out, q_shape, q_weights, crack_line_faces)
    return reps, held, plate.pts, plate.kin, plate.finite, plate.load_per_area(scene), weights
