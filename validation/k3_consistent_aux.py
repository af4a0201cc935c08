"""Prototype (issue 28, 2026-12-25): K3 with a mode-3 auxiliary field that solves the Mindlin equations to the next order.

The package's mode-3 auxiliary field (pd_implicit.post.auxiliary.transverse_shear) is the anti-plane term
``w0 = sqrt(2) / C sqrt(r) sin(theta / 2)`` alone (C = k_s G h, unit K3): it violates moment equilibrium by
``-Q^aux`` ~ r^(-1/2), and the interaction integral carries ``-Q^aux_a phi_a,1 q``, about 5 K3 on the 4.4 plate and
carried by the points near the tip.  Here the field is completed by the rotations that moment equilibrium asks for:

* ``phi1 = grad psi + phi_h``, ``psi = C / (6 D) r^2 w0`` (so that ``M_ab,b(grad psi) = D grad lap psi = C grad w0``),
  ``phi_h`` the plane-stress Kolosov field ``2 mu_b phi_h = kappa f - z conj(f') - conj(g)``, ``f = i a z^(3/2)``,
  ``g = i b z^(3/2)`` (mu_b = D (1 - nu) / 2, kappa = (3 - nu)/(1 + nu)), with ``(a, b)`` on the line that makes the
  faces free of moments (``M_tt = M_rt = 0`` at theta = +-pi; one real condition, M_rt vanishes for every a, b);
* ``w1 = -(r^2 / 6) div phi1`` (``lap w1 = -div phi1``, so ``div Q^aux = 0`` exactly; ``Q_n = 0`` on the faces holds
  for every a, b);
* ``Q^aux = C (grad(w0 + w1) + phi1)``, ``M^aux = M(phi1)``; the residual of moment equilibrium is
  ``R = -C (grad w1 + phi1)`` ~ r^(3/2), so the interaction integral of the full Mindlin pair
  ``[M^aux phi_,1 + M phi^aux_,1 - M kappa^aux d_1b + Q^aux w_,1 + Q w^aux_,1 - Q gamma^aux d_1b] q_,b
  + [R_a phi_a,1 - p w^aux_,1] q`` has no term that the tip dominates.
The line of (a, b) leaves one free parameter: the traction-free z^(1/2) bending mode (the mode-2 tip probe), which
pairs with the z^(-3/2) content of the actual bending field, zero in the continuum, nonzero where the discrete field's
mode-2 tip is not on the nominal one.  Printed: raw K3 (mean of both tips and the default domains) of the package's
field and of the completed one for several points of that line, on the nominal tip and on the mode-2 tip found
(``tip_shift_2``), against the infinite plate's computed reference.

    PYTHONPATH=$PWD python3 validation/k3_consistent_aux.py [--spacings 0.04 0.02] [--angle 45]
"""
from __future__ import annotations

import argparse
import math

import numpy as np

import pd_implicit.post.fracture as fr
import pd_implicit.post.interaction as inter
from pd_implicit.core.constants import effective_shear_correction
from pd_implicit.pipeline import run
from pd_implicit.post import auxiliary as aux
from pd_implicit.scene import load_scene_text
from pd_implicit.verification.case import Point
from pd_implicit.verification.cases.mixed import _ref_pmfe, _scene_pmfe


def zp(r, t, p):
    return r**p * np.exp(1j * p * t)


def completed_field(r, t, nu, D, C, a, b):
    """phi1 (n, 2), dphi1 (n, 2, 2) [a, b] = phi_a,b, grad(w0 + w1) (n, 2), grad w0 (n, 2) of the completed field."""
    A0 = math.sqrt(2.0) / C
    beta = C * A0 / (6.0 * D)
    mub, kap = D * (1.0 - nu) / 2.0, (3.0 - nu) / (1.0 + nu)
    al, bp = 1j * a, 1j * b
    z12, z32, z, zm12 = zp(r, t, .5), zp(r, t, 1.5), zp(r, t, 1.), zp(r, t, -.5)
    zb12, zb32, zbm12, zb = np.conj(z12), np.conj(z32), np.conj(zm12), np.conj(z)
    m2 = 2.0 * mub
    Phi = (beta / 1j) * (z32 - 1.5 * z * zb12) + (kap * al * z32 - 1.5 * np.conj(al) * z * zb12 - np.conj(bp) * zb32) / m2
    dz = (beta / 1j) * 1.5 * (z12 - zb12) + (1.5 * kap * al * z12 - 1.5 * np.conj(al) * zb12) / m2
    dzb = (beta / 1j) * (-0.75 * z * zbm12) + (-0.75 * np.conj(al) * z * zbm12 - 1.5 * np.conj(bp) * zb12) / m2
    Px, Py = dz + dzb, 1j * (dz - dzb)
    phi = np.stack([Phi.real, Phi.imag], -1)
    dphi = np.stack([np.stack([Px.real, Py.real], -1), np.stack([Px.imag, Py.imag], -1)], -2)
    G = -6j * beta + 1.5 * (kap - 1.0) * al / mub            # div phi1 = Re(G z^(1/2))
    dw0 = A0 * zm12 / 4j
    dw1 = -(1.5 * G * z12 * zb + np.conj(G) * zb32) / 12.0
    grad = lambda c: np.stack([2 * c.real, -2 * c.imag], -1)  # noqa: E731  (w real: w_,x - i w_,y = 2 dw/dz)
    return phi, dphi, grad(dw0 + dw1), grad(dw0)


def moments(dphi, nu, D):
    k = 0.5 * (dphi + np.swapaxes(dphi, -1, -2))
    tr = k[..., 0, 0] + k[..., 1, 1]
    return D * ((1.0 - nu) * k + nu * tr[..., None, None] * np.eye(2)), k


def face_line(nu, D, C):
    """(p0, e): the (a, b) with moment-free faces are p0 + s e (p0 the least-norm one, e a unit vector)."""
    def mtt(a, b):
        _, dphi, _, _ = completed_field(np.array([0.3]), np.array([math.pi]), nu, D, C, a, b)
        n = np.array([0.0, -1.0])
        return n @ moments(dphi, nu, D)[0][0] @ n
    f0 = mtt(0.0, 0.0)
    ga, gb = mtt(1.0, 0.0) - f0, mtt(0.0, 1.0) - f0
    return -f0 * np.array([ga, gb]) / (ga * ga + gb * gb), np.array([-gb, ga]) / math.hypot(ga, gb)


def k3_completed(kin, points, area, tip, direction, weights, E, nu, h, k_s, pressure, ab):
    R = inter._frame(direction)
    dom = inter._Domain(kin, points, area, np.asarray(tip, float), R, weights)
    sel, x = dom.at(0.0)
    D, C = E * h**3 / (12.0 * (1.0 - nu**2)), k_s * E / (2.0 * (1.0 + nu)) * h
    phi, g, dw, dw0 = completed_field(*aux.polar(x), nu, D, C, *ab)
    Ma, kap = moments(g, nu, D)
    gam = dw + phi
    Qa = C * gam
    Rres = -(Qa - C * dw0)
    M, dphi1, Q, dw1, dq, q = (dom.take(k, sel) for k in ("M", "dphi1", "Q", "dw1", "dq", "q"))
    P = np.einsum("nab,na->nb", Ma, dphi1) + np.einsum("nab,na->nb", M, g[:, :, 0])
    P[:, 0] -= np.einsum("nab,nab->n", M, kap)
    P += Qa * dw1[:, None] + Q * dw[:, 0:1]
    P[:, 0] -= np.einsum("nb,nb->n", Q, gam)
    val = float(np.einsum("nb,nb->", P, dq)) * area + float(np.sum(np.einsum("na,na->n", Rres, dphi1) * q)) * area
    if np.any(pressure):
        val -= float(np.sum(inter._at(pressure, dom.idx if sel is None else dom.idx[sel]) * dw[:, 0] * q)) * area
    return C * val / math.pi


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.04, 0.02])
    ap.add_argument("--angle", type=float, default=45.0)
    args = ap.parse_args(argv)
    orig = inter.interaction
    mode = {"ab": None, "shift": False}

    def patched(kin, points, area, tip, direction, weights, *, E, nu, h, k_s, pressure=0.0, **kw):
        out = orig(kin, points, area, tip, direction, weights, E=E, nu=nu, h=h, k_s=k_s, pressure=pressure, **kw)
        if mode["ab"] is not None:
            t = np.asarray(tip, float) + (out["tip_shift_2"] if mode["shift"] else 0.0) * np.asarray(direction, float)
            out["K3"] = k3_completed(kin, points, area, t, direction, weights, E, nu, h, k_s, pressure, mode["ab"])
        return out

    fr.interaction = patched
    ref = _ref_pmfe(Point("K3", args.angle, {}))[0]
    print(f"reference K3 / (M sqrt a) = {ref:.5f} (infinite plate, computed: MITC4 FE, reissner_twist_fe.csv)")
    for dx in args.spacings:
        res = run(load_scene_text(_scene_pmfe(spacing=dx, domains=None, angle_deg=args.angle)))
        mat = res.scene.material
        D = mat.E * res.grid.h**3 / (12.0 * (1.0 - mat.nu**2))
        C = effective_shear_correction(res.scene) * mat.E / (2.0 * (1.0 + mat.nu)) * res.grid.h
        p0, e = face_line(mat.nu, D, C)
        s0 = float(np.linalg.norm(p0))
        variants = [("package's field", None, False)]
        for shift in (False, True):
            where = 'mode-2 tip' if shift else 'nominal tip'
            for s in (-1.0, -0.3, 0.0, 0.3, 1.0):
                variants.append((f"completed, s = {s:+.1f} |p0|, {where}", tuple(p0 + s * s0 * e), shift))
            for name, k in (("f alone (the package's)", 1), ("g alone", 0)):    # b = 0 or a = 0 on the line
                variants.append((f"completed, {name}, {where}", tuple(p0 - p0[k] / e[k] * e), shift))
        for name, ab, shift in variants:
            mode["ab"], mode["shift"] = ab, shift
            k3 = np.mean([np.mean(np.array(t.K3) / np.array(t.plate_scale)) for t in fr.fracture_parameters(res)])
            k3 /= math.sqrt(0.5)
            print(f"dx {dx:g}, {args.angle:g} deg, {name:38s}: raw K3 {k3:+.5f} ({k3 / ref - 1:+.1%})", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
