"""Nonlocal deformation gradient (seed Eqs. 29-34) over the intact bonds of each plate point.

For a plate point k with family H_k (only intact bonds: the family arrays of the grid already omit
bonds cut by cracks)::

    K_k      = [ sum_j w_kj  xi_kj (x) xi_kj  V_j ]^-1            (shape tensor, Eq. 34)
    grad f_k = [ sum_j w_kj (f_j - f_k) xi_kj V_j ] K_k            (Eq. 33)

with ``xi_kj = x_j - x_k``, influence ``w = (delta/|xi|)^2`` and ``V_j = h dx^2 upsilon_kj``
(the volume-corrected neighbour volume of the discretization).  The operator reproduces the gradient of
any linear field exactly wherever K_k is invertible, whatever the family's shape (interior points,
edge points, points whose family a crack truncates).

Neighbours in the fictitious layers lend the values the boundary map gives them
(``f_ghost = sign * f[rep]``, zero for a fixed ghost), exactly as in the energy.

Public functions validate their inputs and call private Numba kernels.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ..core.grid import Grid


@nb.njit(cache=True)
def _shape_inverse(n_real, x, fam_ptr, fam_j, fam_off, o_xi, o_vol, delta):
    """(n_real, 2, 2) inverse shape tensors and a flag for singular ones."""
    Kinv = np.zeros((n_real, 2, 2))
    ok = np.ones(n_real, dtype=np.bool_)
    for k in range(n_real):
        a = 0.0
        b = 0.0
        c = 0.0
        for t in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[t]
            o = fam_off[t]
            w = (delta / o_xi[o]) ** 2 * o_vol[o]
            ex = x[j, 0] - x[k, 0]
            ey = x[j, 1] - x[k, 1]
            a += w * ex * ex
            b += w * ex * ey
            c += w * ey * ey
        det = a * c - b * b
        scale = a * c
        if scale <= 0.0 or det <= 1e-10 * scale:
            ok[k] = False
            continue
        Kinv[k, 0, 0] = c / det
        Kinv[k, 0, 1] = -b / det
        Kinv[k, 1, 0] = -b / det
        Kinv[k, 1, 1] = a / det
    return Kinv, ok


@nb.njit(cache=True)
def _gradient(f, n_real, x, rep, sgn, fam_ptr, fam_j, fam_off, o_xi, o_vol, delta, Kinv):
    """grad of nf fields f (n_real, nf), sgn (n_all, nf): out (n_real, nf, 2)."""
    nf = f.shape[1]
    out = np.zeros((n_real, nf, 2))
    acc = np.zeros((nf, 2))
    for k in range(n_real):
        for i in range(nf):
            acc[i, 0] = 0.0
            acc[i, 1] = 0.0
        for t in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[t]
            o = fam_off[t]
            w = (delta / o_xi[o]) ** 2 * o_vol[o]
            ex = x[j, 0] - x[k, 0]
            ey = x[j, 1] - x[k, 1]
            r = rep[j]
            for i in range(nf):
                fj = sgn[j, i] * f[r, i] if r >= 0 else 0.0
                df = w * (fj - f[k, i])
                acc[i, 0] += df * ex
                acc[i, 1] += df * ey
        for i in range(nf):
            out[k, i, 0] = acc[i, 0] * Kinv[k, 0, 0] + acc[i, 1] * Kinv[k, 1, 0]
            out[k, i, 1] = acc[i, 0] * Kinv[k, 0, 1] + acc[i, 1] * Kinv[k, 1, 1]
    return out


def _as_fields(fields, n: int, name: str):
    """Validated (n, nf) float array and whether a single (n,) field was given."""
    f = np.asarray(fields, dtype=float)
    single = f.ndim == 1
    if single:
        f = f[:, None]
    if f.ndim != 2 or f.shape[0] != n:
        raise ValueError(f"fields must have shape ({name}={n}, nf), got {np.shape(fields)}")
    if not np.all(np.isfinite(f)):
        raise ValueError("fields must be finite")
    return f, single


def shape_inverse(grid: Grid):
    """Inverse shape tensors (n_real, 2, 2) and a boolean mask of the points where it exists."""
    return _shape_inverse(grid.n_real, np.ascontiguousarray(grid.x), grid.fam_ptr, grid.fam_j, grid.fam_off,
                          grid.off_xi, grid.off_vol, float(grid.delta))


def nonlocal_gradient(grid: Grid, fields: np.ndarray, signs: np.ndarray | None = None, *,
                      Kinv: np.ndarray | None = None) -> np.ndarray:
    """Nonlocal gradient of point fields.

    ``fields``: (n_real,) or (n_real, nf) values at the plate points.  ``signs``: (n_all, nf) boundary-map
    signs of the fields in the fictitious layers (default: the grid's signs when nf == 5, i.e. the
    five DOF components ``u, v, w, theta_x, theta_y``; otherwise +1, an even extension).
    Returns (n_real, 2) or (n_real, nf, 2): ``out[k, i, b] = d f_i / d x_b`` at point k.
    Points whose shape tensor is singular (fewer than two independent bond directions) get NaN.
    """
    f, single = _as_fields(fields, grid.n_real, "n_real")
    nf = f.shape[1]
    if signs is None:
        signs = grid.sign if nf == 5 else np.ones((grid.n_all, nf))
    signs = np.ascontiguousarray(signs, dtype=float)
    if signs.shape != (grid.n_all, nf):
        raise ValueError(f"signs must have shape ({grid.n_all}, {nf}), got {signs.shape}")
    if Kinv is None:
        Kinv, ok = shape_inverse(grid)
    else:
        ok = np.ones(grid.n_real, dtype=bool)
    out = _gradient(np.ascontiguousarray(f), grid.n_real, np.ascontiguousarray(grid.x), grid.rep, signs,
                    grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi, grid.off_vol, float(grid.delta), Kinv)
    out[~ok] = np.nan
    return out[:, 0, :] if single else out


def nonlocal_gradient_of_positions(grid: Grid, fields_all: np.ndarray, *, Kinv: np.ndarray | None = None) -> np.ndarray:
    """Nonlocal gradient at the plate points of a field given at *every* point (``n_all``, ghosts included),
    each point with its own value (no boundary map): for fields defined by position, such as the
    weight q of the domain integral.  Returns (n_real, 2) or (n_real, nf, 2)."""
    f, single = _as_fields(fields_all, grid.n_all, "n_all")
    if Kinv is None:
        Kinv, ok = shape_inverse(grid)
    else:
        ok = np.ones(grid.n_real, dtype=bool)
    ident = np.arange(grid.n_all, dtype=np.int64)
    out = _gradient(np.ascontiguousarray(f), grid.n_real, np.ascontiguousarray(grid.x), ident,
                    np.ones((grid.n_all, f.shape[1])), grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi,
                    grid.off_vol, float(grid.delta), Kinv)
    out[~ok] = np.nan
    return out[:, 0, :] if single else out


@nb.njit(cache=True)
def _bond_shear(u, n_real, x, rep, sgn, fam_ptr, fam_j, fam_off, o_xi, o_vol, delta, Kinv):
    """(n_real, 2) nonlocal reconstruction of the bonds' own shear strains (see :func:`bond_shear_strain`)."""
    out = np.zeros((n_real, 2))
    for k in range(n_real):
        ax = 0.0
        ay = 0.0
        wk = u[k, 2]
        pxk = u[k, 4]        # phi_x = theta_y
        pyk = -u[k, 3]       # phi_y = -theta_x
        for t in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[t]
            o = fam_off[t]
            wgt = (delta / o_xi[o]) ** 2 * o_vol[o]
            ex = x[j, 0] - x[k, 0]
            ey = x[j, 1] - x[k, 1]
            r = rep[j]
            if r >= 0:
                wj = sgn[j, 2] * u[r, 2]
                pxj = sgn[j, 4] * u[r, 4]
                pyj = -sgn[j, 3] * u[r, 3]
            else:
                wj = 0.0
                pxj = 0.0
                pyj = 0.0
            # xi * gamma_kj = (w_j - w_k) + xi . (phi_k + phi_j) / 2
            g = wgt * ((wj - wk) + 0.5 * (ex * (pxk + pxj) + ey * (pyk + pyj)))
            ax += g * ex
            ay += g * ey
        out[k, 0] = ax * Kinv[k, 0, 0] + ay * Kinv[k, 1, 0]
        out[k, 1] = ax * Kinv[k, 0, 1] + ay * Kinv[k, 1, 1]
    return out


def bond_shear_strain(grid: Grid, u: np.ndarray, *, Kinv: np.ndarray | None = None) -> np.ndarray:
    """Transverse shear strain ``gamma_b`` (n_real, 2) reconstructed from the bonds' own shear strains.

    The model's shear energy sees, per intact bond, ``gamma_kj = (w_j - w_k)/xi + (phi_k + phi_j) . e / 2``
    (model-notes section 1 with ``phi = (theta_y, -theta_x)``); this returns
    ``gamma_k = K_k sum_j w_kj xi_kj (xi gamma_kj) V_j``, the nonlocal-gradient formula applied to the bond
    quantity ``xi gamma_kj`` (exact for any uniform shear).  It differs from ``grad w + phi_k`` by the
    neighbour average of phi, a term of order ``delta^2 lap(phi)`` that the shear stiffness magnifies by
    ``(delta/h)^2`` in thin plates; the shear force built from it is the one the discrete model carries.
    ``u``: (n_real, 5) point solution.  Points with a singular shape tensor get NaN."""
    u = np.asarray(u, dtype=float)
    if u.shape != (grid.n_real, 5):
        raise ValueError(f"u must have shape ({grid.n_real}, 5), got {u.shape}")
    if Kinv is None:
        Kinv, ok = shape_inverse(grid)
    else:
        ok = np.ones(grid.n_real, dtype=bool)
    out = _bond_shear(np.ascontiguousarray(u), grid.n_real, np.ascontiguousarray(grid.x), grid.rep,
                      np.ascontiguousarray(grid.sign, dtype=float), grid.fam_ptr, grid.fam_j, grid.fam_off,
                      grid.off_xi, grid.off_vol, float(grid.delta), Kinv)
    out[~ok] = np.nan
    return out
