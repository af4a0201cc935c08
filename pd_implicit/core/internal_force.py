"""The internal force ``K u`` of one DOF block without K: the gradient of the energy of
:mod:`pd_implicit.core.energy` from its per-bond coefficients (``_bond_coefficients`` there, which evaluates the
bond factors once).  The wrapper is :class:`pd_implicit.core.force.MatrixFreeOperator`.  No bond factor is
evaluated here, so this kernel's cache does not hold ``bond_factor`` (``pd_implicit.core.energy``'s docstring).
"""
from __future__ import annotations

import numba as nb

from ..linalg.parallel import serial_twin
from .rows import _bond_index


@nb.njit(cache=True, parallel=True)
def _internal_force(op, u, alpha, n_real, rep, sgn, rep2, sgn2, fam_ptr, fam_j, fam_off, o_ixi, o_c, o_s,
                    coef, opp, c2, img_ptr, img, ua, th, sig, out):
    """out = K u for the block (op: out of plane, 3 components; else in plane, 2).

    ``u`` is (n_real, nc); ``ua`` (n_all, nc) and ``th`` (n_all,) are work arrays; ``alpha = 2 A a``;
    out of plane with ``opp`` non-empty, the second-order shear strain with weight ``c2`` (:func:`_shear_terms`; ``coef`` from
    :func:`_bond_coefficients` with ``own_t``) and ``sig`` (n_bonds,) a work array for each plate point's
    ``dPi/dGamma`` on each of its bonds; else the trapezoid one (``sig`` unused, may be empty);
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
    # ---- pass 2: dilatation of every plate point (ghosts: 0)
    for k in nb.prange(n_all):
        t = 0.0
        if k < n_real:
            k0 = ua[k, 0]
            k1 = ua[k, 1]
            k2 = ua[k, 2] if op else 0.0
            for b in range(fam_ptr[k], fam_ptr[k + 1]):
                j = fam_j[b]
                o = fam_off[b]
                c, s = o_c[o], o_s[o]
                if op:
                    ds = s * (ua[j, 1] - k1) - c * (ua[j, 2] - k2)
                else:
                    ds = c * (ua[j, 0] - k0) + s * (ua[j, 1] - k1)
                t += coef[b, 0] * ds
        th[k] = t
    second = op and opp.shape[0] > 0
    n_off = o_c.shape[0]
    # ---- pass 2b (second-order shear strain): dPi/dGamma of every plate point's bonds (ghosts: 0)
    if second:
        for k in nb.prange(n_all):
            for b in range(fam_ptr[k], fam_ptr[k + 1]):
                if k >= n_real:
                    sig[b] = 0.0
                    continue
                j = fam_j[b]
                o = fam_off[b]
                c, s = o_c[o], o_s[o]
                pk = s * ua[k, 1] - c * ua[k, 2]
                pj = s * ua[j, 1] - c * ua[j, 2]
                gam = (ua[j, 0] - ua[k, 0]) * o_ixi[o] - 0.5 * (pk + pj)
                bm = _bond_index(fam_ptr, fam_off, k, opp[o], n_off)
                if bm >= 0:
                    m = fam_j[bm]
                    gam += c2 * (pj - 2.0 * pk + s * ua[m, 1] - c * ua[m, 2])
                sig[b] = coef[b, 3] * gam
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
                q = -coef[b, 2] * ds * ix - alpha * (thp * coef[b, 0] + th[j] * coef[b, 1])
                if second:
                    # (a) p's strain on p -> j, (b) j's on j -> p, (c) j's on j -> 2j - p (module docstring)
                    fw = 0.0
                    ft = 0.0
                    if p < n_real:
                        cm = c2 if _bond_index(fam_ptr, fam_off, p, opp[o], n_off) >= 0 else 0.0
                        fw -= sig[b] * ix
                        ft -= (0.5 + 2.0 * cm) * sig[b]
                    if j < n_real:
                        br = _bond_index(fam_ptr, fam_off, j, opp[o], n_off)
                        bf = _bond_index(fam_ptr, fam_off, j, o, n_off)
                        cf = c2 if bf >= 0 else 0.0
                        if br >= 0:     # always (families are symmetric)
                            fw += sig[br] * ix
                            ft += (0.5 - cf) * sig[br]
                            if bf >= 0:
                                ft += c2 * sig[bf]
                    g0 += fw
                    g1 += q * s + ft * s
                    g2 += -q * c - ft * c
                elif op:
                    # e = (0, s, -c); shear gamma = (w_j - w_p)/xi - (thbar_p + thbar_j)/2
                    gam = (ua[j, 0] - p0) * ix - 0.5 * (s * (p1 + j1) - c * (p2 + j2))
                    sg = coef[b, 3] * gam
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


#: :func:`_internal_force` without threads (:func:`pd_implicit.linalg.parallel.serial_twin`)
_internal_force_serial = serial_twin(_internal_force, "_internal_force_serial")
