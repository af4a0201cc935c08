"""Auxiliary crack-tip fields for the interaction integrals (:func:`pd_implicit.post.fracture.interaction`).

Every field is given in the tip's own frame (x1 along the direction of growth, x2 to its left), at points
``x`` (n, 2) of that frame, for a unit intensity factor, and returns what the interaction integral needs:
the auxiliary "stress" (a 2 x 2 tensor or a vector), the derivative along x1 of the auxiliary
"displacement", and the auxiliary "strain" (from the stress by the compliance, so that the interaction
energy is the contraction of the actual stress with it).  Polar coordinates ``r``, ``theta`` about the tip;
the crack faces are ``theta = +-pi``.

Membrane (plane stress, Williams' fields)
    ``mode = "I"`` or ``"II"``, unit K_I or K_II: ``sigma = K / sqrt(2 pi r) g(theta)``,
    ``u = K / (2 mu) sqrt(r / (2 pi)) f(theta)``, ``kappa = (3 - nu) / (1 + nu)``.  They solve plane
    elasticity exactly with traction-free faces; with force resultants ``N = h sigma`` the interaction
    integral is ``I = 2 h (K_I K_I,aux + K_II K_II,aux) / E``.

Tip-position probe (membrane, :func:`shift_probe`)
    The next Williams term, ``sigma ~ r^(1/2)`` (Westergaard's ``Z = z^(1/2)``, modes I and II).  Its
    interaction integral with a field picks out only that field's ``z^(-3/2)`` term (path independence:
    the pairing of ``z^p`` with ``z^(1/2)`` scales as ``r^(p + 1/2)``, and
    ``I(z^(-3/2), z^(1/2)) = 4 pi / E``), which is what a crack-tip field shows about a point ``d``
    behind its tip: ``K (z - d)^(-1/2) / sqrt(2 pi) = K / sqrt(2 pi) (z^(-1/2) + d/2 z^(-3/2) + ...)``.
    ``fracture.interaction`` uses it to put the auxiliary fields on the tip of the actual field.

Plate bending (modes 1, 2: the plane-stress analogue of the Reissner plate's near-tip field)
    Near the tip of a Reissner (Mindlin) plate the moments and rotations have the angular form of plane
    stress with the same ``kappa = (3 - nu)/(1 + nu)`` (Hartranft & Sih; Sosa & Eischen): ``M <-> sigma``,
    ``phi <-> u``, ``kappa_ab <-> eps_ab``, ``E -> E h^3 / 12``.  With the seed's moment intensity
    ``K1 = lim sqrt(2 r) M_22`` the plane-stress factor of the analogue is ``sqrt(pi) K1``, and
    ``J_bending = 12 pi (K1^2 + K2^2) / (E h^3)``.  The auxiliary deflection is zero and its shear force
    is zero: it is the leading (singular) term of the near-tip field, not a solution of the Mindlin
    equations at every distance (its shear strain phi does not vanish).  The interaction integral
    therefore carries the divergence of its integrand, ``Q_a phi^aux_a,1`` (``fracture.interaction``), which
    makes it the crack-tip limit whatever the domain.

Tip-position probe (plate bending, :func:`bending_probe`)
    :func:`shift_probe` mapped by the same analogue; ``fracture.interaction`` uses it to centre the mode-1 bending
    field on the plate field's own tip (docs/fracture.md, "The discrete tip").

Plate transverse shear (mode 3: the anti-plane analogue)
    ``w = 2 K_III / mu_s sqrt(r / (2 pi)) sin(theta / 2)``, ``Q = K_III / sqrt(2 pi r) (-sin(theta/2),
    cos(theta/2))``, ``mu_s = k_s G h``, ``K_III = sqrt(pi) K3``, so that ``J_shear = pi K3^2 / (2 k_s G h)``
    (the seed's Eq. 41); zero rotations and moments, so it violates moment equilibrium (``M_ab,b = Q_a``):
    the integral carries ``-Q^aux_a phi_a,1`` for it, as for the bending fields.

Plate transverse shear, completed (mode 3, :func:`transverse_shear_completed`; ``k3_field="completed"`` of ``fracture.interaction``)
    The same leading term ``w0`` with the rotations that moment equilibrium asks for next: ``phi1 ~ r^(3/2)`` with
    ``M_ab,b(phi1) = C w0_,a`` (``C = k_s G h``) and moment-free faces, and ``w1 ~ r^(5/2)`` with ``lap w1 = -div phi1``
    (so ``Q^aux = C (grad(w0 + w1) + phi1)`` is divergence free and ``Q^aux_n = 0`` on the faces).  In complex form
    (``z = x1 + i x2``, ``D = E h^3 / (12 (1 - nu^2))``)::

        phi1_1 + i phi1_2 = (i / D) [c1 z^(3/2) + c2 z conj(z)^(1/2)]
        c1 = -sqrt(2)/6 + kappa A / (1 - nu),  c2 = sqrt(2)/4 + 3 A / (2 (1 - nu)),  A = sqrt(2) (3 + 5 nu) / 30
        w1 = -(d0 / 6) r^(5/2) sin(theta/2),     d0 = (2 / D) (c2 - 3 c1 / 2)     (div phi1 = d0 r^(1/2) sin(theta/2))

    ``kappa = (3 - nu)/(1 + nu)``: the part with ``sqrt(2)`` is ``grad psi``, ``psi = C r^2 w0 / (6 D)``; the part with
    ``A`` is the plane-stress Kolosov field of ``f = i A z^(3/2)`` (and ``g = 0``) that frees the faces of the
    moment ``grad psi`` puts on them (``M_tt = M_rt = 0`` and ``Q_n = 0`` at theta = +-pi).  Moment equilibrium is
    then violated only by ``R = M^aux_ab,b - Q^aux_a = -C (grad w1 + phi1) ~ r^(3/2)``, so the interaction integral's
    ``q`` term ``R_a phi_a,1`` is not carried by the points at the tip.  Adding the traction-free ``z^(1/2)`` mode-2
    bending term (a ``g``) changes the field by the mode-2 tip probe, which reads the actual field's ``z^(-3/2)``
    bending term: zero on the mode-2 tip, so ``fracture.interaction`` centres this field there.  The expansion is
    about the tip (``phi1`` grows as ``(C / D) r^2`` against the leading term): use it on domains within about h of
    the tip (docs/fracture.md, "K3").
"""
from __future__ import annotations

import contextlib
import contextvars
import math

import numpy as np


#: the crack behind the tip in the tip frame as ``(radii, angles)``: the angle (in (0, 2 pi)) at which the crack
#: crosses each circle about the tip, for a kinked (grown) crack (:func:`crack_cut`); None: the straight crack
#: along theta = pi
_CUT: contextvars.ContextVar = contextvars.ContextVar("crack_cut", default=None)


@contextlib.contextmanager
def crack_cut(radii: np.ndarray | None, angles: np.ndarray | None):
    """Within the block, :func:`polar` puts the branch cut of theta on the actual crack behind the tip (a polyline
    crack that kinks inside the domain, :mod:`pd_implicit.growth`): theta lies in ``(phi(r) - 2 pi, phi(r)]`` with
    ``phi(r)`` interpolated in ``angles`` over ``radii`` (increasing), so that the auxiliary fields jump across the
    crack and nowhere else.  ``None``: the straight crack (theta in (-pi, pi])."""
    token = _CUT.set(None if radii is None else (np.asarray(radii, float), np.asarray(angles, float)))
    try:
        yield
    finally:
        _CUT.reset(token)


def polar(x: np.ndarray):
    """``r``, ``theta`` (in (-pi, pi]; along a kinked crack's own cut inside :func:`crack_cut`) of points ``x``
    (n, 2) of the tip frame."""
    r, th = np.hypot(x[:, 0], x[:, 1]), np.arctan2(x[:, 1], x[:, 0])
    cut = _CUT.get()
    if cut is not None:
        phi = np.interp(r, cut[0], cut[1])
        th = phi - np.mod(phi - th, 2.0 * math.pi)
    return r, th


def _williams_stress(r, th, mode: str):
    """The stress of :func:`williams` from the polar coordinates, with ``sin``, ``cos`` of ``theta / 2`` and ``3 theta
    / 2`` (the displacement's terms reuse them)."""
    s, c = np.sin(th / 2), np.cos(th / 2)
    s3, c3 = np.sin(1.5 * th), np.cos(1.5 * th)
    a = 1.0 / np.sqrt(2.0 * math.pi * r)
    sig = np.empty((len(r), 2, 2))
    if mode == "I":
        sig[:, 0, 0] = a * c * (1 - s * s3)
        sig[:, 1, 1] = a * c * (1 + s * s3)
        sig[:, 0, 1] = a * c * s * c3
    elif mode == "II":
        sig[:, 0, 0] = -a * s * (2 + c * c3)
        sig[:, 1, 1] = a * s * c * c3
        sig[:, 0, 1] = a * c * (1 - s * s3)
    else:
        raise ValueError(f"mode must be 'I' or 'II', got {mode!r}")
    sig[:, 1, 0] = sig[:, 0, 1]
    return sig, s, c


def williams_stress(x: np.ndarray, mode: str) -> np.ndarray:
    """The stress (n, 2, 2) of :func:`williams` alone (it does not depend on E or nu), the same bits."""
    return _williams_stress(*polar(x), mode)[0]


def williams(x: np.ndarray, mode: str, E: float, nu: float):
    """Plane-stress Williams field of unit K (``mode`` ``"I"`` or ``"II"``) at ``x`` (n, 2), tip frame.

    Returns ``(sigma (n, 2, 2), du_dx1 (n, 2), eps (n, 2, 2))``."""
    r, th = polar(x)
    mu = E / (2.0 * (1.0 + nu))
    kap = (3.0 - nu) / (1.0 + nu)
    sig, s, c = _williams_stress(r, th, mode)
    if mode == "I":
        F = (c * (kap - 1 + 2 * s * s), s * (kap + 1 - 2 * c * c))
        dF = (-0.5 * s * (kap - 1 + 2 * s * s) + 2 * s * c * c, 0.5 * c * (kap + 1 - 2 * c * c) + 2 * c * s * s)
    else:
        F = (s * (kap + 1 + 2 * c * c), -c * (kap - 1 - 2 * s * s))
        dF = (0.5 * c * (kap + 1 + 2 * c * c) - 2 * c * s * s, 0.5 * s * (kap - 1 - 2 * s * s) + 2 * s * c * c)
    # u_i = A sqrt(r) F_i(theta), A = 1 / (2 mu sqrt(2 pi)); d/dx1 = cos(th) d/dr - sin(th)/r d/dth
    A = 1.0 / (2.0 * mu * math.sqrt(2.0 * math.pi))
    du = np.column_stack([A * (np.cos(th) * Fi / 2 - np.sin(th) * dFi) / np.sqrt(r) for Fi, dFi in zip(F, dF)])
    tr = sig[:, 0, 0] + sig[:, 1, 1]
    eps = ((1.0 + nu) * sig - nu * tr[:, None, None] * np.eye(2)) / E
    return sig, du, eps


def bending(x: np.ndarray, mode: int, E: float, nu: float, h: float):
    """Plate bending field of unit moment intensity (``mode`` 1 or 2) at ``x`` (n, 2), tip frame: the
    plane-stress analogue (module docstring).  Returns ``(M (n, 2, 2), dphi_dx1 (n, 2), kappa (n, 2, 2))``."""
    Ep = E * h**3 / 12.0
    sig, du, eps = williams(x, {1: "I", 2: "II"}[mode], Ep, nu)
    k = math.sqrt(math.pi)        # plane-stress factor of the analogue for K1 = 1
    return k * sig, k * du, k * eps


def transverse_shear(x: np.ndarray, E: float, nu: float, h: float, k_s: float):
    """Plate transverse-shear field of unit K3 at ``x`` (n, 2), tip frame (module docstring).
    Returns ``(Q (n, 2), dw_dx1 (n,), gamma (n, 2))``."""
    r, th = polar(x)
    mu_s = k_s * E / (2.0 * (1.0 + nu)) * h
    K = math.sqrt(math.pi)        # K_III of the analogue for K3 = 1
    a = K / np.sqrt(2.0 * math.pi * r)
    Q = np.column_stack([-a * np.sin(th / 2), a * np.cos(th / 2)])
    # w = (2 K / mu_s) sqrt(r / 2 pi) sin(th / 2): w_,1 = -K / (mu_s sqrt(2 pi r)) sin(th / 2) = Q_1 / mu_s
    return Q, Q[:, 0] / mu_s, Q / mu_s


def _zpow(r, th, p):
    """``z^p = r^p e^(i p theta)`` on the branch of :func:`polar`."""
    return r**p * np.exp(1j * p * th)


def transverse_shear_completed(x: np.ndarray, E: float, nu: float, h: float, k_s: float):
    """Plate transverse-shear field of unit K3 at ``x`` (n, 2), tip frame, completed by the next-order rotations and
    deflection that the Mindlin equations ask for (module docstring).  Returns ``(Q (n, 2), dw_dx1 (n,), gamma (n, 2),
    M (n, 2, 2), dphi_dx1 (n, 2), kappa (n, 2, 2), R (n, 2))``, ``R = M_ab,b - Q_a`` the residual of moment
    equilibrium (``Q_b,b = 0`` exactly)."""
    f = completed_shear_field(x, E, nu, h, k_s)
    return f["Q"], f["dw"][:, 0], f["gamma"], f["M"], f["dphi"][:, :, 0], f["kappa"], f["R"]


def completed_shear_field(x: np.ndarray, E: float, nu: float, h: float, k_s: float) -> dict:
    """The whole field of :func:`transverse_shear_completed` at ``x`` (n, 2): ``w`` (n,), ``phi`` (n, 2), ``dw`` (n, 2)
    = grad w, ``dphi`` (n, 2, 2) = phi_a,b, ``kappa``, ``M``, ``gamma``, ``Q``, ``R``."""
    r, th = polar(x)
    D = E * h**3 / (12.0 * (1.0 - nu**2))
    C = k_s * E / (2.0 * (1.0 + nu)) * h
    kap = (3.0 - nu) / (1.0 + nu)
    A = math.sqrt(2.0) * (3.0 + 5.0 * nu) / 30.0
    c1 = -math.sqrt(2.0) / 6.0 + kap * A / (1.0 - nu)
    c2 = math.sqrt(2.0) / 4.0 + 1.5 * A / (1.0 - nu)
    d0 = 2.0 / D * (c2 - 1.5 * c1)
    z12, z32, zm12 = _zpow(r, th, 0.5), _zpow(r, th, 1.5), _zpow(r, th, -0.5)
    z, zb12 = z12 * z12, np.conj(z12)
    Phi = 1j / D * (c1 * z32 + c2 * z * zb12)
    dz = 1j / D * (1.5 * c1 * z12 + c2 * zb12)                  # d Phi / dz
    dzb = 1j / D * (0.5 * c2 * z * np.conj(zm12))                # d Phi / d conj(z)
    Px, Py = dz + dzb, 1j * (dz - dzb)                          # Phi_,1 and Phi_,2
    phi = np.column_stack([Phi.real, Phi.imag])
    dphi = np.empty((len(r), 2, 2))                              # dphi[:, a, b] = phi_a,b
    dphi[:, 0, 0], dphi[:, 1, 0], dphi[:, 0, 1], dphi[:, 1, 1] = Px.real, Px.imag, Py.real, Py.imag
    kappa = 0.5 * (dphi + np.swapaxes(dphi, 1, 2))
    tr = kappa[:, 0, 0] + kappa[:, 1, 1]
    M = D * ((1.0 - nu) * kappa + nu * tr[:, None, None] * np.eye(2))
    # w0 = (sqrt(2)/C) Im z^(1/2), w1 = -(d0/6) r^2 Im z^(1/2): grad w = (2 Re, -2 Im) of dw/dz
    s = z12.imag
    dw0 = math.sqrt(2.0) / C * zm12 / 4j
    dw1 = -(d0 / 6.0) * (r * r * zm12 / 4j + s * np.conj(z))     # d(r^2 s)/dz = r^2 ds/dz + s conj(z)
    grad_w = np.column_stack([2.0 * (dw0 + dw1).real, -2.0 * (dw0 + dw1).imag])
    gam = grad_w + phi
    Q = C * gam
    R = -C * (np.column_stack([2.0 * dw1.real, -2.0 * dw1.imag]) + phi)
    w = (math.sqrt(2.0) / C - d0 / 6.0 * r * r) * s
    return {"w": w, "phi": phi, "dw": grad_w, "dphi": dphi, "kappa": kappa, "M": M, "gamma": gam, "Q": Q, "R": R}


def shift_probe(x: np.ndarray, mode: str, E: float, nu: float):
    """The plane-stress Williams term with ``sigma ~ r^(1/2)``, mode ``"I"`` or ``"II"``, at ``x`` (n, 2), tip
    frame: Westergaard's fields of ``Z = z^(1/2)`` with unit coefficient (mode I: ``sigma_11 = Re Z - x2 Im Z'``,
    ``sigma_22 = Re Z + x2 Im Z'``, ``sigma_12 = -x2 Re Z'``, ``2 mu u = ((kappa - 1)/2 Re Zb - x2 Im Z,
    (kappa + 1)/2 Im Zb - x2 Re Z)``; mode II: ``sigma_11 = 2 Im Z + x2 Re Z'``, ``sigma_22 = -x2 Re Z'``,
    ``sigma_12 = Re Z - x2 Im Z'``, ``2 mu u = ((kappa + 1)/2 Im Zb + x2 Re Z, -(kappa - 1)/2 Re Zb - x2 Im Z)``,
    ``Zb' = Z``); traction-free faces, regular at the tip.  With ``Z = z^(-1/2) K / sqrt(2 pi)`` the same
    formulas give :func:`williams`.  Returns ``(sigma (n, 2, 2), du_dx1 (n, 2), eps (n, 2, 2))``."""
    sig, Z, Zp = _probe_stress(x, mode)
    y = x[:, 1]
    mu = E / (2.0 * (1.0 + nu))
    kap = (3.0 - nu) / (1.0 + nu)
    du = np.empty((len(x), 2))
    if mode == "I":
        du[:, 0] = ((kap - 1) / 2 * Z.real - y * Zp.imag) / (2 * mu)
        du[:, 1] = ((kap + 1) / 2 * Z.imag - y * Zp.real) / (2 * mu)
    else:
        du[:, 0] = ((kap + 1) / 2 * Z.imag + y * Zp.real) / (2 * mu)
        du[:, 1] = (-(kap - 1) / 2 * Z.real - y * Zp.imag) / (2 * mu)
    tr = sig[:, 0, 0] + sig[:, 1, 1]
    eps = ((1.0 + nu) * sig - nu * tr[:, None, None] * np.eye(2)) / E
    return sig, du, eps


def _probe_stress(x: np.ndarray, mode: str):
    """The stress of :func:`shift_probe` (it does not depend on E or nu) with ``Z`` and ``Z'``."""
    r, th = polar(x)
    y = x[:, 1]
    p = 0.5
    Z = _zpow(r, th, p)
    Zp = p * r ** (p - 1.0) * np.exp(1j * (p - 1.0) * th)
    sig = np.empty((len(r), 2, 2))
    if mode == "I":
        sig[:, 0, 0] = Z.real - y * Zp.imag
        sig[:, 1, 1] = Z.real + y * Zp.imag
        sig[:, 0, 1] = -y * Zp.real
    elif mode == "II":
        sig[:, 0, 0] = 2 * Z.imag + y * Zp.real
        sig[:, 1, 1] = -y * Zp.real
        sig[:, 0, 1] = Z.real - y * Zp.imag
    else:
        raise ValueError(f"mode must be 'I' or 'II', got {mode!r}")
    sig[:, 1, 0] = sig[:, 0, 1]
    return sig, Z, Zp


def probe_stress(x: np.ndarray, mode: str) -> np.ndarray:
    """The stress (n, 2, 2) of :func:`shift_probe` alone, the same bits."""
    return _probe_stress(x, mode)[0]


def bending_probe(x: np.ndarray, mode: int, E: float, nu: float, h: float):
    """The plate analogue of :func:`shift_probe` (``mode`` 1 or 2: the ``r^(1/2)`` term of the plane-stress analogue,
    ``M <-> sigma``, ``phi <-> u``, ``E -> E h^3 / 12``, unit coefficient of ``Z = z^(1/2)`` in moment units).
    Its bending interaction integral (with the equilibrium term ``Q_a phi^probe_a,1 q``, like :func:`bending`) picks
    out the ``z^(-3/2)`` term of the actual moments: ``I = 4 pi c / (E h^3 / 12)`` for the coefficient ``c``, which
    a field of moment intensity K1 centred ``d`` ahead carries as ``c = sqrt(pi) K1 d / (2 sqrt(2 pi))``
    (:func:`pd_implicit.post.fracture.plate_tip_shift`).  Returns ``(M (n, 2, 2), dphi_dx1 (n, 2), kappa (n, 2, 2))``."""
    return shift_probe(x, {1: "I", 2: "II"}[mode], E * h**3 / 12.0, nu)
