"""Matrix-free internal force of the OSPD flat shell: ``F(u) = dPi_int/du_free = K u``, without K.

It is the gradient of the same discrete energy that :mod:`pd_implicit.operator` differentiates twice
(read that module's docstring), with the same surface-correction factors, the same bond masking (cut
bonds are absent from the families) and the same boundary map ``u_all = P u_free``::

    Pi_int = sum_{k plate} A [ a th_k^2 + sum_j b G_S(k,j) s_kj^2 xi V + (C_s/4) sum_j G_T(k,j) gamma_kj^2 xi V ]
    th_k   = d sum_j G_D(k,j) s_kj V

Three passes, each a ``prange`` loop that writes only its own rows (no write races):

1. ``u_all[p] = sign[p] * u[rep[p]]`` (zero for a fixed ghost, ``rep = -1``), all points;
2. the dilatation ``th_k`` of every plate point (ghosts carry no energy, their ``th`` is 0);
3. per plate point r, the gradient with respect to ``u_all[p]`` of every image p of r (r itself and
   the ghosts that copy it), gathered over p's bonds, folded back with ``P^T``:
   ``F[r] = sum_{p in img(r)} sign[p] * g_p``.

The gradient at a point p gathers, for each bond p-j, the terms of p's own energy (if p is a plate
point, with p's factors G(p, j)) and of j's energy (if j is a plate point, with j's factors G(j, p)):
with ``mu = 0`` the two differ, which is why the per-bond coefficients are kept per end.  Families
are symmetric (p in fam(j) iff j in fam(p)), and the ellipse rule is even in the bond direction, so
j's factor on the bond is ``bond_factor(fac, j, p, ...)`` evaluated with p's (c, s).

Per-bond coefficients are precomputed once (4 floats per bond) so that the per-step kernel does no
square roots; the per-step cost is about 3 passes over the bond list.
"""
from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp

from .correction import bond_factor
from .discretization import Grid
from .operator import block_signs


@nb.njit(cache=True, parallel=True)
def _bond_coefficients(op, n_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac, mu, d, b_, cs, area):
    """Per bond p->j: (d G_D(p,j) V/xi [p real], d G_D(j,p) V/xi [j real], 2 A b (G_S sum) V,
    (A C_s/2) (G_T sum) xi V)."""
    nb_ = fam_j.shape[0]
    n_all = fam_ptr.shape[0] - 1
    coef = np.zeros((nb_, 4))
    for p in nb.prange(n_all):
        rp = p < n_real
        for b in range(fam_ptr[p], fam_ptr[p + 1]):
            j = fam_j[b]
            rj = j < n_real
            if not (rp or rj):
                continue
            o = fam_off[b]
            xi, c, s, V = o_xi[o], o_c[o], o_s[o], o_vol[o]
            gs = 0.0
            gt = 0.0
            if rp:
                coef[b, 0] = d * bond_factor(fac, p, j, 0, mu, c, s) * V / xi
                gs += bond_factor(fac, p, j, 2, mu, c, s)
                gt += bond_factor(fac, p, j, 4, mu, c, s)
            if rj:
                coef[b, 1] = d * bond_factor(fac, j, p, 0, mu, c, s) * V / xi
                gs += bond_factor(fac, j, p, 2, mu, c, s)
                gt += bond_factor(fac, j, p, 4, mu, c, s)
            coef[b, 2] = 2.0 * area * b_ * gs * V
            if op:
                coef[b, 3] = 0.5 * area * cs * gt * xi * V
    return coef


@nb.njit(cache=True, parallel=True)
def _internal_force(op, u, alpha, n_real, rep, sgn, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s,
                    coef, img_ptr, img, ua, th, out):
    """out = K u for the block (op: out of plane, 3 components; else in plane, 2).

    ``u`` is (n_real, nc); ``ua`` (n_all, nc) and ``th`` (n_all,) are work arrays; ``alpha = 2 A a``.
    """
    nc = u.shape[1]
    n_all = rep.shape[0]
    # ---- pass 1: displacements of all points through the boundary map
    for p in nb.prange(n_all):
        r = rep[p]
        if r < 0:
            for ci in range(nc):
                ua[p, ci] = 0.0
        else:
            for ci in range(nc):
                ua[p, ci] = sgn[p, ci] * u[r, ci]
    # ---- pass 2: dilatation of every plate point (ghosts: 0)
    for k in nb.prange(n_all):
        t = 0.0
        if k < n_real:
            for b in range(fam_ptr[k], fam_ptr[k + 1]):
                j = fam_j[b]
                o = fam_off[b]
                c, s = o_c[o], o_s[o]
                if op:
                    ds = s * (ua[j, 1] - ua[k, 1]) - c * (ua[j, 2] - ua[k, 2])
                else:
                    ds = c * (ua[j, 0] - ua[k, 0]) + s * (ua[j, 1] - ua[k, 1])
                t += coef[b, 0] * ds
        th[k] = t
    # ---- pass 3: gradient at every image of each plate point, folded back with P^T
    for r in nb.prange(n_real):
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        for ii in range(img_ptr[r], img_ptr[r + 1]):
            p = img[ii]
            g0 = 0.0
            g1 = 0.0
            g2 = 0.0
            thp = th[p]
            for b in range(fam_ptr[p], fam_ptr[p + 1]):
                j = fam_j[b]
                o = fam_off[b]
                xi, c, s = o_xi[o], o_c[o], o_s[o]
                # force density along the stretch direction e: bond term + both dilatations
                if op:
                    ds = s * (ua[j, 1] - ua[p, 1]) - c * (ua[j, 2] - ua[p, 2])
                else:
                    ds = c * (ua[j, 0] - ua[p, 0]) + s * (ua[j, 1] - ua[p, 1])
                q = -coef[b, 2] * ds / xi - alpha * (thp * coef[b, 0] + th[j] * coef[b, 1])
                if op:
                    # e = (0, s, -c); shear gamma = (w_j - w_p)/xi - (thbar_p + thbar_j)/2
                    gam = (ua[j, 0] - ua[p, 0]) / xi - 0.5 * (
                        s * (ua[p, 1] + ua[j, 1]) - c * (ua[p, 2] + ua[j, 2]))
                    sg = coef[b, 3] * gam
                    g0 += -sg / xi
                    g1 += q * s - 0.5 * s * sg
                    g2 += -q * c + 0.5 * c * sg
                else:
                    g0 += q * c
                    g1 += q * s
            f0 += sgn[p, 0] * g0
            f1 += sgn[p, 1] * g1
            if op:
                f2 += sgn[p, 2] * g2
        out[r, 0] = f0
        out[r, 1] = f1
        if op:
            out[r, 2] = f2


class MatrixFreeOperator:
    """``K u`` of one DOF block without assembling K (see the module docstring).

    ``MatrixFreeOperator(grid, consts, fac, mu, block)`` takes the same arguments as
    :func:`pd_implicit.operator.assemble`; ``op @ u`` / ``op.matvec(u)`` work on point-major vectors
    of length ``n_real * nc`` (``nc`` = 2 in plane, 3 out of plane), like the assembled matrix.
    """

    def __init__(self, grid: Grid, consts, fac: np.ndarray, mu: float, block: str):
        if block not in ("in_plane", "out_of_plane"):
            raise ValueError(f"unknown block {block!r}")
        fac = np.ascontiguousarray(fac, dtype=np.float64)
        if fac.ndim != 2 or fac.shape[0] != grid.n_all or fac.shape[1] not in (6, 11):
            raise ValueError(f"fac must have shape ({grid.n_all}, 6 or 11), got {fac.shape}")
        a, b, d, cs = consts.block(block)
        self.grid = grid
        self.block = block
        self.op = block == "out_of_plane"
        self.nc = 3 if self.op else 2
        self.n_real = grid.n_real
        self.shape = (grid.n_real * self.nc, grid.n_real * self.nc)
        self.dtype = np.dtype(np.float64)
        self._alpha = 2.0 * grid.area * a
        self._sgn = block_signs(grid, block)
        self._args = (grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi, grid.off_c, grid.off_s)
        self._coef = _bond_coefficients(self.op, grid.n_real, grid.fam_ptr, grid.fam_j, grid.fam_off,
                                        grid.off_xi, grid.off_c, grid.off_s, grid.off_vol, fac, float(mu),
                                        d, b, cs, grid.area)
        self._ua = np.zeros((grid.n_all, self.nc))
        self._th = np.zeros(grid.n_all)
        self._consts, self._fac, self._mu = consts, fac, float(mu)

    def matvec(self, u: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Internal force ``K u`` (same shape as ``u``: flat point-major, or (n_real, nc))."""
        u = np.asarray(u, dtype=np.float64)
        if u.size != self.shape[0]:
            raise ValueError(f"u must have {self.shape[0]} entries, got {u.size}")
        u2 = np.ascontiguousarray(u.reshape(self.n_real, self.nc))
        if out is None:
            res = np.empty((self.n_real, self.nc))
        else:
            res = out.reshape(self.n_real, self.nc)
        fam_ptr, fam_j, fam_off, o_xi, o_c, o_s = self._args
        g = self.grid
        _internal_force(self.op, u2, self._alpha, g.n_real, g.rep, self._sgn, fam_ptr, fam_j, fam_off,
                        o_xi, o_c, o_s, self._coef, g.img_ptr, g.img, self._ua, self._th, res)
        return res.reshape(u.shape)

    __matmul__ = matvec

    def diag_abs_rowsum(self, K: sp.spmatrix | None = None) -> np.ndarray:
        """Gerschgorin row sums ``sum_j |K_ij|``.  From ``K`` when given (the pipeline already has it);
        otherwise K is assembled once for this (a one-off setup cost, never per step)."""
        if K is None:
            from .operator import assemble

            K = assemble(self.grid, self._consts, self._fac, self._mu, self.block)
        return abs_rowsum(K)


def abs_rowsum(K) -> np.ndarray:
    """``sum_j |K_ij|`` of a sparse matrix."""
    K = sp.csr_matrix(K)
    return np.asarray(abs(K).sum(axis=1)).ravel()


class ReducedOperator:
    """``op`` restricted to the DOFs ``keep`` (the others held at zero): for pinned DOFs."""

    def __init__(self, op, keep: np.ndarray):
        self.op = op
        self.keep = np.asarray(keep)
        self.shape = (self.keep.size, self.keep.size)
        self.dtype = np.dtype(np.float64)
        self._full = np.zeros(op.shape[0])

    def matvec(self, u):
        self._full[self.keep] = u
        return self.op.matvec(self._full)[self.keep]

    __matmul__ = matvec


class PinnedOperator:
    """``op`` with the DOFs ``pins`` held at zero, keeping the system's size: ``x -> m * op(m * x) + (1 - m) * x``
    with ``m`` the 0/1 mask of the free DOFs (the pinned rows and columns replaced by the identity, as
    :func:`pinned_matrix` does to a matrix), so that nodal blocks stay whole for the multigrid."""

    def __init__(self, op, pins: np.ndarray):
        self.op = op
        self.shape = op.shape
        self.dtype = np.dtype(np.float64)
        self.pins = np.asarray(pins)
        self.mask = np.ones(op.shape[0])
        self.mask[self.pins] = 0.0
        self._x = np.empty(op.shape[0])

    def matvec(self, x, out=None):
        xp = np.asarray(x)[self.pins]                # copies (fancy indexing): out may alias x
        np.multiply(x, self.mask, out=self._x)
        y = self.op.matvec(self._x, out=out) if out is not None else self.op.matvec(self._x)
        y[self.pins] = xp
        return y

    __matmul__ = matvec


@nb.njit(cache=True, parallel=True)
def _pin_in_place(indptr, indices, data, free):
    """Zero the entries in pinned rows and columns, put 1 on a pinned diagonal; returns the number of
    pinned diagonal entries found."""
    n = indptr.shape[0] - 1
    found = np.zeros(n, dtype=np.int64)
    for i in nb.prange(n):
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            if not (free[i] and free[j]):
                if i == j:
                    data[k] = 1.0
                    found[i] = 1
                else:
                    data[k] = 0.0
    return found.sum()


def pinned_matrix(K, pins: np.ndarray) -> sp.csr_matrix:
    """A copy of ``K`` with the rows and columns of ``pins`` replaced by those of the identity (same
    sparsity pattern: the entries are zeroed, not removed, so the assembler's block layout is kept)."""
    K = sp.csr_matrix(K, copy=True)
    K.sum_duplicates()
    free = np.ones(K.shape[0], dtype=np.bool_)
    free[np.asarray(pins)] = False
    if _pin_in_place(K.indptr, K.indices, K.data, free) != np.count_nonzero(~free):
        raise ValueError("pinned_matrix: a pinned DOF has no stored diagonal entry")
    return K


def internal_force(grid: Grid, consts, fac: np.ndarray, mu: float, block: str, u: np.ndarray) -> np.ndarray:
    """One-shot ``K u`` (builds a :class:`MatrixFreeOperator`; reuse one for repeated products)."""
    return MatrixFreeOperator(grid, consts, fac, mu, block).matvec(u)
