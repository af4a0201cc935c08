"""Fracture parameters: J by the equivalent domain integral (seed Eq. 38), split into plate and membrane parts.

Tips
    Every crack end strictly inside the plate is a tip, unless it lies on another segment (:func:`joined_ends`: the
    joint of a polyline crack, as crack growth makes them, or a crack run into another); it grows along the unit
    vector from the crack's other end toward it (``e1``; ``e2`` = e1 rotated by +90 degrees).  The tip sits at the
    crack end as given (``tip_offset`` shifts it along e1, in spacings; docs/fracture.md measures the effect).

Domain integral, per tip and annular domain ``[r_in, r_out]`` (in spacings), over plate points i::

    J_plate    = sum_i { [M_ab phi_a,1 + Q_b w_,1 - W_p delta_1b] q_,b  -  p w_,1 q }_i  A_i
    J_membrane = sum_i { [N_ab u_a,1 - W_m delta_1b] q_,b }_i  A_i

``( ),1 = e1 . grad``, ``delta_1b`` -> ``e1_b``; the contraction is frame invariant, so it is evaluated in
global components.  ``q = 1`` for ``r <= r_in``, ``0`` for ``r >= r_out``; between, by default the smooth
``q = 1 - s^2 (3 - 2 s)``, ``s = (r - r_in)/(r_out - r_in)`` (``q_shape="linear"``: the seed's linear q).
``q_,b`` is by default the nonlocal gradient (Eq. 33, intact bonds only) of the q field evaluated at
every point's own position (``q_gradient="analytic"``: the exact gradient of q, zero outside the open
annulus).  The nonlocal one makes the discrete sum of ``q_,b`` over the plate vanish for an interior
domain (the bond terms cancel in pairs), which removes most of the domain dependence.  ``A_i = dx^2``.  The second term of J_plate is
the domain term of a transverse pressure p (``d_b P_b = -p w_,1`` by equilibrium ``Q_b,b = -p``); the
seed's Eq. 38 leaves it out (``pressure_term=False`` reproduces that).  Gradients and resultants come from
:mod:`pd_implicit.post.resultants` (nonlocal gradient, intact bonds only).

Before the sums, each domain's uniform stress and moment along the crack (T-stress and its plate analogue) are fitted
on its points and taken out of the field (:mod:`pd_implicit.post.uniform`; exact in the continuum, it removes the
discrete residue of a large uniform part; the plate's only for ``h >= UNIFORM_PLATE_MIN_H dx``), reported per domain
as ``T_membrane`` and ``T_plate``; ``remove_uniform=False`` integrates the field as it is.

``domains_valid`` (an addition to the interface's keys) flags the domains whose disc of radius r_out stays
inside the plate and holds no other crack end; the others are computed all the same but mean little.

Intensity factors, separated by interaction integrals (:func:`interaction`, auxiliary fields of
:mod:`pd_implicit.post.auxiliary`; docs/fracture.md, "Mixed mode"): ``K_I``, ``K_II`` (membrane, plane stress)
as the integrals give them, so that ``J_membrane = h (K_I^2 + K_II^2) / E`` is a check; mode I's Williams field is
centred on the membrane field's own tip, found from the field by the next Williams term
(:func:`membrane_tip_shift`: the PD crack's tip lies 0.1-0.4 spacings beyond the crack end, and the interaction
integral, unlike J, is off at first order in d / a when centred d behind it, 3 d / (8 a) for a centre crack;
docs/fracture.md "The discrete tip"); ``K1``, ``K2``, ``K3``
(plate bending, twisting, transverse shear) from integrals that carry the divergence of their integrand
(the plate's auxiliary fields are near-tip terms, not Mindlin solutions), so that they do not depend on the
domain, then scaled per domain by ``plate_scale`` so that the seed's Eq. (41)
``J_plate = 12 pi (K1^2 + K2^2) / (E h^3) + pi K3^2 / (2 k_s G h)`` holds with the EDI's J_plate: the
integrals give the mode split, the EDI the magnitude (``plate_scale - 1`` is the integrals' own distance from
Eq. (41): with the bending fields centred on the plate field's own tips, one for each mode (:func:`plate_tip_shift`,
the membrane's tip finding by the analogue), 0.4-0.7 / 0.0-0.2 / 0.0-0.2 % on Table 1's plate (pure mode 1) at
12 / 24 / 48 spacings a crack half-length, 2.7 / 1.3 / 0.6 % on the nominal tip; 0-0.4 % on the seed's 4.4 plate at
30 and 60 degrees and 0.5-0.7 % at 0 degrees, dx = 0.04, with the uniform field along the crack removed; docs/fracture.md).
In pure mode 1 this is ``K1 = sqrt(E h^3 J_plate / (12 pi))``.  Signs come from the integrals (negative: faces
pushed together); never NaN.  :func:`k_from_j` is the pure-mode relation ``sign(J) sqrt(factor |J|)``.
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry import clip_params, segment_distance

from collections.abc import Mapping
from dataclasses import dataclass

from ..core.constants import effective_shear_correction
from .gradient import nonlocal_gradient_of_positions, shape_inverse
from .auxiliary import crack_cut
from .interaction import (DEFAULT_K3_FIELD, DEFAULT_PLATE_TIP_SHIFT, DEFAULT_TIP_SHIFT, K3_FIELDS,  # noqa: F401
                          MAX_TIP_SHIFT, PLATE_SHIFT_MODES,
                          TIP_SHIFT_MODES, _at, _frame, _tip_points, crack_line_faces, interaction, membrane_tip_shift,
                          plate_tip_shift)
from .resultants import Kinematics

__all__ = ["TipResult", "crack_tips", "domain_j", "fracture_parameters", "k_from_j"]


def crack_tips(cracks: np.ndarray, width: float, length: float, holes=()) -> list[tuple[np.ndarray, np.ndarray]]:
    """(tip, direction) for every crack end strictly inside the plate ``[-W/2, W/2] x [-L/2, L/2]`` and not in
    or on the rim of a hole (``holes``: geometry.Region; a crack from a hole has one tip)."""
    return [(tip, e1) for tip, e1, _ in _tips_with_cracks(cracks, width, length, holes)]


def joined_ends(cracks, scale: float) -> np.ndarray:
    """(n_cracks, 2) bool: does each end (start, end) of each segment lie on another segment (to 1e-9 ``scale``)?
    Such an end is a joint, not a tip: the vertex between two segments of a polyline crack (a grown crack,
    :mod:`pd_implicit.growth`) or the place where a crack ran into another one."""
    c = np.asarray(cracks, dtype=float).reshape(-1, 4)
    out = np.zeros((c.shape[0], 2), dtype=bool)
    if c.shape[0] < 2:
        return out
    tol = 1e-9 * scale
    for k in range(c.shape[0]):
        for e in (0, 1):
            p = c[k, 2 * e: 2 * e + 2]
            for m in range(c.shape[0]):
                if m != k and float(segment_distance(np.array([p[0]]), np.array([p[1]]), c[m, :2], c[m, 2:])[0]) <= tol:
                    out[k, e] = True
                    break
    return out


def _tips_with_cracks(cracks, width: float, length: float, holes=()) -> list:
    """:func:`crack_tips` with each tip's own crack (its row of ``cracks``): ``[(tip, direction, crack)]``.  An end
    that lies on another segment (:func:`joined_ends`) is not a tip."""
    tol = 1e-12 * max(width, length)
    out = []
    cr = np.asarray(cracks, dtype=float).reshape(-1, 4)
    joined = joined_ends(cr, max(width, length))
    for k, c in enumerate(cr):
        a, b = c[:2].copy(), c[2:].copy()
        for e, (end, other) in enumerate(((a, b), (b, a))):
            if joined[k, e]:
                continue
            in_hole = any(bool(h.contains(end[0], end[1], closed=True)) for h in holes)
            if abs(end[0]) < width / 2 - tol and abs(end[1]) < length / 2 - tol and not in_hole:
                d = end - other
                out.append((end.copy(), d / np.linalg.norm(d), c))
    return out


def kinked_cut(cracks, tip, direction, crack, r_max: float, dx: float):
    """The crack behind ``tip`` as :func:`pd_implicit.post.auxiliary.crack_cut` takes it: ``(radii, angles)`` of the
    polyline (the tip's own segment ``crack``, then the segments joined end to end behind it) sampled every eighth
    of a spacing up to ``r_max`` from the tip, the angles in the tip frame in (0, 2 pi); ``(None, None)`` when the
    crack is straight within ``r_max`` (the ordinary cut theta = +-pi is then exact)."""
    c = np.asarray(cracks, dtype=float).reshape(-1, 4)
    tip = np.asarray(tip, dtype=float)
    scale = max(float(np.abs(c).max()), 1.0)
    tol = 1e-9 * scale
    own = np.asarray(crack, dtype=float)
    path = [tip, own[2:] if np.hypot(*(own[:2] - tip)) <= tol else own[:2]]
    used = {int(np.argmin(np.abs(c - own).sum(axis=1)))}
    while np.hypot(*(path[-1] - tip)) < r_max and len(path) < 10_000:
        nxt = None
        for k in range(c.shape[0]):
            if k in used:
                continue
            for a, b in ((c[k, :2], c[k, 2:]), (c[k, 2:], c[k, :2])):
                if np.hypot(*(a - path[-1])) <= tol:
                    nxt = (k, b)
                    break
            if nxt:
                break
        if nxt is None:
            break
        used.add(nxt[0])
        path.append(nxt[1])
    if len(path) <= 2:
        return None, None
    R = _frame(direction)
    pts = [path[0]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(int(math.ceil(8 * np.hypot(*(b - a)) / dx)), 1)
        pts.extend(a + (b - a) * t for t in np.linspace(0.0, 1.0, n + 1)[1:])
    x = (np.array(pts) - tip) @ R.T
    r = np.hypot(x[:, 0], x[:, 1])
    ang = np.mod(np.arctan2(x[:, 1], x[:, 0]), 2.0 * math.pi)
    keep = [1]
    for k in range(2, len(r)):                 # the radii must increase (np.interp)
        if r[k] > r[keep[-1]] + 1e-12 * scale:
            keep.append(k)
        if r[k] > r_max:
            break
    rr, aa = r[keep], ang[keep]
    if np.all(np.abs(aa - math.pi) < 1e-9):
        return None, None
    return np.concatenate([[0.0], rr]), np.concatenate([[math.pi], aa])


Q_SHAPES = ("linear", "smooth")
#: the q-function used unless told otherwise (docs/fracture.md)
DEFAULT_Q = "smooth"
#: how q_,b is computed unless told otherwise (docs/fracture.md)
DEFAULT_Q_GRADIENT = "nonlocal"


def q_weights(points: np.ndarray, tip, r_in: float, r_out: float, shape: str = "linear"):
    """q (n,) and its gradient (n, 2) for the annular weight (radii in length units).

    ``"linear"``: q = (r_out - r)/(r_out - r_in) in the annulus (the seed's choice);
    ``"smooth"``: q = 1 - s^2 (3 - 2 s), s = (r - r_in)/(r_out - r_in), whose gradient vanishes on both
    circles (measured alternative, docs/fracture.md).
    """
    if shape not in Q_SHAPES:
        raise ValueError(f"q shape must be one of {Q_SHAPES}, got {shape!r}")
    rel = np.asarray(points, dtype=float) - np.asarray(tip, dtype=float)[None, :]
    r = np.hypot(rel[:, 0], rel[:, 1])
    s = np.clip((r - r_in) / (r_out - r_in), 0.0, 1.0)
    ring = (r > r_in) & (r < r_out)
    dq = np.zeros_like(rel)
    if shape == "linear":
        q = 1.0 - s
        dqdr = -np.ones(int(ring.sum())) / (r_out - r_in)
    else:
        q = 1.0 - s * s * (3.0 - 2.0 * s)
        sr = s[ring]
        dqdr = -6.0 * sr * (1.0 - sr) / (r_out - r_in)
    dq[ring] = rel[ring] / r[ring, None] * dqdr[:, None]
    return q, dq


def q_values(points: np.ndarray, tip, r_in: float, r_out: float, shape: str = "linear") -> np.ndarray:
    """q (n,) of :func:`q_weights` alone, the same bits, computed near ``tip`` only
    (:func:`pd_implicit.post.reduced.q_near`)."""
    from .reduced import q_near

    return q_near(q_weights, points, tip, r_in, r_out, shape)


def domain_weights(points: np.ndarray, tip, r_in: float, r_out: float, *, q_shape: str = DEFAULT_Q,
                   q_gradient: str = "analytic", grid=None, Kinv: np.ndarray | None = None,
                   q_grad: np.ndarray | None = None, q_val: np.ndarray | None = None,
                   mask: np.ndarray | None = None):
    """The points of one domain and their weights: ``(idx, q[idx], q_,b[idx])`` (radii in length units).

    ``q_gradient``: ``"analytic"`` (exact gradient of q) or ``"nonlocal"`` (the nonlocal gradient of the
    q field, Eq. 33, over intact bonds, with q evaluated at every point's own position; needs ``grid``).
    ``q_grad``/``q_val`` override both (used to measure conventions); ``mask`` limits the points that
    enter the sum."""
    q, dq = q_weights(points, tip, r_in, r_out, q_shape)
    if q_gradient == "nonlocal" and q_grad is None:
        if grid is None:
            raise ValueError("q_gradient='nonlocal' needs the grid")
        q_all = q_values(grid.x, tip, r_in, r_out, q_shape)
        # q is constant (1 inside r_in, 0 beyond r_out) over the family of a point more than a horizon from the
        # annulus: its gradient there is exactly zero, computed only nearer (the same values, at a fraction of the
        # cost: 6 whole-plate gradients were 0.22 s of a 320 x 320 growth step's 0.75 s of fracture parameters)
        r = np.hypot(grid.x[: grid.n_real, 0] - tip[0], grid.x[: grid.n_real, 1] - tip[1])
        reach = grid.delta + grid.dx
        rows = np.flatnonzero((r >= r_in - reach) & (r <= r_out + reach))
        dq = np.nan_to_num(nonlocal_gradient_of_positions(grid, q_all, Kinv=Kinv, rows=rows))
    elif q_gradient not in ("analytic", "nonlocal"):
        raise ValueError(f"q_gradient must be 'analytic' or 'nonlocal', got {q_gradient!r}")
    if q_grad is not None:
        dq = q_grad
    if q_val is not None:
        q = q_val
    sel = (np.abs(dq).sum(axis=1) > 0) | (q > 0)
    if mask is not None:
        sel &= mask
    idx = np.flatnonzero(sel)
    return idx, q[idx], dq[idx]


def tip_weights(grid, tip, direction, crack, r_in: float, r_out: float, *, q_shape: str = DEFAULT_Q,
                q_gradient: str = DEFAULT_Q_GRADIENT, Kinv: np.ndarray | None = None, mask: np.ndarray | None = None):
    """:func:`domain_weights` of one tip and domain (radii in spacings) on ``grid``, with the faces of the points on
    the tip's crack line (:func:`crack_line_faces`) as a fourth item: what :func:`domain_j` and :func:`interaction`
    take as ``weights`` (the plate's points, ``mask`` the ones that may enter)."""
    dx, pts = grid.dx, grid.points
    w = domain_weights(pts, tip, r_in * dx, r_out * dx, q_shape=q_shape, q_gradient=q_gradient, grid=grid, Kinv=Kinv,
                       mask=mask)
    return (*w, crack_line_faces(pts[w[0]], tip, direction, crack))


def domain_j(kin: Kinematics, points: np.ndarray, area: float, tip, direction, r_in: float, r_out: float, *,
             pressure: float = 0.0, pressure_term: bool = True, q_grad: np.ndarray | None = None,
             q_val: np.ndarray | None = None, mask: np.ndarray | None = None,
             q_shape: str = DEFAULT_Q, q_gradient: str = "analytic", grid=None,
             Kinv: np.ndarray | None = None, weights=None) -> tuple[float, float]:
    """(J_plate, J_membrane) of one tip and one domain (radii in length units); the domain's points and
    weights are :func:`domain_weights` of the same arguments (or ``weights`` when given)."""
    e1 = np.asarray(direction, dtype=float)
    if weights is None:
        weights = domain_weights(points, tip, r_in, r_out, q_shape=q_shape, q_gradient=q_gradient, grid=grid,
                                 Kinv=Kinv, q_grad=q_grad, q_val=q_val, mask=mask)
    idx, q, dq = weights[:3]
    dphi1 = kin.dphi[idx] @ e1           # phi_a,1   (n, 2)
    dw1 = kin.dw[idx] @ e1               # w_,1      (n,)
    du1 = kin.du[idx] @ e1               # u_a,1     (n, 2)
    Pp = (np.einsum("nab,na->nb", kin.M[idx], dphi1) + kin.Q[idx] * dw1[:, None]
          - kin.W_plate[idx, None] * e1[None, :])
    Pm = np.einsum("nab,na->nb", kin.N[idx], du1) - kin.W_membrane[idx, None] * e1[None, :]
    Jp = float(np.einsum("nb,nb->", Pp, dq)) * area
    if pressure_term and np.any(pressure):
        Jp -= float(np.sum(_at(pressure, idx) * dw1 * q)) * area
    Jm = float(np.einsum("nb,nb->", Pm, dq)) * area
    return Jp, Jm


def load_per_area(result) -> np.ndarray | float:
    """The transverse load per unit area at each plate point, ``f_w / dx^2`` of the whole plate's load vector
    (uniform and patch pressures, point forces as their spread density), or the uniform ``pressure`` when the
    scene has no local transverse load: the EDI's pressure domain term (docs/fracture.md)."""
    scene = result.scene
    if not any(ld.kind in ("patch_pressure", "point_force") for ld in scene.loads):
        return scene.pressure
    from ..core.loads import load_vector

    g = result.grid
    return load_vector(scene, g, "out_of_plane").reshape(g.n_real, 3)[:, 0] / (g.dx * g.dx)


def k_from_j(J: float, factor: float) -> float:
    """sign(J) sqrt(factor |J|)."""
    return math.copysign(math.sqrt(factor * abs(J)), J) if J != 0.0 else 0.0


@dataclass(frozen=True)
class TipResult(Mapping):
    """The fracture parameters of one crack tip, per domain; read as a mapping of its SUMMARY.json keys
    (``tip["K1_mean"]``), written by :meth:`to_json`.

    ``J_plate``, ``J_membrane`` come from the EDI; ``K_I``, ``K_II`` from the membrane interaction integrals
    (each mode's Williams field centred on the membrane field's own tip for it, ``tip_shift_I``, ``tip_shift_II``
    spacings ahead of ``tip``);
    ``K1``, ``K2``, ``K3`` from the plate interaction integrals scaled to the EDI's ``J_plate``
    (``plate_scale`` per domain, module docstring; the mode-1 and mode-2 bending fields centred on their own tips,
    ``tip_shift_1``, ``tip_shift_2`` spacings ahead of ``tip``); ``kink_angle_deg`` by the maximum hoop stress from the
    means of the dominant part (membrane when ``|J_membrane| >= |J_plate|``, else plate)."""

    tip: tuple[float, float]
    direction: tuple[float, float]
    domains: tuple[tuple[float, float], ...]
    J_plate: tuple[float, ...]
    J_membrane: tuple[float, ...]
    K1: tuple[float, ...]
    K_I: tuple[float, ...]
    domains_valid: tuple[bool, ...]
    K2: tuple[float, ...] = ()
    K3: tuple[float, ...] = ()
    K_II: tuple[float, ...] = ()
    plate_scale: tuple[float, ...] = ()
    tip_shift_I: tuple[float, ...] = ()
    tip_shift_II: tuple[float, ...] = ()
    tip_shift_1: tuple[float, ...] = ()
    tip_shift_2: tuple[float, ...] = ()
    T_plate: tuple[float, ...] = ()
    T_membrane: tuple[float, ...] = ()

    @property
    def J(self) -> tuple[float, ...]:
        return tuple(a + b for a, b in zip(self.J_plate, self.J_membrane))

    @property
    def kink_angle_deg(self) -> float:
        membrane = abs(float(np.mean(self.J_membrane))) >= abs(float(np.mean(self.J_plate)))
        k1, k2 = (self.K_I, self.K_II) if membrane else (self.K1, self.K2)
        return kink_angle_deg(float(np.mean(k1)), float(np.mean(k2)) if k2 else 0.0)

    def to_json(self) -> dict:
        """The tip's entry of SUMMARY.json's ``fracture`` list (plain floats and lists)."""
        J = self.J
        out = {
            "tip": list(self.tip), "direction": list(self.direction),
            "domains": [list(d) for d in self.domains],
            "J": list(J), "J_plate": list(self.J_plate), "J_membrane": list(self.J_membrane),
            "K1": list(self.K1), "K2": list(self.K2), "K3": list(self.K3),
            "K_I": list(self.K_I), "K_II": list(self.K_II),
            "J_mean": float(np.mean(J)),
        }
        for key in ("K1", "K2", "K3", "K_I", "K_II"):
            vals = getattr(self, key)
            out[f"{key}_mean"] = float(np.mean(vals)) if vals else 0.0
        out["kink_angle_deg"] = self.kink_angle_deg
        out["plate_scale"] = list(self.plate_scale)
        out["tip_shift_I"] = list(self.tip_shift_I)
        out["tip_shift_II"] = list(self.tip_shift_II)
        out["tip_shift_1"] = list(self.tip_shift_1)
        out["tip_shift_2"] = list(self.tip_shift_2)
        out["T_plate"] = list(self.T_plate)
        out["T_membrane"] = list(self.T_membrane)
        out["domains_valid"] = list(self.domains_valid)
        return out

    def __getitem__(self, key):
        return self.to_json()[key]

    def __iter__(self):
        return iter(self.to_json())

    def __len__(self) -> int:
        return len(self.to_json())


def kink_angle_deg(k_open: float, k_shear: float) -> float:
    """Direction of growth by the maximum hoop stress (Erdogan & Sih 1963), in degrees from the crack's
    direction, counter-clockwise positive: ``theta = 2 atan((K_1 - sqrt(K_1^2 + 8 K_2^2)) / (4 K_2))``
    (0 in pure mode 1; -70.5 degrees in pure positive mode 2)."""
    if k_shear == 0.0:
        return 0.0
    return math.degrees(2.0 * math.atan((k_open - math.sqrt(k_open**2 + 8.0 * k_shear**2)) / (4.0 * k_shear)))


def plate_energy(K1: float, K2: float, K3: float, *, E: float, nu: float, h: float, k_s: float) -> float:
    """The seed's Eq. (41): ``J_plate = 12 pi (K1^2 + K2^2) / (E h^3) + pi K3^2 / (2 k_s G h)``."""
    G = E / (2.0 * (1.0 + nu))
    return 12.0 * math.pi * (K1**2 + K2**2) / (E * h**3) + math.pi * K3**2 / (2.0 * k_s * G * h)


def fracture_parameters(result, *, domains=None, tip_offset: float = 0.0, pressure_term: bool = True,
                        q_shape: str = DEFAULT_Q, q_gradient: str = DEFAULT_Q_GRADIENT,
                        kin: Kinematics | None = None, tip_shift: str = DEFAULT_TIP_SHIFT,
                        plate_shift: str = DEFAULT_PLATE_TIP_SHIFT, remove_uniform: bool = True,
                        follow_kinks: bool = False, k3_field: str = DEFAULT_K3_FIELD) -> list[TipResult]:
    """The fracture parameters of every tip (the ``fracture`` block of SUMMARY.json is their ``to_json()``).

    ``domains``: [(r_in, r_out)] in spacings (default: the scene's ``[fracture].domains``);
    ``tip_offset``: shift of every tip along its growth direction, in spacings; ``kin``: the kinematics
    to use (default: the result's own, ``result.kinematics``); ``tip_shift``: which membrane modes' Williams
    fields are centred on the field's own tip (:data:`TIP_SHIFT_MODES`; ``"none"``: all on the nominal tip, kept
    to measure the effect, docs/fracture.md); ``plate_shift``: which plate bending modes' fields are centred on the
    plate field's own tip for that mode (:data:`PLATE_SHIFT_MODES`, :func:`plate_tip_shift`; ``"none"`` and ``"1"``
    kept to measure); ``remove_uniform``: fit the uniform stress and moment along the crack on each domain and
    integrate the field without them (:mod:`pd_implicit.post.uniform`: exact in the continuum, it removes the
    residue of the uniform part; ``False`` integrates the field as it is, kept to measure); ``follow_kinks``: for
    a polyline crack that kinks inside a domain, put the auxiliary fields' branch cut on the crack itself
    (:func:`kinked_cut`; off by default: measured in docs/growth.md, it does not make the factors of a domain that
    holds a kink trustworthy -- growth uses domains inside the newest segment instead); ``k3_field``: the mode-3
    auxiliary field (:data:`K3_FIELDS`; ``"completed"`` kept to measure K3, docs/fracture.md; K3 enters Eq. (41), so
    the scale to the EDI's J, and with it the reported K1 and K2, moves with it too, by about K3's share of J).
    """
    from . import reduced as red

    scene = result.scene
    doms = [tuple(map(float, d)) for d in (domains if domains is not None else scene.fracture.domains)]
    for d in doms:
        if not (0.0 <= d[0] < d[1]) or not all(math.isfinite(v) for v in d):
            raise ValueError(f"fracture domain {d}: needs 0 <= r_in < r_out")
    cracks = np.array([[c.start[0], c.start[1], c.end[0], c.end[1]] for c in scene.cracks], dtype=float).reshape(-1, 4)
    W, L = scene.plate.width, scene.plate.length
    tips = _tips_with_cracks(cracks, W, L, [h.region for h in scene.holes])
    if not tips:
        return []
    mat = scene.material
    k_s = effective_shear_correction(scene)    # the shear stiffness the energy carries (stabilised)
    h, dx = scene.plate.thickness, scene.discretization.spacing
    if kin is None and red.is_reduced(result):
        # a symmetry-reduced solve: the tips it holds, on the whole plate near them seen from the reduced grid
        reps, todo, pts, kin, finite, p, weights = red.held_tips(result, tips, doms, tip_offset, q_gradient, q_weights,
                                                                 crack_line_faces)
    else:
        grid = result.grid
        reps = [(n, (1, 1)) for n in range(len(tips))]
        todo = range(len(tips))
        if kin is None:
            kin = result.kinematics
        p = load_per_area(result)
        pts = grid.points
        # points whose gradient is undefined (isolated by cracks) never enter a sum
        finite = np.all(np.isfinite(kin.grad.reshape(grid.n_real, -1)), axis=1)
        Kinv = shape_inverse(grid)[0] if q_gradient == "nonlocal" else None

        def weights(x_tip, e1, crack, r_in, r_out, q_shape):
            return tip_weights(grid, x_tip, e1, crack, r_in, r_out, q_shape=q_shape, q_gradient=q_gradient,
                               Kinv=Kinv, mask=finite)
    # the crack ends another domain must not hold: not the joints of a polyline (a grown crack's kinks)
    ends = cracks.reshape(-1, 2)[~joined_ends(cracks, max(W, L)).ravel()]
    done = {}
    for n in todo:
        tip, e1, crack = tips[n]
        x_tip = tip + tip_offset * dx * e1
        # a domain is trustworthy when its disc stays inside the plate and holds no other crack end
        room = min(scene.plate.width / 2 - abs(x_tip[0]), scene.plate.length / 2 - abs(x_tip[1]))
        dist = np.hypot(*(ends - x_tip).T)
        other = dist[dist > 1e-9 * dx]
        near = float(other.min()) if other.size else math.inf
        valid = [bool(r_out * dx < min(room, near)) for _, r_out in doms]
        Jp, Jm, ks, scale, Tp, Tm = [], [], [], [], [], []
        # a grown (kinked) crack: the auxiliary fields' branch cut follows it behind the tip
        cut = (kinked_cut(cracks, tip, e1, crack, 1.5 * max(d[1] for d in doms) * dx, dx) if follow_kinks
               else (None, None))
        with crack_cut(*cut):
            for r_in, r_out in doms:
                w = weights(x_tip, e1, crack, r_in, r_out, q_shape)
                kd, pd, wd, loadd, T = kin, pts, w, p, (0.0, 0.0)
                if remove_uniform:
                    kd, pd, wd, loadd, T = _uniform_removed(kin, pts, dx * dx, x_tip, e1, w, p, E=mat.E, nu=mat.nu, h=h,
                                                            plate=h >= UNIFORM_PLATE_MIN_H * dx)
                jp, jm = domain_j(kd, pd, dx * dx, x_tip, e1, r_in * dx, r_out * dx, pressure=loadd,
                                  pressure_term=pressure_term, weights=wd)
                k = interaction(kd, pd, dx * dx, x_tip, e1, wd, E=mat.E, nu=mat.nu, h=h, k_s=k_s,
                                pressure=loadd if pressure_term else 0.0, tip_shift=tip_shift, plate_shift=plate_shift,
                                k3_field=k3_field)
                Tp.append(T[0])
                Tm.append(T[1])
                raw = plate_energy(k["K1"], k["K2"], k["K3"], E=mat.E, nu=mat.nu, h=h, k_s=k_s)
                c = math.sqrt(jp / raw) if (raw > 0.0 and jp > 0.0) else 1.0
                scale.append(c)
                ks.append({key: (c * v if key in ("K1", "K2", "K3") else v) for key, v in k.items()})
                Jp.append(jp)
                Jm.append(jm)

        def col(key):
            return tuple(float(k[key]) for k in ks)

        done[n] = TipResult(
            tip=(float(tip[0]), float(tip[1])), direction=(float(e1[0]), float(e1[1])),
            domains=tuple((float(a), float(b)) for a, b in doms),
            J_plate=tuple(float(v) for v in Jp), J_membrane=tuple(float(v) for v in Jm),
            K1=col("K1"), K2=col("K2"), K3=col("K3"), K_I=col("K_I"), K_II=col("K_II"),
            plate_scale=tuple(scale), tip_shift_I=tuple(float(k["tip_shift_I"]) / dx for k in ks),
            tip_shift_II=tuple(float(k["tip_shift_II"]) / dx for k in ks),
            tip_shift_1=tuple(float(k["tip_shift_1"]) / dx for k in ks),
            tip_shift_2=tuple(float(k["tip_shift_2"]) / dx for k in ks),
            T_plate=tuple(Tp), T_membrane=tuple(Tm), domains_valid=tuple(valid))
    return [done[n] if r == n else red.mapped_tip(done[r], tips[n][0], tips[n][1], el) for n, (r, el) in enumerate(reps)]


#: the plate's uniform moment along the crack is removed only for plates at least this many spacings thick: below,
#: the discrete fields do not carry it as the continuum does (the seed's central crack at h/dx = 2: EDI / G on 4-10
#: 1.0021 as it is, 1.0072 without it; at h/dx <= 1 +2.5 ... 5.8 %; at h/dx = 4 and 8 it brings EDI / G closer to 1,
#: docs/fracture.md "The uniform field along the crack")
UNIFORM_PLATE_MIN_H = 4.0


def _uniform_removed(kin, points, area, tip, direction, weights, pressure, *, E: float, nu: float, h: float,
                     plate: bool = True):
    """One domain's kinematics, points, weights and load per area restricted to the domain's points, with the
    uniform stress along the crack (and the uniform moment, when ``plate``) fitted there and removed
    (:mod:`pd_implicit.post.uniform`).  Returns ``(kin, points, weights, pressure, (T_plate, T_membrane))``."""
    from . import uniform

    R = _frame(direction)
    idx = weights[0]
    i_fit, _q, _dq, x = _tip_points(points, weights, tip, R, area)
    local = lambda S: np.einsum("ia,nab,jb->nij", R, S[i_fit], R)  # noqa: E731
    basis = uniform.basis_stresses(x)
    T = (uniform.plate_uniform(x, local(kin.M), E, nu, h, basis) if plate else 0.0,
         uniform.membrane_uniform(x, local(kin.N) / h, E, nu, basis))
    pts = np.asarray(points, dtype=float)[idx]
    sub = uniform.without_uniform(uniform.subset(kin, idx), pts, tip, R, *T, E=E, nu=nu, h=h)
    w = (np.arange(len(idx)), *weights[1:])
    return sub, pts, w, (_at(pressure, idx) if np.ndim(pressure) else pressure), T


def slender_edi_bias(scene, tip, r_in: float, r_out: float, h: float, dx: float):
    """The plate EDI's expected relative bias of K1 for a slender plate, from the fit to the measured EDI / G of the
    seed's central crack (helper study, docs/fracture.md "Slender plates"; good to about 20 % of the bias):
    ``0.0024 (a / h_eff)^1.2 (r_in / dx)^-0.4 (r_out / dx)^-0.8``, h_eff = max(h, dx), ``a`` the tip's crack
    length (half a crack with two tips, the whole part inside the plate for an edge crack or one from a hole).
    Returns (bias, a, the rule's domain in spacings: r_in = max(4, 0.25 a / h_eff), r_out = 2.5 r_in)."""
    a = _crack_length(scene, tip)
    h_eff = max(h, dx)
    bias = 0.0024 * (a / h_eff) ** 1.2 * max(r_in, 0.5) ** -0.4 * max(r_out, 1.0) ** -0.8
    return bias, a, edi_rule_domain(a, h, dx)


def edi_rule_domain(a: float, h: float, dx: float) -> tuple[float, float]:
    """The domain (in spacings) that keeps a plate crack's EDI within about 1 % of the energy release rate
    (measured, docs/fracture.md "Slender plates"): r_in = max(4, 0.25 a / h_eff) with h_eff = max(h, dx),
    r_out = 2.5 r_in (keep r_out dx <= a)."""
    r_in = max(4.0, math.ceil(0.25 * a / max(h, dx)))
    return (r_in, 2.5 * r_in)


def energy_release_rate(work_short: float, work_long: float, da: float, tips: int = 2) -> float:
    """The discrete model's energy release rate per tip from two solves whose ``tips`` crack tips each advance
    by ``da``: the potential energy is ``-f.u / 2`` (``Result.external_work``), so
    ``G = (f.u(long) - f.u(short)) / (2 tips da)`` (the secant: the crack at ``a + da/2``)."""
    return (work_long - work_short) / (2 * tips * da)


def _crack_length(scene, tip) -> float:
    """The crack's length behind this tip: half the segment when its other end is a tip too, else all of it
    inside the plate."""
    W, L = scene.plate.width, scene.plate.length
    holes = [hh.region for hh in scene.holes]
    x = np.asarray(tip.tip, dtype=float)
    best = None
    for c in scene.cracks:
        for end, other in ((c.start, c.end), (c.end, c.start)):
            if np.hypot(*(np.asarray(end) - x)) <= 1e-9 * max(W, L):
                best = (np.asarray(end, float), np.asarray(other, float))
    if best is None:
        return 0.0
    end, other = best
    t = clip_params(end[0], end[1], other[0], other[1], -W / 2, W / 2, -L / 2, L / 2)
    length = float(np.hypot(*(other - end))) * (t[1] - t[0] if t else 1.0)
    inside = abs(other[0]) < W / 2 and abs(other[1]) < L / 2 and not any(h.contains(*other, closed=True) for h in holes)
    return length / 2 if inside else length
