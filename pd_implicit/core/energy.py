"""The discrete energy of the OSPD flat shell, bond by bond, and its derivatives: the Numba kernels.

Energy (model-notes section 2), summed over the plate's own points k (ghosts carry no energy,
they only lend their displacements ``u_all = P u_free`` to the families of plate points)::

    Pi = sum_k A [ a th_k^2 + sum_j b G_S s_kj^2 xi V_j + (C_s/4) sum_j G_T gamma_kj^2 xi V_j ] - f.u
    th_k = d sum_j G_D s_kj V_j

with ``A = dx^2`` and, per block,

* in plane (DOFs u, v):  ``s = e . (U_j - U_k) / xi``,  ``e = (c, s)``, no shear term;
* out of plane (DOFs w, theta_x, theta_y): ``s_b = e' . (Theta_j - Theta_k) / xi`` with
  ``e' = (0, s, -c)`` acting on ``(w, theta_x, theta_y)``, and the shear strain (second order, the default)
  ``gamma_kj = (w_j - w_k)/xi - (thbar_k + thbar_j)/2 + (thbar_j - 2 thbar_k + thbar_m)/12``,
  ``thbar = theta_x s - theta_y c`` (all three with bond k->j's direction), m the end of k's bond with the
  opposite offset (m = 2k - j).  The chord slope ``(w_j - w_k)/xi`` is the bond mean of ``w'``; the trapezoid
  mean ``(thbar_k + thbar_j)/2`` exceeds the bond mean of thbar by ``xi^2 thbar''/12``, which the second
  difference removes, so a Kirchhoff field (thbar = w') keeps only an O(xi^3) bond shear strain, odd in the bond's
  direction (the second difference is centred on k), where the trapezoid strain's spurious ``-xi^2 w'''/12``
  stiffened every plate by O(delta^2) and locked thin ones.  Where k has no
  bond to m (a free edge, a crack face, a hole) that bond keeps the trapezoid strain.  Each point's strain uses
  its own second difference, so the two ends of a bond have different strains (``_shear_terms``).  With
  ``discretization.shear_strain = "trapezoid"`` (``PDConstants.second_order_shear`` False) the last term is
  dropped: the earlier model, bit for bit.  The bond-only operator (a preconditioner) always has the
  trapezoid strain: its stencil is one horizon, the second difference couples points two bond lengths apart.

``G_D``, ``G_S``, ``G_T`` are the surface-correction factors of the bond, :func:`bond_factor` of the point
factors (:mod:`pd_implicit.core.correction` computes those).  This file holds every kernel that evaluates
the bond factor, because Numba compiles an inlined helper into its caller and caches the caller keyed on
the caller's own source file: with the helper and its callers in one file, editing the helper invalidates
every cache that holds it.

* :func:`bond_factor` (and the ellipse rule, the moments polynomial), :func:`corrected_sums` and the
  Newton solve of the ``point`` scheme's factors;
* the Hessian (global stiffness) in CSR, ``_assemble_csr`` (wrapper: :func:`pd_implicit.core.stiffness.assemble`),
  and, row by row from the same terms without storing K (``_row_entries``), ``|K| x`` and the row sums
  ``sum_j |K_ij|`` (``_abs_rows``: ADR's Gerschgorin mass, the rounding floor) and a few rows of K
  (``_pick_rows``: the pinned rows of a free plate); wrappers: :class:`pd_implicit.core.force.MatrixFreeOperator`;
* the gradient's per-bond coefficients ``_bond_coefficients`` (the internal force ``K u`` without K from them is
  :mod:`pd_implicit.core.internal_force`; wrapper: :class:`pd_implicit.core.force.MatrixFreeOperator`).

Kernels take arrays and fill arrays.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..linalg.sorting import argsort_distinct
from .rows import _bond_index, _collect, _emit_block_row, _pairwise, _structural, _workspace

# ------------------------------------------------------------------ bond factors
@nb.njit(cache=True, inline="always")
def ellipse(c, s, gx, gy):
    return 1.0 / math.sqrt((c / gx) ** 2 + (s / gy) ** 2)


@nb.njit(cache=True, inline="always")
def _poly(fac, k, col, c, s):
    if col == 2:  # bond energy: quartic form
        c2 = c * c
        s2 = s * s
        return (fac[k, 3] * c2 * c2 + fac[k, 4] * c2 * c * s + fac[k, 5] * c2 * s2
                + fac[k, 6] * c * s * s2 + fac[k, 7] * s2 * s2)
    o = 0 if col == 0 else 8
    return fac[k, o] * c * c + fac[k, o + 1] * c * s + fac[k, o + 2] * s * s


@nb.njit(cache=True, inline="always")
def bond_factor(fac, k, j, col, mu, c, s):
    """Factor of kind ``col`` (0 D, 2 S, 4 T) for the energy of point k on bond k-j (direction c, s).

    Six columns: the ellipse rule (Eq. 26) of the mu-averaged point factors (schemes "point",
    "paper").  Eleven columns: the polynomial of the "moments" scheme (:data:`MOMENT_COLUMNS`); with ``mu`` None
    (:func:`pd_implicit.core.stiffness.kernel_mu`) k's polynomial alone, the only code Numba then compiles."""
    if mu is None:
        return _poly(fac, k, col, c, s)
    if fac.shape[1] == 6:
        gx = (1.0 - mu) * fac[k, col] + mu * fac[j, col]
        gy = (1.0 - mu) * fac[k, col + 1] + mu * fac[j, col + 1]
        return ellipse(c, s, gx, gy)
    g = _poly(fac, k, col, c, s)
    if mu != 0.0:
        g = (1.0 - mu) * g + mu * _poly(fac, j, col, c, s)
    return g


@nb.njit(cache=True, parallel=True)
def corrected_sums(fac, mu, n_real, fam_ptr, fam_j, fam_off, o_c, o_s, w):
    """Corrected test-field sums (n_real, 6) for factors ``fac`` (n_all, 6) and averaging weight mu."""
    out = np.zeros((n_real, 6))
    for k in nb.prange(n_real):
        for b in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[b]
            o = fam_off[b]
            c, s = o_c[o], o_s[o]
            for t in range(3):
                g = bond_factor(fac, k, j, 2 * t, mu, c, s)
                out[k, 2 * t] += g * w[o, 2 * t]
                out[k, 2 * t + 1] += g * w[o, 2 * t + 1]
    return out


@nb.njit(cache=True, parallel=True)
def _solve_point_factors(fac, n_real, fam_ptr, fam_off, o_c, o_s, w, tgt, maxit, tol):
    """Per point and kind: Newton on (g1, g2) so that both corrected sums hit the target."""
    worst = np.zeros(n_real)
    for k in nb.prange(n_real):
        for t in range(3):
            cx, cy = 2 * t, 2 * t + 1
            raw_x = 0.0
            raw_y = 0.0
            for b in range(fam_ptr[k], fam_ptr[k + 1]):
                o = fam_off[b]
                raw_x += w[o, cx]
                raw_y += w[o, cy]
            if raw_x <= 0.0 or raw_y <= 0.0:
                continue  # no bond with a component in x1 (or x2): keep the bulk factor
            gx = tgt[t] / raw_x
            gy = tgt[t] / raw_y
            res = 1.0
            for it in range(maxit):
                fx = -tgt[t]
                fy = -tgt[t]
                jxx = 0.0
                jxy = 0.0
                jyx = 0.0
                jyy = 0.0
                for b in range(fam_ptr[k], fam_ptr[k + 1]):
                    o = fam_off[b]
                    c, s = o_c[o], o_s[o]
                    g = ellipse(c, s, gx, gy)
                    g3 = g * g * g
                    dgx = g3 * c * c / (gx * gx * gx)
                    dgy = g3 * s * s / (gy * gy * gy)
                    fx += g * w[o, cx]
                    fy += g * w[o, cy]
                    jxx += dgx * w[o, cx]
                    jxy += dgy * w[o, cx]
                    jyx += dgx * w[o, cy]
                    jyy += dgy * w[o, cy]
                res = max(abs(fx), abs(fy)) / tgt[t]
                if res < tol:
                    break
                det = jxx * jyy - jxy * jyx
                dx_ = (jyy * fx - jxy * fy) / det
                dy_ = (-jyx * fx + jxx * fy) / det
                # damped: keep the factors positive
                lam = 1.0
                while gx - lam * dx_ <= 0.0 or gy - lam * dy_ <= 0.0:
                    lam *= 0.5
                gx -= lam * dx_
                gy -= lam * dy_
            if not (math.isfinite(gx) and math.isfinite(gy) and res < 1e3 * tol):
                # the two axial equations have no positive solution here (the ellipse bounds every
                # bond factor by g/|n_i|): fall back to the one-shot axial factors target / raw sum
                gx = tgt[t] / raw_x
                gy = tgt[t] / raw_y
                res = math.inf
            fac[k, cx] = gx
            fac[k, cy] = gy
            worst[k] = max(worst[k], res)
    return worst


# ------------------------------------------------------------------ Hessian (stiffness, CSR)
@nb.njit(cache=True, inline="always")
def _stretch_vec(op, c, s, out):
    if op:
        out[0] = 0.0
        out[1] = s
        out[2] = -c
    else:
        out[0] = c
        out[1] = s


@nb.njit(cache=True)
def _bself(op, nc, d, mu, n_all, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac):
    """B_kk = -sum_j beta_kj for every plate point (zero for ghosts)."""
    out = np.zeros((n_all, nc))
    e = np.zeros(nc)
    for k in range(n_all):
        if not is_real[k]:
            continue
        for b in range(fam_ptr[k], fam_ptr[k + 1]):
            j = fam_j[b]
            o = fam_off[b]
            c, s = o_c[o], o_s[o]
            gd = bond_factor(fac, k, j, 0, mu, c, s)
            coef = d * gd * o_vol[o] / o_xi[o]
            _stretch_vec(op, c, s, e)
            for ci in range(nc):
                out[k, ci] -= coef * e[ci]
    return out


@nb.njit(cache=True)
def _bond_terms(op, nc, p, r, b_, cs, area, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol,
                fac, mu, slot, vals, e, gk, gj, trapezoid):
    """Add to block row r the Hessian of the bond terms (stretch, and with ``trapezoid`` the trapezoid shear
    strain's) of every bond of image p, in the energy of each plate end with that end's factors.  p's weight is
    its first entry's (``sgn``) when ``rep[p] == r``, else its second's (``sgn2``); a neighbour j lends both its
    entries.  The second-order shear strain's terms are :func:`_shear_terms`'."""
    sp_ = sgn[p] if rep[p] == r else sgn2[p]
    tp = slot[rep[p]]                       # p's own entries: columns rep[p] (and rep2[p])
    rp2 = rep2[p]
    tp2 = slot[rp2] if rp2 >= 0 else -1
    for bb in range(fam_ptr[p], fam_ptr[p + 1]):
        j = fam_j[bb]
        if not (is_real[p] or is_real[j]):
            continue
        rj = rep[j]
        rj2 = rep2[j]
        o = fam_off[bb]
        xi, c, s, V = o_xi[o], o_c[o], o_s[o], o_vol[o]
        gs = 0.0
        gt = 0.0
        # the S and T factors of each plate end (p's, then j's): a loop over the ends, so that bond_factor is
        # inlined twice, not four times (Numba's compile time grows with the inlined copies); the kind stays a
        # constant at each call (a loop over the kinds too made the bond-only assembly ~40 % slower)
        for end in range(2):
            if end == 0:
                k_, m_ = p, np.int64(j)
            else:
                k_, m_ = np.int64(j), p
            if is_real[k_]:
                gs += bond_factor(fac, k_, m_, 2, mu, c, s)
                gt += bond_factor(fac, k_, m_, 4, mu, c, s)
        kap = 2.0 * area * b_ * gs * V / xi
        _stretch_vec(op, c, s, e)
        for ci in range(nc):
            for cj in range(nc):
                hv = kap * e[ci] * e[cj] * sp_[ci]
                vals[tp, ci, cj] += hv * sgn[p, cj]
                if tp2 >= 0:
                    vals[tp2, ci, cj] += hv * sgn2[p, cj]
                if rj >= 0:
                    vals[slot[rj], ci, cj] -= hv * sgn[j, cj]
                if rj2 >= 0:
                    vals[slot[rj2], ci, cj] -= hv * sgn2[j, cj]
        if op and trapezoid:
            sig = 0.5 * area * cs * gt * xi * V
            gk[0] = -1.0 / xi
            gk[1] = -0.5 * s
            gk[2] = 0.5 * c
            gj[0] = 1.0 / xi
            gj[1] = -0.5 * s
            gj[2] = 0.5 * c
            for ci in range(3):
                for cj in range(3):
                    hv = sig * gk[ci] * sp_[ci]
                    vals[tp, ci, cj] += hv * gk[cj] * sgn[p, cj]
                    if tp2 >= 0:
                        vals[tp2, ci, cj] += hv * gk[cj] * sgn2[p, cj]
                    if rj >= 0:
                        vals[slot[rj], ci, cj] += hv * gj[cj] * sgn[j, cj]
                    if rj2 >= 0:
                        vals[slot[rj2], ci, cj] += hv * gj[cj] * sgn2[j, cj]


@nb.njit(cache=True, inline="always")
def _shear_add(W, gwp, gtp, q, gwq, gtq, c, s, sp_, rep, sgn, rep2, sgn2, slot, vals):
    """Add ``W g_p g_q^T`` to block row p's column(s) of q: the gradients of a bond's shear strain with respect to
    (w, theta_x, theta_y) of p and q are ``(gw, gt s, -gt c)`` (``gt`` multiplies psi = theta_x s - theta_y c)."""
    rq = rep[q]
    rq2 = rep2[q]
    for ci in range(3):
        if ci == 0:
            hv = W * gwp * sp_[0]
        elif ci == 1:
            hv = W * gtp * s * sp_[1]
        else:
            hv = -W * gtp * c * sp_[2]
        for cj in range(3):
            gq = gwq if cj == 0 else (gtq * s if cj == 1 else -gtq * c)
            if rq >= 0:
                vals[slot[rq], ci, cj] += hv * gq * sgn[q, cj]
            if rq2 >= 0:
                vals[slot[rq2], ci, cj] += hv * gq * sgn2[q, cj]


@nb.njit(cache=True)
def _shear_terms(p, r, cs, area, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol,
                 fac, mu, opp, c2, slot, vals):
    """Add to block row r the Hessian of the second-order shear strains (module docstring) that involve image p.

    A plate point k's strain on its bond k -> j (direction e, offset o) is
    ``Gamma = (w_j - w_k)/xi - (psi_k + psi_j)/2 + c2 (psi_j - 2 psi_k + psi_m)``, psi = theta . (s, -c), m the
    end of k's bond with the opposite offset ``opp[o]`` (``c2``: the constants' ``shear_second_difference``; 0 if
    k has no such bond), in k's energy ``(A C_s/4) G_T(k, j) xi V Gamma^2``.  For each bond p -> j: (a) p's own strain on it,
    (b) j's strain on its bond j -> p, (c) j's strain on its bond j -> 2j - p, whose opposite end is p."""
    sp_ = sgn[p] if rep[p] == r else sgn2[p]
    n_off = o_xi.shape[0]
    for bb in range(fam_ptr[p], fam_ptr[p + 1]):
        j = np.int64(fam_j[bb])
        if not (is_real[p] or is_real[j]):
            continue
        o = fam_off[bb]
        xi, c, s, V = o_xi[o], o_c[o], o_s[o], o_vol[o]
        w0 = 0.5 * area * cs * xi * V
        ix = 1.0 / xi
        if is_real[p]:          # (a)
            bm = _bond_index(fam_ptr, fam_off, p, opp[o], n_off)
            cm = c2 if bm >= 0 else 0.0
            W = w0 * bond_factor(fac, p, j, 4, mu, c, s)
            gtp = -(0.5 + 2.0 * cm)
            _shear_add(W, -ix, gtp, p, -ix, gtp, c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)
            _shear_add(W, -ix, gtp, j, ix, cm - 0.5, c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)
            if bm >= 0:
                _shear_add(W, -ix, gtp, np.int64(fam_j[bm]), 0.0, cm, c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)
        if is_real[j]:
            bf = _bond_index(fam_ptr, fam_off, j, o, n_off)      # j -> 2j - p
            cf = c2 if bf >= 0 else 0.0
            # (b) j's strain on j -> p, written in p -> j's direction (its sign does not enter its square)
            W = w0 * bond_factor(fac, j, p, 4, mu, c, s)
            gtp = cf - 0.5
            _shear_add(W, -ix, gtp, p, -ix, gtp, c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)
            _shear_add(W, -ix, gtp, j, ix, -(0.5 + 2.0 * cf), c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)
            if bf >= 0:
                q = np.int64(fam_j[bf])
                _shear_add(W, -ix, gtp, q, 0.0, cf, c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)
                # (c) j's strain on j -> q: p is its opposite end (j -> p is a bond: families are symmetric)
                W = w0 * bond_factor(fac, j, q, 4, mu, c, s)
                _shear_add(W, 0.0, c2, j, -ix, -(0.5 + 2.0 * c2), c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)
                _shear_add(W, 0.0, c2, q, ix, c2 - 0.5, c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)
                _shear_add(W, 0.0, c2, p, 0.0, c2, c, s, sp_, rep, sgn, rep2, sgn2, slot, vals)


@nb.njit(cache=True)
def _dilatation_terms(op, nc, p, r, d, alpha, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c,
                      o_s, o_vol, fac, mu, bself, slot, vals, e, ek, bkp):
    """Add the Hessian of the dilatation terms of the plate points k2 in {p} U fam(p) (the row of image p):
    ``alpha beta_{k2 p} beta_{k2 m}`` for every m in {k2} U fam(k2) (p's weight and m's entries as in
    :func:`_bond_terms`)."""
    sp_ = sgn[p] if rep[p] == r else sgn2[p]
    for t in range(fam_ptr[p] - 1, fam_ptr[p + 1]):
        if t < fam_ptr[p]:
            k2 = p
        else:
            k2 = fam_j[t]
        if not is_real[k2]:
            continue
        if k2 == p:
            for ci in range(nc):
                bkp[ci] = bself[p, ci]
        else:
            # beta_{k2 p} = -beta_{p k2}: same G, V and xi, opposite direction
            o = fam_off[t]
            c, s = o_c[o], o_s[o]
            gd = bond_factor(fac, k2, p, 0, mu, c, s)
            coef = -d * gd * o_vol[o] / o_xi[o]
            _stretch_vec(op, c, s, e)
            for ci in range(nc):
                bkp[ci] = coef * e[ci]
        for ci in range(nc):
            bkp[ci] *= alpha * sp_[ci]
        # m = k2 itself
        tk = slot[k2]
        for ci in range(nc):
            for cj in range(nc):
                vals[tk, ci, cj] += bkp[ci] * bself[k2, cj]
        for b2 in range(fam_ptr[k2], fam_ptr[k2 + 1]):
            m = fam_j[b2]
            rm = rep[m]
            rm2 = rep2[m]
            if rm < 0 and rm2 < 0:
                continue
            o = fam_off[b2]
            c, s = o_c[o], o_s[o]
            gd = bond_factor(fac, k2, m, 0, mu, c, s)
            coef = d * gd * o_vol[o] / o_xi[o]
            _stretch_vec(op, c, s, ek)
            if rm >= 0:
                tm = slot[rm]
                for ci in range(nc):
                    for cj in range(nc):
                        vals[tm, ci, cj] += bkp[ci] * coef * ek[cj] * sgn[m, cj]
            if rm2 >= 0:
                tm = slot[rm2]
                for ci in range(nc):
                    for cj in range(nc):
                        vals[tm, ci, cj] += bkp[ci] * coef * ek[cj] * sgn2[m, cj]


@nb.njit(cache=True)
def _emit_row(op, nc, r, ns, pts, levs, vals, indptr, indices, data):
    """Write block row r's values into the CSR arrays, in sorted column order (structural entries only)."""
    order = np.empty(ns, dtype=np.int64)
    argsort_distinct(pts, ns, order)
    for ci in range(nc):
        w = indptr[r * nc + ci]
        for q in range(ns):
            t = order[q]
            pt = pts[t]
            for cj in range(nc):
                if _structural(op, levs[t], ci, cj):
                    indices[w] = pt * nc + cj
                    data[w] = vals[t, ci, cj]
                    w += 1


@nb.njit(cache=True)
def _assemble_chunk(lo, hi, op, nc, b_, d, cs, area, alpha, n_real, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off,
                    o_xi, o_c, o_s, o_vol, fac, mu, opp, c2, img_ptr, img, maxs, with_dil, bself, indptr, indices, data):
    """Block rows ``lo <= r < hi`` of :func:`_assemble_csr` (the serial range helper: the parallel loop only
    calls it, which keeps Numba's parallel compilation small)."""
    slot, pts, levs, vals, e, ek, gk, gj, bkp = _workspace(n_real, maxs, nc)
    for r in range(lo, hi):
        ns = _row_entries(op, nc, r, b_, d, cs, area, alpha, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c,
                          o_s, o_vol, fac, mu, opp, c2, with_dil, bself, img_ptr, img, slot, pts, levs, vals, e, ek, gk, gj,
                          bkp)
        _emit_row(op, nc, r, ns, pts, levs, vals, indptr, indices, data)
        for t in range(ns):
            slot[pts[t]] = -1


@nb.njit(cache=True, parallel=True)
def _assemble_csr(nchunks, op, nc, b_, d, cs, area, alpha, n_real, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off,
                  o_xi, o_c, o_s, o_vol, fac, mu, opp, c2, img_ptr, img, maxs, with_dil, bself, row_nnz):
    """The Hessian of the energy over the plate points' DOFs as CSR ``(indptr, indices, data)``, on threads: the
    row pointers from the row sizes ``row_nnz`` (:func:`_row_sizes`), then :func:`_assemble_chunk` over ``nchunks``
    chunks of block rows (the serial path calls it from Python: :mod:`pd_implicit.linalg.parallel`).  The arrays
    are allocated here, not by NumPy: NumPy asks for huge pages for large arrays, and their first touch made the
    first assembly of a large plate ~2x slower on this (virtual) machine.

    ``bself``: :func:`_bself` of the block for K, or ``None`` for the bond-only operator (no dilatation terms).
    Numba compiles the two cases separately and prunes the dilatation code from the ``None`` one, so a run that
    only needs the bond-only operator (a pd-sa solve) does not compile it."""
    indptr = np.cumsum(row_nnz)
    indices = np.empty(indptr[-1], dtype=np.int32)
    data = np.empty(indptr[-1], dtype=np.float64)
    chunk = (n_real + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _assemble_chunk(np.int64(ch) * chunk, min(n_real, (np.int64(ch) + 1) * chunk), op, nc, b_, d, cs, area, alpha,
                        n_real, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac, mu, opp, c2,
                        img_ptr, img, maxs, with_dil, bself, indptr, indices, data)
    return indptr, indices, data


@nb.njit(cache=True)
def _row_entries(op, nc, r, b_, d, cs, area, alpha, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s,
                 o_vol, fac, mu, opp, c2, with_dil, bself, img_ptr, img, slot, pts, levs, vals, e, ek, gk, gj, bkp):
    """Block row r of K in the work arrays (:func:`_workspace`), as :func:`_assemble_chunk` emits it: the column
    points ``pts[:ns]`` with their levels, ``vals[:ns]`` the (nc, nc) blocks, every contribution of a column
    summed; the full stencil (``with_dil``, ``bself`` of :func:`_bself`) or the bond-only operator (False, None:
    Numba prunes the dilatation code).  Out of plane, the full stencil's shear strain is the second-order one
    with weight ``c2`` when ``opp`` (:func:`pd_implicit.core.grid.opposite_offsets`) is given, the trapezoid one
    when it is empty;
    the bond-only operator always has the trapezoid one (its stencil is one horizon).  Returns ns; the caller
    resets ``slot[pts[:ns]] = -1``."""
    second = op and with_dil and opp.shape[0] > 0 and c2 != 0.0
    ns = _collect(r, rep, rep2, is_real, fam_ptr, fam_j, fam_off, img_ptr, img, slot, pts, levs, with_dil, second)
    vals[:ns] = 0.0
    for ii in range(img_ptr[r], img_ptr[r + 1]):
        p = img[ii]
        _bond_terms(op, nc, p, r, b_, cs, area, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c,
                    o_s, o_vol, fac, mu, slot, vals, e, gk, gj, not second)
        if second:
            _shear_terms(p, r, cs, area, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol,
                         fac, mu, opp, c2, slot, vals)
        if bself is not None:   # pruned when compiling for bself None (the bond-only operator)
            _dilatation_terms(op, nc, p, r, d, alpha, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi,
                              o_c, o_s, o_vol, fac, mu, bself, slot, vals, e, ek, bkp)
    return ns


@nb.njit(cache=True)
def _assemble_bsr_chunk(lo, hi, op, nc, b_, cs, area, n_real, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c,
                        o_s, o_vol, fac, mu, img_ptr, img, maxs, bptr, bind, bdata, diag):
    """Block rows ``lo <= r < hi`` of the bond-only operator (no dilatation terms) straight into BSR arrays: the
    same rows as :func:`_assemble_chunk` (:func:`_row_entries`, the same sums in the same order), so the values
    are bit for bit the CSR's (cast to ``bdata``'s dtype), without the CSR's column index per entry."""
    slot, pts, levs, vals, e, ek, gk, gj, bkp = _workspace(n_real, maxs, nc)
    opp = np.zeros(0, dtype=np.int64)      # the trapezoid shear strain: the bond-only operator's stencil is one horizon
    for r in range(lo, hi):
        ns = _row_entries(op, nc, r, b_, 0.0, cs, area, 0.0, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off,
                          o_xi, o_c, o_s, o_vol, fac, mu, opp, 0.0, bool(False), None, img_ptr, img, slot, pts, levs, vals, e,
                          ek, gk, gj, bkp)   # bool(False): a literal False compiled a second _collect (~1 s of a first run)
        _emit_block_row(nc, r, ns, pts, vals, bptr, bind, bdata, diag)
        for t in range(ns):
            slot[pts[t]] = -1


@nb.njit(cache=True, parallel=True)
def _assemble_bsr(nchunks, op, nc, b_, cs, area, n_real, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s,
                  o_vol, fac, mu, img_ptr, img, maxs, bptr, like):
    """The bond-only operator as BSR ``(bind, bdata, diag)`` on threads: ``bptr`` the block-row pointers (from the
    row sizes), ``bdata`` in ``like``'s dtype (float32 for a preconditioner, float64), ``diag`` the diagonal blocks
    in float64; allocated here (see :func:`_assemble_csr`).  The serial path calls :func:`_assemble_bsr_chunk`."""
    nblk = bptr[n_real]
    bind = np.empty(nblk, dtype=np.int32)
    bdata = np.empty((nblk, nc, nc), dtype=like.dtype)
    diag = np.zeros((n_real, nc, nc))
    chunk = (n_real + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _assemble_bsr_chunk(np.int64(ch) * chunk, min(n_real, (np.int64(ch) + 1) * chunk), op, nc, b_, cs, area,
                            n_real, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac, mu,
                            img_ptr, img, maxs, bptr, bind, bdata, diag)
    return bind, bdata, diag


@nb.njit(cache=True, parallel=True)
def _abs_rows(op, a, b_, d, cs, area, n_real, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off,
              o_xi, o_c, o_s, o_vol, fac, mu, opp, c2, img_ptr, img, nchunks, maxs, x, drop, pairwise, out):
    """``out_i = sum_j |K_ij| x_j`` without storing K: block row by block row (:func:`_row_entries`, one row's
    values held at a time per chunk), over the row's structural entries in sorted column order, i.e. the
    stored entries of the CSR row :func:`_assemble_csr` emits, leaving out the columns with ``drop[j]``.

    ``pairwise=False``: summed in order from 0, bit for bit SciPy's ``abs(K) @ x``.  ``pairwise=True``: the
    first term plus the rest in NumPy's pairwise order (:func:`_pairwise`), bit for bit
    ``abs(K).sum(axis=1)`` (= ``np.add.reduceat``) with ``x`` = 1 (0 in pinned columns, whose entries
    :func:`pd_implicit.linalg.constraints.pinned_matrix` zeroes but keeps) and the dropped columns deleted
    (``K[keep][:, keep]``): ADR's Gerschgorin mass exactly as it was from the assembled K.  ``x``, ``drop``,
    ``out`` are flat (n_real * nc)."""
    nc = 3 if op else 2
    n_all = rep.shape[0]
    bself = _bself(op, nc, d, mu, n_all, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac)
    alpha = 2.0 * area * a
    chunk = (n_real + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        slot, pts, levs, vals, e, ek, gk, gj, bkp = _workspace(n_real, maxs, nc)
        order = np.empty(maxs, dtype=np.int64)
        buf = np.empty(maxs * nc)
        s_lo = np.empty(64, dtype=np.int64)
        s_n = np.empty(64, dtype=np.int64)
        s_acc = np.empty(64)
        s_state = np.empty(64, dtype=np.int64)
        for r in range(ch * chunk, min(n_real, (ch + 1) * chunk)):
            ns = _row_entries(op, nc, r, b_, d, cs, area, alpha, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi,
                              o_c, o_s, o_vol, fac, mu, opp, c2, True, bself, img_ptr, img, slot, pts, levs, vals, e, ek, gk,
                              gj, bkp)
            argsort_distinct(pts, ns, order)
            for ci in range(nc):
                m = 0
                for q in range(ns):
                    t = order[q]
                    pt = pts[t]
                    for cj in range(nc):
                        col = pt * nc + cj
                        if _structural(op, levs[t], ci, cj) and not drop[col]:
                            buf[m] = abs(vals[t, ci, cj]) * x[col]
                            m += 1
                if pairwise:
                    acc = 0.0 if m == 0 else buf[0] + _pairwise(buf, 1, m - 1, s_lo, s_n, s_acc, s_state)
                else:
                    acc = 0.0
                    for k in range(m):
                        acc += buf[k]
                out[r * nc + ci] = acc
            for t in range(ns):
                slot[pts[t]] = -1
    return out


@nb.njit(cache=True)
def _pick_rows(op, a, b_, d, cs, area, n_real, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off,
               o_xi, o_c, o_s, o_vol, fac, mu, opp, c2, img_ptr, img, maxs, dofs):
    """Rows ``dofs`` of K exactly as :func:`_assemble_csr` emits them (sorted columns, structural entries):
    ``(counts, indices, data)``, row t's entries in ``indices[t, :counts[t]]``; for a few rows (the pinned DOFs
    of an unsupported plate), without assembling K."""
    nc = 3 if op else 2
    n_all = rep.shape[0]
    bself = _bself(op, nc, d, mu, n_all, is_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac)
    alpha = 2.0 * area * a
    slot, pts, levs, vals, e, ek, gk, gj, bkp = _workspace(n_real, maxs, nc)
    order = np.empty(maxs, dtype=np.int64)
    nr = dofs.shape[0]
    counts = np.zeros(nr, dtype=np.int64)
    indices = np.zeros((nr, maxs * nc), dtype=np.int64)
    data = np.zeros((nr, maxs * nc))
    for t_row in range(nr):
        r = dofs[t_row] // nc
        ci = dofs[t_row] % nc
        ns = _row_entries(op, nc, r, b_, d, cs, area, alpha, rep, sgn, rep2, sgn2, is_real, fam_ptr, fam_j, fam_off, o_xi,
                          o_c, o_s, o_vol, fac, mu, opp, c2, True, bself, img_ptr, img, slot, pts, levs, vals, e, ek, gk, gj,
                          bkp)
        argsort_distinct(pts, ns, order)
        m = 0
        for q in range(ns):
            t = order[q]
            pt = pts[t]
            for cj in range(nc):
                if _structural(op, levs[t], ci, cj):
                    indices[t_row, m] = pt * nc + cj
                    data[t_row, m] = vals[t, ci, cj]
                    m += 1
        counts[t_row] = m
        for t in range(ns):
            slot[pts[t]] = -1
    return counts, indices, data


# ------------------------------------------------------------------ gradient (internal force)
@nb.njit(cache=True)
def _bond_coefficients_rows(lo, hi, op, n_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac, mu, d, b_, cs,
                            area, own_t, base, coef):
    """The rows of ``coef`` (:func:`_bond_coefficients`) of the bonds of points ``lo <= p < hi``, bond b in row
    ``b - base``: the serial range helper (:mod:`pd_implicit.linalg.parallel`)."""
    for p in range(lo, hi):
        _bond_coefficients_point(p, op, n_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac, mu, d, b_, cs,
                                 area, own_t, base, coef)


@nb.njit(cache=True, inline="always")
def _bond_coefficients_point(p, op, n_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac, mu, d, b_, cs, area,
                             own_t, base, coef):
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
        gt2 = 0.0
        # the D, S, T factors of each plate end (p's, then j's): a loop over the ends, bond_factor inlined three
        # times, not six (the kinds stay constants at the calls, see _bond_terms)
        for end in range(2):
            if end == 0:
                k_, m_, real = p, np.int64(j), rp
            else:
                k_, m_, real = np.int64(j), p, rj
            if real:
                coef[b - base, end] = d * bond_factor(fac, k_, m_, 0, mu, c, s) * V / xi
                gs += bond_factor(fac, k_, m_, 2, mu, c, s)
                gt_end = bond_factor(fac, k_, m_, 4, mu, c, s)
                gt2 += gt_end
                if end == 0 or not own_t:
                    gt += gt_end
        coef[b - base, 2] = 2.0 * area * b_ * gs * V
        if op:
            coef[b - base, 3] = 0.5 * area * cs * gt * xi * V
            if coef.shape[1] > 4:       # both ends' G_T: the trapezoid strain's column beside the own one
                coef[b - base, 4] = 0.5 * area * cs * gt2 * xi * V


@nb.njit(cache=True, parallel=True)
def _bond_coefficients(op, n_real, fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac, mu, d, b_, cs, area, own_t,
                       lo, hi, nchunks):
    """Per bond p->j, ``coef`` (n_bonds, 4): (d G_D(p,j) V/xi [p real], d G_D(j,p) V/xi [j real],
    2 A b (G_S sum) V, (A C_s/2) (G_T sum) xi V), the last with p's G_T alone (0 for a ghost p) when ``own_t``
    (the second-order shear strain, whose two ends' strains differ), and then a fifth column with both ends' (the
    trapezoid strain's ``coef[:, 3]``, bit for bit: :meth:`pd_implicit.core.force.MatrixFreeOperator.smoother`); the
    parallel loop over ``nchunks`` chunks of points (allocated here, see :func:`_assemble_csr`).  Only the bonds of
    points ``lo <= p < hi``, bond b in row ``b - fam_ptr[lo]`` (a block of points at a time:
    :func:`pd_implicit.core.internal_force.coefficient_patterns`)."""
    base = fam_ptr[lo]
    coef = np.zeros((fam_ptr[hi] - base, 5 if own_t and op else 4))
    chunk = (hi - lo + nchunks - 1) // nchunks
    for ch in nb.prange(nchunks):
        _bond_coefficients_rows(lo + np.int64(ch) * chunk, min(hi, lo + (np.int64(ch) + 1) * chunk), op, n_real,
                                fam_ptr, fam_j, fam_off, o_xi, o_c, o_s, o_vol, fac, mu, d, b_, cs, area, own_t, base,
                                coef)
    return coef
