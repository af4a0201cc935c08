"""The uniform field along a crack (the T-stress and its plate analogue, the T-moment), fitted and removed.

A uniform stress ``sigma_11 = T`` along the crack (x1 along the direction of growth), with no other component, leaves
the crack faces free (``sigma . e2 = 0``) and is regular at the tip.  For any such field ``u_T`` (membrane: ``N = h T
e1 e1``; plate: ``M = T e1 e1``, ``Q = 0``, curvature ``kappa = (e1 e1 - nu e2 e2) T / (D (1 - nu^2))``, rotations
``kappa (x - tip)``, ``grad w = -kappa (x - tip)`` so that the shear strain is zero) the J-integral of the actual field
``u`` and of ``u - u_T`` are equal in the continuum, with the domain term of a transverse pressure taken on
``w - w_T``: ``J(u_T) = 0`` (its integrand is constant, and ``int grad q = 0`` over a domain cut by a crack), and the
interaction of ``u`` with ``u_T`` is path independent (both solve the plate, or plane-stress, equations with free
faces; the pressure's share cancels against the domain term on ``w_T``) with a crack-tip limit of zero (``r^(-1/2)``
against ``r^0`` on a contour of length ``2 pi r``).  The interaction integrals with the singular auxiliary fields do
not see ``u_T`` either, by the same limit.  On the discrete fields they do: the quadrature of a large uniform part
against the singular fields leaves a residue of the order of the uniform part itself, which is what made the EDI of
a crack parallel to the bending stress vary by 10 % over the domains (docs/fracture.md).  So
:func:`pd_implicit.post.fracture.fracture_parameters` removes the fitted uniform field before it integrates
(``remove_uniform=True``, the default); any ``T`` is right in the continuum, the fitted one makes the residue small.

The fit (:func:`fit_uniform`): least squares of the tip-frame stress (or moment) components of the domain's points
on the crack-tip field of both modes (unit factors), the next term of both modes (``r^(1/2)``) and the uniform
``T``.  It is a by-product, reported per domain as ``T_membrane`` (a stress) and ``T_plate`` (a moment per length):
on an inclined crack under uniaxial tension (a = 12.5 spacings) the membrane value is within 1.2 % of the infinite
plate's ``-s cos 2b`` at 75 degrees and within 0.08 s of its zero at 45 degrees; the plate value is the near-tip
analogue's coefficient, which for a plate of a few thicknesses is not the remote moment along the crack.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import auxiliary as aux
from .resultants import Kinematics


def _components(S: np.ndarray) -> np.ndarray:
    """The 11, 22, 12 components of (n, 2, 2) tensors stacked into one vector of length 3 n."""
    return np.concatenate([S[:, 0, 0], S[:, 1, 1], S[:, 0, 1]])


def fit_uniform(x: np.ndarray, S_local: np.ndarray, basis) -> float:
    """The uniform ``S_11`` of the least-squares fit of ``S_local`` (n, 2, 2, tip frame, at the tip-frame points
    ``x``) by the fields ``basis`` (callables of ``x`` returning (n, 2, 2)) and the uniform ``e1 e1``; 0 when the fit
    is not defined (fewer equations than unknowns, or a result that is not finite)."""
    n = len(x)
    if 3 * n < len(basis) + 1:
        return 0.0
    cols = [_components(f(x)) for f in basis]
    cols.append(np.concatenate([np.ones(n), np.zeros(2 * n)]))
    A = np.column_stack(cols)
    b = _components(S_local)
    ok = np.isfinite(b)
    coef = np.linalg.lstsq(A[ok], b[ok], rcond=None)[0]
    T = float(coef[-1])
    return T if math.isfinite(T) else 0.0


def _basis(x: np.ndarray, plate: bool, stresses=None) -> list:
    """The fits' fields as callables: Williams' stresses of modes I, II (times sqrt(pi) for the plate: the moments
    of :func:`pd_implicit.post.auxiliary.bending`) and the ``r^(1/2)`` terms (``shift_probe``, ``bending_probe``),
    none of which depends on E or nu; ``stresses``: the four unscaled fields at ``x``, when already evaluated."""
    if stresses is None:
        stresses = basis_stresses(x)
    fields = [math.sqrt(math.pi) * S if plate and n < 2 else S for n, S in enumerate(stresses)]
    return [lambda y, S=S: S for S in fields]


def basis_stresses(x: np.ndarray) -> list:
    """Williams' stresses of modes I and II and the ``r^(1/2)`` terms of modes I and II at ``x`` (unit factors):
    what both fits need, evaluated once (:func:`pd_implicit.post.fracture` shares them between the two)."""
    return [aux.williams_stress(x, "I"), aux.williams_stress(x, "II"), aux.probe_stress(x, "I"),
            aux.probe_stress(x, "II")]


def plate_uniform(x: np.ndarray, M_local: np.ndarray, E: float, nu: float, h: float, stresses=None) -> float:
    """``T_plate``: the uniform moment along the crack, fitted with the plate's bending fields (modes 1, 2) and their
    ``r^(1/2)`` terms (:func:`pd_implicit.post.auxiliary.bending`, ``bending_probe``); ``stresses``: as
    :func:`basis_stresses`, when already evaluated at ``x``."""
    return fit_uniform(x, M_local, _basis(x, True, stresses))


def membrane_uniform(x: np.ndarray, sigma_local: np.ndarray, E: float, nu: float, stresses=None) -> float:
    """``T_membrane``: the T-stress, fitted with Williams' fields (modes I, II) and their ``r^(1/2)`` terms
    (:func:`pd_implicit.post.auxiliary.williams`, ``shift_probe``); ``stresses``: as :func:`plate_uniform`."""
    return fit_uniform(x, sigma_local, _basis(x, False, stresses))


def without_uniform(kin: Kinematics, points: np.ndarray, tip, R: np.ndarray, T_plate: float, T_membrane: float, *,
                    E: float, nu: float, h: float) -> Kinematics:
    """``kin`` (at ``points``, any subset of the plate's) minus the uniform fields of ``T_plate`` and ``T_membrane``
    along ``R[0]`` (module docstring); the shear strain and force, and the gradients the resultants do not use
    (``grad``, ``phi``), are kept."""
    e1, e2 = R[0], R[1]
    D = E * h**3 / (12.0 * (1.0 - nu**2))
    shape = np.outer(e1, e1) - nu * np.outer(e2, e2)
    kap = T_plate / (D * (1.0 - nu**2)) * shape              # the uniform curvature of M = T_plate e1 e1
    eps = T_membrane / E * shape                             # the uniform strain of N = h T_membrane e1 e1
    MT = T_plate * np.outer(e1, e1)
    NT = h * T_membrane * np.outer(e1, e1)
    dwT = -(np.asarray(points, dtype=float) - np.asarray(tip, dtype=float)) @ kap.T   # grad w_T = -phi_T
    # W = (M : grad phi + Q . gamma) / 2 of the difference: W - M : kappa_T + M_T : kappa_T / 2 (M : kappa_T =
    # M_T : kappa by the symmetric constitutive law), and the same for the membrane
    W_p = kin.W_plate - np.einsum("nab,ab->n", kin.M, kap) + 0.5 * float(np.sum(MT * kap))
    W_m = kin.W_membrane - np.einsum("nab,ab->n", kin.N, eps) + 0.5 * float(np.sum(NT * eps))
    return dataclasses.replace(kin, M=kin.M - MT, dphi=kin.dphi - kap, dw=kin.dw - dwT, N=kin.N - NT,
                               du=kin.du - eps, W_plate=W_p, W_membrane=W_m)


def subset(kin: Kinematics, idx: np.ndarray) -> Kinematics:
    """The kinematics of the points ``idx`` only."""
    return Kinematics(**{f.name: getattr(kin, f.name)[idx] for f in dataclasses.fields(kin)})
