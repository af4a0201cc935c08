"""Interaction integrals of a crack tip: the membrane (K_I, K_II) and plate (K1, K2, K3) intensity factors separated
by auxiliary near-tip fields (:mod:`pd_implicit.post.auxiliary`), and the tip shifts that centre them on the field's
own tip (docs/fracture.md, "Mixed mode" and "The discrete tip").  :func:`pd_implicit.post.fracture.fracture_parameters`
calls :func:`interaction` per tip and domain with the domain's weights from :mod:`pd_implicit.post.fracture`.
"""
from __future__ import annotations

import math

import numpy as np

from .resultants import Kinematics


def _at(pressure, idx):
    """The transverse load per area at the domain's points: a number, or a per-point array indexed."""
    return pressure[idx] if np.ndim(pressure) else pressure


def _frame(e1) -> np.ndarray:
    """Rows e1, e2 of the tip frame (e2 = e1 turned by +90 degrees): local = R @ global."""
    e1 = np.asarray(e1, dtype=float)
    return np.array([e1, [-e1[1], e1[0]]])


def congruence(R, t) -> np.ndarray:
    """``R^T t R`` per point of a tensor field t (n, 2, 2): the sums of ``np.einsum("ia,nij,jb->nab", R, t, R)``
    written out in its order, the same bits (tests/post/test_interaction.py), at an eighth of its time (a
    three-operand einsum loops in C one product at a time: 0.03-0.05 s of a growth step's fracture parameters)."""
    t = np.asarray(t, dtype=float)
    out = np.empty(t.shape)
    for a in range(2):
        for b in range(2):
            acc = np.zeros(t.shape[0])
            for i in range(2):
                for j in range(2):
                    acc = acc + R[i, a] * t[:, i, j] * R[j, b]
            out[:, a, b] = acc
    return out


def _canonical(e1) -> bool:
    """Does ``e1`` point the way the bond masking orients a crack (toward +x, toward +y along the y axis)?"""
    return bool(e1[0] > 0 or (e1[0] == 0 and e1[1] > 0))


def _crack_line_side(x: np.ndarray, e1, faces: np.ndarray | None = None) -> np.ndarray:
    """x2 of points of the tip frame, with points on the crack line behind the tip (x2 ~ 0, x1 < 0) put on
    the side the bond masking gives them (:func:`pd_implicit.core.grid.bond_cut`), so that the auxiliary fields
    see them on the face whose bonds they keep (theta = +pi or -pi).  ``faces``: that side per point as the sign
    of x2 (:func:`crack_line_faces`, 0 off the line); without it, the rule of a crack along an axis (left of the
    crack oriented toward +x, toward +y for a crack along y)."""
    x2 = x[:, 1].copy()
    scale = float(np.abs(x).max()) or 1.0
    on = (np.abs(x2) <= 1e-9 * scale) & (x[:, 0] < 0)
    if on.any():
        if faces is not None:
            x2[on] = np.where(faces[on] != 0, faces[on], 1.0) * 1e-12 * scale
        else:
            x2[on] = (1.0 if _canonical(e1) else -1.0) * 1e-12 * scale
    return x2


def crack_line_faces(points: np.ndarray, tip, direction, crack) -> np.ndarray:
    """For points (n, 2): the side of the crack ``crack`` = (x0, y0, x1, y1) (the tip's own crack, as given) that
    :func:`pd_implicit.core.grid.bond_cut` puts a point on the crack's line on (:func:`pd_implicit.core.grid.
    on_line_sides`), as the sign of x2 in the frame of the tip (``direction`` = e1); 0 for points off the line."""
    from ..core.grid import on_line_sides

    pts = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
    e1 = np.asarray(direction, dtype=float)
    rel = pts - np.asarray(tip, dtype=float)
    x2 = rel @ np.array([-e1[1], e1[0]])
    scale = float(np.abs(rel).max()) if len(rel) else 1.0
    on = np.abs(x2) <= 1e-9 * (scale or 1.0)
    side = on_line_sides(pts, np.asarray(crack, dtype=float).reshape(1, 4), 0)
    return np.where(on, side * (1.0 if _canonical(e1) else -1.0), 0.0)


#: the largest membrane tip shift (in spacings) :func:`membrane_tip_shift` accepts; a larger estimate is not taken
#: for the discrete tip's offset (measured 0.14 ... 0.41 spacings in mode I, about 0.9 in mode II,
#: docs/fracture.md) and that mode's fields stay on the nominal tip
MAX_TIP_SHIFT = 2.0


def _centred(pts, tip, R, area, faces):
    """``(sel, x)``: the points ``pts`` (n, 2) in the frame of fields centred on ``tip``, without those within a
    quarter spacing of it (``sel`` the kept ones, None: all), ``x[:, 1]`` on the side of the crack line each is."""
    x = (np.asarray(pts, dtype=float) - np.asarray(tip, dtype=float)) @ R.T
    away = np.hypot(x[:, 0], x[:, 1]) > 0.25 * math.sqrt(area)
    sel = None
    if not away.all():
        sel, x = away, x[away]
        faces = faces[away] if faces is not None else None
    x[:, 1] = _crack_line_side(x, R[0], faces)
    return sel, x


def _tip_points(points, weights, tip, R, area):
    """The domain's points in the frame of fields centred on ``tip``: ``(idx, q, q_,b, x)`` without the points
    within a quarter spacing of ``tip`` (their one-point share of the singular fields would be more than twice
    their cell's integral, and infinite on the tip), ``x[:, 1]`` on the side of the crack line the point is."""
    idx, q, dq = weights[:3]
    sel, x = _centred(np.asarray(points, dtype=float)[idx], tip, R, area, weights[3] if len(weights) > 3 else None)
    if sel is not None:
        idx, q, dq = idx[sel], q[sel], dq[sel]
    return idx, q, dq, x


class _Domain:
    """One tip's domain as the interaction integrals read it, in the tip frame (rows ``e1``, ``e2`` of ``R``): the
    actual field's resultants and gradients along ``e1`` at the domain's points, turned into the frame once (the
    integrands are invariants, so they are the same sums as in global components, to round-off), and the points'
    positions relative to each tip the fields are centred on (:meth:`at`, kept: the tip shifts of the membrane and
    the two bending modes evaluate their fields and probes at the same tips)."""

    def __init__(self, kin, points, area, tip, R, weights):
        self.kin, self.points, self.area, self.tip, self.R, self.weights = kin, points, area, tip, R, weights
        self.idx, self.q, dq = weights[:3]
        self.e1 = R[0]
        self.dq = dq @ R.T                                  # q_,b in the frame
        self._fields = {}
        self._tips = {}

    def field(self, name):
        """The actual field ``name`` at the domain's points in the frame: ``N``, ``M`` (tensors), ``Q`` (vector),
        ``du1``, ``dphi1`` (the displacement's and the rotations' derivatives along e1, frame components), ``dw1``."""
        if name not in self._fields:
            k, idx, R = self.kin, self.idx, self.R
            e1 = R[0]
            self._fields[name] = {
                "N": lambda: congruence(R.T, k.N[idx]), "M": lambda: congruence(R.T, k.M[idx]),
                "Q": lambda: k.Q[idx] @ R.T, "du1": lambda: (k.du[idx] @ e1) @ R.T,
                "dphi1": lambda: (k.dphi[idx] @ e1) @ R.T, "dw1": lambda: k.dw[idx] @ e1}[name]()
        return self._fields[name]

    def at(self, d: float):
        """``(sel, x)`` for fields centred ``d`` ahead of the tip along e1: ``sel`` the domain's points kept
        (:func:`_tip_points`: not within a quarter spacing of that tip; None: all), ``x`` their frame positions."""
        key = float(d)
        if key not in self._tips:
            tip = np.asarray(self.tip, dtype=float) + key * self.e1 if key else np.asarray(self.tip, dtype=float)
            self._tips[key] = _centred(np.asarray(self.points, dtype=float)[self.idx], tip, self.R, self.area,
                                       self.weights[3] if len(self.weights) > 3 else None)
        return self._tips[key]

    def take(self, name, sel):
        a = self.q if name == "q" else self.dq if name == "dq" else self.field(name)
        return a if sel is None else a[sel]


def _bracket(S_aux, v1, S, v_aux1, strain_aux) -> np.ndarray:
    """``S^aux_ab v_a,1 + S_ab v^aux_a,1 - S_ab strain^aux_ab delta_1b`` per point (n, 2), tip frame."""
    P = np.einsum("nab,na->nb", S_aux, v1) + np.einsum("nab,na->nb", S, v_aux1)
    P[:, 0] -= np.einsum("nab,nab->n", S, strain_aux)
    return P


def _tensor_term(S_aux, v1, S, v_aux1, strain_aux, dq, area) -> float:
    """``sum [S^aux_ab v_a,1 + S_ab v^aux_a,1 - S_ab strain^aux_ab delta_1b] q_,b A`` in the tip frame (index 1
    along e1): the interaction integrand of a tensor resultant (N or M) with its auxiliary field."""
    return float(np.einsum("nb,nb->", _bracket(S_aux, v1, S, v_aux1, strain_aux), dq)) * area


def _membrane_term(kin, points, area, tip, R, weights, field, mode, E, nu, h, *, domain=None, d=0.0):
    """The membrane interaction integral with the auxiliary ``field(x, mode, E, nu)`` centred on ``tip`` (with a
    ``domain``: centred ``d`` ahead of its tip)."""
    dom = domain if domain is not None else _Domain(kin, points, area, tip, R, weights)
    sel, x = dom.at(d)
    sig, du_aux, eps = field(x, mode, E, nu)
    return _tensor_term(h * sig, dom.take("du1", sel), dom.take("N", sel), du_aux, eps, dom.take("dq", sel), dom.area)


#: which membrane modes have their Williams field centred on the field's own tip (:func:`interaction`):
#: ``"none"``, ``"I"`` (default: the mode-I offset is the one the model's energy release rate confirms,
#: docs/fracture.md) or ``"I+II"`` (kept to measure)
TIP_SHIFT_MODES = ("none", "I", "I+II")
DEFAULT_TIP_SHIFT = "I"


def membrane_tip_shift(kin, points, area, tip, direction, weights, *, E: float, nu: float, h: float,
                       iterations: int = 3, modes=("I", "II"), domain=None):
    """Per membrane mode (I, II): the offset ``d`` along ``direction`` (length units) of the field's own crack
    tip from ``tip``, and the factor of the Williams field centred there (docs/fracture.md, "The discrete
    tip").  Returns ``((d_I, d_II), (K_I, K_II))``.

    About a point ``d`` behind its tip a crack-tip field of factor K carries ``K d / (2 sqrt(2 pi)) z^(-3/2)``
    (the first term of ``K (z - d)^(-1/2) / sqrt(2 pi)`` beyond ``z^(-1/2)``), which the interaction integral
    with :func:`pd_implicit.post.auxiliary.shift_probe` of the same mode picks out alone (``m = 4 pi h c / E``
    for the coefficient ``c``): ``d = E m / (sqrt(2 pi) h K)``, iterated (each step re-centres the fields;
    the remainder is second order in d).  A mode keeps ``d = 0`` when its factor is zero or the estimate is
    not finite or exceeds :data:`MAX_TIP_SHIFT` spacings; a mode not in ``modes`` is not shifted.  ``domain``: the
    :class:`_Domain` of this tip and ``weights`` (:func:`interaction` shares one)."""
    from . import auxiliary as aux

    R = _frame(direction)
    dom = domain if domain is not None else _Domain(kin, points, area, np.asarray(tip, dtype=float), R, weights)
    shifts, factors = [], []
    for mode in ("I", "II"):
        d, K = _centre_on_tip(
            lambda d: E * _membrane_term(kin, points, area, tip, R, weights, aux.williams, mode, E, nu, h, domain=dom,
                                         d=d) / (2.0 * h),
            lambda d: _membrane_term(kin, points, area, tip, R, weights, aux.shift_probe, mode, E, nu, h, domain=dom,
                                     d=d),
            lambda m, K: E * m / (math.sqrt(2.0 * math.pi) * h * K),
            iterations if mode in modes else 0, MAX_TIP_SHIFT * math.sqrt(area))
        shifts.append(d)
        factors.append(K)
    return tuple(shifts), tuple(factors)


def _centre_on_tip(factor, probe, step, iterations: int, limit: float):
    """The tip finding of :func:`membrane_tip_shift` and :func:`plate_tip_shift`: from ``d = 0``, ``iterations`` times
    ``d += step(probe(d), K)`` and ``K = factor(d)`` (``factor(d)``, ``probe(d)``: the mode's integrals with the fields
    centred ``d`` ahead of the tip).  Returns ``(d, K)``; ``(0, factor(0))`` when K is zero or ``d`` is not finite or
    beyond ``limit``."""
    K0 = factor(0.0)
    d, K = 0.0, K0
    for _ in range(iterations):
        if K == 0.0:
            break
        d += step(probe(d), K)
        if not (math.isfinite(d) and abs(d) <= limit):
            return 0.0, K0
        K = factor(d)
    return d, K


def _bending_term(kin, points, area, tip, R, weights, field, mode, E, nu, h, equilibrium_term=True, *, domain=None,
                  d=0.0):
    """The bending interaction integral with the auxiliary ``field(x, mode, E, nu, h)`` centred on ``tip`` (with a
    ``domain``: centred ``d`` ahead of its tip), with the equilibrium term ``Q_a phi^aux_a,1 q`` (the divergence of
    the integrand, docs/fracture.md)."""
    dom = domain if domain is not None else _Domain(kin, points, area, tip, R, weights)
    sel, x = dom.at(d)
    Ma, dphi_aux, kap = field(x, mode, E, nu, h)
    I = _tensor_term(Ma, dom.take("dphi1", sel), dom.take("M", sel), dphi_aux, kap, dom.take("dq", sel), dom.area)
    if equilibrium_term:
        I += float(np.sum(np.einsum("na,na->n", dom.take("Q", sel), dphi_aux) * dom.take("q", sel))) * dom.area
    return I


#: which plate bending modes have their auxiliary field centred on the plate field's own tip for that mode
#: (:func:`interaction`, :func:`plate_tip_shift`; docs/fracture.md "The discrete tip"): ``"none"`` or ``"1"`` (kept to
#: measure) or ``"1+2"`` (default); ``True`` / ``False`` are read as ``"1"`` / ``"none"``.  K3 stays on the nominal tip
PLATE_SHIFT_MODES = ("none", "1", "1+2")
DEFAULT_PLATE_TIP_SHIFT = "1+2"


def _plate_shift_modes(plate_shift) -> tuple[int, ...]:
    if plate_shift is True:
        plate_shift = "1"
    elif plate_shift is False:
        plate_shift = "none"
    if plate_shift not in PLATE_SHIFT_MODES:
        raise ValueError(f"plate_shift must be one of {PLATE_SHIFT_MODES}, got {plate_shift!r}")
    return {"none": (), "1": (1,), "1+2": (1, 2)}[plate_shift]


def plate_tip_shift(kin, points, area, tip, direction, weights, *, E: float, nu: float, h: float,
                    iterations: int = 3, equilibrium_term: bool = True, mode: int = 1, domain=None):
    """The offset ``d`` along ``direction`` (length units) of the plate bending field's own tip for ``mode`` (1 or 2)
    from ``tip`` and the raw factor (K1 or K2) of that mode's bending field centred there: ``(d, K)``.

    :func:`membrane_tip_shift` by the plane-stress analogue: the bending interaction integral ``m`` with
    :func:`pd_implicit.post.auxiliary.bending_probe` of the same mode (equilibrium term included) gives
    ``d = (E h^3 / 12) m / (sqrt(2 pi) sqrt(pi) K)`` (``sqrt(pi) K`` is the analogue's plane-stress factor),
    iterated.  ``d = 0`` (nominal factor) when the factor is zero or the estimate is not finite or exceeds
    :data:`MAX_TIP_SHIFT` spacings.  ``domain``: as :func:`membrane_tip_shift`."""
    from . import auxiliary as aux

    R = _frame(direction)
    dom = domain if domain is not None else _Domain(kin, points, area, np.asarray(tip, dtype=float), R, weights)
    Ep = E * h**3 / 12.0
    c = E * h**3 / (24.0 * math.pi)

    return _centre_on_tip(
        lambda d: c * _bending_term(kin, points, area, tip, R, weights, aux.bending, mode, E, nu, h, equilibrium_term,
                                    domain=dom, d=d),
        lambda d: _bending_term(kin, points, area, tip, R, weights, aux.bending_probe, mode, E, nu, h,
                                equilibrium_term, domain=dom, d=d),
        lambda m, K: Ep * m / (math.sqrt(2.0 * math.pi) * math.sqrt(math.pi) * K),
        iterations, MAX_TIP_SHIFT * math.sqrt(area))


#: the mode-3 auxiliary field of :func:`interaction`: ``"anti-plane"`` (default: the leading term alone, on the
#: nominal tip; the FE references' extraction) or ``"completed"`` (the leading term with the next-order rotations and
#: deflection of the Mindlin equations, on the mode-2 tip: the same K3 in the continuum, 2.5e-4 on the FE fields at
#: domain radii up to 1.6 h, and unlike the default not upset by grid points on the crack line; on the PD fields
#: not smaller at dx = 0.04, tied to the mode-2 tip found, and unusable on plates thinner than the domains:
#: docs/fracture.md, "K3: a completed auxiliary field")
K3_FIELDS = ("anti-plane", "completed")
DEFAULT_K3_FIELD = "anti-plane"


def _shear_bracket(Qa, dw1, Q, dw_aux, gam) -> np.ndarray:
    """``Q^aux_b w_,1 + Q_b w^aux_,1 - Q_b gamma^aux_b delta_1b`` per point (n, 2), tip frame."""
    P = Qa * dw1[:, None] + Q * dw_aux[:, None]
    P[:, 0] -= np.einsum("nb,nb->n", Q, gam)
    return P


def _pressure_term(dom, sel, pressure, dw_aux, q) -> float:
    if not np.any(pressure):
        return 0.0
    return float(np.sum(_at(pressure, dom.idx if sel is None else dom.idx[sel]) * dw_aux * q)) * dom.area


def _shear_term(dom, E, nu, h, k_s, pressure, equilibrium_term) -> float:
    """The transverse-shear interaction integral with the anti-plane field on the nominal tip, in the tip frame
    (Q_b, gamma_b, q_,b frame components; w_,1 and phi_a,1 along e1)."""
    from . import auxiliary as aux

    sel, x = dom.at(0.0)
    Qa, dw_aux, gam = aux.transverse_shear(x, E, nu, h, k_s)
    Q, dw1, dq, q = dom.take("Q", sel), dom.take("dw1", sel), dom.take("dq", sel), dom.take("q", sel)
    P = _shear_bracket(Qa, dw1, Q, dw_aux, gam)
    I = float(np.einsum("nb,nb->", P, dq)) * dom.area - _pressure_term(dom, sel, pressure, dw_aux, q)
    if equilibrium_term:          # the divergence of the integrand: -Q^aux_a phi_a,1 (docs/fracture.md)
        I -= float(np.sum(np.einsum("na,na->n", Qa, dom.take("dphi1", sel)) * q)) * dom.area
    return I


def _shear_term_completed(dom, d, E, nu, h, k_s, pressure, equilibrium_term) -> float:
    """The transverse-shear interaction integral with :func:`pd_implicit.post.auxiliary.transverse_shear_completed`
    centred ``d`` ahead of the tip (the mode-2 tip): the Mindlin pair's bracket
    ``[M^aux_ab phi_a,1 + M_ab phi^aux_a,1 - M_ab kappa^aux_ab delta_1b + Q^aux_b w_,1 + Q_b w^aux_,1
    - Q_b gamma^aux_b delta_1b] q_,b`` and its divergence ``[R_a phi_a,1 - p w^aux_,1] q`` (``R = M^aux_ab,b - Q^aux_a``)."""
    from . import auxiliary as aux

    sel, x = dom.at(d)
    Qa, dw_aux, gam, Ma, dphi_aux, kap, R = aux.transverse_shear_completed(x, E, nu, h, k_s)
    Q, dw1, dphi1, dq, q = (dom.take(k, sel) for k in ("Q", "dw1", "dphi1", "dq", "q"))
    P = _bracket(Ma, dphi1, dom.take("M", sel), dphi_aux, kap) + _shear_bracket(Qa, dw1, Q, dw_aux, gam)
    I = float(np.einsum("nb,nb->", P, dq)) * dom.area - _pressure_term(dom, sel, pressure, dw_aux, q)
    if equilibrium_term:
        I += float(np.sum(np.einsum("na,na->n", R, dphi1) * q)) * dom.area
    return I


def interaction(kin: Kinematics, points: np.ndarray, area: float, tip, direction, weights, *, E: float,
                nu: float, h: float, k_s: float, pressure: float = 0.0, equilibrium_term: bool = True,
                tip_shift: str = DEFAULT_TIP_SHIFT, plate_shift: str = DEFAULT_PLATE_TIP_SHIFT,
                k3_field: str = DEFAULT_K3_FIELD) -> dict:
    """Separated intensity factors of one tip and domain by interaction integrals with the auxiliary fields
    of :mod:`pd_implicit.post.auxiliary` (same points ``idx``, weights ``q`` and gradients ``dq`` as the
    EDI), each auxiliary field of unit intensity:

    * membrane: ``I = sum [N^aux_ab u_a,1 + N_ab u^aux_a,1 - N_ab eps^aux_ab delta_1b] q_,b A``,
      ``N^aux = h sigma^aux``; ``K_I, K_II = E I / (2 h)``; the modes named by ``tip_shift`` (default
      ``"I"``, :data:`TIP_SHIFT_MODES`) have their Williams field centred on the membrane field's own tip
      for that mode, ``tip_shift_I`` (``tip_shift_II``) ahead of ``tip`` along ``direction``
      (:func:`membrane_tip_shift`), the others on ``tip`` (shift 0);
    * bending: ``I = sum {[M^aux_ab phi_a,1 + M_ab phi^aux_a,1 - M_ab kappa^aux_ab delta_1b] q_,b
      + Q_a phi^aux_a,1 q} A``; ``K1, K2 = E h^3 I / (24 pi)``; the modes named by ``plate_shift`` (default
      ``"1+2"``, :data:`PLATE_SHIFT_MODES`) have their bending field centred on the plate field's own tip for that
      mode, ``tip_shift_1`` (``tip_shift_2``) ahead of ``tip`` (:func:`plate_tip_shift`), the others on ``tip``;
    * transverse shear (``k3_field``, :data:`K3_FIELDS`): by default (``"anti-plane"``) on the nominal tip
      ``I = sum {[Q^aux_b w_,1 + Q_b w^aux_,1 - Q_b gamma^aux_b delta_1b] q_,b - p w^aux_,1 q - Q^aux_a phi_a,1 q} A``;
      with ``"completed"`` the field of :func:`pd_implicit.post.auxiliary.transverse_shear_completed` on the mode-2
      tip (``tip_shift_2`` ahead; the nominal tip when mode 2 is not centred), ``I = sum {[M^aux_ab phi_a,1 + M_ab
      phi^aux_a,1 - M_ab kappa^aux_ab delta_1b + Q^aux_b w_,1 + Q_b w^aux_,1 - Q_b gamma^aux_b delta_1b] q_,b
      + [R_a phi_a,1 - p w^aux_,1] q} A`` (``R = M^aux_ab,b - Q^aux_a``); ``K3 = k_s G h I / pi``.

    The terms with ``q`` (not ``q_,b``) are the divergence of the bracket where the actual field solves the
    Mindlin equations (``M_ab,b = Q_a``, ``Q_b,b = -p``) and the auxiliary one does not (the plate's
    auxiliary fields are near-tip terms: zero shear force with nonzero rotations, or shear without
    moments, or, the completed mode-3 field, moment equilibrium up to ``R``); with them the integral equals the
    crack-tip limit whatever the domain
    (``equilibrium_term=False`` leaves them out: the integral then drifts with r/h; docs/fracture.md).
    Points within a quarter spacing (``sqrt(area) / 4``) of the tip, where the auxiliary fields are singular, are
    left out.

    ``weights``: the domain's :func:`domain_weights` (``idx, q, q_,b``); ``points`` all plate points.
    Returns ``{"K_I", "K_II", "K1", "K2", "K3", "tip_shift_I", "tip_shift_II", "tip_shift_1", "tip_shift_2"}`` (raw: the plate's are scaled to
    the EDI's J by :func:`fracture_parameters`; the shifts in length units)."""
    from . import auxiliary as aux

    R = _frame(direction)
    e1 = R[0]
    dom = _Domain(kin, points, area, np.asarray(tip, dtype=float), R, weights)
    out = {}
    if tip_shift not in TIP_SHIFT_MODES:
        raise ValueError(f"tip_shift must be one of {TIP_SHIFT_MODES}, got {tip_shift!r}")
    d, K = membrane_tip_shift(kin, points, area, tip, e1, weights, E=E, nu=nu, h=h,
                              modes={"none": (), "I": ("I",), "I+II": ("I", "II")}[tip_shift], domain=dom)
    out["K_I"], out["K_II"] = float(K[0]), float(K[1])
    out["tip_shift_I"], out["tip_shift_II"] = float(d[0]), float(d[1])
    shifted = _plate_shift_modes(plate_shift)
    for mode in (1, 2):       # a centred mode's nominal factor is computed inside plate_tip_shift
        if mode in shifted:
            dm, Km = plate_tip_shift(kin, points, area, tip, e1, weights, E=E, nu=nu, h=h,
                                     equilibrium_term=equilibrium_term, mode=mode, domain=dom)
        else:
            dm, Km = 0.0, E * h**3 / (24.0 * math.pi) * _bending_term(kin, points, area, tip, R, weights, aux.bending,
                                                                    mode, E, nu, h, equilibrium_term, domain=dom)
        out[f"K{mode}"], out[f"tip_shift_{mode}"] = float(Km), float(dm)
    if k3_field not in K3_FIELDS:
        raise ValueError(f"k3_field must be one of {K3_FIELDS}, got {k3_field!r}")
    if k3_field == "completed":   # on the mode-2 tip (auxiliary.transverse_shear_completed)
        I = _shear_term_completed(dom, out["tip_shift_2"], E, nu, h, k_s, pressure, equilibrium_term)
    else:
        I = _shear_term(dom, E, nu, h, k_s, pressure, equilibrium_term)
    out["K3"] = k_s * E / (2.0 * (1.0 + nu)) * h * I / math.pi
    return out
