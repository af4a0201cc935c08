"""The internal force ``K u`` of one DOF block without K: the gradient of the energy of
:mod:`pd_implicit.core.energy` from its per-bond coefficients (``_bond_coefficients`` there, which evaluates the
bond factors once).  The wrapper is :class:`pd_implicit.core.force.MatrixFreeOperator`.  No bond factor is
evaluated here, so this kernel's cache does not hold ``bond_factor`` (``pd_implicit.core.energy``'s docstring).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ..linalg.parallel import serial_twin
from .rows import _bond_index


@nb.njit(cache=True, parallel=True)
def _internal_force(op, u, alpha, n_real, rep, sgn, rep2, sgn2, fam_ptr, fam_j, fam_off, o_ixi, o_c, o_s,
                    coef, cptr, opp, c2, img_ptr, img, ua, th, sig, col, has, full, out):
    """out = K u for the block (op: out of plane, 3 components; else in plane, 2).

    ``u`` is (n_real, nc); ``ua`` (n_all, nc) and ``th`` (n_all,) are work arrays; ``alpha = 2 A a``;
    ``coef`` the table of coefficient patterns and ``cptr`` each point's first row in it (point k's bond b, of
    ``fam_ptr[k] <= b < fam_ptr[k + 1]``, has ``coef[cptr[k] + b - fam_ptr[k]]``; :func:`coefficient_patterns`);
    out of plane with ``opp`` non-empty, the second-order shear strain with weight ``c2``
    (``pd_implicit.core.energy._shear_terms``; ``coef`` from ``_bond_coefficients`` with ``own_t``): ``sig``
    (n_all, n_off) a work array for each plate point's ``dPi/dGamma`` on its bond of each offset o, in column
    ``col[o]`` (a line's two offsets side by side: the gradient reads both of a neighbour's at once; zero where the
    point has no such bond: allocated zero, never written there), ``has`` (n_all, n_off) True where a point has a bond of that offset, ``full`` (n_all,) True for a complete family;
    so the gradient reads a neighbour's values by offset, without searching its family.  Else the trapezoid strain
    (``sig``, ``has`` unused, may be empty);
    ``o_ixi`` the offsets' reciprocal bond lengths 1/xi (a product per use, not a division: 20 % of the kernel
    serially, measured; the products differ from the quotients in the last bit).
    On threads; below :data:`pd_implicit.linalg.parallel.PARALLEL_MIN_POINTS` points its serial twin
    :data:`_internal_force_serial` runs (the same code, not compiled for threads).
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
        r2 = rep2[p]
        if r2 >= 0:     # a clamped ghost's second entry
            for ci in range(nc):
                ua[p, ci] += sgn2[p, ci] * u[r2, ci]
    second = op and opp.shape[0] > 0
    n_off = o_c.shape[0]
    # ---- pass 2: dilatation of every plate point (ghosts: 0); with the second-order shear strain also
    # dPi/dGamma of each plate point's bonds, ``sig`` (ghosts' bonds: 0)
    for k in nb.prange(n_all):
        t = 0.0
        if k < n_real:
            k0 = ua[k, 0]
            k1 = ua[k, 1]
            k2 = ua[k, 2] if op else 0.0
            lo = fam_ptr[k]
            cb = cptr[k] - lo           # k's coefficients: rows cb + b of the pattern table
            if second and fam_ptr[k + 1] - lo == n_off:
                # a complete family: bond o at lo + o; each line (o, opp[o]) once, its second difference shared
                for o in range(n_off):
                    o2 = opp[o]
                    if o2 < o:
                        continue
                    b1 = lo + o
                    b2 = lo + o2
                    j = fam_j[b1]
                    m = fam_j[b2]
                    c, s = o_c[o], o_s[o]
                    j1 = ua[j, 1]
                    j2 = ua[j, 2]
                    m1 = ua[m, 1]
                    m2 = ua[m, 2]
                    # direction e of bond o; the opposite bond's ds, psi and D change sign with e
                    t += (coef[cb + b1, 0] * (s * (j1 - k1) - c * (j2 - k2))
                          - coef[cb + b2, 0] * (s * (m1 - k1) - c * (m2 - k2)))
                    pk = s * k1 - c * k2
                    pj = s * j1 - c * j2
                    pm = s * m1 - c * m2
                    d2 = c2 * (pj - 2.0 * pk + pm)
                    ix = o_ixi[o]
                    sig[k, col[o]] = coef[cb + b1, 3] * ((ua[j, 0] - k0) * ix - 0.5 * (pk + pj) + d2)
                    sig[k, col[o2]] = coef[cb + b2, 3] * ((ua[m, 0] - k0) * ix + 0.5 * (pk + pm) - d2)
            else:
                for b in range(lo, fam_ptr[k + 1]):
                    j = fam_j[b]
                    o = fam_off[b]
                    c, s = o_c[o], o_s[o]
                    if op:
                        ds = s * (ua[j, 1] - k1) - c * (ua[j, 2] - k2)
                    else:
                        ds = c * (ua[j, 0] - k0) + s * (ua[j, 1] - k1)
                    t += coef[cb + b, 0] * ds
                    if second:
                        pk = s * k1 - c * k2
                        pj = s * ua[j, 1] - c * ua[j, 2]
                        gam = (ua[j, 0] - k0) * o_ixi[o] - 0.5 * (pk + pj)
                        if has[k, opp[o]]:
                            m = fam_j[_bond_index(fam_ptr, fam_off, k, opp[o], n_off)]
                            gam += c2 * (pj - 2.0 * pk + s * ua[m, 1] - c * ua[m, 2])
                        sig[k, col[o]] = coef[cb + b, 3] * gam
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
            p0 = ua[p, 0]
            p1 = ua[p, 1]
            p2 = ua[p, 2] if op else 0.0
            cb = cptr[p] - fam_ptr[p]
            for b in range(fam_ptr[p], fam_ptr[p + 1]):
                j = fam_j[b]
                o = fam_off[b]
                ix, c, s = o_ixi[o], o_c[o], o_s[o]
                # force density along the stretch direction e: bond term + both dilatations
                if op:
                    j1 = ua[j, 1]
                    j2 = ua[j, 2]
                    ds = s * (j1 - p1) - c * (j2 - p2)
                else:
                    ds = c * (ua[j, 0] - p0) + s * (ua[j, 1] - p1)
                q = -coef[cb + b, 2] * ds * ix - alpha * (thp * coef[cb + b, 0] + th[j] * coef[cb + b, 1])
                if second:
                    # (a) p's strain on p -> j, (b) j's on j -> p, (c) j's on j -> 2j - p (energy._shear_terms);
                    # a ghost's sig is 0, a missing bond's too
                    op_ = opp[o]
                    sa = sig[p, col[o]]
                    sr = sig[j, col[op_]]
                    # complete families (most points) hold every offset; the flags' row is read only for the others
                    cm = c2 if (full[p] or has[p, op_]) else 0.0
                    cf = c2 if (full[j] or has[j, o]) else 0.0
                    ft = (0.5 - cf) * sr - (0.5 + 2.0 * cm) * sa + c2 * sig[j, col[o]]
                    g0 += (sr - sa) * ix
                    g1 += q * s + ft * s
                    g2 += -q * c - ft * c
                elif op:
                    # e = (0, s, -c); shear gamma = (w_j - w_p)/xi - (thbar_p + thbar_j)/2
                    gam = (ua[j, 0] - p0) * ix - 0.5 * (s * (p1 + j1) - c * (p2 + j2))
                    sg = coef[cb + b, 3] * gam
                    g0 += -sg * ix
                    g1 += q * s - 0.5 * s * sg
                    g2 += -q * c + 0.5 * c * sg
                else:
                    g0 += q * c
                    g1 += q * s
            if rep[p] == r:                 # p's entry that is r (its second: a clamped ghost)
                f0 += sgn[p, 0] * g0
                f1 += sgn[p, 1] * g1
                if op:
                    f2 += sgn[p, 2] * g2
            else:
                f0 += sgn2[p, 0] * g0
                f1 += sgn2[p, 1] * g1
                if op:
                    f2 += sgn2[p, 2] * g2
        out[r, 0] = f0
        out[r, 1] = f1
        if op:
            out[r, 2] = f2


_FNV_OFFSET = np.uint64(0xCBF29CE484222325)
_FNV_PRIME = np.uint64(0x100000001B3)
#: points whose bond coefficients are computed at a time by :func:`coefficient_patterns` (94 MB of them at most
#: with 36 bonds a point and five columns, instead of 40 B for every bond of the plate at once)
PATTERN_CHUNK_POINTS = 1 << 16


@nb.njit(cache=True)
def _pattern_hashes(fam_ptr, bits, out):
    """out[k] = an FNV-1a hash of point k's coefficient rows (``bits``: the coefficients' bit patterns) and their
    number.  Serial: it is a few ms a chunk, and a threaded kernel would cost the first run a second of compiling."""
    for k in range(fam_ptr.shape[0] - 1):
        h = _FNV_OFFSET ^ np.uint64(fam_ptr[k + 1] - fam_ptr[k])
        for b in range(fam_ptr[k], fam_ptr[k + 1]):
            for c in range(bits.shape[1]):
                h = (h ^ bits[b, c]) * _FNV_PRIME
        out[k] = h


@nb.njit(cache=True)
def _pattern_table(fam_ptr, bits, first, coef, cptr):
    """cptr[k] = point k's first row in the table, which it returns: the rows of the points that are the first of
    their hash (``first[k]``) or whose rows differ from that point's bit for bit (a collision), in point order."""
    n = fam_ptr.shape[0] - 1
    own = np.zeros(n, dtype=np.bool_)
    rows = 0
    for k in range(n):
        r = first[k]
        lo, ln = fam_ptr[k], fam_ptr[k + 1] - fam_ptr[k]
        same = r != k and fam_ptr[r + 1] - fam_ptr[r] == ln
        if same:
            ro = fam_ptr[r]
            for b in range(ln):
                for c in range(bits.shape[1]):
                    if bits[lo + b, c] != bits[ro + b, c]:
                        same = False
        if same:
            cptr[k] = cptr[r]
        else:
            own[k] = True
            cptr[k] = rows
            rows += ln
    table = np.empty((rows, coef.shape[1]))
    for k in range(n):
        if own[k]:
            for b in range(fam_ptr[k + 1] - fam_ptr[k]):
                for c in range(coef.shape[1]):
                    table[cptr[k] + b, c] = coef[fam_ptr[k] + b, c]
    return table


def _local_patterns(fam_ptr: np.ndarray, coef: np.ndarray):
    """Within one block of points (``fam_ptr`` from 0): ``(cptr, table, hashes)``, ``table[cptr[k] + i]`` point k's
    i-th row bit for bit, equal points sharing their rows (hashed, then compared exactly)."""
    bits = coef.view(np.uint64)
    h = np.empty(fam_ptr.shape[0] - 1, dtype=np.uint64)
    _pattern_hashes(fam_ptr, bits, h)
    _u, idx, inv = np.unique(h, return_index=True, return_inverse=True)
    cptr = np.zeros(h.shape[0], dtype=np.int64)
    table = _pattern_table(fam_ptr, bits, idx[inv.ravel()].astype(np.int64), coef, cptr)
    return cptr, table, h


def coefficient_patterns(fam_ptr: np.ndarray, coef_of, chunk: int = PATTERN_CHUNK_POINTS):
    """``(cptr, table)``: per-bond coefficients stored once per distinct point: ``table[cptr[k] + i]`` is, bit for
    bit, the row of point k's i-th bond (``fam_ptr[k] + i``).  ``coef_of(lo, hi)`` gives the rows of the bonds of
    points ``lo <= k < hi`` (one a bond, from bond ``fam_ptr[lo]``); it is called for ``chunk`` points at a time, so
    that the plate's rows are never all held.  Equal points share their rows (hashed, then compared exactly, within a
    block and against the blocks before).  On a plate most points do (their surface-correction factors and families
    are the bulk's): 11,282 rows for the 954,408 bonds of the seed's quarter plate at dx = 0.00625.  A point without
    bonds has ``cptr`` 0 (never read)."""
    n = fam_ptr.shape[0] - 1
    cptr = np.zeros(n, dtype=np.int64)
    parts: list = []
    seen: dict = {}           # hash -> [(first row, rows)] of the table's distinct blocks
    rows = 0
    ncol = 4
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        fp = np.ascontiguousarray(fam_ptr[lo:hi + 1] - fam_ptr[lo])
        coef = np.ascontiguousarray(coef_of(lo, hi), dtype=np.float64)
        ncol = coef.shape[1]
        lc, table, h = _local_patterns(fp, coef)
        del coef
        ln = np.diff(fp)
        nz = np.flatnonzero(ln > 0)
        starts, at = np.unique(lc[nz], return_index=True)     # the block's distinct rows: one point of each
        gstart = np.empty(starts.shape[0], dtype=np.int64)
        for i, (st, k) in enumerate(zip(starts.tolist(), nz[at].tolist())):
            blk = table[st:st + ln[k]]
            key = int(h[k])
            found = -1
            for g0, gblk in seen.get(key, ()):
                if gblk.shape == blk.shape and np.array_equal(gblk.view(np.uint64), blk.view(np.uint64)):
                    found = g0
                    break
            if found < 0:
                blk = blk.copy()
                parts.append(blk)
                seen.setdefault(key, []).append((rows, blk))
                found = rows
                rows += blk.shape[0]
            gstart[i] = found
        cptr[lo + nz] = gstart[np.searchsorted(starts, lc[nz])]
    table = np.concatenate(parts) if parts else np.zeros((0, ncol))
    return cptr, np.ascontiguousarray(table)


#: :func:`_internal_force` without threads (:func:`pd_implicit.linalg.parallel.serial_twin`)
_internal_force_serial = serial_twin(_internal_force, "_internal_force_serial")
