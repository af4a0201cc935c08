"""Stress resultants of the Mindlin plate and the membrane from the nonlocal gradient (model-notes section 5).

Rotations for post-processing: ``phi_x = theta_y``, ``phi_y = -theta_x`` (then the thin limit gives
``gamma = 0``).  With ``D = E h^3 / (12 (1 - nu^2))``, ``G = E / (2 (1 + nu))``::

    kappa_ab = (phi_a,b + phi_b,a) / 2              gamma_b = reconstructed from the bonds' shear strains
    M_ab = D [(1 - nu) kappa_ab + nu kappa_gg delta_ab]
    Q_b  = k_s G h gamma_b     (k_s: the energy's, scaled by the shear stabilisation; see result_kinematics)
    eps_ab = (u_a,b + u_b,a) / 2                    N_ab = E h / (1 - nu^2) [(1 - nu) eps_ab + nu eps_gg delta_ab]

The transverse shear strain is not ``grad w + phi`` at the point but the nonlocal reconstruction of the
bonds' own shear strains ``gamma_kj = (w_j - w_k)/xi + (phi_k + phi_j) . e / 2``
(:func:`pd_implicit.post.gradient.bond_shear_strain`): the two differ by ``(phibar - phi_k)/2``, a neighbour
average of order ``delta^2 lap(phi)``, which the shear stiffness ``k_s G h`` magnifies against the bending
stiffness by ``(delta/h)^2``.  Measured on the seed's central crack, 80 x 80, against the energy release
rate of two solves (``validation/thin_plates.py``): with ``grad w + phi`` the EDI K1 was 17 % low at
h/dx = 1 and negative at h/dx = 0.5; with the bond strains it is within 0.2 % at h/dx >= 1 and 2.7 % at
h/dx = 0.2.

Strain energy densities per unit area (seed Eq. 36 and its membrane counterpart)::

    W_plate    = (M_ab phi_a,b + Q_b gamma_b) / 2
    W_membrane = N_ab u_a,b / 2

:func:`resultant_fields` gives these per plate point (for export); :func:`kinematics` the gradients
the J-integral needs.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.constants import SHEAR_SECOND_DIFFERENCE, effective_shear_correction, scene_second_difference
from .gradient import bond_shear_strain, nonlocal_gradient, shape_inverse

#: names of the fields :func:`resultant_fields` returns
FIELD_NAMES = ("M_xx", "M_yy", "M_xy", "Q_x", "Q_y", "N_xx", "N_yy", "N_xy",
               "W_plate", "W_membrane", "W")


@dataclass
class Kinematics:
    """Gradients and resultants at the plate points (all arrays (n_real, ...))."""

    grad: np.ndarray      # (n, 5, 2): d(u, v, w, theta_x, theta_y)/d(x, y)
    phi: np.ndarray       # (n, 2): phi_x, phi_y
    dphi: np.ndarray      # (n, 2, 2): dphi[a, b] = phi_a,b
    dw: np.ndarray        # (n, 2)
    du: np.ndarray        # (n, 2, 2): du[a, b] = u_a,b
    M: np.ndarray         # (n, 2, 2)
    Q: np.ndarray         # (n, 2)
    N: np.ndarray         # (n, 2, 2)
    W_plate: np.ndarray   # (n,)
    W_membrane: np.ndarray


SHEAR_MEASURES = ("bond", "pointwise")


def kinematics(grid, u: np.ndarray, E: float, nu: float, k_s: float, *, shear: str = "bond",
               rows=None, second_difference: float = SHEAR_SECOND_DIFFERENCE) -> Kinematics:
    """Nonlocal gradients of the solution ``u`` (n_real, 5) and the resultants built from them.

    ``shear``: ``"bond"`` (default, the bonds' own shear strains, see the module docstring) or
    ``"pointwise"`` (``grad w + phi``, kept to measure the difference).  ``rows``: only at these plate points
    (every array then has ``len(rows)`` rows, in that order): each point's value is computed from its own family
    as on the whole plate, the same bits (the fracture parameters need the points near the tips only)."""
    if shear not in SHEAR_MEASURES:
        raise ValueError(f"shear must be one of {SHEAR_MEASURES}, got {shear!r}")
    u = np.asarray(u, dtype=float)
    if u.shape != (grid.n_real, 5):
        raise ValueError(f"u must have shape ({grid.n_real}, 5), got {u.shape}")
    h = grid.h
    Kinv, ok = shape_inverse(grid, rows)
    g = nonlocal_gradient(grid, u, Kinv=Kinv, rows=rows)  # (n, 5, 2)
    g[~ok] = np.nan
    gam = bond_shear_strain(grid, u, Kinv=Kinv, rows=rows, second_difference=second_difference) if shear == "bond" else None
    if rows is not None:
        g, u = g[rows], u[rows]
        gam = gam[rows] if gam is not None else None
        ok = ok[rows]
    phi = np.column_stack([u[:, 4], -u[:, 3]])
    dphi = np.stack([g[:, 4, :], -g[:, 3, :]], axis=1)    # phi_a,b
    dw = g[:, 2, :]
    du = g[:, 0:2, :]
    eye = np.eye(2)
    D = E * h**3 / (12.0 * (1.0 - nu**2))
    kap = 0.5 * (dphi + np.swapaxes(dphi, 1, 2))
    trk = kap[:, 0, 0] + kap[:, 1, 1]
    M = D * ((1.0 - nu) * kap + nu * trk[:, None, None] * eye)
    G = E / (2.0 * (1.0 + nu))
    gam = gam if shear == "bond" else dw + phi
    gam[~ok] = np.nan
    Q = k_s * G * h * gam
    eps = 0.5 * (du + np.swapaxes(du, 1, 2))
    tre = eps[:, 0, 0] + eps[:, 1, 1]
    N = E * h / (1.0 - nu**2) * ((1.0 - nu) * eps + nu * tre[:, None, None] * eye)
    W_p = 0.5 * (np.einsum("nab,nab->n", M, dphi) + np.einsum("nb,nb->n", Q, gam))
    W_m = 0.5 * np.einsum("nab,nab->n", N, du)
    return Kinematics(grad=g, phi=phi, dphi=dphi, dw=dw, du=du, M=M, Q=Q, N=N, W_plate=W_p, W_membrane=W_m)


def scene_kinematics(scene, grid, u: np.ndarray, *, shear: str = "bond", rows=None) -> Kinematics:
    """:func:`kinematics` of a solution ``u`` on ``grid`` (the whole plate's or a reduced one) with the scene's
    material and the shear correction the energy carries (:func:`pd_implicit.core.constants.effective_shear_correction`:
    k_s times the stabilisation factor min(1, h^2 / (alpha dx^2))), so that the EDI matches this energy."""
    mat = scene.material
    return kinematics(grid, u, mat.E, mat.nu, effective_shear_correction(scene), shear=shear, rows=rows,
                      second_difference=scene_second_difference(scene))


def result_kinematics(result, *, shear: str = "bond") -> Kinematics:
    """:func:`scene_kinematics` of a result's whole plate, computed afresh; a :class:`pd_implicit.pipeline.Result`
    keeps the default one as ``result.kinematics``."""
    return scene_kinematics(result.scene, result.grid, result.u, shear=shear)


def resultant_fields(result) -> dict[str, np.ndarray]:
    """Per plate point: M_xx, M_yy, M_xy, Q_x, Q_y, N_xx, N_yy, N_xy and the strain energy densities
    W_plate, W_membrane, W (per unit area), each an (n_real,) array; see the module docstring.

    Points whose shape tensor is singular (a point isolated by cracks) get NaN.  Uses the result's own
    kinematics (computed once per result).
    """
    k = result.kinematics
    return {
        "M_xx": k.M[:, 0, 0].copy(), "M_yy": k.M[:, 1, 1].copy(), "M_xy": k.M[:, 0, 1].copy(),
        "Q_x": k.Q[:, 0].copy(), "Q_y": k.Q[:, 1].copy(),
        "N_xx": k.N[:, 0, 0].copy(), "N_yy": k.N[:, 1, 1].copy(), "N_xy": k.N[:, 0, 1].copy(),
        "W_plate": k.W_plate, "W_membrane": k.W_membrane, "W": k.W_plate + k.W_membrane,
    }
