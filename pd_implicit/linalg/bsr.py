"""CSR to BSR without SciPy's copies: the assembler's CSR has dense, sorted ``bs x bs`` blocks, so its values can
be reshuffled into BSR in parallel (:func:`to_bsr`) or reordered in place (:func:`to_bsr_inplace`, the matrix
consumed); other matrices go through SciPy's ``tobsr``.  Used by :mod:`pd_implicit.linalg.multigrid` and the
direct solver's pinned operator.  Also the transposed product ``A^T x`` on threads without ``A^T``
(:func:`transpose_row_ranges`, :func:`_rmatvec_ranges`: the V-cycle's restriction ``P^T r``).
"""
from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp


def _csr(A):
    """CSR with sorted, summed (canonical) indices, as the kernels assume."""
    A = sp.csr_matrix(A)
    if not A.has_canonical_format:
        A = A.copy()
        A.sum_duplicates()
    return A


@nb.njit(cache=True)
def _csr_has_dense_blocks(indptr, indices, bs):
    """True if every point's ``bs`` rows store the same columns, in whole sorted ``bs``-blocks (the
    assembler's layout), so that :func:`_csr_to_bsr` applies."""
    npt = (indptr.shape[0] - 1) // bs
    for i in range(npt):
        r0 = i * bs
        s0 = indptr[r0]
        n0 = indptr[r0 + 1] - s0
        if n0 % bs:
            return False
        for a in range(1, bs):
            if indptr[r0 + a + 1] - indptr[r0 + a] != n0:
                return False
        for q in range(n0):
            c0 = indices[s0 + (q // bs) * bs]
            if c0 % bs or indices[s0 + q] != c0 + q % bs or (q >= bs and c0 <= indices[s0 + q - bs]):
                return False
            for a in range(1, bs):
                if indices[indptr[r0 + a] + q] != indices[s0 + q]:
                    return False
    return True


@nb.njit(cache=True, parallel=True)
def _csr_to_bsr(indptr, indices, data, bs):
    """BSR arrays (bptr, bind, bdata) of a CSR matrix with dense sorted blocks (checked by
    :func:`_csr_has_dense_blocks`)."""
    npt = (indptr.shape[0] - 1) // bs
    bptr = np.zeros(npt + 1, dtype=np.int64)
    for i in range(npt):
        bptr[i + 1] = bptr[i] + (indptr[i * bs + 1] - indptr[i * bs]) // bs
    bind = np.empty(bptr[-1], dtype=np.int64)
    bdata = np.empty((bptr[-1], bs, bs))
    for i in nb.prange(npt):
        for q in range(bptr[i + 1] - bptr[i]):
            k = bptr[i] + q
            bind[k] = indices[indptr[i * bs] + q * bs] // bs
            for a in range(bs):
                s = indptr[i * bs + a] + q * bs
                for c in range(bs):
                    bdata[k, a, c] = data[s + c]
    return bptr, bind, bdata


@nb.njit(cache=True)
def _csr_to_bsr_inplace(indptr, indices, data, bs, bptr, bind):
    """Reorder the values of a dense-block CSR matrix into BSR order within ``data`` itself (each block row's
    values stay in their own segment: row-major over the rows becomes block after block) and fill the block
    column indices ``bind``."""
    npt = (indptr.shape[0] - 1) // bs
    for i in range(npt):
        nbk = bptr[i + 1] - bptr[i]
        base = indptr[i * bs]
        seg = data[base: base + nbk * bs * bs].copy()
        for q in range(nbk):
            bind[bptr[i] + q] = indices[base + q * bs] // bs
            for a in range(bs):
                for c in range(bs):
                    data[base + (q * bs + a) * bs + c] = seg[a * nbk * bs + q * bs + c]


def to_bsr_inplace(A, bs: int):
    """``A`` (CSR with the assembler's dense sorted blocks) as BSR without a second copy of its values: they
    are reordered in place (A is consumed: do not use it afterwards) and only the block column indices are
    new (1/bs^2 of the entries). The bond-only operator of a 1000 x 1000 plate is 3 GB; a copy at the
    conversion was 3 GB more at the peak. Other matrices: :func:`to_bsr`."""
    A = _csr(A)
    if A.shape[0] % bs or not _csr_has_dense_blocks(A.indptr, A.indices, bs):
        return to_bsr(A, bs)
    npt = A.shape[0] // bs
    bptr = np.zeros(npt + 1, dtype=np.int64)
    bptr[1:] = np.cumsum((A.indptr[bs::bs] - A.indptr[0:-1:bs]) // (bs * bs))     # blocks per block row
    if bptr[-1] * bs * bs != A.data.shape[0]:                 # the kernel writes bind[bptr[i] + q]
        raise ValueError("to_bsr_inplace: the CSR blocks are not dense")
    idx = np.int32 if bptr[-1] < np.iinfo(np.int32).max else np.int64
    bind = np.empty(bptr[-1], dtype=idx)
    _csr_to_bsr_inplace(A.indptr, A.indices, A.data, bs, bptr, bind)
    return sp.bsr_matrix((A.data.reshape(-1, bs, bs), bind, bptr.astype(idx)), shape=A.shape, copy=False)


def to_bsr(A, bs: int):
    """``A`` as a BSR matrix with ``bs x bs`` blocks; a parallel reshuffle when A has the assembler's
    dense-block CSR layout (SciPy's ``tobsr`` took 0.15-0.3 s on the seed's plate), else SciPy's."""
    if sp.issparse(A) and A.format == "bsr" and A.blocksize == (bs, bs):
        return A
    A = _csr(A)
    if A.shape[0] % bs:
        raise ValueError(f"{A.shape[0]} DOFs are not whole blocks of {bs}")
    if _csr_has_dense_blocks(A.indptr, A.indices, bs):
        bptr, bind, bdata = _csr_to_bsr(A.indptr, A.indices, A.data, bs)
        return sp.bsr_matrix((bdata, bind, bptr), shape=A.shape)
    return A.tobsr(blocksize=(bs, bs))


# ---------------------------------------------------------------- the restriction A^T x on threads
@nb.njit(cache=True)
def transpose_row_ranges(bptr, bind, n_cols, nchunks):
    """For the block columns cut into ``nchunks`` equal ranges, the block rows ``[lo[c], hi[c])`` that hold a block
    of range ``c`` (``lo = hi = 0`` for a range without one): what :func:`_rmatvec_ranges` scans per range."""
    size = (n_cols + nchunks - 1) // nchunks
    lo = np.full(nchunks, bptr.shape[0], dtype=np.int64)
    hi = np.zeros(nchunks, dtype=np.int64)
    for i in range(bptr.shape[0] - 1):
        for k in range(bptr[i], bptr[i + 1]):
            c = bind[k] // size
            if i < lo[c]:
                lo[c] = i
            if i + 1 > hi[c]:
                hi[c] = i + 1
    for c in range(nchunks):
        if hi[c] == 0:
            lo[c] = 0
    return lo, hi


@nb.njit(cache=True, parallel=True)
def _rmatvec_ranges(bptr, bind, bdata, x, out, lo, hi):
    """``out = A^T x`` on threads, one range of block columns a task (``lo``, ``hi``: :func:`transpose_row_ranges`):
    each task zeroes its own entries of ``out`` and adds the products of the blocks of its columns from the rows
    ``lo..hi`` in row order, so every entry receives the same additions in the same order as the serial scatter
    (``pd_implicit.linalg.multigrid._bsr_rmatvec``, bit for bit SciPy's ``A.T.tobsr() @ x``).  The rows next to a
    range boundary are read by both tasks."""
    bs = bdata.shape[1]
    nc = bdata.shape[2]
    nchunks = lo.shape[0]
    n_cols = out.shape[0] // nc
    size = (n_cols + nchunks - 1) // nchunks
    for c in nb.prange(nchunks):
        c0 = c * size
        c1 = min(n_cols, c0 + size)
        for q in range(c0 * nc, c1 * nc):
            out[q] = 0.0
        for i in range(lo[c], hi[c]):
            for k in range(bptr[i], bptr[i + 1]):
                col = bind[k]
                if col < c0 or col >= c1:
                    continue
                j = col * nc
                for t in range(nc):
                    s = out[j + t]
                    for a in range(bs):
                        s += bdata[k, a, t] * x[i * bs + a]
                    out[j + t] = s
