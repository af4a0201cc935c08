"""The global stiffness of one DOF block: the exact Hessian of the discrete energy, assembled directly in CSR.

The energy and the kernel are in :mod:`pd_implicit.core.energy` (read its docstring).  The DOFs of the
assembled matrix are the plate points' components, point-major (``dof = point * nc + component``).  Ghost
contributions are folded in as ``P^T K P`` while assembling, so the matrix returned is already the reduced
one.  The dilatation terms couple a point with the neighbours of its neighbours: a stencil of radius
2 delta (about 215 nonzeros a row out of plane at delta = 3.015 dx).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np
import scipy.sparse as sp

from .energy import _assemble_csr, _bself, _row_sizes
from .grid import BLOCK_COMPONENTS, Grid, block_size


def _max_slots(grid: Grid) -> int:
    # column points of a row lie within two horizons (plus one cell of the ghost images)
    R = int(math.ceil(grid.delta / grid.dx + 0.5))
    return (4 * R + 3) ** 2


def block_signs(grid: Grid, block: str) -> np.ndarray:
    return np.ascontiguousarray(grid.sign[:, list(BLOCK_COMPONENTS[block])])


def assemble(grid: Grid, consts, fac: np.ndarray, mu: float, block: str, *,
             dilatation: bool = True, nchunks: int | None = None) -> sp.csr_matrix:
    """Stiffness of one DOF block (``"in_plane"`` or ``"out_of_plane"``) over the plate points.

    ``consts`` is a :class:`~pd_implicit.core.constants.PDConstants`; ``fac``, ``mu`` the surface-correction
    factors and their bond-averaging weight (:func:`pd_implicit.core.correction.surface_factors`).
    ``dilatation=False`` leaves out the dilatation (a theta^2) terms: a bond-only operator with the
    one-horizon stencil (about half the nonzeros), spectrally close to K, used to build preconditioners.
    """
    a, b, d, cs = consts.block(block)
    op = block == "out_of_plane"
    nc = block_size(block)
    is_real = np.zeros(grid.n_all, dtype=np.bool_)
    is_real[: grid.n_real] = True
    if nchunks is None:
        nchunks = max(1, min(grid.n_real, 8 * nb.get_num_threads()))
    fac = np.ascontiguousarray(fac)
    bself = None
    if dilatation:
        bself = _bself(op, nc, d, float(mu), grid.n_all, is_real, grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi,
                       grid.off_c, grid.off_s, grid.off_vol, fac)
    indptr = np.cumsum(_row_sizes(op, nc, grid.n_real, grid.rep, is_real, grid.fam_ptr, grid.fam_j, grid.img_ptr,
                                  grid.img, int(nchunks), _max_slots(grid), bool(dilatation)))
    indices = np.empty(indptr[-1], dtype=np.int32)
    data = np.empty(indptr[-1], dtype=np.float64)
    _assemble_csr(op, a, b, d, cs, grid.area, grid.n_real, grid.rep, block_signs(grid, block), is_real,
                  grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi, grid.off_c, grid.off_s, grid.off_vol,
                  fac, float(mu), grid.img_ptr, grid.img, int(nchunks), _max_slots(grid), bself, indptr, indices, data)
    n = grid.n_real * nc
    if indptr[-1] < np.iinfo(np.int32).max:
        indptr = indptr.astype(np.int32)
    K = sp.csr_matrix((data, indices, indptr), shape=(n, n))
    K.has_sorted_indices = True
    return K


def count_nonzeros(grid: Grid, block: str, *, dilatation: bool = True) -> int:
    """The number of stored entries :func:`assemble` would produce, without computing them (its first pass):
    what a matrix-free solve reports as ``nnz`` and what the direct solver's memory estimate reads."""
    op = block == "out_of_plane"
    is_real = np.zeros(grid.n_all, dtype=np.bool_)
    is_real[: grid.n_real] = True
    nchunks = max(1, min(grid.n_real, 8 * nb.get_num_threads()))
    return int(_row_sizes(op, block_size(block), grid.n_real, grid.rep, is_real, grid.fam_ptr, grid.fam_j,
                          grid.img_ptr, grid.img, int(nchunks), _max_slots(grid), bool(dilatation)).sum())
