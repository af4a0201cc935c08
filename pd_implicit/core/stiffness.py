"""The global stiffness of one DOF block: the exact Hessian of the discrete energy, assembled directly in CSR.

The energy and the kernel are in :mod:`pd_implicit.core.energy` (read its docstring).  The DOFs of the
assembled matrix are the plate points' components, point-major (``dof = point * nc + component``).  Ghost
contributions are folded in as ``P^T K P`` while assembling, so the matrix returned is already the reduced
one.  The dilatation terms couple a point with the neighbours of its neighbours: a stencil of radius
2 delta (about 215 nonzeros a row out of plane at delta = 3.015 dx).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from ..linalg.parallel import n_chunks, use_threads
from .energy import _assemble_bsr, _assemble_bsr_chunk, _assemble_chunk, _assemble_csr, _bself
from .rows import _row_sizes, _row_sizes_chunk
from .grid import BLOCK_COMPONENTS, Grid, block_size, opposite_offsets


def _max_slots(grid: Grid) -> int:
    # column points of a row lie within two horizons (plus one cell of the ghost images, and one more for the
    # second entries of clamped ghosts)
    R = int(math.ceil(grid.delta / grid.dx + 0.5))
    return (4 * R + (7 if (grid.rep2 >= 0).any() else 3)) ** 2


def shear_opposites(grid: Grid, consts, block: str) -> np.ndarray:
    """The kernels' ``opp`` argument: :func:`pd_implicit.core.grid.opposite_offsets` for the out-of-plane block
    with the second-order shear strain (``consts.shear_second_difference > 0``), else empty (the trapezoid strain;
    in plane there is no shear)."""
    if block == "out_of_plane" and consts.shear_second_difference > 0.0:
        return opposite_offsets(grid)
    return np.zeros(0, dtype=np.int64)


def block_signs(grid: Grid, block: str) -> np.ndarray:
    return np.ascontiguousarray(grid.sign[:, list(BLOCK_COMPONENTS[block])])


def block_signs2(grid: Grid, block: str) -> np.ndarray:
    """The weights of the ghosts' second entries (clamped layers; 0 elsewhere) on the block's components."""
    return np.ascontiguousarray(grid.sign2[:, list(BLOCK_COMPONENTS[block])])


def assemble(grid: Grid, consts, fac: np.ndarray, mu: float, block: str, *,
             dilatation: bool = True, nchunks: int | None = None) -> sp.csr_matrix:
    """Stiffness of one DOF block (``"in_plane"`` or ``"out_of_plane"``) over the plate points.

    ``consts`` is a :class:`~pd_implicit.core.constants.PDConstants`; ``fac``, ``mu`` the surface-correction
    factors and their bond-averaging weight (:func:`pd_implicit.core.correction.surface_factors`).
    ``dilatation=False`` leaves out the dilatation (a theta^2) terms: a bond-only operator with the
    one-horizon stencil (about half the nonzeros), spectrally close to K, used to build preconditioners.
    On threads from :data:`pd_implicit.linalg.parallel.PARALLEL_MIN_POINTS` points (``nchunks`` chunks of rows).
    """
    a, b, d, cs, op, nc, is_real, threads, nchunks, fac = _block_setup(grid, consts, block, fac, nchunks)
    bself = None
    if dilatation:
        bself = _bself(op, nc, d, float(mu), grid.n_all, is_real, grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi,
                       grid.off_c, grid.off_s, grid.off_vol, fac)
    opp = shear_opposites(grid, consts, block)
    row_nnz = _row_nnz(grid, op, nc, is_real, bool(dilatation), threads, nchunks, bool(dilatation and opp.size))
    args = (op, nc, b, d, cs, grid.area, 2.0 * grid.area * a, grid.n_real, grid.rep, block_signs(grid, block),
            grid.rep2, block_signs2(grid, block), is_real,
            grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi, grid.off_c, grid.off_s, grid.off_vol, fac, float(mu),
            opp, float(consts.shear_second_difference), grid.img_ptr, grid.img, _max_slots(grid), bool(dilatation), bself)
    if threads:     # the kernel allocates the arrays (not NumPy: huge pages, see _assemble_csr)
        indptr, indices, data = _assemble_csr(int(nchunks), *args, row_nnz)
    else:       # the kernel's one chunk, called from here: the parallel kernel is not compiled (pd_implicit.linalg.parallel)
        indptr = np.cumsum(row_nnz)
        indices = np.empty(indptr[-1], dtype=np.int32)
        data = np.empty(indptr[-1], dtype=np.float64)
        _assemble_chunk(0, grid.n_real, *args, indptr, indices, data)
    n = grid.n_real * nc
    if indptr[-1] < np.iinfo(np.int32).max:
        indptr = indptr.astype(np.int32)
    K = sp.csr_matrix((data, indices, indptr), shape=(n, n))
    K.has_sorted_indices = True
    return K


def assemble_bond_only_bsr(grid: Grid, consts, fac: np.ndarray, mu: float, block: str, *, dtype=np.float64,
                           nchunks: int | None = None):
    """The bond-only operator (:func:`assemble` with ``dilatation=False``) written as BSR directly: ``(A, diag)``
    with A a ``bsr_matrix`` of ``nc x nc`` blocks whose values are ``dtype`` (float64: bit for bit
    ``to_bsr_inplace(assemble(..., dilatation=False))``; float32: the same values rounded, for building a
    preconditioner) and ``diag`` its diagonal blocks in float64, (n_real, nc, nc), unrounded.

    Memory at the peak: the values and one int32 block column index per block (no CSR column index per entry,
    no copy at a conversion): at 1000 x 1000 points 2.5 KB a point in float64, 1.3 KB in float32, against the
    CSR's 3.7 KB.
    """
    a, b, d, cs, op, nc, is_real, threads, nchunks, fac = _block_setup(grid, consts, block, fac, nchunks)
    row_nnz = _row_nnz(grid, op, nc, is_real, False, threads, nchunks, False)
    bptr = np.zeros(grid.n_real + 1, dtype=np.int64)
    np.cumsum(row_nnz[1::nc][: grid.n_real] // nc, out=bptr[1:])     # one-horizon rows: nc entries per block
    args = (op, nc, b, cs, grid.area, grid.n_real, grid.rep, block_signs(grid, block),
            grid.rep2, block_signs2(grid, block), is_real, grid.fam_ptr,
            grid.fam_j, grid.fam_off, grid.off_xi, grid.off_c, grid.off_s, grid.off_vol, fac, kernel_mu(fac, mu),
            grid.img_ptr, grid.img, _max_slots(grid))
    like = np.zeros(0, dtype=dtype)
    if threads:
        bind, bdata, diag = _assemble_bsr(int(nchunks), *args, bptr, like)
    else:
        bind = np.empty(bptr[-1], dtype=np.int32)
        bdata = np.empty((bptr[-1], nc, nc), dtype=like.dtype)
        diag = np.zeros((grid.n_real, nc, nc))
        _assemble_bsr_chunk(0, grid.n_real, *args, bptr, bind, bdata, diag)
    if bptr[-1] < np.iinfo(np.int32).max:
        bptr = bptr.astype(np.int32)
    n = grid.n_real * nc
    A = sp.bsr_matrix((bdata, bind, bptr), shape=(n, n), copy=False)
    A.has_sorted_indices = True
    return A, diag


def _block_setup(grid: Grid, consts, block: str, fac, nchunks):
    """What both assemblers start from: the block's constants, its kind and size, the plate-point mask, whether
    to run on threads and in how many chunks, and ``fac`` as a contiguous array."""
    a, b, d, cs = consts.block(block)
    is_real = np.zeros(grid.n_all, dtype=np.bool_)
    is_real[: grid.n_real] = True
    nchunks = n_chunks(grid.n_real) if nchunks is None else nchunks
    return (a, b, d, cs, block == "out_of_plane", block_size(block), is_real, use_threads(grid.n_real), nchunks,
            np.ascontiguousarray(fac))


def kernel_mu(fac, mu):
    """``mu`` as the bond-factor kernels take it: None for the moments scheme without averaging (eleven columns,
    mu = 0; :func:`pd_implicit.core.energy.bond_factor` then compiles the polynomial only, the same values;
    ``_bond_coefficients_rows`` alone compiled in 1.9-2.0 s instead of 2.6-2.9 s, a gain of the whole demo's first
    run not shown: docs/performance.md), else a float."""
    return None if fac.shape[1] != 6 and float(mu) == 0.0 else float(mu)


def _row_nnz(grid: Grid, op: bool, nc: int, is_real, dilatation: bool, threads: bool, nchunks: int,
             line: bool) -> np.ndarray:
    """The assembler's first pass: stored entries per row (``indptr`` increments, leading 0); ``line``: the
    second-order shear strain's couplings along the bond lines (:func:`pd_implicit.core.rows._collect`)."""
    args = (op, nc, grid.n_real, grid.rep, grid.rep2, is_real, grid.fam_ptr, grid.fam_j, grid.fam_off, grid.img_ptr,
            grid.img, _max_slots(grid), dilatation, bool(line and op))
    bulk = bulk_rows(grid)
    first = np.flatnonzero(bulk)[:1]
    rows = np.union1d(np.flatnonzero(~bulk), first)     # every other row, and one bulk row for all of them
    if threads:
        row_nnz = _row_sizes(rows, *args[:11], int(nchunks), *args[11:])
    else:
        row_nnz = np.zeros(grid.n_real * nc + 1, dtype=np.int64)
        _row_sizes_chunk(rows, 0, rows.shape[0], *args, row_nnz)
    if first.size:
        sizes = row_nnz[1:].reshape(grid.n_real, nc)
        sizes[bulk] = sizes[first[0]]
    return row_nnz


def bulk_rows(grid: Grid) -> np.ndarray:
    """Plate points whose block row of K has the bulk's pattern: no ghost image, and every point within one bond
    (the point itself included) a plate point with a complete family of plate points.  The columns a row collects
    (:func:`pd_implicit.core.rows._collect`: neighbours, their neighbours through the dilatations, the points on the
    bond lines) then form the same lattice stencil about every such row, so one row's counts serve them all (the
    count of the seed's quarter plate at dx = 0.00625, 86 % of its rows: 206-216 -> 36 ms, the same entries:
    tests/core/test_stiffness.py)."""
    n_real = grid.n_real
    cnt = np.diff(grid.fam_ptr)
    n_off = grid.off_xi.shape[0]
    owner = np.repeat(np.arange(grid.n_all), cnt)
    outside = np.bincount(owner[grid.fam_j >= n_real], minlength=grid.n_all) > 0
    good = (cnt == n_off) & ~outside          # a complete family of plate points
    good[n_real:] = False
    bad_near = np.bincount(owner[~good[grid.fam_j]], minlength=grid.n_all) > 0
    single = np.diff(grid.img_ptr) == 1
    return good[:n_real] & ~bad_near[:n_real] & single


def count_nonzeros(grid: Grid, block: str, *, dilatation: bool = True, second_order_shear: bool = True) -> int:
    """The number of stored entries :func:`assemble` would produce, without computing them (its first pass):
    what a matrix-free solve reports as ``nnz`` and what the direct solver's memory estimate reads
    (``second_order_shear`` as the constants' :attr:`~pd_implicit.core.constants.PDConstants.second_order_shear`)."""
    op = block == "out_of_plane"
    is_real = np.zeros(grid.n_all, dtype=np.bool_)
    is_real[: grid.n_real] = True
    return int(_row_nnz(grid, op, block_size(block), is_real, bool(dilatation), use_threads(grid.n_real),
                        n_chunks(grid.n_real), bool(dilatation and second_order_shear)).sum())
