"""Matrix-free internal force of the OSPD flat shell: ``F(u) = dPi_int/du_free = K u``, without K.

It is the gradient of the same discrete energy that :mod:`pd_implicit.core.stiffness` differentiates twice
(read the docstring of :mod:`pd_implicit.core.energy`, which holds the kernels), with the same surface-correction factors, the same bond masking (cut
bonds are absent from the families) and the same boundary map ``u_all = P u_free``::

    Pi_int = sum_{k plate} A [ a th_k^2 + sum_j b G_S(k,j) s_kj^2 xi V + (C_s/4) sum_j G_T(k,j) gamma_kj^2 xi V ]
    th_k   = d sum_j G_D(k,j) s_kj V

Three passes, each a ``prange`` loop that writes only its own rows (no write races):

1. ``u_all[p] = sign[p] * u[rep[p]] + sign2[p] * u[rep2[p]]`` (zero for a fixed ghost, ``rep = -1``; the
   second entry only for a clamped ghost, :mod:`pd_implicit.core.grid`), all points;
2. the dilatation ``th_k`` of every plate point (ghosts carry no energy, their ``th`` is 0);
3. per plate point r, the gradient with respect to ``u_all[p]`` of every image p of r (r itself and
   the ghosts that copy it), gathered over p's bonds, folded back with ``P^T``:
   ``F[r] = sum_{p in img(r)} w_p * g_p``, ``w_p`` the weight of p's entry that is r (``sign[p]`` or
   ``sign2[p]``).

The gradient at a point p gathers, for each bond p-j, the terms of p's own energy (if p is a plate
point, with p's factors G(p, j)) and of j's energy (if j is a plate point, with j's factors G(j, p)):
with ``mu = 0`` the two differ, which is why the per-bond coefficients are kept per end.  Families
are symmetric (p in fam(j) iff j in fam(p)), and the ellipse rule is even in the bond direction, so
j's factor on the bond is ``bond_factor(fac, j, p, ...)`` evaluated with p's (c, s).

Per-bond coefficients are precomputed once (4 floats per bond) so that the per-step kernel does no
square roots, and stored once per distinct point (:func:`pd_implicit.core.internal_force.coefficient_patterns`:
most points' rows are the bulk's, bit for bit); the per-step cost is about 3 passes over the bond list.

Beside ``K u``, the operator gives what needs K's entries without storing K: ``|K| x`` and the Gerschgorin
row sums ``sum_j |K_ij|`` (ADR's mass, the rounding floor) and a few rows of K (a free plate's pinned rows),
each row built from the assembler's own terms one at a time (:func:`pd_implicit.core.energy._abs_rows`,
``_pick_rows``), bit for bit what the assembled K gives.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

from ..linalg.parallel import n_chunks, use_threads
from .energy import _abs_rows, _bond_coefficients, _bond_coefficients_rows, _pick_rows
from .internal_force import _internal_force, _internal_force_serial, coefficient_patterns
from .grid import Grid, block_size
from .stiffness import _max_slots, block_signs, block_signs2, kernel_mu, shear_opposites


class MatrixFreeOperator:
    """``K u`` of one DOF block without assembling K (see the module docstring).

    ``MatrixFreeOperator(grid, consts, fac, mu, block)`` takes the same arguments as
    :func:`pd_implicit.core.stiffness.assemble`; ``op @ u`` / ``op.matvec(u)`` work on point-major vectors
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
        self.nc = block_size(block)
        self.n_real = grid.n_real
        self.shape = (grid.n_real * self.nc, grid.n_real * self.nc)
        self.dtype = np.dtype(np.float64)
        self._alpha = 2.0 * grid.area * a
        self._sgn = block_signs(grid, block)
        self._sgn2 = block_signs2(grid, block)
        self._args = (grid.fam_ptr, grid.fam_j, grid.fam_off, 1.0 / grid.off_xi, grid.off_c, grid.off_s)
        self._threads = use_threads(grid.n_real)
        self._opp = shear_opposites(grid, consts, block)
        second = self._opp.size > 0
        self._c2 = float(consts.shear_second_difference)
        args = (self.op, grid.n_real, grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi, grid.off_c, grid.off_s,
                grid.off_vol, fac, kernel_mu(fac, mu), d, b, cs, grid.area, second)

        def coef_of(lo, hi):
            if self._threads:
                return _bond_coefficients(*args, lo, hi, n_chunks(hi - lo))
            coef = np.zeros((grid.fam_ptr[hi] - grid.fam_ptr[lo], 5 if second else 4))
            _bond_coefficients_rows(lo, hi, *args, grid.fam_ptr[lo], coef)
            return coef

        # stored once per distinct point (most points' rows are the bulk's, bit for bit): the kernel reads them
        # from a table that stays in cache, and the operator holds KBs instead of 32 B a bond (computed a block of
        # points at a time, never all at once).  With the second-order strain the fifth column is the trapezoid
        # strain's shear coefficient (smoother())
        self._cptr, table = coefficient_patterns(grid.fam_ptr, coef_of)
        self._coef = np.ascontiguousarray(table[:, :4])
        self._twin_coef = np.ascontiguousarray(table[:, [0, 1, 2, 4]]) if second else None
        self._ua = np.zeros((grid.n_all, self.nc))
        self._th = np.zeros(grid.n_all)
        n_off = grid.off_xi.shape[0] if second else 0
        self._sig = np.zeros((grid.n_all if second else 0, n_off))   # the second-order shear's dPi/dGamma per offset
        self._has = np.zeros((grid.n_all if second else 0, n_off), dtype=np.bool_)
        self._full = np.zeros(grid.n_all if second else 0, dtype=np.bool_)
        self._col = np.zeros(n_off, dtype=np.int64)     # sig's column of each offset: a line's two side by side
        if second:      # a point's bonds by offset (the kernel reads a neighbour's by offset, not by search)
            first = np.flatnonzero(np.arange(n_off) < self._opp)
            self._col[first] = 2 * np.arange(first.size)
            self._col[self._opp[first]] = 2 * np.arange(first.size) + 1
            cnt = np.diff(grid.fam_ptr)
            self._full[:] = cnt == n_off          # a complete family holds every offset (a family's are distinct)
            self._has[self._full] = True
            part = np.repeat(~self._full, cnt)      # the other points' bonds, set one by one (9.4 -> 1.4 ms for all)
            owner = np.repeat(np.arange(grid.n_all), cnt)[part]
            self._has.reshape(-1)[owner * n_off + grid.fam_off[part]] = True
        self._consts, self._fac, self._mu = consts, fac, float(mu)
        self._smoother = None

    @property
    def memory_bytes(self) -> int:
        """Bytes of the arrays the operator holds beside the grid's (coefficient patterns, work arrays, flags)."""
        arrays = (self._cptr, self._coef, self._twin_coef, self._ua, self._th, self._sig, self._has, self._full,
                  self._sgn, self._sgn2)
        return int(sum(a.nbytes for a in arrays if a is not None))

    def smoother(self) -> "MatrixFreeOperator":
        """The operator the multigrid smooths with (:func:`pd_implicit.linalg.amg.solve_amg`): with the
        second-order shear strain the same model with the trapezoid strain (``c2 = 0``; the V-cycle stays
        symmetric positive definite and CG still solves this operator's system; one product 0.8x this one's,
        the same 18 CG iterations on the seed's plate: docs/performance.md, "Session 18"), else this operator."""
        if self._opp.size == 0:
            return self
        if self._smoother is None:
            # the same grid, factors, work arrays and signs (the two products never run at once: one set of them in
            # cache), the coefficient patterns' trapezoid column; no second-order arrays
            tw = object.__new__(MatrixFreeOperator)
            tw.__dict__.update(self.__dict__)
            tw._consts = dataclasses.replace(self._consts, shear_second_difference=0.0)
            tw._opp = shear_opposites(self.grid, tw._consts, self.block)
            tw._c2 = 0.0
            tw._coef, tw._twin_coef = self._twin_coef, None
            tw._sig = np.zeros((0, 0))
            tw._has = np.zeros((0, 0), dtype=np.bool_)
            tw._full = np.zeros(0, dtype=np.bool_)
            tw._col = np.zeros(0, dtype=np.int64)
            tw._smoother = None      # never read (its smoother() is itself); no reference cycle
            self._smoother = tw
        return self._smoother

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
        fam_ptr, fam_j, fam_off, o_ixi, o_c, o_s = self._args
        g = self.grid
        kernel = _internal_force if self._threads else _internal_force_serial   # pd_implicit.linalg.parallel
        kernel(self.op, u2, self._alpha, g.n_real, g.rep, self._sgn, g.rep2, self._sgn2, fam_ptr, fam_j, fam_off, o_ixi, o_c, o_s,
               self._coef, self._cptr, self._opp, self._c2, g.img_ptr, g.img, self._ua, self._th, self._sig, self._col, self._has, self._full, res)
        return res.reshape(u.shape)

    __matmul__ = matvec

    def _row_args(self):
        g = self.grid
        a, b, d, cs = self._consts.block(self.block)
        is_real = np.zeros(g.n_all, dtype=np.bool_)
        is_real[: g.n_real] = True
        return (self.op, a, b, d, cs, g.area, g.n_real, g.rep, self._sgn, g.rep2, self._sgn2, is_real, g.fam_ptr, g.fam_j, g.fam_off,
                g.off_xi, g.off_c, g.off_s, g.off_vol, self._fac, self._mu, self._opp, self._c2, g.img_ptr, g.img)

    def _abs(self, x, drop, pairwise: bool, out=None) -> np.ndarray:
        n = self.shape[0]
        x = np.ascontiguousarray(x, dtype=np.float64).ravel()
        if x.size != n:
            raise ValueError(f"x must have {n} entries, got {x.size}")
        drop = np.zeros(n, dtype=np.bool_) if drop is None else np.ascontiguousarray(drop, dtype=np.bool_)
        res = np.empty(n) if out is None else out.reshape(-1)
        _abs_rows(*self._row_args(), n_chunks(self.n_real), _max_slots(self.grid), x, drop, bool(pairwise), res)
        return res if out is None else out

    def abs_matvec(self, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """``|K| x`` (``|K|``: the entrywise absolute value of the assembled K) without K, bit for bit SciPy's
        ``abs(K) @ x``: each row's entries are summed per column as the assembler sums them, one row at a time
        (:func:`pd_implicit.core.energy._abs_rows`).  About one assembly's arithmetic and none of its memory:
        for setup and the rounding floor, never per step."""
        return self._abs(x, None, False, out)

    def diag_abs_rowsum(self, weights: np.ndarray | None = None, drop: np.ndarray | None = None) -> np.ndarray:
        """Gerschgorin row sums ``sum_j |K_ij|`` of the assembled K without assembling it, bit for bit
        ``abs(K).sum(axis=1)`` (NumPy's pairwise order); ADR's mass is a quarter of it.  ``weights`` (default 1)
        scale the columns (0 for the pinned columns of :func:`pd_implicit.linalg.constraints.pinned_matrix`),
        the columns with ``drop`` are left out (the reduced ``K[keep][:, keep]``)."""
        w = np.ones(self.shape[0]) if weights is None else weights
        return self._abs(w, drop, True)

    def rows(self, dofs: np.ndarray) -> sp.csr_matrix:
        """``K[dofs]`` (entries and pattern exactly the assembler's) without assembling K; for a few rows."""
        dofs = np.ascontiguousarray(dofs, dtype=np.int64).ravel()
        counts, idx, dat = _pick_rows(*self._row_args(), _max_slots(self.grid), dofs)
        indptr = np.concatenate([[0], np.cumsum(counts)])
        take = np.arange(idx.shape[1])[None, :] < counts[:, None]
        return sp.csr_matrix((dat[take], idx[take], indptr), shape=(dofs.size, self.shape[1]))


def internal_force(grid: Grid, consts, fac: np.ndarray, mu: float, block: str, u: np.ndarray) -> np.ndarray:
    """One-shot ``K u`` (builds a :class:`MatrixFreeOperator`; reuse one for repeated products)."""
    return MatrixFreeOperator(grid, consts, fac, mu, block).matvec(u)
