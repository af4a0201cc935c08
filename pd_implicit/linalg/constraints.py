"""Constraints of a semi-definite system: DOFs pinned to zero, and the projection that removes the
zero-energy modes afterwards.

An unsupported body under a self-equilibrated load has ``K R = 0`` for its rigid modes R (columns):
``K u = f`` is solvable (``R^T f = 0``) but not uniquely.  Pinning as many DOFs as R has columns (chosen
so that ``R[pins]`` is invertible) gives a definite system; its solution ``v`` (zero at the pins) differs
from the minimum-norm one by a rigid mode, which :func:`remove_modes` projects out (``K R = 0``: the
residual does not change).  Two forms of the pinned system:

* full size, pinned rows and columns replaced by the identity (:func:`pinned_matrix`,
  :class:`PinnedOperator`): nodal blocks stay whole (the pd-sa multigrid needs them), a direct solve is
  unchanged;
* reduced, the pinned DOFs removed (:class:`ReducedOperator`): ADR integrates it; the residual of the
  removed rows is kept track of (``solve_adr(..., constraint_rows=...)``, the rows from
  :func:`operator_rows`), so the residual ADR stops on is the whole system's.

Both wrappers also give ``|K| x`` and the Gerschgorin row sums of the pinned or reduced matrix
(``abs_matvec``, ``diag_abs_rowsum``) when the operator they wrap does (:meth:`pd_implicit.core.force.
MatrixFreeOperator.abs_matvec`): ADR's mass and the rounding floor without an assembled K.
"""
from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp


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

    def abs_matvec(self, x):
        """``|K_r| x`` of the reduced matrix ``K_r = K[keep][:, keep]`` (``op`` needs ``abs_matvec``)."""
        full = np.zeros(self.op.shape[0])
        full[self.keep] = x
        return self.op.abs_matvec(full)[self.keep]

    def diag_abs_rowsum(self):
        """``sum_j |K_r,ij|`` over the kept columns (bit for bit ``abs(K[keep][:, keep]).sum(axis=1)``): ADR's
        Gerschgorin mass of the reduced system."""
        drop = np.ones(self.op.shape[0], dtype=np.bool_)
        drop[self.keep] = False
        return self.op.diag_abs_rowsum(drop=drop)[self.keep]


def op_smoother(op):
    """The operator a multigrid smooths ``op``'s system with: ``op.smoother()`` when it has one, else ``op``."""
    get = getattr(op, "smoother", None)
    return get() if get is not None else op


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

    def smoother(self) -> "PinnedOperator":
        """``op.smoother()`` with the same pins (:meth:`pd_implicit.core.force.MatrixFreeOperator.smoother`);
        this operator when ``op`` has no other."""
        inner = op_smoother(self.op)
        if inner is self.op:
            return self
        if getattr(self, "_smoother", None) is None:
            self._smoother = PinnedOperator(inner, self.pins)
        return self._smoother

    def abs_matvec(self, x, out=None):
        """``|K_p| x`` of the pinned matrix (``pinned_matrix(K, pins)``: the pinned rows and columns those of
        the identity; ``op`` needs ``abs_matvec``)."""
        xp = np.abs(np.asarray(x)[self.pins])
        xm = np.multiply(x, self.mask)
        y = self.op.abs_matvec(xm, out=out) if out is not None else self.op.abs_matvec(xm)
        y[self.pins] = xp
        return y

    def diag_abs_rowsum(self, weights=None, drop=None):
        """``sum_j |K_p,ij|`` of the pinned matrix (its zeroed entries kept, 1 in a pinned row), bit for bit
        ``abs(pinned_matrix(K, pins)).sum(axis=1)``; ``weights``, ``drop``: as for
        :meth:`pd_implicit.core.force.MatrixFreeOperator.diag_abs_rowsum` (an outer pinning or reduction)."""
        w = self.mask if weights is None else self.mask * np.asarray(weights)
        y = self.op.diag_abs_rowsum(weights=w, drop=drop)
        diag = np.ones(self.pins.size) if weights is None else np.abs(np.asarray(weights)[self.pins])
        if drop is not None:
            diag = np.where(np.asarray(drop)[self.pins], 0.0, diag)
        y[self.pins] = diag
        return y


def has_abs_matvec(op) -> bool:
    """Can ``op`` (a matrix-free operator, possibly pinned or reduced) give ``|K| x`` without K?"""
    while isinstance(op, (PinnedOperator, ReducedOperator)):
        op = op.op
    return op is not None and hasattr(op, "abs_matvec")


def operator_rows(op, rows: np.ndarray, keep: np.ndarray) -> sp.csr_matrix:
    """``K[rows][:, keep]`` of the symmetric matrix that ``op`` applies, without K: from ``op.rows`` when it
    has them (:meth:`pd_implicit.core.force.MatrixFreeOperator.rows`: the assembler's entries exactly), else
    row i as the column ``K e_i`` (one product per row); for the few pinned DOFs of an unsupported plate."""
    rows, keep = np.asarray(rows), np.asarray(keep)
    if hasattr(op, "rows"):
        return op.rows(rows)[:, keep].tocsr()
    e = np.zeros(op.shape[0])
    cols = []
    for i in rows:
        e[i] = 1.0
        cols.append(sp.csr_matrix(np.asarray(op.matvec(e))[keep]))
        e[i] = 0.0
    return sp.vstack(cols, format="csr") if cols else sp.csr_matrix((0, keep.size))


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


@nb.njit(cache=True)
def _pin_bsr(bptr, bind, bdata, diag, free):
    """:func:`_pin_in_place` on BSR arrays (point-major DOFs, ``nc x nc`` blocks) and on the diagonal blocks
    ``diag``; returns the number of pinned diagonal entries found."""
    nc = bdata.shape[1]
    found = 0
    for i in range(bptr.shape[0] - 1):
        for k in range(bptr[i], bptr[i + 1]):
            j = bind[k]
            for a in range(nc):
                for c in range(nc):
                    if not (free[i * nc + a] and free[j * nc + c]):
                        if i == j and a == c:
                            bdata[k, a, c] = 1.0
                            found += 1
                        else:
                            bdata[k, a, c] = 0.0
                        if i == j:
                            diag[i, a, c] = bdata[k, a, c]
    return found


def pin_bsr_in_place(A, diag, pins: np.ndarray) -> None:
    """:func:`pinned_matrix` in place on a BSR matrix (and its float64 diagonal blocks ``diag``): the same
    entries zeroed and the same ones, so the values are those of ``pinned_matrix`` converted to BSR."""
    free = np.ones(A.shape[0], dtype=np.bool_)
    free[np.asarray(pins)] = False
    if _pin_bsr(A.indptr, A.indices, A.data, diag, free) != np.count_nonzero(~free):
        raise ValueError("pin_bsr_in_place: a pinned DOF has no stored diagonal entry")


def remove_modes(v: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``v`` minus its L2 projection on the columns of ``R`` (the result is L2-orthogonal to them)."""
    return v - R @ np.linalg.lstsq(R, v, rcond=None)[0]
