"""Leaf kernels of :mod:`pd_implicit.core.energy`'s row loops, which evaluate no bond factor: a block row's column
points (``_collect``) and the assembler's first pass (the row sizes), a block row's work arrays, its blocks written into BSR in sorted column order, and NumPy's pairwise summation order (so that row sums
of ``|K|`` are bit for bit those of NumPy on the assembled matrix).

Numba caches a kernel keyed on its own source file; a kernel of ``energy.py`` that calls one of these compiles it
in, so an edit here needs the callers' caches refreshed (``touch pd_implicit/core/energy.py`` and, for
``_bond_index``, ``pd_implicit/core/internal_force.py`` and ``pd_implicit/post/gradient.py``; or an empty
``NUMBA_CACHE_DIR``).  The bond factor and everything that evaluates it stay in ``energy.py`` for that reason.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ..linalg.sorting import argsort_distinct


@nb.njit(cache=True)
def _workspace(n_real, maxs, nc):
    """The work arrays of one block row of K (:func:`_row_entries`): ``slot`` (n_real, -1 = not in the row),
    ``pts``, ``levs`` (maxs), ``vals`` (maxs, nc, nc) and the small vectors ``e, ek, gk, gj, bkp``."""
    return (-np.ones(n_real, dtype=np.int64), np.empty(maxs, dtype=np.int64), np.empty(maxs, dtype=np.int64),
            np.zeros((maxs, nc, nc)), np.zeros(nc), np.zeros(nc), np.zeros(3), np.zeros(3), np.zeros(nc))


@nb.njit(cache=True)
def _emit_block_row(nc, r, ns, pts, vals, bptr, bind, bdata, diag):
    """Write block row r of the bond-only operator into BSR arrays, blocks in sorted column order (every
    ``nc x nc`` block of a one-horizon row is structural), cast to ``bdata``'s dtype; its diagonal block also
    into ``diag`` (float64)."""
    order = np.empty(ns, dtype=np.int64)
    argsort_distinct(pts, ns, order)
    w = bptr[r]
    for q in range(ns):
        t = order[q]
        pt = pts[t]
        bind[w] = pt
        for ci in range(nc):
            for cj in range(nc):
                bdata[w, ci, cj] = vals[t, ci, cj]
        if pt == r:
            for ci in range(nc):
                for cj in range(nc):
                    diag[r, ci, cj] = vals[t, ci, cj]
        w += 1


@nb.njit(cache=True)
def _pairwise_block(buf, lo, n):
    """``sum(buf[lo:lo + n])`` for n <= 128 in NumPy's order (``DOUBLE_pairwise_sum``'s leaves: sequential below
    8 terms, else 8 accumulators, combined as ((0+1)+(2+3))+((4+5)+(6+7)), then the rest in order)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += buf[lo + i]
        return res
    r0, r1, r2, r3 = buf[lo], buf[lo + 1], buf[lo + 2], buf[lo + 3]
    r4, r5, r6, r7 = buf[lo + 4], buf[lo + 5], buf[lo + 6], buf[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += buf[lo + i]
        r1 += buf[lo + i + 1]
        r2 += buf[lo + i + 2]
        r3 += buf[lo + i + 3]
        r4 += buf[lo + i + 4]
        r5 += buf[lo + i + 5]
        r6 += buf[lo + i + 6]
        r7 += buf[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += buf[lo + i]
        i += 1
    return res


@nb.njit(cache=True)
def _pairwise(buf, lo, n, s_lo, s_n, s_acc, s_state):
    """``sum(buf[lo:lo + n])`` in NumPy's pairwise order (above 128 terms: the halves split at a multiple of 8,
    ``left + right``), so that a row sum is bit for bit ``np.add.reduceat``'s.  The recursion is unrolled on
    the stacks ``s_*`` (64 deep; a cached Numba function that recurses crashed when loaded from the cache)."""
    if n <= 128:
        return _pairwise_block(buf, lo, n)
    top = 0
    s_lo[0] = lo
    s_n[0] = n
    s_state[0] = 0           # 0: not split yet, 1: left half pending, 2: left half summed (in s_acc)
    while True:
        m = s_n[top]
        if m > 128 and s_state[top] == 0:
            h = m // 2
            h -= h % 8
            s_state[top] = 1
            s_lo[top + 1] = s_lo[top]
            s_n[top + 1] = h
            s_state[top + 1] = 0
            top += 1
            continue
        v = _pairwise_block(buf, s_lo[top], m)
        top -= 1
        while top >= 0 and s_state[top] == 2:
            v = s_acc[top] + v
            top -= 1
        if top < 0:
            return v
        s_acc[top] = v
        s_state[top] = 2
        h = s_n[top] // 2
        h -= h % 8
        s_lo[top + 1] = s_lo[top] + h
        s_n[top + 1] = s_n[top] - h
        s_state[top + 1] = 0
        top += 1


@nb.njit(cache=True, inline="always")
def _add_slot(pt, lev, slot, pts, levs, ns):
    sl = slot[pt]
    if sl < 0:
        slot[pt] = ns
        pts[ns] = pt
        levs[ns] = lev
        return ns + 1
    if lev < levs[sl]:
        levs[sl] = lev
    return ns


@nb.njit(cache=True, inline="always")
def _bond_index(fam_ptr, fam_off, p, o, n_off):
    """The bond of p's family with offset o (its index into ``fam_j``), -1 if p has none (cut, outside the
    plate, or in a hole).  A family lists its bonds in increasing offset order (``grid._families``), so a
    complete family (most points) holds offset o at ``fam_ptr[p] + o``; the others are searched by bisection."""
    lo = fam_ptr[p]
    hi = fam_ptr[p + 1]
    if hi - lo == n_off:
        return lo + o
    while lo < hi:
        mid = (lo + hi) // 2
        if fam_off[mid] < o:
            lo = mid + 1
        else:
            hi = mid
    if lo < fam_ptr[p + 1] and fam_off[lo] == o:
        return lo
    return -1


@nb.njit(cache=True)
def _collect(r, rep, rep2, is_real, fam_ptr, fam_j, fam_off, img_ptr, img, slot, pts, levs, with_dil, line):
    """Column points of block row r with level 1 (bond neighbour or self), 2 (on a bond line: the point
    ``2 k - p`` of a neighbour k of an image p, which the second-order shear strain of k's bond couples to p;
    only with ``line``) or 3 (via a dilatation); a ghost's second entry (``rep2``, -1 where unused) is a column as
    its first."""
    ns = 0
    ns = _add_slot(r, 1, slot, pts, levs, ns)
    for ii in range(img_ptr[r], img_ptr[r + 1]):
        p = img[ii]
        if rep2[p] >= 0:    # a clamped ghost's own two entries (one of them r)
            ns = _add_slot(rep[p], 1, slot, pts, levs, ns)
            ns = _add_slot(rep2[p], 1, slot, pts, levs, ns)
        for b in range(fam_ptr[p], fam_ptr[p + 1]):
            q = fam_j[b]
            if not (is_real[p] or is_real[q]):
                continue
            rq = rep[q]
            if rq >= 0:
                ns = _add_slot(rq, 1, slot, pts, levs, ns)
            rq = rep2[q]
            if rq >= 0:
                ns = _add_slot(rq, 1, slot, pts, levs, ns)
        if not with_dil:
            continue
        # dilatations of plate points k2 whose family holds p (or k2 == p)
        for t in range(fam_ptr[p] - 1, fam_ptr[p + 1]):
            k2 = p if t < fam_ptr[p] else fam_j[t]
            if not is_real[k2]:
                continue
            o_t = fam_off[t] if (line and t >= fam_ptr[p]) else -1
            ns = _add_slot(k2, 3, slot, pts, levs, ns)
            for b2 in range(fam_ptr[k2], fam_ptr[k2 + 1]):
                lev = 2 if fam_off[b2] == o_t else 3
                rq = rep[fam_j[b2]]
                if rq >= 0:
                    ns = _add_slot(rq, lev, slot, pts, levs, ns)
                rq = rep2[fam_j[b2]]
                if rq >= 0:
                    ns = _add_slot(rq, lev, slot, pts, levs, ns)
    return ns


@nb.njit(cache=True, inline="always")
def _structural(op, lev, ci, cj):
    # out of plane, couplings through a dilatation only (level 3) touch the rotations only; on a bond line
    # (level 2) the second-order shear strain adds w-rotation couplings (never w-w)
    return (not op) or lev == 1 or (ci > 0 and cj > 0) or (lev == 2 and (ci > 0 or cj > 0))


@nb.njit(cache=True)
def _row_sizes_chunk(rows, lo, hi, op, nc, n_real, rep, rep2, is_real, fam_ptr, fam_j, fam_off, img_ptr, img, maxs,
                     with_dil, line, row_nnz):
    """Rows ``rows[lo:hi]`` of :func:`_row_sizes` (the serial range helper: the parallel loop only calls it)."""
    slot = -np.ones(n_real, dtype=np.int64)
    pts = np.empty(maxs, dtype=np.int64)
    levs = np.empty(maxs, dtype=np.int64)
    for t0 in range(lo, hi):
        r = rows[t0]
        ns = _collect(r, rep, rep2, is_real, fam_ptr, fam_j, fam_off, img_ptr, img, slot, pts, levs, with_dil, line)
        n1 = 0
        n2 = 0
        for t in range(ns):
            if levs[t] == 1:
                n1 += 1
            elif levs[t] == 2:
                n2 += 1
            slot[pts[t]] = -1
        n3 = ns - n1 - n2
        for ci in range(nc):
            if op:
                row_nnz[r * nc + ci + 1] = 3 * n1 + 2 * n2 if ci == 0 else 3 * n1 + 3 * n2 + 2 * n3
            else:
                row_nnz[r * nc + ci + 1] = nc * ns


@nb.njit(cache=True, parallel=True)
def _row_sizes(rows, op, nc, n_real, rep, rep2, is_real, fam_ptr, fam_j, fam_off, img_ptr, img, nchunks, maxs, with_dil,
               line):
    """Pass 1 of the assembly: the number of stored entries of the block rows ``rows`` (CSR ``indptr`` increments,
    0 for the other rows), on threads (the serial path calls :func:`_row_sizes_chunk` from Python)."""
    row_nnz = np.zeros(n_real * nc + 1, dtype=np.int64)
    n = rows.shape[0]
    chunk = (n + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _row_sizes_chunk(rows, np.int64(ch) * chunk, min(n, (np.int64(ch) + 1) * chunk), op, nc, n_real, rep, rep2,
                         is_real, fam_ptr, fam_j, fam_off, img_ptr, img, maxs, with_dil, line, row_nnz)
    return row_nnz
