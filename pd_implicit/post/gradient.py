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
(``f_ghost = sign * f[rep] + sign2 * f[rep2]``, the second entry a clamped ghost's only; zero for a fixed
ghost), exactly as in the energy.

**Second order where the family is one-sided (default, ``order=2``).**  Eq. 33 is the weighted
least-squares fit of a *linear* field to the differences ``f_j - f_k``.  Where the family is centrally
symmetric (the interior) its third moments vanish, so a fit that adds the three quadratic terms gives the
same gradient (the normal equations of the linear and quadratic parts decouple).  Where the family is
one-sided (free edges, hole rims, crack faces, corners) they do not, and the linear fit returns roughly the
gradient at the family's weighted centroid instead of at the point, an error of order ``delta |H|`` (H the
field's second derivatives).  At a hole's rim, where Kirsch's stress falls by a third within a radius, that
is the -9.4 / -5.7 % first-row bias measured on Kirsch's exact field at R/dx = 10 / 20
(``shared/probes/kirsch_recovery.py``).  With ``order=2`` the points whose family has non-vanishing third
moments get the gradient of the weighted quadratic fit ``f_j - f_k = g . xi + xi^T H xi / 2`` (exact for
quadratic fields, error of order ``delta^2`` times the third derivatives); every other point keeps Eq. 33
bit for bit.  Where the quadratic fit is ill-conditioned (a point with too few bond directions) the point
keeps Eq. 33.  So do the points within a horizon and a spacing of a crack: there the quadratic fit moved the
domain integral away from the model's own energy release rate (measured: the thin-plate test of
``tests/post/test_fracture.py`` went from within 1 % to 2.7 %, the two tips of a symmetric crack 17 % apart;
the fit of a one-sided family next to the r^(1/2) field of a tip is no better than the linear one, and the
EDI's consistency with the energy rests on Eq. 33 there).  :func:`quadratic_fit` returns the fit's gradient and Hessian at given points, for evaluating
a field on a boundary itself (the hole rim values).

Public functions validate their inputs and call private Numba kernels.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..core.constants import SHEAR_SECOND_DIFFERENCE
from ..core.grid import Grid, opposite_offsets
from ..core.rows import _bond_index
from ..geometry import segment_distance


@nb.njit(cache=True)
def _shape_inverse(n_real, x, fam_ptr, fam_j, fam_off, o_xi, o_vol, delta, rows):
    """(n_real, 2, 2) inverse shape tensors and a flag for singular ones, computed at the plate points ``rows``
    (the others are left zero, flagged True)."""
    Kinv = np.zeros((n_real, 2, 2))
    ok = np.ones(n_real, dtype=np.bool_)
    for k in rows:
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
def _gradient(f, n_real, x, rep, sgn, rep2, sgn2, fam_ptr, fam_j, fam_off, o_xi, o_vol, delta, Kinv, rows):
    """grad of nf fields f (n_real, nf), sgn (n_all, nf): out (n_real, nf, 2), computed at the plate points
    ``rows`` (the others are left zero)."""
    nf = f.shape[1]
    out = np.zeros((n_real, nf, 2))
    acc = np.zeros((nf, 2))
    for k in rows:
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
            r2 = rep2[j]
            for i in range(nf):
                fj = sgn[j, i] * f[r, i] if r >= 0 else 0.0
                if r2 >= 0:
                    fj += sgn2[j, i] * f[r2, i]
                df = w * (fj - f[k, i])
                acc[i, 0] += df * ex
                acc[i, 1] += df * ey
        for i in range(nf):
            out[k, i, 0] = acc[i, 0] * Kinv[k, 0, 0] + acc[i, 1] * Kinv[k, 1, 0]
            out[k, i, 1] = acc[i, 0] * Kinv[k, 0, 1] + acc[i, 1] * Kinv[k, 1, 1]
    return out


#: the quadratic fit is used at points whose family's scaled third moments exceed this fraction of sum w
ASYMMETRY_TOL = 1e-9
#: a quadratic fit whose normal matrix has a Cholesky pivot below this fraction of its diagonal falls back
QUADRATIC_PIVOT_TOL = 1e-8
#: the gradient orders the public functions accept
ORDERS = (1, 2)


@nb.njit(cache=True, inline="always")
def _lent(u, q, rep, sgn, rep2, sgn2, comp):
    """Component ``comp`` of the value point q lends: ``sgn[q] * u[rep[q]] + sgn2[q] * u[rep2[q]]`` (zero for a
    fixed ghost; the second entry a clamped ghost's only)."""
    r = rep[q]
    v = sgn[q, comp] * u[r, comp] if r >= 0 else 0.0
    r2 = rep2[q]
    if r2 >= 0:
        v += sgn2[q, comp] * u[r2, comp]
    return v


@nb.njit(cache=True, inline="always")
def _xi_gamma(u, k, j, rep, sgn, rep2, sgn2, ex, ey, m, c2):
    """The bond quantity ``xi gamma_kj = (w_j - w_k) + xi . (phi_k + phi_j) / 2`` of the solution u (n_real, 5),
    ``phi = (theta_y, -theta_x)``, neighbours lending their values as :func:`_lent`; with ``m >= 0`` (the end of
    k's opposite bond) the second-order strain's ``- c2 xi . (phi_j - 2 phi_k + phi_m)``
    (:mod:`pd_implicit.core.energy`)."""
    wj = _lent(u, j, rep, sgn, rep2, sgn2, 2)
    pxj = _lent(u, j, rep, sgn, rep2, sgn2, 4)
    pyj = -_lent(u, j, rep, sgn, rep2, sgn2, 3)
    g = (wj - u[k, 2]) + 0.5 * (ex * (u[k, 4] + pxj) + ey * (-u[k, 3] + pyj))
    if m >= 0:
        pxm = _lent(u, m, rep, sgn, rep2, sgn2, 4)
        pym = -_lent(u, m, rep, sgn, rep2, sgn2, 3)
        g -= c2 * (ex * (pxj - 2.0 * u[k, 4] + pxm) + ey * (pyj + 2.0 * u[k, 3] + pym))
    return g


@nb.njit(cache=True, inline="always")
def _opposite_end(fam_ptr, fam_j, fam_off, opp, k, o):
    """The end of plate point k's bond opposite to offset o (-1: none, or ``opp`` empty: the trapezoid strain)."""
    if opp.shape[0] == 0:
        return -1
    bm = _bond_index(fam_ptr, fam_off, k, opp[o], opp.shape[0])
    return np.int64(fam_j[bm]) if bm >= 0 else -1


@nb.njit(cache=True)
def _one_sided(n_real, x, fam_ptr, fam_j, fam_off, o_xi, o_vol, delta, tol, rows):
    """Points among ``rows`` whose family's weighted third moments do not vanish (one-sided families)."""
    flag = np.zeros(n_real, dtype=np.bool_)
    m = np.zeros(4)
    for k in rows:
        m0 = 0.0
        m[:] = 0.0
        for t in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[t]
            o = fam_off[t]
            w = (delta / o_xi[o]) ** 2 * o_vol[o]
            ex = (x[j, 0] - x[k, 0]) / delta
            ey = (x[j, 1] - x[k, 1]) / delta
            m0 += w
            m[0] += w * ex * ex * ex
            m[1] += w * ex * ex * ey
            m[2] += w * ex * ey * ey
            m[3] += w * ey * ey * ey
        for i in range(4):
            if abs(m[i]) > tol * m0:
                flag[k] = True
                break
    return flag


@nb.njit(cache=True)
def _cholesky_solve(A, b, n, tol):
    """Solve the SPD system A y = b (n x n, several right-hand sides) into b; False if a pivot falls below
    tol times its diagonal entry.  A is overwritten by its Cholesky factor (lower triangle)."""
    for i in range(n):
        d0 = A[i, i]
        for p in range(i):
            A[i, i] -= A[i, p] * A[i, p]
        if not A[i, i] > tol * d0:
            return False
        A[i, i] = math.sqrt(A[i, i])
        for r in range(i + 1, n):
            for p in range(i):
                A[r, i] -= A[r, p] * A[i, p]
            A[r, i] /= A[i, i]
    for c in range(b.shape[1]):
        for i in range(n):
            for p in range(i):
                b[i, c] -= A[i, p] * b[p, c]
            b[i, c] /= A[i, i]
        for i in range(n - 1, -1, -1):
            for p in range(i + 1, n):
                b[i, c] -= A[p, i] * b[p, c]
            b[i, c] /= A[i, i]
    return True


@nb.njit(cache=True)
def _quadratic(idx, f, mode, x, rep, sgn, rep2, sgn2, fam_ptr, fam_j, fam_off, o_xi, o_vol, delta, tol, opp, c2):
    """Weighted quadratic fits at the plate points idx: grad (n, nf, 2), Hessian (n, nf, 3: xx, xy, yy), ok (n,).

    mode 0: fit the differences f_j - f_k of the nf fields f (n_real, nf) (a ghost lends sgn * f[rep]);
    mode 1: fit the bond quantity xi gamma_kj = (w_j - w_k) + xi . (phi_k + phi_j) / 2 of the solution
    f (n_real, 5) (one field; its fitted gradient is the shear strain), second order with ``opp``
    non-empty (:func:`_xi_gamma`)."""
    nf = f.shape[1] if mode == 0 else 1
    n = idx.size
    grad = np.zeros((n, nf, 2))
    hess = np.zeros((n, nf, 3))
    ok = np.zeros(n, dtype=np.bool_)
    A = np.zeros((5, 5))
    b = np.zeros((5, nf))
    bas = np.zeros(5)
    df = np.zeros(nf)
    for q in range(n):
        k = idx[q]
        A[:, :] = 0.0
        b[:, :] = 0.0
        for t in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[t]
            o = fam_off[t]
            w = (delta / o_xi[o]) ** 2 * o_vol[o]
            ex = x[j, 0] - x[k, 0]
            ey = x[j, 1] - x[k, 1]
            r = rep[j]
            if mode == 0:
                for i in range(nf):
                    fj = sgn[j, i] * f[r, i] if r >= 0 else 0.0
                    if rep2[j] >= 0:
                        fj += sgn2[j, i] * f[rep2[j], i]
                    df[i] = fj - f[k, i]
            else:
                df[0] = _xi_gamma(f, k, j, rep, sgn, rep2, sgn2, ex, ey, _opposite_end(fam_ptr, fam_j, fam_off, opp, k, o),
                                  c2)
            sx = ex / delta
            sy = ey / delta
            bas[0] = sx
            bas[1] = sy
            bas[2] = 0.5 * sx * sx
            bas[3] = sx * sy
            bas[4] = 0.5 * sy * sy
            for a in range(5):
                for c in range(a + 1):
                    A[a, c] += w * bas[a] * bas[c]
                for i in range(nf):
                    b[a, i] += w * bas[a] * df[i]
        if not _cholesky_solve(A, b, 5, tol):
            continue
        ok[q] = True
        for i in range(nf):
            grad[q, i, 0] = b[0, i] / delta
            grad[q, i, 1] = b[1, i] / delta
            hess[q, i, 0] = b[2, i] / delta ** 2
            hess[q, i, 1] = b[3, i] / delta ** 2
            hess[q, i, 2] = b[4, i] / delta ** 2
    return grad, hess, ok


def one_sided_points(grid: Grid, rows=None) -> np.ndarray:
    """Indices of the plate points whose family is not centrally symmetric (its third moments do not vanish)
    and that lie farther than a horizon and a spacing from every crack: the points where ``order=2`` changes
    the gradient (module docstring: crack faces keep Eq. 33).  ``rows``: look only among these plate points."""
    idx = np.flatnonzero(_one_sided(grid.n_real, np.ascontiguousarray(grid.x), grid.fam_ptr, grid.fam_j,
                                    grid.fam_off, grid.off_xi, grid.off_vol, float(grid.delta), ASYMMETRY_TOL,
                                    _rows(grid, rows)))
    if idx.size and len(grid.cracks):
        x, y = grid.x[idx, 0], grid.x[idx, 1]
        d = np.full(idx.size, np.inf)
        for c in np.asarray(grid.cracks)[:, :4]:
            d = np.minimum(d, segment_distance(x, y, c[0:2], c[2:4]))
        idx = idx[d >= grid.delta + grid.dx]
    return idx


def _rows(grid: Grid, rows) -> np.ndarray:
    """The plate points a kernel computes: ``rows`` (validated, as int64) or all of them."""
    if rows is None:
        return np.arange(grid.n_real, dtype=np.int64)
    rows = np.ascontiguousarray(rows, dtype=np.int64).ravel()
    if rows.size and (rows.min() < 0 or rows.max() >= grid.n_real):
        raise ValueError(f"rows must be plate point indices in [0, {grid.n_real})")
    return rows


def _fit(grid: Grid, idx, f, signs, mode: int, opp=None, c2: float = 0.0):
    signs, signs2 = signs
    opp = np.zeros(0, dtype=np.int64) if opp is None else opp
    return _quadratic(np.ascontiguousarray(idx, dtype=np.int64), np.ascontiguousarray(f), mode,
                      np.ascontiguousarray(grid.x), grid.rep, signs, grid.rep2, signs2, grid.fam_ptr, grid.fam_j,
                      grid.fam_off, grid.off_xi, grid.off_vol, float(grid.delta), QUADRATIC_PIVOT_TOL, opp, float(c2))


def _signs(grid: Grid, signs, nf: int, signs2=None):
    """The boundary map's weights of the fields, first and second entries (``signs2`` default: the grid's
    ``sign2`` with the grid's signs, else 0)."""
    if signs2 is None:
        signs2 = grid.sign2 if signs is None and nf == 5 else np.zeros((grid.n_all, nf))
    if signs is None:
        signs = grid.sign if nf == 5 else np.ones((grid.n_all, nf))
    signs = np.ascontiguousarray(signs, dtype=float)
    signs2 = np.ascontiguousarray(signs2, dtype=float)
    if signs.shape != (grid.n_all, nf) or signs2.shape != (grid.n_all, nf):
        raise ValueError(f"signs must have shape ({grid.n_all}, {nf}), got {signs.shape}, {signs2.shape}")
    return signs, signs2


def _check_order(order) -> None:
    if order not in ORDERS:
        raise ValueError(f"order must be one of {ORDERS}, got {order!r}")


def _second_order(grid: Grid, out, f, signs, mode: int, rows=None, opp=None, c2: float = 0.0) -> None:
    """Overwrite ``out`` (n_real, nf, 2) at the one-sided points (among ``rows``) by the quadratic fit's gradient."""
    idx = one_sided_points(grid, rows)
    if idx.size:
        g, _, ok = _fit(grid, idx, f, signs, mode, opp, c2)
        out[idx[ok]] = g[ok]


def quadratic_fit(grid: Grid, fields: np.ndarray, points, signs: np.ndarray | None = None,
                  signs2: np.ndarray | None = None):
    """Gradient and Hessian of point fields at the plate points ``points`` from the weighted quadratic fit
    over each point's family (module docstring).  ``fields``, ``signs``, ``signs2`` as in :func:`nonlocal_gradient`.
    Returns ``grad`` (n, nf, 2), ``hess`` (n, nf, 3) with columns ``f_xx, f_xy, f_yy``, and ``ok`` (n,): False
    where the fit is ill-conditioned (grad and hess zero there)."""
    f, _ = _as_fields(fields, grid.n_real, "n_real")
    signs = _signs(grid, signs, f.shape[1], signs2)
    idx = np.asarray(points, dtype=np.int64).ravel()
    if idx.size and (idx.min() < 0 or idx.max() >= grid.n_real):
        raise ValueError(f"points must be plate point indices in [0, {grid.n_real})")
    return _fit(grid, idx, f, signs, 0)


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


def shape_inverse(grid: Grid, rows=None):
    """Inverse shape tensors (n_real, 2, 2) and a boolean mask of the points where it exists.  ``rows``: compute
    them at these plate points only (the others are zero and flagged True): each point's own sums, the same bits."""
    return _shape_inverse(grid.n_real, np.ascontiguousarray(grid.x), grid.fam_ptr, grid.fam_j, grid.fam_off,
                          grid.off_xi, grid.off_vol, float(grid.delta), _rows(grid, rows))


def nonlocal_gradient(grid: Grid, fields: np.ndarray, signs: np.ndarray | None = None, *,
                      Kinv: np.ndarray | None = None, order: int = 2, signs2: np.ndarray | None = None,
                      rows=None) -> np.ndarray:
    """Nonlocal gradient of point fields.

    ``fields``: (n_real,) or (n_real, nf) values at the plate points.  ``signs``: (n_all, nf) boundary-map
    signs of the fields in the fictitious layers (default: the grid's signs when nf == 5, i.e. the
    five DOF components ``u, v, w, theta_x, theta_y``; otherwise +1, an even extension).  ``signs2``: the
    weights of the second entries of clamped ghosts (``rep2``; default the grid's ``sign2`` with the grid's
    signs, else 0).
    ``order``: 2 (default) the quadratic fit at the points with one-sided families, 1 Eq. 33 everywhere
    (module docstring).
    Returns (n_real, 2) or (n_real, nf, 2): ``out[k, i, b] = d f_i / d x_b`` at point k.
    Points whose shape tensor is singular (fewer than two independent bond directions) get NaN.
    ``rows``: compute it at these plate points only (the others get zero; ``Kinv`` is read at ``rows`` only).
    """
    _check_order(order)
    f, single = _as_fields(fields, grid.n_real, "n_real")
    signs = _signs(grid, signs, f.shape[1], signs2)
    rows = _rows(grid, rows)
    if Kinv is None:
        Kinv, ok = shape_inverse(grid, rows)
    else:
        ok = np.ones(grid.n_real, dtype=bool)
    f = np.ascontiguousarray(f)
    out = _gradient(f, grid.n_real, np.ascontiguousarray(grid.x), grid.rep, signs[0], grid.rep2, signs[1],
                    grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi, grid.off_vol, float(grid.delta), Kinv,
                    rows)
    if order == 2:
        _second_order(grid, out, f, signs, 0, rows)
    out[~ok] = np.nan
    return out[:, 0, :] if single else out


def nonlocal_gradient_of_positions(grid: Grid, fields_all: np.ndarray, *, Kinv: np.ndarray | None = None,
                                   rows: np.ndarray | None = None) -> np.ndarray:
    """Nonlocal gradient at the plate points of a field given at *every* point (``n_all``, ghosts included),
    each point with its own value (no boundary map): for fields defined by position, such as the
    weight q of the domain integral.  Returns (n_real, 2) or (n_real, nf, 2).  ``rows``: the plate points at
    which it is computed (default all); the others get zero, which is exact where the field is constant over the
    point's family (a q weight beyond a horizon of its annulus: :func:`pd_implicit.post.fracture.domain_weights`)."""
    f, single = _as_fields(fields_all, grid.n_all, "n_all")
    if Kinv is None:
        Kinv, ok = shape_inverse(grid)
    else:
        ok = np.ones(grid.n_real, dtype=bool)
    ident = np.arange(grid.n_all, dtype=np.int64)
    rows = ident[: grid.n_real] if rows is None else np.ascontiguousarray(rows, dtype=np.int64)
    out = _gradient(np.ascontiguousarray(f), grid.n_real, np.ascontiguousarray(grid.x), ident,
                    np.ones((grid.n_all, f.shape[1])), -np.ones(grid.n_all, dtype=np.int64),
                    np.zeros((grid.n_all, f.shape[1])), grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi,
                    grid.off_vol, float(grid.delta), Kinv, rows)
    out[~ok] = np.nan
    return out[:, 0, :] if single else out


@nb.njit(cache=True)
def _bond_shear(u, n_real, x, rep, sgn, rep2, sgn2, fam_ptr, fam_j, fam_off, o_xi, o_vol, delta, Kinv, rows, opp, c2):
    """(n_real, 2) nonlocal reconstruction of the bonds' own shear strains (see :func:`bond_shear_strain`) at the
    plate points ``rows`` (the others are left zero)."""
    out = np.zeros((n_real, 2))
    for k in rows:
        ax = 0.0
        ay = 0.0
        for t in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[t]
            o = fam_off[t]
            wgt = (delta / o_xi[o]) ** 2 * o_vol[o]
            ex = x[j, 0] - x[k, 0]
            ey = x[j, 1] - x[k, 1]
            g = wgt * _xi_gamma(u, k, j, rep, sgn, rep2, sgn2, ex, ey, _opposite_end(fam_ptr, fam_j, fam_off, opp, k, o),
                                c2)
            ax += g * ex
            ay += g * ey
        out[k, 0] = ax * Kinv[k, 0, 0] + ay * Kinv[k, 1, 0]
        out[k, 1] = ax * Kinv[k, 0, 1] + ay * Kinv[k, 1, 1]
    return out


def bond_shear_strain(grid: Grid, u: np.ndarray, *, Kinv: np.ndarray | None = None, order: int = 2,
                      rows=None, second_difference: float = SHEAR_SECOND_DIFFERENCE) -> np.ndarray:
    """Transverse shear strain ``gamma_b`` (n_real, 2) reconstructed from the bonds' own shear strains.

    The model's shear energy sees, per intact bond, ``gamma_kj = (w_j - w_k)/xi + (phi_k + phi_j) . e / 2``
    (model-notes section 1 with ``phi = (theta_y, -theta_x)``); this returns
    ``gamma_k = K_k sum_j w_kj xi_kj (xi gamma_kj) V_j``, the nonlocal-gradient formula applied to the bond
    quantity ``xi gamma_kj`` (exact for any uniform shear).  It differs from ``grad w + phi_k`` by the
    neighbour average of phi, a term of order ``delta^2 lap(phi)`` that the shear stiffness magnifies by
    ``(delta/h)^2`` in thin plates; the shear force built from it is the one the discrete model carries.
    ``u``: (n_real, 5) point solution.  ``order`` as in :func:`nonlocal_gradient`: with 2, the one-sided
    points fit ``xi gamma_kj`` by a quadratic form in the bond vector, whose linear part is the shear strain
    at the point exactly for quadratic fields.  Points with a singular shape tensor get NaN.  ``rows`` as in
    :func:`nonlocal_gradient`.  ``second_difference``: the bond strains' second-difference weight, as the energy
    has it (:attr:`pd_implicit.core.constants.PDConstants.shear_second_difference`; default 1/12, the second-order
    strain of a plate at least ``2 sqrt(alpha) dx`` thick; a scene's own weight through
    :func:`pd_implicit.post.resultants.scene_kinematics`, which every caller in the package uses), which removes
    that neighbour average of phi wherever a bond's opposite bond exists; 0: the trapezoid strain."""
    _check_order(order)
    u = np.asarray(u, dtype=float)
    if u.shape != (grid.n_real, 5):
        raise ValueError(f"u must have shape ({grid.n_real}, 5), got {u.shape}")
    rows = _rows(grid, rows)
    if Kinv is None:
        Kinv, ok = shape_inverse(grid, rows)
    else:
        ok = np.ones(grid.n_real, dtype=bool)
    u = np.ascontiguousarray(u)
    sgn = _signs(grid, None, 5)
    c2 = float(second_difference)
    opp = opposite_offsets(grid) if c2 > 0.0 else np.zeros(0, dtype=np.int64)
    out = _bond_shear(u, grid.n_real, np.ascontiguousarray(grid.x), grid.rep, sgn[0], grid.rep2, sgn[1],
                      grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi, grid.off_vol, float(grid.delta), Kinv, rows,
                      opp, c2)
    if order == 2:
        _second_order(grid, out[:, None, :], u, sgn, 1, rows, opp, c2)
    out[~ok] = np.nan
    return out
