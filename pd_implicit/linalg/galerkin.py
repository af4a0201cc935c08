"""The Galerkin coarse operator ``P^T A P`` of the finest level in one pass over coarse rows, on threads.

``A`` is the bond-only operator in BSR (``bs x bs`` blocks, float64 or float32 values), ``P`` the smoothed
prolongator in BSR (``bs x nc`` blocks, float64, or float32 with a float32 A).  Coarse row ``a``:

1. ``W = sum_{i : P[i,a] != 0} P[i,a]^T A[i,:]``, a row over the fine points (``nc x bs`` blocks);
2. ``Ac[a,:] = sum_j W[j] P[j,:]``, the blocks in sorted column order.

Every coarse row is computed on its own (no write races, no transposed copy of A and no intermediate ``A P`` of
the plate: SciPy's ``P^T (A P)`` needed those, chunked, and a float64 copy of each chunk of a float32 A), with
the products accumulated in float64.  The arithmetic is SciPy's two products reassociated (about the same
flops); the sums run in another order, so the result agrees with SciPy's to rounding, not bit for bit
(tests/linalg/test_galerkin.py).  Kernels take arrays and fill arrays; :func:`galerkin_product` orchestrates.
"""
from __future__ import annotations

import numba as nb
import numpy as np
import scipy.sparse as sp

from .parallel import n_chunks, use_threads
from .sorting import argsort_distinct


@nb.njit(cache=True)
def _row_reach(a, tptr, trow, bptr, bind, pptr, pcol, slotj, js, slotb, bs_):
    """Distinct fine points ``js[:mj]`` reached by coarse row a through A, and distinct coarse columns ``bs_[:mb]``
    reached through P from those; leaves ``slotj`` and ``slotb`` reset.  Returns ``(mj, mb)``."""
    mj = 0
    for t in range(tptr[a], tptr[a + 1]):
        i = trow[t]
        for kk in range(bptr[i], bptr[i + 1]):
            j = bind[kk]
            if slotj[j] < 0:
                slotj[j] = mj
                js[mj] = j
                mj += 1
    mb = 0
    for q in range(mj):
        j = js[q]
        slotj[j] = -1
        for kp in range(pptr[j], pptr[j + 1]):
            b = pcol[kp]
            if slotb[b] < 0:
                slotb[b] = mb
                bs_[mb] = b
                mb += 1
    for q in range(mb):
        slotb[bs_[q]] = -1
    return mj, mb


@nb.njit(cache=True)
def _galerkin_count_rows(lo, hi, tptr, trow, bptr, bind, pptr, pcol, nfine, ncoarse, maxreach, cnt, reach):
    """Blocks ``cnt[a]`` of coarse rows ``lo <= a < hi`` and the fine points ``reach[a]`` each row gathers."""
    slotj = -np.ones(nfine, dtype=np.int64)
    slotb = -np.ones(ncoarse, dtype=np.int64)
    js = np.empty(maxreach, dtype=np.int64)
    bs_ = np.empty(ncoarse, dtype=np.int64)
    for a in range(lo, hi):
        mj, mb = _row_reach(a, tptr, trow, bptr, bind, pptr, pcol, slotj, js, slotb, bs_)
        cnt[a] = mb
        reach[a] = mj


@nb.njit(cache=True)
def _galerkin_fill_rows(lo, hi, tptr, trow, tblk, bptr, bind, bdata, pptr, pcol, pdat, nfine, ncoarse, maxreach,
                        maxcnt, cptr, cind, cdat):
    """Coarse rows ``lo <= a < hi`` of ``P^T A P`` (module docstring) into ``cind``, ``cdat`` at ``cptr``."""
    bs = bdata.shape[1]
    nc = pdat.shape[2]
    slotj = -np.ones(nfine, dtype=np.int64)
    slotb = -np.ones(ncoarse, dtype=np.int64)
    js = np.empty(maxreach, dtype=np.int64)
    W = np.zeros((maxreach, nc, bs))
    cols = np.empty(maxcnt, dtype=np.int64)
    acc = np.zeros((maxcnt, nc, nc))
    order = np.empty(maxcnt, dtype=np.int64)
    for a in range(lo, hi):
        mj = 0
        for t in range(tptr[a], tptr[a + 1]):
            i = trow[t]
            k = tblk[t]
            for kk in range(bptr[i], bptr[i + 1]):
                j = bind[kk]
                sl = slotj[j]
                if sl < 0:
                    sl = mj
                    slotj[j] = mj
                    js[mj] = j
                    mj += 1
                    for u in range(nc):
                        for c in range(bs):
                            W[sl, u, c] = 0.0
                for u in range(nc):
                    for c in range(bs):
                        s = 0.0
                        for r in range(bs):
                            s += np.float64(pdat[k, r, u]) * bdata[kk, r, c]    # exact for two float32
                        W[sl, u, c] += s
        mb = 0
        for q in range(mj):
            j = js[q]
            slotj[j] = -1
            for kp in range(pptr[j], pptr[j + 1]):
                b = pcol[kp]
                sb = slotb[b]
                if sb < 0:
                    sb = mb
                    slotb[b] = mb
                    cols[mb] = b
                    mb += 1
                    for u in range(nc):
                        for v in range(nc):
                            acc[sb, u, v] = 0.0
                for u in range(nc):
                    for v in range(nc):
                        s = 0.0
                        for c in range(bs):
                            s += W[q, u, c] * pdat[kp, c, v]
                        acc[sb, u, v] += s
        argsort_distinct(cols, np.int64(mb), order)   # not mb: typing saw Literal[int](0) first, a needless compile
        w = cptr[a]
        for q in range(mb):
            t = order[q]
            slotb[cols[t]] = -1
            cind[w] = cols[t]
            for u in range(nc):
                for v in range(nc):
                    cdat[w, u, v] = acc[t, u, v]
            w += 1


@nb.njit(cache=True, parallel=True)
def _galerkin_count(tptr, trow, bptr, bind, pptr, pcol, nfine, ncoarse, maxreach, nchunks):
    cnt = np.zeros(ncoarse, dtype=np.int64)
    reach = np.zeros(ncoarse, dtype=np.int64)
    chunk = (ncoarse + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _galerkin_count_rows(np.int64(ch) * chunk, min(ncoarse, (np.int64(ch) + 1) * chunk), tptr, trow, bptr, bind,
                             pptr, pcol, nfine, ncoarse, maxreach, cnt, reach)
    return cnt, reach


@nb.njit(cache=True, parallel=True)
def _galerkin_fill(tptr, trow, tblk, bptr, bind, bdata, pptr, pcol, pdat, nfine, ncoarse, maxreach, maxcnt, cptr,
                   cind, cdat, nchunks):
    chunk = (ncoarse + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _galerkin_fill_rows(np.int64(ch) * chunk, min(ncoarse, (np.int64(ch) + 1) * chunk), tptr, trow, tblk, bptr,
                            bind, bdata, pptr, pcol, pdat, nfine, ncoarse, maxreach, maxcnt, cptr, cind, cdat)


def galerkin_product(A, P):
    """``P^T A P`` in BSR (``nc x nc`` blocks, float64, sorted block columns); A in BSR (``bs x bs``), P in BSR
    (``bs x nc``) over the same block rows."""
    bs = A.blocksize[0]
    nc = P.blocksize[1]
    nfine = A.shape[0] // bs
    ncoarse = P.shape[1] // nc
    bptr, bind, bdata = A.indptr, A.indices, A.data
    pptr, pcol, pdat = P.indptr, P.indices, P.data
    # P^T's pattern: for each coarse column a, the fine rows i and P's block index of P[i, a]
    # (int32 when P's blocks are fewer than 2^31: at 2000 x 2000 points 13 M of them, 8 bytes each saved)
    ix = np.int32 if pcol.shape[0] < np.iinfo(np.int32).max else np.int64
    tblk = np.argsort(pcol, kind="stable").astype(ix)
    trow = np.repeat(np.arange(nfine, dtype=ix), np.diff(pptr))[tblk]
    tptr = np.zeros(ncoarse + 1, dtype=np.int64)
    np.cumsum(np.bincount(pcol, minlength=ncoarse), out=tptr[1:])
    # fine points a coarse row can reach: at most (its P^T entries) x (A's longest block row)
    per = np.diff(tptr) * int(np.diff(bptr).max(initial=0))
    maxreach = int(min(nfine, per.max(initial=1)))
    threads = use_threads(nfine)
    nch = n_chunks(ncoarse)
    if threads:
        cnt, reach = _galerkin_count(tptr, trow, bptr, bind, pptr, pcol, nfine, ncoarse, maxreach, nch)
    else:
        cnt = np.zeros(ncoarse, dtype=np.int64)
        reach = np.zeros(ncoarse, dtype=np.int64)
        _galerkin_count_rows(0, ncoarse, tptr, trow, bptr, bind, pptr, pcol, nfine, ncoarse, maxreach, cnt, reach)
    cptr = np.zeros(ncoarse + 1, dtype=np.int64)
    np.cumsum(cnt, out=cptr[1:])
    maxreach = int(reach.max(initial=1))
    maxcnt = int(cnt.max(initial=1))
    idx = np.int32 if cptr[-1] < np.iinfo(np.int32).max else np.int64
    cind = np.empty(cptr[-1], dtype=idx)
    cdat = np.empty((cptr[-1], nc, nc))
    if threads:
        _galerkin_fill(tptr, trow, tblk, bptr, bind, bdata, pptr, pcol, pdat, nfine, ncoarse, maxreach, maxcnt, cptr,
                       cind, cdat, nch)
    else:
        _galerkin_fill_rows(0, ncoarse, tptr, trow, tblk, bptr, bind, bdata, pptr, pcol, pdat, nfine, ncoarse,
                            maxreach, maxcnt, cptr, cind, cdat)
    out = sp.bsr_matrix((cdat, cind, cptr.astype(idx)), shape=(ncoarse * nc, ncoarse * nc), copy=False)
    out.has_sorted_indices = True
    return out
